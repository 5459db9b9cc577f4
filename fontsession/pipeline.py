"""From examples to a font: the one pipeline the CLI, the sessions and the TUI share.

    examples (font chars, SVG drawings)  → convert (engine)
    template database (store, cached)    → TemplateSet (engine.morph)
    estimate weights (engine.estimate)   → synthesize (engine.synthesis)
    → export (engine.export)

The engine stays pure; this module is where it meets the template cache.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .engine.blending import adjust
from .engine.blending.adjust import estimate_adjusted
from .engine.blending.estimate import (
    Estimate,
    EstimateError,
    Problem,
    estimate,
    example_rows,
    nearest_template,
    neighbours,
    simplex_lsq_gram,
)
from .engine.blending.morph import TemplateSet
from .engine.blending.structure import structural_mask
from .engine.blending.synthesis import SynthGlyph, synthesize
from .engine.conversion.convert import GlyphModel
from .engine.conversion.templates import CHARSET, OUTPUT_CHARSET, convert_outline, modelled_chars, models
from .engine.glyphs.casing import lowercase_is_capitals
from .engine.glyphs.catalog import TemplateFont
from .engine.glyphs.outline import Outline, map_points, open_font, polygons
from .errors import FontsessionError, GlyphError, SpecError


@dataclass
class Templates:
    """The loaded template database."""

    fonts: list[TemplateFont]
    set: TemplateSet
    seconds: float
    computed: int
    facts: Mapping[str, dict] = field(default_factory=dict)  # template id -> font_facts (decoded when read)


def load_templates(templates: Path | None = None, cache=None, progress=None) -> Templates:
    """The template database, its conversions and its stacks' facts from ``cache`` (default:
    the user's template cache), what it lacks computed and stored there (the whole set is
    stored too, and read back in milliseconds: :func:`~.store.template_db.load_template_set`)."""
    from .store.template_db import load_template_set

    t0 = time.perf_counter()
    got = load_template_set(templates, cache, progress)
    return Templates(got.fonts, got.set, time.perf_counter() - t0, got.computed, got.facts)


# -- examples -------------------------------------------------------------------------------


@dataclass
class ExampleGlyph:
    """One key character as the user gave it, in cap-height units."""

    char: str
    outline: Outline
    source: str  # where it came from (for messages)
    units_per_em: float = 1000.0
    cap_height: float = 700.0  # font units of its source
    ascender: float | None = None
    descender: float | None = None
    family: str | None = None
    italic: bool | None = None  # known from its font; None for a drawing
    model: GlyphModel | None = None  # its conversion (best compatible variant)
    capital_form: bool = False  # a lowercase letter of a font whose lowercase is capitals
    monospaced: bool = False  # from a font whose letters all set on one advance


def parse_spec(spec: str) -> list[ExampleGlyph]:
    """``FONTFILE:CHARS`` or ``CHAR=FILE.svg`` (DESIGN.md §5)."""
    if "=" in spec and len(spec.split("=", 1)[0]) == 1:
        char, file = spec.split("=", 1)
        from .engine.glyphs.svg_import import load_svg

        outline = load_svg(file, char=char)
        return [ExampleGlyph(char, outline, f"{file} ({char})")]
    if ":" in spec:
        path, chars = spec.rsplit(":", 1)
        if path and chars:
            font = open_font(path)
            out = []
            for ch in chars:
                outline = font.outline(ch)
                out.append(
                    ExampleGlyph(
                        ch,
                        outline,
                        f"{Path(path).name}:{ch}",
                        font.units_per_em,
                        font.cap_height,
                        font.ascender,
                        font.descender,
                        font.family,
                        font.italic,
                        capital_form=ch.islower() and lowercase_is_capitals(font),
                        monospaced=font.monospaced,
                    )
                )
            return out
    raise SpecError(f"{spec!r} is neither FONTFILE:CHARS nor CHAR=FILE.svg")


def variants_of(char: str, where: str = ""):
    """The skeleton-model variants of ``char``; GlyphError if it has none."""
    variants = models().get(char)
    if not variants:
        marks = "".join(c for c in models() if not c.isalnum())
        raise GlyphError(
            f"{where + ': ' if where else ''}there is no skeleton model for {char!r}; "
            f"examples can be A–Z, a–z, 0–9 and {marks}"
        )
    return variants


def convert_example(ex: ExampleGlyph, ts: TemplateSet) -> GlyphModel:
    """The example's model in the variant the template database can blend."""
    outline, char, scale = conversion_input(ex)
    convs = convert_outline(outline, char, variants_of(char, ex.source))
    return pick_conversion(ex, ts, convs, scale).model


def conversion_input(ex: ExampleGlyph) -> tuple[Outline, str, float]:
    """What is converted for ``ex``: ``(outline, char of the model, scale)``.

    A capital form (a lowercase letter of a face whose lowercase is drawn as
    capitals: :mod:`.engine.glyphs.casing`) converts as its capital, scaled
    about the baseline origin to stand at cap height; any other example as
    it is."""
    upper = ex.char.upper()
    if ex.capital_form and len(upper) == 1 and models().get(upper):
        box = ex.outline.bounds()
        if box is not None and box[3] > 0:
            s = 1.0 / box[3]
            return (
                Outline(map_points(ex.outline.commands, lambda p: (p[0] * s, p[1] * s)), ex.outline.advance * s),
                upper,
                s,
            )
    return ex.outline, ex.char, 1.0


def pick_conversion(ex: ExampleGlyph, ts: TemplateSet, convs: list, scale: float = 1.0):
    """Of an example's conversions (one per variant of the char
    :func:`conversion_input` names), the one to blend; GlyphError if none fits.
    ``scale``: how the converted outline was scaled (kept in the model)."""
    char = convs[0].model.char if convs else ex.char
    usable = [c for c in convs if c.model.compatible and ts.stack(char, c.model.variant) is not None]
    if scale != 1.0:
        for c in usable:
            c.model = replace(c.model, scale=scale)
    if not usable:
        orphans = [c.model.variant for c in convs if c.model.compatible]
        if orphans:
            raise GlyphError(
                f"{ex.source}: {char!r} fits as {' or '.join(map(repr, orphans))}, "
                f"but no template has that kind of {char!r}"
            )
        reasons = "; ".join(f"{c.model.variant}: {c.model.reason}" for c in convs)
        what = f"{ex.char!r} (drawn as {char!r})" if char != ex.char else repr(ex.char)
        raise GlyphError(f"{ex.source}: {what} does not fit its skeleton model ({reasons})")
    if len(usable) == 1:
        return usable[0]

    # Several variants fit (a double-storey g may pass as an open one): keep
    # the one the templates can reproduce best, not the one that converted
    # most neatly.
    def fit_penalty(conv) -> float:
        problem = Problem.from_rows([example_rows(ts, conv.skeleton_model, conv.model)])
        return problem.J(simplex_lsq_gram(problem.skin_gram))

    return min(usable, key=fit_penalty)


def rows_of(ex: ExampleGlyph, ts: TemplateSet):
    """The least-squares rows of one converted example (cache them: they depend on nothing else)."""
    model = _model_of(models(), ex)
    try:
        return example_rows(ts, model, ex.model)
    except EstimateError as exc:
        raise GlyphError(f"{ex.source}: {exc}") from None


# -- generation ------------------------------------------------------------------------------


@dataclass
class Generated:
    glyphs: dict[str, SynthGlyph]
    failed: list[str]
    estimate: Estimate
    examples: list[ExampleGlyph]
    templates: Templates
    seconds: dict[str, float] = field(default_factory=dict)
    units_per_em: float = 1000.0
    cap_height: float = 700.0
    ascender: float = 0.0
    descender: float = 0.0
    x_height: float = 0.0
    family: str = "Fontsession"
    #: The height of the lowercase, in cap heights, when it is drawn as
    #: capitals (every lowercase example is a capital form); else None.
    lowercase_capitals: float | None = None
    #: The one advance of every glyph, in cap heights, when every example
    #: comes from a monospaced font; else None.
    cell: float | None = None
    #: The skin edits carried from the examples onto every blended glyph (end features,
    #: stroke thickness: :func:`~.engine.blending.synthesis.synthesize`), kept for the
    #: family's companions (:mod:`fontsession.family`), which carry them too.
    features: tuple = ()

    def top_templates(self, k: int = 3) -> list[tuple[str, float]]:
        w = self.estimate.skin_weights
        order = np.argsort(-w)[:k]
        return [(self.templates.set.ids[i], float(w[i])) for i in order if w[i] > 1e-4]


def generate(
    examples: list[ExampleGlyph],
    templates: Templates,
    solver: str = "fast",
    chars: str | None = None,
    paper_time_limit: float = 10.0,
    adjustments: tuple[str, ...] | None = None,
) -> Generated:
    if not examples:
        raise SpecError("give at least one example")
    seen = {}
    for ex in examples:
        seen[ex.char] = ex  # a later example of the same char replaces an earlier one
    examples = list(seen.values())
    ts = templates.set
    t0 = time.perf_counter()
    rows = []
    for ex in examples:
        ex.model = convert_example(ex, ts)
        rows.append(rows_of(ex, ts))
    return assemble(
        examples,
        rows,
        templates,
        solver,
        chars,
        paper_time_limit,
        seconds={"convert": time.perf_counter() - t0},
        adjustments=adjustments,
    )


def assemble(
    examples: list[ExampleGlyph],
    rows: list,
    templates: Templates,
    solver: str = "fast",
    chars: str | None = None,
    paper_time_limit: float = 10.0,
    *,
    start: np.ndarray | None = None,
    seconds: dict | None = None,
    adjustments: tuple[str, ...] | None = None,
) -> Generated:
    """Converted examples and their rows → weights (and global adjustments) → every glyph.

    The one estimation path of ``generate`` and the sessions.  ``start``
    warm-starts the estimate without adjustments (the previous revision's
    weights; the result is the same as without it); ``adjustments`` names the
    global adjustments estimated with the weights (default
    :data:`adjust.DEFAULT`; ``()`` for none).
    """
    ts = templates.set
    table = models()
    if chars is None:  # every character of the output set that has a skeleton model
        chars = modelled_chars()
    which = adjust.DEFAULT if adjustments is None else tuple(adjustments)

    solved: dict = {}  # estimates by (mask, angular): the structural class comparison's and the final one
    problems: dict = {}
    adjusted = bool(which) and solver == "fast"
    gms = [ex.model for ex in examples]
    sms = [_model_of(table, ex) for ex in examples]

    def solve(mask, angular=True):
        key = (_mask_key(mask), angular)
        if key not in solved:
            problem = problems[key[0]] = Problem.from_rows(rows, mask)
            if adjusted:
                solved[key] = estimate_adjusted(
                    problem,
                    gms,
                    sms,
                    ts.metrics[:, 2],
                    solver,
                    which,
                    paper_time_limit=paper_time_limit,
                    ts=ts,
                    angular=angular,
                )
            else:
                solved[key] = estimate(problem, solver, start=start, paper_time_limit=paper_time_limit)
        return solved[key]

    def alone(k, mask):
        """Example k's estimate by itself (kept with its rows): the least squares with the
        adjustments, without the angular refinement — as good a consensus (leave one family out,
        `A K M g`: 0.7188 against 0.7180) at a tenth of the time."""
        key = (_mask_key(mask), which, solver, NEIGHBOURS)
        if key not in rows[k].solo:
            own = Problem.from_rows([rows[k]], mask)
            if NEIGHBOURS:  # the templates near this letter: a function of it alone, kept with it
                own = replace(own, allowed=neighbours(own, NEIGHBOURS))
            rows[k].solo[key] = estimate_adjusted(
                own,
                [gms[k]],
                [sms[k]],
                ts.metrics[:, 2],
                solver,
                which,
                ts=ts,
                angular=False,
            )
        return rows[k].solo[key]

    mask = template_mask(examples, ts)
    if HAND_APART:
        mask = called_for(Problem.from_rows(rows, mask), hand_drawn_templates(ts), mask)
    if STRUCTURAL:
        # the two classes compared by their least squares alone (no angular refinement): the
        # same choice at a fraction of the time of two full estimates
        mask = structural_mask(ts, list(zip(sms, gms)), mask, fit=lambda m: solve(m, angular=False).penalty)
    near = neighbours(Problem.from_rows(rows, mask), NEIGHBOURS) if NEIGHBOURS else mask
    est = solve(near)
    if adjusted and len(examples) > 1:
        est = adjust.with_consensus(
            problems[_mask_key(near)],
            est,
            [alone(k, mask) for k in range(len(examples))],
            [r.precision for r in rows],
            gms,
            sms,
            ts.metrics[:, 2],
        )
    elif adjusted:
        est = adjust.with_posterior(problems[_mask_key(near)], est, gms, sms, ts.metrics[:, 2])
    t2 = time.perf_counter()
    features = (  # skin edits from the examples (engine.blending.synthesis._edited)
        end_features_of(ts, gms, sms, est) if END_FEATURES else None,
        thickness_of(ts, gms, sms, est) if THICKNESS else None,
    )
    glyphs, failed = synthesize(ts, table, chars, est, features)
    for ex in examples:
        polys = polygons(ex.outline)
        glyphs[ex.char] = SynthGlyph(ex.char, ex.model.variant, tuple(polys), ex.outline.advance, True)
        if ex.char in failed:
            failed.remove(ex.char)
    small_caps = lowercase_as_capitals(examples, glyphs)
    cell = monospace_cell(examples)
    if cell is not None:
        for ch, g in glyphs.items():
            if not g.example:
                glyphs[ch] = _on_cell(g, cell)
    t3 = time.perf_counter()
    first = examples[0]
    w = est.skin_weights
    asc, desc, xh, _ = (w @ ts.metrics) if ts.n else (0.9, -0.25, 0.7, 1.0)
    if small_caps is not None:
        xh = small_caps / (1.0 + est.adjustments.get("xheight", 0.0))
    seconds = {**(seconds or {}), **est.seconds, "generate": t3 - t2}
    return Generated(
        glyphs,
        failed,
        est,
        examples,
        templates,
        seconds,
        units_per_em=first.units_per_em,
        cap_height=first.cap_height,
        ascender=float(asc) * first.cap_height,
        descender=float(desc) * first.cap_height,
        x_height=float(xh) * (1.0 + est.adjustments.get("xheight", 0.0)) * first.cap_height,
        family=_family_name(first),
        lowercase_capitals=small_caps,
        cell=cell,
        features=features,
    )


def _mask_key(mask) -> bytes | None:
    return None if mask is None else np.asarray(mask, dtype=bool).tobytes()


def lowercase_as_capitals(examples: list[ExampleGlyph], glyphs: dict[str, SynthGlyph]) -> float | None:
    """When the lowercase examples are all capital forms, the font is all caps:
    every generated lowercase letter becomes its capital scaled to the
    examples' height (1 for a unicase face, below 1 for small caps).

    Changes ``glyphs`` in place; returns that height (cap-height units), or
    None when the font has a lowercase of its own."""
    lower = [ex for ex in examples if ex.char.islower() and ex.model is not None]
    if not lower or any(ex.model.char == ex.char for ex in lower):
        return None
    r = float(np.median([1.0 / ex.model.scale for ex in lower]))
    for ch in CHARSET:
        cap = glyphs.get(ch.upper())
        if not ch.islower() or cap is None or (ch in glyphs and glyphs[ch].example):
            continue
        glyphs[ch] = SynthGlyph(
            ch,
            cap.variant,
            tuple(np.asarray(c) * r for c in cap.contours),
            cap.advance * r,
            False,
            None if cap.skeleton is None else cap.skeleton * r,
        )
    return r


def monospace_cell(examples: list[ExampleGlyph]) -> float | None:
    """The advance (cap heights) every glyph takes when all examples come from
    monospaced fonts: the median of theirs; else None."""
    if not examples or not all(ex.monospaced for ex in examples):
        return None
    return float(np.median([ex.outline.advance for ex in examples]))


def _on_cell(g: SynthGlyph, cell: float) -> SynthGlyph:
    """``g`` centred on an advance of ``cell``."""

    from .engine.output.typesetting import centring_shift

    pts = [np.asarray(c) for c in g.contours if len(c)]
    if not pts:
        return replace(g, advance=cell)
    allp = np.vstack(pts)
    dx = centring_shift((float(allp[:, 0].min()), 0.0, float(allp[:, 0].max()), 0.0), cell)
    d = np.array([dx, 0.0])
    return replace(
        g,
        contours=tuple(np.asarray(c) + d for c in g.contours),
        advance=cell,
        skeleton=None if g.skeleton is None else g.skeleton + d,
    )


def _model_of(table, ex: ExampleGlyph):
    """The skeleton model ``ex`` was converted with (a capital form's is its capital's)."""
    return next(m for m in table[ex.model.char] if m.variant == ex.model.variant)


def posture_mask(examples: list[ExampleGlyph], ts: TemplateSet) -> np.ndarray | None:
    """Templates of the examples' posture: romans and italics are not blended.

    One upright ``A`` matches Lora Italic's ``A`` closely, and every lowercase
    letter then comes out italic.  The posture of an example from a font is
    known (italic angle, OS/2 bit); a drawing's is not, and allows all.
    """
    known = {ex.italic for ex in examples if ex.italic is not None}
    if len(known) != 1 or ts.italic is None:
        return None
    mask = ts.italic == known.pop()
    # With fewer than three templates of that posture there is nothing to
    # blend; better the other posture's shapes than one font's.
    return mask if mask.sum() >= MIN_POSTURE_TEMPLATES else None


#: Fewest templates of the examples' posture for the posture rule to apply.
MIN_POSTURE_TEMPLATES = 3


def monospaced_templates(ts: TemplateSet) -> np.ndarray:
    """(n,) bool: templates whose letters all set on one advance (within 0.5 %)."""
    import string

    lo, hi = np.full(ts.n, np.inf), np.zeros(ts.n)
    count = np.zeros(ts.n, dtype=int)
    for (ch, _), stack in ts.stacks.items():
        if ch not in string.ascii_letters:
            continue
        np.minimum.at(lo, stack.members, stack.advances)
        np.maximum.at(hi, stack.members, stack.advances)
        np.add.at(count, stack.members, 1)
    return (count >= 20) & (hi <= 1.005 * lo)


def template_mask(examples: list[ExampleGlyph], ts: TemplateSet) -> np.ndarray | None:
    """Which templates may blend (None: all): those of the examples' posture
    (:func:`posture_mask`), and, when every example comes from a monospaced
    font, the monospaced ones — a blend of monospaced designs keeps their
    proportions (narrow letters widened, wide ones condensed), which a
    proportional template does not have — and when every example comes from
    a proportional font, the proportional ones; as for posture, only with at
    least :data:`MIN_POSTURE_TEMPLATES` of them."""
    mask = posture_mask(examples, ts)
    if examples and ts.n:
        mono = monospaced_templates(ts)
        if all(ex.monospaced for ex in examples):
            want = mono
        elif all(ex.family is not None and not ex.monospaced for ex in examples):
            want = ~mono  # examples from proportional fonts: no monospaced proportions
        else:
            want = None  # a drawing's spacing is unknown
        if want is not None:
            both = want if mask is None else (mask & want)
            if both.sum() >= MIN_POSTURE_TEMPLATES:
                mask = both
    return mask


#: Carry the examples' stroke ends onto every glyph's (engine.blending.features).  Off: leaving
#: one family out it costs IoU (``A`` 0.699 -> 0.694, ``A K M g`` 0.719 -> 0.712) and blobs (the
#: share of glyphs within the turning bound 1.000 -> 0.973 and 0.998 -> 0.920); an ``A``'s feet
#: sit on diagonals and carry badly onto vertical stems (Vollkorn's H: shorter, lopsided feet),
#: though a slab's ``A`` does widen the slabs of ``H n`` towards Zilla Slab's.  The stroke ends'
#: correspondence across directions is the open part (issue 19).
END_FEATURES = False


def end_features_of(ts: TemplateSet, gms: list[GlyphModel], sms: list, est: Estimate):
    """What the estimated blend misses at the examples' stroke ends (:mod:`.engine.blending.features`)."""
    from .engine.blending.adjust import apply_points, normals
    from .engine.blending.features import end_features

    xh = float(est.skin_weights @ ts.metrics[:, 2]) if ts.n else 0.7
    have, blended = [], []
    for gm, sm in zip(gms, sms, strict=True):
        stack = ts.stack(gm.char, gm.variant)
        if stack is None or gm.skin is None:
            continue
        skin = np.tensordot(stack.member_weights(est.skin_weights), stack.skins, axes=1)
        if est.adjustments:
            skin = apply_points(skin, normals(sm, skin), sm.char, xh, est.adjustments)
        have.append((gm, sm))
        blended.append(skin)
    return end_features([g for g, _ in have], [m for _, m in have], blended)


#: Carry the examples' stroke thickness by direction onto every glyph (engine.blending.thickness),
#: in the directions the examples' strokes run in.  On the corpus (bench fidelity, median |log|
#: error) from A: contrast 0.106 -> 0.089, stems 0.065 -> 0.056, IoU 0.6959 -> 0.6966; from
#: A K M g: contrast 0.095 -> 0.082, stems 0.060 -> 0.038, thin strokes 0.084 -> 0.064, IoU
#: 0.7165 -> 0.7158.  Leave one family out: IoU 0.699 -> 0.6991 and 0.7192 -> 0.7169, glyphs
#: within the blob bound 100% -> 99.6% and 99.8% -> 99.3% (docs/benchmarks.md).
THICKNESS = True


def thickness_of(ts: TemplateSet, gms: list[GlyphModel], sms: list, est: Estimate):
    """The examples' stroke thickness against the estimated blend's (:mod:`.engine.blending.thickness`)."""
    from .engine.blending.thickness import stroke_thickness

    xh = float(est.skin_weights @ ts.metrics[:, 2]) if ts.n else 0.7
    have, blended = [], []
    for gm, sm in zip(gms, sms, strict=True):
        stack = ts.stack(gm.char, gm.variant)
        if stack is None or gm.skin is None:
            continue
        have.append((gm, sm))
        blended.append(np.tensordot(stack.member_weights(est.skin_weights), stack.skins, axes=1))
    return stroke_thickness([g for g, _ in have], [m for _, m in have], blended, est.adjustments, xh)


#: Blend within the examples' structural class (serifs or none: engine.blending.structure).
STRUCTURAL = True


#: κ: only the templates whose own glyphs fit the examples within κ times the misfit of the
#: best single one may blend (:func:`~.engine.blending.estimate.neighbours`; 0: all).  Chosen
#: on leave one family out, where the largest restriction that costs nothing is 4 (``A``
#: 0.6991 → 0.6993; at 3: 0.6981, at 2: 0.6936, at 6: 0.6991), with each letter's own
#: estimate for the consensus taken over the templates near that letter (``A K M g`` 0.7170
#: → 0.7178; over those near all the examples: 0.7168).  Measured afterwards on the unseen
#: corpus (66 fonts, ``bench fidelity``): from ``A`` IoU 0.6966 → 0.7012, stem ends 0.126 →
#: 0.115 and terminals 0.476 → 0.430 (the nearest template's: 0.126 and 0.456), slant
#: 0.125° → 0.005°, the worst regret −0.140 → −0.093 (Noto Sans); contrast 0.089 → 0.097;
#: from ``A K M g`` IoU 0.7157 → 0.7172.  Leaving one template out it costs a little: ``A``
#: 0.7042 → 0.7040, ``A K M g`` 0.7253 → 0.7245.  Grotesque ``A``s no longer blend Patrick
#: Hand, Kalam or Oswald (tests/engine/blending/test_neighbours.py).
NEIGHBOURS = 4.0


#: Hand-drawn templates (tagged ``hand``) blend only when the examples call for them: when the
#: template nearest the examples is one (:func:`called_for`).
HAND_APART = True


def called_for(problem: Problem, apart: np.ndarray | None, mask: np.ndarray | None) -> np.ndarray | None:
    """``mask`` without the templates ``apart`` (a kind that enters only when the examples call for
    it: hand-drawn designs) unless the template nearest the examples jointly is one of them.

    A hand-drawn ``A`` can fit a grotesque's points within the neighbours' bound (Comic Neue's,
    Noto Sans's; Patrick Hand's ``M``, Cabin's), and then carries its wobble and its terminals
    into every other letter of a text face.  One decision for all the examples, so that the
    consensus of their single estimates does not bring back what the joint one left out."""
    if apart is None:
        return mask
    if apart[nearest_template(problem)]:
        return mask
    keep = ~apart if mask is None else (np.asarray(mask, dtype=bool) & ~apart)
    return keep if keep.any() else mask


def hand_drawn_templates(ts: TemplateSet) -> np.ndarray | None:
    """(n,) bool: the templates tagged ``hand``; None without tags or without any."""
    if not ts.n or not ts.tags or not any(ts.tags):
        return None
    hand = np.array(["hand" in t for t in ts.tags])
    return hand if hand.any() else None


def _family_name(ex: ExampleGlyph) -> str:
    base = ex.family or Path(ex.source.split(":")[0].split(" ")[0]).stem
    base = "".join(c for c in base if c.isalnum() or c == " ").strip() or "Example"
    return f"Fontsession {base}"[:60]


def font_spec(gen: Generated, revision: int | None = None):
    """The generated glyphs in the first example's frame; examples as drawn;
    the rest of the output set completed (:func:`complete_font`)."""
    from fontTools.pens.recordingPen import RecordingPen
    from fontTools.pens.transformPen import TransformPen

    from .engine.output.spec import FontSpec, GlyphShape

    scale = gen.cap_height
    given = {ex.char: ex.outline for ex in gen.examples}
    shapes = []
    for ch in sorted(gen.glyphs, key=lambda c: CHARSET.find(c) if c in CHARSET else 999):
        g = gen.glyphs[ch]
        outline = None
        if g.example and ch in given:
            pen = TransformPen(rec := RecordingPen(), (scale, 0, 0, scale, 0, 0))
            given[ch].draw(pen)
            outline = tuple(rec.value)
        shapes.append(
            GlyphShape(ch, tuple(np.asarray(c) * scale for c in g.contours), float(g.advance * scale), outline=outline)
        )
    return complete_font(
        gen,
        FontSpec(
            family=gen.family,
            units_per_em=int(round(gen.units_per_em)),
            ascender=int(round(gen.ascender)),
            descender=int(round(gen.descender)),
            cap_height=int(round(gen.cap_height)),
            x_height=int(round(gen.x_height)),
            glyphs=tuple(shapes),
            revision=revision,
        ),
    )


def complete_font(gen: Generated, spec):
    """Everything a font needs beyond the generated glyphs, from the
    templates' facts blended with the skin weights (engine.output.typesetting):
    ``ı``, accented letters as components, kerning, weight/width class and
    italic angle, a style name; and, for characters neither modelled nor
    composed, the outline of the weightiest template that has them.
    Without weights or templates (glyphs handed over as they are) only what
    the glyphs themselves give is added: ``ı``, composites, repeated pieces."""

    from .engine.output import typesetting as ts_
    from .engine.output.constructed import constructed

    known = gen.estimate is not None and gen.templates is not None
    w = gen.estimate.skin_weights if known else np.zeros(0)
    ids = gen.templates.set.ids if known else []
    all_facts = gen.templates.facts if known else {}
    facts = [all_facts.get(t) if w[i] > ts_.WEIGHTED else None for i, t in enumerate(ids)]
    cap = gen.cap_height
    shapes = {g.char: g for g in spec.glyphs}
    for dotted, char in (("i", "\u0131"), ("j", "\u0237")):  # ı ȷ, the bases of i's and j's accents
        if char not in shapes and dotted in shapes:
            d = ts_.dotless(shapes[dotted], char)
            if d is not None:
                shapes[d.char] = d
    if "\u02d9" not in shapes and "i" in shapes:  # ˙: the i's own dot
        d = ts_.tittle(shapes["i"])
        if d is not None:
            shapes[d.char] = d
    wanted = [c for c in OUTPUT_CHARSET if c not in shapes and c not in " \u00a0"]
    by_id = {f.id: f for f in gen.templates.fonts} if known else {}
    order = [ids[i] for i in np.argsort(-w) if w[i] > 1e-4] + list(ids)
    opened: dict[str, object] = {}

    def borrow(chars):
        for ch in chars:
            has = (t for t in order if ch in (all_facts.get(t) or {}).get("chars", ch))
            shape = _template_glyph(ch, has, by_id, opened, cap, all_facts)
            if shape is not None:
                shapes[ch] = shape

    shapes.update(ts_.repeated(shapes, facts, w, cap))  # " “ ” „ « » …
    built = ts_.BUILT_LETTERS  # composed or barred, or combining marks: made below, borrowed if not
    shapes.update(constructed(shapes, facts, w, "".join(wanted), cap))  # ¹ ² ³ ¼ ½ ¾ ° ¦ from the font's own
    borrow([c for c in wanted if c not in shapes and ts_.decompose(c) is None and c not in built])  # symbols
    shapes.update(ts_.math_widths(shapes))  # + < = > ¬ ± × ÷ on one advance
    shapes.update(ts_.fallback_marks(shapes, "".join(wanted)))  # ˇ ˘ ˛ … that no template has
    placements = ts_.blend_marks(facts, w)
    shapes.update(ts_.barred(shapes, ts_.blend_bars(facts, w), "".join(wanted), cap))  # Ł ł Đ đ Ħ ħ Ŧ ŧ
    shapes.update(ts_.composites(shapes, placements, "".join(wanted), cap))
    shapes.update(ts_.pairs(shapes, "".join(wanted)))  # Ĳ ĳ
    borrow([c for c in wanted if c not in shapes and c not in ts_.COMBINING_MARKS])  # letters not composed
    shapes.update(ts_.combining(shapes, "".join(sorted(ts_.COMBINING_MARKS))))  # U+0300… on a zero advance
    pairs = ts_.blend_kerning(facts, w)
    if gen.lowercase_capitals is not None:  # all caps: the lowercase kerns as its capitals
        pairs = ts_.kerning_as_capitals(pairs, gen.lowercase_capitals)
    kerning = tuple((a, b, v * cap) for (a, b), v in pairs.items() if a in shapes and b in shapes)
    kern_as = ts_.kerning_bases(pairs, shapes)  # Ł as L, Ś as S: in their bases' classes
    weight, width, angle = ts_.blend_style(facts, w)
    italic = (
        any(ex.italic for ex in gen.examples) if any(ex.italic is not None for ex in gen.examples) else angle < -0.5
    )
    if gen.lowercase_capitals is not None:
        shapes.update(_capitals_for_lowercase(shapes, gen.lowercase_capitals, set(gen.glyphs)))
    if gen.cell is not None:  # monospaced: one advance (but the combining marks' zero), no kerning
        keep = {ex.char for ex in gen.examples} | set(ts_.COMBINING_MARKS)
        shapes.update(ts_.monospaced({c: g for c, g in shapes.items() if c not in keep}, gen.cell * cap, shapes))
        kerning = kern_as = ()
    from .engine.output.marks import anchors

    marks, bases, mark_bases = anchors(shapes, placements, cap, lambda g: ts_.shape_bounds(g, shapes))
    rank = {c: i for i, c in enumerate(OUTPUT_CHARSET)}
    glyphs = tuple(sorted(shapes.values(), key=lambda g: rank.get(g.char, len(rank) + ord(g.char))))
    style = ts_.style_name(weight, italic)
    return replace(
        spec,
        family=_unique_family(spec.family, gen, style),
        glyphs=glyphs,
        kerning=kerning,
        kern_as=kern_as,
        marks=marks,
        bases=bases,
        mark_bases=mark_bases,
        weight_class=weight,
        width_class=width,
        italic_angle=angle if italic else 0.0,
        style=style,
    )


def _capitals_for_lowercase(shapes: dict, r: float, done: set) -> dict:
    """In an all-caps font, the lowercase letters neither generated (``done``)
    nor composed (``ı æ ø þ ð œ`` …) as their capitals scaled by ``r``."""

    from .engine.glyphs.outline import map_points

    out = {}
    for ch, g in shapes.items():
        up = shapes.get(ch.upper()) if len(ch.upper()) == 1 else None
        if not ch.islower() or ch in done or g.components or up is None or up.components:
            continue
        out[ch] = replace(
            up,
            char=ch,
            advance=up.advance * r,
            contours=tuple(np.asarray(c) * r for c in up.contours),
            corners=up.corners,
            outline=None if up.outline is None else map_points(up.outline, lambda p: (p[0] * r, p[1] * r)),
        )
    return out


#: Longest legacy family name (name ID 1, with the style outside Regular,
#: Bold, Italic, Bold Italic), as Windows and FontBakery require.
MAX_FAMILY_NAME = 31


def _unique_family(family: str, gen: Generated, style: str = "Regular") -> str:
    """``family`` plus a tag of what made the font (its examples' sources and
    the weights), so that two different exports can be installed side by
    side; the same examples and weights give the same name.  Shortened (by
    words) so that the legacy family name stays within 31 characters."""
    import hashlib

    est = gen.estimate
    key = repr(
        (
            [ex.source for ex in gen.examples],
            None if est is None else np.round(est.skin_weights, 4).tolist(),
            None if est is None else np.round(est.skeleton_weights, 4).tolist(),
        )
    )
    tag = hashlib.sha1(key.encode()).hexdigest()[:4].upper()
    ribbi = style in ("Regular", "Bold", "Italic", "Bold Italic")
    room = MAX_FAMILY_NAME - len(tag) - 1 - (0 if ribbi else len(style) + 1)
    words = family.split()
    while len(words) > 1 and len(" ".join(words)) > room:
        words.pop()
    if len(" ".join(words)) > room and words[0] == "Fontsession":
        words = ["FS"]
    return f"{' '.join(words)[: max(room, 1)]} {tag}"


def _template_glyph(ch, order, by_id, opened, cap, facts):
    """``ch`` as the first template of ``order`` that has it draws it, in font
    units: from the outlines cached with the template's facts, else read from
    the font file."""
    from fontTools.pens.recordingPen import RecordingPen
    from fontTools.pens.transformPen import TransformPen

    from .engine.glyphs.outline import map_points, open_font
    from .engine.output.spec import GlyphShape

    seen = set()
    for tid in order:  # lazily: each template's facts are decoded when reached
        if tid in seen:
            continue
        seen.add(tid)
        cached = ((facts.get(tid) or {}).get("outlines") or {}).get(ch)
        if cached is not None:
            advance, calls = cached
            return GlyphShape(
                ch, (), float(advance) * cap, outline=map_points(calls, lambda p: (p[0] * cap, p[1] * cap))
            )
        font = by_id.get(tid)
        if font is None:
            continue
        if tid not in opened:
            try:
                opened[tid] = open_font(font.path)
            except FontsessionError:
                opened[tid] = None
        src = opened[tid]
        if src is None or not src.has(ch):
            continue
        try:
            outline = src.outline(ch)
        except FontsessionError:
            continue
        pen = TransformPen(rec := RecordingPen(), (cap, 0, 0, cap, 0, 0))
        outline.draw(pen)
        return GlyphShape(ch, (), float(outline.advance * cap), outline=tuple(rec.value))
    return None


def write_output(gen: Generated, out: str | Path, revision: int | None = None, spec=None) -> Path:
    """Write by extension: a font (.otf .ttf .ufo) or a specimen (.png .svg).

    ``spec``: the font's :func:`font_spec`, when the caller already has it."""
    out = Path(out)
    ext = out.suffix.lower()
    from .engine.output.export import write_font

    spec = font_spec(gen, revision) if spec is None else spec
    if ext in (".otf", ".ttf", ".ufo"):
        return write_font(spec, out)
    if ext in (".png", ".svg"):
        import tempfile

        from .engine.output.specimen import render_specimen

        with tempfile.TemporaryDirectory() as tmp:
            font = write_font(spec, Path(tmp) / "specimen.otf")
            return render_specimen(font, out, title=gen.family, typeset=True)
    raise FontsessionError(f"{out}: unknown output format {ext or '(none)'} (use .otf, .ttf, .ufo, .png or .svg)")
