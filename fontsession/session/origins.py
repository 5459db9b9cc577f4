"""How each glyph of a revision's font was made, and the templates that weigh most in it.

Read from the revision's snapshot (:mod:`fontsession.store.snapshot`) and
its weights, the way :func:`fontsession.pipeline.complete_font` made it:

``example``
    a key character, in the font exactly as given (its outline);
``blended``
    generated: the templates of its variant blended with the skin weights
    (:meth:`~fontsession.engine.blending.morph.TemplateSet.pick_variant`
    picks the variant, as synthesis does; the glyph's own weights are that
    variant's member weights), with its excess turning — how many times as
    much its outline turns as its templates' do, weighted
    (:func:`~fontsession.engine.blending.blobs.excess_turning`; beyond
    :data:`~fontsession.engine.blending.blobs.EXCESS_LIMIT` it has a blob).
    The snapshot's points are on a grid of 1/16 unit, and a dense polygon on
    a grid turns at every step (an ``I`` 29 radians where its own 18): its
    outline is measured after Douglas–Peucker at :data:`GRID_TOLERANCE`,
    within 1–4% of the glyph as generated;
``composite``
    made of other glyphs of the font: an accented letter as its base and
    mark, repeated pieces (``"`` ``…``), ``ı`` from ``i``, the lowercase of an
    all-caps font as its capitals;
``borrowed``
    a character neither modelled nor composed: the outline of the heaviest
    template that has it.

The templates of a past revision are today's: after the template database
changed, a blend's weights are read against the templates there are now.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

__all__ = ["KINDS", "GlyphOrigin", "glyph_origins"]

KINDS = ("example", "blended", "composite", "borrowed")

#: Douglas–Peucker tolerance (font units) that takes a snapshot's grid of 1/16 unit out of
#: an outline before its turning is measured (4 grid steps; invisible at any size)
GRID_TOLERANCE = 0.25


@dataclass(frozen=True)
class GlyphOrigin:
    char: str
    kind: str  # one of KINDS
    #: what it is made from, in words ("R from roboto-slab-latin-400-normal.woff2", "a + ´")
    detail: str = ""
    #: the templates that weigh most in it, heaviest first: (template id, weight in the glyph)
    templates: tuple[tuple[str, float], ...] = field(default_factory=tuple)
    #: a blended glyph's turning over its templates' (None: not blended, or not known)
    turning: float | None = None

    @property
    def blob(self) -> bool:
        """Whether it turns more than :data:`~fontsession.engine.blending.blobs.EXCESS_LIMIT`
        times as much as its templates."""
        from ..engine.blending.blobs import EXCESS_LIMIT

        return self.turning is not None and self.turning > EXCESS_LIMIT

    def to_json(self) -> dict:
        return {
            "char": self.char,
            "kind": self.kind,
            "detail": self.detail,
            "templates": [list(t) for t in self.templates],
            "turning": self.turning,
        }


def glyph_origins(spec, weights: dict[str, float], examples: dict[str, str], templates, top: int = 5) -> dict:
    """char → :class:`GlyphOrigin` for every glyph of ``spec`` (a FontSpec).

    ``weights``: the revision's skin weights (template id → weight);
    ``examples``: the usable key characters (char → where it came from);
    ``templates``: the loaded template database (None: blends without their weights).
    """
    from ..engine.blending.blobs import excess_turning
    from ..engine.conversion.templates import modelled_chars, models
    from ..engine.output.curves import simplify_closed_all
    from ..engine.output.typesetting import FALLBACK_MARKS

    by_char = {g.char: g for g in spec.glyphs}
    modelled = set(modelled_chars())
    # every blended glyph's outline off the snapshot's grid, in one Douglas–Peucker run
    blended = [g for g in spec.glyphs if not g.components and g.outline is None and g.char in modelled]
    flat = simplify_closed_all([c for g in blended for c in g.contours], GRID_TOLERANCE)
    simplified, at = {}, 0
    for g in blended:
        simplified[g.char], at = tuple(flat[at : at + len(g.contours)]), at + len(g.contours)
    ts = templates.set if templates is not None else None
    w = np.array([weights.get(t, 0.0) for t in ts.ids]) if ts is not None else np.zeros(0)
    order = [ts.ids[i] for i in np.argsort(-w) if w[i] > 1e-4] + list(ts.ids) if ts is not None else []
    facts = templates.facts if templates is not None else {}
    out: dict[str, GlyphOrigin] = {}

    def blend_of(ch: str) -> GlyphOrigin:
        if ts is None:
            return GlyphOrigin(ch, "blended")
        stack = ts.pick_variant(ch, w)
        if stack is None:
            return GlyphOrigin(ch, "blended")
        mw = stack.member_weights(w)
        best = np.argsort(-mw)[:top]
        heaviest = tuple((ts.ids[int(stack.members[k])], float(mw[k])) for k in best if mw[k] > 1e-4)
        glyph = SimpleNamespace(char=ch, variant=stack.variant, contours=simplified[ch])
        x = excess_turning(ts, models(), glyph, w)
        return GlyphOrigin(ch, "blended", "", heaviest, x if x is not None and np.isfinite(x) else None)

    def lender(ch: str) -> str | None:
        for tid in order:
            try:
                chars = (facts.get(tid) or {}).get("chars", ch)
            except Exception:  # a template whose facts cannot be read lends nothing
                continue
            if ch in chars:
                return tid
        return None

    def origin(ch: str, depth: int = 0) -> GlyphOrigin:
        if ch in out:
            return out[ch]
        g = by_char[ch]
        if g.components:
            parts = [c for c, _dx, _dy in g.components]
            base = parts[0]
            inner = origin(base, depth + 1) if base in by_char and depth < 4 else None
            return GlyphOrigin(ch, "composite", " + ".join(parts), inner.templates if inner else ())
        made = _made_from(ch)
        if made is not None and made[0] in by_char and (g.outline is None or made[0] in examples):
            return GlyphOrigin(ch, "composite", made[1], origin(made[0], depth + 1).templates if depth < 4 else ())
        if g.outline is not None:
            if ch in examples:
                return GlyphOrigin(ch, "example", f"{ch} from {examples[ch]}")
            up = ch.upper()
            if ch.islower() and len(up) == 1 and up in examples:
                return GlyphOrigin(ch, "composite", f"its capital {up}, scaled")
            tid = lender(ch)
            return GlyphOrigin(
                ch, "borrowed", f"from {tid}" if tid else "from a template", ((tid, 1.0),) if tid else ()
            )
        fallback = FALLBACK_MARKS.get(ch)
        if ch in modelled and not (fallback and ts is not None and ts.pick_variant(ch, w) is None):
            return blend_of(ch)
        if fallback is not None:  # a mark no template has, drawn from one of the font's own
            how = {"flip": "upside down", "mirror": "mirrored", "cup": "its lower half", "double": "twice"}
            return GlyphOrigin(ch, "composite", f"{fallback[0]} {how.get(fallback[1], 'as it is')}".strip())
        return GlyphOrigin(ch, "composite", "pieces of other glyphs")

    for g in spec.glyphs:
        out[g.char] = origin(g.char)
    return out


def _made_from(ch: str) -> tuple[str, str] | None:
    """``(glyph, how)`` for a glyph the font draws from one other of its own: ``ı ȷ`` without
    their dot, ``˙`` the i's dot, ``Ł Đ Ħ Ŧ …`` their base with a bar, ``¹ ² ³ ¼ ½ ¾ ° ¦``
    (:mod:`~fontsession.engine.output.constructed`)."""
    from ..engine.glyphs.font_facts import BARRED
    from ..engine.output.constructed import CONSTRUCTED

    if ch in BARRED:
        return BARRED[ch][0], f"{BARRED[ch][0]} with a bar"
    if ch in CONSTRUCTED:
        return CONSTRUCTED[ch]
    return {
        "\u0131": ("i", "i without its dot"),
        "\u0237": ("j", "j without its dot"),
        "\u02d9": ("i", "the dot of i"),
    }.get(ch)
