#!/usr/bin/python3
"""What scalar Eigen costs (issue #15): the shipped build has Eigen's explicit
vectorisation off (HOLDFAST_EIGEN_VECTORIZE=OFF, EIGEN_DONT_VECTORIZE) so that
amd64 and arm64 compute the same bits. This builds holdfast_bench once more
with it on, in BUILD-vectorized/, and times the LBMPC solves and the 60 s sim
run in both, in the same run. Writes the `eigen` section of bench/results.md.

usage: bench_eigen.py CHECKOUT BUILD_DIR JOBS
"""
import json
import os
import subprocess
import sys

import bench_report

FILTER = "BM_LbmpcSolveWarm/(5|20|40)/|BM_LbmpcSolveCold/20/|BM_Sim60s"


def run(cmd, **kw):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)
    if r.returncode != 0:
        sys.stderr.write(r.stdout[-4000:])
        raise SystemExit("bench eigen: %s: exit %d" % (" ".join(cmd), r.returncode))
    return r.stdout


def bench(binary, out):
    run([binary, "--benchmark_filter=" + FILTER, "--benchmark_out=" + out, "--benchmark_out_format=json"])
    with open(out) as f:
        return json.load(f)


def main():
    if len(sys.argv) != 4:
        raise SystemExit(__doc__)
    root, build, jobs = sys.argv[1:4]
    vec = build.rstrip("/") + "-vectorized"
    print("bench eigen: building holdfast_bench with Eigen's vectorisation on in %s" % vec, file=sys.stderr)
    if not os.path.exists(os.path.join(vec, "build.ninja")):
        run(["cmake", "-S", root, "-B", vec, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release", "-DHOLDFAST_EIGEN_VECTORIZE=ON"])
    run(["cmake", "--build", vec, "--target", "holdfast_bench", "-j", jobs])
    merged = None
    for label, b in (("scalar (shipped)", build), ("vectorised", vec)):
        print("bench eigen: %s" % label, file=sys.stderr)
        data = bench(os.path.join(b, "bin", "holdfast_bench"), os.path.join(b, "bench-eigen.json"))
        for row in data["benchmarks"]:
            row["name"] = "%s: %s" % (label, row["name"])
        if merged is None:
            merged = data
        else:
            merged["benchmarks"].extend(data["benchmarks"])
    note = ("The same benchmarks (see Controllers) from two builds of the same commit: the shipped one, Eigen "
            "scalar (EIGEN_DONT_VECTORIZE, so that the amd64 and arm64 packages compute the same trajectory: "
            "deploy/README.md, \"The package\"), and one with -DHOLDFAST_EIGEN_VECTORIZE=ON (SSE2 here).")
    bench_report.write_section(os.path.join(root, "bench", "results.md"), "eigen",
                               "Eigen scalar against vectorised (tools/holdfast bench eigen)", merged, note)


if __name__ == "__main__":
    main()
