#!/usr/bin/python3
"""Plots for `holdfast compare`, like the paper's Figures 3-14: one PNG per
scenario and feedforward with the 3D and top-view trajectories, the pose,
the velocities and the thrusts, one colour per controller.

usage: plot_compare.py compare.csv OUTDIR
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLORS = {"pd": "tab:blue", "pid": "tab:orange", "mpc": "tab:green", "lmpc": "tab:purple", "lbmpc": "tab:red"}
ETA = ["x", "y", "z", "phi", "theta", "psi"]
NU = ["u", "v", "w", "p", "q", "r"]


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def col(rows, k):
    out = []
    for r in rows:
        try:
            out.append(float(r[k]))
        except (TypeError, ValueError):
            out.append(math.nan)
    return out


def main():
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    table = read(sys.argv[1])
    groups = {}
    for r in table:
        groups.setdefault((r.get("suite", "ideal"), r["scenario"], r["feedforward"]), []).append(r)
    for (suite, scenario, ff), runs in groups.items():
        data = [(r["controller"], r["settle_time_s"], read(r["run_csv"])) for r in runs]
        fig = plt.figure(figsize=(20, 17))
        fig.suptitle("%s sensors and thrusters, %s, feedforward %s: trajectories, pose, velocity and thrust per controller"
                     % (suite, scenario, ff))
        ax3 = fig.add_subplot(4, 5, 1, projection="3d")
        top = fig.add_subplot(4, 5, 2)
        for name, settle, rows in data:
            c = COLORS.get(name, None)
            label = "%s (settle %s s)" % (name, settle)
            ax3.plot(col(rows, "x"), col(rows, "y"), col(rows, "z"), color=c, lw=1.0, label=label)
            top.plot(col(rows, "y"), col(rows, "x"), color=c, lw=1.0, label=label)
        ax3.set_xlabel("x [m]")
        ax3.set_ylabel("y [m]")
        ax3.set_zlabel("z [m]")
        ax3.invert_zaxis()
        ax3.set_title("3D trajectory")
        top.set_xlabel("y east [m]")
        top.set_ylabel("x north [m]")
        top.set_title("top view")
        top.grid(True, alpha=0.3)
        top.legend(fontsize=7)
        for i, k in enumerate(ETA + NU):
            ax = fig.add_subplot(4, 5, 3 + i)
            for name, _, rows in data:
                ax.plot(col(rows, "t"), col(rows, k), color=COLORS.get(name), lw=0.9, label=name)
            unit = "m" if i < 3 else "rad" if i < 6 else "m/s" if i < 9 else "rad/s"
            ax.set_title("%s [%s]" % (k, unit))
            ax.grid(True, alpha=0.3)
            if i == 0:
                ax.legend(fontsize=7)
        # Thrust: each controller's largest |u| over its thrusters, and the limit.
        ax = fig.add_subplot(4, 5, 15)
        for name, _, rows in data:
            names = [k for k in rows[0] if k.startswith("applied_")]
            peak = [max(abs(float(r[k])) for k in names) for r in rows]
            ax.plot(col(rows, "t"), peak, color=COLORS.get(name), lw=0.8, label=name)
        ax.set_title("max |applied thrust| over thrusters [N]")
        ax.grid(True, alpha=0.3)
        for j, (name, _, rows) in enumerate(data[:5]):
            ax = fig.add_subplot(4, 5, 16 + j)
            names = [k for k in rows[0] if k.startswith("applied_")]
            for k in names:
                ax.plot(col(rows, "t"), col(rows, k), lw=0.6, label=k[len("applied_"):])
            ax.set_title("%s: thrust per thruster [N]" % name)
            ax.grid(True, alpha=0.3)
            ax.set_xlabel("t [s]")
            if j == 0:
                ax.legend(fontsize=6, ncol=2)
        fig.tight_layout(rect=(0, 0, 1, 0.97))
        fig.savefig(os.path.join(sys.argv[2], "%s-%s-%s.png" % (suite, scenario, ff)), dpi=80)
        plt.close(fig)


if __name__ == "__main__":
    main()
