#!/usr/bin/python3
"""Do the solver's CPU-specific versions compute the same trajectory? (issue #14)

On amd64 the solver's hot functions are compiled for AVX-512, AVX2 and the
SSE2 baseline (common/util/vector_clones.h) and the CPU picks one at load
time. They must give the same bits. This runs `holdfast sim` (the default
job, and ideal sensors and thrusters: both state sizes of the Riccati sweeps)
natively and under qemu-x86_64 with CPU models that select the other
versions, and requires sim.csv identical in every column but the timings:
  - native vs `-cpu Haswell` (AVX2, FMA): the widest version here against
    the AVX2 one;
  - native with glibc's libm held to its SSE2 code vs `-cpu Nehalem` (no
    AVX): against the baseline version.
The second pair needs the libm held: glibc picks FMA versions of sin, cos
and tan on CPUs with FMA and AVX2, and those differ from its SSE2 versions
in the last bit now and then (docs/controllers.md: a log recorded on an FMA
machine does not replay bit for bit on an amd64 machine without FMA; that
is glibc's, not these versions'). The tunable does not reach the ifunc
resolvers of GCC's target_clones, which read the CPU themselves.

usage: same_bits_on_every_cpu.py BIN_DIR
Exit 0 same, 1 different (or no qemu-x86_64: `tools/holdfast test` installs
qemu-user-static), 77 (HOLDFAST_SKIP(not-amd64)) on another architecture.
"""
import importlib.util
import os
import platform
import shutil
import subprocess
import sys
import tempfile

# The trajectory comparison (every column but the wall-clock ones) and the
# summary parsing of issue #15's arm64 check, not written again.
_SPEC = importlib.util.spec_from_file_location(
    "arm64_compare", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "deploy", "debian",
                                  "arm64-compare.py"))
arm64_compare = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(arm64_compare)

LIBM_SSE2 = "glibc.cpu.hwcaps=-AVX2,-FMA"


def skip(name, why):
    print("HOLDFAST_SKIP(%s): %s" % (name, why), flush=True)
    sys.exit(77)


def sim(cli, args, runs, prefix=(), env_extra=None):
    env = dict(os.environ, HOLDFAST_RUNS_DIR=runs)
    env.update(env_extra or {})
    cmd = list(prefix) + [cli, "sim", "--json", "--no-plot"] + args
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, timeout=1200)
    if r.returncode != 0:
        raise SystemExit("%s: exit %d\n%s" % (" ".join(cmd), r.returncode, r.stderr[-3000:]))
    summary = arm64_compare.last_json(r.stdout)
    return os.path.join(runs, summary["run_id"], "sim.csv"), summary


def differences(a_path, b_path):
    """None when the trajectories are the same, else where they first differ; and the rows."""
    c = arm64_compare.compare_csv(a_path, b_path)
    if "error" in c:
        return c["error"], 0
    rows = c["rows"][0]
    if c["rows"][0] != c["rows"][1]:
        return "%d rows against %d" % tuple(c["rows"]), rows
    f = c["first_difference"]
    if f is not None:
        return "row %d (t = %s s), columns %s" % (f["row"], f["time_s"], ", ".join(f["columns"])), rows
    return None, rows


def main():
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    cli = os.path.join(sys.argv[1], "holdfast-cli")
    if platform.machine() != "x86_64":
        skip("not-amd64", "the CPU-specific versions exist only on amd64 (%s)" % platform.machine())
    qemu = shutil.which("qemu-x86_64-static") or shutil.which("qemu-x86_64")
    if qemu is None:
        raise SystemExit("qemu-x86_64 is not installed: apt-get install qemu-user-static (tools/holdfast test does)")
    nm = subprocess.run(["nm", "-C", cli], stdout=subprocess.PIPE, text=True, check=True).stdout
    for clone in ("[clone .avx2]", "[clone .default]"):
        if "Mpc::solveRiccati(std::atomic<bool> const*) " + clone not in nm:
            raise SystemExit("%s has no %s version of Mpc::solveRiccati: the build lost its target_clones" % (cli, clone))
    cpu = open("/proc/cpuinfo").read()
    native = "avx512f" if " avx512f" in cpu else "avx2" if " avx2" in cpu else "default"
    failed = False
    with tempfile.TemporaryDirectory(prefix="holdfast-same-bits-") as runs:
        for name, args in (("default job", []), ("ideal sensors and thrusters", ["--sensors", "ideal", "--thrusters", "ideal"])):
            pairs = (
                ("native (%s version)" % native, {}, (), "qemu -cpu Haswell (avx2 version)", {}, (qemu, "-cpu", "Haswell")),
                ("native (%s version), libm SSE2" % native, {"GLIBC_TUNABLES": LIBM_SSE2}, (),
                 "qemu -cpu Nehalem (default version)", {}, (qemu, "-cpu", "Nehalem")),
            )
            for a_name, a_env, a_pre, b_name, b_env, b_pre in pairs:
                a_csv, a_sum = sim(cli, args, runs, a_pre, a_env)
                b_csv, b_sum = sim(cli, args, runs, b_pre, b_env)
                diff, rows = differences(a_csv, b_csv)
                verdict = "the same" if diff is None else "DIFFERENT at " + diff
                print("%s: %s vs %s: %d rows %s (IAE %r / %r)" % (name, a_name, b_name, rows, verdict,
                                                                  a_sum.get("iae"), b_sum.get("iae")), flush=True)
                failed |= diff is not None
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
