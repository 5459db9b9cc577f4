"""What the synthesizer hands over to be written as a font: every glyph as a
:class:`GlyphShape` (dense closed polygons in font units, or an outline kept as
given, or components), and the font around them as a :class:`FontSpec` (names,
vertical metrics, kerning).  :mod:`.export` writes it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class GlyphShape:
    """One generated glyph."""

    #: The character, a single code point.
    char: str
    #: Closed polygons in font units, y up, without repeated closing points;
    #: any orientation, may overlap or self-intersect slightly.
    contours: tuple[np.ndarray, ...]
    #: Advance width in font units.
    advance: float
    #: Optional bool mask per contour: points that must stay sharp corners.
    corners: tuple[np.ndarray, ...] | None = None
    #: Optional outline to use as it is instead of fitting ``contours``:
    #: pen calls (RecordingPen value) in font units — an example character,
    #: which the font keeps exactly as the user gave it.
    outline: tuple | None = None
    #: Optional components instead of an outline: ``(char, dx, dy)`` per
    #: component, each an other glyph of the spec shifted by (dx, dy) font
    #: units — an accented letter as its base letter and its mark.  TTF and
    #: UFO keep them as components; CFF, which has none, draws them out.
    components: tuple[tuple[str, float, float], ...] | None = None


@dataclass(frozen=True)
class FontSpec:
    """Everything :func:`~.export.write_font` needs."""

    #: Family name, e.g. ``"Fontsession Sans"``.
    family: str
    #: Style name; ``Regular``, ``Bold``, ``Italic`` and ``Bold Italic`` are
    #: style-linked, any other goes to the typographic (16/17) names.
    style: str = "Regular"
    units_per_em: int = 1000
    ascender: int = 800
    descender: int = -200
    cap_height: int = 700
    x_height: int = 500
    #: The glyphs, one per character.
    glyphs: tuple[GlyphShape, ...] = ()
    #: Font revision, ``"major.minor"`` (head.fontRevision, name ID 5).
    version: str = "1.000"
    #: Curve fitting tolerance in font units.
    tolerance: float = 1.0
    #: The session revision the font was exported from, if any: named in
    #: the version string (name ID 5) and the unique identifier (name ID 3).
    revision: int | None = None
    #: OS/2 usWeightClass (1–1000); None: from the style name.
    weight_class: int | None = None
    #: OS/2 usWidthClass (1–9).
    width_class: int = 5
    #: post.italicAngle in degrees, counter-clockwise (an italic leans right:
    #: negative); also sets the hhea caret slope.
    italic_angle: float = 0.0
    #: Kerning pairs ``(left char, right char, value in font units)``,
    #: written as a GPOS ``kern`` feature (class kerning where rows agree).
    kerning: tuple[tuple[str, str, float], ...] = ()
    #: Write the typographic family and subfamily (name IDs 16, 17) even for a style-linked
    #: style: a family's members (:mod:`fontsession.family`) name their family there too.
    typographic: bool = False
    #: Letters kerned as another letter (``Ł`` as ``L``): ``(char, base, as left, as right)``;
    #: the export puts each into its base's kerning classes — its left class where ``as left``
    #: (the letter kerns as the left glyph of a pair as its base does), its right class where
    #: ``as right`` — rather than writing every pair out.
    kern_as: tuple[tuple[str, str, bool, bool], ...] = ()
    #: Mark attachment (:mod:`.marks`), written as GPOS ``mark``/``mkmk`` features:
    #: ``(combining char, class, x, y)`` per mark, ``(char, class, x, y)`` per base
    #: letter, and ``(combining char, class, x, y)`` where a mark takes the next one.
    marks: tuple[tuple[str, str, float, float], ...] = ()
    bases: tuple[tuple[str, str, float, float], ...] = ()
    mark_bases: tuple[tuple[str, str, float, float], ...] = ()
