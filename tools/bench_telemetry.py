#!/usr/bin/python3
"""`tools/holdfast bench telemetry`: the logger's throughput and the replay's speed.

  * logger: a real holdfast-logger process and holdfast_bench_flood (another
    process) publishing four topics at RATE messages/s for SECONDS s on a free
    DDS domain; drops = published - events in the log, per channel (counted
    from the log itself, not from the logger's own counters);
  * replay: `holdfast sil` (60 s, LBMPC, lockstep) writes a log, then
    `holdfast-cli replay LOG --into-controller` five times: the replay loop's
    real-time factor and the whole command's wall time (process start, reading
    the log, replay, report);
and writes the `telemetry` section of bench/results.md.

usage: bench_telemetry.py ROOT BIN_DIR [RATE SECONDS]
"""
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time

import bench_bus
import domainlock


def reliable_status(text):
    """qos.xml with the logger's real-time status readers reliable and
    transient-local, as the "logger" profile it used for them until issue
    #14 made them best effort."""
    i = text.index('<data_reader profile_name="logger_status_realtime">')
    j = text.index("</data_reader>", i)
    block = (text[i:j].replace("<kind>BEST_EFFORT</kind>", "<kind>RELIABLE</kind>")
             .replace("<kind>VOLATILE</kind>", "<kind>TRANSIENT_LOCAL</kind>")
             .replace("</qos>", "</qos>\n      <times><heartbeatResponseDelay><nanosec>0</nanosec></heartbeatResponseDelay></times>"))
    return text[:i] + block + text[j:]


def reliable_status_profiles(root, tmp):
    return bench_bus.variant_profiles(root, tmp, "dds-reliable-status", reliable_status)


def best_effort_profiles(root, tmp):
    """deploy/dds as it was before issue #14: best-effort realtime writers
    (whose samples Fast DDS 2.9.1 sends over UDP on loopback), the statuses
    read reliably."""
    def edit(text):
        text = reliable_status(text)
        i = text.index('<data_writer profile_name="realtime">')
        j = text.index("</data_writer>", i)
        return text[:i] + text[i:j].replace("<kind>RELIABLE</kind>", "<kind>BEST_EFFORT</kind>") + text[j:]
    return bench_bus.variant_profiles(root, tmp, "dds-best-effort", edit)


def logger_bench(root, bin_dir, tmp, rate, seconds, profiles=None, label=""):
    profiles = profiles or os.path.join(root, "deploy", "dds", "sil.xml")
    domain, lock = domainlock.reserve()  # held until the bench's processes are gone
    # A stem of its own per case: the logger rolls over to flood-N.1.lcm,
    # flood-N.2.lcm, ... after --max-mb, and `log info` reads the whole set.
    stem = "flood-%d%s" % (rate, "-" + "".join(c for c in label if c.isalnum())[:32] if label else "")
    log = os.path.join(tmp, stem + ".lcm")
    logger = subprocess.Popen([os.path.join(bin_dir, "holdfast-logger"), "--config",
                               os.path.join(root, "deploy", "config", "sasuv6.pbtxt"), "--domain", str(domain),
                               "--realtime", "--run-id", "bench-logger", "--mode", "bench", "--out", log,
                               "--dds-profile", profiles],
                              stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    for line in logger.stdout:
        if line.startswith("READY"):
            break
    else:
        raise SystemExit("bench_telemetry.py: holdfast-logger did not start")
    flood = subprocess.run([os.path.join(bin_dir, "holdfast_bench_flood"), str(domain),
                            profiles, str(rate), str(seconds)],
                           capture_output=True, text=True)
    logger.send_signal(signal.SIGINT)
    stats = None
    for line in logger.stdout:
        if line.startswith("STATS"):
            stats = json.loads(line.split(" ", 2)[2])
    logger.wait(timeout=30)
    os.close(lock)
    if flood.returncode != 0:
        sys.stderr.write(flood.stderr[-2000:])
        raise SystemExit("bench_telemetry.py: holdfast_bench_flood exited %d" % flood.returncode)
    published = json.loads(flood.stdout.strip().splitlines()[-1])
    info = json.loads(subprocess.run([os.path.join(bin_dir, "holdfast-cli"), "log", "info", log, "--json"],
                                     capture_output=True, text=True, check=True).stdout)
    total_pub = sum(published["published"].values())
    total_log = sum(info["channels"].get(ch, {"events": 0})["events"] for ch in published["published"])
    pieces = [os.path.join(tmp, f) for f in os.listdir(tmp) if f == stem + ".lcm" or
              (f.startswith(stem + ".") and f.endswith(".lcm"))]
    size = sum(os.path.getsize(f) for f in pieces) / 2**20
    for f in pieces:
        os.remove(f)
    p = "logger at %d/s%s: " % (rate, label)
    return {
        p + "duration [s]": published["wall_s"],
        p + "rate the publisher reached [messages/s]": total_pub / published["wall_s"],
        p + "messages published": total_pub,
        p + "messages in the log": total_log,
        p + "messages lost (published - in the log)": total_pub - total_log,
        p + "drops the logger counted": stats["dropped"] if stats else -1,
        p + "sustained rate written [messages/s]": total_log / published["wall_s"],
        p + "log size [MiB]": size,
        p + "log files": len(pieces),
    }


def replay_bench(bin_dir, tmp):
    env = dict(os.environ, HOLDFAST_RUNS_DIR=tmp)
    out = subprocess.run([os.path.join(bin_dir, "holdfast-cli"), "sil", "--no-plot", "--json"], capture_output=True,
                         text=True, env=env)
    if out.returncode != 0:
        sys.stderr.write(out.stderr[-2000:])
        raise SystemExit("bench_telemetry.py: holdfast sil exited %d" % out.returncode)
    log = json.loads(out.stdout)["log"]
    figures = {}
    # Five runs, each shown; the target is read on their median (a VM's
    # neighbours can slow any one run by a quarter).
    wholes = []
    for i in range(5):
        t0 = time.monotonic()
        r = subprocess.run([os.path.join(bin_dir, "holdfast-cli"), "replay", log, "--into-controller", "--json"],
                           capture_output=True, text=True)
        wall = time.monotonic() - t0
        if r.returncode != 0:
            sys.stderr.write(r.stdout[-2000:] + r.stderr[-2000:])
            raise SystemExit("bench_telemetry.py: replay exited %d" % r.returncode)
        d = json.loads(r.stdout)
        figures["replay run %d: replay loop, times real time" % (i + 1)] = d["realtime_factor"]
        figures["replay run %d: whole command, times real time" % (i + 1)] = d["sim_s"] / wall
        figures["replay run %d: reading the log, replay loop, whole command [s]" % (i + 1)] = "%.3f, %.3f, %.3f" % (
            d["read_s"], d["wall_s"], wall)
        figures["replay run %d: max |du| [N]" % (i + 1)] = d["max_abs_du"]
        wholes.append(d["sim_s"] / wall)
    figures["replay: whole command, median of the %d runs, times real time" % len(wholes)] = statistics.median(wholes)
    figures["replay: whole command, slowest run, times real time"] = min(wholes)
    figures["replay: chunks (threads)"] = d["chunks"]
    figures["replay: steps"] = d["steps_compared"]
    figures["replay: target, times real time"] = 500
    return figures


def main():
    root, bin_dir = sys.argv[1], sys.argv[2]
    rates = [int(sys.argv[3])] if len(sys.argv) > 3 else [30000, 50000, 100000]
    seconds = float(sys.argv[4]) if len(sys.argv) > 4 else 60
    figures = {"logger: target [messages/s for 60 s, zero drops]": 100000}
    with tempfile.TemporaryDirectory() as tmp:
        # The baseline, in the same run: the writers as they were.
        figures.update(logger_bench(root, bin_dir, tmp, rates[-1], seconds, best_effort_profiles(root, tmp),
                                    ", before (best-effort writers)"))
        figures.update(logger_bench(root, bin_dir, tmp, rates[-1], seconds, reliable_status_profiles(root, tmp),
                                    ", statuses read reliably (as until the last change)"))
        for rate in rates:
            figures.update(logger_bench(root, bin_dir, tmp, rate, seconds))
        figures.update(replay_bench(bin_dir, tmp))
    out = os.path.join(tempfile.gettempdir(), "holdfast-bench-telemetry.json")
    with open(out, "w") as f:
        json.dump(figures, f)
    note = ("Logger: one holdfast-logger process (real-time mode, as at sea: best-effort readers with a 1000-sample history, profile logger_realtime; "
            "it drains every 20 ms, not woken per sample) and holdfast_bench_flood, one process with one thread, "
            "publishing vehicle_state, disturbance, thrust_command (the realtime writer profile) and controller_status "
            "(lockstep profile, with a 30-value warm start) in equal shares, over Fast DDS 2.9.1 shared memory, after "
            "1 s for discovery to settle; when the publisher cannot reach the rate, the duration grows and the rate it "
            "reached is shown. The logger reads controller_status with logger_status_realtime (best effort, 1000 deep). "
            "'Before' is the same case with the realtime writers best effort and the statuses read reliably, as before "
            "issue #14 (their samples went by UDP on loopback); 'statuses read reliably' is the shipped profiles with "
            "only logger_status_realtime reliable and transient-local, as the logger read them until issue #14's last "
            "logger change. Losses are "
            "counted from the log (published minus logged) and, separately, by the logger itself. Replay: a 60 s "
            "lockstep LBMPC SIL log (nominal scenario) replayed with the recorded configuration; the loop figure is "
            "the controller's work only, the whole-command figure includes process start and reading the log (the wall "
            "time from spawning holdfast-cli to its exit). Five runs, each shown; the 500x target is read on their "
            "median, the slowest shown beside it.")
    subprocess.run(["/usr/bin/python3", os.path.join(root, "tools", "bench_report.py"), os.path.join(root, "bench", "results.md"),
                    "telemetry", "Telemetry: logger throughput and replay speed (tools/holdfast bench telemetry)", out,
                    note], check=True)


if __name__ == "__main__":
    main()
