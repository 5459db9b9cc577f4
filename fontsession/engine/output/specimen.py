"""A specimen picture of a font file, set in the font itself.

:func:`render_specimen` writes a PNG (glyphs rasterised with FreeType through
:class:`fontTools.pens.freetypePen.FreeTypePen`, nonzero rule, anti-aliased)
or an SVG (one ``<path>`` per drawn glyph, y flipped) with these lines:

* the title (the font's family name unless given), in Pillow's default font;
* ``ABCDEFGHIJKLM``, ``NOPQRSTUVWXYZ``, ``abcdefghijklm``, ``nopqrstuvwxyz``,
  ``0123456789`` at a size where the cap height is about 60 px;
* the pangram at a cap height of about 36 px;
* with ``typeset=True`` (the specimen of a generated font): the punctuation
  and symbols, the accented letters, a sentence and the sentences of Central
  Europe (:data:`TYPESET_LINES`)
  at the pangram's size, and the spacing words ``minimum HAVANA
  Typography`` at the alphabet's, each glyph's advance marked by a grey tick
  under the baseline — kerned, so a loose ``AV`` or a wide ``m`` shows.

Text is set with the font's cmap and advance widths (no shaping); only the
typeset lines apply the font's pair kerning. A character missing from the cmap is skipped: nothing is drawn and
the pen moves on by the ``.notdef`` advance (half an em without one), so a
gap shows where the glyph would be. ``compare`` draws a second font below
the first in the same layout, each block labelled with its family and file.

:func:`render_text` rasterises one line as a building block.

TTF, OTF, WOFF, WOFF2 and UFO sources are read; problems with the font raise
:class:`FontFileError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

from fontTools.misc.transform import Transform
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.recordingPen import DecomposingRecordingPen, RecordingPen
from fontTools.pens.transformPen import TransformPen

from fontsession.errors import FontFileError

__all__ = ["render_specimen", "render_text", "SPECIMEN_LINES", "PANGRAM", "TYPESET_LINES", "SPACING_WORDS"]

SPECIMEN_LINES = ("ABCDEFGHIJKLM", "NOPQRSTUVWXYZ", "abcdefghijklm", "nopqrstuvwxyz", "0123456789")
PANGRAM = "The quick brown fox jumps over the lazy dog"
TYPESET_LINES = (
    ".,:;!?\u00a1\u00bf'\"\u2018\u2019\u201c\u201d\u201a\u201e\u00ab\u00bb\u2039\u203a\u2026\u00b7\u2022-\u2013\u2014_()[]{}/\\|&@#%*+=<>^~`$\u20ac\u00a3\u00a9",
    "\u00c0\u00c1\u00c2\u00c3\u00c4\u00c5\u00c6\u00c7\u00c8\u00c9\u00ca\u00cb\u00cc\u00cd\u00ce\u00cf\u00d0\u00d1\u00d2\u00d3\u00d4\u00d5\u00d6\u00d8\u00d9\u00da\u00db\u00dc\u00dd\u00de\u0152",
    "\u00e0\u00e1\u00e2\u00e3\u00e4\u00e5\u00e6\u00e7\u00e8\u00e9\u00ea\u00eb\u00ec\u00ed\u00ee\u00ef\u00f0\u00f1\u00f2\u00f3\u00f4\u00f5\u00f6\u00f8\u00f9\u00fa\u00fb\u00fc\u00fd\u00fe\u00ff\u00df\u0153",
    "Hello, world! \u00c7a va? \u00d1and\u00fa \u2014 42% \u00abd\u00e9j\u00e0\u00bb",
    # Latin Extended-A: Polish, Czech, Hungarian, Turkish, Romanian
    "\u017b\u00f3\u0142\u0107 \u2022 P\u0159\u00edli\u0161 \u017elu\u0165ou\u010dk\u00fd k\u016f\u0148 \u2022 "
    "\u00c1rv\u00edzt\u0171r\u0151 t\u00fck\u00f6rf\u00far\u00f3g\u00e9p \u2022 \u015eof\u00f6r \u2022 \u021a\u0103r\u0103",
)
SPACING_WORDS = "minimum HAVANA Typography"
TICK_PX = (4, 12)  # the advance ticks run this far below the baseline, px

CAP_PX = 60.0  # cap height of the alphabet lines, pixels
PANGRAM_CAP_PX = 36.0
MARGIN = 32  # px around the picture
LINE_GAP = 14  # px between lines
BLOCK_GAP = 36  # px between the blocks of two fonts
TITLE_PX = 30
LABEL_PX = 18
MAX_SIDE = 20000  # px; a broken font must not ask for a gigantic picture
_MAX_EXTENT_EM = 3.0  # line boxes are clamped to ±3 em around the baseline


# --------------------------------------------------------------------------
# reading a font
# --------------------------------------------------------------------------


@dataclass
class _Face:
    path: Path
    glyph_set: object
    cmap: dict[int, str]
    advances: dict[str, float]
    units_per_em: float
    ascender: float
    descender: float
    family: str
    notdef_advance: float
    os2_cap: float = 0.0
    cap_height: float = 0.0
    kerning: dict = field(default_factory=dict)  # (left glyph, right glyph) -> font units
    _outlines: dict = field(default_factory=dict)

    def outline(self, name: str) -> tuple[list, tuple | None]:
        """(decomposed RecordingPen commands, bounds) of a glyph, font units."""
        cached = self._outlines.get(name)
        if cached is None:
            rec = DecomposingRecordingPen(self.glyph_set, skipMissingComponents=True)
            try:
                self.glyph_set[name].draw(rec)
            except Exception:  # a broken glyph is left out of the picture
                rec.value = []
            bp = BoundsPen(None)
            try:
                rec.replay(bp)
                bounds = bp.bounds
            except Exception:
                rec.value, bounds = [], None
            if bounds is not None and not all(math.isfinite(v) for v in bounds):
                rec.value, bounds = [], None
            cached = (rec.value, bounds)
            self._outlines[name] = cached
        return cached


def _family_from_name_table(font) -> str | None:
    if "name" not in font:
        return None
    for name_id in (16, 1):
        rec = font["name"].getDebugName(name_id)
        if rec:
            return str(rec)
    return None


def _open_face(font_path: str | Path) -> _Face:
    path = Path(font_path)
    where = str(path)
    if not path.exists():
        raise FontFileError("no such font file", where=where)
    try:
        if path.is_dir():
            face = _open_ufo(path)
        else:
            face = _open_sfnt(path)
    except FontFileError:
        raise
    except Exception as exc:  # TTLibError, struct.error, brotli.error, ...
        text = str(exc).strip().splitlines()
        detail = f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__
        raise FontFileError(f"cannot read font: {detail}", where=where) from None
    if not face.cmap:
        raise FontFileError("the font has no Unicode character map", where=where)
    if not (face.units_per_em > 0 and math.isfinite(face.units_per_em)):
        raise FontFileError("unitsPerEm is not positive", where=where)
    face.cap_height = _cap_height(face)
    return face


def _open_sfnt(path: Path) -> _Face:
    from fontTools.ttLib import TTFont

    with open(path, "rb") as f:
        head = f.read(4)
    kwargs = {"fontNumber": 0} if head == b"ttcf" else {}
    font = TTFont(path, lazy=None, **kwargs)
    cmap = font.getBestCmap() or {}
    upem = float(font["head"].unitsPerEm)
    hmtx = font["hmtx"].metrics
    advances = {name: float(adv) for name, (adv, _) in hmtx.items()}
    os2 = font.get("OS/2", None)
    hhea = font.get("hhea", None)
    if hhea is not None and (hhea.ascent or hhea.descent):
        asc, desc = float(hhea.ascent), float(hhea.descent)
    elif os2 is not None:
        asc, desc = float(os2.sTypoAscender), float(os2.sTypoDescender)
    else:
        asc, desc = 0.8 * upem, -0.2 * upem
    face = _Face(
        path=path,
        glyph_set=font.getGlyphSet(),
        cmap=dict(cmap),
        advances=advances,
        units_per_em=upem,
        ascender=asc,
        descender=desc,
        family=_family_from_name_table(font) or path.stem,
        notdef_advance=advances.get(".notdef", 0.5 * upem) or 0.5 * upem,
    )
    face.os2_cap = float(getattr(os2, "sCapHeight", 0) or 0) if os2 is not None else 0.0
    return face


def _open_ufo(path: Path) -> _Face:
    import ufoLib2

    font = ufoLib2.Font.open(path, lazy=True)
    cmap: dict[int, str] = {}
    advances: dict[str, float] = {}
    for glyph in font:
        advances[glyph.name] = float(glyph.width or 0)
        for u in glyph.unicodes:
            cmap.setdefault(u, glyph.name)
    info = font.info
    upem = float(info.unitsPerEm or 1000)
    face = _Face(
        path=path,
        glyph_set=font,
        cmap=cmap,
        advances=advances,
        units_per_em=upem,
        ascender=float(info.openTypeHheaAscender or info.ascender or 0.8 * upem),
        descender=float(info.openTypeHheaDescender or info.descender or -0.2 * upem),
        family=info.familyName or path.stem,
        notdef_advance=advances.get(".notdef", 0.5 * upem) or 0.5 * upem,
    )
    face.os2_cap = float(info.capHeight or 0)
    return face


def _cap_height(face: _Face) -> float:
    """Measured height of H (or another flat-topped capital), else OS/2, else 0.7 em."""
    for ch in "HIEFTLZ":
        name = face.cmap.get(ord(ch))
        if name is None:
            continue
        _, bounds = face.outline(name)
        if bounds is not None and bounds[3] > 0:
            return float(bounds[3])
    if face.os2_cap > 0 and math.isfinite(face.os2_cap):
        return face.os2_cap
    return 0.7 * face.units_per_em


# --------------------------------------------------------------------------
# setting a line
# --------------------------------------------------------------------------


@dataclass
class _Line:
    face: _Face
    scale: float  # px per font unit
    placements: list  # (glyph name, x in px from the line origin)
    width: float  # px, advance sum
    top: float  # px above the baseline (positive)
    bottom: float  # px below the baseline (positive)
    ink_left: float  # px left of the origin the ink reaches (positive = overhang)
    advance: float = 0.0  # px, where the pen ends


def _read_kerning(face: _Face, text: str) -> None:
    """The font's pair kerning between the characters of ``text`` (sfnt only)."""
    if face.kerning or face.path.is_dir():
        return
    from fontsession.engine.glyphs.font_facts import kerning_pairs, read_font_facts

    try:
        pairs = kerning_pairs(read_font_facts(face.path, "".join(sorted(set(text))), 1.0)["kerning"])
    except Exception:  # a kerning table we cannot read: the text is set unkerned
        return
    for a, b, v in pairs:
        left, right = face.cmap.get(ord(a)), face.cmap.get(ord(b))
        if left and right:
            face.kerning[(left, right)] = float(v)


def _set_line(face: _Face, text: str, px_per_em: float, metrics: str = "font", kern: bool = False) -> _Line:
    """Place the glyphs of ``text``; the line box spans the font's ascender and
    descender (``metrics="font"``) or the ink, at least 1.15 cap heights above
    and 0.3 below the baseline (``"ink"``), reaching further if the ink does."""
    s = px_per_em / face.units_per_em
    x = 0.0
    placements = []
    ink = [math.inf, math.inf, -math.inf, -math.inf]
    previous = None
    for ch in text:
        name = face.cmap.get(ord(ch))
        if name is None:  # missing: leave its advance empty
            x += face.notdef_advance * s
            previous = None
            continue
        if kern and previous is not None:
            x += face.kerning.get((previous, name), 0.0) * s
        previous = name
        _, bounds = face.outline(name)
        if bounds is not None:
            placements.append((name, x))
            ink[0] = min(ink[0], x + bounds[0] * s)
            ink[1] = min(ink[1], bounds[1] * s)
            ink[2] = max(ink[2], x + bounds[2] * s)
            ink[3] = max(ink[3], bounds[3] * s)
        adv = face.advances.get(name, face.notdef_advance)
        x += min(max(adv, 0.0), 5 * face.units_per_em) * s
    limit = _MAX_EXTENT_EM * px_per_em
    if metrics == "ink":
        cap = (face.cap_height or 0.7 * face.units_per_em) * s
        asc, desc = 1.15 * cap, 0.3 * cap
    else:
        asc, desc = face.ascender * s, -face.descender * s
    top = max(asc, ink[3] if placements else 0.0)
    bottom = max(desc, -ink[1] if placements else 0.0)
    top, bottom = min(max(top, 0.0), limit), min(max(bottom, 0.0), limit)
    ink_left = max(0.0, -ink[0]) if placements else 0.0
    width = max(x, ink[2] if placements else 0.0)
    return _Line(face, s, placements, width, top, bottom, min(ink_left, limit), x)


def _rasterise_glyph(face: _Face, name: str, s: float, x: float, y: float, cov) -> None:
    """Add the coverage of one glyph, origin at pixel (x, y) (y down), to ``cov``."""
    from fontTools.pens.freetypePen import FreeTypePen
    from PIL import Image, ImageChops

    commands, bounds = face.outline(name)
    if bounds is None:
        return
    x0 = math.floor(x + bounds[0] * s) - 1
    x1 = math.ceil(x + bounds[2] * s) + 1
    ytop = math.ceil(bounds[3] * s) + 1  # y up, relative to the baseline
    ybot = math.floor(bounds[1] * s) - 1
    w, h = x1 - x0, ytop - ybot
    if w <= 0 or h <= 0 or w > MAX_SIDE or h > MAX_SIDE:
        return
    pen = FreeTypePen(None)
    rec = RecordingPen()
    rec.value = commands
    rec.replay(pen)
    if not pen.contours:
        return
    # font units → bitmap pixels, FreeType's y up with its origin bottom left
    t = Transform(s, 0, 0, s, x - x0, -ybot)
    buf, size = pen.buffer(width=w, height=h, transform=t)
    glyph = Image.frombuffer("L", size, buf, "raw", "L", 0, 1)
    # FreeType fills rows top down: row 0 is y = h (the top)
    left, upper = x0, round(y) - ytop
    box = (left, upper, left + w, upper + h)
    clip = (max(0, box[0]), max(0, box[1]), min(cov.width, box[2]), min(cov.height, box[3]))
    if clip[0] >= clip[2] or clip[1] >= clip[3]:
        return
    glyph = glyph.crop((clip[0] - left, clip[1] - upper, clip[2] - left, clip[3] - upper))
    region = cov.crop(clip)
    cov.paste(ImageChops.lighter(region, glyph), clip[:2])


def _line_box(line: _Line) -> tuple[int, int, int]:
    """(width, height, baseline row) of a tight pixel box for the line."""
    pad = 2
    left = math.ceil(line.ink_left) + pad
    width = min(MAX_SIDE, left + math.ceil(line.width) + pad)
    top = math.ceil(line.top) + pad
    height = min(MAX_SIDE, top + math.ceil(line.bottom) + pad)
    return width, height, top


def render_text(font_path: str | Path, text: str, px_per_em: float):
    """One line of ``text`` set in the font at ``px_per_em`` pixels per em.

    Returns a Pillow image, mode ``"L"``: white background, black
    anti-aliased ink. The box spans the font's ascender to descender (or the
    ink, if it reaches further) and the advance widths (or the ink's
    overhang). ``image.info["baseline"]`` is the baseline's pixel row and
    ``image.info["origin"]`` the pixel column where the pen started.
    """
    from PIL import Image, ImageOps

    if not (isinstance(px_per_em, (int, float)) and math.isfinite(px_per_em) and px_per_em > 0):
        raise ValueError("px_per_em must be a positive number")
    face = _open_face(font_path)
    line = _set_line(face, text, float(px_per_em))
    w, h, baseline = _line_box(line)
    origin = math.ceil(line.ink_left) + 2
    cov = Image.new("L", (max(w, 1), max(h, 1)), 0)
    for name, x in line.placements:
        _rasterise_glyph(face, name, line.scale, origin + x, baseline, cov)
    img = ImageOps.invert(cov)
    img.info["baseline"] = baseline
    img.info["origin"] = origin
    return img


# --------------------------------------------------------------------------
# the specimen layout
# --------------------------------------------------------------------------


def _ui_font(px: int):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=px)
    except TypeError:  # pragma: no cover - Pillow without FreeType sizes
        return ImageFont.load_default()


def _text_metrics(text: str, px: int) -> tuple[int, int, int]:
    """(width, ascent, descent) in px of UI text in Pillow's default font."""
    font = _ui_font(px)
    try:
        l, t, r, b = font.getbbox(text or " ", anchor="ls")
    except (TypeError, ValueError):  # bitmap default font: no anchors
        l, t, r, b = font.getbbox(text or " ")
        return r - l, b - t, 0
    asc = max(-t, round(px * 0.8))
    desc = max(b, round(px * 0.25))
    return r - l, asc, desc


@dataclass
class _Item:
    kind: str  # "text", "line" or "tick" (a grey hairline from baseline + TICK_PX[0] to + TICK_PX[1])
    x: float
    baseline: float
    text: str = ""
    px: int = 0
    line: _Line | None = None
    fill: str = "#000000"


def _layout(faces: list[_Face], title: str, labelled: bool, typeset: bool = False):
    items: list[_Item] = []
    y = float(MARGIN)
    width = 0.0

    def add_text(text: str, px: int, fill: str) -> None:
        nonlocal y, width
        w, asc, desc = _text_metrics(text, px)
        items.append(_Item("text", MARGIN, y + asc, text=text, px=px, fill=fill))
        y += asc + desc + LINE_GAP
        width = max(width, w)

    add_text(title, TITLE_PX, "#000000")
    y += LINE_GAP
    for i, face in enumerate(faces):
        if i:
            y += BLOCK_GAP
        if labelled:
            add_text(f"{face.family}  ({face.path.name})", LABEL_PX, "#555555")
        cap = face.cap_height if face.cap_height > 0 else 0.7 * face.units_per_em
        lines = [(t, CAP_PX, False) for t in SPECIMEN_LINES] + [(PANGRAM, PANGRAM_CAP_PX, False)]
        if typeset:
            _read_kerning(face, "".join(TYPESET_LINES) + SPACING_WORDS)
            lines += [(t, PANGRAM_CAP_PX, True) for t in TYPESET_LINES] + [(SPACING_WORDS, CAP_PX, True)]
        for text, cap_px, kern in lines:
            px_per_em = cap_px * face.units_per_em / cap
            line = _set_line(face, text, px_per_em, metrics="ink", kern=kern)
            w, h, base = _line_box(line)
            origin = MARGIN + math.ceil(line.ink_left)
            items.append(_Item("line", origin, y + base, line=line))
            if text == SPACING_WORDS:
                for x in [x for _, x in line.placements] + [line.advance]:
                    items.append(_Item("tick", origin + x, y + base, fill="#999999"))
                h = max(h, base + TICK_PX[1] + 2)
            y += h + LINE_GAP
            width = max(width, w)
    total_w = min(MAX_SIDE, math.ceil(width + 2 * MARGIN))
    total_h = min(MAX_SIDE, math.ceil(y - LINE_GAP + MARGIN))
    return total_w, total_h, items


def _write_png(out: Path, size, items: list[_Item]) -> None:
    from PIL import Image, ImageDraw

    w, h = size
    cov = Image.new("L", (w, h), 0)
    for it in items:
        if it.kind == "line":
            for name, x in it.line.placements:
                _rasterise_glyph(it.line.face, name, it.line.scale, it.x + x, it.baseline, cov)
    img = Image.new("RGB", (w, h), (255, 255, 255))
    img.paste((0, 0, 0), (0, 0), cov)
    draw = ImageDraw.Draw(img)
    for it in items:
        if it.kind == "tick":
            x = round(it.x)
            draw.line([(x, it.baseline + TICK_PX[0]), (x, it.baseline + TICK_PX[1])], fill=it.fill)
        if it.kind == "text":
            font = _ui_font(it.px)
            try:
                draw.text((it.x, it.baseline), it.text, fill=it.fill, font=font, anchor="ls")
            except (TypeError, ValueError):  # bitmap default font: no anchors
                draw.text((it.x, it.baseline - it.px), it.text, fill=it.fill, font=font)
    img.save(out, format="PNG")


def _num(v: float) -> str:
    text = f"{v:.2f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _write_svg(out: Path, size, items: list[_Item]) -> None:
    from fontTools.pens.svgPathPen import SVGPathPen

    w, h = size
    parts = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}">',
        f'<rect width="{w}" height="{h}" fill="#ffffff"/>',
    ]
    for it in items:
        if it.kind == "tick":
            parts.append(
                f'<line x1="{_num(it.x)}" x2="{_num(it.x)}" y1="{_num(it.baseline + TICK_PX[0])}" '
                f'y2="{_num(it.baseline + TICK_PX[1])}" stroke="{it.fill}" stroke-width="1"/>'
            )
            continue
        if it.kind == "text":
            parts.append(
                f'<text x="{_num(it.x)}" y="{_num(it.baseline)}" font-family="sans-serif" '
                f'font-size="{it.px}" fill="{it.fill}">{escape(it.text)}</text>'
            )
            continue
        line = it.line
        parts.append("<g>")
        for name, x in line.placements:
            commands, _ = line.face.outline(name)
            pen = SVGPathPen(None, ntos=_num)
            s = line.scale
            tpen = TransformPen(pen, (s, 0, 0, -s, it.x + x, it.baseline))  # y flipped
            rec = RecordingPen()
            rec.value = commands
            rec.replay(tpen)
            d = pen.getCommands()
            if d:
                parts.append(f"<path data-glyph={quoteattr(name)} d={quoteattr(d)}/>")
        parts.append("</g>")
    parts.append("</svg>")
    out.write_text("\n".join(parts) + "\n", encoding="utf-8")


def render_specimen(
    font_path: str | Path,
    out: str | Path,
    title: str | None = None,
    compare: str | Path | None = None,
    typeset: bool = False,
) -> Path:
    """Write a specimen of ``font_path`` to ``out`` (.png or .svg); return ``out``.

    ``title`` defaults to the font's family name. ``compare`` adds a second
    font below the first, in the same layout; both blocks are then labelled.
    """
    out = Path(out)
    suffix = out.suffix.lower()
    if suffix not in (".png", ".svg"):
        raise FontFileError("the specimen must be a .png or .svg file", where=str(out))
    faces = [_open_face(font_path)]
    if compare is not None:
        faces.append(_open_face(compare))
    if title is None:
        title = faces[0].family
    w, h, items = _layout(faces, str(title), labelled=compare is not None, typeset=typeset)
    size = (w, h)
    try:
        if suffix == ".png":
            _write_png(out, size, items)
        else:
            _write_svg(out, size, items)
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise FontFileError(f"cannot write the specimen: {reason}", where=str(out)) from None
    return out
