#!/usr/bin/env python3
"""Runs one CLI case: checks the exit code, a pattern on stdout/stderr, that a
file is absent (no partial output), and optionally compares a JSON output with
a golden file structurally (per-field float tolerance; run_info and paths are
skipped)."""
import argparse
import json
import math
import os
import re
import subprocess
import sys

# The digest hashes exact bits; the fields it covers are compared with tolerance.
SKIP = {"run_info", "digest"}
SKIP_PATHS = {("input", "file")}
# The dual weights of the witness are not unique (any optimal dual will do,
# and the solver's path decides which one it returns): compare them loosely.
LOOSE_RTOL = {("convex", "witness"): 1e-3}


def tolerance(path, rtol):
    for prefix, loose in LOOSE_RTOL.items():
        if path[: len(prefix)] == prefix:
            return max(rtol, loose)
    return rtol


def compare(got, want, path, rtol, atol, errors):
    if isinstance(path, tuple) and path in SKIP_PATHS:
        return
    if isinstance(want, dict):
        if not isinstance(got, dict):
            errors.append(f"{'/'.join(map(str, path))}: expected an object")
            return
        for key in want:
            if key in SKIP and len(path) == 0:
                continue
            if key not in got:
                errors.append(f"{'/'.join(map(str, path + (key,)))}: missing")
                continue
            compare(got[key], want[key], path + (key,), rtol, atol, errors)
        for key in got:
            if key not in want and not (key in SKIP and len(path) == 0):
                errors.append(f"{'/'.join(map(str, path + (key,)))}: unexpected field")
    elif isinstance(want, list):
        if not isinstance(got, list) or len(got) != len(want):
            errors.append(f"{'/'.join(map(str, path))}: expected a list of {len(want)}")
            return
        for i, (g, w) in enumerate(zip(got, want)):
            compare(g, w, path + (i,), rtol, atol, errors)
    elif isinstance(want, bool) or want is None or isinstance(want, str):
        if got != want:
            errors.append(f"{'/'.join(map(str, path))}: {got!r} != {want!r}")
    elif isinstance(want, (int, float)):
        if not isinstance(got, (int, float)) or isinstance(got, bool):
            errors.append(f"{'/'.join(map(str, path))}: {got!r} is not a number")
        elif not math.isclose(got, want, rel_tol=tolerance(path, rtol), abs_tol=atol):
            errors.append(f"{'/'.join(map(str, path))}: {got!r} != {want!r}")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--exit", type=int, required=True)
    p.add_argument("--stdout", default=None, help="regex that stdout must match")
    p.add_argument("--stderr", default=None, help="regex that stderr must match")
    p.add_argument("--absent", action="append", default=[], help="file that must not exist after the run")
    p.add_argument("--file-matches", nargs=2, action="append", default=[], metavar=("FILE", "REGEX"),
                   help="a file written by the run whose text must match REGEX")
    p.add_argument("--json", default=None, help="JSON file written by the run")
    p.add_argument("--golden", default=None, help="golden JSON to compare --json with")
    p.add_argument("--rtol", type=float, default=1e-6)
    p.add_argument("--atol", type=float, default=1e-9)
    p.add_argument("--update", action="store_true", help="rewrite the golden file")
    p.add_argument("cmd", nargs=argparse.REMAINDER)
    a = p.parse_args()
    cmd = a.cmd[1:] if a.cmd and a.cmd[0] == "--" else a.cmd
    for f in a.absent + [f for f, _ in a.file_matches] + ([a.json] if a.json else []):
        if os.path.exists(f):
            os.remove(f)
    r = subprocess.run(cmd, capture_output=True, text=True)
    ok = True
    if r.returncode != a.exit:
        print(f"exit code {r.returncode}, expected {a.exit}")
        ok = False
    if a.stdout and not re.search(a.stdout, r.stdout, re.S):
        print(f"stdout does not match {a.stdout!r}")
        ok = False
    if a.stderr and not re.search(a.stderr, r.stderr, re.S):
        print(f"stderr does not match {a.stderr!r}")
        ok = False
    for f, pattern in a.file_matches:
        try:
            with open(f, encoding="utf-8") as fh:
                text = fh.read()
        except OSError as e:
            print(f"{f}: {e}")
            ok = False
            continue
        if not re.search(pattern, text, re.S):
            print(f"{f} does not match {pattern!r}")
            ok = False
    for f in a.absent:
        if os.path.exists(f):
            print(f"{f} exists but must not (partial output)")
            ok = False
    if a.golden:
        with open(a.json) as fh:
            got = json.load(fh)
        if a.update or os.environ.get("LYAPCERT_UPDATE_GOLDEN"):
            with open(a.golden, "w") as fh:
                json.dump(got, fh, indent=2, sort_keys=True)
                fh.write("\n")
        with open(a.golden) as fh:
            want = json.load(fh)
        errors = []
        compare(got, want, (), a.rtol, a.atol, errors)
        if errors:
            print("golden mismatch:\n  " + "\n  ".join(errors[:30]))
            ok = False
    if not ok:
        print("command:", " ".join(cmd))
        print("--- stdout\n" + r.stdout + "--- stderr\n" + r.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
