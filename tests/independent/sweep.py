"""Many draws of every class of independent_logs.py through the CLI: per class the
verdicts from positions and from errors, and lambda_max as a share of the best
quadratic rate (the figures docs/labelled-suite.md quotes).

    /usr/bin/python3 tests/independent/sweep.py build/bin/lyapcert [DRAWS [FIRST_SEED [CLASSES]]]

CLASSES: comma-separated class names to run (default: all). FAMILY=wide in the
environment runs independent_logs.wide_cases instead (wider draws, not run by ctest).
"""
import json
import os
import subprocess
import sys
import tempfile
from collections import Counter

import independent_logs


def main():
    cli = sys.argv[1]
    draws = int(sys.argv[2]) if len(sys.argv) > 2 else 10
    first = int(sys.argv[3]) if len(sys.argv) > 3 else 101
    only = set(sys.argv[4].split(",")) if len(sys.argv) > 4 else None
    rows = {}
    with tempfile.TemporaryDirectory() as folder:
        for seed in range(first, first + draws):
            family = independent_logs.wide_cases if os.environ.get("FAMILY") == "wide" \
                else independent_logs.cases
            for case in family(seed):
                if only is not None and case.name not in only:
                    continue
                path = os.path.join(folder, f"{case.name}_{seed}.csv")
                independent_logs.write_log(path, *independent_logs.simulate(case, seed))
                axes = lambda p: ",".join(f"{p}{k}" for k in range(case.axes))  # noqa: E731
                verdicts = []
                for columns in (["--reference", axes("r"), "--state", axes("x")],
                                ["--error", axes("e")]):
                    out = path + ".json"
                    subprocess.run([cli, "certify", path, *columns, "--json", out, "--quiet"],
                                   check=False)
                    with open(out, encoding="utf-8") as f:
                        verdicts.append(json.load(f))
                row = rows.setdefault(case.name, {"positions": Counter(), "errors": Counter(),
                                                  "shares": [], "label": case.label})
                row["positions"][verdicts[0]["verdict"]] += 1
                row["errors"][verdicts[1]["verdict"]] += 1
                if os.environ.get("SHOW"):
                    print(case.name, seed, verdicts[0]["verdict"], verdicts[0]["lambda_max"] / case.best if case.best else "-")
                if case.best > 0 and verdicts[0]["verdict"] == "certified":
                    row["shares"].append(verdicts[0]["lambda_max"] / case.best)
    print(f"{draws} draws (seeds {first}-{first + draws - 1})")
    for name, row in rows.items():
        shares = row["shares"]
        share = f"{100 * min(shares):.0f}-{100 * max(shares):.0f} %" if shares else "-"
        print(f"{name:28s} {row['label']:11s} positions {dict(row['positions'])}  "
              f"errors {dict(row['errors'])}  lambda_max/best {share}")


if __name__ == "__main__":
    main()
