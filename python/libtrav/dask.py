"""Traversability maps of rasters larger than a machine, over a Dask cluster.

    from dask.distributed import Client
    from libtrav.dask import sweep_map

    with Client("tcp://scheduler:8786") as client:      # or LocalCluster, dask-jobqueue, ...
        run = sweep_map("/data/dem.vrt", "/data/maps.tif", workdir="/scratch/run1",
                        parts=64, options=["--spacing", "1", "--headings", "8",
                                           "--tile-size", "2048"],
                        cog=True, client=client)
    run.output            # "/data/maps.tif", one GeoTIFF (a COG here)
    run.parts[3]          # PartResult(index=3, worker=..., seconds=..., skipped=False)

How: the tiles of the sweep grid (`trav sweep --tile-size`, row-major from the
north-west) are dealt round-robin into `parts` groups; each Dask task computes
one group on a worker -- `trav sweep OPTIONS --part I/N --resume -o
WORKDIR/parts/part_I.tif`, reading only its tiles' DEM windows (plus the halo)
of the terrain, which may be any GDAL raster: a VRT mosaic of many GeoTIFF
tiles, a COG, a /vsicurl/ or /vsis3/ URL -- and a last task joins the parts
into one output with `trav sweep merge` (`cog=True`: a Cloud-Optimized GeoTIFF
with overviews).  The map is the one-process sweep's, bit for bit
(docs/sweeps.md; python/tests/test_dask.py checks it on a LocalCluster).

The workers need the `trav` program (the same version; `trav=` names it) and
must see the terrain, `workdir` and the output at the same paths as the client
(a shared file system: NFS, Lustre, a Kubernetes ReadWriteMany volume).  A
task is retried `retries` times; a run that still fails raises
PartFailedError naming the part and trav's message.  Calling sweep_map again
with the same workdir resumes: a part already written and verified (same
terrain, options, tiles, trav version; its tiles read back) is skipped in a
moment, so only the failed or missing parts are computed.  Sizing:
docs/cluster.md.

dask.distributed is imported only when sweep_map runs (pip install
'dask[distributed]').
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import time
from dataclasses import dataclass, field

__all__ = ["sweep_map", "SweepRun", "PartResult", "PartFailedError", "part_command",
           "merge_command"]

_RESERVED = ("-o", "--output", "--part", "--resume", "--cog", "--terrain")


class PartFailedError(RuntimeError):
    """A part (or the merge) failed on its worker; .part is its index (None for
    the merge), .stderr trav's messages."""

    def __init__(self, part, message, stderr=""):
        super().__init__(message)
        self.part = part
        self.stderr = stderr

    def __reduce__(self):  # crosses from the worker to the client pickled
        return (type(self), (self.part, str(self), self.stderr))


@dataclass
class PartResult:
    index: int          # I of --part I/N
    path: str           # the partial map
    worker: str         # the Dask worker that ran it (its address)
    seconds: float
    skipped: bool       # already written and verified (--resume)


@dataclass
class SweepRun:
    output: str
    n_parts: int
    parts: list = field(default_factory=list)   # PartResult, by index
    merge_seconds: float = 0.0

    @property
    def computed(self) -> list:
        """Indices of the parts computed by this run (not skipped)."""
        return [p.index for p in self.parts if not p.skipped]


def _check_options(options):
    opts = [str(o) for o in options]
    for o in opts:
        if o in _RESERVED or o.startswith(("--output=", "--part=", "--terrain=")):
            raise ValueError(f"options: '{o}' is set by sweep_map (terrain, output, parts, "
                             f"cog are its own arguments)")
    return opts


def part_command(trav, terrain, options, index, n_parts, path, threads=1) -> list:
    """The command line of part `index` of `n_parts`."""
    return [trav, "sweep", "--terrain", str(terrain), "--threads", str(int(threads)),
            *options, "--part", f"{index}/{n_parts}", "--resume", "-o", str(path)]


def merge_command(trav, output, part_paths, cog=False, co=(), extra=()) -> list:
    """The command line of the merge."""
    cmd = [trav, "sweep", "merge", "--quiet"]
    if cog:
        cmd.append("--cog")
    for c in co:
        cmd += ["--co", str(c)]
    return cmd + [str(x) for x in extra] + ["-o", str(output), *map(str, part_paths)]


def _run(cmd, part):
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True)
    except OSError as e:
        raise PartFailedError(part, f"{'merge' if part is None else f'part {part}'}: cannot "
                              f"run {cmd[0]} on {socket.gethostname()}: {e}") from None
    if p.returncode != 0:
        what = "merge" if part is None else f"part {part}"
        tail = "\n".join(p.stderr.strip().splitlines()[-5:])
        raise PartFailedError(part, f"{what} failed on {socket.gethostname()} (exit "
                              f"{p.returncode}): {tail}", p.stderr)
    return p, time.perf_counter() - t0


def _worker_name():
    try:
        from distributed import get_worker
        return get_worker().address
    except (ImportError, ValueError):
        return socket.gethostname()


def _run_part(cmd, index, path):
    """One part, on a worker."""
    p, s = _run(cmd, index)
    return PartResult(index, path, _worker_name(), s, "already holds part" in p.stderr)


def _run_merge(cmd, *parts):
    """The merge, on a worker, after every part (its arguments: their results)."""
    _, s = _run(cmd, None)
    return s


def sweep_map(terrain, output, *, workdir, parts=None, options=(), client=None,
              trav=None, threads=1, cog=False, co=(), merge_options=(), retries=1,
              keep_parts=True) -> SweepRun:
    """Sweep `terrain` in `parts` parts over a Dask cluster into one `output`
    GeoTIFF (module docstring).

    terrain, output, workdir: paths every worker sees (absolute is safest;
        relative ones are made absolute on the client).
    parts: number of parts (default: twice the cluster's worker threads); give
        the same number to resume a run.
    options: `trav sweep` options (strings), e.g. ["--spacing", "1",
        "--headings", "8", "--tile-size", "2048"]; not -o, --part, --resume,
        --cog, --terrain.  Give --tile-size explicitly (docs/cluster.md).
    client: a dask.distributed Client (default: the current one).
    trav: the trav program on the workers (default: $TRAV, else `trav` on the
        client's PATH, else this checkout's bin/trav).
    threads: OpenMP threads of each part (--threads); run the workers with
        nthreads * threads = their cores.
    cog, co, merge_options: `trav sweep merge --cog`, `--co NAME=VALUE`, other
        merge options.
    retries: Dask retries of each task.
    keep_parts: False removes workdir/parts after a successful merge.

    Returns a SweepRun; raises PartFailedError when a part or the merge fails
    (a later call with the same workdir resumes).
    """
    from dask.distributed import get_client  # optional dependency: imported here

    opts = _check_options(options)
    if trav is None:
        trav = os.environ.get("TRAV") or shutil.which("trav")
        if trav is None:
            here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "bin", "trav")
            trav = os.path.abspath(here) if os.access(here, os.X_OK) else "trav"
    client = client or get_client()
    if parts is None:
        parts = max(1, 2 * sum(client.nthreads().values()))
    parts = int(parts)
    if parts < 1:
        raise ValueError(f"parts must be >= 1, not {parts}")
    terrain = terrain if "://" in str(terrain) or str(terrain).startswith("/vsi") \
        else os.path.abspath(terrain)
    output = os.path.abspath(output)
    pdir = os.path.join(os.path.abspath(workdir), "parts")
    os.makedirs(pdir, exist_ok=True)
    paths = [os.path.join(pdir, f"part_{i}.tif") for i in range(parts)]
    futures = [client.submit(_run_part,
                             part_command(trav, terrain, opts, i, parts, paths[i], threads),
                             i, paths[i], key=f"trav-part-{i}-of-{parts}-{time.time_ns()}",
                             retries=retries, pure=False)
               for i in range(parts)]
    merge = client.submit(_run_merge,
                          merge_command(trav, output, paths, cog, co, merge_options),
                          *futures, key=f"trav-merge-{parts}-{time.time_ns()}",
                          retries=retries, pure=False)
    run = SweepRun(output, parts)
    try:
        run.merge_seconds = merge.result()
        run.parts = client.gather(futures)
    finally:
        for f in futures + [merge]:
            f.release()
    if not keep_parts:
        shutil.rmtree(pdir, ignore_errors=True)
    return run
