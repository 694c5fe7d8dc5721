"""Shared plumbing of `make report` (scripts/report/report.py).

Every item of the report is one module `itemNN_name.py` with

    TITLE = "..."                   # the section heading
    def run(ctx: Ctx) -> Section    # compute, write figures, return the text

An item computes its numbers (through `trav` and the libtrav Python package),
writes its figures under ctx.img (PNG), and returns a Section whose markdown
holds the numbers as the script computed them: nothing in docs/report.md is
written by hand.  Expensive simulation products (ground-truth maps, drive
logs) are cached under ctx.cache with the inputs in their name, so a second
`make report` only redoes what changed.

ctx.quick selects the small version (`make report QUICK=1`, run by
tests/cli/test_report_quick.sh): tiny datasets made on the spot, few points,
one heading; its numbers mean nothing, it only proves the script runs.
"""

from __future__ import annotations

import json
import os
import shlex
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
# simulation products committed because they take hours (the ground-truth maps
# of item 3): ctx.cached copies a missing product from here; every name
# carries the simulator's fingerprint, so a physics change never reuses one
SEED_CACHE = ROOT / "report-cache"


@dataclass
class Section:
    title: str
    body: str                          # markdown, figures linked relative to report.md
    numbers: dict = field(default_factory=dict)   # what report.json records
    differs: list = field(default_factory=list)   # "ours vs paper" lines off by more than a third
    seconds: float = 0.0


class ReportError(RuntimeError):
    pass


@dataclass
class Ctx:
    out: Path            # report.md goes here (docs/ or out/report-quick/)
    img: Path            # figures (docs/img/report/ or out/report-quick/img/)
    cache: Path          # simulation products kept between runs
    data: Path           # datasets: procedural/*.trd, real/*.trd, terrains/*.tif
    weights: Path
    quick: bool
    threads: int = 0
    trav: Path = Path(os.environ.get("TRAV", ROOT / "bin" / "trav"))  # the trav of the build under test
    real_dir: Path = ROOT.parent / "shared" / "terrains" / "real"
    log: list = field(default_factory=list)     # (command, seconds) of every trav call
    split_ntrain: int = 0   # > 0: seeds <= this are training (--quick), else the weights' record

    # --- running trav -------------------------------------------------
    def trav_run(self, *args, quiet: bool = True, check: bool = True, capture: bool = True) -> str:
        """Run `trav ARGS...`; returns its stdout.  Raises ReportError with
        the command and its stderr when it fails (and check is set)."""
        cmd = [str(self.trav)] + [str(a) for a in args]
        t0 = time.perf_counter()
        r = subprocess.run(cmd, cwd=ROOT, text=True,
                           stdout=subprocess.PIPE if capture else None,
                           stderr=subprocess.PIPE)
        dt = time.perf_counter() - t0
        self.log.append((" ".join(shlex.quote(c) for c in cmd[1:]), dt))
        if check and r.returncode != 0:
            raise ReportError(f"trav {' '.join(cmd[1:])} failed ({r.returncode}):\n{r.stderr.strip()}")
        if not quiet and r.stderr:
            sys.stderr.write(r.stderr)
        return r.stdout if capture else ""

    def trav_try(self, *args) -> tuple[int, str, str]:
        """Run `trav ARGS...` and return (exit status, stdout, stderr) without
        raising: for commands whose refusal is an answer (trav plan)."""
        cmd = [str(self.trav)] + [str(a) for a in args]
        t0 = time.perf_counter()
        r = subprocess.run(cmd, cwd=ROOT, text=True, capture_output=True)
        self.log.append((" ".join(shlex.quote(c) for c in cmd[1:]), time.perf_counter() - t0))
        return r.returncode, r.stdout, r.stderr

    def cached(self, name: str, make) -> Path:
        """ctx.cache/NAME, made by make(tmp_path) when missing (then renamed,
        so an interrupted run leaves no half-written file under the name).
        The seconds make() took are kept beside it (NAME.time.json, see
        made_in), so timings survive the cache."""
        p = self.cache / name
        if p.exists():
            return p
        p.parent.mkdir(parents=True, exist_ok=True)
        seed = SEED_CACHE / name        # committed products (report-cache/README.md)
        if not self.quick and seed.exists():
            shutil.copyfile(seed, p)
            t = seed.with_name(seed.name + ".time.json")
            if t.exists():
                shutil.copyfile(t, p.with_name(p.name + ".time.json"))
            return p
        tmp = p.with_name(p.stem + ".part" + p.suffix)
        if tmp.exists():
            tmp.unlink()
        t0 = time.perf_counter()
        make(tmp)
        dt = time.perf_counter() - t0
        write_json(p.with_name(p.name + ".time.json"),
                   {"seconds": dt, "cores": os.cpu_count(), "threads": self.threads,
                    "made": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())})
        os.replace(tmp, p)
        return p

    def made_in(self, p: Path) -> float | None:
        """The seconds ctx.cached took to make P (None if unknown)."""
        q = p.with_name(p.name + ".time.json")
        try:
            return float(json.loads(q.read_text())["seconds"])
        except (OSError, ValueError, KeyError):
            return None

    def fig(self, name: str) -> Path:
        self.img.mkdir(parents=True, exist_ok=True)
        return self.img / name

    def rel(self, p: Path) -> str:
        return os.path.relpath(p, self.out)

    # --- datasets ------------------------------------------------------
    def validation_terrains(self) -> list:
        """The validation terrains' GeoTIFFs: those of the validation datasets,
        or where no dataset is made yet (`report.py --prepare --only 3` before
        `make dataset`) the same files made as scripts/gen_data.sh makes them:
        `trav terrain procedural --seed S` for S = NTRAIN+1..NTERRAINS (31..40)."""
        if self.quick or any((self.data / "procedural").glob("*.trd")):
            return [self.terrain_of(f) for f in self.datasets("validation")]
        ntrain, nterr = int(os.environ.get("NTRAIN", 30)), int(os.environ.get("NTERRAINS", 40))
        out = []
        for s in range(ntrain + 1, nterr + 1):
            t = self.data / "terrains" / f"proc_{s:02d}.tif"
            if not t.exists():
                t.parent.mkdir(parents=True, exist_ok=True)
                self.trav_run("terrain", "procedural", "--seed", s, "-o", t)
            out.append(str(t))
        return out

    def datasets(self, group: str) -> list:
        """The .trd files of a group: training / validation (split by the
        weights' provenance) or generalization (data/real)."""
        if group == "generalization":
            return sorted(str(p) for p in (self.data / "real").glob("*.trd"))
        files = sorted(str(p) for p in (self.data / "procedural").glob("*.trd"))

        def seed(f):
            return int(Path(f).stem.split("_")[-1])
        if self.split_ntrain > 0:
            return [f for f in files if (seed(f) <= self.split_ntrain) == (group == "training")]
        import libtrav
        with libtrav.Network(str(self.weights)) as net:
            meta = net.info.get("dataset", "")
        want, key = set(), {"training": "train:", "validation": "validation:"}[group]
        for part in meta.split(";"):
            part = part.strip()
            if part.startswith(key):
                want = {s.strip() for s in part[len(key):].split(",") if s.strip()}
        if not want:       # weights without a split record: seeds <= 30 train, the rest validate
            return [f for f in files if (seed(f) <= 30) == (group == "training")]
        return [f for f in files if os.path.basename(f) in want]

    def terrain_of(self, trd: str) -> str:
        """The terrain GeoTIFF a dataset was recorded on."""
        stem = Path(trd).stem
        cand = [self.data / "terrains" / f"{stem}.tif", self.real_dir / f"{stem}.tif"]
        for c in cand:
            if c.exists():
                return str(c)
        raise ReportError(f"no terrain for {trd} (looked in {', '.join(map(str, cand))})")


# --- small helpers -----------------------------------------------------



_TAGS: dict = {}


def _fingerprint(*flags) -> str:
    """The last word of `trav sim fingerprint FLAGS` (16 hex digits), once per
    run; "no-simulator" for a core build (nothing simulated can be cached or
    mixed)."""
    if flags not in _TAGS:
        trav = os.environ.get("TRAV", str(ROOT / "bin" / "trav"))
        r = subprocess.run([trav, "sim", "fingerprint", *flags], capture_output=True, text=True)
        words = r.stdout.split()
        if r.returncode != 0 and "without Bullet" in r.stderr:
            _TAGS[flags] = "no-simulator"
        elif r.returncode != 0 or not words or len(words[-1]) != 16:
            raise ReportError(" ".join(["trav sim fingerprint", *flags]) + " failed: "
                              + (r.stderr.strip() or r.stdout.strip()))
        else:
            _TAGS[flags] = words[-1]
    return _TAGS[flags]


def sim_tag() -> str:
    """The physics fingerprint of the simulator under test (`trav sim
    fingerprint`, docs/validation.md): part of the cache names of everything
    simulated (truth maps, drives), so that a physics change never reuses
    results of the simulator before it, and recorded with every item so that
    a report never mixes simulators."""
    return _fingerprint()


def drive_tag() -> str:
    """The steered drive's fingerprint (`trav sim fingerprint --drive`): the
    physics fingerprint's scenarios, two steady turns and two drives of the
    drive tool hashed together. Part of the cache names of every `trav sim
    drive` result and recorded by the driven items (5, 6, 11) and the route
    benchmark: a change of steered driving alone (which collection and truth
    never use, so sim_tag() keeps) never reuses the drives made before it."""
    return _fingerprint("--drive")


_TRAV_TAG = None


def trav_tag() -> str:
    """A short hash of the trav executable, for the cache names of products a
    rebuilt trav may make differently without a physics change (plans: their
    statistics are the planner's)."""
    global _TRAV_TAG
    if _TRAV_TAG is None:
        import hashlib
        trav = os.environ.get("TRAV", str(ROOT / "bin" / "trav"))
        _TRAV_TAG = hashlib.sha1(Path(trav).read_bytes()).hexdigest()[:8]
    return _TRAV_TAG


def weights_fingerprint(weights) -> tuple[str, str]:
    """(the weights' sim.fingerprint or 'unknown', the state line of trav sweep --info)."""
    trav = os.environ.get("TRAV", str(ROOT / "bin" / "trav"))
    r = subprocess.run([trav, "sweep", "--info", "--weights", str(weights)], capture_output=True, text=True)
    fp, state = "unknown", ""
    for line in r.stdout.splitlines():
        if line.startswith("  sim.fingerprint = "):
            fp = line.split("=", 1)[1].strip()
        if line.startswith("this simulator  fingerprint"):
            state = line.split(":", 1)[1].strip() if ":" in line else line
    return fp, state


def md_table(header, rows) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for r in rows:
        out.append("| " + " | ".join(str(c) for c in r) + " |")
    return "\n".join(out)


def pct(x, nd=1) -> str:
    return "-" if x is None or not np.isfinite(x) else f"{100 * x:.{nd}f}"


def differs(name: str, ours: float, paper: float, unit: str = "") -> str | None:
    """A line for the closing list when ours is off the paper's by more than
    a third of the paper's value, else None."""
    if paper == 0 or not np.isfinite(ours):
        return None
    if abs(ours - paper) > abs(paper) / 3:
        return f"{name}: ours {ours:.3g}{unit}, paper {paper:.3g}{unit}"
    return None


def read_maps(path):
    """A multi-band GeoTIFF written by trav (sweep, truth, compare): the
    bands as float32 (nodata -> nan), their descriptions and the GDAL
    geotransform.  tifffile reads it; descriptions come from the GDAL
    metadata tag."""
    import tifffile
    import xml.etree.ElementTree as ET
    with tifffile.TiffFile(path) as tf:
        page = tf.pages[0]
        a = page.asarray().astype(np.float32)
        tags = page.tags
        nodata = None
        if "GDAL_NODATA" in tags:
            try:
                nodata = float(tags["GDAL_NODATA"].value.strip("\x00 "))
            except ValueError:
                nodata = None
        desc, meta = {}, {}
        if "GDAL_METADATA" in tags:
            root = ET.fromstring(tags["GDAL_METADATA"].value)
            for it in root.iter("Item"):
                if it.get("role") == "description":
                    desc[int(it.get("sample", 0))] = it.text or ""
                elif it.get("sample") is None:
                    meta[it.get("name")] = it.text or ""
        scale = tags["ModelPixelScaleTag"].value if "ModelPixelScaleTag" in tags else None
        tie = tags["ModelTiepointTag"].value if "ModelTiepointTag" in tags else None
    if a.ndim == 2:
        a = a[None]
    elif a.shape[-1] < a.shape[0] and a.ndim == 3 and page.planarconfig == 1:
        a = np.moveaxis(a, -1, 0)        # contiguous (pixel-interleaved) storage
    if nodata is not None:
        a[a == nodata] = np.nan
    gt = None
    if scale is not None and tie is not None:
        gt = (tie[3] - tie[0] * scale[0], scale[0], 0.0, tie[4] + tie[1] * scale[1], 0.0, -scale[1])
    return a, [desc.get(i, "") for i in range(a.shape[0])], gt, meta


def write_json(path: Path, obj) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w") as fh:
        json.dump(obj, fh, indent=1, default=float)
    os.replace(tmp, path)


def plt():
    """matplotlib with the Agg backend (headless)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as p
    p.rcParams.update({"figure.dpi": 110, "savefig.bbox": "tight", "font.size": 9})
    return p


def spearman(a, b) -> float:
    """Spearman's rank correlation (average ranks for ties)."""
    def rank(x):
        x = np.asarray(x, np.float64)
        o = np.argsort(x, kind="mergesort")
        r = np.empty(len(x))
        r[o] = np.arange(len(x))
        xs = x[o]
        # average the ranks of ties
        b0 = np.r_[0, np.flatnonzero(np.diff(xs)) + 1]
        b1 = np.r_[b0[1:], len(x)]
        avg = (b0 + b1 - 1) / 2.0
        r[o] = np.repeat(avg, b1 - b0)
        return r
    ra, rb = rank(a), rank(b)
    ra -= ra.mean()
    rb -= rb.mean()
    d = np.sqrt((ra * ra).sum() * (rb * rb).sum())
    return float((ra * rb).sum() / d) if d > 0 else float("nan")


def load_terrain(path):
    """A GeoTIFF terrain as a libtrav.HeightMap (float64 heights, the file's
    geotransform; GDAL nodata -> NaN)."""
    import libtrav
    a, _, gt, _ = read_maps(path)
    if gt is None:
        raise ReportError(f"{path}: no georeference")
    return libtrav.HeightMap.from_transform(a[0].astype(np.float64), gt)


def grid_points(gt, shape):
    """Map coordinates (x, y) of the pixel centres of a raster (row 0 north)."""
    ny, nx = shape
    x = gt[0] + (np.arange(nx) + 0.5) * gt[1]
    y = gt[3] + (np.arange(ny) + 0.5) * gt[5]
    return np.meshgrid(x, y)


def pitch_along(hm, x, y, heading_rad, threads=0):
    """Slope along the driving direction (rise / run, + = uphill) of the
    10 x 5 m patch at each pose: the least-squares gradient of the patch's
    heights over its forward offsets.  NaN where the patch leaves the map."""
    import libtrav
    from libtrav.hmap import patch_offsets
    f = patch_offsets()[..., 0].ravel()
    f = f - f.mean()
    n = x.size
    out = np.full(n, np.nan)
    poses = np.column_stack([x.ravel(), y.ravel(), np.full(n, heading_rad)]).astype(np.float64)
    step = 4096
    for a in range(0, n, step):
        b = min(a + step, n)
        p, ok = libtrav.sample_patches(hm, poses[a:b], threads=threads)
        z = p.reshape(b - a, -1).astype(np.float64)
        g = ((z - z.mean(1, keepdims=True)) * f).sum(1) / (f * f).sum()
        out[a:b] = np.where(ok, g, np.nan)
    return out.reshape(x.shape)
