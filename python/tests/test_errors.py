"""Status codes map to exception classes carrying the library's message."""

import os
import pickle
import re

import numpy as np
import pytest

import libtrav as lt
from libtrav import _lib, errors


def header_status_map(repo_root):
    """(name, value, text) of TRAV_STATUS_MAP parsed from common.h."""
    path = os.path.join(repo_root, "include", "trav", "common.h")
    if not os.path.exists(path):
        pytest.skip("include/trav/common.h not found (installed package?)")
    with open(path) as f:
        src = f.read()
    return [(n, int(v), t) for n, v, t in
            re.findall(r'XX\((TRAV_\w+),\s*(-?\d+),\s*"([^"]*)"\)', src)]


def test_every_status_code_is_mapped(repo_root):
    codes = header_status_map(repo_root)
    assert len(codes) >= 16 and codes[0] == ("TRAV_OK", 0, "success")
    assert {v: n for n, v, _ in codes} == errors.STATUS_NAMES
    classes = set()
    for name, value, text in codes:
        # the loaded library agrees with the header
        assert lt.status_name(value) == name
        assert lt.strerror(value) == text
        if value == 0:
            continue
        cls = errors.error_class(value)
        assert cls is not lt.TravError and issubclass(cls, lt.TravError)
        assert cls.status == value
        classes.add(cls)
        e = errors.make_error(value, "the message")
        assert type(e) is cls and e.code == value and e.name == name
        assert e.message == "the message"
        assert str(e) == f"the message [{name}]"
        assert getattr(lt, cls.__name__) is cls  # exported at the top level
    assert len(classes) == len(codes) - 1  # one class per code


def test_unknown_code_and_empty_message():
    e = errors.make_error(-999, "odd")
    assert type(e) is lt.TravError and e.name == "TRAV_E_UNKNOWN"
    assert lt.status_name(-999) == "TRAV_E_UNKNOWN"
    assert lt.strerror(-999) == "unknown status"
    e = errors.make_error(-3)
    assert e.message == "TRAV_E_RANGE"


def test_builtin_bases():
    assert issubclass(lt.TravInvalidError, ValueError)
    assert issubclass(lt.TravRangeError, ValueError)
    assert issubclass(lt.TravNonFiniteError, ValueError)
    assert issubclass(lt.TravFormatError, ValueError)
    assert issubclass(lt.TravChecksumError, ValueError)
    assert issubclass(lt.TravIOError, OSError)
    assert issubclass(lt.TravNoMemError, MemoryError)
    assert issubclass(lt.TravNotFoundError, LookupError)
    assert issubclass(lt.TravUnsupportedError, NotImplementedError)
    e = lt.TravIOError(-6, "x.tif: truncated")
    assert e.errno is None and str(e) == "x.tif: truncated [TRAV_E_IO]"


def test_pickle_round_trip():
    for code in errors.STATUS_NAMES:
        if code:
            e = errors.make_error(code, f"message {code}")
            p = pickle.loads(pickle.dumps(e))
            assert type(p) is type(e) and p.code == code and p.message == e.message


def test_check_uses_the_library_message_or_context():
    err = _lib.new_error()
    err.status = -7
    err.msg = b"weights.bin: bad magic"
    with pytest.raises(lt.TravFormatError, match=r"^weights.bin: bad magic \[TRAV_E_FORMAT\]$"):
        _lib.check(-7, err, "ignored")
    with pytest.raises(lt.TravChecksumError, match=r"^load\(x\): checksum mismatch"):
        _lib.check(-9, None, "load(x)")
    _lib.check(0, None)  # OK raises nothing


def test_messages_from_the_library_reach_python():
    z = np.zeros((4, 4), np.float32)
    z[2, 1] = np.nan
    with pytest.raises(lt.TravNonFiniteError) as ei:
        lt.HeightMap(z, 0.1)
    assert ei.value.message == "height at row 2, col 1 is NaN"
    with pytest.raises(lt.TravInvalidError) as ei:
        lt.HeightMap(np.zeros((4, 4)), -0.1)
    assert "cell size -0.1 m" in ei.value.message


def test_missing_symbol_stub():
    stub = _lib._unsupported_stub("trav_does_not_exist")
    with pytest.raises(lt.TravUnsupportedError, match="trav_does_not_exist is not in"):
        stub(1, 2)
    assert not _lib.has("trav_does_not_exist")
    assert _lib.has("trav_patch_sample_batch")
    assert _lib.missing == [], f"libtrav.so lacks {_lib.missing}"
