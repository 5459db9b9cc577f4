"""The examples' own stroke ends on every glyph (paper §5.1's main features, carried across characters).

A blend of the templates averages their serifs, slabs and brackets away: the example's feet
come out as the mean of the templates' feet.  Yet the example says what its stroke ends look
like.  What the blend misses there — the example's skin at a stroke end minus the estimated
blend's — is carried to every generated glyph's stroke end of the same *kind*, scaled to the
stroke it ends, before the skin is transferred onto its skeleton.

Stroke ends correspond across characters by kind (:func:`end_kind`), read from each skeleton
model's priors (``templates/skeletons.toml``), so that a new model needs no table of its own:

* ``foot`` — the end of a stroke that runs more up than across (by the priors of its two
  vertices), on the baseline (prior y < 0.15): the feet of ``A H K M N R X``, ``h i k l m n r``;
* ``head`` — at the cap height or the ascender (y > 0.85): ``H I K …``, ``b d h k l``;
* ``xhead`` — a lowercase stroke end near the x-height (0.55 ≤ y ≤ 0.85): ``i j m n p r u v …``;
* ``tail`` — below the baseline (y < −0.1): ``p q``.

Other stroke ends (the open ends of ``c e s a f``, the arms of ``E F T r``, the tail of a
tailed ``l``) stay the blend's: they do not read as one feature across letters.

A stroke end is the skin of a terminal vertex (its *cap*, :data:`~.correspondence.N_CAP`
points from one side of the stroke around the end to the other, on the outer contour, so
every cap runs the same way).  The residual is taken in the glyph's own axes (serifs are
horizontal whatever the stroke's direction), divided by the stroke's width there (the
distance between the cap's two ends), and with the straight line between its two ends taken
out, so that it changes the shape of the end and never where it meets the stroke's sides.
Where several examples have an end of a kind, their residuals are averaged; a lowercase
glyph takes its case's examples when there are any, and so does a capital.  Without an
example of a kind, the blend decides as before.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fontsession.engine.conversion.correspondence import N_CAP, layout
from fontsession.engine.conversion.skeleton_model import SkeletonModel

FOOT_BELOW = 0.15
HEAD_ABOVE = 0.85
XHEAD_ABOVE = 0.55
TAIL_BELOW = -0.1
#: Cap units per unit of a prior's u (across the ink box): about a regular roman's ink width.
U_WIDTH = 0.7
#: How much of the examples' residual a glyph takes (1: all of it).
SHARE = 1.0


def end_kind(model: SkeletonModel, v: int) -> str | None:
    """The kind of stroke end vertex ``v`` of ``model`` is, or None (not a stroke end of a kind):
    the end of a stroke that runs more up than across, by its height."""
    if model.degree(v) != 1:
        return None
    (e,) = model.incident(v)
    (u0, y), (u1, y1) = model.vertices[v].prior, model.vertices[model.other(e, v)].prior
    if abs(y1 - y) < U_WIDTH * abs(u1 - u0):
        return None  # an open end of a stroke that runs across: c e s, the arm of r
    if y < TAIL_BELOW:
        return "tail"
    if y < FOOT_BELOW:
        return "foot"
    if y > HEAD_ABOVE:
        return "head"
    if y >= XHEAD_ABOVE and model.char.islower():
        return "xhead"
    return None


def _caps(model: SkeletonModel):
    """(vertex, kind, slice of the skin) of every stroke end of a kind."""
    out = []
    for el, sl in layout(model).element_slices():
        if el.kind == "corner" and el.count == N_CAP:
            kind = end_kind(model, el.vertex)
            if kind is not None:
                out.append((el.vertex, kind, sl))
    return out


#: Points (of :data:`N_CAP`) over which a residual is smoothed: two caps' samples are spread
#: along their arcs differently, and a residual taken point by point is ragged.
SMOOTH = 2.0


def _smooth(r: np.ndarray, sigma: float = SMOOTH) -> np.ndarray:
    """Gaussian smoothing along the cap, its two ends held at zero (mirrored as odd)."""
    if sigma <= 0:
        return r
    k = np.arange(-int(3 * sigma), int(3 * sigma) + 1)
    g = np.exp(-0.5 * (k / sigma) ** 2)
    g /= g.sum()
    n = len(r)
    pad = len(k) // 2
    ext = np.concatenate([-r[pad:0:-1], r, -r[-2 : -pad - 2 : -1]])
    out = np.stack([np.convolve(ext[:, d], g, mode="valid") for d in range(r.shape[1])], axis=1)
    out[0] = out[-1] = 0.0
    return out[:n]


def _shape(cap: np.ndarray) -> tuple[np.ndarray, float]:
    """A cap's points less the line between its ends, and the stroke's width there."""
    width = float(np.linalg.norm(cap[-1] - cap[0]))
    t = np.linspace(0.0, 1.0, len(cap))[:, None]
    return cap - ((1.0 - t) * cap[0] + t * cap[-1]), width


@dataclass
class EndFeatures:
    """The examples' residuals by (kind, case): (N_CAP, 2) arrays in units of stroke width."""

    residuals: dict[tuple[str, bool], list[np.ndarray]] = field(default_factory=dict)

    def __bool__(self) -> bool:
        return bool(self.residuals)

    def add(self, kind: str, lower: bool, residual: np.ndarray) -> None:
        self.residuals.setdefault((kind, lower), []).append(residual)

    def residual(self, kind: str, lower: bool) -> np.ndarray | None:
        got = self.residuals.get((kind, lower)) or self.residuals.get((kind, not lower))
        return None if not got else np.mean(got, axis=0)

    def apply(self, model: SkeletonModel, skin: np.ndarray, share: float = SHARE) -> np.ndarray:
        """``skin`` (in ``model``'s layout) with the examples' stroke ends carried onto its own."""
        if not self or share <= 0:
            return skin
        out = skin
        for _, kind, sl in _caps(model):
            r = self.residual(kind, model.char.islower())
            if r is None:
                continue
            _, width = _shape(skin[sl])
            if width <= 1e-6:
                continue
            if out is skin:
                out = skin.copy()
            out[sl] = skin[sl] + share * width * r
        return out


def end_features(examples, models: list[SkeletonModel], blended: list[np.ndarray]) -> EndFeatures:
    """What the blend misses at every example's stroke ends.

    ``examples`` are the examples' :class:`~.convert.GlyphModel`; ``blended`` each one's skin
    as the estimate rebuilds it (the blend with the global adjustments), in the same layout."""
    out = EndFeatures()
    for ex, model, fit in zip(examples, models, blended, strict=True):
        for _, kind, sl in _caps(model):
            own, width = _shape(ex.skin[sl])
            theirs, _ = _shape(fit[sl])
            if width > 1e-6:
                out.add(kind, model.char.islower(), _smooth((own - theirs) / width))
    return out
