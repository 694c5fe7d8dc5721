"""Simulation datasets (.trd files) in pure Python + numpy + zlib.

This module reads and writes the format of docs/dataset.md directly, so it
needs no compiled library (it is an independent second implementation of
the C reader in lib/dataset.c, and the tests cross-check the two).

    from libtrav.dataset import read_dataset
    d = read_dataset("runs/d.trd")
    d["L"], d["speed"], d["x"]            # numpy arrays, one entry per record
    d["header"]["terrain"]                # metadata (unescaped strings)
    d.damage                              # what a damaged file lost ([] if intact)

Columns (in file order): x, y, heading, speed, L, E, A, d_tau, work, a_peak, t,
sim_time (float64) and vehicle_id, spawn_id, end_reason, flags (int64).

A truncated or partly corrupt file yields every record of its intact chunks
and a DatasetDamageWarning naming what was dropped; ``strict=True`` raises
instead.  A file that is not a dataset, has an unsupported version or a
corrupt header raises TravFormatError / TravVersionError / TravChecksumError
(a missing file TravIOError, an OSError).
"""

from __future__ import annotations

import os
import re
import struct
import time
import warnings
import zlib

import numpy as np

from .errors import TravChecksumError, TravFormatError, TravIOError, TravVersionError
from .outfile import replacing

__all__ = [
    "FIELDS", "FLOAT_FIELDS", "INT_FIELDS", "END_REASONS", "VERSION",
    "Dataset", "DatasetDamageWarning", "read_dataset", "read_header", "write_dataset",
    "scan_dataset",
    "escape", "unescape",
]

VERSION = 1
FILE_MAGIC = b"TRD1"
CHUNK_MAGIC = b"TRDC"
CHUNK_HEAD = 32
RECORD_BYTES = 128
MAX_CHUNK_RECORDS = 65536
MAX_HEADER = 16 << 20
DEFAULT_CHUNK_RECORDS = 8192

#: column names in file order (the C struct trav_dataset_record's fields)
FIELDS = ("x", "y", "heading", "speed", "L", "E", "A", "d_tau", "work", "a_peak", "t",
          "sim_time", "vehicle_id", "spawn_id", "end_reason", "flags")
FLOAT_FIELDS = FIELDS[:12]
INT_FIELDS = FIELDS[12:]
#: trav_end_reason values
END_REASONS = {0: "none", 1: "unstable", 2: "boundary", 3: "stuck", 4: "overturn", 5: "timeout"}

_KEY_RE = re.compile(r"^[A-Za-z0-9_.-]+$")
_CHUNK_HEAD = struct.Struct("<4sIIIIQI")
# largest payload a reader accepts (as lib/dataset.c: raw + raw/64 + 4 KiB)
_MAX_PAYLOAD = MAX_CHUNK_RECORDS * RECORD_BYTES * 65 // 64 + 4096

class DatasetDamageWarning(UserWarning):
    """A dataset was damaged (truncated or corrupt chunks); the intact part was read."""


class Dataset(dict):
    """The columns (name -> numpy array) plus ``"header"`` (dict of str).

    Attributes:
        damage: list of dicts (kind, offset, bytes, records_lost, first_record)
        info:   dict with counts (records, chunks, bad_chunks, records_lost,
                bytes_dropped, truncated, file_bytes, version)
    """

    damage: list
    info: dict


# ---- escaping ----------------------------------------------------------------

def escape(value: str) -> str:
    """Escape a header value: backslash, newline, tab, CR and other control
    characters (as trav_dataset_escape())."""
    out = []
    for ch in value:
        o = ord(ch)
        if ch == "\\":
            out.append("\\\\")
        elif ch == "\n":
            out.append("\\n")
        elif ch == "\t":
            out.append("\\t")
        elif ch == "\r":
            out.append("\\r")
        elif o < 0x20 or o == 0x7F:
            out.append("\\x%02x" % o)
        else:
            out.append(ch)
    return "".join(out)


_HEX = "0123456789abcdefABCDEF"


def unescape(value: str) -> str:
    """Inverse of :func:`escape`; broken escapes are kept verbatim (as C)."""
    out = []
    i, n = 0, len(value)
    while i < n:
        ch = value[i]
        if ch != "\\":
            out.append(ch)
            i += 1
            continue
        nxt = value[i + 1] if i + 1 < n else ""
        if nxt in ("\\", "n", "t", "r"):
            out.append({"\\": "\\", "n": "\n", "t": "\t", "r": "\r"}[nxt])
            i += 2
        elif (nxt == "x" and i + 3 < n and value[i + 2] in _HEX and value[i + 3] in _HEX
              and int(value[i + 2:i + 4], 16) != 0):
            out.append(chr(int(value[i + 2:i + 4], 16)))
            i += 4
        else:
            out.append("\\")
            i += 1
    return "".join(out)


def _parse_header(text: bytes, path: str) -> dict:
    meta = {}
    if not text:
        return meta
    lines = text.split(b"\n")
    if lines[-1] == b"":
        lines.pop()
    for no, raw in enumerate(lines, 1):
        key, eq, val = raw.partition(b"=")
        try:
            skey, sval = key.decode("utf-8"), val.decode("utf-8")
        except UnicodeDecodeError:
            raise TravFormatError(-7, f"{path}: header line {no} is not UTF-8") from None
        if not eq or not skey:
            raise TravFormatError(-7, f"{path}: header line {no} is not key=value: {raw[:40]!r}")
        if not _KEY_RE.match(skey):
            raise TravFormatError(-7, f"{path}: header line {no}: key {skey!r} has a character "
                                  "outside [A-Za-z0-9_.-]")
        if any(ord(c) < 0x20 or ord(c) == 0x7F for c in sval):
            raise TravFormatError(-7, f"{path}: header line {no} ({skey}): the value has a raw "
                                  "control character")
        if skey in meta:
            raise TravFormatError(-7, f"{path}: header key {skey!r} appears twice (line {no})")
        meta[skey] = unescape(sval)
    return meta


# ---- reading -------------------------------------------------------------------

def _parse_chunk_head(buf, pos):
    """(n, payload_len, raw_crc, payload_crc, first_record) or a problem string."""
    magic, n, plen, raw_crc, pcrc, first, hcrc = _CHUNK_HEAD.unpack_from(buf, pos)
    if magic != CHUNK_MAGIC:
        return "no chunk magic"
    if zlib.crc32(buf[pos:pos + 28]) != hcrc:
        return "chunk header CRC mismatch"
    if n == 0 or n > MAX_CHUNK_RECORDS or plen == 0 or plen > _MAX_PAYLOAD:
        return "impossible chunk sizes"
    return n, plen, raw_crc, pcrc, first


def _read_file(path: str) -> bytes:
    try:
        with open(path, "rb") as f:
            return f.read()
    except OSError as e:
        raise TravIOError(-6, f"{path}: cannot open: {e.strerror}") from None


def _check_header(buf, size: int, path: str) -> tuple:
    """(meta, end of the header) of a file whose first bytes are buf (size:
    the file's length); raises on a file that is not a readable dataset."""
    if size < 4:
        raise TravFormatError(-7, f"{path}: not a dataset (" +
                              ("empty file" if size == 0 else "too short for the TRD1 magic") + ")")
    if buf[:4] != FILE_MAGIC:
        raise TravFormatError(-7, f"{path}: not a dataset: wrong magic (expected TRD1, found "
                              + " ".join("%02x" % b for b in buf[:4]) + ")")
    if size < 12:
        raise TravFormatError(-7, f"{path}: truncated header ({size} bytes)")
    version, tlen = struct.unpack_from("<II", buf, 4)
    if version != VERSION:
        raise TravVersionError(-8, f"{path}: unsupported dataset version {version} (this "
                               f"reader reads version {VERSION})")
    if tlen > MAX_HEADER:
        raise TravFormatError(-7, f"{path}: header length {tlen} exceeds the limit of "
                              f"{MAX_HEADER} bytes")
    hend = 12 + tlen + 4
    if size < hend:
        raise TravFormatError(-7, f"{path}: truncated header: it needs {hend} bytes, the file "
                              f"has {size}")
    stored = struct.unpack_from("<I", buf, 12 + tlen)[0]
    crc = zlib.crc32(buf[:12 + tlen])
    if crc != stored:
        raise TravChecksumError(-9, f"{path}: header CRC mismatch (stored {stored:08x}, "
                                f"computed {crc:08x}): the header is corrupt")
    return _parse_header(bytes(buf[12:12 + tlen]), path), hend


def read_header(path) -> dict:
    """The metadata (dict of unescaped strings) of a dataset, reading only its
    header (the records are not read or checked).  Raises as read_dataset()
    does on a file that is not a readable dataset."""
    path = os.fspath(path)
    try:
        with open(path, "rb") as f:
            size = os.fstat(f.fileno()).st_size
            buf = f.read(12)
            if len(buf) == 12 and buf[:4] == FILE_MAGIC:
                tlen = struct.unpack_from("<I", buf, 8)[0]
                if tlen <= MAX_HEADER:
                    buf += f.read(tlen + 4)
    except OSError as e:
        raise TravIOError(-6, f"{path}: cannot open: {e.strerror}") from None
    return _check_header(buf, size, path)[0]


def _scan(path: str, strict: bool):
    """(buf, meta, chunks, damage, info); chunks are (offset, n, plen, raw_crc, first)."""
    buf = _read_file(path)
    mv = memoryview(buf)
    size = len(buf)
    meta, hend = _check_header(buf, size, path)
    version = VERSION

    chunks, damage = [], []
    pos, expect = hend, None
    while pos < size:
        if size - pos < CHUNK_HEAD:
            if strict:
                raise TravFormatError(-7, f"{path}: truncated: the file ends inside a chunk "
                                      f"header at byte {pos}")
            damage.append(dict(kind="truncated", offset=pos, bytes=size - pos, records_lost=0,
                               first_record=0))
            break
        h = _parse_chunk_head(buf, pos)
        if isinstance(h, str):
            if strict:
                cls = TravChecksumError if "CRC" in h else TravFormatError
                raise cls(-9 if cls is TravChecksumError else -7,
                          f"{path}: corrupt chunk header at byte {pos} ({h})")
            at = pos + 1
            while True:
                at = buf.find(CHUNK_MAGIC, at)
                if at < 0 or at + CHUNK_HEAD > size:
                    at = size
                    break
                if not isinstance(_parse_chunk_head(buf, at), str):
                    break
                at += 1
            damage.append(dict(kind="bad_header", offset=pos, bytes=at - pos, records_lost=0,
                               first_record=0))
            pos = at
            continue
        n, plen, raw_crc, pcrc, first = h
        end = pos + CHUNK_HEAD + plen
        if end > size:
            if strict:
                raise TravFormatError(-7, f"{path}: truncated: the chunk at byte {pos} needs "
                                      f"{plen} payload bytes, the file has "
                                      f"{size - pos - CHUNK_HEAD}")
            damage.append(dict(kind="truncated", offset=pos, bytes=size - pos, records_lost=n,
                               first_record=first))
            break
        if zlib.crc32(mv[pos + CHUNK_HEAD:end]) != pcrc:
            if strict:
                raise TravChecksumError(-9, f"{path}: chunk at byte {pos} ({n} records) fails "
                                        "its payload CRC (corrupt data)")
            damage.append(dict(kind="bad_payload", offset=pos, bytes=end - pos, records_lost=n,
                               first_record=first))
            if expect is None or first + n > expect:
                expect = first + n
            pos = end
            continue
        if expect is not None and first > expect:
            damage.append(dict(kind="gap", offset=pos, bytes=0, records_lost=first - expect,
                               first_record=expect))
        chunks.append((pos, n, plen, raw_crc, first))
        expect = first + n
        pos = end
    info = dict(version=version, file_bytes=size, header_bytes=hend,
                records=sum(c[1] for c in chunks), chunks=len(chunks),
                bad_chunks=sum(d["kind"] == "bad_payload" for d in damage),
                records_lost=sum(d["records_lost"] for d in damage),
                bytes_dropped=sum(d["bytes"] for d in damage),
                truncated=any(d["kind"] == "truncated" for d in damage),
                valid_end=(chunks[-1][0] + CHUNK_HEAD + chunks[-1][2]) if chunks else hend)
    return buf, meta, chunks, damage, info


def _damage_text(damage) -> str:
    parts = []
    for d in damage:
        if d["kind"] == "truncated":
            parts.append(f"file truncated inside a chunk at byte {d['offset']} ({d['bytes']} "
                         f"bytes, {d['records_lost']} records dropped)")
        elif d["kind"] == "bad_header":
            parts.append(f"corrupt chunk header at byte {d['offset']} ({d['bytes']} bytes skipped)")
        elif d["kind"] == "bad_payload":
            parts.append(f"dropped chunk at byte {d['offset']} (payload CRC mismatch, "
                         f"{d['records_lost']} records)")
        else:
            parts.append(f"{d['records_lost']} records missing before the chunk at byte "
                         f"{d['offset']}")
    return "; ".join(parts)


def scan_dataset(path, strict: bool = False) -> dict:
    """Check a dataset without decoding its records: a dict with ``header``,
    ``damage`` (list), ``damage_text`` and the counts of :attr:`Dataset.info`."""
    path = os.fspath(path)
    _, meta, _, damage, info = _scan(path, strict)
    return dict(info, header=meta, damage=damage, damage_text=_damage_text(damage))


def read_dataset(path, strict: bool = False, columns=None) -> Dataset:
    """Read a .trd dataset: a :class:`Dataset` (a dict) of numpy arrays by
    column name, plus ``"header"``: the metadata as a dict of strings.

    columns: optional iterable of column names to decode (default: all).
    strict:  raise TravFormatError / TravChecksumError on any damaged or
             truncated chunk instead of warning and skipping it.
    """
    path = os.fspath(path)
    want = list(FIELDS) if columns is None else list(columns)
    for c in want:
        if c not in FIELDS:
            raise ValueError(f"unknown column {c!r} (columns: {', '.join(FIELDS)})")
    buf, meta, chunks, damage, info = _scan(path, strict)
    total = info["records"]
    idx = [FIELDS.index(c) for c in want]
    # out[k] holds column idx[k] as (total, 8) little-endian bytes
    out = np.empty((len(idx), total, 8), np.uint8)
    at = 0
    for (pos, n, plen, raw_crc, _first) in chunks:
        try:
            # bounded: a crafted payload (its CRC is only over the compressed
            # bytes) could otherwise inflate ~1000x into gigabytes
            d = zlib.decompressobj()
            raw = d.decompress(memoryview(buf)[pos + CHUNK_HEAD:pos + CHUNK_HEAD + plen],
                               n * RECORD_BYTES + 1)
            if not d.eof or d.unused_data:
                raise zlib.error("the stream is longer than the chunk's records or incomplete")
        except zlib.error as e:
            raise TravChecksumError(-9, f"{path}: chunk at byte {pos} does not inflate to {n} "
                                    f"records ({e})") from None
        if len(raw) != n * RECORD_BYTES or zlib.crc32(raw) != raw_crc:
            raise TravChecksumError(-9, f"{path}: chunk at byte {pos} fails its raw CRC")
        planes = np.frombuffer(raw, np.uint8).reshape(16, 8, n)  # field, byte, record
        out[:, at:at + n, :] = planes[idx].transpose(0, 2, 1)
        at += n
    result = Dataset()
    for k, (name, fi) in enumerate(zip(want, idx)):
        dt = "<f8" if fi < 12 else "<i8"
        result[name] = out[k].view(dt).reshape(total).astype(dt[1:], copy=False)
    result["header"] = meta
    result.damage = damage
    result.info = info
    if damage:
        warnings.warn(DatasetDamageWarning(
            f"{path}: damaged dataset: {_damage_text(damage)}; recovered {total} records, "
            f"{info['records_lost']} known lost"), stacklevel=2)
    return result


# ---- writing -------------------------------------------------------------------

def write_dataset(path, columns, header=None, chunk_records: int = DEFAULT_CHUNK_RECORDS,
                  level: int = 1) -> int:
    """Write a complete .trd dataset (to a temporary name, then renamed).

    columns: mapping name -> 1-D array; x, y, heading, speed, L, E, A are
             required, the other columns default to 0.  All the same length;
             float columns must be finite.
    header:  dict of key -> value (str() is applied, values are escaped), or
             None.  "created" is added when absent.
    Returns the number of records written.
    """
    path = os.fspath(path)
    for name in columns:
        if name not in FIELDS and name != "header":
            raise ValueError(f"unknown column {name!r} (columns: {', '.join(FIELDS)})")
    missing = [c for c in FIELDS[:7] if c not in columns]
    if missing:
        raise ValueError(f"write_dataset: missing columns {missing}")
    n = len(np.asarray(columns["x"]))
    cols = []
    for name in FIELDS:
        if name in columns:
            a = np.asarray(columns[name])
            if a.ndim != 1 or len(a) != n:
                raise ValueError(f"write_dataset: column {name!r} has shape {a.shape}, "
                                 f"expected ({n},)")
        else:
            a = np.zeros(n)
        if name in FLOAT_FIELDS:
            a = a.astype("<f8")
            bad = ~np.isfinite(a)
            if bad.any():
                i = int(np.argmax(bad))
                raise ValueError(f"write_dataset: column {name!r} is {a[i]} at record {i}")
        else:
            if not np.issubdtype(a.dtype, np.integer):
                if not np.all(np.isfinite(a)) or np.any(a != np.round(a)):
                    raise ValueError(f"write_dataset: column {name!r} must hold integers")
            a = a.astype("<i8")
        cols.append(a)
    if not 1 <= chunk_records <= MAX_CHUNK_RECORDS:
        raise ValueError(f"chunk_records {chunk_records} is outside [1, {MAX_CHUNK_RECORDS}]")
    meta = dict(header or {})
    meta.setdefault("created", time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()))
    lines = []
    for k, v in meta.items():
        k = str(k)
        if not _KEY_RE.match(k):
            raise ValueError(f"write_dataset: header key {k!r} has a character outside "
                             "[A-Za-z0-9_.-]")
        lines.append(f"{k}={escape(str(v))}\n")
    text = "".join(lines).encode("utf-8")
    if len(text) > MAX_HEADER:
        raise ValueError("write_dataset: header too long")

    # (16, n, 8) bytes -> per chunk (16, 8, m) byte planes
    allb = np.stack([c.view(np.uint8).reshape(n, 8) for c in cols])
    head = FILE_MAGIC + struct.pack("<II", VERSION, len(text)) + text
    with replacing(path) as tmp, open(tmp, "wb") as f:
        f.write(head + struct.pack("<I", zlib.crc32(head)))
        for first in range(0, n, chunk_records):
            m = min(chunk_records, n - first)
            raw = np.ascontiguousarray(allb[:, first:first + m, :].transpose(0, 2, 1)).tobytes()
            comp = zlib.compress(raw, level)
            h = struct.pack("<4sIIIIQ", CHUNK_MAGIC, m, len(comp), zlib.crc32(raw),
                            zlib.crc32(comp), first)
            f.write(h + struct.pack("<I", zlib.crc32(h)) + comp)
    return n
