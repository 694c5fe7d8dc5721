"""Train the traversability network (PyTorch) and export it to TRVW.

    python -m libtrav.train --data runs/*.trd --out weights/my.trvw [options]
    python -m libtrav.train --make-proxy DIR [--proxy-terrains 8]   # synthetic data

Data: libtrav datasets (.trd, `trav sim collect`).  Each record is a pose
(x, y, heading), a target speed and the measures L, E, A; the patch is
sampled from the dataset's terrain with the library's own batch sampler
(libtrav.sample_patches -> trav_patch_sample_batch), so training and the C
sweeps see identical inputs.  The terrain of a dataset is found from its
header (`terrain` path, `terrain_grid` = nx,ny,cell,x0,y0, `terrain_crc32`):
a .npy file of heights (ny, nx) next to the given path or in --terrain-dir
(same stem), else the GeoTIFF itself (read with tifffile); the heights must
match terrain_crc32 when the header has it.

Split by terrain (the paper: 30 training, 10 validation terrains):
--val-fraction of the distinct terrains (default 0.25), chosen by the seed,
or explicit --val-data sets.  Records whose patch leaves the terrain are
dropped.  Loss: mean absolute error, L, E, A weighted equally; Adam; the
epoch with the lowest validation loss is exported.  An epoch is a full pass
over the training records unless --epoch-records or --balance say otherwise
(printed at the start).  Early stopping: --patience N epochs without a better
validation loss (--plateau-drops: lower the rate first), --max-time S.  See
docs/model.md.

Every dataset's sim.fingerprint (the simulator that made it) must agree
(else refused, unless --allow-mixed-fingerprints); the weights record it
(sim.fingerprint; "unknown" when the datasets have none).

Outputs in --workdir (default runs/train-<out stem>): log.csv and curve.json
(the learning curve: training and validation MAE, plain and L-balanced, per
measure per epoch; `python -m libtrav.curve` renders it), last.pt (checkpoint,
--resume goes on from it exactly), best.pt; and the exported --out file.  Runs
are deterministic for a seed and thread count.
"""

from __future__ import annotations

import argparse
import csv
import datetime as _dt
import os
import subprocess
import sys
import time

import numpy as np

from .outfile import replacing

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))


# ---------------------------------------------------------------------------
# data

def _load_heights(path: str, header: dict, terrain_dir: str | None):
    """Heights (ny, nx) float32 for a dataset's terrain."""
    tpath = header.get("terrain", "")
    stem = os.path.splitext(os.path.basename(tpath))[0]
    cands = []
    if terrain_dir:
        cands.append(os.path.join(terrain_dir, stem + ".npy"))
    base = tpath if os.path.isabs(tpath) else os.path.join(os.path.dirname(path), tpath)
    for b in (base, tpath):
        cands.append(os.path.splitext(b)[0] + ".npy")
    for c in cands:
        if c and os.path.isfile(c):
            return np.load(c).astype(np.float32), c
    for b in (base, tpath):
        if b and os.path.isfile(b) and b.lower().endswith((".tif", ".tiff")):
            try:
                import tifffile
            except ImportError:
                raise SystemExit(f"{path}: terrain {b} is a GeoTIFF: install tifffile "
                                 "(python/requirements-train.txt) or give a .npy via --terrain-dir")
            return np.asarray(tifffile.imread(b), np.float32), b
    raise SystemExit(f"{path}: terrain {tpath!r} not found (looked for {', '.join(cands)})")


def patch_valid(hm, poses: np.ndarray) -> np.ndarray:
    """For each pose (n, 3), whether its patch lies inside the terrain: the
    test of trav_patch_sample_batch (the four corner sample points inside the
    grid, lib/patch.c), vectorised; the few poses within 1e-6 cells of an edge,
    where numpy's and C's rounding might disagree, are decided by the library
    itself.  (Sampling every patch to learn this took most of the loading.)"""
    import libtrav
    from libtrav.hmap import PATCH_COLS, PATCH_ROWS, PATCH_SPACING_M
    poses = np.ascontiguousarray(poses, np.float64)
    g = hm.grid
    inv = 1.0 / g.cell_m
    with np.errstate(invalid="ignore"):
        ch, sh = np.cos(poses[:, 2]), np.sin(poses[:, 2])
        uc = (poses[:, 0] - g.x0_m) * inv
        vc = (g.y0_m - poses[:, 1]) * inv
        s0 = 0.5 * (PATCH_ROWS - 1) * PATCH_SPACING_M
        t0 = 0.5 * (PATCH_COLS - 1) * PATCH_SPACING_M
        slack = np.full(len(poses), np.inf)
        for s in (s0, -s0):
            for t in (t0, -t0):
                u = uc + s * ch * inv + t * (-sh * inv)
                v = vc + s * (-sh * inv) + t * (-ch * inv)
                slack = np.minimum.reduce([slack, u, v, (g.nx - 1) - u, (g.ny - 1) - v])
    slack = np.where(np.isfinite(poses).all(axis=1), slack, -np.inf)
    slack[np.isnan(slack)] = -np.inf
    ok = slack > 1e-6
    near = np.nonzero(np.abs(slack) <= 1e-6)[0]
    if len(near):
        _, okc = libtrav.sample_patches(hm, poses[near])
        ok[near] = okc
    return ok


class TerrainSet:
    """One dataset: its heightmap and (valid) records."""

    def __init__(self, path: str, terrain_dir: str | None, max_records: int = 0):
        import libtrav
        from libtrav.dataset import read_dataset
        try:
            d = read_dataset(path, columns=("x", "y", "heading", "speed", "L", "E", "A"))
        except (OSError, libtrav.TravError) as e:
            raise SystemExit(f"train: {e}") from None
        h = d["header"]
        self.path = path
        self.header = h
        z, self.terrain_file = _load_heights(path, h, terrain_dir)
        grid = h.get("terrain_grid")
        if grid:
            nx, ny, cell, x0, y0 = (float(v) for v in grid.split(","))
            if z.shape != (int(ny), int(nx)):
                raise SystemExit(f"{path}: terrain {self.terrain_file} is {z.shape[1]} x "
                                 f"{z.shape[0]}, the dataset says {int(nx)} x {int(ny)}")
        else:
            cell, x0, y0 = float(h.get("terrain_cell", 0.05)), 0.0, None
        self.hm = libtrav.HeightMap(z, cell=cell, x0=x0, y0=y0)
        crc = h.get("terrain_crc32")
        if crc and int(crc, 16) != self.hm.crc32:
            raise SystemExit(f"{path}: terrain {self.terrain_file} has CRC-32 "
                             f"{self.hm.crc32:08x}, the dataset was made on {crc}")
        self.key = crc or os.path.abspath(self.terrain_file)
        poses = np.column_stack([d["x"], d["y"], d["heading"]]).astype(np.float64)
        y = np.column_stack([d["L"], d["E"], d["A"]]).astype(np.float32)
        v = d["speed"].astype(np.float32)
        if max_records and len(v) > max_records:
            sel = np.random.default_rng(0).choice(len(v), max_records, replace=False)
            sel.sort()
            poses, y, v = poses[sel], y[sel], v[sel]
        valid = patch_valid(self.hm, poses)
        ok = valid & np.all(np.isfinite(y), axis=1) & np.isfinite(v)
        self.n_dropped = int(len(v) - ok.sum())
        self.poses, self.y, self.v = poses[ok], y[ok], v[ok]

    def __len__(self):
        return len(self.v)


class Batches:
    """Minibatches over several TerrainSets: patches sampled per batch.

    The patches of CHUNK (4,096) records at a time are sampled with one library call
    per terrain (the records sorted by terrain, then put back in the epoch's
    order), not one call per terrain and batch: with 30 terrains a batch of 256
    held ~8 records of each, and the calls' overhead, not the sampling, was
    most of the data time.  iterate() runs this in a background thread, one
    chunk ahead, so the sampling overlaps the model's forward and backward
    passes (the C calls and numpy's copies release the GIL)."""

    CHUNK = 4096

    def __init__(self, sets, batch: int, mirror: bool = False, balance: float = 0.0,
                 epoch_records: int = 0):
        self.sets = sets
        self.batch = batch
        self.mirror = mirror
        self.weights = None
        if balance > 0 and sets:
            # Locomotion-balanced sampling: a record in an L bin (10 bins over
            # [0, 1]) with count c_b is drawn with weight min(c_max / c_b, balance)
            # relative to the most common bin, so rare (poor-traversability)
            # records are seen up to `balance` times as often.
            L = np.concatenate([s.y[:, 0] for s in sets])
            b = np.clip((L * 10).astype(int), 0, 9)
            c = np.bincount(b, minlength=10).astype(float)
            w_bin = np.where(c > 0, np.minimum(c.max() / np.maximum(c, 1), balance), 0.0)
            w = w_bin[b]
            self.weights = w / w.sum()
        self.owner = np.concatenate([np.full(len(s), k, np.int32) for k, s in enumerate(sets)]) \
            if sets else np.zeros(0, np.int32)
        self.local = np.concatenate([np.arange(len(s)) for s in sets]) if sets else np.zeros(0, int)
        self.n_all = len(self.owner)
        # epoch_records > 0: each training epoch draws that many records per
        # terrain afresh (all records stay loaded), so an epoch costs the same
        # however long the datasets are, and successive epochs see new records.
        self.epoch_records = epoch_records
        self.n = (sum(min(len(s), epoch_records) for s in sets) if epoch_records > 0 else self.n_all)
        self.balance = balance
        if sets:
            self.poses = np.concatenate([s.poses for s in sets])
            self.v = np.concatenate([s.v for s in sets])
            self.y = np.concatenate([s.y for s in sets])
        else:
            self.poses, self.v, self.y = np.zeros((0, 3)), np.zeros(0, np.float32), \
                np.zeros((0, 3), np.float32)

    def epoch_text(self) -> str:
        """What one training epoch is, in words (printed and recorded)."""
        if self.weights is not None:
            return (f"{self.n} records drawn with replacement, L-balanced (--balance "
                    f"{self.balance:g}), from {self.n_all}: about {self.n / max(self.n_all, 1):.2f} "
                    "of a pass, not every record")
        if self.epoch_records > 0 and self.n < self.n_all:
            return (f"{self.n} records, --epoch-records {self.epoch_records} per terrain drawn "
                    f"afresh from all {self.n_all}: {self.n / max(self.n_all, 1):.3f} of a pass")
        return f"every training record once ({self.n_all} records): one full pass"

    def order(self, rng: np.random.Generator | None) -> np.ndarray:
        """The records of one epoch (indices into the concatenated sets)."""
        if rng is None:
            return np.arange(self.n_all)
        if self.weights is not None:
            return rng.choice(self.n_all, size=self.n, replace=True, p=self.weights)
        if self.epoch_records > 0:
            base = np.cumsum([0] + [len(s) for s in self.sets])
            order = np.concatenate([base[k] + rng.choice(len(s), min(len(s), self.epoch_records),
                                                         replace=False)
                                    for k, s in enumerate(self.sets)])
            return rng.permutation(order)
        return rng.permutation(self.n_all)

    def _chunks(self, order, flips, threads: int):
        import libtrav
        step = max(self.batch, (self.CHUNK // self.batch) * self.batch)
        # one buffer for every chunk (fresh pages cost a page fault each):
        # the batches handed out are copies gathered from it
        whole = np.empty((min(step, len(order)), 64, 32), np.float32)
        for a in range(0, len(order), step):
            idx = order[a:a + step]
            own = self.owner[idx]
            srt = np.argsort(own, kind="stable")
            buf = whole[:len(idx)]
            ks = own[srt]
            cut = np.flatnonzero(np.diff(ks)) + 1
            for lo, hi in zip(np.r_[0, cut], np.r_[cut, len(ks)]):
                s = self.sets[ks[lo]]
                libtrav.sample_patches(s.hm, s.poses[self.local[idx[srt[lo:hi]]]],
                                       out=buf[lo:hi], threads=threads)
            if flips is not None:  # mirror: each row reversed (left <-> right)
                f = flips[a:a + step][srt]
                buf[f] = buf[f, :, ::-1]
            pos = np.empty(len(idx), np.int64)  # record j of the chunk is buf[pos[j]]
            pos[srt] = np.arange(len(idx))
            for b in range(0, len(idx), self.batch):
                sel = idx[b:b + self.batch]
                yield buf[pos[b:b + self.batch]], self.v[sel], self.y[sel]

    def iterate(self, rng: np.random.Generator | None, threads: int = 1,
                prefetch: bool = True):
        """(patches (n, 64, 32), speeds (n,), targets (n, 3)) per minibatch, in
        the epoch's order (rng None: every record in file order, no mirror).
        The same batches, for a seed, whatever `threads` and `prefetch`."""
        order = self.order(rng)
        flips = rng.random(len(order)) < 0.5 if (self.mirror and rng is not None) else None
        gen = self._chunks(order, flips, threads)
        if not prefetch:
            yield from gen
            return
        yield from _prefetched(gen, depth=max(2, self.CHUNK // self.batch))


def _prefetched(gen, depth: int):
    """Run a generator in a background thread, up to `depth` items ahead."""
    import queue
    import threading
    q = queue.Queue(maxsize=depth)
    stop = threading.Event()
    done = object()

    def put(item) -> bool:
        while not stop.is_set():
            try:
                q.put(item, timeout=0.1)
                return True
            except queue.Full:
                continue
        return False

    def work():
        try:
            for item in gen:
                if not put(item):
                    return
            put(done)
        except BaseException as e:  # handed to the consumer
            put(e)

    t = threading.Thread(target=work, name="libtrav-batches", daemon=True)
    t.start()
    try:
        while True:
            item = q.get()
            if item is done:
                return
            if isinstance(item, BaseException):
                raise item
            yield item
    finally:
        stop.set()
        t.join()


# ---------------------------------------------------------------------------

def _sha256(path: str) -> str:
    import hashlib
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for blk in iter(lambda: f.read(1 << 20), b""):
            h.update(blk)
    return h.hexdigest()


def _git_commit() -> str:
    try:
        out = subprocess.run(["git", "-C", REPO, "rev-parse", "--short=12", "HEAD"],
                             capture_output=True, text=True, timeout=10)
        c = out.stdout.strip()
        if c:
            dirty = subprocess.run(["git", "-C", REPO, "status", "--porcelain", "--untracked-files=no"],
                                   capture_output=True, text=True, timeout=10).stdout.strip()
            return c + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        pass
    return "unknown"


def _errors(out: np.ndarray, Y: np.ndarray, acc: dict) -> None:
    err = np.abs(out.astype(np.float64) - Y)
    acc["tot"] += err.sum(0)
    acc["n"] += len(Y)
    b = np.clip((Y[:, 0] * 10).astype(int), 0, 9)
    np.add.at(acc["btot"], b, err)
    acc["bn"] += np.bincount(b, minlength=10)


def _new_acc() -> dict:
    return {"tot": np.zeros(3), "n": 0, "btot": np.zeros((10, 3)), "bn": np.zeros(10)}


def _maes(acc: dict):
    """(plain MAE (3,), L-balanced MAE (3,)): the mean over the occupied L bins
    (10 bins of the target L) of each bin's MAE, which weighs poor and good
    traversability equally however skewed the data (as libtrav.evaluate)."""
    mae = acc["tot"] / max(acc["n"], 1)
    occ = acc["bn"] > 0
    bal = (acc["btot"][occ] / acc["bn"][occ, None]).mean(0) if occ.any() else np.full(3, np.nan)
    return mae, bal


def evaluate(net, batches: Batches, threads: int, balanced: bool = False):
    """Mean absolute error per measure (3,) over all records of `batches`
    (raw outputs, not clamped: the training loss); with balanced=True also the
    L-balanced MAE (_maes).  The network runs through the C forward pass
    (libtrav.Network, what `trav sweep` computes; it equals PyTorch's to
    ~1e-6 and is several times faster), exported to a temporary file; the
    patches are sampled in a background thread meanwhile."""
    import tempfile
    import libtrav
    from libtrav import model as M
    acc = _new_acc()
    fd, tmp = tempfile.mkstemp(suffix=".trvw", prefix="libtrav-eval-")
    os.close(fd)
    try:
        try:
            M.export(net, tmp, {"exporter": "libtrav.train (evaluation)"})
        except ValueError:  # non-finite weights: the run has diverged
            nan = np.full(3, np.nan)
            return (nan, nan) if balanced else nan
        cnet = libtrav.Network(tmp)
    finally:
        os.remove(tmp)
    try:
        for P, V, Y in batches.iterate(None, 1):
            _errors(cnet.predict(P, V, threads=threads), Y, acc)
    finally:
        cnet.close()
    mae, bal = _maes(acc)
    return (mae, bal) if balanced else mae


def split_sets(sets, val_fraction: float, seed: int):
    keys = sorted({s.key for s in sets})
    rng = np.random.default_rng(seed)
    rng.shuffle(keys)
    n_val = int(round(val_fraction * len(keys)))
    if len(keys) >= 2:
        n_val = min(max(n_val, 1), len(keys) - 1)
    else:
        n_val = 0
    val_keys = set(keys[:n_val])
    return [s for s in sets if s.key not in val_keys], [s for s in sets if s.key in val_keys]


FINGERPRINT_KEY = "sim.fingerprint"


def dataset_fingerprints(paths) -> dict:
    """path -> the dataset's sim.fingerprint (the simulator that made it), or
    None for a dataset without one; reads only the headers."""
    from libtrav.dataset import read_header
    import libtrav
    out = {}
    for p in paths:
        try:
            fp = read_header(p).get(FINGERPRINT_KEY)
        except (OSError, libtrav.TravError) as e:
            raise SystemExit(f"train: {e}") from None
        out[p] = fp.strip() if fp and fp.strip() else None
    return out


def common_fingerprint(fps: dict, allow_mixed: bool = False) -> str:
    """The fingerprint to record in the weights: the datasets' common one,
    "unknown" when none carries one.  Datasets that disagree (different
    values, or some with a value and some without) are refused (SystemExit
    naming the files and their fingerprints) unless allow_mixed, which gives
    "mixed"."""
    groups = {}
    for p, fp in fps.items():
        groups.setdefault(fp, []).append(p)
    if len(groups) <= 1:
        fp = next(iter(groups), None)
        return fp if fp else "unknown"
    if allow_mixed:
        return "mixed"
    def names(ps):
        return ", ".join(ps[:6]) + (f" and {len(ps) - 6} more" if len(ps) > 6 else "")
    lines = [f"  {fp if fp else '(no sim.fingerprint)'}: {names(ps)}"
             for fp, ps in sorted(groups.items(), key=lambda kv: (kv[0] is None, kv[0] or ""))]
    raise SystemExit("train: the datasets were made by different simulators (their "
                     f"{FINGERPRINT_KEY} differ), so one model would mix their physics:\n"
                     + "\n".join(lines) + "\nregenerate them with one simulator, or pass "
                     "--allow-mixed-fingerprints (the weights then record sim.fingerprint=mixed)")


def _fit_subset(sets, k: int, seed: int):
    """Light copies of the training sets holding k records of each (a fixed
    draw): the eval-mode training error of the learning curve."""
    out = []
    for i, s in enumerate(sets):
        c = object.__new__(TerrainSet)
        c.__dict__.update(s.__dict__)
        if 0 < k < len(s):
            sel = np.sort(np.random.default_rng([seed, 7919, i]).choice(len(s), k, replace=False))
            c.poses, c.y, c.v = s.poses[sel], s.y[sel], s.v[sel]
        out.append(c)
    return out


def _lr_of(a, epoch: int, history: list) -> float:
    """The learning rate of an epoch: --lr, x --lr-drop-factor after the
    --lr-drop-th epoch, x --lr-drop-factor again for each plateau drop already
    taken (history rows with "plateau_drop").  A function of the options and
    the history, so a resumed run gets the same rate."""
    lr = a.lr * (a.lr_drop_factor if a.lr_drop > 0 and epoch >= a.lr_drop else 1.0)
    drops = sum(1 for r in history if r.get("plateau_drop"))
    return lr * a.lr_drop_factor ** drops


def _since_best(history: list, min_delta: float) -> int:
    """Epochs since the selection loss last improved by more than min_delta
    (or since the last plateau drop of the rate, which restarts the count)."""
    best, since = float("inf"), 0
    for r in history:
        if r.get("plateau_drop"):
            best, since = r["sel_loss"], 0
            continue
        if r["sel_loss"] < best - min_delta:
            best, since = r["sel_loss"], 0
        else:
            since += 1
    return since


def _write_curve(workdir: str, history: list, info: dict) -> None:
    """log.csv (one row per epoch) and curve.json (the rows and what they mean)."""
    import json
    log_p = os.path.join(workdir, "log.csv")
    if history:
        keys = []
        for r in history:
            keys += [k for k in r if k not in keys]
        with replacing(log_p) as tmp, open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=keys)
            w.writeheader()
            for r in history:
                w.writerow({k: (f"{v:.6f}" if isinstance(v, float) else v) for k, v in r.items()})
    jp = os.path.join(workdir, "curve.json")
    with replacing(jp) as tmp, open(tmp, "w") as f:
        json.dump({**info, "rows": history}, f, indent=1, default=float)


CURVE_COLUMNS = """log.csv / curve.json, one row per epoch (errors are MAE, fractions of 1):
  epoch, lr, records (trained this epoch), passes (records trained so far / training records)
  train_*      running mean over the epoch's training batches (dropout on, weights moving)
  fit_*        eval mode on a fixed sample of --fit-records per training terrain
  val_*        eval mode on the validation records (--val-max-records per set)
  *_loss, *_L, *_E, *_A          plain MAE over the records (loss = mean of L, E, A)
  *_bal_loss, *_bal_L, ...       L-balanced: the mean over 10 bins of the true L of each bin's MAE
  sel_loss (the selection loss, --select), best (1: the best so far, exported),
  plateau_drop (1: the rate was dropped after this epoch), train_s, eval_s,
  samples_per_s (training records / train_s), seconds (the epoch, evaluation included)"""


def _log_progress(it, total: int, desc: str, batch: int, every_s: float = 60.0):
    """Progress for a log file (stderr not a terminal): a line at most every
    `every_s` seconds with the batches done, samples per second and the time
    left of the epoch (a terminal gets tqdm's bar instead)."""
    t0 = last = time.time()
    for k, item in enumerate(it, 1):
        yield item
        now = time.time()
        if now - last >= every_s and k < total:
            rate = k / (now - t0)
            left = (total - k) / rate
            print(f"{desc}: {k}/{total} batches, {rate * batch:.0f} samples/s, "
                  f"ETA {int(left // 60)}m{int(left % 60):02d}s", file=sys.stderr, flush=True)
            last = now


def _progress(it, total: int, desc: str, quiet: bool, batch: int):
    if quiet:
        return it
    if not sys.stderr.isatty():
        return _log_progress(it, total, desc, batch)
    try:
        from tqdm import tqdm
    except ImportError:  # the bar is optional
        return _log_progress(it, total, desc, batch)
    return tqdm(it, total=total, desc=desc, leave=False, file=sys.stderr)


def train(a) -> int:
    import torch
    from libtrav import model as M

    torch.manual_seed(a.seed)
    torch.use_deterministic_algorithms(True)
    if a.threads > 0:
        torch.set_num_threads(a.threads)
    threads = a.threads if a.threads > 0 else 0

    t0 = time.time()
    # the simulator behind every dataset, before the (long) loading
    fps = dataset_fingerprints(list(a.data) + list(a.val_data))
    fingerprint = common_fingerprint(fps, a.allow_mixed_fingerprints)
    sets = [TerrainSet(p, a.terrain_dir, a.max_records) for p in a.data]
    vmax_rec = a.val_max_records if a.val_max_records >= 0 else a.max_records
    val_sets = [TerrainSet(p, a.terrain_dir, vmax_rec) for p in a.val_data]
    if val_sets:
        train_sets = sets
    else:
        train_sets, val_sets = split_sets(sets, a.val_fraction, a.seed)
    if not train_sets or sum(len(s) for s in train_sets) == 0:
        raise SystemExit("train: no training records")
    if not val_sets:
        print("train: warning: a single terrain: validating on the training data", file=sys.stderr)
        val_sets = train_sets
    tr = Batches(train_sets, a.batch, mirror=a.mirror, balance=a.balance, epoch_records=a.epoch_records)
    eval_batch = max(a.batch, 2048)
    va = Batches(val_sets, eval_batch)
    fit = Batches(_fit_subset(train_sets, a.fit_records, a.seed), eval_batch) \
        if a.fit_records != 0 else None
    speeds = np.concatenate([s.v for s in train_sets])
    vmin, vmax = float(speeds.min()), float(speeds.max())
    vmean, vstd = float(speeds.mean()), float(speeds.std())
    if not vstd > 1e-6:  # a single speed: any positive scale works
        vstd = 1.0
    print(f"train: {tr.n_all} training records on {len(train_sets)} terrain(s), {va.n} validation "
          f"records on {len(val_sets)}; speeds {vmin:.2f}..{vmax:.2f} m/s; {FINGERPRINT_KEY} "
          f"{fingerprint} (loaded in {time.time() - t0:.1f} s)", file=sys.stderr)
    print(f"train: an epoch is {tr.epoch_text()}", file=sys.stderr)

    net = M.TravNet(vmean, vstd, vmin, vmax, dropout=a.dropout, arch=a.arch, fc=a.fc,
                    head_fc=a.head_fc)
    opt = torch.optim.Adam(net.parameters(), lr=a.lr, weight_decay=a.weight_decay)
    workdir = a.workdir or os.path.join(REPO, "runs",
                                        "train-" + os.path.splitext(os.path.basename(a.out))[0])
    os.makedirs(workdir, exist_ok=True)
    last_p, best_p = (os.path.join(workdir, f) for f in ("last.pt", "best.pt"))
    start, best, history, elapsed = 0, (float("inf"), -1, None, None), [], 0.0
    if a.resume and os.path.exists(last_p):
        ck = torch.load(last_p, weights_only=False)
        was = ck.get("fingerprint", "unknown")
        if was != fingerprint and not a.allow_mixed_fingerprints:
            raise SystemExit(f"train: {last_p} was trained on data of {FINGERPRINT_KEY} {was}, "
                             f"these datasets have {fingerprint}: start afresh (another --workdir) "
                             "or pass --allow-mixed-fingerprints")
        net.load_state_dict(ck["model"])
        opt.load_state_dict(ck["opt"])
        start, best, history = ck["epoch"] + 1, tuple(ck["best"]), ck["history"]
        elapsed = float(ck.get("elapsed", sum(r.get("seconds", 0.0) for r in history)))
        torch.set_rng_state(ck["torch_rng"])
        print(f"train: resuming after epoch {ck['epoch'] + 1} from {last_p}", file=sys.stderr)
    curve_info = {
        "epoch_definition": tr.epoch_text(), "n_train": int(tr.n_all),
        "n_train_per_epoch": int(tr.n), "n_val": int(va.n),
        "n_fit": int(fit.n) if fit else 0, "select": a.select, "patience": a.patience,
        "min_delta": a.min_delta, "max_time_s": a.max_time, "plateau_drops": a.plateau_drops,
        "batch": a.batch, "threads": a.threads, FINGERPRINT_KEY: fingerprint,
        "columns": CURVE_COLUMNS}
    loss_fn = torch.nn.L1Loss()
    stop = "epochs"
    for epoch in range(start, a.epochs):
        if a.patience > 0 and _since_best(history, a.min_delta) >= a.patience:
            stop = "patience"
            break
        if a.max_time > 0 and history:
            per = elapsed / len(history)
            if elapsed + per > a.max_time:  # the next epoch would end past the limit
                stop = "max-time"
                break
        te = time.time()
        lr = _lr_of(a, epoch, history)
        for g in opt.param_groups:
            g["lr"] = lr
        net.train()
        rng = np.random.default_rng([a.seed, epoch])  # per-epoch: resumes exactly
        acc = _new_acc()
        it = tr.iterate(rng, 1)
        nbatch = (tr.n + a.batch - 1) // a.batch
        for P, V, Y in _progress(it, nbatch, f"epoch {epoch + 1}/{a.epochs}", a.quiet, a.batch):
            y = torch.from_numpy(Y)
            out = net(torch.from_numpy(P), torch.from_numpy(V))
            loss = loss_fn(out, y)  # mean over batch and the 3 measures: equal weights
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            _errors(out.detach().numpy(), Y, acc)
        train_s = time.time() - te
        train_mae, train_bal = _maes(acc)
        tv = time.time()
        val_mae, val_bal = evaluate(net, va, threads, balanced=True)
        fit_mae, fit_bal = evaluate(net, fit, threads, balanced=True) if fit else (None, None)
        eval_s = time.time() - tv
        val_loss = float(val_mae.mean())
        sel_loss = float(val_bal.mean()) if a.select == "balanced" else val_loss
        if not np.isfinite(sel_loss):
            sel_loss = float("inf")
        row = {"epoch": epoch + 1, "lr": lr, "records": int(acc["n"]),
               "passes": (sum(r["records"] for r in history) + acc["n"]) / max(tr.n_all, 1),
               "train_loss": float(train_mae.mean()),
               "train_L": train_mae[0], "train_E": train_mae[1], "train_A": train_mae[2],
               "train_bal_loss": float(train_bal.mean()), "train_bal_L": train_bal[0],
               "train_bal_E": train_bal[1], "train_bal_A": train_bal[2]}
        if fit:
            row.update({"fit_loss": float(fit_mae.mean()), "fit_L": fit_mae[0],
                        "fit_E": fit_mae[1], "fit_A": fit_mae[2],
                        "fit_bal_loss": float(fit_bal.mean()), "fit_bal_L": fit_bal[0],
                        "fit_bal_E": fit_bal[1], "fit_bal_A": fit_bal[2]})
        row.update({"val_loss": val_loss, "val_L": val_mae[0], "val_E": val_mae[1],
                    "val_A": val_mae[2], "val_bal_loss": float(val_bal.mean()),
                    "val_bal_L": val_bal[0], "val_bal_E": val_bal[1], "val_bal_A": val_bal[2],
                    "sel_loss": sel_loss, "best": 0, "plateau_drop": 0})
        row = {k: (float(v) if isinstance(v, np.floating) else v) for k, v in row.items()}
        if sel_loss < best[0]:
            row["best"] = 1
            best = (sel_loss, epoch + 1, val_mae.tolist(), train_mae.tolist(), val_bal.tolist())
            with replacing(best_p) as tmp:
                torch.save({"model": net.state_dict(), "epoch": epoch,
                            "val_mae": val_mae.tolist(), "train_mae": train_mae.tolist()}, tmp)
        if (a.patience > 0 and sum(1 for r in history if r.get("plateau_drop")) < a.plateau_drops
                and _since_best(history + [row], a.min_delta) >= a.patience):
            row["plateau_drop"] = 1  # the plateau: the next epochs run at a lower rate
        row.update({"train_s": train_s, "eval_s": eval_s,
                    "samples_per_s": acc["n"] / max(train_s, 1e-9),
                    "seconds": time.time() - te})
        history.append(row)
        elapsed += row["seconds"]
        with replacing(last_p) as tmp:
            torch.save({"model": net.state_dict(), "opt": opt.state_dict(), "epoch": epoch,
                        "best": list(best), "history": history,
                        "torch_rng": torch.get_rng_state(), "args": vars(a),
                        "elapsed": elapsed, "fingerprint": fingerprint}, tmp)
        _write_curve(workdir, history, {**curve_info, "best_epoch": int(best[1]),
                                        "stop_reason": None, "elapsed_s": elapsed})
        if not a.quiet:
            print(f"epoch {epoch + 1:3d}  train {row['train_loss']:.4f} "
                  f"(L {train_mae[0]:.4f} E {train_mae[1]:.4f} A {train_mae[2]:.4f})  "
                  f"val {val_loss:.4f} (L {val_mae[0]:.4f} E {val_mae[1]:.4f} "
                  f"A {val_mae[2]:.4f}; L-balanced {row['val_bal_loss']:.4f})  "
                  f"{row['samples_per_s']:.0f} samples/s, {train_s:.1f} + {eval_s:.1f} s"
                  + ("  *" if row["best"] else "")
                  + (f"  (plateau: lr x {a.lr_drop_factor:g} from now)" if row["plateau_drop"]
                     else ""), file=sys.stderr)
    else:
        if a.patience > 0 and history and _since_best(history, a.min_delta) >= a.patience:
            stop = "patience"
    if best[1] < 0:
        raise SystemExit("train: no epoch trained (nothing to export)")
    _write_curve(workdir, history, {**curve_info, "best_epoch": int(best[1]),
                                    "stop_reason": stop, "elapsed_s": elapsed})
    print(f"train: stopped after epoch {len(history)}: " + {
        "epochs": f"--epochs {a.epochs} reached",
        "patience": f"no better {a.select} validation loss in the last {a.patience} epochs",
        "max-time": f"the next epoch would pass --max-time {a.max_time:g} s"}[stop],
        file=sys.stderr)
    ck = torch.load(best_p, weights_only=False)
    net.load_state_dict(ck["model"])
    names = ",".join(os.path.basename(s.path) for s in train_sets)
    vnames = ",".join(os.path.basename(s.path) for s in val_sets)
    meta = {
        "train.dataset": (a.dataset_note + "; " if a.dataset_note else "") +
                         f"train: {names}; validation: {vnames}",
        "train.git_commit": _git_commit(),
        "train.date": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "train.val_loss": float(np.mean(best[2])),
        "train.val_mae": [float(x) for x in best[2]],
        "train.val_mae_balanced": [float(x) for x in (best[4] if len(best) > 4 else best[2])],
        "train.select": a.select,
        "train.train_mae": [float(x) for x in best[3]],
        "train.best_epoch": int(best[1]),
        "train.epochs": int(a.epochs),
        "train.epochs_run": len(history),
        "train.stop_reason": stop,
        "train.passes": float(history[-1]["passes"]) if history else 0.0,
        "train.seed": int(a.seed),
        "train.n_train": int(tr.n_all),
        "train.n_train_per_epoch": int(tr.n),
        "train.n_val": int(va.n),
        "train.hyper": f"lr={a.lr} lr_drop={a.lr_drop} lr_drop_factor={a.lr_drop_factor} "
                       f"batch={a.batch} dropout={a.dropout} "
                       f"weight_decay={a.weight_decay} mirror={int(a.mirror)} "
                       f"balance={a.balance} max_records={a.max_records} "
                       f"epoch_records={a.epoch_records} val_max_records={vmax_rec} "
                       f"patience={a.patience} min_delta={a.min_delta} "
                       f"plateau_drops={a.plateau_drops} max_time={a.max_time:g}",
        "train.datasets_sha256": ",".join(
            f"{os.path.basename(s.path)}:{_sha256(s.path)[:16]}" for s in train_sets + val_sets),
        "train.command": " ".join(["python -m libtrav.train"] + sys.argv[1:])[:4000],
        FINGERPRINT_KEY: fingerprint,
        "exporter": "libtrav.train",
    }
    if fingerprint == "mixed":
        meta["train.fingerprints"] = ",".join(
            f"{os.path.basename(p)}:{fp or 'none'}" for p, fp in fps.items())[:4000]
    M.export(net, a.out, meta)
    print(f"train: best epoch {best[1]} by {a.select} validation loss {best[0]:.4f} "
          f"(validation MAE {np.mean(best[2]):.4f}: L {best[2][0]:.4f} "
          f"E {best[2][1]:.4f} A {best[2][2]:.4f}) -> {a.out}", file=sys.stderr)
    return 0


# ---------------------------------------------------------------------------
# synthetic proxy data (tests, and a placeholder model until simulation data exists)

def proxy_labels(patches: np.ndarray, speeds: np.ndarray) -> np.ndarray:
    """Analytic stand-in measures from a patch (NOT a simulation): locomotion
    falls with the along-track slope and roughness, energy rises with uphill
    slope, acceleration rises with roughness and speed.  (n, 3) in [0, 1]."""
    p = patches.astype(np.float64)
    ds = 10.0 / 64.0
    # along-track slope (uphill > 0): front rows minus rear rows, 24 rows apart
    slope = (p[:, 16:24, 8:24].mean((1, 2)) - p[:, 40:48, 8:24].mean((1, 2))) / (24 * ds)
    lat = (p[:, 24:40, 0:8].mean((1, 2)) - p[:, 24:40, 24:32].mean((1, 2))) / (24 * ds)
    rough = np.sqrt(np.mean(np.diff(p, axis=1) ** 2, axis=(1, 2))) / ds
    v = np.asarray(speeds, np.float64)
    L = np.exp(-((np.maximum(np.abs(slope) - 0.15, 0) * 4) ** 2 + (np.abs(lat) * 2.5) ** 2
                 + (rough * 3) ** 2))
    E = np.clip(0.15 + 1.5 * np.maximum(slope, 0) + 0.8 * rough + 0.05 * v, 0, 1)
    A = np.clip(0.05 + 1.2 * rough * v + 0.1 * np.abs(lat), 0, 1)
    return np.column_stack([L, E, A]).astype(np.float32)


def make_proxy(outdir: str, n_terrains: int = 8, records: int = 4000, size_m: float = 30.0,
               cell_m: float = 0.1, seed: int = 0, fingerprint: str | None = "proxy"):
    """Terrains (.npy) and datasets (.trd) with proxy labels in outdir.  Their
    header's sim.fingerprint is `fingerprint` ("proxy": no simulator made
    them; None: no key, as datasets from before the key)."""
    import libtrav
    from libtrav.dataset import write_dataset
    os.makedirs(outdir, exist_ok=True)
    rng = np.random.default_rng(seed)
    n = int(round(size_m / cell_m)) + 1
    j, i = np.mgrid[0:n, 0:n].astype(np.float64) * cell_m
    paths = []
    for t in range(n_terrains):
        z = np.zeros((n, n))
        for _ in range(6):
            k = rng.uniform(0.05, 0.6)
            th = rng.uniform(0, np.pi)
            z += rng.uniform(0.1, 1.2) / (1 + 3 * k) * np.sin(
                k * (np.cos(th) * i + np.sin(th) * j) + rng.uniform(0, 6.3))
        z += rng.uniform(-0.2, 0.2) * i + 0.03 * rng.standard_normal((n, n))
        z = z.astype(np.float32)
        tp = os.path.join(outdir, f"proxy{t:02d}.npy")
        np.save(tp, z)
        hm = libtrav.HeightMap(z, cell=cell_m, x0=0.0, y0=size_m)
        m = 6.0
        poses = np.column_stack([rng.uniform(m, size_m - m, records),
                                 rng.uniform(m, size_m - m, records),
                                 rng.uniform(-np.pi, np.pi, records)])
        v = rng.uniform(0.07, 2.69, records)
        P, ok = libtrav.sample_patches(hm, poses)
        y = proxy_labels(np.asarray(P), v)
        cols = {"x": poses[:, 0], "y": poses[:, 1], "heading": poses[:, 2], "speed": v,
                "L": y[:, 0], "E": y[:, 1], "A": y[:, 2]}
        header = {"terrain": os.path.basename(tp), "terrain_crc32": f"{hm.crc32:08x}",
                  "terrain_grid": f"{n},{n},{cell_m},0.0,{size_m}",
                  "source": "libtrav.train proxy labels (analytic, not simulated)"}
        if fingerprint is not None:
            header[FINGERPRINT_KEY] = fingerprint
        dp = os.path.join(outdir, f"proxy{t:02d}.trd")
        write_dataset(dp, cols, header)
        paths.append(dp)
    return paths


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m libtrav.train", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", nargs="+", default=[], help="datasets (.trd)")
    ap.add_argument("--val-data", nargs="+", default=[],
                    help="validation datasets (default: split --data by terrain)")
    ap.add_argument("--val-fraction", type=float, default=0.25,
                    help="fraction of the terrains used for validation (0.25 = 10 of 40)")
    ap.add_argument("--terrain-dir", help="folder of <terrain stem>.npy height arrays")
    ap.add_argument("--out", default="weights/trav-default.trvw", help="exported TRVW file")
    ap.add_argument("--workdir", help="checkpoints and log.csv (default runs/train-<out stem>)")
    ap.add_argument("--arch", default="trav-cnn-1", choices=("trav-cnn-1", "trav-cnn-2"),
                    help="trav-cnn-1: the paper's network (default); trav-cnn-2: the dense "
                         "variant (valid convolutions, zero-sum first kernel) that a sweep "
                         "can evaluate with shared convolutions (docs/model.md)")
    ap.add_argument("--fc", type=int, default=256, metavar="W",
                    help="width of the fc layer (trav-cnn-2: a multiple of 8 up to 256; "
                         "trav-cnn-1: 256)")
    ap.add_argument("--head-fc", type=int, default=256, metavar="W",
                    help="width of each head's two hidden layers (as --fc); the per-point "
                         "work of a shared-convolution sweep is mostly these layers")
    ap.add_argument("--epochs", type=int, default=30)
    ap.add_argument("--batch", type=int, default=256)
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--lr-drop", type=int, default=0, metavar="N",
                    help="the epochs after the N-th run at lr x --lr-drop-factor (0 = constant lr)")
    ap.add_argument("--lr-drop-factor", type=float, default=0.1)
    ap.add_argument("--dropout", type=float, default=0.1)
    ap.add_argument("--weight-decay", type=float, default=0.0)
    ap.add_argument("--mirror", action="store_true",
                    help="left-right mirror augmentation (each patch with probability 0.5)")
    ap.add_argument("--balance", type=float, default=0.0, metavar="F",
                    help="locomotion-balanced sampling: records of rare L bins drawn up to F "
                         "times as often (0 = off; the datasets are dominated by L ~ 1)")
    ap.add_argument("--select", choices=("natural", "balanced"), default="natural",
                    help="validation loss that picks the exported epoch: the plain MAE over the "
                         "records, or the L-balanced MAE (mean over L bins of each bin's MAE)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=0, help="torch and sampling threads (0 = default)")
    ap.add_argument("--max-records", type=int, default=0, help="subsample each dataset (0 = all)")
    ap.add_argument("--epoch-records", type=int, default=0, metavar="K",
                    help="draw K records per training terrain afresh each epoch (0 = every record)")
    ap.add_argument("--val-max-records", type=int, default=-1, metavar="K",
                    help="subsample each --val-data set (default: --max-records)")
    ap.add_argument("--patience", type=int, default=0, metavar="N",
                    help="early stopping: stop when the selection loss (--select) has not "
                         "improved by more than --min-delta for N epochs (0 = off: run --epochs)")
    ap.add_argument("--min-delta", type=float, default=0.0,
                    help="the improvement that resets --patience (MAE, e.g. 0.0005)")
    ap.add_argument("--plateau-drops", type=int, default=0, metavar="K",
                    help="with --patience: the first K times patience runs out, multiply the "
                         "rate by --lr-drop-factor and go on instead of stopping")
    ap.add_argument("--max-time", type=float, default=0.0, metavar="S",
                    help="stop before an epoch that would end after S seconds of training "
                         "(all runs of a resumed training together; 0 = no limit)")
    ap.add_argument("--fit-records", type=int, default=2000, metavar="K",
                    help="the learning curve's training error in eval mode on a fixed sample of "
                         "K records per training terrain (-1 = all, 0 = off)")
    ap.add_argument("--allow-mixed-fingerprints", action="store_true",
                    help="train even when the datasets' sim.fingerprint differ (the weights "
                         "then record sim.fingerprint=mixed)")
    ap.add_argument("--resume", action="store_true", help="continue from <workdir>/last.pt")
    ap.add_argument("--dataset-note", default="", help="text prepended to train.dataset")
    ap.add_argument("--quiet", action="store_true")
    ap.add_argument("--make-proxy", metavar="DIR",
                    help="write synthetic proxy terrains + datasets to DIR and exit")
    ap.add_argument("--proxy-terrains", type=int, default=8)
    ap.add_argument("--proxy-records", type=int, default=4000)
    a = ap.parse_args(argv)
    if a.make_proxy:
        for p in make_proxy(a.make_proxy, a.proxy_terrains, a.proxy_records, seed=a.seed):
            print(p)
        return 0
    if not a.data:
        ap.error("--data is required")
    if a.lr_drop < 0 or not 0 < a.lr_drop_factor <= 1:
        ap.error("--lr-drop must be >= 0 and --lr-drop-factor in (0, 1]")
    from libtrav import weights as W
    for w in (a.fc, a.head_fc):
        if not W.width_ok(a.arch, w):
            ap.error(f"--fc / --head-fc {w}: {a.arch} allows "
                     + ("256" if a.arch == W.ARCH else
                        f"a multiple of {W.WIDTH_STEP} up to {W.WIDTH_MAX}"))
    if a.patience < 0 or a.plateau_drops < 0 or a.max_time < 0 or a.min_delta < 0:
        ap.error("--patience, --plateau-drops, --max-time and --min-delta must be >= 0")
    if a.epochs < 1 or a.batch < 1 or not a.lr > 0 or not 0 <= a.dropout < 1:
        ap.error("bad hyperparameters (epochs >= 1, batch >= 1, lr > 0, 0 <= dropout < 1)")
    return train(a)


if __name__ == "__main__":
    sys.exit(main())
