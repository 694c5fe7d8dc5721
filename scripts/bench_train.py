#!/usr/bin/env python3
"""Where a training run's time goes, on real datasets (docs/model.md, *Throughput*).

    PYTHONPATH=python .venv-train/bin/python scripts/bench_train.py DATA/procedural/proc_*.trd \
        [--records 20000] [--threads 1 2]

Times, each as wall seconds and as samples per wall second and per CPU second
of this process (the CPU figure is what the work costs; on a machine shared
with other jobs the wall figure also holds the waiting):

  load      reading the datasets and checking every record's patch (TerrainSet)
  data      the training batches alone (patch sampling, mirror), as train.py makes
            them, and as it made them before (one sampler call per terrain and batch)
  step      the model's forward + backward + Adam step on batch 256, per thread count
  eval      the validation forward pass: PyTorch (batch 256) and the C forward pass
  train     the training loop end to end (background batches + steps), per thread count
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))


class Clock:
    def __enter__(self):
        self.w, self.c = time.perf_counter(), time.process_time()
        return self

    def __exit__(self, *exc):
        self.wall = time.perf_counter() - self.w
        self.cpu = time.process_time() - self.c


def line(name, n, c):
    print(f"{name:34s} {n:8d} samples {c.wall:7.2f} s wall {n / c.wall:8.0f}/s  "
          f"{c.cpu:7.2f} s CPU {n / max(c.cpu, 1e-9):8.0f}/CPU-s", flush=True)


def old_batches(b, rng, threads):
    """The batch loop of train.py before the chunked sampler (for comparison)."""
    import libtrav
    order = b.order(rng)
    buf = np.empty((b.batch, 64, 32), np.float32)
    for a in range(0, len(order), b.batch):
        idx = order[a:a + b.batch]
        nb = len(idx)
        P = buf[:nb]
        own = b.owner[idx]
        for k in np.unique(own):
            sel = np.nonzero(own == k)[0]
            s = b.sets[k]
            patches, _ = libtrav.sample_patches(s.hm, s.poses[b.local[idx[sel]]], threads=threads)
            P[sel] = patches
        if b.mirror:
            flip = rng.random(nb) < 0.5
            P[flip] = P[flip, :, ::-1]
        yield P


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("data", nargs="+")
    ap.add_argument("--records", type=int, default=20000, help="samples per timed part")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--batch", type=int, default=256)
    a = ap.parse_args(argv)
    import torch
    import libtrav
    from libtrav import model as M
    from libtrav import train as T

    with Clock() as c:
        sets = [T.TerrainSet(p, None, 0) for p in a.data]
    n_all = sum(len(s) for s in sets)
    line(f"load ({len(sets)} datasets)", n_all, c)
    b = T.Batches(sets, a.batch, mirror=True, epoch_records=max(1, a.records // len(sets)))
    n = b.n
    for th in a.threads:
        with Clock() as c:
            for _ in old_batches(b, np.random.default_rng(0), th):
                pass
        line(f"data, before (sampler threads {th})", n, c)
    with Clock() as c:
        for _ in b.iterate(np.random.default_rng(0), 1, prefetch=False):
            pass
    line("data, chunked (sampler threads 1)", n, c)

    loss_fn = torch.nn.L1Loss()
    P0 = torch.from_numpy(np.ascontiguousarray(next(b.iterate(np.random.default_rng(1), 1))[0]))
    V0, Y0 = torch.rand(len(P0)) * 2.6, torch.rand(len(P0), 3)
    for th in a.threads:
        torch.set_num_threads(th)
        net = M.TravNet()
        opt = torch.optim.Adam(net.parameters(), 1e-3)
        steps = max(1, min(a.records, 8000) // a.batch)
        for _ in range(3):
            loss_fn(net(P0, V0), Y0).backward()
        with Clock() as c:
            for _ in range(steps):
                loss = loss_fn(net(P0, V0), Y0)
                opt.zero_grad()
                loss.backward()
                opt.step()
        line(f"step (torch threads {th})", steps * a.batch, c)
    net.eval()
    va = T.Batches(T._fit_subset(sets, max(1, a.records // len(sets)), 0), 2048)
    for th in a.threads:
        torch.set_num_threads(th)
        with Clock() as c, torch.no_grad():
            k = 0
            for P, V, Y in T.Batches(va.sets, 256).iterate(None, 1):
                net(torch.from_numpy(P), torch.from_numpy(V))
                k += len(V)
                if k >= a.records // 2:
                    break
        line(f"eval, PyTorch (threads {th})", k, c)
        with Clock() as c:
            T.evaluate(net, va, th)
        line(f"eval, C forward pass (threads {th})", va.n, c)

    for th in a.threads:
        torch.set_num_threads(th)
        net = M.TravNet()
        net.train()
        opt = torch.optim.Adam(net.parameters(), 1e-3)
        with Clock() as c:
            k = 0
            for P, V, Y in b.iterate(np.random.default_rng(3), 1):
                loss = loss_fn(net(torch.from_numpy(P), torch.from_numpy(V)), torch.from_numpy(Y))
                opt.zero_grad()
                loss.backward()
                opt.step()
                k += len(V)
        line(f"train loop (torch threads {th})", k, c)
    try:
        print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores", flush=True)
    except OSError:
        pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
