"""The morphable font model (paper §4.3, eq. 1 and 2).

A :class:`TemplateSet` stacks the compatible models of every (character,
variant) of the template database so that a blend is one tensor contraction:

    S = Σi ωSi · Skin(fi)        T = Σi ωTi · Skeleton(fi)

Weights are over *all* templates (non-negative, summing to one).  A template
that has no compatible model of the variant being blended lends its weight to
the template most like it that has one (nearest by the mean distance of their
common glyphs): a blend of Roboto Thin and Roboto Black stays regular even for
a letter Black draws differently.  Estimation and synthesis use the same
substitution, so every blend stays linear in the weights.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fontsession.engine.conversion.convert import GlyphModel


@dataclass
class VariantStack:
    """All compatible template models of one (char, variant)."""

    char: str
    variant: str
    members: np.ndarray  # (k,) template indices that have this variant
    skins: np.ndarray  # (k, N, 2)
    skeletons: np.ndarray  # (k, V, 2)
    advances: np.ndarray  # (k,)
    n_templates: int
    substitute: np.ndarray | None = None  # (n_templates,) index into members
    #: what the members are, whatever the weights (:mod:`~fontsession.engine.blending.stack_facts`)
    facts: dict = field(default_factory=dict, repr=False, compare=False)

    def full(self, what: str) -> np.ndarray:
        """(n_templates, ...) array: a template lacking this variant gets its substitute's."""
        arr = getattr(self, what)
        return arr[self.substitutes()]

    def substitutes(self) -> np.ndarray:
        if self.substitute is None:
            sub = np.zeros(self.n_templates, dtype=np.int64)
            sub[self.members] = np.arange(len(self.members))
            return sub
        return self.substitute

    def member_weights(self, weights: np.ndarray) -> np.ndarray:
        """Weights over the members, the others' weight lent to their substitutes."""
        w = np.zeros(len(self.members))
        np.add.at(w, self.substitutes(), np.asarray(weights, dtype=np.float64))
        total = w.sum()
        return w / total if total > 1e-12 else np.full(len(w), 1.0 / len(w))


@dataclass
class TemplateSet:
    """The template database as arrays, ready for blending."""

    ids: list[str]
    stacks: dict[tuple[str, str], VariantStack]
    metrics: np.ndarray  # (n, 4): ascender, descender, x-height, cap height (cap units)
    tags: list[tuple[str, ...]] = field(default_factory=list)
    distances: np.ndarray | None = None  # (n, n) mean squared distance of common glyphs
    italic: np.ndarray | None = None  # (n,) bool: italic templates

    @property
    def n(self) -> int:
        return len(self.ids)

    def variants(self, char: str) -> list[VariantStack]:
        # the keys first: a stored set's stacks are read when first asked for (LazyStacks),
        # so asking for every stack to find one character's would read the whole set
        return [self.stacks[key] for key in self.stacks if key[0] == char]

    def stack(self, char: str, variant: str) -> VariantStack | None:
        return self.stacks.get((char, variant))

    def without(self, *template_ids: str) -> TemplateSet:
        """The same database with these templates left out (leave-one-out benchmarks)."""
        drop = set(template_ids)
        keep = [i for i, t in enumerate(self.ids) if t not in drop]
        remap = -np.ones(self.n, dtype=np.int64)
        remap[keep] = np.arange(len(keep))
        stacks = {}
        for key, s in self.stacks.items():
            sel = np.flatnonzero(remap[s.members] >= 0)
            if len(sel) == 0:
                continue
            stacks[key] = VariantStack(
                s.char, s.variant, remap[s.members[sel]], s.skins[sel], s.skeletons[sel], s.advances[sel], len(keep)
            )
        tags = [self.tags[i] for i in keep] if self.tags else []
        out = TemplateSet(
            [self.ids[i] for i in keep],
            stacks,
            self.metrics[keep],
            tags,
            italic=None if self.italic is None else self.italic[keep],
        )
        assign_substitutes(out, self.distances[np.ix_(keep, keep)] if self.distances is not None else None)
        return out

    def pick_variant(self, char: str, weights: np.ndarray, margin: float | None = None) -> VariantStack | None:
        """The variant of the templates that carry the style.

        The variant carrying the most weight among the templates that have it
        (own weight only) — unless it leads by less than ``margin`` (default
        :data:`VARIANT_MARGIN`) of the total: a close call goes to the variant
        of the heaviest single template, so a variant that only the blend's
        small weights share does not win by a whisker.
        """
        margin = VARIANT_MARGIN if margin is None else margin
        scored = [
            (float(weights[s.members].sum()), float(weights[s.members].max(initial=0.0)), k, s)
            for k, s in enumerate(self.variants(char))
        ]
        if not scored:
            return None
        scored.sort(key=lambda t: (-t[0], t[2]))
        best = scored[0]
        if len(scored) > 1 and margin > 0:
            total = max(sum(t[0] for t in scored), 1e-12)
            close = [t for t in scored if best[0] - t[0] < margin * total]
            best = max(close, key=lambda t: (t[1], -t[2]))
        return best[3]


#: A variant must lead by this share of the weight to beat the variant of the heaviest template.
VARIANT_MARGIN = 0.0


def build_template_set(
    ids: list[str],
    glyphs: dict[tuple[str, str], list[GlyphModel]],
    metrics: dict[str, tuple[float, float, float, float]],
    tags: dict[str, tuple[str, ...]] | None = None,
    italic: dict[str, bool] | None = None,
) -> TemplateSet:
    """Stack every compatible variant model; each template keeps its best variant only.

    A template glyph can fit several variants (a double-storey ``a`` may also
    pass as single-storey with a spur); it is blended only as the variant
    the converter judged best, so that templates are never counted twice —
    unless that conversion runs against every other template's of its
    variant (:func:`_contrary`).
    """
    index = {t: i for i, t in enumerate(ids)}
    rejected: set[tuple[str, str, str]] = set()  # (template, char, variant) that runs against the rest
    for _ in range(3):  # a fallback variant is checked in its own bucket too (twice more at most)
        buckets: dict[tuple[str, str], list[tuple[int, GlyphModel]]] = {}
        for (tid, ch), gms in glyphs.items():
            if tid not in index:
                continue
            ok = [g for g in gms if g.compatible and (tid, ch, g.variant) not in rejected]
            if not ok:
                continue
            g = min(ok, key=lambda m: m.cost)
            buckets.setdefault((ch, g.variant), []).append((index[tid], g))
        found = {(ids[buckets[key][j][0]], *key) for key in buckets for j in _contrary(key, buckets[key])}
        if not found:
            break
        rejected |= found
    stacks = {}
    for key in sorted(buckets):
        items = sorted(buckets[key], key=lambda x: x[0])
        stacks[key] = VariantStack(
            key[0],
            key[1],
            np.array([i for i, _ in items], dtype=np.int64),
            np.stack([g.skin for _, g in items]),
            np.stack([g.skeleton for _, g in items]),
            np.array([g.advance for _, g in items]),
            len(ids),
        )
    m = np.array([metrics[t] for t in ids], dtype=np.float64).reshape(len(ids), 4)
    ts = TemplateSet(
        list(ids),
        stacks,
        m,
        [tuple((tags or {}).get(t, ())) for t in ids],
        italic=np.array([bool((italic or {}).get(t, False)) for t in ids], dtype=bool),
    )
    assign_substitutes(ts, template_distances(ts))
    return ts


#: A template's skeleton edge shorter than this (cap heights) has no direction to disagree about.
MIN_EDGE = 0.05


def _contrary(key: tuple[str, str], items: list[tuple[int, GlyphModel]]) -> list[int]:
    """Which of a (char, variant)'s conversions run against all the others: some edge of the
    skeleton points the opposite way to the templates' median direction of it.

    Such a conversion fitted the model with its vertices misplaced — Libre
    Baskerville's crossed ``w`` with its bottom-left vertex at the top — or
    draws a stroke the other way round (a ‘ whose tail turns back); blended
    point by point with the others, it folds the glyph.  Leaving it out, the
    template blends its next best variant, or lends its weight as one that
    lacks the character does."""
    if len(items) < 3:
        return []
    from fontsession.engine.conversion.templates import models

    model = next((m for m in models().get(key[0], ()) if m.variant == key[1]), None)
    if model is None or not model.edges:
        return []
    e = np.array(model.edges)
    sk = np.stack([g.skeleton for _, g in items])
    d = sk[:, e[:, 1]] - sk[:, e[:, 0]]
    length = np.linalg.norm(d, axis=2)
    u = d / np.maximum(length, 1e-12)[..., None]
    med = np.median(u, axis=0)
    med /= np.maximum(np.linalg.norm(med, axis=1), 1e-12)[:, None]
    against = ((u * med[None]).sum(axis=2) < 0.0) & (length > MIN_EDGE)
    return [int(j) for j in np.flatnonzero(against.any(axis=1))]


def template_distances(ts: TemplateSet) -> np.ndarray:
    """Mean squared point distance between every two templates over the glyphs both have.

    Skins are compared centred on their centroids, per (char, variant), over
    letters and digits only (punctuation and accents have too few points to
    tell styles apart, and leave the stand-ins what they were before they
    were modelled); templates with no glyph in common are infinitely far apart.
    """
    n = ts.n
    total = np.zeros((n, n))
    count = np.zeros((n, n))
    for s in _letter_stacks(ts):
        x = s.skins - s.skins.mean(axis=1, keepdims=True)
        x = x.reshape(len(s.members), -1)
        sq = (x * x).sum(axis=1)
        d = (sq[:, None] + sq[None, :] - 2.0 * x @ x.T) / (x.shape[1] / 2)
        idx = np.ix_(s.members, s.members)
        total[idx] += np.maximum(d, 0.0)
        count[idx] += 1
    with np.errstate(invalid="ignore", divide="ignore"):
        shape = np.where(count > 0, total / np.maximum(count, 1), np.inf)
    np.fill_diagonal(shape, 0.0)
    # Stroke weight matters more to a reader than proportions: a thin
    # template is better stood in for by another thin one.
    weight = stroke_weights(ts)
    finite = shape[np.isfinite(shape) & (shape > 0)]
    scale = float(np.median(finite)) if len(finite) else 1.0
    ref = float(np.median(weight)) if len(weight) else 1.0
    dw = (weight[:, None] - weight[None, :]) / max(ref, 1e-9)
    return shape / max(scale, 1e-12) + WEIGHT_DISTANCE * dw**2


#: How much a difference in stroke weight (relative to the median) counts
#: against a difference in shape (relative to the median) when choosing a
#: stand-in template.
WEIGHT_DISTANCE = 4.0


def _letter_stacks(ts: TemplateSet):
    return [s for s in ts.stacks.values() if s.char.isascii() and s.char.isalnum()]


def stroke_weights(ts: TemplateSet) -> np.ndarray:
    """Mean half stroke width (area / perimeter of the skin) of every template."""
    total = np.zeros(ts.n)
    count = np.zeros(ts.n)
    for s in _letter_stacks(ts):
        x, y = s.skins[..., 0], s.skins[..., 1]
        # one polygon per face would be exact; over the whole layout the
        # shoelace sum still adds outer and hole areas with their signs
        area = 0.5 * np.abs(np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1))
        perim = np.linalg.norm(np.diff(s.skins, axis=1), axis=2).sum(axis=1)
        total[s.members] += area / np.maximum(perim, 1e-9)
        count[s.members] += 1
    return total / np.maximum(count, 1)


def assign_substitutes(ts: TemplateSet, distances: np.ndarray | None) -> None:
    """For every stack, the member that stands in for each template lacking the variant."""
    ts.distances = distances
    for s in ts.stacks.values():
        sub = np.zeros(ts.n, dtype=np.int64)
        if distances is None:
            nearest = np.zeros(ts.n, dtype=np.int64)
        else:
            nearest = np.argmin(distances[:, s.members], axis=1)
        sub[:] = nearest
        sub[s.members] = np.arange(len(s.members))
        s.substitute = sub


def blend_skin(stack: VariantStack, weights: np.ndarray) -> np.ndarray:
    """Eq. 1 over the templates that have this variant."""
    return np.tensordot(stack.member_weights(weights), stack.skins, axes=1)


def blend_skeleton(stack: VariantStack, weights: np.ndarray) -> np.ndarray:
    """Eq. 2 over the templates that have this variant."""
    return np.tensordot(stack.member_weights(weights), stack.skeletons, axes=1)


def blend_advance(stack: VariantStack, weights: np.ndarray) -> float:
    return float(stack.member_weights(weights) @ stack.advances)
