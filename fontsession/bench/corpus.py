"""Quality on fonts the template database has never seen (DESIGN §6, "Unseen fonts").

    fontsession bench quality --corpus DIR [--jobs N] [--limit N] [-o WORST.png] [--json]

``DIR`` holds ``corpus.toml`` (the format of ``templates/catalog.toml`` plus a
``category``: serif, sans, slab, mono, display, hand) and the fonts it names;
a folder without it is read as plain fonts of unknown category.  For every
corpus font and every example set (``A``; ``A K M g``; ``A H M g o n s e``)
the whole template database is used as it ships (no template is held out:
none of these fonts is one), the font is generated, and every other letter
A–Z a–z is scored against the corpus font's own, exactly as in the
leave-one-template-out benchmark (:func:`fontsession.bench.common.raster`).
Baselines from the templates alone: *nearest* (the template whose example
letters best match the corpus font's) and *oracle* (the template with the
best mean over the scored letters, chosen with hindsight).

Also measured per font:

* **consistency** (paper §6.3): the fonts generated from ``A``, ``M``, ``F``
  and ``K`` alone, mean pairwise IoU over the other letters;
* **the right variant**: of the generated letters the templates draw more
  than one way (``g``, ``a``, ``l``, ``Q`` …), how many have the variant the
  corpus font's own letter converts to;
* **excess turning** (:mod:`fontsession.engine.blending.blobs`) of every
  generated glyph: the share of glyphs at most 1.15 and the worst ones, which
  ``-o WORST.png`` draws (generated, the true glyph, the main template's).

Fonts run in parallel processes (``--jobs``, default: the number of cores);
the templates and their rasters are loaded once, before the processes fork.
The corpus is for measuring: never fit a constant to it.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import os
import sys
import time
from dataclasses import dataclass
from itertools import combinations
from pathlib import Path

from ..engine.blending.blobs import EXCESS_LIMIT
from .common import LETTERS, Bench, fmt, iou_masks, log_line, mean_of, raster, rounded

CORPUS_SETS = ("A", "AKMg", "AHMgonse")
CATEGORIES = ("serif", "sans", "slab", "mono", "display", "hand")
CONSISTENCY_CHARS = "AMFK"
WORST = 20
CORPUS_NAME = "corpus.toml"


@dataclass(frozen=True)
class CorpusFont:
    id: str
    family: str
    category: str
    path: Path


def load_corpus(directory: str | Path) -> list[CorpusFont]:
    """The fonts of a corpus directory: ``corpus.toml`` (the catalog format), else every font file in it."""
    from ..engine.glyphs.catalog import load_catalog
    from ..errors import SpecError

    root = Path(directory).expanduser()
    if not root.is_dir():
        raise SpecError(f"{root}: corpus directory not found")
    return [
        CorpusFont(f.id, f.family, f.category or (f.tags[0] if f.tags else "unknown"), f.path)
        for f in load_catalog(root, name=CORPUS_NAME)
    ]


# -- one font (runs in a worker process) ------------------------------------------------------------

_STATE: dict = {}


def template_stack(bench: Bench, ch: str):
    """(n_templates, pixels) float32 masks of every template's ``ch`` and which templates have it."""
    import numpy as np

    key = ("stack", ch)
    if key not in _STATE:
        masks = [bench.real(t, ch) for t in bench.ids]
        have = np.array([m is not None for m in masks])
        size = next(m.size for m in masks if m is not None)
        flat = np.zeros((len(masks), size), dtype=np.float32)
        for i, m in enumerate(masks):
            if m is not None:
                flat[i] = m.ravel()
        _STATE[key] = (flat, have)
    return _STATE[key]


def vs_templates(bench: Bench, mask, ch: str):
    """IoU of one real glyph against every template's (NaN where a template lacks it)."""
    import numpy as np

    flat, have = template_stack(bench, ch)
    m = mask.ravel().astype(np.float32)
    inter = flat @ m
    union = flat.sum(axis=1) + m.sum() - inter
    out = np.where(union > 0, inter / np.maximum(union, 1.0), 1.0)
    return np.where(have, out, np.nan)


def nanmean_rows(rows, n):
    import warnings

    import numpy as np

    if not len(rows):
        return np.full(n, np.nan)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmean(np.array(rows), axis=0)


def generate_from(bench: Bench, font: CorpusFont, chars: str, solver: str):
    from .. import pipeline

    return pipeline.generate(pipeline.parse_spec(f"{font.path}:{chars}"), bench.templates, solver)


def glyph_blobs(gen) -> dict[str, float]:
    """Excess turning of every generated (not example) letter of ``gen``, against the templates
    it was generated from: {char: ratio}."""
    from ..engine.blending.blobs import excess_turning
    from ..engine.conversion.templates import models

    table = models()
    out = {}
    for ch, g in gen.glyphs.items():
        if g.example or ch not in LETTERS:
            continue
        if gen.lowercase_capitals is not None and ch.islower():
            # an all-caps font's lowercase is its capital, scaled (turning
            # does not change with scale): measured against the capitals,
            # and not at all when that capital is an example (it is not a blend)
            cap = gen.glyphs.get(ch.upper())
            if cap is not None and cap.example:
                continue
            g = dataclasses.replace(g, char=ch.upper())
        x = excess_turning(gen.templates.set, table, g, gen.estimate.skin_weights)
        if x is not None and math.isfinite(x):
            out[ch] = x
    return out


def _true_variants(bench: Bench, font: CorpusFont, chars) -> dict[str, str]:
    """The variant each of ``chars`` of the corpus font converts to (the one generation picks
    for it as an example), for the letters the templates draw more than one way."""
    from .. import pipeline
    from ..errors import FontsessionError

    out = {}
    for ch in chars:
        try:
            (ex,) = pipeline.parse_spec(f"{font.path}:{ch}")
            out[ch] = pipeline.convert_example(ex, bench.templates.set).variant
        except FontsessionError:
            continue
    return out


def _variant_agreement(truth: dict[str, str], gen, letters) -> dict:
    """Of the generated letters with several variants, which have the corpus font's own."""
    have = [ch for ch in letters if ch in truth and ch in gen.glyphs]
    wrong = {ch: [gen.glyphs[ch].variant, truth[ch]] for ch in have if gen.glyphs[ch].variant != truth[ch]}
    return {"right": len(have) - len(wrong), "of": len(have), "wrong": wrong}


def excess_summary(blobs: dict[str, float]) -> dict:
    """Mean, share within :data:`EXCESS_LIMIT` and maximum of one generation's excess turning."""
    return {
        "mean": rounded(mean_of(blobs.values())),
        "share_ok": rounded(sum(x <= EXCESS_LIMIT for x in blobs.values()) / max(len(blobs), 1)),
        "max": rounded(max(blobs.values(), default=float("nan"))),
    }


def run_font(index: int) -> dict:
    """Every measure for one corpus font (the worker's job)."""
    import numpy as np

    from ..engine.glyphs.outline import open_font, polygons
    from ..errors import FontsessionError

    bench: Bench = _STATE["bench"]
    font: CorpusFont = _STATE["corpus"][index]
    solver = _STATE["solver"]
    t0 = time.perf_counter()
    row: dict = {"font": font.id, "category": font.category, "sets": {}}
    try:
        src = open_font(font.path)
    except FontsessionError as exc:
        row["error"] = str(exc)
        return row
    real, real_contours = {}, {}
    for ch in LETTERS:
        if not src.has(ch):
            continue
        try:
            polys = polygons(src.outline(ch))
        except FontsessionError:
            continue
        real_contours[ch] = polys
        real[ch] = raster(polys)
    vs = {ch: vs_templates(bench, m, ch) for ch, m in real.items()}
    truth = _true_variants(bench, font, [ch for ch in real if len(bench.templates.set.variants(ch)) > 1])
    n = len(bench.ids)
    gens = {}
    for chars in dict.fromkeys([*_STATE["sets"], *(CONSISTENCY_CHARS if _STATE["consistency"] else ())]):
        missing = [c for c in chars if c not in real]
        if missing:
            gens[chars] = f"the font has no usable {''.join(missing)!r}"
            continue
        try:
            gens[chars] = generate_from(bench, font, chars, solver)
        except FontsessionError as exc:
            gens[chars] = str(exc)
    worst = []
    for chars in _STATE["sets"]:
        gen = gens[chars]
        letters = [ch for ch in LETTERS if ch not in chars and ch in real]
        if isinstance(gen, str):
            row["sets"][chars] = {"error": gen}
            continue
        ex_score = nanmean_rows([vs[c] for c in chars if c in vs], n)
        all_score = nanmean_rows([vs[ch] for ch in letters], n)
        near = int(np.argmax(np.where(np.isnan(ex_score), -1.0, ex_score)))
        orac = int(np.argmax(np.where(np.isnan(all_score), -1.0, all_score)))
        scores = {ch: iou_masks(real[ch], raster(gen.glyphs[ch].contours)) for ch in letters if ch in gen.glyphs}
        blobs = glyph_blobs(gen)
        top = gen.top_templates(3)
        main = top[0][0] if top else None
        for ch, x in blobs.items():
            ref = ch.upper() if gen.lowercase_capitals is not None and ch.islower() else ch
            worst.append((x, chars, ch, [c.tolist() for c in gen.glyphs[ch].contours], main, ref))
        row["sets"][chars] = {
            "iou": rounded(mean_of(scores.values())),
            "scored": len(scores),
            "missing_in_generated": [ch for ch in letters if ch not in gen.glyphs],
            "nearest": {"template": bench.ids[near], "iou": rounded(all_score[near])},
            "oracle": {"template": bench.ids[orac], "iou": rounded(all_score[orac])},
            "top_templates": [[t, rounded(w, 3)] for t, w in top],
            "adjustments": {k: rounded(v, 4) for k, v in getattr(gen.estimate, "adjustments", {}).items()},
            "excess_turning": excess_summary(blobs),
            "per_letter": {ch: rounded(v) for ch, v in scores.items()},
            "variants": _variant_agreement(truth, gen, letters),
            "estimation_seconds": rounded(gen.seconds.get("style_match", 0) + gen.seconds.get("skeleton_match", 0), 4),
            "synthesis_seconds": rounded(gen.seconds.get("generate", 0), 4),
        }
    if _STATE["consistency"]:
        single = {c: gens[c] for c in CONSISTENCY_CHARS if not isinstance(gens.get(c), str)}
        letters = [ch for ch in LETTERS if ch not in CONSISTENCY_CHARS]
        masks = {c: {ch: raster(g.glyphs[ch].contours) for ch in letters if ch in g.glyphs} for c, g in single.items()}
        pairs = {}
        for a, b in combinations(list(masks), 2):
            common = [ch for ch in letters if ch in masks[a] and ch in masks[b]]
            pairs[a + b] = rounded(mean_of([iou_masks(masks[a][ch], masks[b][ch]) for ch in common]))
        row["consistency"] = {
            "mean": rounded(mean_of(pairs.values())),
            "pairs": pairs,
            "failed": [c for c in CONSISTENCY_CHARS if c not in single],
        }
    worst.sort(key=lambda t: -t[0])
    row["worst_glyphs"] = [
        {"excess": rounded(x, 3), "examples": chars, "char": ch, "contours": cs, "main": main, "ref": ref}
        for x, chars, ch, cs, main, ref in worst[:WORST]
    ]
    row["seconds"] = rounded(time.perf_counter() - t0, 2)
    return row


# -- the whole corpus -------------------------------------------------------------------------------


def run_corpus(
    bench: Bench,
    corpus: list[CorpusFont],
    *,
    jobs: int | None = None,
    limit: int | None = None,
    solver: str = "fast",
    example_sets=CORPUS_SETS,
    consistency: bool = True,
    sheet: Path | None = None,
) -> dict:
    t_start = time.perf_counter()
    fonts = corpus[:limit] if limit else list(corpus)
    log_line(f"corpus: {len(fonts)} fonts; caching the real glyphs of every template …")
    for t in bench.ids:
        for ch in LETTERS:
            bench.real(t, ch)
    for ch in LETTERS:
        template_stack(bench, ch)
    _STATE.update(bench=bench, corpus=fonts, solver=solver, sets=tuple(example_sets), consistency=consistency)
    rows, jobs = map_fonts(run_font, fonts, jobs, _progress)
    rep = {
        "measure": "quality-corpus",
        "solver": solver,
        "examples": list(example_sets),
        "fonts": len(fonts),
        "templates": len(bench.ids),
        "jobs": jobs,
        "summary": summarise(rows, example_sets),
        "rows": rows,
    }
    worst = sorted(((g["excess"], r["font"], g) for r in rows for g in r.get("worst_glyphs", [])), key=lambda t: -t[0])[
        :WORST
    ]
    rep["worst_glyphs"] = [
        {"font": f, "examples": g["examples"], "char": g["char"], "excess": x, "main": g["main"]} for x, f, g in worst
    ]
    if sheet is not None:
        rep["sheet"] = draw_worst(bench, {f.id: f for f in fonts}, worst, Path(sheet))
    for r in rows:
        r.pop("worst_glyphs", None)
    rep["seconds"] = rounded(time.perf_counter() - t_start, 2)
    return rep


def map_fonts(job, fonts: list[CorpusFont], jobs: int | None, progress) -> tuple[list[dict], int]:
    """``job(i)`` for every font, in ``jobs`` worker processes forked from this one (which holds
    the templates and their rasters): the rows in the corpus's order, and the processes used.
    ``progress(row, done, total)`` is called as each font finishes."""
    # the libraries synthesis imports lazily (to keep a session's start fast) are imported
    # once here, so that a font's estimation + synthesis time is computation, not the
    # process's first import (0.1-0.25 s); caches built by computing are still paid per worker
    import pathops  # noqa: F401
    import shapely  # noqa: F401

    jobs = max(1, jobs or os.cpu_count() or 1)
    rows = []
    if jobs == 1 or len(fonts) == 1:
        for i in range(len(fonts)):
            rows.append(job(i))
            progress(rows[-1], len(rows), len(fonts))
    else:
        import multiprocessing

        with multiprocessing.get_context("fork").Pool(min(jobs, len(fonts))) as pool:
            for row in pool.imap_unordered(job, range(len(fonts))):
                rows.append(row)
                progress(row, len(rows), len(fonts))
    order = {f.id: i for i, f in enumerate(fonts)}
    rows.sort(key=lambda r: order[r["font"]])
    return rows, jobs


def _progress(row: dict, k: int, total: int) -> None:
    cells = "  ".join(f"{c} " + (fmt(s.get("iou")) if "iou" in s else "FAILED") for c, s in row["sets"].items())
    log_line(f"[{k}/{total}] {row['font']} ({row['category']}): {cells}  ({row.get('seconds', 0):.0f} s)")


def _group(rows, chars):
    ok = [r["sets"][chars] for r in rows if "iou" in r["sets"].get(chars, {}) and r["sets"][chars]["iou"] is not None]
    return {
        "fonts": len(ok),
        "fontsession": rounded(mean_of([s["iou"] for s in ok])),
        "nearest": rounded(mean_of([s["nearest"]["iou"] for s in ok])),
        "oracle": rounded(mean_of([s["oracle"]["iou"] for s in ok])),
        "beats_nearest": sum(s["iou"] > s["nearest"]["iou"] for s in ok),
        "beats_oracle": sum(s["iou"] > s["oracle"]["iou"] for s in ok),
    }


def summarise(rows: list[dict], example_sets) -> dict:
    out: dict = {}
    cats = [c for c in CATEGORIES if any(r["category"] == c for r in rows)]
    cats += sorted({r["category"] for r in rows} - set(cats))
    for chars in example_sets:
        e = _group(rows, chars)
        e["failed"] = [r["font"] for r in rows if "iou" not in r["sets"].get(chars, {})]
        e["by_category"] = {c: _group([r for r in rows if r["category"] == c], chars) for c in cats}
        out[chars] = e
    # the example sets compared on the same fonts (those where every set generated)
    common = [r for r in rows if all("iou" in r["sets"].get(c, {}) for c in example_sets)]
    out["common"] = {"fonts": len(common), **{c: _group(common, c) for c in example_sets}}
    blobs = [s["excess_turning"] for r in rows for s in r["sets"].values() if "excess_turning" in s]
    out["excess_turning"] = {
        "mean_share_ok": rounded(mean_of([b["share_ok"] for b in blobs])),
        "min_share_ok": rounded(min((b["share_ok"] for b in blobs), default=float("nan"))),
        "runs_95": sum(b["share_ok"] >= 0.95 for b in blobs),
        "runs": len(blobs),
        "mean": rounded(mean_of([b["mean"] for b in blobs])),
    }
    out["variants"] = {}
    for chars in example_sets:
        vs = [r["sets"][chars]["variants"] for r in rows if "variants" in r["sets"].get(chars, {})]
        per: dict = {}
        for v in vs:
            for ch, (got, want) in v["wrong"].items():
                per.setdefault(ch, {}).setdefault(f"{want}->{got}", 0)
                per[ch][f"{want}->{got}"] += 1
        out["variants"][chars] = {
            "right": sum(v["right"] for v in vs),
            "of": sum(v["of"] for v in vs),
            "wrong_by_letter": dict(sorted(per.items())),
        }
    cons = [r["consistency"]["mean"] for r in rows if r.get("consistency")]
    out["consistency"] = {
        "mean": rounded(mean_of(cons)),
        "fonts": len(cons),
        "by_category": {
            c: rounded(mean_of([r["consistency"]["mean"] for r in rows if r["category"] == c and r.get("consistency")]))
            for c in cats
        },
    }
    est = [
        s["estimation_seconds"] + s["synthesis_seconds"]
        for r in rows
        for s in r["sets"].values()
        if "estimation_seconds" in s
    ]
    out["estimation_plus_synthesis_seconds"] = {
        "mean": rounded(mean_of(est), 3),
        "max": rounded(max(est, default=float("nan")), 3),
    }
    return out


def print_corpus(rep: dict) -> None:
    sm = rep["summary"]
    print(
        f"Quality on {rep['fonts']} unseen fonts ({rep['templates']} templates, solver {rep['solver']}): "
        f"IoU of filled areas, mean over fonts of the mean over the other letters"
    )
    print(
        f"{'examples':<10} {'fonts':>5}  {'fontsession':>11}  {'nearest':>7}  {'oracle':>6}  "
        f"{'>nearest':>8}  {'>oracle':>7}"
    )
    for chars in rep["examples"]:
        e = sm[chars]
        print(
            f"{chars:<10} {e['fonts']:>5}  {fmt(e['fontsession'], 4):>11}  {fmt(e['nearest'], 4):>7}  "
            f"{fmt(e['oracle'], 4):>6}  {e['beats_nearest']:>4}/{e['fonts']:<3}  {e['beats_oracle']:>3}/{e['fonts']:<3}"
            + (f"  failed: {', '.join(e['failed'])}" if e["failed"] else "")
        )
    c = sm["common"]
    print(
        f"on the {c['fonts']} fonts where every set generated: "
        + "  ".join(f"{k} {fmt(c[k]['fontsession'], 4)}" for k in rep["examples"])
    )
    print()
    print("Per category (fontsession / nearest / oracle):")
    cats = list(sm[rep["examples"][0]]["by_category"])
    print(f"{'category':<9} " + "  ".join(f"{k:^22}" for k in rep["examples"]) + "  consistency")
    for cat in cats:
        cells = []
        for k in rep["examples"]:
            g = sm[k]["by_category"][cat]
            cells.append(f"{g['fonts']:>2} {fmt(g['fontsession'])}/{fmt(g['nearest'])}/{fmt(g['oracle'])}")
        print(
            f"{cat:<9} " + "  ".join(f"{x:>22}" for x in cells) + f"  {fmt(sm['consistency']['by_category'].get(cat))}"
        )
    b = sm["excess_turning"]
    print(
        f"\nexcess turning: mean {fmt(b['mean'])}; share of glyphs ≤ {EXCESS_LIMIT}: mean {fmt(b['mean_share_ok'])}, "
        f"worst run {fmt(b['min_share_ok'])}; runs with ≥ 95%: {b['runs_95']}/{b['runs']}"
    )
    print(f"consistency (A, M, F, K alone): {fmt(sm['consistency']['mean'])} over {sm['consistency']['fonts']} fonts")
    v = sm.get("variants", {})
    print(
        "the font's own variant (letters the templates draw more than one way): "
        + "  ".join(f"{k} {v[k]['right']}/{v[k]['of']}" for k in rep["examples"] if k in v)
        + (
            "; most often wrong: "
            + ", ".join(
                f"{ch} {sum(c.values())}"
                for ch, c in sorted(
                    v[rep["examples"][0]]["wrong_by_letter"].items(), key=lambda t: -sum(t[1].values())
                )[:5]
            )
            if rep["examples"] and rep["examples"][0] in v
            else ""
        )
    )
    s = sm["estimation_plus_synthesis_seconds"]
    print(f"estimation + synthesis: mean {fmt(s['mean'])} s, max {fmt(s['max'])} s")
    print(
        "worst glyphs: "
        + ", ".join(
            f"{g['font'].split('-400')[0]}:{g['char']} ({g['examples']}) {g['excess']:.2f}"
            for g in rep["worst_glyphs"][:10]
        )
    )
    print()
    print("Per font:")
    w = max((len(r["font"]) for r in rep["rows"]), default=8)
    for r in rep["rows"]:
        cells = []
        for k in rep["examples"]:
            s = r["sets"].get(k, {})
            cells.append(
                f"{k} {fmt(s.get('iou'))}/{fmt((s.get('nearest') or {}).get('iou'))}/"
                f"{fmt((s.get('oracle') or {}).get('iou'))}"
                if "iou" in s
                else f"{k} FAILED"
            )
        cons = (r.get("consistency") or {}).get("mean")
        print(f"  {r['font']:<{w}} {r['category']:<7} " + "  ".join(cells) + f"  cons {fmt(cons)}")
    print(
        f"\n{rep['seconds']:.0f} s with {rep['jobs']} processes"
        + (f"; sheet {rep['sheet']['output']}" if rep.get("sheet") else "")
    )


# -- the sheet of the worst glyphs -------------------------------------------------------------------


def draw_worst(bench: Bench, fonts: dict[str, CorpusFont], worst, out: Path, px: float = 60.0) -> dict:
    """The worst glyphs by excess turning: generated (black), true (blue), main template (grey)."""
    import numpy as np
    from PIL import Image, ImageDraw, ImageFont

    from ..engine.glyphs.outline import open_font, polygons
    from .common import glyph_image

    top, bottom = 1.4, -0.45
    cell_h = int((top - bottom) * px) + 22
    cell_w = int(3 * 1.3 * px) + 20
    cols = 4
    rows_n = max(1, math.ceil(len(worst) / cols))
    img = Image.new("RGB", (cols * cell_w + 20, rows_n * cell_h + 40), "white")
    draw = ImageDraw.Draw(img)
    try:
        font = ImageFont.load_default(size=12)
    except TypeError:
        font = ImageFont.load_default()
    draw.text(
        (10, 8),
        f"worst {len(worst)} glyphs by excess turning: generated (black), true font (blue), main template (grey)",
        fill=(0, 0, 0),
        font=font,
    )
    for k, (x, fid, g) in enumerate(worst):
        cx, cy = 10 + (k % cols) * cell_w, 30 + (k // cols) * cell_h
        draw.text(
            (cx, cy), f"{fid.split('-400')[0]} {g['char']} from {g['examples']}: {x:.2f}", fill=(90, 90, 90), font=font
        )
        shapes = [([np.asarray(c) for c in g["contours"]], (20, 20, 20))]
        with contextlib.suppress(Exception):
            shapes.append((polygons(open_font(fonts[fid].path).outline(g["char"])), (30, 70, 160)))
        if g.get("main"):
            got = bench.real_contours(g["main"], g.get("ref", g["char"]))
            if got is not None:
                shapes.append((got[0], (150, 150, 150)))
        for j, (cs, colour) in enumerate(shapes):
            mask, off = glyph_image(cs, px, top, bottom)
            if mask is None:
                continue
            solid = Image.new("RGB", mask.size, colour)
            img.paste(solid, (int(cx + j * 1.3 * px + off + 0.1 * px), int(cy + 16)), mask)
    out.parent.mkdir(parents=True, exist_ok=True)
    img.save(out)
    return {"output": str(out), "glyphs": len(worst), "size": list(img.size)}


def run(args, bench: Bench):
    """``bench quality --corpus DIR`` from parsed arguments: (report, printer)."""
    corpus = load_corpus(args.corpus)
    solver = (args.solver or "fast") if (args.solver or "fast") != "both" else "fast"
    rep = run_corpus(
        bench, corpus, jobs=args.jobs, limit=args.limit, solver=solver, sheet=Path(args.output) if args.output else None
    )
    return rep, print_corpus


if __name__ == "__main__":  # pragma: no cover
    sys.exit("use: fontsession bench quality --corpus DIR")
