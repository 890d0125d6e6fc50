#!/usr/bin/python3
"""BareBus.EveryHopOfEveryStepIsAnsweredAndTimed (issue #14): the bare bus
of `tools/holdfast bench sil` (tests/bench/bus_main.cpp, tools/bench_bus.py)
runs its seven processes through 50 lockstep steps and 50 real-time steps,
answers every step, and times every hop of every step where it arrives.

usage: bare_bus_test.py ROOT BIN_DIR
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import bench_bus  # noqa: E402

HOPS = ["plant->disturbance", "plant->navigator", "navigator->controller", "controller->allocator",
        "allocator->plant", "disturbance->plant"]


def main():
    root, bin_dir = sys.argv[1], sys.argv[2]
    failed = []
    for mode in ("lockstep", "realtime"):
        d = bench_bus.bare_bus(bin_dir, os.path.join(root, "deploy", "dds", "sil.xml"), mode, 50)
        print("%s: %d steps, %s us per step, state->actuator %s" % (mode, d["steps"], d["step_us"], d["state->actuator"]))
        if d["steps"] != 50:
            failed.append("%s: %d steps run, not 50" % (mode, d["steps"]))
        if mode == "lockstep" and d["unanswered"] != 0:
            failed.append("lockstep: %d states unanswered" % d["unanswered"])
        for h in HOPS + ["state->actuator"]:
            v = d.get(h)
            # Real time is best effort: a sample may be lost, never invented.
            lo = 50 if mode == "lockstep" else 40
            # The mean too (set against Holdfast's mean segments), reported
            # and positive.
            if (v is None or not lo <= v["n"] <= 50 or not 0 < v["p50_us"] <= v["p99_us"] or
                    not 0 < v.get("mean_us", 0)):
                failed.append("%s: hop %s: %s" % (mode, h, v))
    for f in failed:
        print("FAILED: " + f)
    print("PASSED" if not failed else "FAILED")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
