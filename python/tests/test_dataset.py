"""Tests of libtrav.dataset (the pure-Python .trd reader/writer), cross-checked
against the C implementation through `trav dataset` (skipped when bin/trav is
not built)."""

import json
import os
import shutil
import struct
import subprocess
import warnings
import zlib

import numpy as np
import pytest

from libtrav import dataset as ds
from libtrav.errors import TravChecksumError, TravFormatError, TravIOError, TravVersionError

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TRAV = os.environ.get("TRAV", os.path.join(REPO, "bin", "trav"))
needs_trav = pytest.mark.skipif(not os.access(TRAV, os.X_OK), reason="bin/trav not built")

VEHICLE = "# forwarder\n[body]\nmass_kg = 16950\t; unloaded\r\npath = C:\\v\\x.ini\x01 = end\n"


def trav(*args, check=True):
    p = subprocess.run([TRAV, *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"trav {' '.join(map(str, args))}: {p.returncode}\n{p.stderr}")
    return p


def random_columns(rng, n):
    cols = {name: rng.uniform(-10, 60, n) for name in ds.FLOAT_FIELDS}
    for name in ("L", "E", "A"):
        cols[name] = rng.uniform(0, 1, n)
    cols["vehicle_id"] = rng.integers(0, 20, n)
    cols["spawn_id"] = np.sort(rng.integers(0, n // 50 + 1, n))
    cols["end_reason"] = rng.integers(0, 6, n)
    cols["flags"] = np.zeros(n, np.int64)
    # awkward doubles survive bit for bit
    cols["x"][:4] = [0.1, -0.0, 1e-310, 2.0 ** 52 + 1]
    return cols


def chunk_offsets(path):
    with open(path, "rb") as f:
        b = f.read()
    off = 12 + struct.unpack_from("<I", b, 8)[0] + 4
    out = []
    while off < len(b):
        out.append(off)
        off += 32 + struct.unpack_from("<I", b, off + 8)[0]
    return out


def flip(path, offset, mask=0x10):
    with open(path, "rb") as f:
        b = bytearray(f.read())
    b[offset] ^= mask
    with open(path, "wb") as f:
        f.write(b)


def test_escape_roundtrip():
    e = ds.escape(VEHICLE)
    assert "\n" not in e and "\t" not in e and "\\x01" in e
    assert ds.unescape(e) == VEHICLE
    assert ds.unescape("a\\qb\\x0z\\") == "a\\qb\\x0z\\"


def test_python_roundtrip(tmp_path, rng):
    cols = random_columns(rng, 20001)
    p = tmp_path / "d.trd"
    n = ds.write_dataset(p, cols, {"terrain": "t.tif", "seed": 7, "vehicle": VEHICLE},
                         chunk_records=1000)
    assert n == 20001
    d = ds.read_dataset(p, strict=True)
    assert set(d) == set(ds.FIELDS) | {"header"}
    for name in ds.FIELDS:
        assert d[name].dtype == (np.float64 if name in ds.FLOAT_FIELDS else np.int64)
        np.testing.assert_array_equal(d[name], cols[name])
    assert d["x"][1] == 0.0 and np.signbit(d["x"][1])
    assert d["header"]["vehicle"] == VEHICLE
    assert d["header"]["seed"] == "7"
    assert "created" in d["header"]
    assert d.damage == [] and d.info["chunks"] == 21 and d.info["records"] == 20001
    sub = ds.read_dataset(p, columns=["L", "spawn_id"])
    assert set(sub) == {"L", "spawn_id", "header"}
    np.testing.assert_array_equal(sub["spawn_id"], cols["spawn_id"])
    with pytest.raises(ValueError, match="unknown column"):
        ds.read_dataset(p, columns=["Q"])


def test_write_errors(tmp_path, rng):
    cols = random_columns(rng, 10)
    bad = dict(cols, E=np.where(np.arange(10) == 3, np.nan, cols["E"]))
    with pytest.raises(ValueError, match="'E' is nan at record 3"):
        ds.write_dataset(tmp_path / "x.trd", bad)
    with pytest.raises(ValueError, match="missing columns"):
        ds.write_dataset(tmp_path / "x.trd", {"x": cols["x"]})
    with pytest.raises(ValueError, match="shape"):
        ds.write_dataset(tmp_path / "x.trd", dict(cols, y=cols["y"][:5]))
    with pytest.raises(ValueError, match="header key"):
        ds.write_dataset(tmp_path / "x.trd", cols, {"bad key": 1})
    assert not list(tmp_path.iterdir())
    # empty dataset
    ds.write_dataset(tmp_path / "e.trd", {c: [] for c in ds.FIELDS[:7]})
    d = ds.read_dataset(tmp_path / "e.trd", strict=True)
    assert len(d["L"]) == 0 and d["vehicle_id"].dtype == np.int64


def test_bad_files(tmp_path, rng):
    good = tmp_path / "good.trd"
    ds.write_dataset(good, random_columns(rng, 3000), {"seed": 1}, chunk_records=1000)
    p = tmp_path / "bad.trd"
    with pytest.raises(TravIOError, match="cannot open"):
        ds.read_dataset(tmp_path / "missing.trd")
    p.write_bytes(b"")
    with pytest.raises(TravFormatError, match="empty file"):
        ds.read_dataset(p)
    p.write_bytes(b"x,y,L\n1,2,3\n")
    with pytest.raises(TravFormatError, match="wrong magic"):
        ds.read_dataset(p)
    shutil.copy(good, p)
    flip(p, 4, 0x02)
    with pytest.raises(TravVersionError, match="unsupported dataset version 3"):
        ds.read_dataset(p)
    shutil.copy(good, p)
    flip(p, 13)
    with pytest.raises(TravChecksumError, match="header CRC mismatch"):
        ds.read_dataset(p)
    p.write_bytes(good.read_bytes()[:20])
    with pytest.raises(TravFormatError, match="truncated header"):
        ds.read_dataset(p)


def test_damage_recovery(tmp_path, rng):
    cols = random_columns(rng, 5000)
    good = tmp_path / "good.trd"
    ds.write_dataset(good, cols, {"seed": 1}, chunk_records=1000)
    offs = chunk_offsets(good)
    p = tmp_path / "d.trd"

    # truncated inside the last chunk
    p.write_bytes(good.read_bytes()[:-10])
    with pytest.warns(ds.DatasetDamageWarning, match="truncated inside a chunk"):
        d = ds.read_dataset(p)
    assert len(d["L"]) == 4000 and d.info["truncated"] and d.info["records_lost"] == 1000
    np.testing.assert_array_equal(d["L"], cols["L"][:4000])
    with pytest.raises(TravFormatError, match="truncated"):
        ds.read_dataset(p, strict=True)

    # a bit flip in the payload of chunk 2: the others are kept
    shutil.copy(good, p)
    flip(p, offs[2] + 100)
    with pytest.warns(ds.DatasetDamageWarning, match="payload CRC mismatch, 1000 records"):
        d = ds.read_dataset(p)
    keep = np.r_[0:2000, 3000:5000]
    np.testing.assert_array_equal(d["x"], cols["x"][keep])
    assert d.damage[0]["kind"] == "bad_payload" and d.damage[0]["first_record"] == 2000
    with pytest.raises(TravChecksumError, match="payload CRC"):
        ds.read_dataset(p, strict=True)

    # a bit flip in the header of chunk 2: resync on chunk 3, gap reported
    shutil.copy(good, p)
    flip(p, offs[2] + 6)
    with pytest.warns(ds.DatasetDamageWarning, match="corrupt chunk header"):
        d = ds.read_dataset(p)
    np.testing.assert_array_equal(d["x"], cols["x"][keep])
    assert [x["kind"] for x in d.damage] == ["bad_header", "gap"]
    assert d.damage[1]["records_lost"] == 1000
    info = ds.scan_dataset(p)
    assert info["records"] == 4000 and "corrupt chunk header" in info["damage_text"]


# ---- cross-checks with the C implementation ------------------------------------

@needs_trav
def test_c_reads_python(tmp_path, rng):
    cols = random_columns(rng, 12345)
    p = tmp_path / "py.trd"
    ds.write_dataset(p, cols, {"terrain": "t.tif", "vehicle": VEHICLE}, chunk_records=4000)
    info = json.loads(trav("dataset", "info", "--json", "--strict", p).stdout)
    assert info["records"] == 12345 and info["chunks"] == 4
    assert info["header"]["vehicle"] == VEHICLE
    for name in ("L", "E", "A", "speed"):
        c = info["columns"][name]
        v = cols[name]
        assert c["min"] == v.min() and c["max"] == v.max()
        assert c["median"] == pytest.approx(np.quantile(v, 0.5), rel=1e-12)
        assert c["q1"] == pytest.approx(np.quantile(v, 0.25), rel=1e-12)
        assert c["mean"] == pytest.approx(v.mean(), rel=1e-12)
    assert info["spawns"] == len(np.unique(cols["spawn_id"]))
    assert info["vehicles"] == len(np.unique(cols["vehicle_id"]))
    out = trav("dataset", "export", p, "-o", "-").stdout
    arr = np.loadtxt(out.splitlines(), delimiter=",", skiprows=1, dtype=np.float64)
    for k, name in enumerate(ds.FIELDS):
        np.testing.assert_array_equal(arr[:, k], cols[name].astype(np.float64))
    raw = subprocess.run([TRAV, "dataset", "meta", str(p), "vehicle"], capture_output=True,
                         check=True).stdout  # bytes: text mode would translate the \r\n
    assert raw == VEHICLE.encode()


@needs_trav
def test_python_reads_c(tmp_path):
    p = tmp_path / "c.trd"
    trav("dataset", "selftest-write", p, 30000, "--chunk", "7000", "--set", "terrain=t.tif",
         "--set", "vehicle=" + ds.escape(VEHICLE))
    d = ds.read_dataset(p, strict=True)
    assert len(d["x"]) == 30000
    assert d["header"]["vehicle"] == VEHICLE
    assert d["header"]["generator"] == "selftest"
    assert d["header"]["libtrav_version"]
    out = trav("dataset", "export", p, "-o", "-").stdout
    arr = np.loadtxt(out.splitlines(), delimiter=",", skiprows=1, dtype=np.float64)
    for k, name in enumerate(ds.FIELDS):
        np.testing.assert_array_equal(d[name].astype(np.float64), arr[:, k])
    # the same damage is found by both readers
    offs = chunk_offsets(p)
    flip(p, offs[1] + 500)
    b = p.read_bytes()
    p.write_bytes(b[:-3])
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        d = ds.read_dataset(p)
    assert len(w) == 1
    assert len(d["x"]) == 30000 - 7000 - 2000
    info = json.loads(trav("dataset", "info", "--json", p).stdout)
    assert info["records"] == len(d["x"])
    assert info["damage"] in str(w[0].message)
    assert info["records_lost"] == d.info["records_lost"] == 9000


@needs_trav
def test_c_appends_to_python_file(tmp_path, rng):
    """A file written in Python can be resumed by the C writer (same header)."""
    p = tmp_path / "a.trd"
    trav("dataset", "selftest-write", p, 2500, "--chunk", "1000", "--set", "created=x")
    d0 = ds.read_dataset(p)
    hdr = {k: v for k, v in d0["header"].items()}
    cols = {k: d0[k] for k in ds.FIELDS}
    q = tmp_path / "b.trd"
    ds.write_dataset(q, cols, hdr, chunk_records=1000)
    p2 = trav("dataset", "selftest-write", q, 500, "--append", "--set", "created=x")
    assert "3000 records (2500 resumed)" in p2.stderr
    d = ds.read_dataset(q, strict=True)
    assert len(d["x"]) == 3000
    np.testing.assert_array_equal(d["x"][:2500], d0["x"])
