#!/usr/bin/python3
"""Fails a test run that skipped a test for a reason not on the named list.

usage: check_skips.py JUNIT_XML ALLOWED_SKIPS_TXT

Every skipped test must print HOLDFAST_SKIP(<name>) with <name> listed in
tests/allowed-skips.txt (issue #10: a fixture whose set-up failed was shown
as skipped and the run still said "100 % tests passed"). Prints each skip
with its reason; exit 0 when all are allowed, 1 otherwise, 2 on bad input.
"""
import re
import sys
import xml.etree.ElementTree as ET


def allowed_names(path):
    names = set()
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if line:
                names.add(line.split()[0])
    return names


def main():
    if len(sys.argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    try:
        cases = ET.parse(sys.argv[1]).getroot().iter("testcase")
        allowed = allowed_names(sys.argv[2])
    except (OSError, ET.ParseError) as e:
        sys.stderr.write("check_skips: %s\n" % e)
        return 2
    bad, ok = [], []
    for case in cases:
        if case.find("skipped") is None and case.get("status") != "notrun":
            continue
        out = case.findtext("system-out") or ""
        names = re.findall(r"HOLDFAST_SKIP\(([^)]*)\)", out)
        why = next((l.strip() for l in out.splitlines() if "HOLDFAST_SKIP(" in l), "no HOLDFAST_SKIP line")
        if names and all(n in allowed for n in names):
            ok.append((case.get("name"), why))
        else:
            bad.append((case.get("name"), why))
    for name, why in ok:
        print("holdfast test: skipped (allowed) %s: %s" % (name, why))
    for name, why in bad:
        print("holdfast test: UNEXPECTED SKIP %s: %s" % (name, why))
    if bad:
        print("holdfast test: %d test(s) skipped for a reason not in %s: a skip that is not on the list is a failure"
              % (len(bad), sys.argv[2]))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
