#!/usr/bin/python3
"""Plot one Holdfast run from its per-step CSV (sim.csv, or `log export --csv`).

usage: plot_run.py RUN.csv SUMMARY.json OUT.png

Panels: 3D trajectory and top view, pose eta(t), velocities V(t), thrust per
thruster with its limits (commanded dashed, applied solid), the active law
with fallback markers, and the solve time. Uses Debian's python3-matplotlib.
"""
import csv
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ETA = ["x", "y", "z", "phi", "theta", "psi"]
NU = ["u", "v", "w", "p", "q", "r"]


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"plot_run.py: {path} has no rows")
    cols = {k: [] for k in rows[0].keys()}
    for r in rows:
        for k, v in r.items():
            cols[k].append(v)
    return cols


def num(vals):
    out = []
    for v in vals:
        try:
            out.append(float(v))
        except (TypeError, ValueError):
            out.append(math.nan)
    return out


def main():
    if len(sys.argv) != 4:
        raise SystemExit(__doc__)
    cols = load(sys.argv[1])
    with open(sys.argv[2]) as f:
        info = json.load(f)
    t = num(cols["t"])
    names = [k[len("cmd_"):] for k in cols if k.startswith("cmd_")]
    umax = float(info.get("u_max", 8.0))
    title = "%s  %s  %s  (%s, feedforward %s)" % (
        info.get("run_id", ""), info.get("controller", ""), info.get("scenario", ""),
        info.get("profile", ""), info.get("feedforward", ""))
    settle = info.get("settle_time_s")

    fig = plt.figure(figsize=(16, 13))
    fig.suptitle(title + ("   settled at %.2f s" % settle if settle is not None else "   did not settle"))
    ax3 = fig.add_subplot(3, 3, 1, projection="3d")
    x, y, z = num(cols["x"]), num(cols["y"]), num(cols["z"])
    ax3.plot(x, y, z, lw=1.2)
    ax3.scatter([x[0]], [y[0]], [z[0]], c="g", marker="o", label="start")
    ax3.scatter([float(cols["x_d"][-1])], [float(cols["y_d"][-1])], [float(cols["z_d"][-1])], c="r", marker="*",
                s=80, label="setpoint")
    ax3.set_xlabel("x north [m]")
    ax3.set_ylabel("y east [m]")
    ax3.set_zlabel("z down [m]")
    ax3.invert_zaxis()
    ax3.legend(loc="upper left", fontsize=7)
    ax3.set_title("trajectory")

    top = fig.add_subplot(3, 3, 2)
    top.plot(y, x, lw=1.2)
    top.plot([y[0]], [x[0]], "go")
    top.plot([float(cols["y_d"][-1])], [float(cols["x_d"][-1])], "r*", ms=10)
    top.set_xlabel("y east [m]")
    top.set_ylabel("x north [m]")
    top.set_aspect("equal", adjustable="datalim")
    top.grid(True, alpha=0.3)
    top.set_title("top view")

    pos = fig.add_subplot(3, 3, 3)
    for k in ETA[:3]:
        pos.plot(t, num(cols[k]), label=k)
    pos.set_ylabel("position [m]")
    pos.grid(True, alpha=0.3)
    pos.legend(fontsize=7)
    pos.set_title("eta: position")

    att = fig.add_subplot(3, 3, 4)
    for k in ETA[3:]:
        att.plot(t, num(cols[k]), label=k)
    att.set_ylabel("attitude [rad]")
    att.grid(True, alpha=0.3)
    att.legend(fontsize=7)
    att.set_title("eta: attitude")

    vel = fig.add_subplot(3, 3, 5)
    for k in NU[:3]:
        vel.plot(t, num(cols[k]), label=k)
    vel.set_ylabel("linear velocity [m/s]")
    vel.grid(True, alpha=0.3)
    vel.legend(fontsize=7)
    vel.set_title("V: linear")

    ang = fig.add_subplot(3, 3, 6)
    for k in NU[3:]:
        ang.plot(t, num(cols[k]), label=k)
    ang.set_ylabel("angular velocity [rad/s]")
    ang.grid(True, alpha=0.3)
    ang.legend(fontsize=7)
    ang.set_title("V: angular")

    thr = fig.add_subplot(3, 3, 7)
    for i, n in enumerate(names):
        line, = thr.plot(t, num(cols["applied_" + n]), lw=1.0, label=n)
        thr.plot(t, num(cols["cmd_" + n]), lw=0.6, ls="--", color=line.get_color())
    thr.axhline(umax, color="k", lw=0.8, ls=":")
    thr.axhline(-umax, color="k", lw=0.8, ls=":")
    thr.set_ylabel("thrust [N] (applied solid, commanded dashed)")
    thr.set_xlabel("t [s]")
    thr.grid(True, alpha=0.3)
    thr.legend(fontsize=6, ncol=2)
    thr.set_title("thrust per thruster, limits +-%.1f N" % umax)

    law = fig.add_subplot(3, 3, 8)
    laws = {"OPTIMIZER": 2, "SECONDARY": 1, "HOLD": 0}
    law.step(t, [laws.get(v, -1) for v in cols["law"]], where="post", lw=1.0)
    fb = [(tt, s) for tt, s in zip(t, cols["status"]) if s != "OK"]
    if fb and info.get("controller") in ("mpc", "lmpc", "lbmpc"):
        kinds = sorted(set(s for _, s in fb))
        for k in kinds:
            pts = [tt for tt, s in fb if s == k]
            law.plot(pts, [1.0] * len(pts), "x", ms=4, label="%s (%d)" % (k, len(pts)))
        law.legend(fontsize=7)
    law.set_yticks([0, 1, 2])
    law.set_yticklabels(["HOLD", "SECONDARY", "OPTIMIZER"])
    law.set_xlabel("t [s]")
    law.grid(True, alpha=0.3)
    law.set_title("active law, fallback markers")

    sol = fig.add_subplot(3, 3, 9)
    sol.plot(t, num(cols["solve_ms"]), lw=0.8, label="solve")
    sol.plot(t, num(cols["step_ms"]), lw=0.6, alpha=0.7, label="controller step")
    sol.set_ylabel("time [ms]")
    sol.set_xlabel("t [s]")
    sol.grid(True, alpha=0.3)
    sol.legend(fontsize=7)
    sol.set_title("solve time")

    fig.tight_layout(rect=(0, 0, 1, 0.97))
    fig.savefig(sys.argv[3], dpi=90)


if __name__ == "__main__":
    main()
