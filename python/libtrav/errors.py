"""Exceptions raised for libtrav status codes.

Every non-OK ``trav_status`` becomes a :class:`TravError` -- or the subclass
registered for its code -- carrying the numeric code, the symbolic name
(``"TRAV_E_RANGE"``) and the library's message (the ``trav_error`` text, or
context added by the wrapper when the C call has no message).

The subclasses also derive from the closest built-in exception, so ordinary
Python handlers work too: an invalid argument is a ``ValueError``, an I/O
error an ``OSError``, running out of memory a ``MemoryError``.

This module is pure Python (it does not load the library); the code table
mirrors ``TRAV_STATUS_MAP`` in ``include/trav/common.h`` and a test checks the
two agree.
"""

from __future__ import annotations

__all__ = [
    "TravError",
    "TravInvalidError",
    "TravNoMemError",
    "TravRangeError",
    "TravNonFiniteError",
    "TravBufSizeError",
    "TravIOError",
    "TravFormatError",
    "TravVersionError",
    "TravChecksumError",
    "TravShapeError",
    "TravUnsupportedError",
    "TravInternalError",
    "TravNotFoundError",
    "TravUnreachableError",
    "TravCancelledError",
    "TravRefusedError",
    "STATUS_NAMES",
    "error_class",
    "make_error",
]

#: code -> symbolic name, exactly as TRAV_STATUS_MAP in trav/common.h.
STATUS_NAMES = {
    0: "TRAV_OK",
    -1: "TRAV_E_INVALID",
    -2: "TRAV_E_NOMEM",
    -3: "TRAV_E_RANGE",
    -4: "TRAV_E_NONFINITE",
    -5: "TRAV_E_BUFSIZE",
    -6: "TRAV_E_IO",
    -7: "TRAV_E_FORMAT",
    -8: "TRAV_E_VERSION",
    -9: "TRAV_E_CHECKSUM",
    -10: "TRAV_E_SHAPE",
    -11: "TRAV_E_UNSUPPORTED",
    -12: "TRAV_E_INTERNAL",
    -13: "TRAV_E_NOTFOUND",
    -14: "TRAV_E_UNREACHABLE",
    -15: "TRAV_E_CANCELLED",
    -16: "TRAV_E_REFUSED",
}


class TravError(Exception):
    """A libtrav call failed.

    Attributes:
        code:    the (negative) trav_status value
        name:    its symbolic name, e.g. ``"TRAV_E_FORMAT"``
        message: the library's message (with context, e.g. the cell or pose)
    """

    #: the status code a subclass stands for (None for the base class)
    status = None

    def __init__(self, code: int, message: str = ""):
        self.code = int(code)
        self.name = STATUS_NAMES.get(self.code, "TRAV_E_UNKNOWN")
        self.message = message or self.name
        super().__init__(self.code, self.message)

    def __str__(self) -> str:
        return f"{self.message} [{self.name}]"

    def __reduce__(self):
        # Exceptions pickle as cls(*args): keep (code, message) round-tripping
        # (multiprocessing workers send errors back this way).
        return (type(self), (self.code, self.message))


class TravInvalidError(TravError, ValueError):
    """TRAV_E_INVALID: an argument is invalid (bad size, cell, parameter)."""
    status = -1


class TravNoMemError(TravError, MemoryError):
    """TRAV_E_NOMEM: the library ran out of memory."""
    status = -2


class TravRangeError(TravError, ValueError):
    """TRAV_E_RANGE: a position lies outside the terrain."""
    status = -3


class TravNonFiniteError(TravError, ValueError):
    """TRAV_E_NONFINITE: a NaN or infinite value."""
    status = -4


class TravBufSizeError(TravError, ValueError):
    """TRAV_E_BUFSIZE: an output buffer is too small."""
    status = -5


class TravIOError(TravError, OSError):
    """TRAV_E_IO: reading or writing a file failed."""
    status = -6

    def __init__(self, code: int, message: str = ""):
        super().__init__(code, message)
        self.errno = None  # OSError would take the trav code for an errno


class TravFormatError(TravError, ValueError):
    """TRAV_E_FORMAT: a file is malformed or truncated."""
    status = -7


class TravVersionError(TravError, ValueError):
    """TRAV_E_VERSION: a file has an unsupported format version."""
    status = -8


class TravChecksumError(TravError, ValueError):
    """TRAV_E_CHECKSUM: a checksum does not match (corrupt file)."""
    status = -9


class TravShapeError(TravError, ValueError):
    """TRAV_E_SHAPE: array or tensor shapes do not match."""
    status = -10


class TravUnsupportedError(TravError, NotImplementedError):
    """TRAV_E_UNSUPPORTED: not supported by this build of the library."""
    status = -11


class TravInternalError(TravError, RuntimeError):
    """TRAV_E_INTERNAL: an internal error (a bug: please report it)."""
    status = -12


class TravNotFoundError(TravError, LookupError):
    """TRAV_E_NOTFOUND: a named item (tensor, key, file) was not found."""
    status = -13


class TravUnreachableError(TravError, RuntimeError):
    """TRAV_E_UNREACHABLE: the goal cannot be reached."""
    status = -14


class TravCancelledError(TravError, RuntimeError):
    """TRAV_E_CANCELLED: the operation was cancelled by its callback."""
    status = -15


class TravRefusedError(TravError, RuntimeError):
    """TRAV_E_REFUSED: the planner refuses: no route keeps above its safety floor."""
    status = -16


_CLASSES = {
    cls.status: cls
    for cls in (
        TravInvalidError, TravNoMemError, TravRangeError, TravNonFiniteError,
        TravBufSizeError, TravIOError, TravFormatError, TravVersionError,
        TravChecksumError, TravShapeError, TravUnsupportedError, TravInternalError,
        TravNotFoundError, TravUnreachableError, TravCancelledError, TravRefusedError,
    )
}


def error_class(code: int) -> type:
    """The exception class for a status code (TravError for unknown codes)."""
    return _CLASSES.get(int(code), TravError)


def make_error(code: int, message: str = "") -> TravError:
    """An exception instance for a non-OK status code."""
    return error_class(code)(code, message)
