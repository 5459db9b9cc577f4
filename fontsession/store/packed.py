"""Numpy arrays and a small JSON header in one ``bytes`` blob that reads back without copying.

The layout: 4 bytes (little-endian) of header length, the header (JSON: the caller's
``meta`` and, per array, its name, dtype, shape and byte offset), zero padding to a
multiple of 8, then the arrays' raw bytes, each starting at a multiple of 8.  Reading
is one ``json.loads`` and one :func:`numpy.frombuffer` per array — a view of the blob,
so it is exact (the bytes are the array's own) and read-only.

``numpy.savez`` would do the same job, but through ``zipfile`` and a literal-eval'd
header per array: about fifty times slower to read for the template set's thousand
small arrays.
"""

from __future__ import annotations

import json

import numpy as np

__all__ = ["pack", "unpack"]

#: The dtypes a blob may hold (little-endian, so the file reads the same on any machine).
DTYPES = ("<f8", "<i8", "|b1")


def pack(meta: dict, arrays: dict[str, np.ndarray]) -> bytes:
    """``meta`` (JSON-able) and ``arrays`` (of :data:`DTYPES`) as one blob."""
    entries, chunks, at = [], [], 0
    for name, arr in arrays.items():
        a = np.asarray(arr)
        dtype = a.dtype.newbyteorder("<") if a.dtype.byteorder == ">" else a.dtype
        if dtype.str not in DTYPES:
            raise TypeError(f"packed array {name!r}: dtype {a.dtype} is not one of {DTYPES}")
        data = np.ascontiguousarray(a, dtype=dtype).tobytes()
        entries.append([name, dtype.str, list(a.shape), at])
        chunks.append(data + b"\0" * (-len(data) % 8))
        at += len(data) + (-len(data) % 8)
    head = json.dumps({"meta": meta, "arrays": entries}, separators=(",", ":"), allow_nan=False).encode()
    pad = -(4 + len(head)) % 8
    return b"".join([len(head).to_bytes(4, "little"), head, b" " * pad, *chunks])


def unpack(data: bytes) -> tuple[dict, dict[str, np.ndarray]]:
    """``(meta, arrays)`` of a blob made by :func:`pack`; ValueError if it is not one."""
    data = bytes(data)
    if len(data) < 4:
        raise ValueError("packed blob: too short")
    n = int.from_bytes(data[:4], "little")
    if 4 + n > len(data):
        raise ValueError("packed blob: header longer than the blob")
    try:
        head = json.loads(data[4 : 4 + n])
        meta, entries = head["meta"], head["arrays"]
    except (ValueError, KeyError, TypeError):
        raise ValueError("packed blob: unreadable header") from None
    base = 4 + n + (-(4 + n) % 8)
    arrays = {}
    for entry in entries:
        try:
            name, dtype, shape, at = entry
            dt = np.dtype(dtype)
            count = int(np.prod(shape, dtype=np.int64))
        except (ValueError, TypeError):
            raise ValueError("packed blob: unreadable array entry") from None
        if dt.str not in DTYPES or at < 0 or base + at + count * dt.itemsize > len(data):
            raise ValueError(f"packed blob: array {name!r} does not fit the blob")
        arrays[name] = np.frombuffer(data, dtype=dt, count=count, offset=base + at).reshape(shape)
    return meta, arrays
