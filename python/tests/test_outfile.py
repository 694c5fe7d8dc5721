"""The Python side of the crash-safe output helper (libtrav.outfile): the same
temporary names as lib/outfile.c, the old file standing until the rename,
nothing left after an exception, stale temporaries of dead processes removed."""
import os
import subprocess
import sys

import pytest

from libtrav import outfile


def _dead_pid():
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_replace_and_names(tmp_path):
    path = tmp_path / "maps.txt"
    path.write_text("old")
    with outfile.replacing(path) as tmp:
        assert os.path.dirname(tmp) == str(tmp_path)
        head = f"{path}.tmp.{os.getpid()}.{outfile._host()}."
        assert tmp.startswith(head) and len(tmp) == len(head) + 6
        with open(tmp, "w") as f:
            f.write("new")
        assert path.read_text() == "old"  # stands until the rename
    assert path.read_text() == "new"
    assert sorted(os.listdir(tmp_path)) == ["maps.txt"]


def test_exception_leaves_nothing(tmp_path):
    path = tmp_path / "x.tif"
    path.write_text("old")
    with pytest.raises(RuntimeError):
        with outfile.replacing(path, suffix=".tif") as tmp:
            assert tmp.endswith(".tif")
            open(tmp, "w").write("half")
            open(tmp + ".aux.xml", "w").write("side file")
            raise RuntimeError("stop")
    assert path.read_text() == "old"
    assert sorted(os.listdir(tmp_path)) == ["x.tif"]


def test_not_written_is_an_error(tmp_path):
    with pytest.raises(FileNotFoundError):
        with outfile.replacing(tmp_path / "never.txt"):
            pass
    assert os.listdir(tmp_path) == []
    with pytest.raises(ValueError):
        with outfile.replacing(""):
            pass


def test_stale_cleanup(tmp_path):
    path = str(tmp_path / "out.trd")
    host, dead = outfile._host(), _dead_pid()
    stale = [f"{path}.tmp.{dead}.{host}.Ab3xYz", f"{path}.tmp.{dead}.{host}.Ab3xYz.cog"]
    kept = [f"{path}.tmp.1.{host}.Qw7eRt",               # a live process
            f"{path}.tmp.{dead}.{host}-other.Ab3xYz",    # another host
            f"{path}.tmp.{os.getpid()}.{host}.Zz9zZz",   # this process
            f"{tmp_path}/other.trd.tmp.{dead}.{host}.Ab3xYz",
            f"{path}.tmp.{dead}"]                        # not our naming
    for n in stale + kept:
        open(n, "w").write("x")
    assert outfile.clean_stale(path) == 2
    assert sorted(os.listdir(tmp_path)) == sorted(os.path.basename(n) for n in kept)
    assert outfile.clean_stale(path) == 0
