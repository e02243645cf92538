#!/usr/bin/env python3
"""Writes a copy of a certificate with fields changed, as a hostile or careless
editor would: tamper.py IN OUT PATH=JSON ... where PATH is a '/'-separated
path into the document (list indexes as numbers) and JSON the new value."""
import json
import sys


def main():
    src, dst, *edits = sys.argv[1:]
    with open(src, encoding="utf-8") as f:
        doc = json.load(f)
    for edit in edits:
        path, value = edit.split("=", 1)
        keys = [int(k) if k.isdigit() else k for k in path.strip("/").split("/")]
        node = doc
        for k in keys[:-1]:
            node = node[k]
        if value == "DELETE":
            del node[keys[-1]]
        else:
            node[keys[-1]] = json.loads(value)
    with open(dst, "w", encoding="utf-8") as f:
        json.dump(doc, f, indent=2)


if __name__ == "__main__":
    main()
