#!/usr/bin/python3
"""Does the arm64 build compute the same loop as amd64's? (issue #15)

Installs the arm64 package into the arm64 build root, runs its `holdfast sim`
there (chroot; qemu-user through binfmt_misc) and this machine's amd64
holdfast-cli on the same configuration and seed, and compares:
  - the summaries: settle time equal, IAE within 1e-6 relative;
  - the trajectories (sim.csv), column by column: the first step where they
    differ at all, and the largest difference;
and the same for `holdfast sil --duration 10` (lockstep: deterministic too).
Timing under emulation means nothing and is not reported. Writes
OUT/compare.md and OUT/compare.json; exit 0 when the summaries agree, 1 when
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
    # name, holdfast arguments (the default profile and scenario, its seed)
    ("sim", ["sim", "--json", "--no-plot"]),
    ("sim-realistic", ["sim", "--json", "--no-plot", "--sensors", "realistic"]),
    ("sil", ["sil", "--duration", "10", "--json", "--no-plot"]),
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


def compare_csv(a_path, b_path):
    ha, ra = read_csv(a_path)
    hb, rb = read_csv(b_path)
    if ha != hb:
        return {"error": "the CSV columns differ"}
    first = None
    worst = {}
    for i, (x, y) in enumerate(zip(ra, rb)):
        if x != y and first is None:
            cols = [ha[j] for j in range(len(x)) if x[j] != y[j]]
            first = {"row": i, "time_s": x[ha.index("t")] if "t" in ha else None, "columns": cols[:8]}
        for j, (u, v) in enumerate(zip(x, y)):
            if u == v:
                continue
            try:
                d = abs(float(u) - float(v))
            except ValueError:
                d = float("inf")
            if d > worst.get(ha[j], (0.0,))[0]:
                worst[ha[j]] = (d, i)
    top = sorted(worst.items(), key=lambda kv: -kv[1][0])[:6]
    return {"rows": [len(ra), len(rb)], "first_difference": first,
            "largest": [{"column": k, "abs_diff": v[0], "row": v[1]} for k, v in top]}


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
        for name, args in CASES:
            work_amd = os.path.join(out, "amd64-" + name)
            work_arm = os.path.join(root, "tmp", "holdfast-compare-" + name)
            shutil.rmtree(work_arm, ignore_errors=True)
            os.makedirs(work_amd)
            os.makedirs(work_arm)
            log("%s: amd64" % name)
            env = dict(os.environ, HOLDFAST_RUNS_DIR=os.path.join(work_amd, "runs"))
            amd = last_json(run([a.amd64_cli] + args + ["--csv", os.path.join(work_amd, "run.csv")], env=env))
            log("%s: arm64 (qemu-user; slow)" % name)
            arm_text = run(["chroot", root, "sh", "-c", "cd /tmp/holdfast-compare-%s && holdfast %s --csv run.csv"
                            % (name, " ".join(args))], env={"PATH": "/usr/bin:/bin:/usr/sbin:/sbin", "HOME": "/root"})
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
            log("%s: trajectory %s" % (name, "bit-identical" if fd is None else
                "first differs at row %d (t = %s s) in %s; largest %s" % (
                    fd["row"], fd["time_s"], ", ".join(fd["columns"]),
                    "; ".join("%s %.3g at row %d" % (l["column"], l["abs_diff"], l["row"]) for l in c["largest"][:3]))))
            shutil.rmtree(work_arm, ignore_errors=True)
    finally:
        subprocess.run(["chroot", root, "dpkg", "--purge", "holdfast"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for d in reversed(mounts):
            subprocess.run(["umount", "-l", d])
    with open(os.path.join(out, "compare.json"), "w") as f:
        json.dump(results, f, indent=1)
    lines = ["# arm64 against amd64: the same loop?", "",
             "| case | settle amd64 / arm64 (s) | IAE amd64 | IAE arm64 | IAE rel. diff | trajectory |",
             "|---|---|---|---|---|---|"]
    for r in results:
        fd = r["trajectory"].get("first_difference")
        traj = "bit-identical" if fd is None else "first differs at row %d (t = %s s); largest %s" % (
            fd["row"], fd["time_s"], ", ".join("%s %.2g" % (l["column"], l["abs_diff"]) for l in r["trajectory"]["largest"][:3]))
        lines.append("| %s | %s / %s | %r | %r | %s | %s |" % (
            r["case"], r["amd64"]["settle_time_s"], r["arm64"]["settle_time_s"], r["amd64"]["iae"], r["arm64"]["iae"],
            "%.3g" % r["iae_rel_diff"] if r["iae_rel_diff"] is not None else "?", traj))
    open(os.path.join(out, "compare.md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0 if all(r["agree"] for r in results) else 1


if __name__ == "__main__":
    try:
        sys.exit(main())
    except (RuntimeError, subprocess.TimeoutExpired) as e:
        log("FAILED: %s" % e)
        sys.exit(1)
