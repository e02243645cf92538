#!/usr/bin/env python3
"""Checks that two certificates (the .ulg and its CSV equivalent) agree
exactly on everything but where their data came from: verdict, Q, lambda,
level, bounds, evidence. Exit 1 listing the differences."""
import json
import sys

# Fields that name the input (its path, hash and kind) or the run, not the result.
SKIP = {"input", "input_sha256", "run_info", "digest", "options"}


def main():
    a, b = (json.load(open(p)) for p in sys.argv[1:3])
    diffs = [k for k in sorted(set(a) | set(b)) if k not in SKIP and a.get(k) != b.get(k)]
    for k in ("verdict", "Q", "lambda", "level"):
        if k not in a:
            diffs.append(f"{k} missing")
    if diffs:
        for k in diffs:
            print(f"{k}: {json.dumps(a.get(k))[:200]} != {json.dumps(b.get(k))[:200]}")
        return 1
    print(f"same certificate: verdict {a['verdict']}, lambda {a['lambda']}, Q {a['Q']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
