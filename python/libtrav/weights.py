"""TRVW weights files: the one writer, a verifying reader and a numpy
reference forward pass (numpy only; no PyTorch needed).

The format is specified byte by byte in docs/weights.md; the C loader is
lib/cnn_weights.c.  In short (little-endian throughout):

    fixed header (40 bytes)
        "TRVW", u32 version, u32 header_bytes, u32 n_kv, u32 n_tensors,
        u64 data_offset, u64 data_bytes, u32 data_crc32
    n_kv metadata entries
        u32 key_len, key, u32 type (1 i64, 2 f64, 3 str, 4 f64 array), value
    n_tensors table entries
        u32 name_len, name, u32 dtype (0 = float32), u32 ndim, u64 dims[ndim],
        u64 offset (from data_offset, multiple of 32), u32 crc32
    u32 header_crc32 (zlib CRC-32 of every byte before it)
    zero padding to data_offset (a multiple of 32)
    payload: the tensors, float32 little-endian, each at its aligned offset

    from libtrav import weights
    weights.write_weights("w.trvw", tensors, meta)      # tensors: name -> array
    meta, tensors = weights.read_weights("w.trvw")
    out = weights.forward(tensors, meta, patches, speeds)  # (n, 3): L, E, A
"""

from __future__ import annotations

import argparse
import os
import struct
import sys
import zlib

import numpy as np

from .outfile import replacing

MAGIC = b"TRVW"
VERSION = 1
FIXED_HEADER = 40
ALIGN = 32
ARCH = "trav-cnn-1"
#: the dense architecture: valid convolutions and a zero-sum first kernel, so
#: that one convolution pass over a whole rotated terrain grid gives every
#: point's features (docs/model.md, "trav-cnn-2"; lib/cnn_dense.c)
ARCH_DENSE = "trav-cnn-2"
HEADS = ("L", "E", "A")

KV_I64, KV_F64, KV_STR, KV_F64A = 1, 2, 3, 4
DTYPE_F32 = 0

_INPUT_LAYOUT = ("patch 64x32 row-major float32: row 0 = front, col 0 = left "
                 "(trav/patch.h), heights minus the height at the pose; "
                 "speed appended after fc as (v - speed.mean_mps) / speed.std_mps")

#: per architecture: conv kernel sizes, padding, the features after the last
#: pool (channels x rows x cols) and the keys every file carries (checked by
#: the C loader)
ARCHS = {
    ARCH: {
        "kernels": (3, 3, 3), "padding": 1, "feat_hw": (8, 4),
        "meta": {
            "arch": ARCH,
            "arch.input_rows": 64,
            "arch.input_cols": 32,
            "arch.conv_layers": 3,
            "arch.conv_filters": 10,
            "arch.conv_kernel": 3,
            "arch.conv_padding": 1,
            "arch.pool": 2,
            "arch.fc": 256,
            "arch.head_fc": 256,
            "arch.head_layers": 2,
            "arch.heads": "L,E,A",
            "input.layout": _INPUT_LAYOUT,
        },
    },
    ARCH_DENSE: {
        # 64x32 -> conv3 62x30 -> pool 31x15 -> conv2 30x14 -> pool 15x7
        # -> conv2 14x6 -> pool 7x3: every input row and column reaches the
        # features (with 3x3 kernels the last two would not)
        "kernels": (3, 2, 2), "padding": 0, "feat_hw": (7, 3),
        "meta": {
            "arch": ARCH_DENSE,
            "arch.input_rows": 64,
            "arch.input_cols": 32,
            "arch.conv_layers": 3,
            "arch.conv_filters": 10,
            "arch.conv_kernels": "3,2,2",
            "arch.conv_padding": 0,
            "arch.conv1_zero_sum": 1,
            "arch.pool": 2,
            "arch.features": 210,
            "arch.fc": 256,
            "arch.head_fc": 256,
            "arch.head_layers": 2,
            "arch.heads": "L,E,A",
            "input.layout": _INPUT_LAYOUT,
        },
    },
}

#: architecture keys of the paper's network (trav-cnn-1)
ARCH_META = ARCHS[ARCH]["meta"]


def arch_spec(arch: str = ARCH) -> dict:
    """The specification of a known architecture (KeyError names it otherwise)."""
    if arch not in ARCHS:
        raise KeyError(f"unknown architecture {arch!r} (known: {', '.join(ARCHS)})")
    return ARCHS[arch]


def n_features(arch: str = ARCH) -> int:
    h, w = arch_spec(arch)["feat_hw"]
    return 10 * h * w


#: the widths a trav-cnn-2 file may choose for its fc layer ("arch.fc") and
#: its heads' hidden layers ("arch.head_fc"): multiples of 8 (the C kernels'
#: row blocks) up to 256.  trav-cnn-1 (the paper's network) has 256 and 256.
WIDTH_STEP, WIDTH_MAX = 8, 256


def width_ok(arch: str, w) -> bool:
    """Whether `w` is a width the architecture allows (see WIDTH_STEP)."""
    if arch_spec(arch) is ARCHS[ARCH]:
        return w == 256
    return isinstance(w, (int, np.integer)) and 0 < w <= WIDTH_MAX and w % WIDTH_STEP == 0


def widths(meta: dict) -> tuple:
    """(fc, head_fc) of a file's metadata (the architecture's defaults where
    the keys are absent)."""
    base = arch_spec(meta.get("arch", ARCH))["meta"]
    return (meta.get("arch.fc", base["arch.fc"]), meta.get("arch.head_fc", base["arch.head_fc"]))


def tensor_shapes(arch: str = ARCH, fc: int = 256, head_fc: int = 256) -> dict:
    """Names and shapes of the network's tensors (PyTorch state_dict layout:
    conv weight [out, in, ky, kx], linear weight [out, in]); `fc` and
    `head_fc` are the widths (trav-cnn-2 may narrow them, width_ok)."""
    spec = arch_spec(arch)
    for w in (fc, head_fc):
        if not width_ok(arch, w):
            raise ValueError(f"{arch}: width {w!r} not allowed (trav-cnn-1: 256; trav-cnn-2: "
                             f"a multiple of {WIDTH_STEP} up to {WIDTH_MAX})")
    s = {}
    for i, k in enumerate(spec["kernels"]):
        s[f"conv{i + 1}.weight"] = (10, 1 if i == 0 else 10, k, k)
        s[f"conv{i + 1}.bias"] = (10,)
    s["fc.weight"] = (fc, n_features(arch))
    s["fc.bias"] = (fc,)
    for h in HEADS:
        s[f"{h}.fc1.weight"] = (head_fc, fc + 1)
        s[f"{h}.fc1.bias"] = (head_fc,)
        s[f"{h}.fc2.weight"] = (head_fc, head_fc)
        s[f"{h}.fc2.bias"] = (head_fc,)
        s[f"{h}.out.weight"] = (1, head_fc)
        s[f"{h}.out.bias"] = (1,)
    return s


class WeightsError(Exception):
    """A weights file that cannot be used; .kind is 'format', 'version',
    'checksum', 'shape' or 'invalid' (the C loader's TRAV_E_* of the same name)."""

    def __init__(self, kind: str, msg: str):
        super().__init__(msg)
        self.kind = kind


# ---------------------------------------------------------------------------
# writing

def _name(s: str) -> bytes:
    b = s.encode("utf-8")
    if not 1 <= len(b) <= 256:
        raise ValueError(f"name {s!r}: length must be 1..256 bytes")
    return struct.pack("<I", len(b)) + b


def _kv(key: str, value) -> bytes:
    out = _name(key)
    if isinstance(value, (bool, np.bool_)):
        value = int(value)
    if isinstance(value, (int, np.integer)):
        return out + struct.pack("<Iq", KV_I64, int(value))
    if isinstance(value, (float, np.floating)):
        return out + struct.pack("<Id", KV_F64, float(value))
    if isinstance(value, str):
        b = value.encode("utf-8")
        if b"\0" in b:
            raise ValueError(f"metadata {key!r}: NUL byte in string")
        return out + struct.pack("<II", KV_STR, len(b)) + b
    arr = np.asarray(value, dtype="<f8").ravel()
    return out + struct.pack("<II", KV_F64A, arr.size) + arr.tobytes()


def _align(n: int) -> int:
    return (n + ALIGN - 1) // ALIGN * ALIGN


def encode_weights(tensors: dict, meta: dict | None = None, *, check_arch: bool = True) -> bytes:
    """The bytes of a TRVW file.  `meta` is merged over the architecture's
    keys (meta["arch"], default trav-cnn-1; a test can override them to write
    another architecture); values: int -> i64, float -> f64, str -> string,
    sequence of numbers -> f64 array.  With check_arch the tensors must be
    exactly tensor_shapes(arch) (and finite)."""
    arch = (meta or {}).get("arch", ARCH)
    base = ARCHS[arch]["meta"] if arch in ARCHS else ARCH_META
    meta = {**base, **(meta or {})}
    arrays = {k: np.ascontiguousarray(v, dtype="<f4") for k, v in tensors.items()}
    if check_arch:
        want = tensor_shapes(arch, *widths(meta))
        if set(arrays) != set(want):
            missing = sorted(set(want) - set(arrays))
            extra = sorted(set(arrays) - set(want))
            raise ValueError(f"tensors do not match the architecture: missing {missing}, "
                             f"unexpected {extra}")
        for k, a in arrays.items():
            if a.shape != want[k]:
                raise ValueError(f"tensor {k}: shape {a.shape}, expected {want[k]}")
            if not np.all(np.isfinite(a)):
                raise ValueError(f"tensor {k}: non-finite values")
        for k in ("speed.mean_mps", "speed.std_mps", "speed.min_mps", "speed.max_mps"):
            if k not in meta:
                raise ValueError(f"metadata {k!r} missing")
        order = list(want)  # canonical order
    else:
        order = list(arrays)

    payload = bytearray()
    table = []
    for name in order:
        a = arrays[name]
        off = _align(len(payload))
        payload += b"\0" * (off - len(payload))
        raw = a.tobytes()
        table.append((name, a.shape, off, zlib.crc32(raw)))
        payload += raw
    kv = b"".join(_kv(k, v) for k, v in meta.items())
    tab = b""
    for name, shape, off, crc in table:
        tab += _name(name) + struct.pack("<II", DTYPE_F32, len(shape))
        tab += struct.pack(f"<{len(shape)}Q", *shape) + struct.pack("<QI", off, crc)
    header_bytes = FIXED_HEADER + len(kv) + len(tab) + 4
    data_offset = _align(header_bytes)
    fixed = MAGIC + struct.pack("<IIIIQQI", VERSION, header_bytes, len(meta), len(table),
                                data_offset, len(payload), zlib.crc32(bytes(payload)))
    head = fixed + kv + tab
    head += struct.pack("<I", zlib.crc32(head))
    return head + b"\0" * (data_offset - header_bytes) + bytes(payload)


def write_weights(path: str, tensors: dict, meta: dict | None = None, *,
                  check_arch: bool = True) -> None:
    """Write a TRVW file atomically (temporary name in the same folder, then
    rename), so a failed export never leaves a half-written file."""
    data = encode_weights(tensors, meta, check_arch=check_arch)
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with replacing(path) as tmp, open(tmp, "wb") as f:
        f.write(data)


# ---------------------------------------------------------------------------
# reading (the same checks as lib/cnn_weights.c)

def decode_weights(buf: bytes, name: str = "weights", *, check_arch: bool = True):
    """Parse and verify a TRVW image: returns (meta, tensors)."""
    def fail(kind, msg):
        raise WeightsError(kind, f"{name}: {msg}")

    n = len(buf)
    if n < 4 or buf[:4] != MAGIC:
        fail("format", "not a TRVW weights file (bad magic)")
    if n < FIXED_HEADER + 4:
        fail("format", f"truncated header ({n} bytes)")
    version, hb, n_kv, n_t, doff, dlen, dcrc = struct.unpack_from("<IIIIQQI", buf, 4)
    if version != VERSION:
        fail("version", f"TRVW format version {version}, this reader reads version {VERSION}")
    if hb < FIXED_HEADER + 4:
        fail("format", f"header size {hb} too small")
    if hb > n:
        fail("format", f"truncated: {n} bytes, the header alone needs {hb}")
    if doff % ALIGN or doff < hb:
        fail("format", f"bad data offset {doff}")
    if doff + dlen > n:
        fail("format", f"truncated: {n} bytes, the header says {doff + dlen}")
    if doff + dlen != n:
        fail("format", f"{n - doff - dlen} trailing bytes after the payload")
    if zlib.crc32(buf[:hb - 4]) != struct.unpack_from("<I", buf, hb - 4)[0]:
        fail("checksum", "CRC mismatch in the header and tensor table")
    pos = FIXED_HEADER
    end = hb - 4

    def take(k):
        nonlocal pos
        if end - pos < k:
            fail("format", f"truncated table at byte {pos}")
        b = buf[pos:pos + k]
        pos += k
        return b

    def rname():
        (ln,) = struct.unpack("<I", take(4))
        if not 1 <= ln <= 256:
            fail("format", f"bad name length {ln} at byte {pos}")
        return take(ln).decode("utf-8")

    meta = {}
    for _ in range(n_kv):
        key = rname()
        (typ,) = struct.unpack("<I", take(4))
        if typ == KV_I64:
            (v,) = struct.unpack("<q", take(8))
        elif typ == KV_F64:
            (v,) = struct.unpack("<d", take(8))
        elif typ == KV_STR:
            (ln,) = struct.unpack("<I", take(4))
            v = take(ln).decode("utf-8")
        elif typ == KV_F64A:
            (ln,) = struct.unpack("<I", take(4))
            v = np.frombuffer(take(8 * ln), "<f8").tolist()
        else:
            fail("format", f"metadata {key!r}: unknown value type {typ}")
        if key in meta:
            fail("format", f"duplicate metadata key {key!r}")
        meta[key] = v
    tensors = {}
    data = buf[doff:doff + dlen]
    for _ in range(n_t):
        tname = rname()
        dtype, ndim = struct.unpack("<II", take(8))
        if dtype != DTYPE_F32:
            fail("format", f"tensor {tname}: unsupported dtype {dtype}")
        if not 1 <= ndim <= 4:
            fail("format", f"tensor {tname}: ndim {ndim} outside 1..4")
        dims = struct.unpack(f"<{ndim}Q", take(8 * ndim))
        off, crc = struct.unpack("<QI", take(12))
        count = int(np.prod(dims, dtype=np.float64))
        if off % ALIGN or off + 4 * count > dlen or min(dims) == 0:
            fail("format", f"tensor {tname}: bad offset or size")
        raw = data[off:off + 4 * count]
        if zlib.crc32(raw) != crc:
            fail("checksum", f"CRC mismatch in tensor {tname}")
        if tname in tensors:
            fail("format", f"duplicate tensor {tname!r}")
        tensors[tname] = np.frombuffer(raw, "<f4").reshape(dims).astype(np.float32)
    if pos != end:
        fail("format", f"{end - pos} unexplained bytes after the tensor table")
    if zlib.crc32(data) != dcrc:
        fail("checksum", "CRC mismatch in the payload (between tensors)")
    if check_arch:
        arch = meta.get("arch")
        if arch not in ARCHS:
            fail("shape", f"architecture {arch!r}, this reader runs {', '.join(map(repr, ARCHS))}")
        for k, v in ARCHS[arch]["meta"].items():
            if k in ("arch.fc", "arch.head_fc") and k in meta:
                if not width_ok(arch, meta[k]):
                    fail("shape", f"{k} = {meta[k]!r}, {arch} allows "
                         + ("256" if arch == ARCH else
                            f"a multiple of {WIDTH_STEP} up to {WIDTH_MAX}"))
            elif k.startswith("arch.") and meta.get(k) != v:
                fail("shape", f"{k} = {meta.get(k)!r}, the network has {v!r}")
        shapes = tensor_shapes(arch, *widths(meta))
        for k, shape in shapes.items():
            if k not in tensors:
                fail("format", f"missing tensor {k}")
            if tensors[k].shape != shape:
                fail("shape", f"tensor {k} has shape {tensors[k].shape}, needs {shape}")
            if not np.all(np.isfinite(tensors[k])):
                fail("format", f"tensor {k}: non-finite values")
        extra = set(tensors) - set(shapes)
        if extra:
            fail("shape", f"unexpected tensor {sorted(extra)[0]} (another architecture?)")
        sp = [meta.get(k) for k in ("speed.mean_mps", "speed.std_mps",
                                    "speed.min_mps", "speed.max_mps")]
        if any(not isinstance(v, (int, float)) for v in sp):
            fail("format", "speed normalisation keys missing")
        if not sp[1] > 0 or not sp[2] <= sp[3]:
            fail("invalid", "bad speed normalisation")
    return meta, tensors


def read_weights(path: str, *, check_arch: bool = True):
    """Read and verify a TRVW file: (meta dict, tensors dict of float32 arrays)."""
    with open(path, "rb") as f:
        buf = f.read()
    return decode_weights(buf, path, check_arch=check_arch)


# ---------------------------------------------------------------------------
# numpy reference forward pass (float32, written from the architecture, not
# from the C code)

def _conv_relu_pool(x, w, b, pad):
    """x: (n, cin, H, W); kxk conv (zero padding `pad`) + bias, ReLU, 2x2
    max pool (floor)."""
    n, cin, H, W = x.shape
    k = w.shape[2]
    xp = np.pad(x, ((0, 0), (0, 0), (pad, pad), (pad, pad)))
    Ho, Wo = H + 2 * pad - k + 1, W + 2 * pad - k + 1
    y = np.zeros((n, w.shape[0], Ho, Wo), np.float32)
    for ky in range(k):
        for kx in range(k):
            y += np.einsum("nchw,oc->nohw", xp[:, :, ky:ky + Ho, kx:kx + Wo],
                           w[:, :, ky, kx], dtype=np.float32)
    y += b[None, :, None, None]
    y = np.maximum(y, 0)
    Hp, Wp = Ho // 2, Wo // 2
    y = y[:, :, :2 * Hp, :2 * Wp]
    return y.reshape(n, -1, Hp, 2, Wp, 2).max(axis=(3, 5))


def forward(tensors: dict, meta: dict, patches, speeds_mps) -> np.ndarray:
    """Network outputs (n, 3) = L, E, A (raw, not clamped) for patches
    (n, 64, 32) or (n, 2048) and speeds (n,) in m/s."""
    pad = arch_spec(meta.get("arch", ARCH))["padding"]
    t = {k: np.asarray(v, np.float32) for k, v in tensors.items()}
    x = np.asarray(patches, np.float32).reshape(-1, 1, 64, 32)
    v = np.asarray(speeds_mps, np.float64).reshape(-1)
    vn = ((v - meta["speed.mean_mps"]) / meta["speed.std_mps"]).astype(np.float32)
    for i in range(3):
        x = _conv_relu_pool(x, t[f"conv{i + 1}.weight"], t[f"conv{i + 1}.bias"], pad)
    f = x.reshape(len(x), -1)
    f = np.maximum(f @ t["fc.weight"].T + t["fc.bias"], 0)
    f = np.concatenate([f, vn[:, None]], axis=1)
    out = []
    for h in HEADS:
        z = np.maximum(f @ t[f"{h}.fc1.weight"].T + t[f"{h}.fc1.bias"], 0)
        z = np.maximum(z @ t[f"{h}.fc2.weight"].T + t[f"{h}.fc2.bias"], 0)
        out.append(z @ t[f"{h}.out.weight"].T + t[f"{h}.out.bias"])
    return np.concatenate(out, axis=1).astype(np.float32)


def random_tensors(seed: int = 0, scale: float = 1.0, arch: str = ARCH, fc: int = 256,
                   head_fc: int = 256) -> dict:
    """A model with PyTorch's default initialisation (uniform in
    +-1/sqrt(fan_in), weights and biases), for tests and golden vectors.
    For trav-cnn-2 the first kernel is made zero-sum (its constraint); `fc`
    and `head_fc` are its widths (pass the same as "arch.fc" / "arch.head_fc"
    to encode_weights)."""
    rng = np.random.default_rng(seed)
    out = {}
    shapes = tensor_shapes(arch, fc, head_fc)
    for k, shape in shapes.items():
        wshape = shape if k.endswith(".weight") else shapes[k[:-5] + ".weight"]
        fan_in = int(np.prod(wshape[1:]))
        lim = scale / np.sqrt(fan_in)
        out[k] = rng.uniform(-lim, lim, shape).astype(np.float32)
    if arch_spec(arch)["meta"].get("arch.conv1_zero_sum"):
        w = out["conv1.weight"].astype(np.float64)
        out["conv1.weight"] = (w - w.mean(axis=(1, 2, 3), keepdims=True)).astype(np.float32)
    return out


def default_speed_meta(vmin: float = 0.07, vmax: float = 2.69) -> dict:
    """Speed normalisation for a uniform speed range (the paper's): mean =
    midpoint, std = the uniform distribution's standard deviation."""
    return {"speed.mean_mps": 0.5 * (vmin + vmax),
            "speed.std_mps": (vmax - vmin) / np.sqrt(12.0),
            "speed.min_mps": float(vmin), "speed.max_mps": float(vmax)}


# ---------------------------------------------------------------------------

def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m libtrav.weights",
                                 description="Inspect a TRVW weights file.")
    ap.add_argument("file")
    a = ap.parse_args(argv)
    try:
        meta, tensors = read_weights(a.file)
    except (OSError, WeightsError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    for k, v in meta.items():
        print(f"{k} = {v}")
    n = sum(t.size for t in tensors.values())
    print(f"# {len(tensors)} tensors, {n} parameters")
    return 0


if __name__ == "__main__":
    sys.exit(main())
