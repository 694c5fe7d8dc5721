#!/usr/bin/env python3
"""`make report`: the paper's Results section regenerated on libtrav's own
simulator, data and model -> docs/report.md (+ docs/img/report/, docs/report.json).

    python scripts/report/report.py            # the full report (needs data/, see below)
    python scripts/report/report.py --quick    # small version -> out/report-quick/ (< 3 min)
    python scripts/report/report.py --only 3,8 # some items (the others are kept from report.json)

Inputs: the datasets of `make dataset` (data/; DATA=DIR for another), the
shipped weights (WEIGHTS=FILE for others), the real terrains of
../shared/terrains/real.  Simulation products the report makes itself
(ground-truth maps, drive logs) are cached in out/report-cache/ and reused.
--quick makes tiny datasets of its own (2 procedural terrains, 5 s per
vehicle), so it runs on a fresh clone; its numbers mean nothing.

Each item is scripts/report/itemNN_*.py (see common.py).  Exit status 0 when
every item ran, 1 when one failed (the report is still written, with the
failure in its section).
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import subprocess
import sys
import time
import traceback
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from common import ROOT, Ctx, Section, drive_tag, sim_tag, weights_fingerprint, write_json  # noqa: E402

sys.path.insert(0, str(ROOT / "python"))


def items():
    mods = []
    for p in sorted(HERE.glob("item[0-9][0-9]_*.py")):
        mods.append((int(p.name[4:6]), p.stem))
    return mods


def _shown(path) -> str:
    """A path as the report prints it: relative to the repository when inside
    it (the report is read on other machines)."""
    p = Path(path).resolve()
    try:
        return str(p.relative_to(ROOT.resolve()))
    except ValueError:
        return str(path)


def _drives(num: int) -> bool:
    """Whether item num drives the simulator (its module's DRIVES): it is then
    recorded with the steered-drive fingerprint too."""
    stem = dict(items()).get(num)
    return bool(stem) and bool(getattr(importlib.import_module(stem), "DRIVES", False))


def _needs_data(only) -> bool:
    """Whether the items to make read the datasets (every item does unless its
    module says NEEDS_DATA = False)."""
    return any(getattr(importlib.import_module(stem), "NEEDS_DATA", True)
               for num, stem in items() if only is None or num in only)


def quick_data(ctx: Ctx) -> None:
    """Tiny datasets for --quick: 2 procedural terrains (1 training, 1
    validation) and the real patches in tests/data/real, 5 s per vehicle."""
    if (ctx.data / "SHA256SUMS").exists():
        return
    env = dict(os.environ, DURATION="5", NTERRAINS="2", NTRAIN="1",
               REAL_DIR=str(ROOT / "tests" / "data" / "real"))
    subprocess.run([str(ROOT / "scripts" / "gen_data.sh"), str(ctx.data)], cwd=ROOT, env=env,
                   check=True, stdout=subprocess.DEVNULL)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="the small version (out/report-quick/)")
    ap.add_argument("--only", help="comma-separated item numbers")
    ap.add_argument("--out", help="directory of report.md (docs/, or out/report-quick/ with --quick)")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--prepare", action="store_true",
                    help="only make the simulation products items cache (ground truth, drives): "
                         "the items' prepare(); writes no report")
    a = ap.parse_args(argv)

    quick = a.quick or os.environ.get("QUICK", "0") not in ("", "0")
    if quick:
        out = Path(a.out or ROOT / "out" / "report-quick")
        ctx = Ctx(out=out, img=out / "img", cache=out / "cache", data=out / "data",
                  weights=Path(os.environ.get("WEIGHTS", ROOT / "weights" / "trav-default.trvw")),
                  quick=True, threads=a.threads, split_ntrain=1,
                  real_dir=ROOT / "tests" / "data" / "real")   # in the repo: CI has no ../shared
    else:
        out = Path(a.out or ROOT / "docs")
        ctx = Ctx(out=out, img=out / "img" / "report", cache=ROOT / "out" / "report-cache",
                  data=Path(os.environ.get("DATA", ROOT / "data")),
                  weights=Path(os.environ.get("WEIGHTS", ROOT / "weights" / "trav-default.trvw")),
                  quick=False, threads=a.threads)
    for d in (ctx.out, ctx.img, ctx.cache):
        d.mkdir(parents=True, exist_ok=True)
    if not ctx.trav.exists():
        print(f"report: {ctx.trav} is missing (run make first)", file=sys.stderr)
        return 1
    only = {int(x) for x in a.only.split(",")} if a.only else None
    if quick:
        quick_data(ctx)
    elif not (ctx.data / "SHA256SUMS").exists() and _needs_data(only):
        # the datasets first (resumable; about 41 minutes on 2 cores at DURATION=500)
        print(f"report: no finished datasets in {ctx.data}: making them (scripts/gen_data.sh)",
              file=sys.stderr, flush=True)
        subprocess.run([str(ROOT / "scripts" / "gen_data.sh"), str(ctx.data)], cwd=ROOT, check=True)

    if a.prepare:
        for num, stem in items():
            mod = importlib.import_module(stem)
            if (only is None or num in only) and hasattr(mod, "prepare"):
                print(f"report: preparing item {num}: {mod.TITLE}", file=sys.stderr, flush=True)
                mod.prepare(ctx)
        return 0
    jpath = ctx.out / "report.json"
    old = {}
    if only and jpath.exists():
        prev = json.loads(jpath.read_text())
        old = prev.get("items", {})
        for v in old.values():           # which commit made each kept item
            v.setdefault("commit", prev.get("commit", "?"))
        # never mix simulators: kept items must carry this simulator's fingerprint
        # (and the driven items the steered drive's: drive_tag())
        mixed = sorted(int(k) for k, v in old.items()
                       if int(k) not in only and (v.get("fingerprint") != sim_tag() or
                                                  v.get("drive_fingerprint", drive_tag()) != drive_tag()
                                                  or ("drive_fingerprint" not in v and _drives(int(k)))))
        if mixed:
            raise SystemExit(f"report: items {', '.join(map(str, mixed))} of {jpath} were made with "
                             f"another simulator (fingerprint "
                             f"{old[f'{mixed[0]:02d}'].get('fingerprint', 'unknown')}, this one is "
                             f"{sim_tag()}); a report never mixes simulators: run them too "
                             f"(--only {','.join(map(str, sorted(set(mixed) | only)))}) or the whole report")
    results, failed = {}, []
    t_all = time.perf_counter()
    for num, stem in items():
        key = f"{num:02d}"
        if only and num not in only:
            if key in old:
                results[key] = old[key]
            continue
        mod = importlib.import_module(stem)
        t0 = time.perf_counter()
        print(f"report: item {num}: {mod.TITLE} ...", file=sys.stderr, flush=True)
        try:
            sec = mod.run(ctx)
        except Exception as e:  # one item's failure must not lose the others
            traceback.print_exc()
            failed.append(num)
            sec = Section(mod.TITLE, f"**Not produced in this run**: `{type(e).__name__}: "
                                     f"{str(e).splitlines()[0] if str(e) else ''}`")
        sec.seconds = time.perf_counter() - t0
        print(f"report: item {num}: {sec.seconds:.1f} s", file=sys.stderr, flush=True)
        results[key] = {"title": sec.title, "body": sec.body, "numbers": sec.numbers,
                        "differs": sec.differs, "seconds": sec.seconds, "commit": _commit(),
                        "fingerprint": sim_tag()}
        if getattr(mod, "DRIVES", False):
            results[key]["drive_fingerprint"] = drive_tag()
    total = time.perf_counter() - t_all
    wfp, wstate = weights_fingerprint(ctx.weights)
    write_json(jpath, {"quick": quick, "weights": _shown(ctx.weights), "items": results,
                       "seconds": total, "commit": _commit(), "fingerprint": sim_tag(),
                       "weights_fingerprint": wfp, "weights_state": wstate})
    write_markdown(ctx, results, total, (wfp, wstate))
    print(f"report: {ctx.out / 'report.md'} in {total:.0f} s"
          + (f"; items failed: {failed}" if failed else ""), file=sys.stderr)
    return 1 if failed else 0


def _commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, text=True,
                              capture_output=True).stdout.strip() or "unknown"
    except OSError:
        return "unknown"


def write_markdown(ctx: Ctx, results: dict, total: float, weights_fp: tuple[str, str]) -> None:
    lines = ["# The paper's Results on libtrav's simulator, data and model", "",
             "Written by `make report` (scripts/report/report.py); every number below is computed by the "
             "script, none is typed in by hand. Each section puts the paper's figure next to ours and "
             "says where and why they differ.",
             "" if not ctx.quick else "\n**QUICK run**: tiny datasets and grids; the numbers mean nothing.",
             ""]
    for key in sorted(results):
        lines.append(f"- [{int(key)}. {results[key]['title']}](#item-{key})")
    lines.append("")
    diffs = []
    for key in sorted(results):
        r = results[key]
        lines += [f'<a id="item-{key}"></a>', "", f"## {int(key)}. {r['title']}", "", r["body"].rstrip(), "",
                  f"*({r['seconds']:.0f} s in this run)*", ""]
        diffs += [f"{int(key)}. {d}" for d in r.get("differs", [])]
    lines += ["## Where we differ from the paper by more than a third", ""]
    lines += [f"- {d}" for d in diffs] if diffs else ["- none"]
    by_commit = {}
    for key, r in results.items():
        by_commit.setdefault(r.get("commit", _commit()), []).append(str(int(key)))
    if len(by_commit) <= 1:
        lines += ["", f"Report run: {total:.0f} s on this machine ({os.cpu_count()} cores), "
                      f"commit {_commit()}.", ""]
    else:  # a partial run (--only) over an older report
        parts = [f"items {', '.join(v)} at commit {c}" for c, v in by_commit.items()]
        lines += ["", f"Report run: {total:.0f} s on this machine ({os.cpu_count()} cores) for the items "
                      f"of commit {_commit()}; " + "; ".join(parts) + ".", ""]
    wfp, wstate = weights_fp  # (the weights' fingerprint, its state), found once by main
    lines += [f"Simulator: physics fingerprint `{sim_tag()}` (`trav sim fingerprint`) for every item; "
              f"the driven items ({', '.join(str(n) for n, _ in items() if _drives(n))}) with the steered-drive "
              f"fingerprint `{drive_tag()}` (`trav sim fingerprint --drive`). "
              f"Model `{_shown(ctx.weights)}`: trained on data of fingerprint `{wfp}`, {wstate}", ""]
    p = ctx.out / "report.md"
    tmp = p.with_name("report.md.tmp")
    tmp.write_text("\n".join(lines))
    os.replace(tmp, p)


if __name__ == "__main__":
    sys.exit(main())
