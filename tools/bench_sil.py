#!/usr/bin/python3
"""`tools/holdfast bench sil`: the distributed SIL's speed and latency.

Runs, with the built binaries:
  * lockstep `holdfast sil --no-plot --json` (nominal LBMPC, 60 s simulated):
    the stepping's realtime_factor and the whole command's wall time;
  * `holdfast sil --realtime --duration 60` twice, with normal scheduling and
    with --rt-priority 20 (when allowed): state -> actuator command latency,
    p50 / p99, measured by the plant;
and writes the `sil` section of bench/results.md.

usage: bench_sil.py ROOT BIN_DIR
"""
import json
import os
import subprocess
import sys
import tempfile
import time


def sil(bin_dir, runs, args):
    env = dict(os.environ, HOLDFAST_RUNS_DIR=runs)
    t0 = time.monotonic()
    out = subprocess.run([os.path.join(bin_dir, "holdfast-cli"), "sil", "--no-plot", "--json"] + args,
                         capture_output=True, text=True, env=env)
    wall = time.monotonic() - t0
    if out.returncode != 0:
        sys.stderr.write(out.stderr[-2000:])
        raise SystemExit("bench_sil.py: holdfast sil %s exited %d" % (" ".join(args), out.returncode))
    return json.loads(out.stdout), wall


def main():
    root, bin_dir = sys.argv[1], sys.argv[2]
    figures = {}
    with tempfile.TemporaryDirectory() as runs:
        for i in range(3):
            d, wall = sil(bin_dir, runs, [])
            figures["lockstep run %d: realtime_factor (stepping)" % (i + 1)] = d["realtime_factor"]
            figures["lockstep run %d: whole command, start to exit [s]" % (i + 1)] = wall
            figures["lockstep run %d: settle_time_s" % (i + 1)] = d["settle_time_s"]
        figures["lockstep: simulated time [s]"] = d["sim_s"]
        figures["lockstep: target, whole command at most a fifth of simulated [s]"] = d["sim_s"] / 5
        d, _ = sil(bin_dir, runs, ["--realtime", "--duration", "60"])
        figures["realtime, normal scheduling: latency p50 [ms]"] = d["latency_ms_p50"]
        figures["realtime, normal scheduling: latency p99 [ms]"] = d["latency_ms_p99"]
        figures["realtime, normal scheduling: deadline misses"] = d["deadline_misses"]
        figures["realtime, normal scheduling: late commands"] = d["dds"]["late_commands"]
        if os.geteuid() == 0:
            d, _ = sil(bin_dir, runs, ["--realtime", "--duration", "60", "--rt-priority", "20"])
            figures["realtime, SCHED_FIFO 20: latency p50 [ms]"] = d["latency_ms_p50"]
            figures["realtime, SCHED_FIFO 20: latency p99 [ms]"] = d["latency_ms_p99"]
            figures["realtime, SCHED_FIFO 20: deadline misses"] = d["deadline_misses"]
            figures["realtime, SCHED_FIFO 20: late commands"] = d["dds"]["late_commands"]
        d, _ = sil(bin_dir, runs, ["--realtime", "--duration", "60", "--controller", "pid"])
        figures["realtime, PID (no solve), normal scheduling: latency p50 [ms]"] = d["latency_ms_p50"]
        figures["realtime, PID (no solve), normal scheduling: latency p99 [ms]"] = d["latency_ms_p99"]
    out = os.path.join(tempfile.gettempdir(), "holdfast-bench-sil.json")
    with open(out, "w") as f:
        json.dump(figures, f)
    note = ("Five processes plus the supervisor on this machine, Fast DDS 2.9.1 shared memory (deploy/dds/sil.xml), "
            "nominal scenario, LBMPC unless noted. Latency: from the plant publishing a state to the plant "
            "receiving the actuator command for it, over the 60 s run (3000 samples), including the solve. "
            "Targets: realtime_factor >= 10, whole command <= a fifth of the simulated time, latency p99 <= 2 ms.")
    subprocess.run(["/usr/bin/python3", os.path.join(root, "tools", "bench_report.py"), os.path.join(root, "bench", "results.md"),
                    "sil", "Distributed SIL: speed and latency (tools/holdfast bench sil)", out, note], check=True)


if __name__ == "__main__":
    main()
