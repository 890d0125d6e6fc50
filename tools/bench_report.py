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
    if ctx.get("ipopt_options"):
        extra += "\nIPOPT's options (BM_IpoptPeer): %s.\n" % ctx["ipopt_options"]
    if ctx.get("library_build_type") == "debug":
        extra += ("\nNote: Debian's libbenchmark reports itself as a debug build; that affects the harness, "
                 "not the code under test (built Release).\n")
    return "\n".join(rows) + "\n" + solver_ratios(data) + ipopt_peer(data) + constrained_step(data) + extra


# Issue #14's targets for the warm LBMPC solve, p99 in ms, by horizon.
SOLVE_TARGET_P99_MS = {5: 0.3, 20: 2.0, 40: 5.0}


def solver_ratios(data):
    """The default solver (Riccati) against TinySolver's dense step, both
    from the same run: p50 / p99 and the speed-up, per horizon and start."""
    by = {}
    for b in data.get("benchmarks", []):
        m = re.match(r"BM_LbmpcSolve(Tiny)?(Warm|Cold)/(\d+)", b["name"])
        if m and "p50_ms" in b:
            by[(m.group(1) or "default", m.group(2), int(m.group(3)))] = b
    rows = []
    for start in ("Warm", "Cold"):
        for n in sorted({k[2] for k in by if k[1] == start}):
            a, t = by.get(("default", start, n)), by.get(("Tiny", start, n))
            if not a or not t:
                continue
            target = SOLVE_TARGET_P99_MS.get(n) if start == "Warm" else None
            met = "" if target is None else ("yes" if a["p99_ms"] <= target else "no")
            rows.append("| %d | %s | %s / %s | %s / %s | %.1fx / %.1fx | %s | %s | %s |" % (
                n, start.lower(), fmt(a["p50_ms"]), fmt(a["p99_ms"]), fmt(t["p50_ms"]), fmt(t["p99_ms"]),
                t["p50_ms"] / a["p50_ms"], t["p99_ms"] / a["p99_ms"], fmt(a.get("iters_mean", "")),
                "" if target is None else fmt(target), met))
    if not rows:
        return ""
    head = ("\nRiccati step (the default, `solver: \"riccati\"`) against TinySolver's dense step "
            "(BM_LbmpcSolveTiny*, the baseline), same states, same run:\n\n"
            "| N | start | Riccati p50 / p99 [ms] | TinySolver p50 / p99 [ms] | speed-up p50 / p99 | iterations (mean) | target p99 [ms] | met |\n"
            "|---|---|---|---|---|---|---|---|")
    return head + "\n" + "\n".join(rows) + "\n"


def peer_weight(variant, b):
    """The Y column of an IPOPT peer row."""
    y = fmt(b["input_weight"]) if "input_weight" in b else "?"
    return y + (" (the default job's)" if variant else " (profile, ideal sensors)")


def ipopt_peer(data):
    """BM_IpoptPeer/N as one row each: issue #14's goals beside the figures."""
    rows = []
    for b in data.get("benchmarks", []):
        m = re.match(r"BM_IpoptPeer(RealisticY)?/(\d+)", b["name"])
        if not m or "ipopt_p50_ms" not in b:
            continue
        rows.append("| %s | %s | %s / %s | %s / %s | %.0fx / %.0fx | %s / %s / %s | %s %% | %s | %s / %s | %d of %d | %d of %d |" % (
            m.group(2), peer_weight(m.group(1), b), fmt(b["p50_ms"]), fmt(b["p99_ms"]), fmt(b["ipopt_p50_ms"]),
            fmt(b["ipopt_p99_ms"]),
            b["ipopt_p50_ms"] / b["p50_ms"], b["ipopt_p99_ms"] / b["p99_ms"],
            fmt(b["cost_ratio_p50"]), fmt(b["cost_ratio_p99"]), fmt(b["cost_ratio_max"]), fmt(b["cost_within_1pct_pct"]),
            fmt(b["violation_max_n"]), fmt(b.get("feasibility_shift_p99_n", float("nan"))),
            fmt(b.get("feasibility_shift_max_n", float("nan"))), int(b["first_move_violations"]), int(b["solves"]),
            int(b["ipopt_failed"]), int(b["solves"])))
    if not rows:
        return ""
    head = ("\nIPOPT peer (BM_IpoptPeer): Holdfast's shipped LBMPC against IPOPT on the same NLP, same states, same warm "
            "start, same run. Goals: Holdfast >= 10x faster, cost within 1 %, violation below 1e-3 N. Cost ratio: "
            "Holdfast's cost over IPOPT's on the common cost (solves IPOPT finished). Violation: Holdfast's worst, box "
            "and (18) without back-off, N, of the plan solve() hands out; a first move that violates is refused by "
            "the controller's exact check (the secondary law is applied). Since issue #14 solve() moves its solution "
            "into the backed-off box and blends its first move toward u_omega until (18) holds, as it does the warm "
            "start; the penalties' price is then how far that moved a move (restoration shift, p99 / max).\n\n"
            "Y: the input weight of the NLP and of the closed loop that recorded the states; the profile's on ideal "
            "sensors is the printed 1e-2, whose optimum chatters near rest (paper E18); the default job (realistic "
            "sensors) runs at realistic_input_weight.\n\n"
            "| N | Y | Holdfast p50 / p99 [ms] | IPOPT p50 / p99 [ms] | speed-up p50 / p99 | cost ratio p50 / p99 / max | "
            "cost within 1 % | worst violation [N] | restoration shift p99 / max [N] | first moves refused | IPOPT failed |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|")
    return head + "\n" + "\n".join(rows) + "\n"


def constrained_step(data):
    """The constrained step (solver riccati_qp) beside the default, from the
    same run: warm replays of the same states, the IPOPT peer's qp_* figures
    and the default job's 60 s sim."""
    bench = {b["name"].replace("/iterations:1", ""): b for b in data.get("benchmarks", [])}
    rows = []
    for n in (5, 10, 20, 40):
        a, q = bench.get("BM_LbmpcSolveWarm/%d" % n), bench.get("BM_LbmpcSolveQpWarm/%d" % n)
        if not a or not q:
            continue
        target = SOLVE_TARGET_P99_MS.get(n)
        rows.append("| ideal-state replay, warm, N = %d | %s / %s, %s iterations, cost %s | %s / %s, %s iterations, cost %s | %s | %s |" % (
            n, fmt(a["p50_ms"]), fmt(a["p99_ms"]), fmt(a["iters_mean"]), fmt(a["cost_mean"]),
            fmt(q["p50_ms"]), fmt(q["p99_ms"]), fmt(q["iters_mean"]), fmt(q["cost_mean"]),
            "" if target is None else "p99 <= %s ms" % fmt(target),
            "" if target is None else ("yes" if q["p99_ms"] <= target else "no")))
    peers = [(peer, horizon) for peer in ("BM_IpoptPeer", "BM_IpoptPeerRealisticY") for horizon in (5, 20)]
    for name, n in peers:
        b = bench.get("%s/%d" % (name, n))
        if not b or "qp_p50_ms" not in b:
            continue
        n = "%d%s" % (n, ", Y = %s" % fmt(b.get("input_weight", float("nan"))) if name.endswith("RealisticY") else "")
        rows.append("| IPOPT peer, N = %s: p50 / p99 [ms], speed-up over IPOPT p50 / p99 | %s / %s, %.0fx / %.0fx | %s / %s, %.0fx / %.0fx | >= 10x | %s |" % (
            n, fmt(b["p50_ms"]), fmt(b["p99_ms"]), 1.0 / b["ceres_over_ipopt_p50"], 1.0 / b["ceres_over_ipopt_p99"],
            fmt(b["qp_p50_ms"]), fmt(b["qp_p99_ms"]), 1.0 / b["qp_over_ipopt_p50"], 1.0 / b["qp_over_ipopt_p99"],
            "yes" if min(1.0 / b["qp_over_ipopt_p50"], 1.0 / b["qp_over_ipopt_p99"]) >= 10 else "no"))
        rows.append("| IPOPT peer, N = %s: cost ratio p50 / p99 / max, within 1 %% | %s / %s / %s, %s %% | %s / %s / %s, %s %% | within 1 %% | %s |" % (
            n, fmt(b["cost_ratio_p50"]), fmt(b["cost_ratio_p99"]), fmt(b["cost_ratio_max"]), fmt(b["cost_within_1pct_pct"]),
            fmt(b["qp_cost_ratio_p50"]), fmt(b["qp_cost_ratio_p99"]), fmt(b["qp_cost_ratio_max"]),
            fmt(b["qp_cost_within_1pct_pct"]), "yes" if b["qp_cost_within_1pct_pct"] >= 100 else "no"))
        rows.append("| IPOPT peer, N = %s: worst violation, restoring shift max [N] | %s, %s | %s, %s | < 1e-3 N | %s |" % (
            n, fmt(b["violation_max_n"]), fmt(b["feasibility_shift_max_n"]), fmt(b["qp_violation_max_n"]),
            fmt(b["qp_feasibility_shift_max_n"]), "yes" if b["qp_violation_max_n"] < 1e-3 else "no"))
    # The default job's solver is the constrained step (realistic_solver);
    # BM_Sim60sRiccati is the same job with the penalty step.
    a, q = bench.get("BM_Sim60sRiccati"), bench.get("BM_Sim60s")
    if a and q:
        # Issue #14's 0.3 ms is the replay's (above); this row is beside it, not it.
        rows.append("| the default job (its solver: riccati_qp), 60 s sim: solve p99 [ms], times real time | %s, %s | %s, %s | | |" % (
            fmt(a["solve_p99_ms"]), fmt(a["realtime_factor"]), fmt(q["solve_p99_ms"]), fmt(q["realtime_factor"])))
    if not rows:
        return ""
    head = ("\nThe constrained step (`solver: \"riccati_qp\"`: the box and (18) as linear constraints in every step; "
            "the default job's solver, `realistic_solver`; with ideal sensors, at the printed Y, the default is "
            "`riccati`: docs/controllers.md, paper E18) beside the penalty step (`riccati`), same run. The replays "
            "use the same states; in the IPOPT peer each solver has its own warm start and is compared with IPOPT "
            "started from that same plan (the NLP is not convex: from the two starts IPOPT can end in different "
            "local minima); the 60 s sim is the default job (realistic sensors, T200 thrusters, their lag "
            "in the plan). The last column is for the constrained step.\n\n"
            "| figure | riccati (default) | riccati_qp | target | met |\n"
            "|---|---|---|---|---|")
    return head + "\n" + "\n".join(rows) + "\n"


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
