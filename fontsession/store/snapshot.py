"""A revision's font, frozen: a :class:`~fontsession.engine.output.export.FontSpec` as bytes.

A snapshot holds what :func:`~fontsession.engine.output.export.write_font`
needs and nothing that depends on the template database or the converter:
names, vertical metrics, and per character its advance and either the
generated contours (dense polygons in font units) or, for a key character,
its outline as the user gave it (pen calls).  Exporting a past revision
writes its snapshot, so the font comes out as it was even after the
templates change.

Encoding: one JSON header (zlib) and the polygon coordinates quantised to
1/16 font unit, delta-coded per contour as int32 in byte planes (zlib) — about 40 KB for
a 62-glyph font.
"""

from __future__ import annotations

import json
import zlib

import numpy as np

from fontsession.engine.output.export import FontSpec, GlyphShape
from fontsession.errors import StoreError

__all__ = ["encode", "decode"]

#: Coordinates are stored in units of 1/QUANTUM font unit.
QUANTUM = 16
_MAGIC = b"FSS1"


def encode(spec: FontSpec) -> bytes:
    glyphs, coords = [], []
    for g in spec.glyphs:
        sizes = []
        if g.outline is None:
            for c in g.contours:
                q = np.rint(np.asarray(c, dtype=np.float64) * QUANTUM).astype(np.int64)
                coords.append(np.diff(q, axis=0, prepend=np.zeros((1, 2), np.int64)).ravel())
                sizes.append(len(q))
        glyphs.append({
            "char": g.char, "advance": float(g.advance), "sizes": sizes,
            "outline": None if g.outline is None else [[op, [list(p) if p is not None else None for p in pts]]
                                                         for op, pts in g.outline],
        })
    head = {
        "family": spec.family, "style": spec.style, "units_per_em": spec.units_per_em,
        "ascender": spec.ascender, "descender": spec.descender, "cap_height": spec.cap_height,
        "x_height": spec.x_height, "version": spec.version, "tolerance": spec.tolerance,
        "glyphs": glyphs,
    }
    head_z = zlib.compress(json.dumps(head, separators=(",", ":")).encode(), 6)
    flat = np.concatenate(coords) if coords else np.zeros(0, np.int64)
    if flat.size and np.abs(flat).max() >= 2 ** 31:
        raise StoreError("a generated glyph is too large to store")
    # byte planes (all low bytes, then the next, ...): the high bytes of small
    # deltas are runs of 0x00 / 0xFF, which zlib packs to almost nothing.
    planes = flat.astype("<i4").view(np.uint8).reshape(-1, 4).T.tobytes()
    body_z = zlib.compress(planes, 6)
    return _MAGIC + len(head_z).to_bytes(4, "little") + head_z + body_z


def decode(data: bytes) -> FontSpec:
    if data[:4] != _MAGIC:
        raise StoreError("the revision's snapshot is not in a known format")
    try:
        n = int.from_bytes(data[4:8], "little")
        head = json.loads(zlib.decompress(data[8:8 + n]))
        planes = np.frombuffer(zlib.decompress(data[8 + n:]), dtype=np.uint8).reshape(4, -1)
        flat = np.ascontiguousarray(planes.T).view("<i4").ravel().astype(np.int64)
    except (zlib.error, ValueError) as exc:
        raise StoreError(f"the revision's snapshot is damaged ({exc})") from None
    shapes, pos = [], 0
    for g in head["glyphs"]:
        contours = []
        for size in g["sizes"]:
            d = flat[pos:pos + 2 * size].reshape(size, 2)
            pos += 2 * size
            contours.append(np.cumsum(d, axis=0) / QUANTUM)
        outline = None
        if g["outline"] is not None:
            outline = tuple((op, tuple(tuple(p) if p is not None else None for p in pts))
                            for op, pts in g["outline"])
        shapes.append(GlyphShape(g["char"], tuple(contours), g["advance"], outline=outline))
    return FontSpec(
        family=head["family"], style=head["style"], units_per_em=head["units_per_em"],
        ascender=head["ascender"], descender=head["descender"], cap_height=head["cap_height"],
        x_height=head["x_height"], glyphs=tuple(shapes), version=head["version"],
        tolerance=head["tolerance"],
    )
