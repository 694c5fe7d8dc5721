"""Crash-safe output files, the Python side of trav/outfile.h.

Every file the package writes goes through :func:`replacing`: the data go to
a temporary beside the final name, named ``PATH.tmp.PID.HOST.XXXXXX[SUFFIX]``
like the C library's, which is fsynced, renamed over the final name and the
directory fsynced; on an exception the temporary is removed and the old file
(if any) stands.  Before it starts, the temporaries of the same path that a
dead process of this host left (``kill -9``, a crash) are removed; those of
live processes and of other hosts are kept.

    with replacing("maps.tif", suffix=".tif") as tmp:
        with rasterio.open(tmp, "w", **profile) as ds:
            ...
"""
from __future__ import annotations

import contextlib
import os
import re
import secrets
import socket
import string

__all__ = ["replacing", "clean_stale", "tmp_name"]

_ALNUM = string.ascii_letters + string.digits


def _host() -> str:
    """This host's short name reduced to [A-Za-z0-9-], as lib/outfile.c."""
    h = socket.gethostname().split(".")[0][:32]
    h = "".join(c if (c.isascii() and c.isalnum()) or c == "-" else "_" for c in h)
    return h or "host"


def tmp_name(path: str, suffix: str = "") -> str:
    """A fresh temporary name for `path` (not created)."""
    tag = "".join(secrets.choice(_ALNUM) for _ in range(6))
    return f"{path}.tmp.{os.getpid()}.{_host()}.{tag}{suffix}"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def clean_stale(path: str) -> int:
    """Remove the temporaries of `path` left by dead processes of this host;
    returns how many files were removed."""
    path = os.fspath(path)
    d, base = os.path.split(path)
    if not base:
        return 0
    pat = re.compile(re.escape(base) + r"\.tmp\.([0-9]+)\.([A-Za-z0-9_-]+)\..{6}")
    host, removed = _host(), 0
    try:
        names = os.listdir(d or ".")
    except OSError:
        return 0
    for n in names:
        m = pat.match(n)
        if not m or m.group(2) != host:
            continue
        pid = int(m.group(1))
        if pid <= 0 or pid == os.getpid() or _alive(pid):
            continue
        try:
            os.unlink(os.path.join(d, n))
            removed += 1
        except OSError:
            pass
    return removed


def _fsync_path(p: str, is_dir: bool) -> None:
    fd = os.open(p, os.O_RDONLY | (os.O_DIRECTORY if is_dir else 0))
    try:
        os.fsync(fd)
    except OSError:
        if not is_dir:
            raise
    finally:
        os.close(fd)


def _remove_tmp(tmp: str) -> None:
    """The temporary and the side files whose names start with it."""
    d, base = os.path.split(tmp)
    try:
        names = os.listdir(d or ".")
    except OSError:
        names = []
    for n in names:
        if n.startswith(base):
            with contextlib.suppress(OSError):
                os.unlink(os.path.join(d, n))


@contextlib.contextmanager
def replacing(path, suffix: str = ""):
    """Yield a temporary name to write; on a normal exit fsync it, rename it
    over `path` and fsync the directory; on an exception remove it."""
    path = os.fspath(path)
    if not path or path.endswith(os.sep):
        raise ValueError(f"{path!r}: not a file name")
    clean_stale(path)
    tmp = tmp_name(path, suffix)
    try:
        yield tmp
        _fsync_path(tmp, False)
        os.replace(tmp, path)
    except BaseException:
        _remove_tmp(tmp)
        raise
    with contextlib.suppress(OSError):
        _fsync_path(os.path.dirname(os.path.abspath(path)), True)
