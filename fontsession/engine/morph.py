"""The morphable font model (paper §4.3, eq. 1 and 2).

A :class:`TemplateSet` stacks the compatible models of every (character,
variant) of the template database so that a blend is one tensor contraction:

    S = Σi ωSi · Skin(fi)        T = Σi ωTi · Skeleton(fi)

Weights are over *all* templates (non-negative, summing to one).  A template
that has no compatible model of the variant being blended contributes the
mean of those that do — a neutral filler that keeps every blend linear in the
weights (so estimation stays a least-squares problem) and that disappears
when the weights are renormalised over the templates that have the variant,
which is what synthesis does.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .convert import GlyphModel


@dataclass
class VariantStack:
    """All compatible template models of one (char, variant)."""

    char: str
    variant: str
    members: np.ndarray        # (k,) template indices that have this variant
    skins: np.ndarray          # (k, N, 2)
    skeletons: np.ndarray      # (k, V, 2)
    advances: np.ndarray       # (k,)
    n_templates: int

    def full(self, what: str) -> np.ndarray:
        """(n_templates, ...) array with the filler mean for templates lacking it."""
        arr = getattr(self, what)
        out = np.empty((self.n_templates,) + arr.shape[1:])
        out[:] = arr.mean(axis=0)
        out[self.members] = arr
        return out


@dataclass
class TemplateSet:
    """The template database as arrays, ready for blending."""

    ids: list[str]
    stacks: dict[tuple[str, str], VariantStack]
    metrics: np.ndarray                      # (n, 4): ascender, descender, x-height, cap height (cap units)
    tags: list[tuple[str, ...]] = field(default_factory=list)

    @property
    def n(self) -> int:
        return len(self.ids)

    def variants(self, char: str) -> list[VariantStack]:
        return [s for (c, _), s in self.stacks.items() if c == char]

    def stack(self, char: str, variant: str) -> VariantStack | None:
        return self.stacks.get((char, variant))

    def chars(self) -> list[str]:
        seen: dict[str, None] = {}
        for c, _ in self.stacks:
            seen.setdefault(c, None)
        return list(seen)

    def without(self, template_id: str) -> "TemplateSet":
        """The same database with one template left out (leave-one-out benchmarks)."""
        keep = [i for i, t in enumerate(self.ids) if t != template_id]
        remap = -np.ones(self.n, dtype=np.int64)
        remap[keep] = np.arange(len(keep))
        stacks = {}
        for key, s in self.stacks.items():
            sel = np.flatnonzero(remap[s.members] >= 0)
            if len(sel) == 0:
                continue
            stacks[key] = VariantStack(s.char, s.variant, remap[s.members[sel]], s.skins[sel],
                                       s.skeletons[sel], s.advances[sel], len(keep))
        tags = [self.tags[i] for i in keep] if self.tags else []
        return TemplateSet([self.ids[i] for i in keep], stacks, self.metrics[keep], tags)

    def pick_variant(self, char: str, weights: np.ndarray) -> VariantStack | None:
        """The variant carrying the most weight among the templates that have it."""
        best, best_w = None, -1.0
        for s in self.variants(char):
            w = float(weights[s.members].sum())
            if w > best_w + 1e-12:
                best, best_w = s, w
        return best


def build_template_set(
    ids: list[str],
    glyphs: dict[tuple[str, str], list[GlyphModel]],
    metrics: dict[str, tuple[float, float, float, float]],
    tags: dict[str, tuple[str, ...]] | None = None,
) -> TemplateSet:
    """Stack every compatible variant model; each template keeps its best variant only.

    A template glyph can fit several variants (a double-storey ``a`` may also
    pass as single-storey with a spur); it is blended only as the variant
    the converter judged best, so that templates are never counted twice.
    """
    index = {t: i for i, t in enumerate(ids)}
    buckets: dict[tuple[str, str], list[tuple[int, GlyphModel]]] = {}
    for (tid, ch), gms in glyphs.items():
        if tid not in index:
            continue
        ok = [g for g in gms if g.compatible]
        if not ok:
            continue
        g = min(ok, key=lambda m: m.cost)
        buckets.setdefault((ch, g.variant), []).append((index[tid], g))
    stacks = {}
    for key in sorted(buckets):
        items = sorted(buckets[key], key=lambda x: x[0])
        stacks[key] = VariantStack(
            key[0], key[1],
            np.array([i for i, _ in items], dtype=np.int64),
            np.stack([g.skin for _, g in items]),
            np.stack([g.skeleton for _, g in items]),
            np.array([g.advance for _, g in items]),
            len(ids),
        )
    m = np.array([metrics[t] for t in ids], dtype=np.float64).reshape(len(ids), 4)
    return TemplateSet(list(ids), stacks, m, [tuple((tags or {}).get(t, ())) for t in ids])


def renormalised(weights: np.ndarray, members: np.ndarray) -> np.ndarray:
    """Weights restricted to ``members`` and summing to one (uniform if all zero)."""
    w = np.asarray(weights, dtype=np.float64)[members]
    total = w.sum()
    if total <= 1e-12:
        return np.full(len(members), 1.0 / len(members))
    return w / total


def blend_skin(stack: VariantStack, weights: np.ndarray) -> np.ndarray:
    """Eq. 1 over the templates that have this variant (weights renormalised)."""
    return np.tensordot(renormalised(weights, stack.members), stack.skins, axes=1)


def blend_skeleton(stack: VariantStack, weights: np.ndarray) -> np.ndarray:
    """Eq. 2 over the templates that have this variant (weights renormalised)."""
    return np.tensordot(renormalised(weights, stack.members), stack.skeletons, axes=1)


def blend_advance(stack: VariantStack, weights: np.ndarray) -> float:
    return float(renormalised(weights, stack.members) @ stack.advances)
