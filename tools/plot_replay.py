#!/usr/bin/python3
"""Recorded against replayed thrust, per thruster, and their difference.

usage: plot_replay.py REPLAY.csv OUT.png LABEL
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 4:
        raise SystemExit(__doc__)
    with open(sys.argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit("plot_replay.py: no rows")
    n = len([k for k in rows[0] if k.startswith("recorded_")])
    t = [float(r["t"]) for r in rows]
    fig, axes = plt.subplots(n + 1, 1, figsize=(12, 2.2 * (n + 1)), sharex=True)
    fig.suptitle("replay: recorded commands (solid) and %s (dashed)" % sys.argv[3])
    worst = [0.0] * len(rows)
    for i in range(n):
        rec = [float(r["recorded_%d" % i]) for r in rows]
        rep = [float(r["replayed_%d" % i]) for r in rows]
        axes[i].plot(t, rec, lw=1.0, label="recorded")
        axes[i].plot(t, rep, lw=0.8, ls="--", label="replayed")
        axes[i].set_ylabel("T%d [N]" % i)
        axes[i].grid(True, alpha=0.3)
        for k in range(len(rows)):
            worst[k] = max(worst[k], abs(rec[k] - rep[k]))
    axes[0].legend(fontsize=7)
    axes[-1].semilogy(t, [max(w, 1e-16) for w in worst], lw=0.8)
    axes[-1].set_ylabel("max |du| [N]")
    axes[-1].set_xlabel("t [s]")
    axes[-1].grid(True, alpha=0.3)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    fig.savefig(sys.argv[2], dpi=80)


if __name__ == "__main__":
    main()
