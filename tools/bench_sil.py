#!/usr/bin/python3
"""`tools/holdfast bench sil`: the distributed SIL's speed and latency, against
the bare bus measured in the same run (issue #14, part 1).

Runs, with the built binaries:
  * the bare bus (holdfast_bench_bus through tools/bench_bus.py): the SIL's
    seven participants, topics, types, QoS profiles and per-step samples with
    no compute, each answer written from the listener callback; lockstep
    (3000 steps, three runs unpinned, three pinned as `sil --pin auto` pins
    the services, and once with Fast DDS data-sharing on) and real time (50 Hz,
    3000 steps, normal scheduling and SCHED_FIFO 20, unpinned and pinned);
  * `holdfast sim` three times: the in-process compute per step;
  * in each lockstep round, a short bare bus run (500 steps, pinned as the
    round's last) and a short sil (10 s): each process's CPU per step, the
    difference of its CPU time between the long and the short run;
  * lockstep `holdfast sil --no-plot --json` three times (nominal LBMPC, 60 s),
    and three times with --pin off (the services unpinned, as before);
  * `holdfast sil --realtime --duration 60` with normal scheduling and with
    --rt-priority 20 (when allowed), each with LBMPC and with PID (no solve:
    what the solve adds to the latency's tail under the same scheduling), in
    three rounds of bare bus, LBMPC and PID (HOLDFAST_BENCH_SIL_ROUNDS), each
    round's p99 against its own bare bus, the verdict on the median;
and writes the `sil` section of bench/results.md: the lockstep floor (the
bare bus plus the in-process compute), Holdfast against it, and Holdfast's
state -> actuator latency as a ratio of the bare bus's.

usage: bench_sil.py ROOT BIN_DIR
"""
import json
import os
from statistics import median
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bench_bus  # noqa: E402

STEPS = 3000  # 60 s at 50 Hz, as the sil runs


def rounds_from_environment():
    """Rounds of the real-time cases: HOLDFAST_BENCH_SIL_ROUNDS, 3 when unset."""
    text = os.environ.get("HOLDFAST_BENCH_SIL_ROUNDS", "3")
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise SystemExit("bench_sil.py: HOLDFAST_BENCH_SIL_ROUNDS must be a whole number of at least 1, not %r" % text)
    return n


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


def sim(bin_dir, runs):
    env = dict(os.environ, HOLDFAST_RUNS_DIR=runs)
    out = subprocess.run([os.path.join(bin_dir, "holdfast-cli"), "sim", "--json"], capture_output=True, text=True, env=env)
    if out.returncode != 0:
        sys.stderr.write(out.stderr[-2000:])
        raise SystemExit("bench_sil.py: holdfast sim exited %d" % out.returncode)
    return json.loads(out.stdout)


def data_sharing_profiles(root, tmp):
    """deploy/dds with every endpoint's data sharing AUTOMATIC (Fast DDS uses
    it wherever the type and QoS allow)."""
    return bench_bus.variant_profiles(root, tmp, "dds-data-sharing", lambda text: text.replace(
        "<data_sharing><kind>OFF</kind></data_sharing>", "<data_sharing><kind>AUTOMATIC</kind></data_sharing>"))


def hops(figures, prefix, d):
    for k, v in d.items():
        if isinstance(v, dict) and "->" in k and k != "state->actuator":
            # mean: from the write's start (the stamp goes in before it),
            # to set against Holdfast's hop segments, which are means.
            figures["%s: hop %s p50 / p99 / mean [us]" % (prefix, k)] = "%.0f / %.0f / %.0f" % (
                v["p50_us"], v["p99_us"], v["mean_us"])


# Holdfast's lockstep step, stage by stage (services/common/stage_times.h):
# each service marks its stages as microseconds since the plant stamped the
# step's state; a segment is the difference of two stages' means (means add
# up, medians do not), and the segments add up to the plant's step period.
SEGMENTS = [
    ("plant: its sensor samples and their sync marker written", None, ("holdfast-plant", "trigger_written")),
    ("hop plant -> navigator (the sync marker)", ("holdfast-plant", "trigger_written"), ("holdfast-navigator", "sync_in")),
    ("navigator: its loop woken", ("holdfast-navigator", "sync_in"), ("holdfast-navigator", "woken")),
    ("navigator: filter step and write", ("holdfast-navigator", "woken"), ("holdfast-navigator", "written")),
    ("hop navigator -> controller", ("holdfast-navigator", "written"), ("holdfast-controller", "nav_in")),
    ("controller: its loop woken", ("holdfast-controller", "nav_in"), ("holdfast-controller", "woken")),
    ("controller: inputs and vehicle supervisor", ("holdfast-controller", "woken"), ("holdfast-controller", "solve_start")),
    ("controller: solve", ("holdfast-controller", "solve_start"), ("holdfast-controller", "solved")),
    ("controller: command built and written", ("holdfast-controller", "solved"), ("holdfast-controller", "written")),
    ("hop controller -> allocator", ("holdfast-controller", "written"), ("holdfast-allocator", "command_in")),
    ("allocator: its loop woken", ("holdfast-allocator", "command_in"), ("holdfast-allocator", "woken")),
    ("allocator: allocation and write", ("holdfast-allocator", "woken"), ("holdfast-allocator", "written")),
    ("hop allocator -> plant", ("holdfast-allocator", "written"), ("holdfast-plant", "actuator_in")),
    ("plant: its loop woken", ("holdfast-plant", "actuator_in"), ("holdfast-plant", "woken")),
    ("plant: integrates the step", ("holdfast-plant", "woken"), ("holdfast-plant", "stepped")),
    ("plant: to the next step's stamp", ("holdfast-plant", "stepped"), ("holdfast-plant", "step_period")),
]


def stage_mean(d):
    """mean(service, stage): a stage's mean [us] in one sil run's summary;
    KeyError or TypeError when the service did not report it."""
    st = {p["name"]: p.get("stats", {}).get("stages") for p in d.get("processes", [])}
    return lambda svc, stage: st[svc][stage]["mean_us"]


def stage_segments(d):
    """[(segment, mean us)] of one sil run's summary, and the step period's
    mean; None when a service did not report its stages."""
    mean = stage_mean(d)
    try:
        out = [(name, mean(*b) - (mean(*a) if a else 0.0)) for name, a, b in SEGMENTS]
        return out, mean("holdfast-plant", "step_period")
    except (KeyError, TypeError):
        return None


def stages(figures, prefix, d):
    seg = stage_segments(d)
    if seg is None:
        figures["%s: stages" % prefix] = "not reported"
        return
    out, period = seg
    for name, v in out:
        figures["%s: %s, mean [us]" % (prefix, name)] = v
    kind = lambda name: "hop" if name.startswith("hop") else "wake" if name.endswith("woken") else "work"
    for k, label in (("hop", "the four hops"), ("wake", "the four loop wake-ups (listener to service loop)"),
                     ("work", "the services' own work, DDS writes included")):
        figures["%s: %s, sum of means [us]" % (prefix, label)] = sum(v for n, v in out if kind(n) == k)
    figures["%s: step period (state stamp to state stamp), mean [us]" % prefix] = period
    # Beside the chain: the statuses (and the link's copies) the controller
    # and the allocator write after their commands, on the CPUs the chain
    # goes on to. The allocator's against the next step's sync marker: above
    # zero, it was still writing when the plant's next step began.
    mean = stage_mean(d)
    try:
        for svc, what in (("holdfast-controller", "command"), ("holdfast-allocator", "actuator command")):
            figures["%s: beside the chain: %s: status written after the %s, mean [us]" % (prefix, svc[9:], what)] = (
                mean(svc, "status_written") - mean(svc, "written"))
        figures["%s: beside the chain: allocator: status written, less the next step's sync marker written, mean [us]"
                % prefix] = (mean("holdfast-allocator", "status_written") -
                             (period + mean("holdfast-plant", "trigger_written")))
    except (KeyError, TypeError):
        figures["%s: beside the chain" % prefix] = "not reported"


# CPU per step by process, in lockstep: the difference of each process's CPU
# time between a long run and a short one (start-up, discovery and exit
# cancel), over the steps between them. Beside the bare bus's same process,
# it shows where Holdfast's distance from the floor goes, and the total
# against the CPUs says how far a bus is CPU-bound (the bare bus: 90-101 %
# of 2 CPUs in the first run; Holdfast 75-79 %: docs/sil.md). The
# supervisor (with its recorder) is not in Holdfast's figures; the bare
# bus's recorder role is.
SHORT_STEPS = 500
HOLDFAST_ORDER = ["plant", "navigator", "controller", "allocator", "disturbance", "logger"]


def cpu_line(per_step, step_us):
    total = sum(per_step.values())
    cpus = len(os.sched_getaffinity(0))
    return "%s; total %.0f at %.0f us a step: %.0f %% of %d CPUs" % (
        ", ".join("%s %.0f" % kv for kv in per_step.items()), total, step_us, 100.0 * total / (cpus * step_us), cpus)


def per_step_us(long_cpu, short_cpu, names):
    """{name: us of CPU a step} between the short run's end and the long one's,
    for the names both runs report."""
    return {n: (long_cpu[n] - short_cpu[n]) / (STEPS - SHORT_STEPS) * 1e6 for n in names
            if long_cpu.get(n) is not None and short_cpu.get(n) is not None}


def cpu_per_step(figures, r, bin_dir, runs, profiles, pins, long_bare, long_sil):
    short_bare = bench_bus.bare_bus(bin_dir, profiles, "lockstep", SHORT_STEPS, cpus=pins or None)
    bare = per_step_us(long_bare.get("cpu_s", {}), short_bare.get("cpu_s", {}), HOLDFAST_ORDER + ["recorder"])
    figures["bare bus: lockstep round %d: CPU per step by process [us] (a %d-step run less a %d-step one)" % (
        r, STEPS, SHORT_STEPS)] = cpu_line(bare, long_bare["step_us"])
    short_sil, _ = sil(bin_dir, runs, ["--duration", str(SHORT_STEPS * 0.02)])
    cpu = lambda d: {p["name"][len("holdfast-"):]: p.get("cpu_s") for p in d.get("processes", [])}
    mine = per_step_us(cpu(long_sil), cpu(short_sil), HOLDFAST_ORDER)
    figures["lockstep round %d: CPU per step by process, Holdfast [us] (a %.0f s run less a %.0f s one; not the "
            "supervisor)" % (r, STEPS * 0.02, SHORT_STEPS * 0.02)] = cpu_line(mine, 20000.0 / long_sil["realtime_factor"])


def main():
    root, bin_dir = sys.argv[1], sys.argv[2]
    rt_rounds = rounds_from_environment()  # before any run: a bad value costs nothing
    profiles = os.path.join(root, "deploy", "dds", "sil.xml")
    rt = os.geteuid() == 0
    figures = {}
    with tempfile.TemporaryDirectory() as runs:
        # The bare bus, lockstep: the best of its runs (the floor may not be
        # made slower than Fast DDS can be), and with data sharing. Three
        # rounds, each a bare bus run unpinned, one pinned as sil pins, and a
        # Holdfast run, so that a slow spell of the host (a factor 1.3 between
        # runs minutes apart on this VM) falls on both sides alike.
        pins = bench_bus.pinned_like_sil(sorted(os.sched_getaffinity(0)))
        compute_us = min(sim(bin_dir, runs)["wall_s"] for _ in range(3)) / STEPS * 1e6
        bare, pinned, rtf, rounds, lockstep_runs = [], [], [], [], []
        for i in range(3):
            round_bare = [bench_bus.bare_bus(bin_dir, profiles, "lockstep", STEPS)]
            bare.append(round_bare[-1])
            if pins:
                round_bare.append(bench_bus.bare_bus(bin_dir, profiles, "lockstep", STEPS, cpus=pins))
                pinned.append(round_bare[-1])
            d, wall = sil(bin_dir, runs, [])
            lockstep_runs.append(d)
            cpu_per_step(figures, i + 1, bin_dir, runs, profiles, pins, round_bare[-1], d)
            sim_s = d["sim_s"]
            rtf.append(d["realtime_factor"])
            figures["lockstep run %d: realtime_factor (stepping)" % (i + 1)] = d["realtime_factor"]
            figures["lockstep run %d: whole command, start to exit [s]" % (i + 1)] = wall
            figures["lockstep run %d: settle_time_s" % (i + 1)] = d["settle_time_s"]
            round_floor = 0.02 / ((min(b["step_us"] for b in round_bare) + compute_us) * 1e-6)
            rounds.append(d["realtime_factor"] / round_floor)
            figures["lockstep run %d / the floor of its round (its own bare bus runs)" % (i + 1)] = rounds[-1]
        shared = bench_bus.bare_bus(bin_dir, data_sharing_profiles(root, runs), "lockstep", STEPS)
        for i, d in enumerate(bare):
            figures["bare bus: lockstep run %d: step [us]" % (i + 1)] = d["step_us"]
        for i, d in enumerate(pinned):
            figures["bare bus: lockstep, pinned as sil --pin auto, run %d: step [us]" % (i + 1)] = d["step_us"]
        figures["bare bus: lockstep, data sharing on: step [us]"] = shared["step_us"]
        best = min(bare + pinned + [shared], key=lambda d: d["step_us"])
        hops(figures, "bare bus: lockstep", best)
        # The in-process compute per step: `holdfast sim`, the best of three.
        figures["in-process compute (holdfast sim): per step [us]"] = compute_us
        floor = 0.02 / ((best["step_us"] + compute_us) * 1e-6)
        figures["lockstep floor: realtime factor"] = floor
        figures["lockstep target: realtime factor at least (floor / 1.5; the issue's 40 where the floor allows)"] = \
            min(40.0, floor / 1.5)
        figures["lockstep: realtime_factor, mean of the runs / floor"] = sum(rtf) / len(rtf) / floor
        figures["lockstep: simulated time [s]"] = sim_s
        # The baseline in the same run: the services wherever the kernel puts them.
        off = [sil(bin_dir, runs, ["--pin", "off"])[0]["realtime_factor"] for _ in range(3)]
        for i, v in enumerate(off):
            figures["lockstep, --pin off (before), run %d: realtime_factor" % (i + 1)] = v
        figures["lockstep: mean realtime_factor, --pin auto / --pin off"] = sum(rtf) / sum(off)
        # Where Holdfast's step goes: the run with the median realtime factor.
        mid = sorted(range(len(rtf)), key=lambda i: rtf[i])[len(rtf) // 2]
        stages(figures, "lockstep run %d (the median), Holdfast" % (mid + 1), lockstep_runs[mid])

        # Real time: the bare bus and Holdfast, normal scheduling and SCHED_FIFO,
        # in `rt_rounds` rounds of (bare bus, LBMPC, PID): a p99 of 3000 samples
        # moved by 1.4 ms between two runs an hour apart on this VM (issue
        # #14), so one run decides nothing. Each round's LBMPC p99 is taken
        # against its own bare bus; the verdict is on the median over the
        # rounds of LBMPC p99 - that round's target.
        cases = [("normal scheduling", 0, [])]
        if rt:
            cases.append(("SCHED_FIFO 20", 20, ["--rt-priority", "20"]))
        figures["realtime: rounds per scheduling (bare bus, LBMPC, PID)"] = rt_rounds
        for name, prio, args in cases:
            absolute = 1.0 if prio else 1.5
            per = {"bare": [], "lbmpc": [], "pid": [], "ratio": [], "pid_ratio": [], "target": []}
            for r in range(rt_rounds):
                # The bare bus's best p99 of unpinned and pinned as sil pins.
                tries = [bench_bus.bare_bus(bin_dir, profiles, "realtime", STEPS, prio)]
                if pins:
                    tries.append(bench_bus.bare_bus(bin_dir, profiles, "realtime", STEPS, prio, cpus=pins))
                b = min(tries, key=lambda t: t["state->actuator"]["p99_us"])
                lat = b["state->actuator"]
                bare_p99 = lat["p99_us"] / 1000
                if r == 0:
                    if pins:
                        figures["bare bus: realtime, %s: latency p99 [ms], unpinned / pinned (round 1)" % name] = \
                            "%.3f / %.3f" % (tries[0]["state->actuator"]["p99_us"] / 1000,
                                             tries[1]["state->actuator"]["p99_us"] / 1000)
                    figures["bare bus: realtime, %s: latency p50 [ms] (round 1)" % name] = lat["p50_us"] / 1000
                    hops(figures, "bare bus: realtime, %s (round 1)" % name, b)
                figures["bare bus: realtime, %s, round %d: unanswered states" % (name, r + 1)] = b["unanswered"]
                d, _ = sil(bin_dir, runs, ["--realtime", "--duration", "60"] + args)
                pid, _ = sil(bin_dir, runs, ["--realtime", "--duration", "60", "--controller", "pid"] + args)
                per["bare"].append(bare_p99)
                per["lbmpc"].append(d["latency_ms_p99"])
                per["pid"].append(pid["latency_ms_p99"])
                per["ratio"].append(d["latency_ms_p99"] / bare_p99)
                per["pid_ratio"].append(pid["latency_ms_p99"] / bare_p99)
                per["target"].append(1.5 * bare_p99 if bare_p99 > absolute else absolute)
                figures["realtime, %s, round %d: p99 [ms], bare bus / LBMPC / PID (no solve)" % (name, r + 1)] = \
                    "%.3f / %.3f / %.3f" % (bare_p99, d["latency_ms_p99"], pid["latency_ms_p99"])
                figures["realtime, %s, round %d: LBMPC p99 / bare bus p99" % (name, r + 1)] = per["ratio"][-1]
                figures["realtime, %s, round %d: LBMPC p50 [ms], deadline misses, late commands" % (name, r + 1)] = \
                    "%.3f, %d, %d" % (d["latency_ms_p50"], d["deadline_misses"], d["dds"]["late_commands"])
                if d.get("solve_ms_p99") is not None:
                    figures["realtime, %s, round %d: LBMPC solve p50 / p99 [ms]" % (name, r + 1)] = "%.3f / %.3f" % (
                        d["solve_ms_p50"], d["solve_ms_p99"])
            med = {k: median(v) for k, v in per.items()}
            m = "median of %d rounds" % rt_rounds
            figures["bare bus: realtime, %s: latency p99 [ms], %s" % (name, m)] = med["bare"]
            figures["realtime, %s: latency p99 [ms], %s" % (name, m)] = med["lbmpc"]
            figures["realtime, PID (no solve), %s: latency p99 [ms], %s" % (name, m)] = med["pid"]
            figures["realtime, %s: latency p99 / bare bus p99, %s of the ratio" % (name, m)] = med["ratio"]
            figures["realtime, PID (no solve), %s: latency p99 / bare bus p99, %s of the ratio" % (name, m)] = \
                med["pid_ratio"]
            figures["realtime, %s: latency p99, LBMPC - PID [ms], %s" % (name, m)] = med["lbmpc"] - med["pid"]
            figures["realtime, %s: target latency p99 [ms] (%.1f, or 1.5 x the bare bus where it is above), %s" % (
                name, absolute, m)] = med["target"]
            met = sum(1 for lb, t in zip(per["lbmpc"], per["target"]) if lb <= t)
            figures["realtime, %s: rounds within their target" % name] = "%d of %d" % (met, rt_rounds)
            figures["realtime, %s: target met (median over the rounds of LBMPC p99 - its round's target <= 0)" % name] = \
                "yes" if median([lb - t for lb, t in zip(per["lbmpc"], per["target"])]) <= 0 else "no"
        d, _ = sil(bin_dir, runs, ["--realtime", "--duration", "60", "--pin", "off"])
        figures["realtime, normal scheduling, --pin off (before): latency p50 [ms]"] = d["latency_ms_p50"]
        figures["realtime, normal scheduling, --pin off (before): latency p99 [ms]"] = d["latency_ms_p99"]
    out = os.path.join(tempfile.gettempdir(), "holdfast-bench-sil.json")
    with open(out, "w") as f:
        json.dump(figures, f)
    note = ("Five processes plus the navigator and the supervisor on this machine, Fast DDS 2.9.1 shared memory "
            "(deploy/dds/sil.xml), nominal scenario, realistic sensors, T200 thrusters, LBMPC unless noted. Latency: "
            "from the plant publishing a state to the plant receiving the actuator command for it, over the 60 s run "
            "(3000 samples), including the solve. The bare bus (tests/bench/bus_main.cpp) is the same seven "
            "participants, topics, types, QoS profiles, fan-out and samples per step (imu 4, attitude 1, depth 0.4, "
            "dvl 1/6, position fix 1/50, state, health, sync; disturbance; navigation state; command and status; "
            "actuator command and status) with no compute, each answer written from the listener callback; the "
            "sender's steady clock travels in sim_time_s, so each hop's latency is measured where it arrives. The "
            "lockstep floor is 0.02 s over the bare bus's best step plus the in-process compute per step. The lockstep runs "
            "alternate with the bare bus's: three rounds of a bare bus run, a pinned one and a Holdfast run. The real-time "
            "cases run in rounds too, each a bare bus run (the better p99 of unpinned and pinned as sil pins), LBMPC and "
            "PID; each round's LBMPC p99 is taken against its own bare bus, and the verdict is the median round's. Rows "
            "'lockstep run N (the median), Holdfast: ...': that run's step segment by segment, from the stages each "
            "service marks in microseconds since the plant stamped the step's state (services/common/stage_times.h): "
            "differences of means, so they add up to the step period; a hop ends when the sample reaches the receiving "
            "participant's listener.")
    subprocess.run(["/usr/bin/python3", os.path.join(root, "tools", "bench_report.py"), os.path.join(root, "bench", "results.md"),
                    "sil", "Distributed SIL: speed and latency against the bare bus (tools/holdfast bench sil)", out, note],
                   check=True)


if __name__ == "__main__":
    main()
