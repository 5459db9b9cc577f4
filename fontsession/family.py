"""A family from one revision: Regular, Bold, Italic and Bold Italic, style-linked (issue 23).

The Regular is the revision's font.  Each companion is the revision's weights moved onto the
template families' members of that style (:mod:`.engine.blending.family`: a family without a
bold is emboldened, one without an italic slanted, by the amount the families that have them
show on average), blended and completed like any font, the revision's global adjustments and
its examples' stroke thickness carried along.  The key characters stay as given in the Regular;
in the companions they are the companion blend's own glyphs — the blend moved the way the
family moves, so that the family reads as one.

The companions are converted only here, when a family is asked for, into the template cache
the templates use (:func:`~.store.template_db.load_template_glyphs` with ``fonts``): the
estimate, a single font's generation and the cold start never see them.
"""

from __future__ import annotations

import hashlib
import json
import re
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from . import pipeline
from .engine.blending import family as fam
from .engine.blending.estimate import Estimate
from .engine.blending.synthesis import synthesize
from .engine.conversion.templates import modelled_chars, models
from .engine.glyphs.catalog import TemplateFont, load_catalog
from .errors import FontsessionError, SpecError

__all__ = ["FILE_STYLES", "Family", "family_specs", "write_family"]

#: The file name's part of each style: ``<Family>-Regular.otf``, … ``-BoldItalic.otf``.
FILE_STYLES = {"Regular": "Regular", "Bold": "Bold", "Italic": "Italic", "Bold Italic": "BoldItalic"}

#: usWeightClass of the styles: a style-linked family is 400 and 700, whatever the blend says.
WEIGHT_CLASS = {"Regular": 400, "Bold": 700, "Italic": 400, "Bold Italic": 700}

#: A template with less of the weight than this (skin and skeleton) has no companion: its
#: members would be converted for a hundredth of a glyph.  The rest are renormalised.
MIN_WEIGHT = 0.01

#: Used when no family of the database has a bold (a user's own templates): the median offset
#: of the bundled families' bolds, in cap heights (measured by :func:`bold_offset`).
DEFAULT_BOLD_OFFSET = 0.026
#: ... and when none has an italic: the bundled italics' median slope, 11.0°.
DEFAULT_SLOPE = 0.1944

#: The glyphs a family's bold offset is measured on (stems, bowls, round and straight).
OFFSET_CHARS = "HIOnoaeldpsv"

#: Bump when what :func:`family_amounts` measures changes (the cached figures are then redone).
AMOUNTS_VERSION = "family-amounts-1"


@dataclass
class Family:
    """The four styles of one revision, as font specs, and how they were made."""

    name: str  # the family name they share
    specs: dict[str, object]  # style -> FontSpec
    members: dict[str, dict[str, float]] = field(default_factory=dict)  # style -> member id -> weight
    made_up: dict[str, dict[str, float]] = field(default_factory=dict)  # style -> {"bolder", "slant"}
    seconds: dict[str, float] = field(default_factory=dict)
    #: What the variable font written last (``write_family(..., variable=True)``) varies:
    #: a :class:`~.engine.output.variable.Variation`, and its file.
    variation: object | None = None
    variable_file: Path | None = None


def _cache_key(fonts: list[TemplateFont]):
    from .engine.glyphs.outline import file_sha256
    from .store.cache import CacheKey

    h = hashlib.sha256(json.dumps([AMOUNTS_VERSION, OFFSET_CHARS]).encode())
    for f in fonts:
        h.update(json.dumps([f.id, f.family, f.weight, f.style, file_sha256(f.path)]).encode())
    return CacheKey(h.hexdigest(), "", "family-amounts", AMOUNTS_VERSION)


def family_amounts(fonts: list[TemplateFont], cache=None) -> tuple[float, float]:
    """``(bold offset, italic slope)`` of the database ``fonts`` (templates and companions):
    the median over the families with a 400 and a 700 upright of the bold's offset from the
    regular (cap heights, :func:`~.engine.blending.family.stroke_offset`), and the median slope
    of the italics' angle.  Kept in the template cache under the fonts' content."""
    key = _cache_key(fonts) if cache is not None else None
    if key is not None:
        got = cache.get_many([key]).get(key)
        if got is not None:
            try:
                a, b = json.loads(got[0])
                return float(a), float(b)
            except (ValueError, TypeError):
                pass
    from .engine.glyphs.outline import open_font, polygons

    def glyphs(f: TemplateFont) -> dict:
        try:
            src = open_font(f.path)
            return {ch: polygons(src.outline(ch)) for ch in OFFSET_CHARS if src.has(ch)}
        except FontsessionError:
            return {}

    offsets, slopes = [], []
    by_family: dict[str, dict[tuple[int, str], TemplateFont]] = {}
    for f in fonts:
        by_family.setdefault(f.family, {})[(f.weight, f.style)] = f
    for members in by_family.values():
        regular, bold = members.get((400, "normal")), members.get((700, "normal"))
        if regular is not None and bold is not None:
            d = fam.stroke_offset(glyphs(regular), glyphs(bold))
            if d is not None and d > 0:
                offsets.append(d)
        for (_, style), f in members.items():
            if style == "italic":
                a = _italic_angle(f)
                if a < -0.5:
                    slopes.append(fam.slope(a))
    out = (
        float(np.median(offsets)) if offsets else DEFAULT_BOLD_OFFSET,
        float(np.median(slopes)) if slopes else DEFAULT_SLOPE,
    )
    if key is not None:
        cache.put_many([(key, json.dumps(out).encode(), {})])
    return out


def _italic_angle(f: TemplateFont) -> float:
    from fontTools.ttLib import TTFont

    try:
        with TTFont(f.path, lazy=True) as tt:
            return float(tt["post"].italicAngle)
    except Exception:  # an unreadable font just has no angle to give
        return 0.0


def family_specs(
    gen: pipeline.Generated,
    templates: Path | None = None,
    cache=None,
    *,
    regular=None,
    revision: int | None = None,
    progress=None,
) -> Family:
    """The Regular (``regular``, default the font of ``gen``) and its Bold, Italic and Bold
    Italic companions (:mod:`fontsession.family`), named as one family."""
    t0 = time.perf_counter()
    if gen.estimate is None or gen.templates is None:
        raise FontsessionError("a family needs a revision estimated from the templates")
    regular = pipeline.font_spec(gen, revision) if regular is None else regular
    name = regular.family
    fonts = load_catalog(templates, companions=True)
    by_id = {f.id: f for f in fonts}
    ts = gen.templates.set
    ids = ts.ids
    missing = [t for t in ids if t not in by_id]
    if missing:
        raise FontsessionError(
            f"the template database changed since the revision was made ({', '.join(missing[:3])} gone)"
        )
    est = gen.estimate
    keep = np.maximum(est.skin_weights, est.skeleton_weights) >= MIN_WEIGHT
    if not keep.any():
        keep = est.skin_weights >= est.skin_weights.max()
    used = [by_id[t] for t, k in zip(ids, keep, strict=True) if k]
    skin = np.where(keep, est.skin_weights, 0.0)
    skel = np.where(keep, est.skeleton_weights, 0.0)
    offset, slope = family_amounts(fonts, cache)
    t1 = time.perf_counter()

    styles = [s for s in fam.STYLES if s != "Regular"]
    parts = {s: fam.counterparts(used, fonts, *fam.STYLES[s]) for s in styles}
    needed = sorted({p.member for s in styles for p in parts[s].values()})
    from .store.template_db import load_template_glyphs

    db = load_template_glyphs(templates, cache, progress=progress, fonts=[by_id[m] for m in needed])
    t2 = time.perf_counter()

    out = Family(name, {"Regular": _styled(regular, name, "Regular", regular.italic_angle)})
    for style in styles:
        spec, weights, made_up = _companion(gen, db, parts[style], ids, skin, skel, offset, slope, style, revision)
        out.specs[style] = _styled(spec, name, style, spec.italic_angle)
        out.members[style] = weights
        out.made_up[style] = made_up
    out.seconds = {"amounts": t1 - t0, "load": t2 - t1, "companions": time.perf_counter() - t2}
    return out


def _styled(spec, family: str, style: str, italic_angle: float):
    bold, italic = fam.STYLES[style]
    return replace(
        spec,
        family=family,
        style=style,
        weight_class=WEIGHT_CLASS[style],
        italic_angle=float(italic_angle) if italic else 0.0,
        typographic=True,
    )


def _companion(gen, db, parts, ids, skin, skel, offset, slope, style, revision):
    """One companion style's font spec, the weights of its members and what was made up."""
    from .engine.blending.morph import build_template_set
    from .engine.output import typesetting as ts_

    members = sorted({p.member for p in parts.values()}, key=lambda m: [f.id for f in db.fonts].index(m))
    skin_m, bolder, slant = fam.companion_weights(ids, skin, _all(parts, ids), members)
    skel_m, _, _ = fam.companion_weights(ids, skel, _all(parts, ids), members)
    fonts = [f for f in db.fonts if f.id in set(members)]
    set_ = build_template_set(
        members,
        {k: v for k, v in db.glyphs.items() if k[0] in set(members)},
        {m: db.metrics[m] for m in members},
        {f.id: f.tags for f in fonts},
        {f.id: f.style == "italic" for f in fonts},
    )
    adjustments = dict(gen.estimate.adjustments)
    if bolder > 0:
        adjustments["weight"] = adjustments.get("weight", 0.0) + bolder * offset
    if slant > 0:
        adjustments["slant"] = adjustments.get("slant", 0.0) + slant * slope
    est = Estimate(
        skin_m,
        skel_m,
        gen.estimate.penalty,
        gen.estimate.skeleton_penalty,
        solver=gen.estimate.solver,
        adjustments=adjustments,
    )
    table = models()
    glyphs, failed = synthesize(set_, table, modelled_chars(), est, gen.features or None)
    if gen.lowercase_capitals is not None:
        pipeline.lowercase_as_capitals(gen.examples, glyphs)
    if gen.cell is not None:
        glyphs = {ch: pipeline._on_cell(g, gen.cell) for ch, g in glyphs.items()}
    cap = gen.cap_height
    asc, desc, xh, _ = skin_m @ set_.metrics
    companion = pipeline.Generated(
        glyphs,
        failed,
        est,
        [],
        pipeline.Templates(fonts, set_, 0.0, 0, {m: db.facts[m] for m in members}),
        units_per_em=gen.units_per_em,
        cap_height=cap,
        ascender=float(asc) * cap,
        descender=float(desc) * cap,
        x_height=float(xh) * (1.0 + adjustments.get("xheight", 0.0)) * cap,
        family=gen.family,
        lowercase_capitals=gen.lowercase_capitals,
        cell=gen.cell,
    )
    spec = pipeline.font_spec(companion, revision)
    facts = [db.facts[m] for m in members]
    _, _, angle = ts_.blend_style(facts, skin_m)
    shear = fam.slope(angle) + adjustments.get("slant", 0.0)  # the members' lean, and the shear applied
    spec = replace(spec, italic_angle=fam.angle(shear) if fam.STYLES[style][1] else 0.0)
    weights = {m: round(float(w), 6) for m, w in zip(members, skin_m, strict=True) if w > 0}
    return spec, weights, {"bolder": round(bolder, 4), "slant": round(slant, 4)}


def _all(parts, ids):
    """Every template's counterpart: those below :data:`MIN_WEIGHT` (weight 0) stand for themselves."""
    out = dict(parts)
    for t in ids:
        out.setdefault(t, fam.Counterpart(t, t, 0.0, 0.0))
    return out


def file_stem(family: str, style: str) -> str:
    """``<Family>-<Style>``: the family without spaces or punctuation, and the style's file name."""
    return (re.sub(r"[^A-Za-z0-9]", "", family) or "Fontsession") + "-" + FILE_STYLES[style]


def variable_stem(family: str) -> str:
    """``<Family>-VF``: the variable font's file name (``.ttf``) beside the static members."""
    return file_stem(family, "Regular").rsplit("-", 1)[0] + "-VF"


def check_folder(folder) -> Path:
    """``folder`` as a folder to write a family into (made if missing); one line if it cannot be."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise SpecError(f"{folder}: is a file; --family takes a folder")
    if not folder.exists() and not folder.parent.is_dir():
        raise SpecError(f"{folder}: the folder {folder.parent} does not exist; create it or choose another --family")
    return folder


def write_family(
    family: Family, folder, formats: tuple[str, ...] = ("otf", "ttf"), variable: bool = False
) -> list[Path]:
    """Every style of ``family`` into ``folder`` as ``<Family>-<Style>.otf`` (and ``.ttf``), and
    with ``variable`` the Regular and Bold as one variable font, ``<Family>-VF.ttf``
    (:mod:`.engine.output.variable`; what varies is left in ``family.variation``).

    The four share one set of vertical metrics (the widest of theirs: every glyph of every
    style inside it), so that lines space alike whatever the style, and each has a STAT table
    naming its place on the ``wght`` and ``ital`` axes (:func:`stat_axes`)."""
    from .engine.output.fontbuild import build_font, build_ttfont

    folder = check_folder(folder)
    try:
        folder.mkdir(exist_ok=True)
    except OSError as exc:
        raise FontsessionError(f"cannot make the folder: {exc.strerror or exc}", where=str(folder)) from None
    built = {style: build_font(spec) for style, spec in family.specs.items()}  # curves fitted once a style
    shared_metrics([b.metrics for b in built.values()])
    written = []
    regular_ttf = None  # the variable font's default master: the Regular's TTF, before its STAT
    for style, b in built.items():
        for fmt in formats:
            out = folder / f"{file_stem(family.name, style)}.{fmt}"
            font = build_ttfont(b, ttf=fmt == "ttf")
            if variable and style == "Regular" and fmt == "ttf":
                import copy

                regular_ttf = copy.deepcopy(font)
            add_stat(font, style)
            try:
                font.save(str(out))
            except OSError as exc:
                raise FontsessionError(f"cannot write: {exc.strerror or exc}", where=str(out)) from None
            written.append(out)
    if variable:
        from .engine.output.variable import build_variable

        if "Regular" not in built or "Bold" not in built:
            raise FontsessionError("a variable font needs the family's Regular and Bold")
        font, family.variation = build_variable(built["Regular"], built["Bold"], regular_ttf)
        out = folder / f"{variable_stem(family.name)}.ttf"
        try:
            font.save(str(out))
        except OSError as exc:
            raise FontsessionError(f"cannot write: {exc.strerror or exc}", where=str(out)) from None
        family.variable_file = out
        written.append(out)
    return written


#: The line metrics a family's members share (:func:`shared_metrics`).
LINE_METRICS = ("ascender", "descender", "typo_gap", "win_ascent", "win_descent", "hhea_gap")


def shared_metrics(metrics: list[dict]) -> None:
    """Give every member's metrics (:func:`~.engine.output.metrics.font_metrics`) the same line:
    the highest ascender and lowest descender of them all, the line gap making up 1.2 em where
    they allow.  Changes ``metrics`` in place."""
    if not metrics:
        return
    asc = max(m["ascender"] for m in metrics)
    desc = min(m["descender"] for m in metrics)
    upm = metrics[0]["upm"]
    gap = max(0, round(1.2 * upm) - (asc - desc))
    for m in metrics:
        m.update(ascender=asc, descender=desc, typo_gap=gap, hhea_gap=gap, win_ascent=asc, win_descent=-desc)


def stat_axes(style: str) -> list[dict]:
    """The STAT axes of one static member (fontTools' ``buildStatTable`` form): where it stands
    on ``wght`` (400 Regular, elided and linked to 700 Bold) and ``ital`` (0 Roman, elided and
    linked to 1 Italic)."""
    bold, italic = fam.STYLES[style]
    weight = (
        {"value": 700, "name": "Bold"} if bold else {"value": 400, "name": "Regular", "flags": 0x2, "linkedValue": 700}
    )
    slope = {"value": 1, "name": "Italic"} if italic else {"value": 0, "name": "Roman", "flags": 0x2, "linkedValue": 1}
    return [
        {"tag": "wght", "name": "Weight", "values": [weight]},
        {"tag": "ital", "name": "Italic", "values": [slope]},
    ]


def add_stat(font, style: str) -> None:
    """A STAT table for one static member of the family (Windows names only, as the rest)."""
    from fontTools.otlLib.builder import buildStatTable

    buildStatTable(font, stat_axes(style), elidedFallbackName=2, macNames=False)
