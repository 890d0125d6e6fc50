#!/usr/bin/python3
"""The bare bus (issue #14, part 1): holdfast_bench_bus's seven roles as seven
processes on a free DDS domain, the SIL's traffic without its compute.

  bare_bus(bin_dir, profiles, mode, steps, rt_priority=0) -> dict
    mode "lockstep": the plant waits for each step's answers; the result has
    step_us and realtime_factor. mode "realtime": the plant at 50 Hz; the
    result has the state -> actuator latency. Either way, every hop's latency
    (p50/p99 in us) from the role it goes into, and cpu_s: each role's CPU
    time (s) over its whole life (start-up and discovery included; the
    others' read as the plant finishes, before they are stopped).

usage (by hand): bench_bus.py BIN_DIR PROFILE_XML lockstep|realtime STEPS [RT_PRIORITY]
"""
import json
import os
import resource
import shutil
import signal
import subprocess
import sys

import domainlock

ROLES = ["disturbance", "navigator", "controller", "allocator", "logger", "recorder"]
# The roles Holdfast's --rt-priority gives SCHED_FIFO (all but the logger and
# the supervisor's recorder: services/cli/sil_command.cpp).
RT_ROLES = {"plant", "disturbance", "navigator", "controller", "allocator"}


def pinned_like_sil(cpus):
    """holdfast sil --pin auto's placement for the bare bus's roles: the
    control chain dealt round the CPUs (services/cli/sil_command.cpp), the
    recorder beside the logger. None on one CPU."""
    if len(cpus) < 2:
        return None
    order = ["plant", "navigator", "controller", "allocator", "disturbance", "logger"]
    out = {role: cpus[i % len(cpus)] for i, role in enumerate(order)}
    out["recorder"] = out["logger"]
    return out


def variant_profiles(root, tmp, name, edit):
    """A copy of deploy/dds in tmp/name whose qos.xml is edit(text); returns
    its sil.xml (a candidate or a baseline measured beside the shipped one)."""
    d = os.path.join(tmp, name)
    shutil.copytree(os.path.join(root, "deploy", "dds"), d)
    q = os.path.join(d, "qos.xml")
    with open(q) as f:
        text = f.read()
    with open(q, "w") as f:
        f.write(edit(text))
    return os.path.join(d, "sil.xml")


def _start(bin_dir, role, domain, profiles, mode, steps, rt_priority, cpus):
    cmd = [os.path.join(bin_dir, "holdfast_bench_bus"), role, str(domain), profiles, mode, str(steps)]
    if rt_priority > 0 and role in RT_ROLES:
        cmd = ["chrt", "-f", str(rt_priority)] + cmd
    if cpus and role in cpus:
        cmd = ["taskset", "-c", str(cpus[role])] + cmd
    return subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _cpu_s(pid):
    """The CPU time (user + system, s) a running process has used so far, from
    /proc/PID/stat; None when it cannot be read."""
    try:
        with open("/proc/%d/stat" % pid) as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return None


def _children_cpu_s():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _ready(p, role):
    line = p.stdout.readline()
    if not line.startswith("READY"):
        p.kill()
        raise SystemExit("bench_bus.py: holdfast_bench_bus %s did not start: %s%s" % (role, line, p.stderr.read()[-2000:]))


def bare_bus(bin_dir, profiles, mode, steps, rt_priority=0, cpus=None):
    domain, lock = domainlock.reserve()
    procs = {}
    try:
        for role in ROLES + ["plant"]:
            procs[role] = _start(bin_dir, role, domain, profiles, mode, steps, rt_priority, cpus)
        for role, p in procs.items():
            _ready(p, role)
        plant = procs["plant"]
        plant.stdin.write("go\n")
        plant.stdin.flush()
        # The plant's CPU time: what the children reaped while it is waited
        # for used (only the plant is reaped here).
        before = _children_cpu_s()
        try:
            out, err = plant.communicate(timeout=max(120, steps * 0.05))
            cpu = {"plant": _children_cpu_s() - before}
        except subprocess.TimeoutExpired:
            # The plant gives up by itself after 60 s without an answer
            # ("stalled at step ..."), so this is a process that does not
            # exit: say which, with what every role wrote, not a traceback.
            report = []
            for role, p in procs.items():
                state = "running, killed" if p.poll() is None else "had exited %d" % p.returncode
                p.kill()
                o, e = p.communicate()
                report.append("  %s (%s): %s" % (role, state, (e or "").strip()[-600:] or "(no stderr)"))
            raise SystemExit("bench_bus.py: the %s bare bus's plant did not finish %d steps in %.0f s; killed. "
                             "What each process wrote:\n%s" % (mode, steps, max(120, steps * 0.05), "\n".join(report)))
        if plant.returncode != 0:
            raise SystemExit("bench_bus.py: the plant exited %d: %s" % (plant.returncode, err[-2000:]))
        result = json.loads(out.strip().splitlines()[-1])
        for role in ROLES:
            p = procs[role]
            cpu[role] = _cpu_s(p.pid)
            p.send_signal(signal.SIGINT)
            o, e = p.communicate(timeout=30)
            lines = [l for l in o.splitlines() if l.startswith("{")]
            if p.returncode != 0 or not lines:
                raise SystemExit("bench_bus.py: %s exited %d: %s" % (role, p.returncode, e[-2000:]))
            for k, v in json.loads(lines[-1]).items():
                if k != "role":
                    result[k] = v
        result["cpu_s"] = cpu
        return result
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.kill()
                p.wait()
        os.close(lock)


def main():
    bin_dir, profiles, mode, steps = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
    prio = int(sys.argv[5]) if len(sys.argv) > 5 else 0
    print(json.dumps(bare_bus(bin_dir, profiles, mode, steps, prio), indent=1))


if __name__ == "__main__":
    main()
