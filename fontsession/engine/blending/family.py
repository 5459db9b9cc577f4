"""A family from one blend: which font stands for each template in the Bold, the Italic and the
Bold Italic, and how far the styles a template's family lacks are made up (issue 23).

The weights of a revision are over the templates.  Most templates belong to a family that has
a bold and an italic (``catalog.toml``'s ``companion = true`` entries): the same weights on those
members describe the bold and the italic of the blended style.  For each template and each
companion style, :func:`counterpart` picks the family member that stands for it and says what
that member lacks:

* ``bolder`` — the share of a bold's weight step (:data:`BOLD_STEP` of ``usWeightClass``) the
  member is short of: 0 for a true bold, 1 for a family without one (its own weight, emboldened);
* ``slant`` — 1 when the style is italic and the member upright (a family without an italic:
  slanted).

:func:`companion_weights` moves the weights onto the members and turns what they lack into the
existing global adjustments, as shares of the weight: the blend is emboldened by
``Σ wᵢ·bolderᵢ`` times the mean offset the families that have bolds show (:func:`stroke_offset`
of their regular against their bold), and slanted by ``Σ wᵢ·slantᵢ`` times the mean slope of the
italics.  An offset of the blend by a share of the amount is the blend of the members offset by
the whole amount, to first order, and keeps the blend one glyph (a per-member offset would need
a buffer of every member before blending, which breaks the point correspondence).

Pure: fonts come in as catalog entries, outlines as polygons.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from fontsession.engine.glyphs.catalog import TemplateFont

__all__ = [
    "BOLD_STEP",
    "STYLES",
    "Counterpart",
    "companion_weights",
    "counterpart",
    "counterparts",
    "stroke_offset",
]

#: The companions, by style name: (bold, italic).
STYLES: dict[str, tuple[bool, bool]] = {
    "Regular": (False, False),
    "Bold": (True, False),
    "Italic": (False, True),
    "Bold Italic": (True, True),
}

#: How much heavier a bold is than its regular, in usWeightClass (400 → 700).
BOLD_STEP = 300

#: An italic member is worth this much more than a member of the right weight: a weight can be
#: made up by an offset, an italic's own forms (a single-storey ``a``, an ``f`` with a tail) not.
ITALIC_FIRST = 1.5


@dataclass(frozen=True)
class Counterpart:
    """The font that stands for a template in one companion style, and what it lacks."""

    template: str
    member: str
    bolder: float  # share of BOLD_STEP still to be made up by emboldening (0 … 1)
    slant: float  # 1: an upright member standing in an italic style


def counterpart(template: TemplateFont, family: Iterable[TemplateFont], bold: bool, italic: bool) -> Counterpart:
    """The member of ``template``'s family (``family``: every font of it, the template
    included) standing for it in the style (``bold``, ``italic``).

    The style wanted is the template's weight plus :data:`BOLD_STEP` when ``bold``, italic when
    ``italic`` or when the template itself is italic.  Candidates are the members of that style
    or upright, of the template's weight up to the weight wanted; the one lacking least (an
    italic counting :data:`ITALIC_FIRST` times a whole weight step) wins, the template itself
    when nothing else does."""
    want_weight = min(1000, template.weight + (BOLD_STEP if bold else 0))
    want_italic = italic or template.style == "italic"
    best: tuple[float, int, Counterpart] | None = None
    for f in family:
        if f.family != template.family:
            continue
        if f.style == "italic" and not want_italic:
            continue
        if template.style == "italic" and f.style != "italic":
            continue  # an italic template's companions stay italic
        if not template.weight <= f.weight <= want_weight:
            continue
        bolder = (want_weight - f.weight) / BOLD_STEP if bold else 0.0
        slant = 1.0 if (want_italic and f.style != "italic") else 0.0
        if not bold and f.weight != template.weight:
            continue
        cost = bolder + ITALIC_FIRST * slant
        tie = 0 if f.id == template.id else 1  # the template itself first among equals
        cand = Counterpart(template.id, f.id, float(bolder), slant)
        if best is None or (cost, tie) < (best[0], best[1]):
            best = (cost, tie, cand)
    if best is None:
        return Counterpart(template.id, template.id, 1.0 if bold else 0.0, 1.0 if want_italic else 0.0)
    return best[2]


def counterparts(
    templates: Sequence[TemplateFont], fonts: Sequence[TemplateFont], bold: bool, italic: bool
) -> dict[str, Counterpart]:
    """:func:`counterpart` of every template, among ``fonts`` (templates and companions)."""
    by_family: dict[str, list[TemplateFont]] = {}
    for f in fonts:
        by_family.setdefault(f.family, []).append(f)
    return {t.id: counterpart(t, by_family.get(t.family, [t]), bold, italic) for t in templates}


def companion_weights(
    ids: Sequence[str],
    weights: np.ndarray,
    parts: Mapping[str, Counterpart],
    members: Sequence[str],
) -> tuple[np.ndarray, float, float]:
    """``weights`` (over the templates ``ids``) moved onto ``members`` (each template's weight to
    its counterpart's member; several templates may share one), with the shares of the weight
    still to be emboldened and slanted: ``(member weights, bolder share, slant share)``."""
    index = {m: j for j, m in enumerate(members)}
    out = np.zeros(len(members))
    bolder = slant = 0.0
    w = np.asarray(weights, dtype=np.float64)
    for i, tid in enumerate(ids):
        if w[i] <= 0:
            continue
        part = parts[tid]
        out[index[part.member]] += w[i]
        bolder += w[i] * part.bolder
        slant += w[i] * part.slant
    total = float(w[w > 0].sum())
    if total <= 0:
        return out, 0.0, 0.0
    return out / total, bolder / total, slant / total


def area_perimeter(polys: Iterable[np.ndarray]) -> tuple[float, float]:
    """Filled area (outer contours counter-clockwise, holes clockwise) and total length of the
    contours of a glyph."""
    area = length = 0.0
    for p in polys:
        p = np.asarray(p, dtype=np.float64)
        if len(p) < 3:
            continue
        x, y = p[:, 0], p[:, 1]
        area += 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
        length += float(np.linalg.norm(np.diff(p, axis=0, append=p[:1]), axis=1).sum())
    return area, length


def stroke_offset(
    regular: Mapping[str, Sequence[np.ndarray]], bold: Mapping[str, Sequence[np.ndarray]]
) -> float | None:
    """How far a bold's outlines lie outside its regular's, in their units: over the glyphs both
    have, the difference of their mean half stroke width (area over perimeter — an offset by d
    adds d to it, to first order), the median over the glyphs; None without a glyph in common."""
    diffs = []
    for ch, polys in regular.items():
        other = bold.get(ch)
        if other is None:
            continue
        a0, p0 = area_perimeter(polys)
        a1, p1 = area_perimeter(other)
        if p0 > 0 and p1 > 0 and a0 > 0 and a1 > 0:
            diffs.append(a1 / p1 - a0 / p0)
    return float(np.median(diffs)) if diffs else None


def slope(angle_degrees: float) -> float:
    """The shear ``x += s·y`` of an italic angle (post.italicAngle: negative leans right)."""
    return math.tan(math.radians(-float(angle_degrees)))


def angle(shear: float) -> float:
    """The italic angle (degrees, post.italicAngle's sign) of a shear ``x += s·y``."""
    return round(-math.degrees(math.atan(float(shear))), 2)
