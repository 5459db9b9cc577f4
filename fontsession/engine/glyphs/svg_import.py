"""One character drawn in an SVG file → an :class:`Outline` (DESIGN.md §4.5).

The filled shapes of the drawing (``<path>``, ``<polygon>``, ``<polyline>``,
``<rect>``, ``<circle>``, ``<ellipse>``, also reached through ``<use>``) are
collected with their group and element transforms and fill rules; shapes with
``fill="none"`` (pure strokes), zero fill opacity, ``display:none`` or
``visibility:hidden`` are skipped, as are ``<defs>``, ``<clipPath>``,
``<mask>``, ``<text>`` and the like. Presentation attributes, simple ``<style>``
rules (``tag``, ``.class``, ``#id``, ``tag.class``) and ``style=""`` are
honoured, in that order of precedence.

Frames: the viewBox (or width/height without one, or the user units as they
are without either) is mapped onto a 1000-unit em, scaled by its height, with
y flipped (SVG y grows downward). The baseline is the bottom of the ink; the
cap height is ``cap_height`` in those 1000 units when given, else the ink's
height. The result is in cap-height units (baseline y = 0, cap height 1), ink
shifted so that the left side bearing is 10% of the ink width, and the
advance is the ink width plus 10% either side.

Path data goes through :func:`fontTools.svgLib.path.parse_path` (arcs become
cubics); overlaps are removed with skia-pathops, each element under its own
fill rule first, then all elements together under the nonzero rule.

Every problem with the file raises a one-line :class:`FontFileError` (not XML,
not an SVG, unreadable) or :class:`GlyphError` (no filled path, an open
subpath, a non-finite or malformed number) naming the file.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

from fontTools.misc.transform import Transform
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.recordingPen import RecordingPen
from fontTools.pens.transformPen import TransformPen
from fontTools.svgLib.path import parse_path

from fontsession.engine.glyphs import limits
from fontsession.engine.glyphs.outline import Outline, _remove_overlaps
from fontsession.errors import FontFileError, GlyphError

__all__ = ["load_svg", "EM", "SIDE_BEARING"]

#: The em the viewBox is mapped onto.
EM = 1000.0

#: Side bearing on either side, as a fraction of the ink width.
SIDE_BEARING = 0.10

_SHAPES = {"path", "polygon", "polyline", "rect", "circle", "ellipse"}
_CONTAINERS = {"svg", "g", "a", "switch", "symbol"}
# never rendered directly (symbol only through <use>)
_NOT_RENDERED = {
    "defs", "clipPath", "mask", "marker", "pattern", "symbol", "title", "desc",
    "metadata", "style", "script", "linearGradient", "radialGradient", "filter",
    "text", "foreignObject", "image", "line", "font", "font-face", "cursor", "view",
}  # fmt: skip
_INHERITED = ("fill", "fill-rule", "fill-opacity", "visibility")
_PROPS = _INHERITED + ("display", "opacity")

_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_NUM_RE = re.compile(_NUM)
_LENGTH_RE = re.compile(rf"^\s*({_NUM})\s*([a-zA-Z%]*)\s*$")
_NONFINITE_RE = re.compile(r"(?i)(?<![a-z])(nan|inf(inity)?)(?![a-z])")
_PATH_CHARS_RE = re.compile(r"[^MmZzLlHhVvCcSsQqTtAa0-9eE+\-.,\s]")
_TRANSFORM_RE = re.compile(r"\s*(matrix|translate|scale|rotate|skewX|skewY)\s*\(([^()]*)\)\s*,?")
_UNITS = {"": 1.0, "px": 1.0, "pt": 4 / 3, "pc": 16.0, "mm": 96 / 25.4, "cm": 96 / 2.54,
          "in": 96.0, "q": 96 / 101.6}  # fmt: skip
_MAX_USE_DEPTH = 8


class _Fail(Exception):
    """Internal: a problem with the drawing, turned into GlyphError at the top."""


def _local(tag) -> str:
    if not isinstance(tag, str):
        return ""
    return tag.rsplit("}", 1)[-1]


# --------------------------------------------------------------------------
# numbers, lengths, transforms
# --------------------------------------------------------------------------


def _check_finite(text: str, what: str) -> None:
    if _NONFINITE_RE.search(text):
        raise _Fail(f"{what} has a non-finite number ({text.strip()[:40]!r})")


def _finite(value: float, what: str) -> float:
    if not math.isfinite(value):
        raise _Fail(f"{what} has a non-finite number ({value})")
    return value


def _length(el, name: str, default: float | None = None, *, what: str) -> float:
    raw = el.get(name)
    if raw is None or not raw.strip():
        if default is None:
            raise _Fail(f"{what} has no {name} attribute")
        return default
    _check_finite(raw, what)
    m = _LENGTH_RE.match(raw)
    if not m:
        raise _Fail(f"{what}: {name}={raw.strip()[:40]!r} is not a number")
    unit = m.group(2).lower()
    if unit not in _UNITS:
        raise _Fail(f"{what}: {name}={raw.strip()[:40]!r} uses the unsupported unit {unit!r}")
    return _finite(float(m.group(1)) * _UNITS[unit], what)


def _numbers(text: str, what: str) -> list[float]:
    _check_finite(text, what)
    rest = _NUM_RE.sub(" ", text)
    if rest.replace(",", " ").strip():
        raise _Fail(f"{what}: cannot read the numbers in {text.strip()[:40]!r}")
    return [_finite(float(t), what) for t in _NUM_RE.findall(text)]


def _parse_transform(text: str, what: str) -> Transform:
    t = Transform()
    pos = 0
    text = text.strip()
    while pos < len(text):
        m = _TRANSFORM_RE.match(text, pos)
        if not m:
            raise _Fail(f"{what}: cannot read transform {text[:60]!r}")
        pos = m.end()
        name, args = m.group(1), _numbers(m.group(2), what)
        n = len(args)
        if name == "matrix" and n == 6:
            step = Transform(*args)
        elif name == "translate" and n in (1, 2):
            step = Transform().translate(args[0], args[1] if n == 2 else 0.0)
        elif name == "scale" and n in (1, 2):
            step = Transform().scale(args[0], args[1] if n == 2 else args[0])
        elif name == "rotate" and n in (1, 3):
            a = math.radians(args[0])
            step = Transform().rotate(a)
            if n == 3:
                cx, cy = args[1], args[2]
                step = Transform().translate(cx, cy).rotate(a).translate(-cx, -cy)
        elif name == "skewX" and n == 1:
            step = Transform().skew(math.radians(args[0]), 0)
        elif name == "skewY" and n == 1:
            step = Transform().skew(0, math.radians(args[0]))
        else:
            raise _Fail(f"{what}: {name}() with {n} numbers in transform {text[:60]!r}")
        t = t.transform(step)  # later steps apply first, as in SVG
    return t


# --------------------------------------------------------------------------
# style cascade
# --------------------------------------------------------------------------


def _parse_decls(text: str) -> dict[str, str]:
    out = {}
    for decl in text.split(";"):
        if ":" in decl:
            k, v = decl.split(":", 1)
            v = re.sub(r"\s*!important\s*$", "", v.strip())
            out[k.strip().lower()] = v
    return out


def _stylesheet(root) -> list[tuple[tuple[str | None, str | None, str | None], dict]]:
    """Simple selector rules of all <style> elements: ((tag, class, id), decls)."""
    rules = []
    for el in root.iter():
        if _local(el.tag) != "style" or not el.text:
            continue
        css = re.sub(r"/\*.*?\*/", "", el.text, flags=re.S)
        for sel_text, body in re.findall(r"([^{}]+)\{([^{}]*)\}", css):
            decls = {k: v for k, v in _parse_decls(body).items() if k in _PROPS}
            if not decls:
                continue
            for sel in sel_text.split(","):
                sel = sel.strip()
                m = re.fullmatch(r"([A-Za-z][\w-]*)?(?:\.([\w-]+))?(?:#([\w-]+))?", sel)
                if sel and m:
                    rules.append(((m.group(1), m.group(2), m.group(3)), decls))
    return rules


def _own_props(el, rules) -> dict[str, str]:
    props = {k: el.get(k).strip() for k in _PROPS if el.get(k) is not None}
    if rules:
        tag, classes, ident = _local(el.tag), set((el.get("class") or "").split()), el.get("id")
        for (rtag, rcls, rid), decls in rules:
            if rtag and rtag != tag:
                continue
            if rcls and rcls not in classes:
                continue
            if rid and rid != ident:
                continue
            props.update(decls)
    if el.get("style"):
        props.update({k: v for k, v in _parse_decls(el.get("style")).items() if k in _PROPS})
    return props


def _cascade(parent: dict[str, str], own: dict[str, str]) -> dict[str, str]:
    style = {k: parent[k] for k in _INHERITED if k in parent}
    for k, v in own.items():
        if v.lower() == "inherit":
            if k in parent:
                style[k] = parent[k]
        else:
            style[k] = v
    return style


def _opacity(value: str | None) -> float:
    if value is None:
        return 1.0
    v = value.strip()
    try:
        return float(v[:-1]) / 100 if v.endswith("%") else float(v)
    except ValueError:
        return 1.0


def _hidden_subtree(style: dict[str, str]) -> bool:
    return style.get("display", "").lower() == "none" or _opacity(style.get("opacity")) <= 0


def _filled(style: dict[str, str]) -> bool:
    fill = style.get("fill", "black").strip().lower()
    if fill in ("none", "transparent"):
        return False
    m = re.fullmatch(r"rgba\s*\(([^)]*)\)", fill)
    if m:
        parts = [p.strip() for p in m.group(1).replace("/", ",").split(",")]
        if len(parts) == 4 and _opacity(parts[3]) <= 0:
            return False
    if _opacity(style.get("fill-opacity")) <= 0:
        return False
    return style.get("visibility", "visible").lower() not in ("hidden", "collapse")


# --------------------------------------------------------------------------
# shapes → path data
# --------------------------------------------------------------------------


def _fmt(v: float) -> str:
    return repr(float(v))


def _shape_path(el, tag: str, what: str) -> str | None:
    """SVG path data of a basic shape (``None`` when it draws nothing)."""
    if tag == "path":
        d = el.get("d")
        if d is None or not d.strip():
            return None
        _check_finite(d, what)
        bad = _PATH_CHARS_RE.search(d)
        if bad:
            raise _Fail(f"{what}: unexpected {bad.group(0)!r} in the path data")
        return d
    if tag in ("polygon", "polyline"):
        pts = _numbers(el.get("points") or "", what)
        if len(pts) % 2:
            pts = pts[:-1]  # SVG: an odd coordinate is dropped
        if len(pts) < 2:
            return None
        xy = [f"{_fmt(pts[i])},{_fmt(pts[i + 1])}" for i in range(0, len(pts), 2)]
        return "M" + " L".join(xy) + (" Z" if tag == "polygon" else "")
    if tag == "rect":
        x = _length(el, "x", 0.0, what=what)
        y = _length(el, "y", 0.0, what=what)
        w = _length(el, "width", 0.0, what=what)
        h = _length(el, "height", 0.0, what=what)
        if w <= 0 or h <= 0:
            return None
        rx = _length(el, "rx", -1.0, what=what) if el.get("rx") not in (None, "auto") else -1.0
        ry = _length(el, "ry", -1.0, what=what) if el.get("ry") not in (None, "auto") else -1.0
        if rx < 0 and ry < 0:
            rx = ry = 0.0
        elif rx < 0:
            rx = ry
        elif ry < 0:
            ry = rx
        rx, ry = min(rx, w / 2), min(ry, h / 2)
        if rx <= 0 or ry <= 0:
            return f"M{_fmt(x)},{_fmt(y)} H{_fmt(x + w)} V{_fmt(y + h)} H{_fmt(x)} Z"
        a = f"A{_fmt(rx)},{_fmt(ry)} 0 0 1 "
        return (
            f"M{_fmt(x + rx)},{_fmt(y)} H{_fmt(x + w - rx)} {a}{_fmt(x + w)},{_fmt(y + ry)}"
            f" V{_fmt(y + h - ry)} {a}{_fmt(x + w - rx)},{_fmt(y + h)}"
            f" H{_fmt(x + rx)} {a}{_fmt(x)},{_fmt(y + h - ry)}"
            f" V{_fmt(y + ry)} {a}{_fmt(x + rx)},{_fmt(y)} Z"
        )
    if tag in ("circle", "ellipse"):
        cx = _length(el, "cx", 0.0, what=what)
        cy = _length(el, "cy", 0.0, what=what)
        if tag == "circle":
            rx = ry = _length(el, "r", 0.0, what=what)
        else:
            rx = _length(el, "rx", -1.0, what=what) if el.get("rx") not in (None, "auto") else -1
            ry = _length(el, "ry", -1.0, what=what) if el.get("ry") not in (None, "auto") else -1
            rx, ry = (ry if rx < 0 else rx), (rx if ry < 0 else ry)
        if rx <= 0 or ry <= 0:
            return None
        a = f"A{_fmt(rx)},{_fmt(ry)} 0 0 1 "
        return (
            f"M{_fmt(cx + rx)},{_fmt(cy)} {a}{_fmt(cx)},{_fmt(cy + ry)}"
            f" {a}{_fmt(cx - rx)},{_fmt(cy)} {a}{_fmt(cx)},{_fmt(cy - ry)}"
            f" {a}{_fmt(cx + rx)},{_fmt(cy)} Z"
        )
    return None


def _describe(el, tag: str, number: int | None) -> str:
    ident = el.get("id")
    if ident:
        return f'<{tag} id="{ident}">'
    return f"<{tag}> no. {number}" if number else f"<{tag}>"


# --------------------------------------------------------------------------
# walking the tree
# --------------------------------------------------------------------------


class _Collector:
    def __init__(self, root, to_em: Transform):
        self.root = root
        self.to_em = to_em
        self.rules = _stylesheet(root)
        self.ids = {el.get("id"): el for el in root.iter() if el.get("id")}
        # shapes numbered per tag in document order, for error messages
        self.numbers: dict[int, int] = {}
        counts: dict[str, int] = {}
        for el in root.iter():
            tag = _local(el.tag)
            if tag in _SHAPES:
                counts[tag] = counts.get(tag, 0) + 1
                self.numbers[id(el)] = counts[tag]
        self.shapes: list[tuple[str, str, list]] = []  # (what, fill rule, commands)
        self.subpaths = 0  # counted in the path data, before parsing it
        self.path_numbers = 0
        self.seen_shape = False

    def walk(self, el, ctm: Transform, style: dict, depth: int = 0, top: bool = False) -> None:
        tag = _local(el.tag)
        if not tag:
            return
        if tag in _NOT_RENDERED and not (tag == "symbol" and depth > 0 and top):
            return
        what = _describe(el, tag, self.numbers.get(id(el)))
        style = _cascade(style, _own_props(el, self.rules))
        if _hidden_subtree(style):
            return
        if el.get("transform"):
            ctm = ctm.transform(_parse_transform(el.get("transform"), what))
        if tag == "svg" and el is not self.root:  # nested viewport: its position only
            ctm = ctm.translate(_length(el, "x", 0.0, what=what), _length(el, "y", 0.0, what=what))
        if tag in _SHAPES:
            self.seen_shape = True
            if _filled(style):
                self.add_shape(el, tag, what, ctm, style)
            return
        if tag == "use":
            self.use(el, what, ctm, style, depth)
            return
        if tag in _CONTAINERS:
            for child in el:
                self.walk(child, ctm, style, depth)

    def use(self, el, what, ctm, style, depth) -> None:
        href = el.get("href") or el.get("{http://www.w3.org/1999/xlink}href") or ""
        if not href.startswith("#"):
            return
        target = self.ids.get(href[1:])
        if target is None:
            return
        if depth >= _MAX_USE_DEPTH:
            raise _Fail(f"{what}: <use> references nest too deeply (a cycle?)")
        x = _length(el, "x", 0.0, what=what)
        y = _length(el, "y", 0.0, what=what)
        self.walk(target, ctm.translate(x, y), style, depth + 1, top=True)

    def add_shape(self, el, tag, what, ctm, style) -> None:
        d = _shape_path(el, tag, what)
        if d is None:
            return
        # before parsing: the subpaths and numbers so far (entity expansion can make megabytes of
        # path data, which would take seconds to parse only to be refused by the limits)
        if len(d) > 20_000:  # (small shapes are counted after parsing, all together)
            self.subpaths += d.count("M") + d.count("m")
            self.path_numbers += len(_NUM_RE.findall(d))
            if self.subpaths > limits.LIMITS.contours:
                raise _Fail(
                    f"{self.subpaths:,} contours; a glyph outline has at most "
                    f"{limits.LIMITS.contours} (real fonts: up to {limits.MEASURED.contours})"
                )
            if self.path_numbers > 10 * limits.LIMITS.points:
                raise _Fail(
                    f"{self.path_numbers:,} numbers of path data; a glyph outline has at most "
                    f"{limits.LIMITS.points:,} points (real fonts: up to {limits.MEASURED.points})"
                )
        rec = RecordingPen()
        try:
            parse_path(d, rec)  # element coordinates, as the user wrote them
        except (ValueError, IndexError, ZeroDivisionError, OverflowError) as exc:
            text = str(exc).strip().splitlines()
            raise _Fail(f"{what}: cannot read the path data ({text[0][:80] if text else exc})") from None
        local = _close_contours(rec.value, what, tag)
        if local:
            em = RecordingPen()
            pen = TransformPen(em, self.to_em.transform(ctm))
            for op, pts in local:
                getattr(pen, op)(*pts)
            commands = em.value
            for _, pts in commands:
                for p in pts:
                    if not (math.isfinite(p[0]) and math.isfinite(p[1])):
                        raise _Fail(f"{what} has a non-finite coordinate (after transforms)")
            rule = style.get("fill-rule", "nonzero").strip().lower()
            self.shapes.append((what, "evenodd" if rule == "evenodd" else "nonzero", commands))


def _close_contours(commands: list, what: str, tag: str) -> list:
    """Check every subpath is closed; drop the empty ones; check finiteness."""
    out: list = []
    contour: list = []
    number = 0
    for op, pts in commands:
        for p in pts:
            if p is not None and not (math.isfinite(p[0]) and math.isfinite(p[1])):
                raise _Fail(f"{what} has a non-finite coordinate")
        if op == "moveTo":
            contour = [(op, pts)]
            number += 1
            continue
        if op in ("closePath", "endPath"):
            drawn = [c for c in contour if c[0] != "moveTo"]
            if not drawn:
                continue  # a lone moveTo: nothing to fill
            start, end = contour[0][1][0], drawn[-1][1][-1]
            if op == "endPath" and not _same_point(start, end):
                hint = "" if tag == "polyline" else " (end it with Z)"
                raise _Fail(
                    f"the outline is open: {what}, subpath {number}, ends at "
                    f"({end[0]:.6g}, {end[1]:.6g}), not at its start{hint}"
                )
            out.extend(contour)
            out.append(("closePath", ()))
            contour = []
            continue
        contour.append((op, pts))
    return out


def _same_point(a, b, eps: float = 1e-6) -> bool:
    return abs(a[0] - b[0]) <= eps * max(1.0, abs(a[0])) and abs(a[1] - b[1]) <= eps * max(1.0, abs(a[1]))


# --------------------------------------------------------------------------
# geometry
# --------------------------------------------------------------------------


def _simplify(commands: list, even_odd: bool) -> list:
    """Overlap-free commands of one element under its fill rule."""
    return _remove_overlaps(commands, even_odd)


def _viewport(root) -> tuple[float, float, float]:
    """(min x, min y, height) of the user-space area mapped onto the em."""
    vb = root.get("viewBox")
    if vb is not None and vb.strip():
        nums = _numbers(vb, "the viewBox")
        if len(nums) != 4:
            raise _Fail(f"the viewBox {vb.strip()[:40]!r} does not have 4 numbers")
        if nums[2] <= 0 or nums[3] <= 0:
            raise _Fail(f"the viewBox {vb.strip()[:40]!r} has no area")
        return nums[0], nums[1], nums[3]
    h = root.get("height")
    if h is not None and h.strip() and not h.strip().endswith("%"):
        height = _length(root, "height", what="the <svg> element")
        if height <= 0:
            raise _Fail(f"the <svg> height {h.strip()!r} is not positive")
        return 0.0, 0.0, height
    return 0.0, 0.0, EM  # user units taken as em units


def load_svg(path: str | Path, cap_height: float | None = None, *, char: str | None = None) -> Outline:
    """The filled outline drawn in the SVG at ``path``, in cap-height units.

    ``cap_height`` is in units of the 1000-unit em the viewBox is mapped
    onto; ``None`` takes the ink's height. See the module docstring.
    ``char``: the character it is drawn for, named in errors (``g=file.svg: …``).
    A drawing larger than a glyph can be (:mod:`.limits`) is refused before
    any overlap removal.
    """
    path = Path(path)
    where = f"{char}={path}" if char else str(path)
    if cap_height is not None:
        try:
            cap_height = float(cap_height)
        except (TypeError, ValueError):
            raise GlyphError(f"cap height {cap_height!r} is not a number", where=where) from None
        if not (math.isfinite(cap_height) and cap_height > 0):
            raise GlyphError(f"cap height {cap_height!r} is not a positive number", where=where)
    try:
        data = path.read_bytes()
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise FontFileError(f"cannot read the SVG file: {reason}", where=where) from None
    if not data.strip():
        raise FontFileError("the file is empty, not an SVG drawing", where=where)
    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        raise FontFileError(f"not an SVG file: not valid XML ({exc})", where=where) from None
    except (ValueError, RecursionError) as exc:
        raise FontFileError(f"not an SVG file: {type(exc).__name__}", where=where) from None
    if _local(root.tag) != "svg":
        raise FontFileError(
            f"not an SVG file: the root element is <{_local(root.tag) or '?'}>, not <svg>",
            where=where,
        )
    try:
        commands, ink = _collect(root, where)
    except _Fail as exc:
        raise GlyphError(str(exc), where=where) from None
    except RecursionError:
        raise GlyphError("the drawing nests too deeply", where=where) from None

    xmin, ymin, xmax, ymax = ink
    width, height = xmax - xmin, ymax - ymin
    cap = cap_height if cap_height is not None else height
    if not (cap > 0 and math.isfinite(cap) and width > 0):
        raise GlyphError("the drawing has no area (no filled path)", where=where)
    dx = -xmin + SIDE_BEARING * width
    result = []
    for op, pts in commands:
        result.append((op, tuple(((x + dx) / cap, (y - ymin) / cap) for x, y in pts)))
    advance = (1 + 2 * SIDE_BEARING) * width / cap
    if not math.isfinite(advance):
        raise GlyphError("the drawing has non-finite coordinates", where=where)
    limits.check_length(result, where)
    return Outline(commands=tuple(result), advance=advance)


def _collect(root, where: str = "") -> tuple[list, tuple[float, float, float, float]]:
    minx, miny, vb_h = _viewport(root)
    s = EM / vb_h
    # user space → em: x' = (x - minx) s, y' = (miny + vb_h - y) s
    to_em = Transform(s, 0, 0, -s, -minx * s, (miny + vb_h) * s)
    col = _Collector(root, to_em)
    col.walk(root, Transform(), {})
    if not col.shapes:
        if col.seen_shape:
            raise _Fail("no filled path: every shape has fill none (strokes are ignored)")
        raise _Fail("no filled path in the drawing")
    # every shape together, before any overlap removal: the counts, then the crossings
    # (between shapes too: the final union has to resolve those)
    limits.check([c for _, _, commands in col.shapes for c in commands], where)
    merged: list = []
    for what, rule, commands in col.shapes:
        try:
            merged.extend(_simplify(commands, rule == "evenodd"))
        except Exception as exc:  # pathops could not cope
            raise _Fail(f"{what}: cannot remove overlaps ({type(exc).__name__}: {exc})") from None
    if not any(op in ("lineTo", "curveTo", "qCurveTo") for op, _ in merged):
        raise _Fail("no filled path: the filled shapes have no area")
    limits.check(merged, where, with_crossings=False, after="after overlap removal")
    try:
        merged = _remove_overlaps(merged)
    except Exception as exc:
        raise _Fail(f"cannot remove overlaps ({type(exc).__name__}: {exc})") from None
    limits.check(merged, where, with_crossings=False, after="after overlap removal")
    pen = BoundsPen(None)
    for op, pts in merged:
        getattr(pen, op)(*pts)
    if pen.bounds is None:
        raise _Fail("no filled path: the filled shapes have no area")
    if not all(math.isfinite(v) for v in pen.bounds):
        raise _Fail("the drawing has non-finite coordinates")
    return merged, pen.bounds
