#!/usr/bin/python3
"""Writes one section of bench/results.md from a Google Benchmark JSON file
(or from a JSON object of named figures), with the machine and the date.
Other sections of the file are kept, so each `holdfast bench` part updates
only its own.

usage: bench_report.py RESULTS.md SECTION TITLE INPUT.json [NOTE]
"""
import datetime
import json
import os
import platform
import re
import subprocess
import sys


def machine():
    model = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    cores = os.cpu_count()
    try:
        mem = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    except (ValueError, OSError):
        mem = 0
    return "%s, %s cores, %.0f GiB, %s %s" % (model, cores, mem, platform.system(), platform.release())


def fmt(v):
    if isinstance(v, float):
        if v == 0:
            return "0"
        if abs(v) >= 100:
            return "%.1f" % v
        if abs(v) >= 1:
            return "%.3f" % v
        return "%.4g" % v
    return str(v)


def table_from_benchmark(data):
    rows = []
    counters = []
    for b in data.get("benchmarks", []):
        for k, v in b.items():
            if k in ("name", "run_name", "run_type", "repetitions", "repetition_index", "threads", "iterations",
                     "real_time", "cpu_time", "time_unit", "family_index", "per_family_instance_index",
                     "aggregate_name", "aggregate_unit", "label"):
                continue
            if isinstance(v, (int, float)) and k not in counters:
                counters.append(k)
    head = "| benchmark | time | " + " | ".join(counters) + " |"
    sep = "|---|---|" + "---|" * len(counters)
    rows.append(head)
    rows.append(sep)
    for b in data.get("benchmarks", []):
        name = b["name"].replace("/iterations:1", "")
        t = "%s %s" % (fmt(float(b.get("real_time", 0))), b.get("time_unit", ""))
        rows.append("| %s | %s | %s |" % (name, t, " | ".join(fmt(b.get(c, "")) if c in b else "" for c in counters)))
    ctx = data.get("context", {})
    extra = ""
    if ctx.get("library_build_type") == "debug":
        extra = ("\nNote: Debian's libbenchmark reports itself as a debug build; that affects the harness, "
                 "not the code under test (built Release).\n")
    return "\n".join(rows) + "\n" + extra


def table_from_figures(data):
    rows = ["| figure | value |", "|---|---|"]
    for k, v in data.items():
        rows.append("| %s | %s |" % (k, fmt(v)))
    return "\n".join(rows) + "\n"


def write_section(path, section, title, data, note=""):
    """Replaces (or appends) one section of results.md with `data`: a Google
    Benchmark JSON object or a dict of figures."""
    body = table_from_benchmark(data) if "benchmarks" in data else table_from_figures(data)
    try:
        rev = subprocess.run(["git", "-C", os.path.dirname(os.path.abspath(path)), "rev-parse", "--short", "HEAD"],
                             capture_output=True, text=True).stdout.strip()
    except OSError:
        rev = ""
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    text = "<!-- section:%s -->\n## %s\n\nMeasured %s on %s (commit %s) by `tools/holdfast bench`.\n\n%s\n%s%s<!-- end:%s -->\n" % (
        section, title, when, machine(), rev or "?", note + "\n" if note else "", body, "", section)
    old = ""
    if os.path.exists(path):
        with open(path) as f:
            old = f.read()
    if not old:
        old = "# Holdfast benchmark results\n\nWritten by `tools/holdfast bench`; each section is replaced when its part is run again.\n\n"
    pattern = re.compile(r"<!-- section:%s -->.*?<!-- end:%s -->\n" % (re.escape(section), re.escape(section)), re.S)
    new = pattern.sub(lambda _: text, old) if pattern.search(old) else old.rstrip("\n") + "\n\n" + text
    with open(path, "w") as f:
        f.write(new)


def main():
    if len(sys.argv) < 5:
        raise SystemExit(__doc__)
    path, section, title, src = sys.argv[1:5]
    note = sys.argv[5] if len(sys.argv) > 5 else ""
    with open(src) as f:
        data = json.load(f)
    write_section(path, section, title, data, note)


if __name__ == "__main__":
    main()
