"""From examples to a font: the one pipeline the CLI, the sessions and the TUI share.

    examples (font chars, SVG drawings)  → convert (engine)
    template database (store, cached)    → TemplateSet (engine.morph)
    estimate weights (engine.estimate)   → synthesize (engine.synthesis)
    → export (engine.export)

The engine stays pure; this module is where it meets the template cache.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .engine.glyphs.catalog import TemplateFont
from .engine.conversion.convert import GlyphModel
from .engine.blending.estimate import Estimate, EstimateError, Problem, estimate, example_rows, simplex_lsq
from .engine.blending import adjust
from .engine.blending.adjust import estimate_adjusted
from .engine.blending.morph import TemplateSet, build_template_set
from .engine.glyphs.outline import Outline, open_font, polygons
from .engine.blending.synthesis import SynthGlyph, synthesize
from .engine.conversion.templates import CHARSET, convert_outline, models
from .errors import FontsessionError, GlyphError, SpecError


@dataclass
class Templates:
    """The loaded template database."""

    fonts: list[TemplateFont]
    set: TemplateSet
    seconds: float
    computed: int


def load_templates(templates: Path | None = None, cache=None, progress=None) -> Templates:
    from .store.template_db import load_template_glyphs

    db = load_template_glyphs(templates, cache, progress=progress)
    ids = [f.id for f in db.fonts]
    ts = build_template_set(ids, db.glyphs, db.metrics, {f.id: f.tags for f in db.fonts},
                            {f.id: f.style.lower() == "italic" for f in db.fonts})
    return Templates(db.fonts, ts, db.seconds, db.computed)


# -- examples -------------------------------------------------------------------------------


@dataclass
class ExampleGlyph:
    """One key character as the user gave it, in cap-height units."""

    char: str
    outline: Outline
    source: str                       # where it came from (for messages)
    units_per_em: float = 1000.0
    cap_height: float = 700.0         # font units of its source
    ascender: float | None = None
    descender: float | None = None
    family: str | None = None
    italic: bool | None = None        # known from its font; None for a drawing
    model: GlyphModel | None = None   # its conversion (best compatible variant)


def parse_spec(spec: str) -> list[ExampleGlyph]:
    """``FONTFILE:CHARS`` or ``CHAR=FILE.svg`` (DESIGN.md §5)."""
    if "=" in spec and len(spec.split("=", 1)[0]) == 1:
        char, file = spec.split("=", 1)
        from .engine.glyphs.svg_import import load_svg

        outline = load_svg(file)
        return [ExampleGlyph(char, outline, f"{file} ({char})")]
    if ":" in spec:
        path, chars = spec.rsplit(":", 1)
        if path and chars:
            font = open_font(path)
            out = []
            for ch in chars:
                outline = font.outline(ch)
                out.append(ExampleGlyph(
                    ch, outline, f"{Path(path).name}:{ch}", font.units_per_em, font.cap_height,
                    font.ascender, font.descender, font.family, font.italic,
                ))
            return out
    raise SpecError(f"{spec!r} is neither FONTFILE:CHARS nor CHAR=FILE.svg")


def convert_example(ex: ExampleGlyph, ts: TemplateSet) -> GlyphModel:
    """The example's model in the variant the template database can blend."""
    table = models()
    variants = table.get(ex.char)
    if not variants:
        raise GlyphError(f"{ex.source}: there is no skeleton model for {ex.char!r}")
    convs = convert_outline(ex.outline, ex.char, variants)
    usable = [c.model for c in convs if c.model.compatible and ts.stack(ex.char, c.model.variant) is not None]
    if not usable:
        orphans = [c.model.variant for c in convs if c.model.compatible]
        if orphans:
            raise GlyphError(
                f"{ex.source}: {ex.char!r} fits as {' or '.join(map(repr, orphans))}, "
                f"but no template has that kind of {ex.char!r}"
            )
        reasons = "; ".join(f"{c.model.variant}: {c.model.reason}" for c in convs)
        raise GlyphError(f"{ex.source}: {ex.char!r} does not fit its skeleton model ({reasons})")
    if len(usable) == 1:
        return usable[0]
    # Several variants fit (a double-storey g may pass as an open one): keep
    # the one the templates can reproduce best, not the one that converted
    # most neatly.
    def fit_penalty(gm: GlyphModel) -> float:
        model = next(m for m in variants if m.variant == gm.variant)
        problem = Problem.from_rows([example_rows(ts, model, gm)])
        return problem.J(simplex_lsq(problem.skin_A, problem.skin_b))

    return min(usable, key=fit_penalty)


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

    def top_templates(self, k: int = 3) -> list[tuple[str, float]]:
        w = self.estimate.skin_weights
        order = np.argsort(-w)[:k]
        return [(self.templates.set.ids[i], float(w[i])) for i in order if w[i] > 1e-4]


def generate(examples: list[ExampleGlyph], templates: Templates, solver: str = "fast",
             chars: str = CHARSET, paper_time_limit: float = 10.0,
             adjustments: tuple[str, ...] | None = None) -> Generated:
    if not examples:
        raise SpecError("give at least one example")
    seen = {}
    for ex in examples:
        seen[ex.char] = ex      # a later example of the same char replaces an earlier one
    examples = list(seen.values())
    ts = templates.set
    table = models()
    t0 = time.perf_counter()
    rows = []
    for ex in examples:
        ex.model = convert_example(ex, ts)
        try:
            rows.append(example_rows(ts, next(m for m in table[ex.char] if m.variant == ex.model.variant), ex.model))
        except EstimateError as exc:
            raise GlyphError(f"{ex.source}: {exc}") from None
    t1 = time.perf_counter()
    est = estimate_adjusted(Problem.from_rows(rows, posture_mask(examples, ts)),
                            [ex.model for ex in examples],
                            [next(m for m in table[ex.char] if m.variant == ex.model.variant) for ex in examples],
                            ts.metrics[:, 2], solver, adjust.DEFAULT if adjustments is None else adjustments,
                            paper_time_limit=paper_time_limit, ts=ts)
    t2 = time.perf_counter()
    glyphs, failed = synthesize(ts, table, chars, est)
    for ex in examples:
        polys = polygons(ex.outline)
        glyphs[ex.char] = SynthGlyph(ex.char, ex.model.variant, tuple(polys), ex.outline.advance, True)
        if ex.char in failed:
            failed.remove(ex.char)
    t3 = time.perf_counter()
    first = examples[0]
    w = est.skin_weights
    asc, desc, xh, _ = (w @ ts.metrics) if ts.n else (0.9, -0.25, 0.7, 1.0)
    seconds = {"convert": t1 - t0, **est.seconds, "generate": t3 - t2}
    return Generated(
        glyphs, failed, est, examples, templates, seconds,
        units_per_em=first.units_per_em, cap_height=first.cap_height,
        ascender=float(asc) * first.cap_height, descender=float(desc) * first.cap_height,
        x_height=float(xh) * (1.0 + est.adjustments.get("xheight", 0.0)) * first.cap_height,
        family=_family_name(first),
    )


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


def _family_name(ex: ExampleGlyph) -> str:
    base = ex.family or Path(ex.source.split(":")[0].split(" ")[0]).stem
    base = "".join(c for c in base if c.isalnum() or c == " ").strip() or "Example"
    return f"Fontsession {base}"[:60]


def font_spec(gen: Generated):
    """The generated glyphs in the first example's frame; examples as drawn."""
    from fontTools.pens.recordingPen import RecordingPen
    from fontTools.pens.transformPen import TransformPen

    from .engine.output.export import FontSpec, GlyphShape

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
        shapes.append(GlyphShape(ch, tuple(np.asarray(c) * scale for c in g.contours),
                                 float(g.advance * scale), outline=outline))
    return FontSpec(
        family=gen.family, units_per_em=int(round(gen.units_per_em)),
        ascender=int(round(gen.ascender)), descender=int(round(gen.descender)),
        cap_height=int(round(gen.cap_height)), x_height=int(round(gen.x_height)),
        glyphs=tuple(shapes),
    )


def write_output(gen: Generated, out: str | Path) -> Path:
    """Write by extension: a font (.otf .ttf .ufo) or a specimen (.png .svg)."""
    out = Path(out)
    ext = out.suffix.lower()
    from .engine.output.export import write_font

    if ext in (".otf", ".ttf", ".ufo"):
        return write_font(font_spec(gen), out)
    if ext in (".png", ".svg"):
        import tempfile

        from .engine.output.specimen import render_specimen

        with tempfile.TemporaryDirectory() as tmp:
            font = write_font(font_spec(gen), Path(tmp) / "specimen.otf")
            return render_specimen(font, out, title=gen.family)
    raise FontsessionError(f"{out}: unknown output format {ext or '(none)'} (use .otf, .ttf, .ufo, .png or .svg)")
