#!/usr/bin/python3
"""Does the arm64 build compute the same loop as amd64's? (issue #15)

Installs the arm64 package into the arm64 build root, runs its `holdfast sim`
there (chroot; qemu-user through binfmt_misc) and this machine's amd64
holdfast-cli on the same configuration and seed, and compares:
  - the summaries: settle time equal, IAE within 1e-6 relative;
  - the trajectories (sim.csv), column by column: the first step where they
    differ at all, and the largest difference;
and the same for `holdfast sil --duration 10` (lockstep: deterministic too)
where it can run: under qemu-user Fast DDS's UDP transport cannot set its
socket options ("set_option: Protocol not available"), discovery never
completes and the SIL stops at start-up; that case is then reported as not
run, with the reason, and does not fail the comparison. Timing under
emulation means nothing and is not reported. Writes OUT/compare.md and
OUT/compare.json; exit 0 when the summaries of the sim cases agree, 1 when
they do not.

usage: arm64-compare.py --root CHECKOUT --arm64-root DIR --arm64-bin DIR --amd64-cli FILE --out DIR [--deb FILE]
"""
import argparse
import csv
import glob
import json
import math
import os
import shutil
import subprocess
import sys

IAE_REL_TOL = 1e-6
CASES = [
    # name, holdfast arguments (the default profile and scenario, its seed;
    # sasuv6 has realistic sensors and T200 thrusters: the EKF and the
    # thruster model run too), required
    ("sim", ["sim", "--json", "--no-plot"], True),
    ("sim-ideal", ["sim", "--json", "--no-plot", "--sensors", "ideal", "--thrusters", "ideal"], True),
    ("sil", ["sil", "--duration", "10", "--json", "--no-plot"], False),
]


def log(msg):
    print("arm64-compare: " + msg, flush=True)


def run(cmd, env=None, cwd=None):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=cwd, timeout=3600)
    if r.returncode != 0:
        raise RuntimeError("%s: exit %d\n%s" % (" ".join(cmd), r.returncode, r.stderr[-3000:]))
    return r.stdout


def last_json(text):
    for line in reversed(text.strip().splitlines()):
        line = line.strip()
        if line.startswith("{"):
            return json.loads(line)
    raise RuntimeError("no JSON summary in the output:\n" + text[-2000:])


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


# Wall-clock columns: they differ between any two runs, on any machine.
TIMING_COLUMNS = {"solve_ms", "step_ms"}
# Discrete decisions of the loop: where these first differ, the trajectories
# part (an iteration more or less, or a fallback on one side only).
DECISION_COLUMNS = ("law", "status", "iterations", "mode", "vehicle_mode", "nav_health")


def compare_csv(a_path, b_path):
    ha, ra = read_csv(a_path)
    hb, rb = read_csv(b_path)
    if ha != hb:
        return {"error": "the CSV columns differ"}
    first = None
    decision = None
    worst = {}
    compared = [j for j, name in enumerate(ha) if name not in TIMING_COLUMNS]
    t_col = ha.index("t") if "t" in ha else None
    for i, (x, y) in enumerate(zip(ra, rb)):
        cols = [ha[j] for j in compared if x[j] != y[j]]
        if cols and first is None:
            first = {"row": i, "time_s": x[t_col] if t_col is not None else None, "columns": cols[:8]}
        if decision is None:
            dcols = [c for c in DECISION_COLUMNS if c in ha and x[ha.index(c)] != y[ha.index(c)]]
            if dcols:
                decision = {"row": i, "time_s": x[t_col] if t_col is not None else None,
                            "columns": {c: [x[ha.index(c)], y[ha.index(c)]] for c in dcols}}
        for j in compared:
            u, v = x[j], y[j]
            if u == v:
                continue
            try:
                d = abs(float(u) - float(v))
            except ValueError:
                continue  # a text column (law, status): counted in the decisions
            if d > worst.get(ha[j], (0.0,))[0]:
                worst[ha[j]] = (d, i)
    top = sorted(worst.items(), key=lambda kv: -kv[1][0])[:6]
    return {"rows": [len(ra), len(rb)], "first_difference": first, "first_decision_difference": decision,
            "largest": [{"column": k, "abs_diff": v[0], "row": v[1]} for k, v in top],
            "not_compared": sorted(TIMING_COLUMNS & set(ha))}


def metric(summary, *keys):
    for k in keys:
        cur = summary
        for part in k.split("."):
            if not isinstance(cur, dict) or part not in cur:
                cur = None
                break
            cur = cur[part]
        if isinstance(cur, (int, float)):
            return float(cur)
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--root", required=True)
    ap.add_argument("--arm64-root", required=True)
    ap.add_argument("--arm64-bin", required=True)
    ap.add_argument("--amd64-cli", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--deb", help="the arm64 package (default: the one in build-arm64/packages)")
    a = ap.parse_args()
    out = os.path.abspath(a.out)
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    deb = a.deb or sorted(glob.glob(os.path.join(os.path.dirname(a.arm64_bin), "packages", "holdfast_*_arm64.deb")))[-1]
    root = a.arm64_root
    mounts = []
    try:
        for fstype, target in (("proc", "proc"), ("tmpfs", "dev/shm")):
            d = os.path.join(root, target)
            os.makedirs(d, exist_ok=True)
            subprocess.run(["mount", "-t", fstype, fstype, d], check=True)
            mounts.append(d)
        shutil.copy(deb, os.path.join(root, "tmp", os.path.basename(deb)))
        log("installing %s into the arm64 root" % os.path.basename(deb))
        run(["chroot", root, "dpkg", "-i", "/tmp/" + os.path.basename(deb)])
        arch = run(["chroot", root, "sh", "-c", "uname -m; file -b /usr/lib/holdfast/holdfast-cli 2>/dev/null || true"])
        log("arm64 root: " + " / ".join(arch.split("\n")[:1]))
        results = []
        for name, args, required in CASES:
            work_amd = os.path.join(out, "amd64-" + name)
            work_arm = os.path.join(root, "tmp", "holdfast-compare-" + name)
            shutil.rmtree(work_arm, ignore_errors=True)
            os.makedirs(work_amd)
            os.makedirs(work_arm)
            log("%s: amd64" % name)
            env = dict(os.environ, HOLDFAST_RUNS_DIR=os.path.join(work_amd, "runs"))
            amd = last_json(run([a.amd64_cli] + args + ["--csv", os.path.join(work_amd, "run.csv")], env=env))
            log("%s: arm64 (qemu-user; slow)" % name)
            try:
                arm_text = run(["chroot", root, "sh", "-c", "cd /tmp/holdfast-compare-%s && holdfast %s --csv run.csv"
                                % (name, " ".join(args))], env={"PATH": "/usr/bin:/bin:/usr/sbin:/sbin", "HOME": "/root"})
            except RuntimeError as e:
                if required:
                    raise
                reason = " ".join(sorted(set(
                    l.split("msg: ", 1)[1].split("\x1b")[0].strip() for p in glob.glob(os.path.join(work_arm, "runs", "*", "*.log"))
                    for l in open(p, errors="replace") if "msg: set_option" in l)))
                why = str(e).strip().splitlines()[-1]
                log("%s: not run under qemu-user: %s%s" % (name, why, " (Fast DDS: %s)" % reason if reason else ""))
                results.append({"case": name, "args": args, "not_run": why, "dds": reason})
                shutil.rmtree(work_arm, ignore_errors=True)
                continue
            arm = last_json(arm_text)
            shutil.copy(os.path.join(work_arm, "run.csv"), os.path.join(out, "arm64-%s.csv" % name))
            shutil.copy(os.path.join(work_amd, "run.csv"), os.path.join(out, "amd64-%s.csv" % name))
            c = compare_csv(os.path.join(work_amd, "run.csv"), os.path.join(out, "arm64-%s.csv" % name))
            settle_a = metric(amd, "settle_time_s", "metrics.settle_time_s", "settling_time_s")
            settle_b = metric(arm, "settle_time_s", "metrics.settle_time_s", "settling_time_s")
            iae_a = metric(amd, "iae", "metrics.iae", "iae_total")
            iae_b = metric(arm, "iae", "metrics.iae", "iae_total")
            rel = (abs(iae_a - iae_b) / abs(iae_a)) if iae_a not in (None, 0.0) and iae_b is not None else None
            agree = (settle_a == settle_b) and rel is not None and rel <= IAE_REL_TOL
            results.append({"case": name, "args": args, "amd64": {"settle_time_s": settle_a, "iae": iae_a},
                            "arm64": {"settle_time_s": settle_b, "iae": iae_b}, "iae_rel_diff": rel,
                            "agree": agree, "trajectory": c})
            log("%s: settle %s / %s s, IAE %r / %r (rel %s): %s" % (
                name, settle_a, settle_b, iae_a, iae_b, "%.3g" % rel if rel is not None else "?",
                "agree" if agree else "DIFFER"))
            fd = c.get("first_difference")
            log("%s: trajectory %s" % (name, "bit-identical (wall-clock columns %s not compared)" % ", ".join(c["not_compared"])
                if fd is None else "first differs at row %d (t = %s s) in %s; largest %s" % (
                    fd["row"], fd["time_s"], ", ".join(fd["columns"]),
                    "; ".join("%s %.3g at row %d" % (l["column"], l["abs_diff"], l["row"]) for l in c["largest"][:3]))))
            dd = c.get("first_decision_difference")
            if dd is not None:
                log("%s: the loop's decisions first differ at row %d (t = %s s): %s" % (
                    name, dd["row"], dd["time_s"], ", ".join("%s %s / %s" % (k, v[0], v[1]) for k, v in dd["columns"].items())))
            shutil.rmtree(work_arm, ignore_errors=True)
    finally:
        subprocess.run(["chroot", root, "dpkg", "--purge", "holdfast"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for d in reversed(mounts):
            subprocess.run(["umount", "-l", d])
    with open(os.path.join(out, "compare.json"), "w") as f:
        json.dump(results, f, indent=1)
    lines = ["# arm64 against amd64: the same loop?", "",
             "Wall-clock columns (%s) are not compared." % ", ".join(sorted(TIMING_COLUMNS)), "",
             "| case | settle amd64 / arm64 (s) | IAE amd64 | IAE arm64 | IAE rel. diff | trajectory |",
             "|---|---|---|---|---|---|"]
    for r in results:
        if "not_run" in r:
            lines.append("| %s | not run under qemu-user: %s | | | | %s |" % (r["case"], r["not_run"], r["dds"]))
            continue
        fd = r["trajectory"].get("first_difference")
        dd = r["trajectory"].get("first_decision_difference")
        traj = "bit-identical" if fd is None else "first differs at row %d (t = %s s); decisions %s; largest %s" % (
            fd["row"], fd["time_s"],
            "the same" if dd is None else "first differ at row %d" % dd["row"],
            ", ".join("%s %.2g" % (l["column"], l["abs_diff"]) for l in r["trajectory"]["largest"][:3]))
        lines.append("| %s | %s / %s | %r | %r | %s | %s |" % (
            r["case"], r["amd64"]["settle_time_s"], r["arm64"]["settle_time_s"], r["amd64"]["iae"], r["arm64"]["iae"],
            "%.3g" % r["iae_rel_diff"] if r["iae_rel_diff"] is not None else "?", traj))
    open(os.path.join(out, "compare.md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0 if all(r.get("agree", "not_run" in r) for r in results) else 1


if __name__ == "__main__":
    try:
        sys.exit(main())
    except (RuntimeError, subprocess.TimeoutExpired) as e:
        log("FAILED: %s" % e)
        sys.exit(1)
