#!/usr/bin/env python3
"""The paper's Table 2 (model errors) from `python -m libtrav.evaluate --json`.

    scripts/table2.py REPORT.json [--update FILE.md ...]

Prints a Markdown table: training / validation / generalization error, per
measure, plain and L-balanced (the mean over 10 bins of the true L, so poor
and good ground count equally), next to the paper's figures.  With --update,
replaces the block between the lines
    <!-- table2:begin -->  and  <!-- table2:end -->
in each FILE (written to a temporary name, then renamed).
"""
import json
import os
import sys

PAPER = {  # Table 2 of the paper: loss, L, E, A (%)
    "training": (10.3, 12.3, 10.0, 8.4),
    "validation": (10.8, 13.7, 11.1, 7.5),
    "generalization": (7.7, 9.8, 5.4, 7.8),
}
BEGIN, END = "<!-- table2:begin -->", "<!-- table2:end -->"


def table(rep: dict) -> str:
    g = rep["groups"]
    rows = [
        "| | records | loss | L | E | A | L-balanced loss | L | E | A | paper: loss / L / E / A |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name in ("training", "validation", "generalization"):
        if name not in g:
            continue
        x = g[name]
        m = [100 * v for v in x["mae"]]
        b = [100 * v for v in x["mae_balanced"]]
        p = PAPER[name]
        rows.append(
            f"| {name} ({len(x.get('datasets', {}))} sets) | {x['n']:,} | {100 * x['loss']:.1f} | "
            f"{m[0]:.1f} | {m[1]:.1f} | {m[2]:.1f} | {100 * x['loss_balanced']:.1f} | "
            f"{b[0]:.1f} | {b[1]:.1f} | {b[2]:.1f} | {p[0]} / {p[1]} / {p[2]} / {p[3]} |")
    rows.append("")
    rows.append("Errors are mean absolute errors x 100 (%), on every record of each group; the weights: "
                f"`{rep.get('weights', '?')}`.")
    return "\n".join(rows)


def update(path: str, block: str) -> None:
    with open(path, encoding="utf-8") as f:
        text = f.read()
    i, j = text.find(BEGIN), text.find(END)
    if i < 0 or j < i:
        raise SystemExit(f"{path}: no {BEGIN} ... {END} block")
    text = text[: i + len(BEGIN)] + "\n" + block + "\n" + text[j:]
    tmp = f"{path}.tmp.{os.getpid()}"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if len(argv) >= 2 else 2
    with open(argv[1], encoding="utf-8") as f:
        rep = json.load(f)
    block = table(rep)
    print(block)
    if "--update" in argv:
        for p in argv[argv.index("--update") + 1:]:
            update(p, block)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
