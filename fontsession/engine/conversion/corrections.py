"""A user's corrections of a key character's conversion (paper §5.1, §4.3).

The paper lets the user fix what the automatic conversion got wrong: drag a
skeleton vertex where it belongs, and paint a stretch of outline with the
skeleton element it should belong to.  A :class:`Corrections` records both,
independently of the conversion itself, so that a key character edited again
(a point moved, a transform) is re-converted with the user's corrections
kept:

* ``vertices``: pinned vertex positions (name, x, y) in cap-height units.
  The fit takes a pinned position as that vertex's prior, and the vertex
  stays exactly where the user put it.
* ``assignments``: (contour, start, end, element) — the stored outline's
  points ``start``..``end`` of ``contour`` (indexed as
  :func:`~fontsession.engine.glyphs.points.outline_points` lists them,
  walking forward) belong to ``element``, a vertex name or an edge written
  ``from-to`` with the model's vertex names.  Later assignments win.

Element names are per variant: a correction whose names do not all exist
in a variant's model guides only the variants that have them.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from fontsession.engine.conversion.convert import Conversion, Guides
from fontsession.engine.conversion.skeleton_model import SkeletonModel
from fontsession.engine.glyphs.points import contour_polyline, outline_points
from fontsession.errors import GlyphError

__all__ = ["Corrections", "convert_corrected", "element_label", "element_names", "outline_points", "point_owners"]


@dataclass(frozen=True)
class Corrections:
    vertices: tuple[tuple[str, float, float], ...] = ()
    assignments: tuple[tuple[int, int, int, str], ...] = ()

    def __bool__(self) -> bool:
        return bool(self.vertices or self.assignments)

    def pin(self, name: str, x: float, y: float) -> Corrections:
        """The same corrections with ``name`` pinned at (x, y) (replacing an earlier pin)."""
        kept = tuple(v for v in self.vertices if v[0] != name)
        return Corrections(kept + ((name, float(x), float(y)),), self.assignments)

    def assign(self, contour: int, start: int, end: int, element: str) -> Corrections:
        return Corrections(self.vertices, self.assignments + ((int(contour), int(start), int(end), element),))

    def scaled(self, s: float) -> Corrections:
        """The same corrections for the outline scaled by ``s`` about the origin
        (pins move with it; assignments name points, which do not change)."""
        if s == 1.0:
            return self
        return Corrections(tuple((n, x * s, y * s) for n, x, y in self.vertices), self.assignments)

    def to_json(self) -> str:
        return json.dumps(
            {"vertices": [list(v) for v in self.vertices], "assignments": [list(a) for a in self.assignments]}
        )

    @classmethod
    def from_json(cls, text: str | None) -> Corrections:
        if not text:
            return cls()
        d = json.loads(text)
        return cls(
            tuple((str(n), float(x), float(y)) for n, x, y in d.get("vertices", ())),
            tuple((int(c), int(s), int(e), str(el)) for c, s, e, el in d.get("assignments", ())),
        )


def element_names(model: SkeletonModel) -> list[str]:
    """Owner label → name: vertices by name, then edges as ``from-to``."""
    names = [v.name for v in model.vertices]
    names += [f"{model.vertices[a].name}-{model.vertices[b].name}" for a, b in model.edges]
    return names


def element_label(model: SkeletonModel, name: str) -> int:
    """The owner label of a vertex or edge name (an edge also as ``to-from``)."""
    norm = name.replace("–", "-").strip()
    names = element_names(model)
    if norm in names:
        return names.index(norm)
    if "-" in norm:
        a, _, b = norm.partition("-")
        rev = f"{b}-{a}"
        if rev in names:
            return names.index(rev)
    raise GlyphError(
        f"{model.char!r} ({model.variant}) has no skeleton element {name!r}; its elements: {', '.join(names)}"
    )


def guides_for(model: SkeletonModel, outline, corrections: Corrections) -> Guides | None:
    """The corrections as geometry for one variant, or None when they name
    elements this variant does not have."""
    index = {v.name: i for i, v in enumerate(model.vertices)}
    try:
        pins = tuple((index[n], x, y) for n, x, y in corrections.vertices)
        painted = tuple(
            (contour_polyline(outline, c, s, e), element_label(model, el)) for c, s, e, el in corrections.assignments
        )
    except KeyError:
        return None
    except GlyphError as exc:
        if "no skeleton element" in str(exc):
            return None
        raise
    return Guides(pins, painted)


def validate(corrections: Corrections, outline, variants: tuple[SkeletonModel, ...]) -> None:
    """Raise GlyphError (one line) for a correction no variant can honour."""
    counts = [len(p) for p, _ in outline_points(outline)]
    for c, s, e, _el in corrections.assignments:
        if not 0 <= c < len(counts):
            raise GlyphError(f"there is no contour {c} (the outline has {len(counts)})")
        for i in (s, e):
            if not 0 <= i < counts[c]:
                raise GlyphError(f"contour {c} has no point {i} (it has {counts[c]})")
    for m in variants:
        if guides_for(m, outline, corrections) is not None:
            return
    names = {n for n, _, _ in corrections.vertices} | {a[3] for a in corrections.assignments}
    raise GlyphError(f"no skeleton model of {variants[0].char!r} has all of {', '.join(sorted(names))}")


def convert_corrected(
    outline, char: str, variants: tuple[SkeletonModel, ...], corrections: Corrections | None = None, lsb: float = 0.0
) -> list[Conversion]:
    """Like :func:`templates.convert_outline`, honouring the user's corrections."""
    from fontsession.engine.conversion.templates import convert_outline

    if not corrections:
        return convert_outline(outline, char, variants, lsb=lsb)
    validate(corrections, outline, variants)
    by_variant = {}
    for m in variants:
        g = guides_for(m, outline, corrections)
        if g is not None:
            by_variant[m.variant] = g
    convs = convert_outline(outline, char, variants, lsb=lsb, guides=Guides(by_variant=by_variant))
    # A variant the corrections do not speak to must not win over the one
    # the user corrected: keep only the guided ones.
    guided = [c for c in convs if c.model.variant in by_variant]
    return guided or convs


def point_owners(conv: Conversion, outline) -> list[list[str]]:
    """Per contour, per stored point: the element it belongs to ("" if unknown).

    A point takes the owner of the nearest outline segment of the
    conversion's triangulation (the correspondence the canvas colours).
    """
    pts = outline_points(outline)
    seg = conv.segment_labels
    tri = conv.tri
    if seg is None or tri is None:
        return [[""] * len(p) for p, _ in pts]
    from scipy.spatial import cKDTree

    names = element_names(conv.skeleton_model)
    tree = cKDTree(tri.points)
    out = []
    for p, _ in pts:
        if len(p) == 0:
            out.append([])
            continue
        _, idx = tree.query(p)
        out.append([names[int(seg[i])] if 0 <= int(seg[i]) < len(names) else "" for i in np.atleast_1d(idx)])
    return out
