#!/usr/bin/env python3
"""Writes a copy of a certificate with fields changed, as a hostile or careless
editor would: tamper.py IN OUT PATH=JSON ... where PATH is a '/'-separated
path into the document (list indexes as numbers) and JSON the new value
(DELETE removes the field), or TEXT=OLD=>NEW: a textual replacement in the
written file, for what a JSON library would not write (1e400)."""
import json
import sys


def main():
    src, dst, *edits = sys.argv[1:]
    with open(src, encoding="utf-8") as f:
        doc = json.load(f)
    texts = [e[len("TEXT="):].split("=>", 1) for e in edits if e.startswith("TEXT=")]
    for edit in (e for e in edits if not e.startswith("TEXT=")):
        path, value = edit.split("=", 1)
        keys = [int(k) if k.isdigit() else k for k in path.strip("/").split("/")]
        node = doc
        for k in keys[:-1]:
            node = node[k]
        if value == "DELETE":
            del node[keys[-1]]
        else:
            node[keys[-1]] = json.loads(value)
    text = json.dumps(doc, indent=2)
    for old, new in texts:
        if old not in text:
            sys.exit(f"tamper.py: {old!r} not found")
        text = text.replace(old, new, 1)
    with open(dst, "w", encoding="utf-8") as f:
        f.write(text)


if __name__ == "__main__":
    main()
