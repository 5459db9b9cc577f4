"""Outline import and hygiene (DESIGN.md §4.2, §4.5, §7).

A font file (TTF, OTF, WOFF, WOFF2, UFO) becomes a :class:`FontSource`; each of
its characters becomes an :class:`Outline`: components decomposed, overlaps
removed with skia-pathops (as fontmake does), directions fixed (outer contours
counter-clockwise, y up) and everything scaled into cap-height units (baseline
y = 0, cap height 1; x is scaled by the same factor and not shifted).

For the triangulation the outline is then turned into polygons:

* :func:`polygons` flattens curves adaptively (recursive de Casteljau
  subdivision until the control polygon lies within ``tolerance`` of the chord,
  all curves of a glyph subdivided together with numpy) and normalises
  orientation by nesting depth;
* :func:`resample` makes the boundary uniformly dense, keeping sharp corners;
* :func:`clean` builds a planar straight-line graph that ``triangle`` accepts
  without crashing (no closing duplicates, no coincident vertices, no
  zero-length segments, no NaN — see the §7 pitfalls).

The module does pure computation and imports neither the store nor the TUI.
"""

from __future__ import annotations

import hashlib
import io
import math
import struct
import zlib
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from fontTools.pens.areaPen import AreaPen
from fontTools.pens.basePen import BasePen
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.recordingPen import DecomposingRecordingPen, RecordingPen

from fontsession.engine.glyphs import limits
from fontsession.errors import FontFileError, GlyphError

__all__ = [
    "Outline",
    "FontSource",
    "open_font",
    "polygons",
    "resample",
    "clean",
    "signed_area",
    "flatten_commands",
]

#: Contours of a polygonised outline whose absolute area is below this (cap
#: units²) are dropped by :func:`polygons`.
MIN_CONTOUR_AREA = 1e-6

#: Turn angle (degrees) above which :func:`resample` keeps a vertex as a corner.
CORNER_ANGLE = 30.0

_FONT_SUFFIXES = (".ttf", ".otf", ".woff", ".woff2", ".ttc", ".otc", ".ufo")


# --------------------------------------------------------------------------
# Outline
# --------------------------------------------------------------------------


def _freeze(commands: Iterable) -> tuple:
    """RecordingPen value list → hashable tuple of (op, ((x, y), ...))."""
    out = []
    for op, pts in commands:
        out.append(
            (
                op,
                tuple(None if p is None else (float(p[0]), float(p[1])) for p in pts),
            )
        )
    return tuple(out)


@dataclass(frozen=True)
class Outline:
    """A glyph outline in cap-height units: baseline y=0, cap height 1, y up.

    ``commands`` is the RecordingPen value list (``(op, points)`` tuples,
    including ``moveTo``/``closePath``) of a closed outline, after
    decomposition and overlap removal. Curves are kept as the source had them
    (``qCurveTo`` from TrueType, ``curveTo`` from CFF).
    """

    commands: tuple  # RecordingPen-style ((op, pts), ...)
    advance: float  # advance width, cap units

    def __post_init__(self) -> None:
        if not isinstance(self.commands, tuple) or any(not isinstance(pts, tuple) for _, pts in self.commands):
            object.__setattr__(self, "commands", _freeze(self.commands))

    def draw(self, pen) -> None:
        """Replay into any fontTools segment pen."""
        for op, pts in self.commands:
            getattr(pen, op)(*pts)

    def bounds(self) -> tuple[float, float, float, float] | None:
        """Exact (curve extrema) bounding box ``(xmin, ymin, xmax, ymax)``."""
        pen = BoundsPen(None)
        self.draw(pen)
        return pen.bounds

    def area(self) -> float:
        """Filled area under the nonzero rule, cap units², exact for curves.

        Overlaps are removed first (pathops), so the signed areas of the
        resulting contours add up to the filled area whatever the input's
        directions.
        """
        exact = abs(_signed_area_commands(self.commands))
        try:
            robust = abs(_signed_area_commands(_remove_overlaps(self.commands)))
        except Exception:  # pathops could not cope: best effort
            return exact
        # pathops computes in float32; when the outline already is overlap
        # free with consistent directions, the exact sum agrees with the
        # union to float32 precision, and is the better answer.
        if abs(exact - robust) <= 1e-6 * max(robust, 1e-12):
            return exact
        return robust

    @property
    def contour_count(self) -> int:
        return sum(1 for op, _ in self.commands if op in ("closePath", "endPath"))


def _signed_area_commands(commands) -> float:
    """Exact (Green's theorem) signed area; positive for CCW, y up."""
    pen = AreaPen()
    for op, pts in commands:
        getattr(pen, op)(*pts)
    return float(pen.value)


def _remove_overlaps(commands, even_odd: bool = False) -> list:
    """Union of all contours under the nonzero (or even-odd) rule; outer contours CCW (y up)."""
    import pathops

    fill = pathops.FillType.EVEN_ODD if even_odd else pathops.FillType.WINDING
    path = pathops.Path(fillType=fill)
    pen = path.getPen()
    for op, pts in commands:
        getattr(pen, op)(*pts)
    path.simplify(fix_winding=True, keep_starting_points=True, clockwise=False)
    rec = RecordingPen()
    path.draw(rec)
    return rec.value


def map_points(commands, f) -> tuple:
    """Pen calls with every point ``p`` replaced by ``f(p)``.

    The one place that touches raw point tuples: the implied point of an
    all-off-curve TrueType contour (``qCurveTo(..., None)``) stays ``None``.
    """
    return tuple((op, tuple(None if p is None else f(p) for p in pts)) for op, pts in commands)


def _scaled(commands, s: float) -> tuple:
    return map_points(commands, lambda p: (p[0] * s, p[1] * s))


def _has_contours(commands) -> bool:
    return any(op in ("lineTo", "curveTo", "qCurveTo") for op, _ in commands)


# --------------------------------------------------------------------------
# Font backends
# --------------------------------------------------------------------------


class _SfntBackend:
    """TTF/OTF/WOFF/WOFF2 via fontTools (flavor detected from the bytes)."""

    def __init__(self, data: bytes, path: Path):
        from fontTools.ttLib import TTFont

        kwargs: dict[str, Any] = {}
        if data[:4] == b"ttcf":
            kwargs["fontNumber"] = 0
        self.font = TTFont(io.BytesIO(data), lazy=None, **kwargs)
        self.cmap = self.font.getBestCmap()
        if not self.cmap:
            raise FontFileError("the font has no Unicode character map", where=str(path))
        self.glyph_set = self.font.getGlyphSet()
        self._hmtx = self.font["hmtx"].metrics
        head = self.font["head"]
        self.units_per_em = int(head.unitsPerEm)
        if self.units_per_em <= 0:
            raise FontFileError("unitsPerEm is not positive", where=str(path))
        os2 = self.font.get("OS/2", None)
        hhea = self.font.get("hhea", None)
        self.os2_cap = getattr(os2, "sCapHeight", 0) if os2 is not None else 0
        self.os2_x = getattr(os2, "sxHeight", 0) if os2 is not None else 0
        if hhea is not None and (hhea.ascent or hhea.descent):
            self.ascender, self.descender = float(hhea.ascent), float(hhea.descent)
        elif os2 is not None:
            self.ascender = float(os2.sTypoAscender)
            self.descender = float(os2.sTypoDescender)
        else:
            self.ascender, self.descender = 0.8 * self.units_per_em, -0.2 * self.units_per_em
        self.family = self._family() or path.stem
        post = self.font.get("post", None)
        self.italic = bool((post is not None and post.italicAngle) or (os2 is not None and os2.fsSelection & 1))

    def _family(self) -> str | None:
        if "name" not in self.font:
            return None
        name = self.font["name"]
        for name_id in (16, 1):
            rec = name.getDebugName(name_id)
            if rec:
                return str(rec)
        return None

    def hmtx(self, glyph_name: str) -> tuple[float, float]:
        adv, lsb = self._hmtx[glyph_name]
        return float(adv), float(lsb)


class _UfoBackend:
    """A .ufo directory via ufoLib2."""

    def __init__(self, path: Path):
        import ufoLib2

        self.font = ufoLib2.Font.open(path, lazy=True)
        self.glyph_set = self.font
        self.cmap: dict[int, str] = {}
        for glyph in self.font:
            for u in glyph.unicodes:
                self.cmap.setdefault(u, glyph.name)
        if not self.cmap:
            raise FontFileError("the UFO has no glyph with a Unicode value", where=str(path))
        info = self.font.info
        self.units_per_em = int(info.unitsPerEm or 1000)
        self.os2_cap = info.capHeight or 0
        self.os2_x = info.xHeight or 0
        self.ascender = float(info.openTypeHheaAscender or info.ascender or 0.8 * self.units_per_em)
        self.descender = float(info.openTypeHheaDescender or info.descender or -0.2 * self.units_per_em)
        self.family = info.familyName or path.stem
        self.italic = bool(info.italicAngle) or (info.styleName or "").lower().find("italic") >= 0

    def hmtx(self, glyph_name: str) -> tuple[float, float]:
        glyph = self.font[glyph_name]
        pen = BoundsPen(self.glyph_set)
        glyph.draw(pen)
        lsb = pen.bounds[0] if pen.bounds else 0.0
        return float(glyph.width), float(lsb)


def _glyph_ymax(backend, char: str) -> float | None:
    name = backend.cmap.get(ord(char))
    if name is None:
        return None
    try:
        pen = BoundsPen(backend.glyph_set)
        backend.glyph_set[name].draw(pen)
    except Exception:
        return None
    if pen.bounds is None or pen.bounds[3] <= 0:
        return None
    return float(pen.bounds[3])


def file_sha256(path: str | Path) -> str:
    """The content hash the template cache is keyed by, without parsing the font."""
    return _sha256_path(Path(path))[0]


def _sha256_path(path: Path) -> tuple[str, bytes | None]:
    """(hex digest, file bytes); a directory (UFO) hashes names + contents."""
    h = hashlib.sha256()
    if path.is_dir():
        for f in sorted(p for p in path.rglob("*") if p.is_file()):
            h.update(f.relative_to(path).as_posix().encode() + b"\0")
            h.update(f.read_bytes())
            h.update(b"\0")
        return h.hexdigest(), None
    data = path.read_bytes()
    h.update(data)
    return h.hexdigest(), data


def _describe(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    text = text[0] if text else ""
    kind = type(exc).__name__
    if isinstance(exc, (struct.error, EOFError, IndexError, zlib.error)):
        return (
            f"the file is truncated or damaged ({kind}: {text})"
            if text
            else (f"the file is truncated or damaged ({kind})")
        )
    return f"{kind}: {text}" if text else kind


def _load_backend(path: Path, data: bytes | None):
    try:
        if data is None:
            if path.suffix.lower() != ".ufo" and not (path / "metainfo.plist").exists():
                raise FontFileError("is a directory, not a font file or UFO", where=str(path))
            backend = _UfoBackend(path)
        else:
            if not data:
                raise FontFileError("the file is empty, not a font", where=str(path))
            backend = _SfntBackend(data, path)
    except FontFileError:
        raise
    except Exception as exc:  # TTLibError, struct.error, brotli.error, KeyError, ...
        raise FontFileError(f"cannot read font: {_describe(exc)}", where=str(path)) from None
    return backend


# --------------------------------------------------------------------------
# FontSource
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class FontSource:
    """One font file opened for reading outlines in cap-height units.

    The parsed font (TTFont / ufoLib2.Font), its glyph set and the outlines
    already built are cached inside the object (``_cache``, excluded from
    equality, hashing and pickling; reopened lazily from ``path`` — and checked
    against ``sha256`` — when needed).
    """

    path: Path
    sha256: str  # hash of the file bytes (the template cache is keyed by it)
    units_per_em: int
    cap_height: float  # font units
    x_height: float  # font units
    ascender: float
    descender: float
    family: str
    italic: bool = False  # post.italicAngle or the OS/2 italic bit (UFO: italicAngle, style name)
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    # -- pickling: drop the parsed font ------------------------------------
    def __getstate__(self):
        state = dict(self.__dict__)
        state["_cache"] = {}
        return state

    def __setstate__(self, state):
        for k, v in state.items():
            object.__setattr__(self, k, v)

    # -- lazy backend --------------------------------------------------------
    def _backend(self):
        backend = self._cache.get("backend")
        if backend is None:
            path = Path(self.path)
            try:
                digest, data = _sha256_path(path)
            except OSError as exc:
                raise FontFileError(f"cannot read font: {exc.strerror or exc}", where=str(path)) from None
            if digest != self.sha256:
                raise FontFileError("the file changed since it was opened", where=str(path))
            backend = _load_backend(path, data)
            self._cache["backend"] = backend
        return backend

    def _glyph_name(self, char: str) -> str:
        if not isinstance(char, str) or len(char) != 1:
            raise GlyphError(f"expected one character, got {char!r}", where=self._where())
        name = self._backend().cmap.get(ord(char))
        if name is None:
            raise GlyphError(f"the font has no character {char!r} (U+{ord(char):04X})", where=self._where())
        return name

    def _where(self) -> str:
        return f"{Path(self.path).name} ({self.family})"

    # -- public API ----------------------------------------------------------
    @property
    def scale(self) -> float:
        """Font units → cap units."""
        return 1.0 / self.cap_height

    def has(self, char: str) -> bool:
        return isinstance(char, str) and len(char) == 1 and ord(char) in self._backend().cmap

    def chars(self) -> str:
        """All characters the font maps, in code point order."""
        return "".join(chr(u) for u in sorted(self._backend().cmap))

    @property
    def monospaced(self) -> bool:
        """Every letter A–Z a–z the font has sets on one advance (a monospaced face)."""
        if "monospaced" not in self._cache:
            import string

            backend = self._backend()
            advances = {
                round(backend.hmtx(backend.cmap[ord(c)])[0]) for c in string.ascii_letters if ord(c) in backend.cmap
            }
            self._cache["monospaced"] = len(advances) == 1 and next(iter(advances)) > 0
        return self._cache["monospaced"]

    def glyph_metrics(self, char: str) -> tuple[float, float]:
        """(advance width, left side bearing) in cap units."""
        name = self._glyph_name(char)
        try:
            adv, lsb = self._backend().hmtx(name)
        except Exception as exc:
            raise GlyphError(f"cannot read the metrics of {char!r}: {_describe(exc)}", where=self._where()) from None
        return adv * self.scale, lsb * self.scale

    def outline(self, char: str) -> Outline:
        """The decomposed, overlap-free outline of ``char`` in cap units."""
        outlines = self._cache.setdefault("outlines", {})
        cached = outlines.get(char)
        if cached is not None:
            return cached
        name = self._glyph_name(char)
        backend = self._backend()
        try:
            rec = DecomposingRecordingPen(backend.glyph_set, skipMissingComponents=True, reverseFlipped=True)
            backend.glyph_set[name].draw(rec)
            adv, _ = backend.hmtx(name)
        except Exception as exc:
            raise GlyphError(f"cannot read the outline of {char!r}: {_describe(exc)}", where=self._where()) from None
        if not _has_contours(rec.value):
            raise GlyphError(f"the glyph of {char!r} is empty (no contours)", where=self._where())
        where = f"{Path(self.path).name}:{char}"
        limits.check(rec.value, where)  # bounded work: nothing huge reaches pathops
        try:
            commands = _remove_overlaps(rec.value)
        except Exception as exc:
            raise GlyphError(f"cannot remove the overlaps of {char!r}: {_describe(exc)}", where=self._where()) from None
        if not _has_contours(commands):
            raise GlyphError(f"the glyph of {char!r} has no area (degenerate contours)", where=self._where())
        limits.check(commands, where, with_crossings=False, after="after overlap removal")
        result = Outline(commands=_scaled(commands, self.scale), advance=adv * self.scale)
        limits.check_length(result.commands, where)
        outlines[char] = result
        return result


def open_font(path) -> FontSource:
    """Open a .ttf/.otf/.woff/.woff2 (fontTools sniffs the flavor) or .ufo.

    Any failure — missing file, not a font, truncated or garbage bytes —
    raises :class:`FontFileError` with one readable line naming the file.
    """
    path = Path(path)
    if not path.exists():
        raise FontFileError("no such file", where=str(path))
    try:
        digest, data = _sha256_path(path)
    except OSError as exc:
        raise FontFileError(f"cannot read font: {exc.strerror or exc}", where=str(path)) from None
    backend = _load_backend(path, data)
    upem = backend.units_per_em
    try:
        cap = _glyph_ymax(backend, "H") or float(backend.os2_cap or 0) or 0.7 * upem
        xh = _glyph_ymax(backend, "x") or float(backend.os2_x or 0) or 0.5 * upem
        # touch what outline()/glyph_metrics() will need, so that a damaged
        # file fails here, with a FontFileError, rather than later.
        any_name = next(iter(backend.cmap.values()))
        backend.hmtx(any_name)
    except FontFileError:
        raise
    except Exception as exc:
        raise FontFileError(f"cannot read font: {_describe(exc)}", where=str(path)) from None
    src = FontSource(
        path=path,
        sha256=digest,
        units_per_em=upem,
        cap_height=float(cap),
        x_height=float(xh),
        ascender=float(backend.ascender),
        descender=float(backend.descender),
        family=str(backend.family),
        italic=bool(getattr(backend, "italic", False)),
    )
    src._cache["backend"] = backend
    return src


# --------------------------------------------------------------------------
# Flattening
# --------------------------------------------------------------------------


class _SegmentCollector(BasePen):
    """Collects contours as (start point, [segments]); quadratics become cubics.

    BasePen takes care of super-béziers, multi-off-curve quadratics and
    TrueType contours without on-curve points.
    """

    def __init__(self):
        super().__init__(None)
        self.contours: list[tuple[tuple[float, float], list]] = []
        self._segs: list | None = None
        self._start = None

    def _moveTo(self, pt):
        self._flush()
        self._start = pt
        self._segs = []

    def _lineTo(self, pt):
        self._segs.append((pt,))

    def _curveToOne(self, p1, p2, p3):
        self._segs.append((p1, p2, p3))

    def _qCurveToOne(self, p1, p2):
        p0 = self._getCurrentPoint()
        c1 = (p0[0] + 2.0 / 3.0 * (p1[0] - p0[0]), p0[1] + 2.0 / 3.0 * (p1[1] - p0[1]))
        c2 = (p2[0] + 2.0 / 3.0 * (p1[0] - p2[0]), p2[1] + 2.0 / 3.0 * (p1[1] - p2[1]))
        self._segs.append((c1, c2, p2))

    def _closePath(self):
        self._flush()

    def _endPath(self):
        self._flush()

    def _flush(self):
        if self._segs is not None:
            self.contours.append((self._start, self._segs))
        self._segs = None


def _point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of points p (K,2) to segments a–b (K,2)."""
    ab = b - a
    ap = p - a
    den = np.einsum("ij,ij->i", ab, ab)
    t = np.where(den > 0, np.einsum("ij,ij->i", ap, ab) / np.where(den > 0, den, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    d = ap - t[:, None] * ab
    return np.sqrt(np.einsum("ij,ij->i", d, d))


def _flatten_cubics(ctrl: np.ndarray, tolerance: float, max_depth: int = 20):
    """Adaptive subdivision of cubics ``ctrl`` (K,4,2), all at once.

    A piece is accepted when both inner control points lie within
    ``tolerance`` of the chord *segment*; since the curve lies in the convex
    hull of its control points, the curve then deviates from the chord by at
    most ``tolerance`` (Hausdorff). Returns (curve index, t end, end point) of
    every accepted piece.
    """
    idx = np.arange(len(ctrl))
    t0 = np.zeros(len(ctrl))
    t1 = np.ones(len(ctrl))
    out_i, out_t, out_p = [], [], []
    for depth in range(max_depth + 1):
        if len(ctrl) == 0:
            break
        p0, p1, p2, p3 = ctrl[:, 0], ctrl[:, 1], ctrl[:, 2], ctrl[:, 3]
        d = np.maximum(_point_segment_distance(p1, p0, p3), _point_segment_distance(p2, p0, p3))
        flat = d <= tolerance if depth < max_depth else np.ones(len(ctrl), bool)
        if flat.any():
            out_i.append(idx[flat])
            out_t.append(t1[flat])
            out_p.append(p3[flat])
        keep = ~flat
        if not keep.any():
            break
        c = ctrl[keep]
        a, b, cc, dd = c[:, 0], c[:, 1], c[:, 2], c[:, 3]
        ab = 0.5 * (a + b)
        bc = 0.5 * (b + cc)
        cd = 0.5 * (cc + dd)
        abc = 0.5 * (ab + bc)
        bcd = 0.5 * (bc + cd)
        mid = 0.5 * (abc + bcd)
        left = np.stack([a, ab, abc, mid], axis=1)
        right = np.stack([mid, bcd, cd, dd], axis=1)
        tm = 0.5 * (t0[keep] + t1[keep])
        ctrl = np.concatenate([left, right])
        idx = np.concatenate([idx[keep], idx[keep]])
        t0, t1 = np.concatenate([t0[keep], tm]), np.concatenate([tm, t1[keep]])
    if not out_i:
        return np.zeros(0, int), np.zeros(0), np.zeros((0, 2))
    return np.concatenate(out_i), np.concatenate(out_t), np.concatenate(out_p)


def flatten_commands(commands, tolerance: float = 0.002) -> list[np.ndarray]:
    """Flatten RecordingPen commands into raw polygons (no orientation fixing).

    Each polygon is (N,2) float64 without a repeated closing point and
    without consecutive duplicates; polygons with fewer than 3 points are
    dropped.
    """
    if not (tolerance > 0 and math.isfinite(tolerance)):
        raise ValueError("tolerance must be a positive number")
    col = _SegmentCollector()
    for op, pts in commands:
        getattr(col, op)(*pts)
    col._flush()

    # One global list of segments: lines emit their end point, cubics their
    # flattened pieces; sort by (segment, t) to restore order.
    seg_contour: list[int] = []
    line_seg, line_pt = [], []
    cubic_seg, cubic_ctrl = [], []
    g = 0
    for ci, (start, segs) in enumerate(col.contours):
        cur = start
        for seg in segs:
            if len(seg) == 1:
                line_seg.append(g)
                line_pt.append(seg[0])
            else:
                cubic_seg.append(g)
                cubic_ctrl.append((cur, seg[0], seg[1], seg[2]))
            cur = seg[-1]
            seg_contour.append(ci)
            g += 1
    keys_g = [np.asarray(line_seg, dtype=np.int64)]
    keys_t = [np.ones(len(line_seg))]
    pts = [np.asarray(line_pt, dtype=np.float64).reshape(-1, 2)]
    if cubic_ctrl:
        ci_, ct, cp = _flatten_cubics(np.asarray(cubic_ctrl, dtype=np.float64), tolerance)
        keys_g.append(np.asarray(cubic_seg, dtype=np.int64)[ci_])
        keys_t.append(ct)
        pts.append(cp)
    kg = np.concatenate(keys_g)
    kt = np.concatenate(keys_t)
    kp = np.concatenate(pts)
    order = np.lexsort((kt, kg))
    kg, kp = kg[order], kp[order]
    contour_of_point = np.asarray(seg_contour, dtype=np.int64)[kg] if len(kg) else kg

    out: list[np.ndarray] = []
    bounds = np.searchsorted(contour_of_point, np.arange(len(col.contours) + 1))
    for ci, (start, _) in enumerate(col.contours):
        body = kp[bounds[ci] : bounds[ci + 1]]
        poly = np.vstack([np.asarray(start, dtype=np.float64).reshape(1, 2), body])
        poly = _dedupe_closed(poly)
        if len(poly) >= 3:
            out.append(poly)
    return out


def _dedupe_closed(poly: np.ndarray, eps: float = 1e-12) -> np.ndarray:
    """Drop consecutive duplicates, including the closing one."""
    if len(poly) < 2:
        return poly
    nxt = np.roll(poly, -1, axis=0)
    keep = np.abs(poly - nxt).max(axis=1) > eps
    if not keep.any():
        return poly[:1]
    return poly[keep]


def signed_area(poly: np.ndarray) -> float:
    """Shoelace area: positive for counter-clockwise (y up)."""
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def points_inside(pts: np.ndarray, polys: list[np.ndarray]) -> np.ndarray:
    """Which points (M,2) are inside a glyph's contours, by the even-odd rule over all of them."""
    odd = np.zeros(len(pts), dtype=bool)
    for p in polys:
        odd ^= _points_in_polygon(pts, p)
    return odd


def _points_in_polygon(pts: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Even-odd crossing test of points (M,2) against a simple polygon (N,2)."""
    x, y = pts[:, 0:1], pts[:, 1:2]
    ax, ay = poly[:, 0], poly[:, 1]
    bx, by = np.roll(ax, -1), np.roll(ay, -1)
    cond = (ay > y) != (by > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xint = ax + (y - ay) * (bx - ax) / (by - ay)
    crossings = cond & (x < xint)
    return (crossings.sum(axis=1) % 2) == 1


def _nesting_depths(polys: list[np.ndarray], areas: list[float]) -> list[int]:
    n = len(polys)
    depth = [0] * n
    if n < 2:
        return depth
    boxes = np.array([[p[:, 0].min(), p[:, 1].min(), p[:, 0].max(), p[:, 1].max()] for p in polys])
    absa = np.abs(np.asarray(areas))
    samples = []
    for p in polys:  # a few vertices of each contour vote on containment
        k = min(len(p), 9)
        samples.append(p[np.linspace(0, len(p) - 1, k).astype(int)])
    for i in range(n):
        bi = boxes[i]
        for j in range(n):
            if i == j or absa[j] <= absa[i]:
                continue
            bj = boxes[j]
            if bi[0] < bj[0] or bi[1] < bj[1] or bi[2] > bj[2] or bi[3] > bj[3]:
                continue
            inside = _points_in_polygon(samples[i], polys[j])
            if 2 * inside.sum() > len(inside):
                depth[i] += 1
    return depth


def polygons(outline: Outline, tolerance: float = 0.002) -> list[np.ndarray]:
    """Adaptively flattened, orientation-normalised contours of ``outline``.

    Each polygon is a closed (N,2) float64 array without a repeated closing
    point, within ``tolerance`` (cap units) of the true curves. Outer contours
    are counter-clockwise (positive :func:`signed_area`), holes clockwise, by
    nesting depth. Contours with absolute area below 1e-6 are dropped.
    """
    commands = outline.commands if isinstance(outline, Outline) else outline
    raw = flatten_commands(commands, tolerance)
    polys, areas = [], []
    for p in raw:
        a = signed_area(p)
        if abs(a) >= MIN_CONTOUR_AREA:
            polys.append(p)
            areas.append(a)
    depths = _nesting_depths(polys, areas)
    out = []
    for p, a, d in zip(polys, areas, depths):
        want_ccw = d % 2 == 0
        if (a > 0) != want_ccw:
            p = p[::-1].copy()
        out.append(p)
    return out


# --------------------------------------------------------------------------
# Resampling
# --------------------------------------------------------------------------


def _corner_indices(poly: np.ndarray, angle_deg: float) -> np.ndarray:
    prev = poly - np.roll(poly, 1, axis=0)
    nxt = np.roll(poly, -1, axis=0) - poly
    cross = prev[:, 0] * nxt[:, 1] - prev[:, 1] * nxt[:, 0]
    dot = np.einsum("ij,ij->i", prev, nxt)
    turn = np.degrees(np.abs(np.arctan2(cross, dot)))
    return np.nonzero(turn > angle_deg)[0]


def resample(polygon: np.ndarray, spacing: float, corner_angle: float = CORNER_ANGLE) -> np.ndarray:
    """Uniform arc-length resampling of a closed polygon, keeping corners.

    Vertices where the boundary turns by more than ``corner_angle`` degrees
    are kept exactly; each stretch between consecutive corners is divided into
    equal pieces as close to ``spacing`` as possible (a stretch shorter than
    the spacing becomes one segment). The result has at least 8 points, no
    repeated closing point and keeps the input's orientation.
    """
    poly = _dedupe_closed(np.asarray(polygon, dtype=np.float64))
    if poly.ndim != 2 or poly.shape[1] != 2 or len(poly) < 3:
        raise ValueError("resample needs a polygon with at least 3 distinct points")
    if not np.isfinite(poly).all():
        raise ValueError("resample: non-finite coordinates")
    if not (spacing > 0 and math.isfinite(spacing)):
        raise ValueError("spacing must be a positive number")
    corners = _corner_indices(poly, corner_angle)
    start = int(corners[0]) if len(corners) else 0
    poly = np.roll(poly, -start, axis=0)
    corners = np.sort((corners - start) % len(poly)) if len(corners) else np.array([0])
    closed = np.vstack([poly, poly[:1]])
    seglen = np.sqrt((np.diff(closed, axis=0) ** 2).sum(axis=1))
    cum = np.concatenate([[0.0], np.cumsum(seglen)])
    perimeter = cum[-1]
    bounds = np.append(corners, len(poly))  # stretch k: vertex bounds[k] .. bounds[k+1]
    lengths = cum[bounds[1:]] - cum[bounds[:-1]]

    s = float(spacing)
    counts = np.maximum(1, np.rint(lengths / s).astype(int))
    while counts.sum() < 8:
        s = min(s, perimeter / 8.0) * 0.9
        counts = np.maximum(1, np.rint(lengths / s).astype(int))

    out = []
    for k in range(len(lengths)):
        a, b = cum[bounds[k]], cum[bounds[k + 1]]
        n = counts[k]
        targets = a + (b - a) * np.arange(n) / n
        seg_cum = cum[bounds[k] : bounds[k + 1] + 1]
        seg_pts = closed[bounds[k] : bounds[k + 1] + 1]
        x = np.interp(targets, seg_cum, seg_pts[:, 0])
        y = np.interp(targets, seg_cum, seg_pts[:, 1])
        pts = np.column_stack([x, y])
        pts[0] = closed[bounds[k]]  # the corner itself, exactly
        out.append(pts)
    return np.vstack(out)


# --------------------------------------------------------------------------
# PSLG for triangle
# --------------------------------------------------------------------------


def clean(polys: list[np.ndarray], eps: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
    """Turn closed polygons into a PSLG that ``triangle`` accepts.

    Returns ``(vertices (n,2) float64, segments (m,2) int32)``: closing
    duplicates dropped, points within ``eps`` (after rounding to a grid of
    ``eps``) merged across all contours, zero-length and duplicate segments
    removed, contours with fewer than 3 distinct points dropped, unreferenced
    vertices removed. Raises :class:`GlyphError` on non-finite coordinates or
    when nothing is left.
    """
    if not (eps > 0):
        raise ValueError("eps must be positive")
    arrays = []
    for p in polys:
        a = np.asarray(p, dtype=np.float64)
        if a.size == 0:
            continue
        if a.ndim != 2 or a.shape[1] != 2:
            raise GlyphError(f"a contour has shape {a.shape}, expected (N, 2)")
        if not np.isfinite(a).all():
            raise GlyphError("the outline has non-finite (NaN or infinite) coordinates")
        arrays.append(a)
    if not arrays:
        raise GlyphError("the outline has no contours")
    allpts = np.vstack(arrays)
    keys = np.round(allpts / eps).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)

    segs = []
    offset = 0
    for a in arrays:
        ids = inverse[offset : offset + len(a)]
        offset += len(a)
        # drop consecutive repeats, including the closing duplicate
        keep = ids != np.roll(ids, -1)
        ids = ids[keep]
        if len(np.unique(ids)) < 3:
            continue
        segs.append(np.column_stack([ids, np.roll(ids, -1)]))
    if not segs:
        raise GlyphError("the outline has no contour with 3 distinct points")
    seg = np.vstack(segs)
    seg = seg[seg[:, 0] != seg[:, 1]]
    # duplicate segments (either direction) once only
    _, uniq = np.unique(np.sort(seg, axis=1), axis=0, return_index=True)
    seg = seg[np.sort(uniq)]
    used, remap = np.unique(seg, return_inverse=True)
    vertices = allpts[first[used]]
    segments = remap.reshape(seg.shape).astype(np.int32)
    if len(vertices) < 3 or len(segments) < 3:
        raise GlyphError("the outline is degenerate (fewer than 3 vertices)")
    return vertices, segments
