#!/usr/bin/env python3
"""tools/holdfast bench instructions: the instructions each LBMPC solve
executes, counted by callgrind (Debian valgrind), on the same replays as the
controllers part (BM_LbmpcSolve*Warm: the recorded transient's states, the
shifted previous plan as the warm start).

Solve times on a shared 2-core VM move by 1.5-2x from one hour to the next
with the machine (issue #14: IPOPT's unchanged N = 5 p50 262.5 -> 390.2 ms
between two runs), which hides a 10 % change of the code. The count of
instructions does not depend on the machine's load: two runs of the same
binary (ddcf52c, 2026-12-22) gave the same counts to the instruction. holdfast_bench
switches callgrind's collection on only around each replayed solve
(CALLGRIND_TOGGLE_COLLECT; the closed-loop run that records the states is
not counted), and this script runs each benchmark in its own valgrind
process, so each total covers one benchmark's solves.

The baseline in the same run is TinySolver's dense step at N = 5
(BM_LbmpcSolveTinyWarm/5), which takes the same iterates as the Riccati step:
the ratio per solve is the ratio of the work per iteration.

usage: bench_instructions.py ROOT BIN
"""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

import bench_report

BENCHMARKS = [
    ("BM_LbmpcSolveWarm/5", "Riccati step (default), N = 5"),
    ("BM_LbmpcSolveWarm/20", "Riccati step (default), N = 20"),
    ("BM_LbmpcSolveWarm/40", "Riccati step (default), N = 40"),
    ("BM_LbmpcSolveQpWarm/5", "constrained step (riccati_qp), N = 5"),
    ("BM_LbmpcSolveQpWarm/20", "constrained step (riccati_qp), N = 20"),
    ("BM_LbmpcSolveTinyWarm/5", "TinySolver's dense step (baseline), N = 5"),
    # The default job's solve (T200 lag in the plan, nz = 18; Y = 3; riccati_qp) on the
    # true states of its own closed loop: what replay and the lockstep SIL spend their time on.
    ("BM_DefaultJobSolveWarm/5", "the default job's solve (lag, Y = 3, riccati_qp), N = 5"),
]


def count(bench_bin, name, work):
    """Runs one benchmark under callgrind: (instructions, its JSON counters)."""
    out = os.path.join(work, "callgrind.out")
    js = os.path.join(work, "bench.json")
    for f in (out, js):
        if os.path.exists(f):
            os.remove(f)
    cmd = ["valgrind", "--tool=callgrind", "--collect-atstart=no", "--callgrind-out-file=" + out,
           bench_bin, "--benchmark_filter=^" + re.escape(name) + "/", "--benchmark_out=" + js,
           "--benchmark_out_format=json"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit("bench instructions: %s failed (exit %d):\n%s" % (" ".join(cmd), r.returncode,
                                                                           r.stderr[-2000:]))
    total = None
    with open(out) as f:
        for line in f:
            m = re.match(r"^(?:totals|summary):\s+(\d+)", line)
            if m:
                total = int(m.group(1))
                break
    if total is None:
        raise SystemExit("bench instructions: %s: no totals line in %s" % (name, out))
    with open(js) as f:
        data = json.load(f)
    runs = [b for b in data.get("benchmarks", []) if b.get("name", "").startswith(name + "/")]
    if len(runs) != 1:
        raise SystemExit("bench instructions: %s: expected one benchmark in %s, found %d" % (name, js, len(runs)))
    return total, runs[0]


def main():
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    root, bindir = sys.argv[1:3]
    bench_bin = os.path.join(bindir, "holdfast_bench")
    if shutil.which("valgrind") is None:
        raise SystemExit("bench instructions: valgrind is not installed: apt-get install valgrind "
                         "(or tools/holdfast setup)")
    figures = {}
    per_solve = {}
    t_start = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="holdfast-instructions-") as work:
        for name, label in BENCHMARKS:
            t0 = time.monotonic()
            total, b = count(bench_bin, name, work)
            solves = float(b["solves"])
            iters = float(b["iters_mean"])
            if total == 0 or solves == 0:
                raise SystemExit("bench instructions: %s counted no instructions: was holdfast_bench built "
                                 "with valgrind/callgrind.h (HOLDFAST_HAVE_CALLGRIND)?" % name)
            per_solve[name] = total / solves
            figures["instructions: %s: %s: per solve" % (name, label)] = "%.0f" % (total / solves)
            figures["instructions: %s: per iteration" % name] = "%.0f" % (total / (solves * iters))
            figures["instructions: %s: solves, iterations (mean), cost (mean)" % name] = "%d, %.4f, %.1f" % (
                solves, iters, float(b["cost_mean"]))
            print("bench instructions: %s: %.4g per solve (%.0f s)" % (name, total / solves, time.monotonic() - t0),
                  file=sys.stderr)
    base = per_solve["BM_LbmpcSolveTinyWarm/5"]
    figures["instructions: Riccati step / TinySolver's step, N = 5, per solve (same iterates)"] = "%.3f" % (
        per_solve["BM_LbmpcSolveWarm/5"] / base)
    figures["instructions: riccati_qp / Riccati step, N = 5, per solve"] = "%.3f" % (
        per_solve["BM_LbmpcSolveQpWarm/5"] / per_solve["BM_LbmpcSolveWarm/5"])
    figures["instructions: Riccati step, N = 20 / N = 5, per solve"] = "%.3f" % (
        per_solve["BM_LbmpcSolveWarm/20"] / per_solve["BM_LbmpcSolveWarm/5"])
    figures["instructions: Riccati step, N = 40 / N = 20, per solve"] = "%.3f" % (
        per_solve["BM_LbmpcSolveWarm/40"] / per_solve["BM_LbmpcSolveWarm/20"])
    note = ("Instructions executed inside Mpc::solve per replayed solve, counted by callgrind (valgrind "
            "--tool=callgrind --collect-atstart=no; holdfast_bench switches the counting on only around each "
            "solve of the replay, not for the closed-loop run that records the states), one valgrind process "
            "per benchmark. The replays are the controllers part's (same states, same warm starts), so the "
            "iterations and mean cost must equal that part's. Unlike the solve times, the counts do not depend "
            "on the machine's load; they do depend on the compiler, its flags and the libraries' versions "
            "(Debian 12's g++ 12, Release, Eigen scalar) and on the CPU version the solver runs: valgrind offers "
            "AVX2 but not AVX-512, so callgrind counts the AVX2 version of the solver's hot functions "
            "(common/util/vector_clones.h; before 2026-12-23 evening there was one version, SSE2). Baseline in the same run: TinySolver's dense step, "
            "which takes the same iterates. Took %.0f s." % (time.monotonic() - t_start))
    bench_report.write_section(os.path.join(root, "bench", "results.md"), "instructions",
                               "Controllers: instructions per solve (tools/holdfast bench instructions)", figures,
                               note)


if __name__ == "__main__":
    main()
