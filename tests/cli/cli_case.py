#!/usr/bin/env python3
"""Runs one CLI case: checks the exit code, a pattern on stdout/stderr, that a
file is absent (no partial output), and optionally compares a JSON output with
a golden file (its verdict, reasons and claim to stated tolerances, and its
schema's field names; see compare_golden)."""
import argparse
import difflib
import json
import math
import os
import re
import subprocess
import sys

# A golden file holds what a change must not move silently (docs: the
# certificate's verdict and its claim) and the certificate's field names:
#   "expect": the verdict, the reason and notes, the method, and the claim
#             (Q, lambda, level), compared with the tolerances below;
#   "fields": every field path of the schema ("a/b", lists of objects as
#             "a/[]/b"), which must be present, and no other.
# Loss curves, timings, paths, digests and the version are left out: they
# change with the machine or the release, not with the answer.
EXPECT = ("verdict", "certified", "reason", "notes", "method", "dimension", "axes", "state",
          "Q", "lambda", "level")
# Relative tolerances. The runs are deterministic for one build (fixed seed,
# fixed threads); what moves between compilers and BLAS builds is rounding,
# amplified by the solvers: 1e-6 for the neural/paper claim (Adam's path from a
# fixed seed), 1e-4 for the convex Q (the max-objective optimum is a face of
# optimal points and the solver path picks one, docs/convex.md). Numbers inside
# the reason are printed to 6 digits, so they are compared to 1e-5.
RTOL = {"Q": 1e-6, "lambda": 1e-6, "level": 1e-6, "reason": 1e-5, "notes": 1e-5}
RTOL_CONVEX = {"Q": 1e-4, "lambda": 1e-4, "level": 1e-4, "reason": 1e-3, "notes": 1e-3}
ATOL = 1e-12
NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def field_paths(doc, prefix=""):
    """The schema of a document: its field paths, list elements merged."""
    paths = set()
    if isinstance(doc, dict):
        for key, value in doc.items():
            path = f"{prefix}/{key}" if prefix else key
            paths.add(path)
            paths |= field_paths(value, path)
    elif isinstance(doc, list):
        for value in doc:
            paths |= field_paths(value, f"{prefix}/[]")
    return paths


def schema_paths(doc):
    # The digest lists the covered fields by name: its keys are data, not schema.
    return sorted(p for p in field_paths(doc) if not p.startswith("digest/fields/"))


def golden_of(doc):
    return {"expect": {k: doc[k] for k in EXPECT if k in doc}, "fields": schema_paths(doc)}


def close(got, want, rtol):
    return math.isclose(got, want, rel_tol=rtol, abs_tol=ATOL)


def compare_text(got, want, rtol):
    """Text equal but for its numbers, which agree to rtol."""
    if NUMBER.sub("#", got) != NUMBER.sub("#", want):
        return False
    return all(close(float(g), float(w), rtol)
               for g, w in zip(NUMBER.findall(got), NUMBER.findall(want)))


def compare(got, want, path, rtol, errors):
    where = path or "(document)"
    if isinstance(want, dict):
        if not isinstance(got, dict) or set(got) != set(want):
            errors.append(f"{where}: {got!r} != {want!r}")
            return
        for key in want:
            compare(got[key], want[key], f"{path}/{key}", rtol, errors)
    elif isinstance(want, list):
        if not isinstance(got, list) or len(got) != len(want):
            errors.append(f"{where}: expected a list of {len(want)}, got {got!r}")
            return
        for i, (g, w) in enumerate(zip(got, want)):
            compare(g, w, f"{path}/{i}", rtol, errors)
    elif isinstance(want, str):
        if not isinstance(got, str) or not compare_text(got, want, rtol):
            errors.append(f"{where}: {got!r} != {want!r}")
    elif isinstance(want, bool) or want is None:
        if got != want:
            errors.append(f"{where}: {got!r} != {want!r}")
    elif isinstance(want, (int, float)):
        if not isinstance(got, (int, float)) or isinstance(got, bool) or not close(got, want, rtol):
            errors.append(f"{where}: {got!r} != {want!r}")


def compare_golden(got_doc, golden):
    errors = []
    got = golden_of(got_doc)
    tolerances = RTOL_CONVEX if got_doc.get("method") == "convex" else RTOL
    for key, want in golden["expect"].items():
        if key not in got["expect"]:
            errors.append(f"{key}: missing")
        else:
            compare(got["expect"][key], want, key, tolerances.get(key, 0.0), errors)
    for key in got["expect"]:
        if key not in golden["expect"]:
            errors.append(f"{key}: not in the golden file")
    missing = sorted(set(golden["fields"]) - set(got["fields"]))
    added = sorted(set(got["fields"]) - set(golden["fields"]))
    errors += [f"{p}: missing field" for p in missing]
    errors += [f"{p}: field not in the golden schema" for p in added]
    return errors


def dumps(doc):
    return json.dumps(doc, indent=2, sort_keys=True) + "\n"


def update_golden(path, got_doc):
    """Writes the new golden, prints what changed and returns False: an update
    must be looked at and re-run without LYAPCERT_UPDATE_GOLDEN to pass."""
    new = dumps(golden_of(got_doc))
    old = open(path).read() if os.path.exists(path) else ""
    with open(path, "w") as fh:
        fh.write(new)
    diff = "".join(difflib.unified_diff(old.splitlines(True), new.splitlines(True),
                                        path + " (old)", path + " (new)"))
    print(f"golden {path} rewritten (update mode); re-run without LYAPCERT_UPDATE_GOLDEN to pass")
    print(diff if diff else "(no change)")
    return False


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
            ok = update_golden(a.golden, got) and ok
        else:
            with open(a.golden) as fh:
                errors = compare_golden(got, json.load(fh))
            if errors:
                print("golden mismatch:\n  " + "\n  ".join(errors[:30]))
                ok = False
    if not ok:
        print("command:", " ".join(cmd))
        print("--- stdout\n" + r.stdout + "--- stderr\n" + r.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
