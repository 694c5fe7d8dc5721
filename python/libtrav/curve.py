"""A training run's learning curve as a markdown table (weights/README.md).

    python -m libtrav.curve runs/train-trav-default            # print the table
    python -m libtrav.curve runs/train-trav-default --update weights/README.md [--marker curve]

The run is a training --workdir (its curve.json, else log.csv), or either
file.  One row per epoch: the records trained so far in passes over the
training records, the rate, the training error (eval mode on the fixed
training sample of --fit-records when the run has it, else the running mean
over the epoch's batches, with dropout on: the header says which) and the
validation error, each plain (loss = mean of L, E, A, then L, E, A) and
L-balanced (the mean over 10 bins of the true L of each bin's error, as
libtrav.evaluate computes it), x 100 (%).  The exported (selected) epoch is
in bold.  --update replaces the text between `<!-- MARKER:begin -->` and
`<!-- MARKER:end -->` in the file (both must be there).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
from .outfile import replacing


def load_run(path: str) -> dict:
    """{"rows": [...], ...} of a run directory, curve.json or log.csv."""
    if os.path.isdir(path):
        j = os.path.join(path, "curve.json")
        path = j if os.path.exists(j) else os.path.join(path, "log.csv")
    if path.endswith(".json"):
        with open(path) as f:
            run = json.load(f)
    else:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        run = {"rows": rows}
    rows = []
    for r in run.get("rows", []):
        rows.append({k: _num(v) for k, v in r.items()})
    run["rows"] = rows
    if run.get("best_epoch") is None and rows:
        flagged = [r["epoch"] for r in rows if r.get("best") == 1]
        if flagged:
            run["best_epoch"] = flagged[-1]
    return run


def _num(v):
    if isinstance(v, (int, float)) or v is None:
        return v
    try:
        f = float(v)
    except ValueError:
        return v
    return int(f) if f.is_integer() and "." not in str(v) else f


def _pct(r, k):
    v = r.get(k)
    return "-" if v is None or v == "" else f"{100 * float(v):.1f}"


def markdown(run: dict) -> str:
    rows = run["rows"]
    if not rows:
        return "(no epochs)\n"
    fit = all("fit_loss" in r and r["fit_loss"] not in (None, "") for r in rows)
    tr = "fit" if fit else "train"
    tr_name = ("training (eval mode, fixed sample)" if fit
               else "training (running, dropout on)")
    groups = [(tr, tr_name), ("val", "validation")]
    head = ["epoch", "passes", "lr"]
    for _, name in groups:
        head += [f"{name} loss", "L", "E", "A", "L-balanced loss", "L", "E", "A"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    best = run.get("best_epoch")
    for r in rows:
        ep = str(r["epoch"])
        cells = [f"**{ep}**" if best is not None and r["epoch"] == best else ep,
                 f"{float(r['passes']):.2f}" if r.get("passes") not in (None, "") else "-",
                 f"{float(r['lr']):.0e}" if r.get("lr") not in (None, "") else "-"]
        for p, _ in groups:
            cells += [_pct(r, f"{p}_loss"), _pct(r, f"{p}_L"), _pct(r, f"{p}_E"),
                      _pct(r, f"{p}_A"), _pct(r, f"{p}_bal_loss"), _pct(r, f"{p}_bal_L"),
                      _pct(r, f"{p}_bal_E"), _pct(r, f"{p}_bal_A")]
        out.append("| " + " | ".join(cells) + " |")
    notes = ["Mean absolute errors x 100 (%); L-balanced: the mean over 10 bins of the true L."]
    if run.get("epoch_definition"):
        notes.append(f"An epoch: {run['epoch_definition']}.")
    if best is not None:
        notes.append(f"Exported: epoch {best} (bold), by the {run.get('select', 'natural')} "
                     "validation loss.")
    if run.get("stop_reason"):
        notes.append({"epochs": "Stopped at --epochs.",
                      "patience": f"Stopped early: no better validation loss in "
                                  f"{run.get('patience')} epochs.",
                      "max-time": "Stopped at --max-time."}.get(run["stop_reason"],
                                                                f"Stopped: {run['stop_reason']}."))
    if run.get("sim.fingerprint"):
        notes.append(f"Data: sim.fingerprint {run['sim.fingerprint']}.")
    return "\n".join(out) + "\n\n" + " ".join(notes) + "\n"


def update(path: str, marker: str, text: str) -> None:
    """Replace the text between the marker comments in a file."""
    b, e = f"<!-- {marker}:begin -->", f"<!-- {marker}:end -->"
    with open(path) as f:
        s = f.read()
    i, j = s.find(b), s.find(e)
    if i < 0 or j < i:
        raise SystemExit(f"curve: {path} has no {b} ... {e} section")
    s = s[:i + len(b)] + "\n" + text + s[j:]
    with replacing(path) as tmp, open(tmp, "w") as f:
        f.write(s)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m libtrav.curve", description=__doc__.split("\n")[0])
    ap.add_argument("run", help="training --workdir, or its curve.json / log.csv")
    ap.add_argument("--update", metavar="FILE", help="write the table into FILE between the markers")
    ap.add_argument("--marker", default="curve")
    a = ap.parse_args(argv)
    try:
        text = markdown(load_run(a.run))
    except OSError as e:
        raise SystemExit(f"curve: {e}") from None
    if a.update:
        update(a.update, a.marker, text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
