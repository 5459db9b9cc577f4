"""Converting template fonts: the unit of work behind the template database.

Pure computation (no cache, no terminal): given a font file and characters,
return one :class:`GlyphModel` per skeleton-model variant of each character.
The store's template database calls :func:`convert_font` and
:func:`font_extras` in worker processes and caches what comes back.
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from pathlib import Path

from fontsession.engine.conversion.convert import CONVERTER_VERSION, GlyphModel, convert_polygons
from fontsession.engine.conversion.skeleton_model import SkeletonModel, load_models
from fontsession.engine.glyphs.extended import template_facts
from fontsession.engine.glyphs.font_facts import borrowed_chars, borrowed_outlines, decoded_sfnt
from fontsession.engine.glyphs.outline import FontSource, file_sha256, open_font, polygons
from fontsession.errors import FontsessionError

#: The characters that have standard skeleton models.
CHARSET = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"

#: Every character an exported font holds: the 95 printable ASCII characters
#: (space included), the common typographic ones, Latin-1 (no-break space,
#: symbols, accented letters; not the soft hyphen, which fonts should not
#: draw), Œ œ, the dotless i the accented i's are built
#: on, and the spacing accents the accented letters are built from; then
#: Latin Extended-A (:data:`LATIN_EXT_A`: the languages of Central Europe,
#: Turkish, Maltese, Esperanto, the Baltic ones), the Romanian comma-below
#: letters ``Ș ș Ț ț``, the dotless ``ȷ``, the spacing marks of those
#: letters (caron, breve, dot above, ogonek, double acute) and the combining
#: marks (:data:`COMBINING`) that a ``mark`` feature attaches to any letter.
#: ``CHARSET`` stays what benchmarks and ``templates check`` report on.
TYPOGRAPHIC = "\u2013\u2014\u2018\u2019\u201a\u201c\u201d\u201e\u2026\u2022\u00b7\u00ab\u00bb\u2039\u203a\u00a1\u00bf\u20ac\u00a3\u00a9"
#: U+0100–U+017F but for what Latin-1's part of the set already has (ı Œ œ).
LATIN_EXT_A = "".join(chr(c) for c in range(0x100, 0x180) if c not in (0x131, 0x152, 0x153))
#: The combining marks a font holds, each the shape of a spacing mark (or
#: its own, for the comma-like ones) on a zero advance.
COMBINING = "\u0300\u0301\u0302\u0303\u0304\u0306\u0307\u0308\u030a\u030b\u030c\u0312\u0315\u0326\u0327\u0328"
#: The characters of the output set beyond a Fontsource latin subset's: a
#: template converts them from its other subsets (its latin-ext file,
#: :func:`convert_font`), and their conversions are keyed by all its files.
EXTENDED = frozenset(LATIN_EXT_A + "\u0218\u0219\u021a\u021b\u0237\u02c7\u02d8\u02d9\u02db\u02dd" + COMBINING)
OUTPUT_CHARSET = (
    CHARSET
    + "".join(chr(c) for c in range(0x20, 0x7F) if chr(c) not in CHARSET)
    + "".join(ch for ch in TYPOGRAPHIC if not 0xA0 <= ord(ch) <= 0xFF)
    + "".join(chr(c) for c in range(0xA0, 0x100) if c != 0xAD)  # no soft hyphen
    + "\u0152\u0153\u0131\u02c6\u02dc\u02da"
    + LATIN_EXT_A
    + "\u0218\u0219\u021a\u021b\u0237"
    + "\u02c7\u02d8\u02d9\u02db\u02dd"
    + COMBINING
)


def modelled_chars() -> str:
    """The characters of :data:`OUTPUT_CHARSET` that have skeleton models:
    what the template database converts and the synthesizer generates."""
    table = models()
    return "".join(c for c in OUTPUT_CHARSET if c in table)


_MODELS: dict[str | None, dict[str, tuple[SkeletonModel, ...]]] = {}


def models(path: str | Path | None = None) -> dict[str, tuple[SkeletonModel, ...]]:
    key = None if path is None else str(path)
    if key not in _MODELS:
        _MODELS[key] = load_models(None if path is None else Path(path))
    return _MODELS[key]


def model_version(model: SkeletonModel) -> str:
    """Converter version + a hash of the model's definition.

    Editing one character's skeleton model invalidates that character's
    cached conversions and no others.
    """
    text = repr((model.char, model.variant, model.vertices, model.edges))
    return f"{CONVERTER_VERSION}-{hashlib.sha1(text.encode()).hexdigest()[:10]}"


def convert_outline(outline, char: str, variants: tuple[SkeletonModel, ...], lsb: float = 0.0, guides=None) -> list:
    """Conversions (with debug data) of one outline into every variant.

    ``guides``: a user's corrections as geometry (:mod:`.corrections` builds
    them; use :func:`.corrections.convert_corrected`)."""
    from fontsession.engine.conversion.convert import Conversion

    try:
        polys = polygons(outline)
    except FontsessionError as exc:
        return [Conversion(GlyphModel(char, m.variant, False, str(exc)), m) for m in variants]
    return convert_polygons(polys, char, variants, advance=outline.advance, lsb=lsb, guides=guides)


def convert_char(font, char: str, variants: tuple[SkeletonModel, ...]) -> list:
    """Conversions (with debug data) of one character of an open font."""
    from fontsession.engine.conversion.convert import Conversion

    try:
        outline = font.outline(char)
        _, lsb = font.glyph_metrics(char)
    except FontsessionError as exc:
        return [Conversion(GlyphModel(char, m.variant, False, str(exc)), m) for m in variants]
    return convert_outline(outline, char, variants, lsb)


#: How many fonts :func:`_open_font` keeps open per thread.
_OPEN_FONTS_MAX = 4
_OPENED = threading.local()


def _open_fonts() -> OrderedDict[str, FontSource]:
    """The fonts :func:`_open_font` opened lately in this thread, by path,
    most recent last (one per thread: a font is never shared by threads)."""
    fonts = getattr(_OPENED, "fonts", None)
    if fonts is None:
        fonts = _OPENED.fonts = OrderedDict()
    return fonts


def _open_font(path: str) -> FontSource:
    """``open_font(path)``, reusing the font this thread opened last time
    while the file's content (sha256) is the same.

    The template database hands each worker a few characters of a font at a
    time, so a worker converts one font in many calls; parsing the font
    (decoding a WOFF2) for every call would cost more than some conversions.
    """
    fonts = _open_fonts()
    key = str(path)
    font = fonts.get(key)
    if font is not None:
        try:
            same = file_sha256(key) == font.sha256
        except OSError:
            same = False
        if same:
            fonts.move_to_end(key)
            return font
        del fonts[key]
    font = open_font(path)
    fonts[key] = font
    while len(fonts) > _OPEN_FONTS_MAX:
        fonts.popitem(last=False)
    return font


def _subsets(font: FontSource, ext: tuple[str, ...]) -> list:
    """The font's other subsets ``ext`` (:func:`~fontsession.engine.glyphs.extended.subset_source`),
    opened once per thread while ``font`` is the same."""
    from fontsession.engine.glyphs.extended import subset_source

    cache = getattr(_OPENED, "subsets", None)
    if cache is None:
        cache = _OPENED.subsets = OrderedDict()
    key = (font.sha256, *ext)
    if key not in cache:
        cache[key] = [s for s in (subset_source(p, font) for p in ext) if s is not None]
        while len(cache) > _OPEN_FONTS_MAX:
            cache.popitem(last=False)
    return cache[key]


def convert_font(path: str, chars: str, done=None, ext: tuple[str, ...] = ()) -> list[tuple[str, list[GlyphModel]]]:
    """Worker entry point: every variant of every char of one font file.

    A char the file does not map is converted from the first of its other
    subsets ``ext`` (the latin-ext file of a Fontsource template) that draws it,
    in the file's cap-height units: the same design, cut into several files.
    ``done(k)``, if given, is called after each char with how many of
    ``chars`` are done so far (a worker's progress, see the template database)."""
    font = _open_font(path)
    table = models()
    out = []
    for k, ch in enumerate(chars, 1):
        variants = table.get(ch, ())
        if variants:
            src = font
            if ext and not font.has(ch):
                src = next((s for s in _subsets(font, tuple(ext)) if s.has(ch)), font)
            out.append((ch, [c.model for c in convert_char(src, ch, variants)]))
        if done is not None:
            done(k)
    return out


def font_extras(path: str, ext: tuple[str, ...] = ()) -> tuple[tuple[float, float, float, float], dict]:
    """Worker entry point: what the template database keeps of one font file
    besides its conversions.

    ``(metrics, facts)``: the vertical metrics (ascender, descender,
    x-height, cap height) in cap-height units, and the font's facts
    (:func:`~fontsession.engine.glyphs.extended.template_facts` for
    :data:`OUTPUT_CHARSET` plus the borrowed outlines, with those of its
    other subsets ``ext``: its latin-ext file), ``{}`` when they
    cannot be read (a template without readable extras still blends its
    glyphs).

    A worker job like :func:`convert_font`'s, so that this per-font reading
    (about 0.1 s a font) runs in the pool beside the conversions instead of
    serially after them, and reads the font that worker already opened
    (:func:`_open_font`) rather than decoding the file (a WOFF2) again.
    """
    src = _open_font(path)
    cap = src.cap_height
    metrics = (src.ascender / cap, src.descender / cap, src.x_height / cap, 1.0)
    try:
        borrowed = borrowed_chars(OUTPUT_CHARSET, models())
        # the subsets this worker opens to convert the font's Latin Extended-A, opened once
        subsets = [decoded_sfnt(s) for s in _subsets(src, tuple(ext))] if ext else []
        subsets = subsets if subsets and all(s is not None for s in subsets) else ext
        facts = template_facts(path, OUTPUT_CHARSET, cap, decoded_sfnt(src), subsets, borrowed, src.x_height / cap)
        facts["outlines"] = {**borrowed_outlines(src, borrowed), **facts.get("outlines", {})}
    except Exception:
        facts = {}
    return metrics, facts
