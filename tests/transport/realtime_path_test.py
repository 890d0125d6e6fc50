#!/usr/bin/python3
"""Transport.RealtimeSamplesTakeSharedMemory (issue #14): the real-time
control profile's samples between two processes on one machine go by shared
memory, not UDP on loopback.

Fast DDS 2.9.1's best-effort (stateless) writer sends a reader on the same
host its samples over UDP on loopback (one sendto per sample); the realtime
writer profile of deploy/dds/qos.xml is reliable for that reason, and its
best-effort readers then get them by shared memory. This runs
holdfast-logger (real-time readers) and holdfast_bench_flood (real-time
writers, 2000 samples/s for 2 s) alone in a fresh network namespace, where
/proc/net/snmp counts only their datagrams, and requires far fewer UDP
datagrams than samples (discovery and liveliness stay on UDP: a few dozen).

usage: realtime_path_test.py ROOT BIN_DIR
Exit 77 with HOLDFAST_SKIP(netns-no-root) when network namespaces are not
allowed.
"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import domainlock  # noqa: E402  (shared memory is not per network namespace: a domain of its own)

INNER = r"""
set -e
ip link set lo up
udp() { awk '/^Udp:/ {n++} /^Udp:/ && n == 2 {print $5}' /proc/net/snmp; }
"$BIN/holdfast-logger" --config "$ROOT/deploy/config/sasuv6.pbtxt" --domain "$DOMAIN" --realtime --run-id path-test \
  --mode bench --out "$TMP/path.lcm" > "$TMP/logger.out" 2> "$TMP/logger.err" &
logger=$!
for i in $(seq 200); do grep -q READY "$TMP/logger.out" && break; sleep 0.05; done
grep -q READY "$TMP/logger.out" || { echo "holdfast-logger did not start"; cat "$TMP/logger.err"; exit 1; }
before=$(udp)
"$BIN/holdfast_bench_flood" "$DOMAIN" "$ROOT/deploy/dds/sil.xml" 2000 2 > "$TMP/flood.out"
after=$(udp)
kill -INT $logger; wait $logger
echo "{\"udp_out_datagrams\": $((after - before)), \"flood\": $(tail -1 "$TMP/flood.out")}"
"""


def main():
    root, bin_dir = sys.argv[1], sys.argv[2]
    if os.geteuid() != 0:
        print("HOLDFAST_SKIP(netns-no-root): a network namespace of its own needs root")
        return 77
    domain, lock = domainlock.reserve()
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, ROOT=root, BIN=bin_dir, TMP=tmp, DOMAIN=str(domain))
        r = subprocess.run(["unshare", "--net", "bash", "-c", INNER], capture_output=True, text=True, env=env, timeout=120)
        if r.returncode != 0 and "unshare failed" in r.stderr:
            print("HOLDFAST_SKIP(netns-no-root): unshare --net refused: " + r.stderr.strip())
            return 77
        if r.returncode != 0:
            print(r.stdout + r.stderr)
            print("FAILED: the namespace's run exited %d" % r.returncode)
            return 1
        d = json.loads(r.stdout.strip().splitlines()[-1])
    os.close(lock)
    published = d["flood"]["published"]
    best_effort = sum(v for k, v in published.items() if not k.endswith("controller_status"))
    udp = d["udp_out_datagrams"]
    print("real-time samples published: %d (%s); UDP datagrams sent meanwhile: %d" % (best_effort, published, udp))
    if udp > best_effort / 20:
        print("FAILED: the real-time profile's samples went by UDP on loopback (%d datagrams for %d samples); "
              "deploy/dds/qos.xml's realtime writer must be RELIABLE (a best-effort writer sends UDP)" % (udp, best_effort))
        return 1
    print("PASSED")
    return 0


if __name__ == "__main__":
    sys.exit(main())
