"""Generated glyphs as real font files: OTF, TTF and UFO (DESIGN.md §2.6, §7).

The synthesizer hands over every glyph as dense closed polygons in font units
(:class:`~.spec.GlyphShape`); a :class:`~.spec.FontSpec` adds names and
vertical metrics.  :func:`write_font` writes the font, choosing the format by
extension:

``.otf``
    CFF outlines, cubic, outer contours counter-clockwise;
``.ttf``
    ``glyf`` outlines, quadratic (fontTools' cu2qu, ``max_err`` 1 unit),
    outer contours clockwise as TrueType expects;
``.ufo``
    a ufoLib2 source directory, cubic, counter-clockwise.

What goes into them has a module each: the outlines (:mod:`.outlines`, shared
by all three formats), the glyph set and the binary font (:mod:`.fontbuild`),
the names (:mod:`.names`), the metrics (:mod:`.metrics`) and the kerning
(:mod:`.kerning`).  The module imports neither the store nor the TUI.
"""

from __future__ import annotations

from pathlib import Path

from fontsession.engine.output.curves import draw_contours
from fontsession.engine.output.fontbuild import Built, build_font, build_ttfont, fixed_pitch, glyph_name
from fontsession.engine.output.kerning import KERN_CLASS_TOLERANCE, kern_feature
from fontsession.engine.output.names import VENDOR_ID
from fontsession.engine.output.outlines import build_outlines
from fontsession.engine.output.spec import FontSpec, GlyphShape
from fontsession.errors import FontsessionError

# Only FORMATS, write_font and write_fonts live here; the rest live in the
# modules above and are named here for the code that imports them from here.
__all__ = [
    "GlyphShape",
    "FontSpec",
    "build_outlines",
    "write_font",
    "write_fonts",
    "glyph_name",
    "FORMATS",
    "fixed_pitch",
    "kern_feature",
    "KERN_CLASS_TOLERANCE",
]

#: Extensions :func:`write_font` understands.
FORMATS = (".otf", ".ttf", ".ufo")


def _write_ufo(built: Built, path: Path) -> None:
    """``built`` as a UFO source directory at ``path``."""
    import ufoLib2

    m, n = built.metrics, built.names
    font = ufoLib2.Font()
    info = font.info
    info.familyName = n.family
    info.styleName = n.style
    info.unitsPerEm = m["upm"]
    info.ascender = m["ascender"]
    info.descender = m["descender"]
    info.capHeight = m["cap_height"]
    info.xHeight = m["x_height"]
    major, minor = f"{n.revision:.3f}".split(".")
    info.versionMajor, info.versionMinor = int(major), int(minor)
    info.postscriptFontName = n.ps
    info.postscriptFullName = n.full
    info.openTypeNameUniqueID = n.unique
    info.openTypeNameVersion = n.version
    if not n.ribbi:
        info.styleMapFamilyName = f"{n.family} {n.style}"
        info.styleMapStyleName = "italic" if n.italic else "regular"
    info.openTypeOS2VendorID = VENDOR_ID
    info.openTypeOS2Type = []  # fsType 0: installable
    info.openTypeOS2WeightClass = n.weight
    info.openTypeOS2TypoAscender = m["ascender"]
    info.openTypeOS2TypoDescender = m["descender"]
    info.openTypeOS2TypoLineGap = m["typo_gap"]
    info.openTypeOS2WinAscent = m["win_ascent"]
    info.openTypeOS2WinDescent = m["win_descent"]
    info.openTypeOS2Selection = [7]  # USE_TYPO_METRICS
    info.openTypeHheaAscender = m["win_ascent"]
    info.openTypeHheaDescender = -m["win_descent"]
    info.openTypeHheaLineGap = m["hhea_gap"]
    unicodes: dict[str, list[int]] = {}
    for cp, name in built.cmap.items():
        unicodes.setdefault(name, []).append(cp)
    anchors, categories = {}, {}
    if built.spec is not None and built.spec.marks:
        from fontsession.engine.output.marks import mark_feature, mark_glyphs, ufo_anchors

        anchors = ufo_anchors(built.spec, built.cmap)
        marks = mark_glyphs(built.spec, built.cmap)
        categories = {name: "mark" if name in marks else "base" for name in set(built.cmap.values())}
    for name in built.order:
        glyph = font.newGlyph(name)
        glyph.width = built.advances[name]
        glyph.unicodes = sorted(unicodes.get(name, []))
        for anchor, x, y in anchors.get(name, ()):
            glyph.appendAnchor({"name": anchor, "x": x, "y": y})
        if name in built.components:
            pen = glyph.getPen()
            for base, dx, dy in built.components[name]:
                pen.addComponent(base, (1, 0, 0, 1, dx, dy))
        else:
            draw_contours(built.outlines[name], glyph.getPen())
    font.glyphOrder = built.order
    if built.kerning:
        font.features.text = built.kern_feature()
    if categories:  # what ufo2ft makes GDEF of; the feature text below says it too
        font.lib["public.openTypeCategories"] = categories
        font.features.text = (font.features.text or "") + mark_feature(built.spec, built.cmap)
    info.openTypeOS2WidthClass = m["width_class"]
    info.italicAngle = m["italic_angle"]
    if m["fixed_pitch"]:
        info.postscriptIsFixedPitch = True
        info.openTypeOS2Panose = [2, 0, 0, 9, 0, 0, 0, 0, 0, 0]
    font.save(path, overwrite=True)


def write_font(spec: FontSpec, path: str | Path) -> Path:
    """Write ``spec`` as a font; the extension (``.otf``, ``.ttf``, ``.ufo``)
    chooses the format.  Returns the path written."""
    return write_fonts(spec, [path])[0]


def write_fonts(spec: FontSpec, paths) -> list[Path]:
    """Write ``spec`` in several formats (by extension), fitting its curves once."""
    paths = [Path(p) for p in paths]
    for path in paths:
        if path.suffix.lower() not in FORMATS:
            shown = path.suffix.lower() or "no extension"
            raise FontsessionError(f"cannot write a font with {shown!s}; use .otf, .ttf or .ufo", where=str(path))
    built = build_font(spec)
    for path in paths:
        try:
            if path.suffix.lower() == ".ufo":
                _write_ufo(built, path)
            else:
                build_ttfont(built, ttf=path.suffix.lower() == ".ttf").save(str(path))
        except OSError as exc:
            raise FontsessionError(f"cannot write: {exc.strerror or exc}", where=str(path)) from exc
    return paths
