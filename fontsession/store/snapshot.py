"""A revision's font, frozen: a :class:`~fontsession.engine.output.export.FontSpec` as bytes.

A snapshot holds what :func:`~fontsession.engine.output.export.write_font`
needs and nothing that depends on the template database or the converter:
names, vertical metrics, and per character its advance and either the
generated contours (dense polygons in font units) or, for a key character,
its outline as the user gave it (pen calls).  Exporting a past revision
writes its snapshot, so the font comes out as it was even after the
templates change.

Encoding (``FSS3``): one JSON header (zlib) and the polygon coordinates quantised to
1/16 font unit, per contour as second differences (a dense polygon along a curve steps
almost evenly, so nearly all of them fit in seven bits), then the kerning values in
whole font units (as the font is written), all as zigzag varints, zlib — about 60 KB for the 207 glyphs of a whole
font, where the first format (``FSS1``: first differences as int32 byte planes) took
82 KB.  Besides the glyphs the header holds everything else of the spec the font is
written from: the accented letters' components, the kerning pairs' characters, the
weight and width classes, the italic angle, the mark attachment (the anchors' characters
and classes; their positions in whole font units after the kerning values) and the letters
kerned as their bases.  ``FSS2`` and ``FSS1`` snapshots (of
sessions written before 2026-12-19) still read; they held none of that, so their
fonts come out as they always did, without kerning or accented letters.
"""

from __future__ import annotations

import json
import zlib

import numpy as np
from fontTools.misc.roundTools import otRound

from fontsession.engine.output.spec import FontSpec, GlyphShape
from fontsession.errors import StoreError

__all__ = ["encode", "decode"]

#: Coordinates are stored in units of 1/QUANTUM font unit.
QUANTUM = 16
_MAGIC = b"FSS3"
_MAGIC_V2 = b"FSS2"
_MAGIC_V1 = b"FSS1"


def encode(spec: FontSpec) -> bytes:
    glyphs, coords = [], []
    for g in spec.glyphs:
        sizes = []
        if g.outline is None:
            for c in g.contours:
                q = np.rint(np.asarray(c, dtype=np.float64) * QUANTUM).astype(np.int64)
                d = np.diff(q, axis=0, prepend=np.zeros((1, 2), np.int64))
                coords.append(np.diff(d, axis=0, prepend=np.zeros((1, 2), np.int64)).ravel())
                sizes.append(len(q))
        glyphs.append(
            {
                "char": g.char,
                "advance": float(g.advance),
                "sizes": sizes,
                "outline": None
                if g.outline is None
                else [[op, [list(p) if p is not None else None for p in pts]] for op, pts in g.outline],
                "components": None
                if g.components is None
                else [[c, float(dx), float(dy)] for c, dx, dy in g.components],
                "corners": None
                if g.corners is None or g.outline is not None
                else [np.flatnonzero(np.asarray(m, dtype=bool)).tolist() for m in g.corners],
            }
        )
    kern = spec.kerning
    head = {
        "family": spec.family,
        "style": spec.style,
        "units_per_em": spec.units_per_em,
        "ascender": spec.ascender,
        "descender": spec.descender,
        "cap_height": spec.cap_height,
        "x_height": spec.x_height,
        "version": spec.version,
        "tolerance": spec.tolerance,
        "weight_class": spec.weight_class,
        "width_class": spec.width_class,
        "italic_angle": float(spec.italic_angle),
        "kern_left": "".join(a for a, _, _ in kern),
        "kern_right": "".join(b for _, b, _ in kern),
        "glyphs": glyphs,
    }
    anchor_xy = []
    for name in _ANCHORS:  # mark attachment (engine.output.marks): chars and classes here, x y below
        rows = getattr(spec, name)
        if rows:
            if any(not (isinstance(ch, str) and len(ch) == 1) or cls not in _CLASS_CODE for ch, cls, _x, _y in rows):
                raise StoreError("an anchor is not (char, class, x, y)")
            head[name] = {"chars": "".join(r[0] for r in rows), "classes": "".join(_CLASS_CODE[r[1]] for r in rows)}
            anchor_xy += [v for _ch, _cls, x, y in rows for v in (x, y)]
    if spec.kern_as:  # letters kerned as their bases (Ł as L)
        head["kern_as"] = [[c, b, bool(left), bool(right)] for c, b, left, right in spec.kern_as]
    if any(not (isinstance(a, str) and len(a) == 1 and isinstance(b, str) and len(b) == 1) for a, b, _ in kern):
        raise StoreError("a kerning pair is not two characters")
    head_z = zlib.compress(json.dumps(head, separators=(",", ":")).encode(), 6)
    try:  # in whole font units, as the font is written (engine.output.kerning)
        values = [otRound(float(v)) for _, _, v in kern]
    except (TypeError, ValueError, OverflowError):
        raise StoreError("a kerning value is not a number") from None
    coords.append(np.array(values, dtype=np.int64))
    try:  # the anchors in whole font units too, as the font is written
        coords.append(np.array([otRound(float(v)) for v in anchor_xy], dtype=np.int64))
    except (TypeError, ValueError, OverflowError):
        raise StoreError("an anchor's position is not a number") from None
    flat = np.concatenate(coords)
    if flat.size and np.abs(flat).max() >= 2**31:
        raise StoreError("a generated glyph is too large to store")
    body_z = zlib.compress(_varints(flat), 6)
    return _MAGIC + len(head_z).to_bytes(4, "little") + head_z + body_z


#: A varint of a value below 2³² (zigzagged) takes at most this many bytes of 7 bits.
_VARINT_BYTES = 5


def _varints(x: np.ndarray) -> bytes:
    """Signed integers (|x| < 2³¹) as zigzag varints: 7 bits a byte, the high bit set on
    every byte but a value's last."""
    z = ((x << 1) ^ (x >> 63)).astype(np.uint64)
    n = np.ones(len(z), np.int64)
    for k in range(1, _VARINT_BYTES):
        n += z >= np.uint64(1 << (7 * k))
    out = np.zeros(int(n.sum()), np.uint8)
    starts = np.cumsum(n) - n
    for k in range(_VARINT_BYTES):
        m = n > k
        byte = ((z[m] >> np.uint64(7 * k)) & np.uint64(0x7F)).astype(np.uint8)
        out[starts[m] + k] = byte | np.where(n[m] > k + 1, 0x80, 0).astype(np.uint8)
    return out.tobytes()


def _unvarints(data: bytes) -> np.ndarray:
    b = np.frombuffer(data, dtype=np.uint8)
    if b.size and b[-1] & 0x80:
        raise ValueError("the coordinates end inside a number")
    ends = np.flatnonzero(b < 0x80)
    starts = np.concatenate([[0], ends[:-1] + 1]).astype(np.int64)
    n = ends - starts + 1
    if n.size and n.max() > _VARINT_BYTES:
        raise ValueError("a coordinate is longer than any the encoder writes")
    z = np.zeros(len(ends), np.uint64)
    for k in range(_VARINT_BYTES):
        m = n > k
        z[m] |= (b[starts[m] + k] & np.uint8(0x7F)).astype(np.uint64) << np.uint64(7 * k)
    return (z >> np.uint64(1)).astype(np.int64) ^ -(z & np.uint64(1)).astype(np.int64)


def decode(data: bytes) -> FontSpec:
    magic = data[:4]
    if magic not in (_MAGIC, _MAGIC_V2, _MAGIC_V1):
        raise StoreError("the revision's snapshot is not in a known format")
    try:
        n = int.from_bytes(data[4:8], "little")
        head = json.loads(zlib.decompress(data[8 : 8 + n]))
        body = zlib.decompress(data[8 + n :])
        if magic == _MAGIC_V1:
            planes = np.frombuffer(body, dtype=np.uint8).reshape(4, -1)
            flat = np.ascontiguousarray(planes.T).view("<i4").ravel().astype(np.int64)
        else:
            flat = _unvarints(body)
        n_kern = len(head.get("kern_left", ""))
        if len(head.get("kern_right", "")) != n_kern:
            raise ValueError("its kerning pairs do not match")
        n_anchors = sum(len(_anchor_head(head, name)["chars"]) for name in _ANCHORS)
        if len(flat) != 2 * sum(sum(g["sizes"]) for g in head["glyphs"]) + n_kern + 2 * n_anchors:
            raise ValueError("its coordinates do not match its glyphs")
    except (zlib.error, ValueError, KeyError, TypeError) as exc:
        raise StoreError(f"the revision's snapshot is damaged ({exc})") from None
    try:
        shapes, kerning, pos = _glyphs(head, flat, magic != _MAGIC_V1)
        anchors = _anchors(head, flat[pos:])
    except (ValueError, KeyError, TypeError, IndexError) as exc:
        raise StoreError(f"the revision's snapshot is damaged ({exc})") from None
    return FontSpec(
        family=head["family"],
        style=head["style"],
        units_per_em=head["units_per_em"],
        ascender=head["ascender"],
        descender=head["descender"],
        cap_height=head["cap_height"],
        x_height=head["x_height"],
        glyphs=shapes,
        version=head["version"],
        tolerance=head["tolerance"],
        weight_class=head.get("weight_class"),
        width_class=head.get("width_class", 5),
        italic_angle=head.get("italic_angle", 0.0),
        kerning=kerning,
        **anchors,
    )


#: The spec's mark attachment fields, stored in the header when not empty.
_ANCHORS = ("marks", "bases", "mark_bases")


#: An anchor class (engine.output.marks) as one letter of a header's string.
_CLASS_CODE = {"top": "t", "bottom": "b", "cedilla": "c", "ogonek": "o", "topright": "r"}
_CODE_CLASS = {v: k for k, v in _CLASS_CODE.items()}


def _anchor_head(head: dict, name: str) -> dict:
    """The ``{"chars", "classes"}`` of one anchor field of a header (empty when it has none)."""
    got = head.get(name) or {"chars": "", "classes": ""}
    if not isinstance(got, dict) or not isinstance(got.get("chars"), str) or not isinstance(got.get("classes"), str):
        raise ValueError(f"its {name} are not characters and classes")
    return got


def _anchors(head: dict, xy: np.ndarray) -> dict:
    """The mark attachment (``xy``: the numbers after the kerning, x y per anchor) and ``kern_as``
    fields a header holds (none in snapshots older than them)."""
    out, at = {}, 0
    for name in _ANCHORS:
        got = _anchor_head(head, name)
        chars, classes = got["chars"], got["classes"]
        if len(chars) != len(classes):
            raise ValueError(f"its {name} do not match their classes")
        rows = []
        for ch, code in zip(chars, classes, strict=True):
            rows.append((ch, _CODE_CLASS[code], float(xy[at]), float(xy[at + 1])))
            at += 2
        out[name] = tuple(rows)
    out["kern_as"] = tuple((str(c), str(b), bool(left), bool(right)) for c, b, left, right in head.get("kern_as") or [])
    return out


def _glyphs(head: dict, flat: np.ndarray, second: bool):
    """The glyphs and kerning pairs of a decoded header and its numbers."""
    shapes, pos = [], 0
    for g in head["glyphs"]:
        contours = []
        for size in g["sizes"]:
            d = flat[pos : pos + 2 * size].reshape(size, 2)
            pos += 2 * size
            if second:
                d = np.cumsum(d, axis=0)
            contours.append(np.cumsum(d, axis=0) / QUANTUM)
        outline = None
        if g["outline"] is not None:
            outline = tuple((op, tuple(tuple(p) if p is not None else None for p in pts)) for op, pts in g["outline"])
        components = g.get("components")
        if components is not None:
            components = tuple((c, dx, dy) for c, dx, dy in components)
        corners = g.get("corners")
        if corners is not None:
            masks = []
            for contour, marked in zip(contours, corners, strict=True):
                m = np.zeros(len(contour), dtype=bool)
                m[marked] = True
                masks.append(m)
            corners = tuple(masks)
        shapes.append(
            GlyphShape(
                g["char"], tuple(contours), g["advance"], corners=corners, outline=outline, components=components
            )
        )
    n_kern = len(head.get("kern_left", ""))
    kerning = tuple(
        zip(head.get("kern_left", ""), head.get("kern_right", ""), flat[pos : pos + n_kern].tolist(), strict=True)
    )
    return tuple(shapes), kerning, pos + n_kern
