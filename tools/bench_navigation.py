#!/usr/bin/python3
"""`tools/holdfast bench navigation`: issue #11's station-keeping targets on
the realistic sensors and T200 thrusters, and the navigator's cost.

  * `holdfast-cli sim` (in process: the same loop as sil, equal to it step
    for step) for 300 s, nominal and moderate, LBMPC and PID (the thrust
    variation reference), seeds 1..5: every figure per run, then the worst
    over the seeds against its target;
  * a 10 s DVL outage from t = 20 s (fix still present), seeds 1..5;
  * the heavy scenario's settling, seeds 1..5;
  * holdfast_bench --benchmark_filter=Navigator: the filter's cost per IMU
    sample (Google Benchmark);
and writes the `navigation` section of bench/results.md.

usage: bench_navigation.py ROOT BIN_DIR [SECONDS] [SEEDS]
"""
import json
import os
import subprocess
import sys
import tempfile


def sim(bin_dir, runs, args):
    env = dict(os.environ, HOLDFAST_RUNS_DIR=runs)
    out = subprocess.run([os.path.join(bin_dir, "holdfast-cli"), "sim", "--no-plot", "--json"] + args,
                         capture_output=True, text=True, env=env)
    if out.returncode != 0:
        sys.stderr.write(out.stderr[-2000:])
        raise SystemExit("bench_navigation.py: holdfast sim %s exited %d" % (" ".join(args), out.returncode))
    return json.loads(out.stdout)


def worst(vals, key=max):
    vals = [v for v in vals if v is not None]
    return key(vals) if vals else None


def main():
    root, bin_dir = sys.argv[1], sys.argv[2]
    seconds = sys.argv[3] if len(sys.argv) > 3 else "300"
    seeds = range(1, 1 + int(sys.argv[4] if len(sys.argv) > 4 else "5"))
    f = {}
    met = {}
    with tempfile.TemporaryDirectory() as runs:
        for sc in ("nominal", "moderate"):
            rows = []
            for seed in seeds:
                lb = sim(bin_dir, runs, ["--scenario", sc, "--duration", seconds, "--seed", str(seed)])
                pid = sim(bin_dir, runs, ["--scenario", sc, "--duration", seconds, "--seed", str(seed), "--controller", "pid"])
                rows.append((lb, pid))
                p = "%s seed %d: " % (sc, seed)
                for k in ("hold_err_h_p95_m", "nav_err_h_p95_m", "hold_err_depth_p95_m", "hold_err_heading_p95_rad",
                          "nav_nees_mean", "nav_within_3sigma_frac", "nav_outliers_rejected", "thrust_tv_per_s",
                          "settle_time_s"):
                    f[p + k] = lb[k]
                f[p + "PID thrust_tv_per_s"] = pid["thrust_tv_per_s"]
            h = worst([r[0]["hold_err_h_p95_m"] for r in rows])
            margin = worst([r[0]["hold_err_h_p95_m"] - r[0]["nav_err_h_p95_m"] for r in rows])
            d = worst([r[0]["hold_err_depth_p95_m"] for r in rows])
            psi = worst([r[0]["hold_err_heading_p95_rad"] for r in rows])
            nees_lo = worst([r[0]["nav_nees_mean"] for r in rows], min)
            nees_hi = worst([r[0]["nav_nees_mean"] for r in rows])
            dim = rows[0][0]["nav_nees_dim"]
            s3 = worst([r[0]["nav_within_3sigma_frac"] for r in rows], min)
            tv = worst([r[0]["thrust_tv_per_s"] / r[1]["thrust_tv_per_s"] for r in rows])
            settled = sum(1 for r in rows if r[0]["settle_time_s"] is not None)
            f["%s, worst of %d seeds: hold_err_h_p95_m (target <= 0.5)" % (sc, len(rows))] = h
            f["%s, worst: hold_err_h_p95_m - nav_err_h_p95_m (target <= 0.05)" % sc] = margin
            f["%s, worst: hold_err_depth_p95_m (target <= 0.03)" % sc] = d
            f["%s, worst: hold_err_heading_p95_rad (target <= 0.05)" % sc] = psi
            f["%s, range: nav_nees_mean (target %g..%g, dim %d)" % (sc, dim / 2, 2 * dim, dim)] = "%.3f .. %.3f" % (nees_lo, nees_hi)
            f["%s, worst: nav_within_3sigma_frac (target >= 0.95)" % sc] = s3
            f["%s, worst: LBMPC / PID thrust_tv_per_s (target <= 3)" % sc] = tv
            f["%s: runs that settled within 0.25 m, 0.1 rad (target: all)" % sc] = "%d of %d" % (settled, len(rows))
            met[sc] = {"hold": h <= 0.5, "margin": margin <= 0.05, "depth": d <= 0.03, "heading": psi <= 0.05,
                       "nees": dim / 2 <= nees_lo and nees_hi <= 2 * dim, "3sigma": s3 >= 0.95, "tv": tv <= 3,
                       "settled": settled == len(rows)}
        outage = [sim(bin_dir, runs, ["--duration", "60", "--seed", str(s), "--inject", "dvl@20+10"]) for s in seeds]
        f["DVL outage 20..30 s, worst of %d seeds: inject_max_err_h_m (target <= 1.0)" % len(outage)] = worst(
            [o["inject_max_err_h_m"] for o in outage])
        rec = [o["inject_recovery_s"] for o in outage]
        f["DVL outage, worst: inject_recovery_s (target <= 10; null: never)"] = None if None in rec else max(rec)
        heavy = [sim(bin_dir, runs, ["--scenario", "heavy", "--duration", seconds, "--seed", str(s)]) for s in seeds]
        f["heavy: runs that settled within 0.25 m, 0.1 rad (target: all)"] = "%d of %d" % (
            sum(1 for h in heavy if h["settle_time_s"] is not None), len(heavy))
        f["heavy, worst: hold_err_h_p95_m"] = worst([h["hold_err_h_p95_m"] for h in heavy])
    bench = os.path.join(tempfile.gettempdir(), "holdfast-bench-nav.json")
    subprocess.run([os.path.join(bin_dir, "holdfast_bench"), "--benchmark_filter=Navigator",
                    "--benchmark_out=" + bench, "--benchmark_out_format=json"], check=True, capture_output=True)
    with open(bench) as fh:
        b = json.load(fh)
    for x in b["benchmarks"]:
        for k in ("per_imu_p50_us", "per_imu_p99_us", "per_imu_max_us", "late_fix_step_p99_us"):
            if k in x:
                f["navigator (%s): %s" % (x["name"].replace("/iterations:1", ""), k)] = x[k]
    f["navigator: target per IMU sample p99 [us]"] = 50
    out = os.path.join(tempfile.gettempdir(), "holdfast-bench-navigation.json")
    with open(out, "w") as fh:
        json.dump(f, fh)
    missed = ["%s %s" % (sc, k) for sc, m in met.items() for k, ok in m.items() if not ok]
    note = ("`holdfast sim` (the same loop as `sil`, equal to it step for step) with sasuv6's realistic sensors and T200 "
            "thrusters, LBMPC, %s s per run, seeds %s; the hold window is t >= 20 s; NEES over (x, y, z, psi). Targets "
            "of issue #11; missed: %s. The navigator's cost: one control step's frame (4 IMU samples, attitude, depth, "
            "DVL, fixes, late fixes replayed) over 60 s of a recorded rollout, divided by its IMU samples."
            % (seconds, ", ".join(map(str, seeds)), ", ".join(missed) if missed else "none"))
    subprocess.run(["/usr/bin/python3", os.path.join(root, "tools", "bench_report.py"), os.path.join(root, "bench", "results.md"),
                    "navigation", "Navigation and station keeping (tools/holdfast bench navigation)", out, note], check=True)


if __name__ == "__main__":
    main()
