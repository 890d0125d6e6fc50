#!/usr/bin/python3
"""`tools/holdfast bench link`: the split run over a thin link (issue #13).

Runs deploy/netns/split-test's slow256 and slow64 cases (tc tbf `rate R burst
4kb latency 400ms` both ways; 40 s of real-time LBMPC on the vehicle, the
station on the topside), plain and with DDS Security, ROUNDS times each,
alternating, in the same invocation. Reports when the link came up (the
vehicle's time of the first telemetry sample at the topside), the share of
the 10 Hz telemetry and of the 2 Hz status that arrived from then on (and
over the whole run), the setpoint's and the E-stop's echo, link failsafe
events, and the bytes per second on the link both ways during discovery
(the first 10 s) and after. Needs root; writes the `thin-link` section of
bench/results.md.

usage: bench_link.py ROOT BIN_DIR [ROUNDS]
"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_split import alternate  # noqa: E402


def slow_figures(cases, stdout, secure):
    # A failed case is reported with its figures, not hidden: the table says
    # which checks failed.
    if not all(c["passed"] for c in cases.values()):
        sys.stderr.write(stdout[-2000:])
    return {name: (c["figures"], [x["what"] for x in c["checks"] if not x["ok"]]) for name, c in cases.items()}


def main():
    root, bin_dir = sys.argv[1], sys.argv[2]
    rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 2
    runs = alternate(root, bin_dir, rounds, "slow256,slow64", slow_figures)
    figures = {}
    for mode in ("plain", "secure"):
        for i, run in enumerate(runs[mode]):
            for case, rate in (("slow256", "256 kbit/s"), ("slow64", "64 kbit/s")):
                f, failed = run[case]
                p = "%s %s run %d: " % (rate, mode, i + 1)
                figures[p + "link up at vehicle t [s]"] = f.get("link_up_s")
                figures[p + "telemetry once up [% of 10 Hz]"] = f.get("telemetry_pct")
                figures[p + "telemetry, whole run [% of 401]"] = f.get("telemetry_pct_whole_run")
                figures[p + "controller / allocator status once up [Hz, of 2]"] = "%s / %s" % (f.get("status_hz"), f.get("allocator_status_hz"))
                figures[p + "setpoint echo [s]"] = f.get("setpoint_echo_s")
                figures[p + "E-stop echo [s]"] = f.get("estop_echo_s")
                d, s = f.get("link_Bps_discovery") or {}, f.get("link_Bps_steady") or {}
                figures[p + "discovery, to topside / to vehicle [B/s]"] = "%s / %s" % (d.get("to_topside_Bps"), d.get("to_vehicle_Bps"))
                figures[p + "steady, to topside / to vehicle [B/s]"] = "%s / %s" % (s.get("to_topside_Bps"), s.get("to_vehicle_Bps"))
                figures[p + "checks failed"] = "; ".join(failed) if failed else "none"
    out = os.path.join(tempfile.gettempdir(), "holdfast-bench-link.json")
    with open(out, "w") as fh:
        json.dump(figures, fh)
    note = ("deploy/netns/split-test --cases slow256,slow64 (plain, then --secure), alternating in one invocation. "
            "tc tbf `rate R burst 4kb latency 400ms` on both ends of the veth. Vehicle: a 40 s real-time `sil` with "
            "vehicle.xml (its processes on loopback and shared memory) and holdfast-link, its one participant on the "
            "link; topside: `holdfast station` (heartbeat on) with the monitor and the setpoint and E-stop tools "
            "through it. Link up: the vehicle step of the first telemetry sample in the topside log, /50 Hz. Telemetry "
            "and status once up: the samples in the topside log against those sent from that step on. Echo: the "
            "tool's send-to-echo time (for the E-stop an upper bound on when it was applied). Bytes per second: the "
            "vehicle's veth counters, sampled each second, over the first 10 s after the vehicle started "
            "(discovery) and after. Secure: make-pki's governance (every RTPS message encrypted whole, AES-GCM).")
    subprocess.run(["/usr/bin/python3", os.path.join(root, "tools", "bench_report.py"),
                    os.path.join(root, "bench", "results.md"), "thin-link",
                    "Thin link: the split run at 256 and 64 kbit/s (tools/holdfast bench link)", out, note], check=True)


if __name__ == "__main__":
    main()
