#!/usr/bin/python3
"""Plot one Holdfast run from its per-step CSV (sim.csv, or `log export --csv`).

usage: plot_run.py RUN.csv SUMMARY.json OUT.png

Panels: 3D trajectory and top view, pose eta(t), velocities V(t), thrust per
thruster with its limits (commanded dashed, applied solid), the active law
with fallback markers, and the solve time; with sensors "realistic" a fourth
row: the estimate against the truth (top view of the hold), the navigation
error with the filter's 3-sigma, and the heading, with injected faults
shaded. Uses Debian's python3-matplotlib.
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
    umin = float(info.get("u_min", -umax))
    title = "%s  %s  %s  (%s, feedforward %s)" % (
        info.get("run_id", ""), info.get("controller", ""), info.get("scenario", ""),
        info.get("profile", ""), info.get("feedforward", ""))
    settle = info.get("settle_time_s")

    realistic = info.get("sensors") == "realistic" and "est_x" in cols
    rows = 4 if realistic else 3
    fig = plt.figure(figsize=(16, 13 if rows == 3 else 17))
    fig.suptitle(title + ("   settled at %.2f s" % settle if settle is not None else "   did not settle"))
    ax3 = fig.add_subplot(rows, 3, 1, projection="3d")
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

    top = fig.add_subplot(rows, 3, 2)
    top.plot(y, x, lw=1.2)
    top.plot([y[0]], [x[0]], "go")
    top.plot([float(cols["y_d"][-1])], [float(cols["x_d"][-1])], "r*", ms=10)
    top.set_xlabel("y east [m]")
    top.set_ylabel("x north [m]")
    top.set_aspect("equal", adjustable="datalim")
    top.grid(True, alpha=0.3)
    top.set_title("top view")

    pos = fig.add_subplot(rows, 3, 3)
    for k in ETA[:3]:
        pos.plot(t, num(cols[k]), label=k)
    pos.set_ylabel("position [m]")
    pos.grid(True, alpha=0.3)
    pos.legend(fontsize=7)
    pos.set_title("eta: position")

    att = fig.add_subplot(rows, 3, 4)
    for k in ETA[3:]:
        att.plot(t, num(cols[k]), label=k)
    att.set_ylabel("attitude [rad]")
    att.grid(True, alpha=0.3)
    att.legend(fontsize=7)
    att.set_title("eta: attitude")

    vel = fig.add_subplot(rows, 3, 5)
    for k in NU[:3]:
        vel.plot(t, num(cols[k]), label=k)
    vel.set_ylabel("linear velocity [m/s]")
    vel.grid(True, alpha=0.3)
    vel.legend(fontsize=7)
    vel.set_title("V: linear")

    ang = fig.add_subplot(rows, 3, 6)
    for k in NU[3:]:
        ang.plot(t, num(cols[k]), label=k)
    ang.set_ylabel("angular velocity [rad/s]")
    ang.grid(True, alpha=0.3)
    ang.legend(fontsize=7)
    ang.set_title("V: angular")

    thr = fig.add_subplot(rows, 3, 7)
    for i, n in enumerate(names):
        line, = thr.plot(t, num(cols["applied_" + n]), lw=1.0, label=n)
        thr.plot(t, num(cols["cmd_" + n]), lw=0.6, ls="--", color=line.get_color())
    thr.axhline(umax, color="k", lw=0.8, ls=":")
    thr.axhline(umin, color="k", lw=0.8, ls=":")
    thr.set_ylabel("thrust [N] (applied solid, commanded dashed)")
    thr.set_xlabel("t [s]")
    thr.grid(True, alpha=0.3)
    thr.legend(fontsize=6, ncol=2)
    thr.set_title("thrust per thruster, limits %.1f / +%.1f N" % (umin, umax))

    law = fig.add_subplot(rows, 3, 8)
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

    sol = fig.add_subplot(rows, 3, 9)
    sol.plot(t, num(cols["solve_ms"]), lw=0.8, label="solve")
    sol.plot(t, num(cols["step_ms"]), lw=0.6, alpha=0.7, label="controller step")
    sol.set_ylabel("time [ms]")
    sol.set_xlabel("t [s]")
    sol.grid(True, alpha=0.3)
    sol.legend(fontsize=7)
    sol.set_title("solve time")

    if realistic:
        windows = []
        for text in info.get("injections", []):
            try:
                kind, when = text.split("@", 1)
                start, _, dur = when.partition("+")
                windows.append((kind, float(start), float(start) + float(dur) if dur else t[-1]))
            except ValueError:
                pass
        ex, ey, ez, epsi = num(cols["est_x"]), num(cols["est_y"]), num(cols["est_z"]), num(cols["est_psi"])
        valid = [h != "0" for h in cols.get("nav_health", ["1"] * len(t))]
        hold = [i for i, tt in enumerate(t) if tt >= 20.0 and valid[i]] or [i for i in range(len(t)) if valid[i]]
        tv = fig.add_subplot(rows, 3, 10)
        tv.plot([y[i] for i in hold], [x[i] for i in hold], lw=0.8, label="truth")
        tv.plot([ey[i] for i in hold], [ex[i] for i in hold], lw=0.8, alpha=0.8, label="estimate")
        tv.plot([float(cols["y_d"][-1])], [float(cols["x_d"][-1])], "r*", ms=10, label="setpoint")
        tv.set_xlabel("y east [m]")
        tv.set_ylabel("x north [m]")
        tv.set_aspect("equal", adjustable="datalim")
        tv.grid(True, alpha=0.3)
        tv.legend(fontsize=7)
        tv.set_title("hold (t >= 20 s): estimate against truth")

        ne = fig.add_subplot(rows, 3, 11)
        eh = [math.hypot(x[i] - ex[i], y[i] - ey[i]) if valid[i] else math.nan for i in range(len(t))]
        ed = [abs(z[i] - ez[i]) if valid[i] else math.nan for i in range(len(t))]
        sig = [3.0 * v if valid[i] else math.nan for i, v in enumerate(num(cols.get("nav_sigma_h", ["nan"] * len(t))))]
        ne.plot(t, eh, lw=0.7, label="horizontal |truth - estimate|")
        ne.plot(t, sig, lw=0.8, ls="--", label="3 sigma (the filter's)")
        ne.plot(t, ed, lw=0.7, label="depth |truth - estimate|")
        for kind, a, b in windows:
            ne.axvspan(a, b, color="orange", alpha=0.2, label="inject " + kind)
        ne.set_ylabel("navigation error [m]")
        ne.set_xlabel("t [s]")
        ne.grid(True, alpha=0.3)
        ne.legend(fontsize=6)
        ne.set_title("navigation error")

        hd = fig.add_subplot(rows, 3, 12)
        hd.plot(t, num(cols["psi"]), lw=0.8, label="psi truth")
        hd.plot(t, [epsi[i] if valid[i] else math.nan for i in range(len(t))], lw=0.8, alpha=0.8, label="psi estimate")
        for kind, a, b in windows:
            hd.axvspan(a, b, color="orange", alpha=0.2)
        hd.set_ylabel("heading [rad]")
        hd.set_xlabel("t [s]")
        hd.grid(True, alpha=0.3)
        hd.legend(fontsize=7)
        hd.set_title("heading: estimate against truth")

    # Issue #12: the vehicle's events (mode changes, failsafes, refusals,
    # injections) as vertical lines on the time plots, labelled on the pose.
    colours = {"failsafe": "red", "mode": "dimgray", "refusal": "purple", "inject": "orange"}
    for e in info.get("events", []):
        c = colours.get(e.get("kind"), "black")
        for ax in (pos, thr, law):
            ax.axvline(e["t_s"], color=c, lw=0.8, ls=":", alpha=0.8)
        if e.get("kind") in ("failsafe", "mode", "refusal"):
            pos.annotate(e.get("detail", "")[:28], (e["t_s"], 1.0), xycoords=("data", "axes fraction"),
                         rotation=90, fontsize=6, color=c, va="top", ha="right")
    if info.get("vehicle_mode_final"):
        law.set_title(law.get_title() + "; vehicle mode at the end: " + info["vehicle_mode_final"], fontsize=8)

    fig.tight_layout(rect=(0, 0, 1, 0.97))
    fig.savefig(sys.argv[3], dpi=90)


if __name__ == "__main__":
    main()
