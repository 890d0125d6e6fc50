#!/usr/bin/env python3
"""tools/holdfast bench damage: the log commands on damaged logs against the
same commands on an undamaged log of the same size (issue #16's target: no
more than 2x, plus start-up).

A 30 s lockstep SIL log is the undamaged one. Each damaged log has the same
size, with the damage in its middle third:
  sync-flood     repeated sync words (before: a 64 KiB re-read per word)
  random         random bytes
  bad-lengths    every event header's lengths set to 0x7fffffff
  absurd-steps   the undamaged log, then one vehicle state at step 2^31 - 1
                 (before: `log export --csv` walked every step up to it)
Each command runs three times per log; the table gives the fastest, and the
start-up is `log info` on an empty file.
"""
import json
import os
import random
import struct
import subprocess
import sys
import tempfile
import time

import bench_report

SYNC = b"\xED\xA1\xDA\x01"


def run(cmd, env=None):
    t0 = time.monotonic()
    r = subprocess.run(cmd, capture_output=True, text=True, env=env)
    return time.monotonic() - t0, r.returncode, r.stdout + r.stderr


def fastest(cmd, n=3):
    best, rc, out = None, 0, ""
    for _ in range(n):
        t, rc, out = run(cmd)
        best = t if best is None else min(best, t)
    return best, rc, out


def events(b):
    pos = 0
    while pos + 28 <= len(b):
        sync, _num, _ts, cl, dl = struct.unpack(">IqqII", b[pos:pos + 28])
        if sync != 0xEDA1DA01:
            return
        yield pos, cl, dl
        pos += 28 + cl + dl


def damaged(good, kind, rng):
    n = len(good)
    lo, hi = n // 3, 2 * n // 3
    if kind == "sync-flood":
        return good[:lo] + SYNC * ((hi - lo) // 4) + good[lo + 4 * ((hi - lo) // 4):]
    if kind == "random":
        return good[:lo] + bytes(rng.getrandbits(8) for _ in range(hi - lo)) + good[hi:]
    if kind == "bad-lengths":
        b = bytearray(good)
        for pos, _cl, _dl in list(events(good)):
            if lo <= pos < hi:
                b[pos + 20:pos + 28] = b"\x7f\xff\xff\xff\x7f\xff\xff\xff"
        return bytes(b)
    raise ValueError(kind)


def absurd_step(good):
    """The last vehicle_state event again with its step field (1, varint) set to 2^31 - 1."""
    last = None
    for pos, cl, dl in events(good):
        if good[pos + 28:pos + 28 + cl] == b"rt/holdfast/vehicle_state":
            last = (pos, cl, dl)
    pos, cl, dl = last
    data = good[pos + 28 + cl:pos + 28 + cl + dl]
    assert data[0] == 0x08, "vehicle_state's first field is not the step"
    i = 1
    while data[i] & 0x80:
        i += 1
    step = 2 ** 31 - 1
    varint = bytearray()
    while True:
        byte = step & 0x7F
        step >>= 7
        varint.append(byte | (0x80 if step else 0))
        if not step:
            break
    data = b"\x08" + bytes(varint) + data[i + 1:]
    header = good[pos:pos + 20] + struct.pack(">II", cl, len(data))
    return good + header + good[pos + 28:pos + 28 + cl] + data


def main():
    root, bin_dir = sys.argv[1], sys.argv[2]
    cli = os.path.join(bin_dir, "holdfast-cli")
    rng = random.Random(16)
    figures = {}
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, HOLDFAST_RUNS_DIR=tmp)
        t, rc, out = run([cli, "sil", "--duration", "30", "--no-plot", "--json"], env=env)
        if rc != 0:
            raise SystemExit("bench_damage.py: holdfast sil exited %d:\n%s" % (rc, out[-2000:]))
        log = json.loads(out[out.index("{"):out.rindex("}") + 1])["log"]
        good = open(log, "rb").read()
        logs = {"undamaged": good}
        for kind in ("sync-flood", "random", "bad-lengths"):
            logs[kind] = damaged(good, kind, rng)
        logs["absurd-steps"] = absurd_step(good)
        empty = os.path.join(tmp, "empty.lcm")
        open(empty, "wb").close()
        startup, _, _ = fastest([cli, "log", "info", empty])
        figures["start-up (log info on an empty file) [s]"] = startup
        figures["log size [MiB]"] = len(good) / 2 ** 20
        commands = {
            "log info": lambda p: [cli, "log", "info", p],
            "log export --jsonl": lambda p: [cli, "log", "export", p, "--jsonl", os.path.join(tmp, "out.jsonl")],
            "log export --csv": lambda p: [cli, "log", "export", p, "--csv", os.path.join(tmp, "csv")],
        }
        base = {}
        worst = 0.0
        for name, data in logs.items():
            path = os.path.join(tmp, name + ".lcm")
            with open(path, "wb") as f:
                f.write(data)
            for cmd, make in commands.items():
                t, rc, out = fastest(make(path))
                if rc not in (0, 1):
                    raise SystemExit("bench_damage.py: %s on %s exited %d:\n%s" % (cmd, name, rc, out[-2000:]))
                figures["%s, %s [s]" % (cmd, name)] = t
                if name == "undamaged":
                    base[cmd] = t
                else:
                    ratio = (t - startup) / max(base[cmd] - startup, 1e-3)
                    figures["%s, %s: (t - start-up) / undamaged's" % (cmd, name)] = ratio
                    worst = max(worst, ratio)
        figures["worst ratio (target <= 2)"] = worst
    note = ("A 30 s lockstep SIL log, and damaged logs of the same size (damage in the middle third: repeated sync "
            "words, random bytes, every header's lengths at 0x7fffffff), and the log with one more vehicle state at "
            "step 2^31 - 1. Fastest of three runs of each command; the ratio takes the start-up (log info on an empty "
            "file) off both.")
    bench_report.write_section(os.path.join(root, "bench", "results.md"), "damage",
                               "Damaged logs: log commands against an undamaged log of the same size (tools/holdfast bench damage)",
                               figures, note)


if __name__ == "__main__":
    main()
