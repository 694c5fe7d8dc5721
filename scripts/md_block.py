#!/usr/bin/env python3
"""Replace a generated block of a Markdown file with standard input.

    scripts/md_block.py FILE.md NAME < block.md

The block is what lies between the lines `<!-- NAME:begin -->` and
`<!-- NAME:end -->` (both kept). The file is written to a temporary name and
renamed, so a failure leaves it as it was. Exit 1 when the markers are
missing or out of order."""

import os
import sys


def main(argv):
    if len(argv) != 3 or argv[1] in ("-h", "--help"):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    path, name = argv[1], argv[2]
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    with open(path, encoding="utf-8") as f:
        text = f.read()
    i, j = text.find(begin), text.find(end)
    if i < 0 or j < i:
        print(f"md_block: {path}: no {begin} ... {end} block", file=sys.stderr)
        return 1
    block = sys.stdin.read().strip("\n")
    text = text[: i + len(begin)] + "\n" + block + "\n" + text[j:]
    tmp = f"{path}.tmp.{os.getpid()}"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
