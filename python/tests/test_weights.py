"""TRVW weights: round trip, corrupt files (Python reader and C loader), and
the numpy reference forward pass against the C forward pass (ctypes).
numpy only: no PyTorch needed."""

import ctypes
import os
import struct
import zlib
from ctypes import POINTER, c_char, c_float, c_int, c_size_t, c_void_p

import numpy as np
import pytest

import libtrav
from libtrav import weights as W

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
GOLD = os.path.join(REPO, "tests", "data", "cnn")

TRAV_E_INVALID, TRAV_E_NONFINITE = -1, -4
TRAV_E_FORMAT, TRAV_E_VERSION, TRAV_E_CHECKSUM, TRAV_E_SHAPE = -7, -8, -9, -10


class Err(ctypes.Structure):
    _fields_ = [("status", c_int), ("msg", c_char * 512)]


@pytest.fixture(scope="module")
def lib():
    so = ctypes.CDLL(libtrav.library_path)
    so.trav_cnn_load_memory.argtypes = [c_void_p, c_size_t, POINTER(c_void_p), POINTER(Err)]
    so.trav_cnn_load_memory.restype = c_int
    so.trav_cnn_destroy.argtypes = [c_void_p]
    so.trav_cnn_destroy.restype = None
    so.trav_cnn_predict.argtypes = [c_void_p, POINTER(c_float), POINTER(c_float), c_size_t,
                                    POINTER(c_float), c_int, c_void_p, POINTER(Err)]
    so.trav_cnn_predict.restype = c_int
    return so


def c_load(lib, data: bytes):
    h = c_void_p()
    e = Err()
    buf = ctypes.create_string_buffer(data, len(data))
    st = lib.trav_cnn_load_memory(buf, len(data), ctypes.byref(h), ctypes.byref(e))
    return st, h, e.msg.decode()


def c_forward(lib, data: bytes, patches, speeds, threads=2):
    st, h, msg = c_load(lib, data)
    assert st == 0, msg
    try:
        P = np.ascontiguousarray(patches, np.float32)
        V = np.ascontiguousarray(speeds, np.float32)
        out = np.empty((len(V), 3), np.float32)
        e = Err()
        fp = POINTER(c_float)
        st = lib.trav_cnn_predict(h, P.ctypes.data_as(fp), V.ctypes.data_as(fp), len(V),
                                  out.ctypes.data_as(fp), threads, None, ctypes.byref(e))
        return st, out, e.msg.decode()
    finally:
        lib.trav_cnn_destroy(h)


def model_bytes(seed=1, **meta):
    return W.encode_weights(W.random_tensors(seed, 2.0), {**W.default_speed_meta(), **meta})


def test_round_trip(tmp_path):
    t = W.random_tensors(3)
    meta = {**W.default_speed_meta(0.1, 2.5), "train.dataset": "a.trd,b.trd",
            "train.val_mae": [0.1, 0.2, 0.3], "train.epochs": 12, "train.val_loss": 0.2}
    p = str(tmp_path / "w.trvw")
    W.write_weights(p, t, meta)
    assert os.listdir(tmp_path) == ["w.trvw"]  # no temporary left behind
    m2, t2 = W.read_weights(p)
    assert set(t2) == set(W.tensor_shapes())
    for k in t:
        assert t2[k].dtype == np.float32 and np.array_equal(t2[k], t[k])
    assert m2["train.val_mae"] == [0.1, 0.2, 0.3] and m2["train.epochs"] == 12
    assert m2["arch"] == "trav-cnn-1" and m2["speed.min_mps"] == 0.1
    with open(p, "rb") as f:
        data = f.read()
    assert data[:4] == b"TRVW"
    (hb,) = struct.unpack_from("<I", data, 8)
    (doff,) = struct.unpack_from("<Q", data, 20)
    assert doff % 32 == 0 and doff >= hb
    # Writing is deterministic.
    assert W.encode_weights(t, meta) == data


def test_writer_refuses_bad_models():
    t = W.random_tensors(0)
    with pytest.raises(ValueError):
        W.encode_weights({k: v for k, v in t.items() if k != "fc.bias"}, W.default_speed_meta())
    bad = dict(t)
    bad["conv1.weight"] = np.full((10, 1, 3, 3), np.nan, np.float32)
    with pytest.raises(ValueError):
        W.encode_weights(bad, W.default_speed_meta())
    with pytest.raises(ValueError):
        W.encode_weights(t, {})  # no speed normalisation


def corruptions(data: bytes):
    """(name, bytes, python kind, C status)."""
    hb = struct.unpack_from("<I", data, 8)[0]
    doff = struct.unpack_from("<Q", data, 20)[0]

    def flip(pos):
        b = bytearray(data)
        b[pos] ^= 0x20
        return bytes(b)

    v2 = bytearray(data)
    struct.pack_into("<I", v2, 4, 2)
    return [
        ("empty", b"", "format", TRAV_E_FORMAT),
        ("magic", b"GGUF" + data[4:], "format", TRAV_E_FORMAT),
        ("version", bytes(v2), "version", TRAV_E_VERSION),
        ("truncated header", data[:hb - 10], "format", TRAV_E_FORMAT),
        ("truncated payload", data[:-3], "format", TRAV_E_FORMAT),
        ("trailing", data + b"\0", "format", TRAV_E_FORMAT),
        ("header bit", flip(hb // 2), "checksum", TRAV_E_CHECKSUM),
        ("payload bit", flip(doff + 123457), "checksum", TRAV_E_CHECKSUM),
    ]


def test_corrupt_files(lib):
    data = model_bytes()
    for name, bad, kind, status in corruptions(data):
        with pytest.raises(W.WeightsError) as ei:
            W.decode_weights(bad, name)
        assert ei.value.kind == kind, name
        st, h, msg = c_load(lib, bad)
        assert st == status, f"{name}: C said {st} {msg}"
        assert msg, name
    st, h, msg = c_load(lib, data)
    assert st == 0, msg
    lib.trav_cnn_destroy(h)


def test_other_architecture(lib):
    t = W.random_tensors(0)
    t["conv1.weight"] = np.zeros((12, 1, 3, 3), np.float32)
    t["conv1.bias"] = np.zeros(12, np.float32)
    data = W.encode_weights(t, {**W.default_speed_meta(), "arch.conv_filters": 12},
                            check_arch=False)
    with pytest.raises(W.WeightsError) as ei:
        W.decode_weights(data)
    assert ei.value.kind == "shape"
    st, _, msg = c_load(lib, data)
    assert st == TRAV_E_SHAPE and "conv_filters" in msg
    # Right keys, one tensor of another shape.
    t = W.random_tensors(0)
    t["fc.weight"] = np.zeros((256, 321), np.float32)
    data = W.encode_weights(t, W.default_speed_meta(), check_arch=False)
    st, _, msg = c_load(lib, data)
    assert st == TRAV_E_SHAPE and "fc.weight" in msg and "256x321" in msg
    # An extra tensor.
    t = W.random_tensors(0)
    t["batchnorm.weight"] = np.ones(10, np.float32)
    st, _, msg = c_load(lib, W.encode_weights(t, W.default_speed_meta(), check_arch=False))
    assert st == TRAV_E_SHAPE and "batchnorm.weight" in msg
    # A missing tensor.
    t = W.random_tensors(0)
    del t["A.out.bias"]
    st, _, msg = c_load(lib, W.encode_weights(t, W.default_speed_meta(), check_arch=False))
    assert st == TRAV_E_FORMAT and "A.out.bias" in msg
    # Bad speed normalisation.
    st, _, msg = c_load(lib, W.encode_weights(W.random_tensors(0),
                                              {**W.default_speed_meta(), "speed.std_mps": -1.0}))
    assert st == TRAV_E_INVALID and "speed.std_mps" in msg


def test_numpy_matches_c(lib, rng):
    data = model_bytes(seed=11)
    meta, t = W.decode_weights(data)
    # Patches from the library's own sampler on a random terrain.
    ny, nx, cell = 161, 201, 0.125
    j, i = np.mgrid[0:ny, 0:nx]
    z = (np.sin(0.07 * i) * np.cos(0.05 * j) + 0.1 * rng.standard_normal((ny, nx))).astype(np.float32)
    with libtrav.HeightMap(z, cell=cell) as hm:
        n = 150
        poses = np.column_stack([rng.uniform(6, 19, n), rng.uniform(-14, -6, n) + 20.0,
                                 rng.uniform(-np.pi, np.pi, n)])
        P, valid = libtrav.sample_patches(hm, poses)
    P = np.asarray(P, np.float32).reshape(-1, 64, 32)[np.asarray(valid, bool)]
    assert len(P) > 100
    V = rng.uniform(0.0, 3.0, len(P)).astype(np.float32)
    ref = W.forward(t, meta, P, V)
    st, out, msg = c_forward(lib, data, P, V)
    assert st == 0, msg
    assert np.max(np.abs(out - ref)) < 1e-5 * max(1.0, float(np.max(np.abs(ref))))
    # Threads do not change a bit.
    st1, out1, _ = c_forward(lib, data, P, V, threads=1)
    assert np.array_equal(out, out1)
    # NaN in a patch: that item is NaN, the call reports it.
    P2 = P.copy()
    P2[3, 10, 7] = np.nan
    st, out2, msg = c_forward(lib, data, P2, V)
    assert st == TRAV_E_NONFINITE and "patch 3" in msg
    assert np.all(np.isnan(out2[3])) and np.array_equal(np.delete(out2, 3, 0), np.delete(out, 3, 0))


def test_golden_numpy():
    meta, t = W.read_weights(os.path.join(GOLD, "golden.trvw"))
    P = np.fromfile(os.path.join(GOLD, "golden_patches.bin"), "<f4").reshape(-1, 64, 32)
    V = np.fromfile(os.path.join(GOLD, "golden_speeds.bin"), "<f4")
    ref = np.fromfile(os.path.join(GOLD, "golden_out.bin"), "<f4").reshape(-1, 3)
    assert np.max(np.abs(W.forward(t, meta, P, V) - ref)) < 1e-5


def test_cli_info(tmp_path, capsys):
    assert W.main([os.path.join(GOLD, "golden.trvw")]) == 0
    assert "trav-cnn-1" in capsys.readouterr().out
    p = tmp_path / "bad.trvw"
    p.write_bytes(b"TRVW" + b"\0" * 10)
    assert W.main([str(p)]) == 1


def test_dense_architecture(lib, rng):
    """trav-cnn-2: written, verified and run by C like the paper's network; the
    C loader refuses first kernels that do not sum to zero (the dense sweep
    relies on them ignoring the patch's height offset)."""
    t = W.random_tensors(5, 2.0, arch=W.ARCH_DENSE)
    assert t["fc.weight"].shape == (256, 210) and t["conv2.weight"].shape == (10, 10, 2, 2)
    data = W.encode_weights(t, {"arch": W.ARCH_DENSE, **W.default_speed_meta()})
    meta, t2 = W.decode_weights(data)
    assert meta["arch"] == W.ARCH_DENSE and meta["arch.conv_kernels"] == "3,2,2"
    P = (0.4 * rng.standard_normal((40, 64, 32))).astype(np.float32)
    V = rng.uniform(0.1, 2.6, 40).astype(np.float32)
    ref = W.forward(t2, meta, P, V)
    st, out, msg = c_forward(lib, data, P, V)
    assert st == 0, msg
    assert np.max(np.abs(out - ref)) < 1e-5 * max(1.0, float(np.max(np.abs(ref))))
    # a height offset changes nothing (to float rounding)
    st, out_off, _ = c_forward(lib, data, P + 25.0, V)
    assert np.max(np.abs(out_off - out)) < 1e-4
    # the golden dense model of tests/test_cnn.c
    meta, t = W.read_weights(os.path.join(GOLD, "golden_dense.trvw"))
    P = np.fromfile(os.path.join(GOLD, "golden_patches.bin"), "<f4").reshape(-1, 64, 32)
    Vg = np.fromfile(os.path.join(GOLD, "golden_speeds.bin"), "<f4")
    gref = np.fromfile(os.path.join(GOLD, "golden_dense_out.bin"), "<f4").reshape(-1, 3)
    assert np.max(np.abs(W.forward(t, meta, P, Vg) - gref)) < 1e-5
    # not zero-sum
    t = W.random_tensors(5, 2.0, arch=W.ARCH_DENSE)
    t["conv1.weight"][3, 0, 1, 1] += 0.5
    st, _, msg = c_load(lib, W.encode_weights(t, {"arch": W.ARCH_DENSE, **W.default_speed_meta()}))
    assert st == TRAV_E_INVALID and "zero-sum" in msg and "kernel 3" in msg
    # a trav-cnn-2 file with trav-cnn-1's tensors
    data = W.encode_weights(W.random_tensors(0), {"arch": W.ARCH_DENSE, **W.default_speed_meta()},
                            check_arch=False)
    with pytest.raises(W.WeightsError):
        W.decode_weights(data)
    st, _, msg = c_load(lib, data)
    assert st != 0


def test_narrow_widths(lib, rng):
    """trav-cnn-2 may narrow its fc layer and heads ("arch.fc", "arch.head_fc",
    multiples of 8 up to 256): written, verified, run by C and by the numpy
    reference alike; other widths are refused by the writer, the reader and
    the C loader, and trav-cnn-1 keeps the paper's 256."""
    t = W.random_tensors(7, 2.0, arch=W.ARCH_DENSE, fc=40, head_fc=24)
    assert t["fc.weight"].shape == (40, 210) and t["L.fc1.weight"].shape == (24, 41)
    meta_in = {"arch": W.ARCH_DENSE, "arch.fc": 40, "arch.head_fc": 24, **W.default_speed_meta()}
    data = W.encode_weights(t, meta_in)
    meta, t2 = W.decode_weights(data)
    assert W.widths(meta) == (40, 24)
    P = (0.4 * rng.standard_normal((37, 64, 32))).astype(np.float32)
    V = rng.uniform(0.1, 2.6, 37).astype(np.float32)
    ref = W.forward(t2, meta, P, V)
    st, out, msg = c_forward(lib, data, P, V)
    assert st == 0, msg
    assert np.max(np.abs(out - ref)) < 1e-5 * max(1.0, float(np.max(np.abs(ref))))
    # the widths must match the tensors, and be allowed
    with pytest.raises(ValueError, match="shape"):
        W.encode_weights(t, {**meta_in, "arch.fc": 48})
    bad = W.encode_weights(t, {**meta_in, "arch.fc": 48}, check_arch=False)
    with pytest.raises(W.WeightsError, match="fc.weight"):
        W.decode_weights(bad)
    st, _, msg = c_load(lib, bad)
    assert st != 0 and "fc.weight" in msg
    t44 = W.random_tensors(7, 2.0, arch=W.ARCH_DENSE, fc=40, head_fc=24)
    bad = W.encode_weights(t44, {**meta_in, "arch.head_fc": 20}, check_arch=False)
    with pytest.raises(W.WeightsError, match="arch.head_fc = 20"):
        W.decode_weights(bad)
    st, _, msg = c_load(lib, bad)
    assert st != 0 and "arch.head_fc = 20" in msg
    for w in (0, 12, 264):
        with pytest.raises(ValueError):
            W.tensor_shapes(W.ARCH_DENSE, fc=w)
    with pytest.raises(ValueError):
        W.tensor_shapes(W.ARCH, head_fc=128)
    # the golden narrow model of tests/test_cnn.c
    meta, t = W.read_weights(os.path.join(GOLD, "golden_narrow.trvw"))
    assert W.widths(meta) == (40, 24)
    P = np.fromfile(os.path.join(GOLD, "golden_patches.bin"), "<f4").reshape(-1, 64, 32)
    Vg = np.fromfile(os.path.join(GOLD, "golden_speeds.bin"), "<f4")
    gref = np.fromfile(os.path.join(GOLD, "golden_narrow_out.bin"), "<f4").reshape(-1, 3)
    assert np.max(np.abs(W.forward(t, meta, P, Vg) - gref)) < 1e-5
    net = libtrav.Network(os.path.join(GOLD, "golden_narrow.trvw"))
    assert (net.info["fc_width"], net.info["head_fc_width"]) == (40, 24)
    assert np.max(np.abs(net.predict(P, Vg) - gref)) < 1e-5
