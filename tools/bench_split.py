#!/usr/bin/python3
"""`tools/holdfast bench security`: what DDS Security costs on the split run.

Runs deploy/netns/split-test's clean case (40 s, real time, vehicle and
topside in two network namespaces over a veth pair) plain and then with DDS
Security, ROUNDS times each, alternating, in the same invocation, and reports
the vehicle's state -> actuator-command latency (p50/p99, measured by the
plant) and the CPU time (user + system, wait4) of each vehicle process and of
all of them. Needs root (network namespaces); writes the `security` section
of bench/results.md.

usage: bench_split.py ROOT BIN_DIR [ROUNDS]
"""
import json
import os
import subprocess
import sys
import tempfile


def split_test(root, bin_dir, out, secure, cases):
    """One deploy/netns/split-test run: its report's cases, and its output."""
    cmd = [os.path.join(root, "deploy", "netns", "split-test"), "--cases", cases, "--bin", bin_dir, "--out", out]
    if secure:
        cmd.append("--secure")
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode == 77:
        raise SystemExit("%s: skipped, network namespaces need root" % os.path.basename(sys.argv[0]))
    with open(os.path.join(out, "report.json")) as f:
        return json.load(f)["cases"], r.stdout


def alternate(root, bin_dir, rounds, cases, each):
    """ROUNDS plain and secure runs, alternating in one invocation: each(cases, stdout, secure) per run."""
    runs = {"plain": [], "secure": []}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(rounds):
            for mode in ("plain", "secure"):
                got, stdout = split_test(root, bin_dir, os.path.join(tmp, "%s-%d" % (mode, i)), mode == "secure", cases)
                runs[mode].append(each(got, stdout, mode == "secure"))
    return runs


def clean_figures(cases, stdout, secure):
    c = cases["clean"]
    if not c["passed"]:
        sys.stderr.write(stdout[-3000:])
        raise SystemExit("bench_split.py: the %s split run failed" % ("secure" if secure else "plain"))
    return c["figures"]


NOTE = ("deploy/netns/split-test clean case: 40 s of real-time LBMPC on the vehicle side (plant, disturbance, "
        "controller, allocator, vehicle logger, the sil supervisor's recorder; vehicle.xml, shared memory among "
        "them; holdfast-link their one participant on the link) and the station and monitor across a veth pair "
        "(topside.xml, UDPv4), one operator "
        "setpoint. Secure: every participant on both sides with DDS Security (PKI-DH, Access-Permissions, "
        "AES-GCM-GMAC; make-pki's governance since issue #14: the link topics' submessages encrypted, their discovery "
        "and liveliness on the secure built-in endpoints, the vehicle's control topics authenticated and "
        "access-controlled but not encrypted; until then every RTPS message was encrypted whole, the vehicle's "
        "shared memory included). Plain and secure runs "
        "alternate in one invocation. Latency: the plant's state publish to the allocator's actuator command "
        "arriving back, per step. CPU: user + system time of each vehicle process over its whole life (wait4; "
        "discovery, the handshakes and shutdown included), divided by the 40 s of stepping, in % of one core.")


def main():
    root, bin_dir = sys.argv[1], sys.argv[2]
    rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 2
    runs = alternate(root, bin_dir, rounds, "clean", clean_figures)
    figures = {}
    for mode in ("plain", "secure"):
        for i, f in enumerate(runs[mode]):
            p = "%s run %d: " % (mode, i + 1)
            figures[p + "latency p50 [ms]"] = f["latency_ms_p50"]
            figures[p + "latency p99 [ms]"] = f["latency_ms_p99"]
            cpu = f["vehicle_cpu_s"]
            wall = f.get("vehicle_wall_s") or 40.0
            figures[p + "vehicle CPU, all processes [% of one core]"] = 100.0 * sum(cpu.values()) / wall
            for name in ("holdfast-controller", "holdfast-plant", "holdfast-allocator", "holdfast-logger"):
                if name in cpu:
                    figures[p + "%s CPU [%% of one core]" % name] = 100.0 * cpu[name] / wall
            figures[p + "settle [s]"] = f["settle_s"]
    # Issue #14's target: secure latency p99 at most 1.3x plain inside the vehicle (same invocation).
    def mean(mode, key):
        vals = [f[key] for f in runs[mode]]
        return sum(vals) / len(vals)
    for key, label in (("latency_ms_p50", "latency p50"), ("latency_ms_p99", "latency p99")):
        figures["secure / plain: %s, mean of the runs" % label] = mean("secure", key) / mean("plain", key)
    cpu_mean = {m: sum(sum(f["vehicle_cpu_s"].values()) / (f.get("vehicle_wall_s") or 40.0) for f in runs[m]) / len(runs[m])
                for m in ("plain", "secure")}
    figures["secure / plain: vehicle CPU, mean of the runs"] = cpu_mean["secure"] / cpu_mean["plain"]
    figures["target: secure / plain latency p99 at most"] = 1.3
    out = os.path.join(tempfile.gettempdir(), "holdfast-bench-security.json")
    with open(out, "w") as fh:
        json.dump(figures, fh)
    subprocess.run(["/usr/bin/python3", os.path.join(root, "tools", "bench_report.py"),
                    os.path.join(root, "bench", "results.md"), "security",
                    "DDS Security: cost on the split run (tools/holdfast bench security)", out, NOTE], check=True)


if __name__ == "__main__":
    main()
