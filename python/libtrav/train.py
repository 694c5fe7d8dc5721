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
epoch with the lowest validation loss is exported.  See docs/model.md.

Outputs in --workdir (default runs/train-<out stem>): log.csv (train and
validation MAE per measure per epoch), last.pt (checkpoint, --resume goes on
from it exactly), best.pt; and the exported --out file.  Runs are
deterministic for a seed and thread count.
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
        valid = np.zeros(len(v), bool)
        buf = np.empty((8192, 64, 32), np.float32)
        for a in range(0, len(v), 8192):
            b = min(a + 8192, len(v))
            _, ok = libtrav.sample_patches(self.hm, poses[a:b], out=buf[:b - a])
            valid[a:b] = ok
        ok = valid & np.all(np.isfinite(y), axis=1) & np.isfinite(v)
        self.n_dropped = int(len(v) - ok.sum())
        self.poses, self.y, self.v = poses[ok], y[ok], v[ok]

    def __len__(self):
        return len(self.v)


class Batches:
    """Minibatches over several TerrainSets: patches sampled per batch."""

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
        self._buf = np.empty((batch, 64, 32), np.float32)

    def iterate(self, rng: np.random.Generator | None, threads: int):
        import libtrav
        if rng is None:
            order = np.arange(self.n_all)
        elif self.weights is not None:
            order = rng.choice(self.n_all, size=self.n, replace=True, p=self.weights)
        elif self.epoch_records > 0:
            base = np.cumsum([0] + [len(s) for s in self.sets])
            order = np.concatenate([base[k] + rng.choice(len(s), min(len(s), self.epoch_records),
                                                         replace=False)
                                    for k, s in enumerate(self.sets)])
            order = rng.permutation(order)
        else:
            order = rng.permutation(self.n_all)
        for a in range(0, len(order), self.batch):
            idx = order[a:a + self.batch]
            nb = len(idx)
            P = self._buf[:nb]
            V = np.empty(nb, np.float32)
            Y = np.empty((nb, 3), np.float32)
            own = self.owner[idx]
            for k in np.unique(own):
                sel = np.nonzero(own == k)[0]
                s = self.sets[k]
                li = self.local[idx[sel]]
                patches, _ = libtrav.sample_patches(s.hm, s.poses[li], threads=threads)
                P[sel] = patches
                V[sel] = s.v[li]
                Y[sel] = s.y[li]
            if self.mirror and rng is not None:
                flip = rng.random(nb) < 0.5
                P[flip] = P[flip, :, ::-1]
            yield P, V, Y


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


def evaluate(net, batches: Batches, threads: int, balanced: bool = False):
    """Mean absolute error per measure (3,) over all records; with
    balanced=True also the L-balanced MAE: the mean over the occupied L bins
    (10 bins of the target L) of each bin's MAE, which weighs poor and good
    traversability equally however skewed the data."""
    import torch
    net.eval()
    tot = np.zeros(3)
    n = 0
    btot, bn = np.zeros((10, 3)), np.zeros(10)
    with torch.no_grad():
        for P, V, Y in batches.iterate(None, threads):
            out = net(torch.from_numpy(P), torch.from_numpy(V))
            err = torch.abs(out - torch.from_numpy(Y)).double().numpy()
            tot += err.sum(0)
            n += len(V)
            b = np.clip((Y[:, 0] * 10).astype(int), 0, 9)
            np.add.at(btot, b, err)
            bn += np.bincount(b, minlength=10)
    mae = tot / max(n, 1)
    if not balanced:
        return mae
    occ = bn > 0
    return mae, (btot[occ] / bn[occ, None]).mean(0)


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


def train(a) -> int:
    import torch
    from libtrav import model as M
    try:
        from tqdm import tqdm
    except ImportError:  # progress bar optional
        def tqdm(it, **kw):
            return it

    torch.manual_seed(a.seed)
    torch.use_deterministic_algorithms(True)
    if a.threads > 0:
        torch.set_num_threads(a.threads)
    threads = a.threads if a.threads > 0 else 0

    t0 = time.time()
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
    va = Batches(val_sets, a.batch)
    speeds = np.concatenate([s.v for s in train_sets])
    vmin, vmax = float(speeds.min()), float(speeds.max())
    vmean, vstd = float(speeds.mean()), float(speeds.std())
    if not vstd > 1e-6:  # a single speed: any positive scale works
        vstd = 1.0
    print(f"train: {tr.n_all} training records ({tr.n} per epoch) on {len(train_sets)} terrain(s), "
          f"{va.n} validation "
          f"records on {len(val_sets)}; speeds {vmin:.2f}..{vmax:.2f} m/s "
          f"(loaded in {time.time() - t0:.1f} s)", file=sys.stderr)

    net = M.TravNet(vmean, vstd, vmin, vmax, dropout=a.dropout, arch=a.arch, fc=a.fc,
                    head_fc=a.head_fc)
    opt = torch.optim.Adam(net.parameters(), lr=a.lr, weight_decay=a.weight_decay)
    workdir = a.workdir or os.path.join(REPO, "runs",
                                        "train-" + os.path.splitext(os.path.basename(a.out))[0])
    os.makedirs(workdir, exist_ok=True)
    last_p, best_p, log_p = (os.path.join(workdir, f) for f in ("last.pt", "best.pt", "log.csv"))
    start, best, history = 0, (float("inf"), -1, None, None), []
    if a.resume and os.path.exists(last_p):
        ck = torch.load(last_p, weights_only=False)
        net.load_state_dict(ck["model"])
        opt.load_state_dict(ck["opt"])
        start, best, history = ck["epoch"] + 1, tuple(ck["best"]), ck["history"]
        torch.set_rng_state(ck["torch_rng"])
        print(f"train: resuming after epoch {ck['epoch']} from {last_p}", file=sys.stderr)
    loss_fn = torch.nn.L1Loss()
    for epoch in range(start, a.epochs):
        te = time.time()
        # step decay: the epochs after --lr-drop run at lr x --lr-drop-factor
        # (set on every epoch, so a resumed run gets the same rate)
        lr = a.lr * (a.lr_drop_factor if a.lr_drop > 0 and epoch >= a.lr_drop else 1.0)
        for g in opt.param_groups:
            g["lr"] = lr
        net.train()
        rng = np.random.default_rng([a.seed, epoch])  # per-epoch: resumes exactly
        tot, n = np.zeros(3), 0
        it = tr.iterate(rng, threads)
        nbatch = (tr.n + a.batch - 1) // a.batch
        for P, V, Y in tqdm(it, total=nbatch, desc=f"epoch {epoch + 1}/{a.epochs}",
                            disable=a.quiet, leave=False, file=sys.stderr):
            y = torch.from_numpy(Y)
            out = net(torch.from_numpy(P), torch.from_numpy(V))
            loss = loss_fn(out, y)  # mean over batch and the 3 measures: equal weights
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            tot += torch.abs(out.detach() - y).sum(0).double().numpy()
            n += len(V)
        train_mae = tot / max(n, 1)
        val_mae, val_bal = evaluate(net, va, threads, balanced=True)
        val_loss = float(val_mae.mean())
        sel_loss = float(val_bal.mean()) if a.select == "balanced" else val_loss
        row = {"epoch": epoch + 1, "train_loss": float(train_mae.mean()),
               "train_L": train_mae[0], "train_E": train_mae[1], "train_A": train_mae[2],
               "val_loss": val_loss, "val_L": val_mae[0], "val_E": val_mae[1],
               "val_A": val_mae[2], "val_bal_loss": float(val_bal.mean()),
               "val_bal_L": val_bal[0], "val_bal_E": val_bal[1], "val_bal_A": val_bal[2],
               "seconds": time.time() - te}
        history.append(row)
        if sel_loss < best[0]:
            best = (sel_loss, epoch + 1, val_mae.tolist(), train_mae.tolist(), val_bal.tolist())
            torch.save({"model": net.state_dict(), "epoch": epoch, "val_mae": val_mae.tolist(),
                        "train_mae": train_mae.tolist()}, best_p + ".tmp")
            os.replace(best_p + ".tmp", best_p)
        torch.save({"model": net.state_dict(), "opt": opt.state_dict(), "epoch": epoch,
                    "best": list(best), "history": history, "torch_rng": torch.get_rng_state(),
                    "args": vars(a)}, last_p + ".tmp")
        os.replace(last_p + ".tmp", last_p)
        with open(log_p + ".tmp", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(row))
            w.writeheader()
            for r in history:
                w.writerow({k: (f"{v:.6f}" if isinstance(v, float) else v) for k, v in r.items()})
        os.replace(log_p + ".tmp", log_p)
        if not a.quiet:
            print(f"epoch {epoch + 1:3d}  train {row['train_loss']:.4f} "
                  f"(L {train_mae[0]:.4f} E {train_mae[1]:.4f} A {train_mae[2]:.4f})  "
                  f"val {val_loss:.4f} (L {val_mae[0]:.4f} E {val_mae[1]:.4f} "
                  f"A {val_mae[2]:.4f})  {row['seconds']:.1f} s", file=sys.stderr)

    if best[1] < 0:
        raise SystemExit("train: no epoch trained (nothing to export)")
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
        "train.seed": int(a.seed),
        "train.n_train": int(tr.n_all),
        "train.n_train_per_epoch": int(tr.n),
        "train.n_val": int(va.n),
        "train.hyper": f"lr={a.lr} lr_drop={a.lr_drop} lr_drop_factor={a.lr_drop_factor} "
                       f"batch={a.batch} dropout={a.dropout} "
                       f"weight_decay={a.weight_decay} mirror={int(a.mirror)} "
                       f"balance={a.balance} max_records={a.max_records} "
                       f"epoch_records={a.epoch_records} val_max_records={vmax_rec}",
        "train.datasets_sha256": ",".join(
            f"{os.path.basename(s.path)}:{_sha256(s.path)[:16]}" for s in train_sets + val_sets),
        "train.command": " ".join(["python -m libtrav.train"] + sys.argv[1:])[:4000],
        "exporter": "libtrav.train",
    }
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
               cell_m: float = 0.1, seed: int = 0):
    """Terrains (.npy) and datasets (.trd) with proxy labels in outdir."""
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
    if a.epochs < 1 or a.batch < 1 or not a.lr > 0 or not 0 <= a.dropout < 1:
        ap.error("bad hyperparameters (epochs >= 1, batch >= 1, lr > 0, 0 <= dropout < 1)")
    return train(a)


if __name__ == "__main__":
    sys.exit(main())
