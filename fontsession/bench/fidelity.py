"""Fidelity on unseen fonts: the typographic parameters a type designer looks at first.

    fontsession bench fidelity [--corpus DIR] [--jobs N] [--limit N] [-o WORST.png] [--json]

For every font of the corpus (default: the checkout's held-out ``tests/corpus``) and every
example set (``A``; ``A K M g``) the font is generated from the whole template database, and
the parameters of :mod:`.typometry` — stem, thin strokes, contrast, x-height, ascender,
descender, width, stem ends, terminals, slant — are read off rasters of its glyphs and of
the corpus font's own; the error of a parameter is the mean over its items of
``|log(generated / true)|`` (slant: degrees).  Beside it, the same error for

* *nearest*: the template whose example letters best match the corpus font's (IoU), used as
  it is — the font a user gets by picking the closest template;
* *best*: the single template with the smallest error on that parameter, chosen with hindsight.

A blend that loses to *nearest* on a parameter has averaged it away.  Each font's *regret* is
its generated IoU (mean over the other letters A–Z a–z, as ``bench quality --corpus``) minus
the nearest template's.  ``-o`` draws the fonts whose stem ends are furthest from the truth:
``I l n i`` generated (black) beside true (blue) and the nearest template (grey).

The corpus is for measuring: never fit a constant to it.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

from .common import LETTERS, Bench, fmt, iou_masks, log_line, raster, rounded
from .corpus import (
    CATEGORIES,
    CorpusFont,
    generate_from,
    load_corpus,
    map_fonts,
    nanmean_rows,
    template_stack,
    vs_templates,
)
from .typometry import PARAMETERS, errors, font_params

#: The example sets: one ``A`` (the paper's case), four and eight letters, and each of
#: ``H n o g`` alone ("from any letter": with ``A``, five single letters of different structure).
FIDELITY_SETS = ("A", "AKMg", "AHMgonse", "H", "n", "o", "g")
SINGLE_LETTERS = ("A", "H", "n", "o", "g")
#: A serif face is of high contrast when its thin strokes are under half its thick ones
#: (the true ``contrast`` of ``o O``: top and bottom over the sides).
HIGH_CONTRAST = 0.5
SHEET_CHARS = "Ilni"
SHEET_FONTS = 8
_STATE: dict = {}


def _mean(xs):
    xs = [x for x in xs if x is not None and math.isfinite(x)]
    return sum(xs) / len(xs) if xs else float("nan")


def _median(xs):
    import numpy as np

    xs = [x for x in xs if x is not None and math.isfinite(x)]
    return float(np.median(xs)) if xs else float("nan")


def template_params(bench: Bench) -> dict[str, dict]:
    """Every template's parameters, from its real glyphs."""
    out = {}
    for t in bench.ids:
        glyphs = {}
        for ch in LETTERS:
            got = bench.real_contours(t, ch)
            if got is not None:
                glyphs[ch] = got[0]
        out[t] = font_params(glyphs)
    return out


def run_font(index: int) -> dict:
    """Every parameter of one corpus font, generated and true, with the baselines (a worker's job)."""
    import numpy as np

    from ..engine.glyphs.outline import open_font, polygons
    from ..errors import FontsessionError

    bench: Bench = _STATE["bench"]
    font: CorpusFont = _STATE["corpus"][index]
    tparams: dict = _STATE["template_params"]
    t0 = time.perf_counter()
    row: dict = {"font": font.id, "category": font.category, "sets": {}}
    try:
        src = open_font(font.path)
    except FontsessionError as exc:
        row["error"] = str(exc)
        return row
    real: dict = {}
    for ch in LETTERS:
        if src.has(ch):
            try:
                real[ch] = polygons(src.outline(ch))
            except FontsessionError:
                continue
    truth = font_params(real)
    masks = {ch: raster(cs) for ch, cs in real.items()}
    vs = {ch: vs_templates(bench, m, ch) for ch, m in masks.items()}
    n = len(bench.ids)
    # every template's error on every parameter against this font: the hindsight baseline
    t_err = {t: errors(p, truth) for t, p in tparams.items()}
    best = {p: min((e[p] for e in t_err.values() if e[p] is not None), default=None) for p in PARAMETERS}
    for chars in _STATE["sets"]:
        missing = [c for c in chars if c not in real]
        if missing:
            row["sets"][chars] = {"error": f"the font has no usable {''.join(missing)!r}"}
            continue
        try:
            gen = generate_from(bench, font, chars, _STATE["solver"])
        except FontsessionError as exc:
            row["sets"][chars] = {"error": str(exc)}
            continue
        glyphs = {ch: g.contours for ch, g in gen.glyphs.items() if ch in LETTERS}
        got = font_params(glyphs)
        letters = [ch for ch in LETTERS if ch not in chars and ch in masks]
        ex_score = nanmean_rows([vs[c] for c in chars if c in vs], n)
        all_score = nanmean_rows([vs[ch] for ch in letters], n)
        near = bench.ids[int(np.argmax(np.where(np.isnan(ex_score), -1.0, ex_score)))]
        scores = [iou_masks(masks[ch], raster(gen.glyphs[ch].contours)) for ch in letters if ch in gen.glyphs]
        iou = float(np.mean(scores)) if scores else float("nan")
        near_iou = float(all_score[bench.ids.index(near)])
        row["sets"][chars] = {
            "errors": {p: rounded(v) for p, v in errors(got, truth).items()},
            "nearest": {"template": near, "errors": {p: rounded(v) for p, v in t_err[near].items()}},
            "best": {p: rounded(v) for p, v in best.items()},
            "iou": rounded(iou),
            "nearest_iou": rounded(near_iou),
            "regret": rounded(iou - near_iou),
            "params": {p: {k: rounded(v) for k, v in got[p].items()} for p in PARAMETERS},
            "top_templates": [[t, rounded(w, 3)] for t, w in gen.top_templates(3)],
            "sheet": {ch: [c.tolist() for c in gen.glyphs[ch].contours] for ch in SHEET_CHARS if ch in gen.glyphs},
        }
    row["truth"] = {p: {k: rounded(v) for k, v in truth[p].items()} for p in PARAMETERS}
    row["seconds"] = rounded(time.perf_counter() - t0, 2)
    return row


def _summary(rows: list[dict], chars: str) -> dict:
    ok = [r["sets"][chars] for r in rows if "errors" in r["sets"].get(chars, {})]
    out = {"fonts": len(ok), "parameters": {}}
    for p in PARAMETERS:
        g = [s["errors"][p] for s in ok]
        near = [s["nearest"]["errors"][p] for s in ok]
        out["parameters"][p] = {
            "fontsession": rounded(_median(g)),
            "nearest": rounded(_median(near)),
            "best": rounded(_median([s["best"][p] for s in ok])),
            "beats_nearest": sum(a is not None and b is not None and a < b for a, b in zip(g, near, strict=True)),
        }
    regrets = [s["regret"] for s in ok if s["regret"] is not None]
    ious = [s["iou"] for s in ok if s["iou"] is not None]
    out["iou"] = {
        "mean": rounded(sum(ious) / len(ious)) if ious else None,
        "nearest": rounded(_mean([s["nearest_iou"] for s in ok])),
        "beats_nearest": sum(x > 0 for x in regrets),
    }
    out["regret"] = {
        "mean": rounded(sum(regrets) / len(regrets)) if regrets else None,
        "worst": rounded(min(regrets, default=float("nan"))),
        "below_0.02": sum(x < -0.02 for x in regrets),
    }
    return out


def summarise(rows: list[dict], example_sets) -> dict:
    cats = [c for c in CATEGORIES if any(r["category"] == c for r in rows)]
    cats += sorted({r["category"] for r in rows} - set(cats))
    out = {}
    for chars in example_sets:
        e = _summary(rows, chars)
        e["by_category"] = {c: _summary([r for r in rows if r["category"] == c], chars) for c in cats}
        e["failed"] = [r["font"] for r in rows if "errors" not in r["sets"].get(chars, {})]
        e["worst_regret"] = sorted(
            (
                [r["font"], r["sets"][chars]["regret"], r["sets"][chars]["nearest"]["template"]]
                for r in rows
                if r["sets"].get(chars, {}).get("regret") is not None
            ),
            key=lambda t: t[1],
        )[:5]
        out[chars] = e
    return out


def high_contrast(row: dict) -> bool:
    """A display face, or a serif whose thin strokes are under half its thick ones."""
    if row["category"] == "display":
        return True
    got = [v for v in (row.get("truth", {}).get("contrast") or {}).values() if v is not None]
    return row["category"] == "serif" and bool(got) and sum(got) / len(got) < HIGH_CONTRAST


def targets(summary: dict, rows: list[dict]) -> list[dict]:
    """Issue 19's targets that this measure decides, each with its figure and whether it is met
    (a target whose example sets were not run is left out)."""
    out: list[dict] = []

    def put(name: str, figure: str, met: bool) -> None:
        out.append({"target": name, "figure": figure, "met": bool(met)})

    def par(chars, p, key="fontsession"):
        return summary[chars]["parameters"][p][key]

    for chars in ("A", "AKMg"):
        if chars not in summary:
            continue
        g, n = par(chars, "stem_ends"), par(chars, "stem_ends", "nearest")
        put(f"stem ends from {chars} ≤ ½ nearest", f"{fmt(g)} vs ½·{fmt(n)}", g is not None and g <= 0.5 * n)
        c = par(chars, "contrast")
        put(f"contrast from {chars} ≤ 0.03", fmt(c), c is not None and c <= 0.03)
        hc = [
            (r["sets"][chars]["errors"]["contrast"], r["font"])
            for r in rows
            if high_contrast(r) and (r["sets"].get(chars, {}).get("errors") or {}).get("contrast") is not None
        ]
        worst = max(hc, default=(None, ""))
        put(
            f"contrast from {chars} ≤ 0.10 on every display and high-contrast serif ({len(hc)})",
            f"worst {fmt(worst[0])} ({worst[1].split('-latin')[0]})",
            bool(hc) and worst[0] <= 0.10,
        )
    present = [c for c in ("A", "AKMg", "AHMgonse") if c in summary]
    for a, b in zip(present, present[1:]):
        ca, cb = par(a, "contrast"), par(b, "contrast")
        put(f"contrast no worse from {b} than from {a}", f"{fmt(cb)} vs {fmt(ca)}", cb <= ca)
    for chars in present:
        r = summary[chars]["regret"]
        put(
            f"regret from {chars}: no font below −0.02",
            f"{r['below_0.02']} font(s); worst {fmt(r['worst'])}",
            r["below_0.02"] == 0,
        )
    if "AKMg" in summary and "AHMgonse" in summary:
        four, eight = summary["AKMg"]["iou"]["mean"], summary["AHMgonse"]["iou"]["mean"]
        put("IoU from eight > from four", f"{fmt(eight)} vs {fmt(four)}", eight > four)
    for chars in present:
        lost = [c for c, e in summary[chars]["by_category"].items() if not e["iou"]["mean"] > e["iou"]["nearest"]]
        put(f"every category beats the nearest template from {chars}", "lost: " + (", ".join(lost) or "none"), not lost)
    for chars in SINGLE_LETTERS:
        if chars in summary:
            e = summary[chars]
            share = e["iou"]["beats_nearest"] / e["fonts"] if e["fonts"] else 0.0
            put(
                f"from {chars} alone: beats the nearest template on ≥ 90% of fonts",
                f"{e['iou']['beats_nearest']}/{e['fonts']} ({100 * share:.0f}%)",
                share >= 0.9,
            )
    return out


def parse_sets(text: str | None) -> tuple[str, ...]:
    """``--sets A,AKMg``: example sets of letters (A–Z a–z), each letter once."""
    from ..errors import SpecError

    if not text:
        return FIDELITY_SETS
    sets = tuple(t.strip() for t in text.split(",") if t.strip())
    for chars in sets:
        bad = sorted({c for c in chars if c not in LETTERS})
        if bad:
            raise SpecError(f"--sets: {''.join(bad)!r} in {chars!r} is not a letter A-Z a-z")
        if len(set(chars)) != len(chars):
            raise SpecError(f"--sets: {chars!r} names a letter twice")
    if not sets:
        raise SpecError("--sets names no example set")
    if len(set(sets)) != len(sets):
        raise SpecError("--sets names an example set twice")
    return sets


def run_fidelity(
    bench: Bench,
    corpus: list[CorpusFont],
    *,
    jobs: int | None = None,
    limit: int | None = None,
    solver: str = "fast",
    example_sets=FIDELITY_SETS,
    sheet: Path | None = None,
) -> dict:
    t_start = time.perf_counter()
    fonts = corpus[:limit] if limit else list(corpus)
    log_line(f"fidelity: {len(fonts)} fonts; measuring the templates …")
    for ch in LETTERS:
        template_stack(bench, ch)
    tparams = template_params(bench)
    _STATE.update(bench=bench, corpus=fonts, solver=solver, sets=tuple(example_sets), template_params=tparams)
    rows, jobs = map_fonts(run_font, fonts, jobs, _progress)
    rep = {
        "measure": "fidelity-corpus",
        "solver": solver,
        "examples": list(example_sets),
        "fonts": len(fonts),
        "templates": len(bench.ids),
        "jobs": jobs,
        "parameters": list(PARAMETERS),
        "summary": summarise(rows, example_sets),
        "rows": rows,
    }
    rep["targets"] = targets(rep["summary"], rows)
    if sheet is not None:
        rep["sheet"] = draw_stem_ends(bench, {f.id: f for f in fonts}, rows, example_sets[0], Path(sheet))
    for r in rows:
        for s in r["sets"].values():
            s.pop("sheet", None)
    rep["seconds"] = rounded(time.perf_counter() - t_start, 2)
    return rep


def _progress(row: dict, k: int, total: int) -> None:
    cells = "  ".join(
        f"{c} " + (f"regret {fmt(s['regret'])} ends {fmt(s['errors']['stem_ends'])}" if "errors" in s else "FAILED")
        for c, s in row["sets"].items()
    )
    log_line(f"[{k}/{total}] {row['font']} ({row['category']}): {cells}  ({row.get('seconds', 0):.0f} s)")


def print_fidelity(rep: dict) -> None:
    sm = rep["summary"]
    print(
        f"Fidelity on {rep['fonts']} unseen fonts ({rep['templates']} templates, solver {rep['solver']}): "
        "median over fonts of |log(measured / true)| (slant: degrees), on rasters of the glyphs"
    )
    print("\nevery set: IoU (mean over the other letters) against the nearest template's; fontsession/nearest errors")
    print(
        f"  {'from':<9} {'fonts':>5} {'IoU':>6} {'nearest':>7} {'beats':>7} {'<-0.02':>6}  "
        f"{'stem_ends':>11} {'contrast':>11} {'terminals':>11} {'stem':>11} {'width':>11}"
    )
    for chars in rep["examples"]:
        e = sm[chars]
        pq = e["parameters"]
        cells = "  ".join(
            f"{fmt(pq[p]['fontsession']):>5}/{fmt(pq[p]['nearest']):<5}"
            for p in ("stem_ends", "contrast", "terminals", "stem", "width")
        )
        print(
            f"  {chars:<9} {e['fonts']:>5} {fmt(e['iou']['mean']):>6} {fmt(e['iou']['nearest']):>7} "
            f"{e['iou']['beats_nearest']:>3}/{e['fonts']:<3} {e['regret']['below_0.02']:>6}  {cells}"
        )
    for chars in rep["examples"]:
        e = sm[chars]
        print(f"\nfrom {chars} ({e['fonts']} fonts{'; failed: ' + ', '.join(e['failed']) if e['failed'] else ''})")
        print(f"  {'parameter':<10} {'fontsession':>11} {'nearest':>8} {'best':>6}  {'<nearest':>9}")
        for p in rep["parameters"]:
            q = e["parameters"][p]
            print(
                f"  {p:<10} {fmt(q['fontsession']):>11} {fmt(q['nearest']):>8} {fmt(q['best']):>6}  "
                f"{q['beats_nearest']:>4}/{e['fonts']:<4}"
            )
        g = e["regret"]
        print(
            f"  regret (IoU − nearest template's): mean {fmt(g['mean'])}, worst {fmt(g['worst'])}, "
            f"{g['below_0.02']} font(s) more than 0.02 below; worst: "
            + ", ".join(f"{f.split('-400')[0]} {fmt(x)} ({t.split('-400')[0]})" for f, x, t in e["worst_regret"])
        )
        print("  per category (fontsession / nearest), stem_ends · contrast · regret:")
        for cat, c in e["by_category"].items():
            se, co = c["parameters"]["stem_ends"], c["parameters"]["contrast"]
            print(
                f"    {cat:<8} {c['fonts']:>2}  {fmt(se['fontsession'])}/{fmt(se['nearest'])}  "
                f"{fmt(co['fontsession'])}/{fmt(co['nearest'])}  {fmt(c['regret']['mean'])}"
            )
    if rep.get("targets"):
        print("\ntargets (issue 19):")
        for t in rep["targets"]:
            print(f"  {'met    ' if t['met'] else 'NOT met'}  {t['target']}: {t['figure']}")
    print(
        f"\n{rep['seconds']:.0f} s with {rep['jobs']} processes"
        + (f"; sheet {rep['sheet']['output']}" if rep.get("sheet") else "")
    )


def draw_stem_ends(
    bench: Bench, fonts: dict[str, CorpusFont], rows: list[dict], chars: str, out: Path, px: float = 56.0
) -> dict:
    """The fonts whose stem ends are furthest from the truth: ``I l n i`` generated (black),
    true (blue), nearest template (grey), one font a line."""
    from PIL import Image, ImageDraw, ImageFont

    from ..engine.glyphs.outline import open_font, polygons
    from ..errors import FontsessionError
    from .common import glyph_image

    have = [r for r in rows if (r["sets"].get(chars, {}).get("errors") or {}).get("stem_ends") is not None]
    worst = sorted(have, key=lambda r: -r["sets"][chars]["errors"]["stem_ends"])[:SHEET_FONTS]
    top, bottom = 1.35, -0.4
    line_h = int((top - bottom) * px) + 22
    width = int(3 * len(SHEET_CHARS) * 0.9 * px + 3 * 24 + 40)
    img = Image.new("RGB", (width, max(1, len(worst)) * line_h + 10), "white")
    draw = ImageDraw.Draw(img)
    font = ImageFont.load_default()

    opened: dict = {}

    def real_of(path, ch):
        try:
            if path not in opened:
                opened[path] = open_font(path)
            return polygons(opened[path].outline(ch))
        except FontsessionError:  # a font or glyph that cannot be read: drawn as nothing
            return []

    for k, r in enumerate(worst):
        s = r["sets"][chars]
        y0 = 10 + k * line_h
        draw.text(
            (10, y0),
            f"{r['font']} ({r['category']}) from {chars}: stem ends error "
            f"{s['errors']['stem_ends']:.3f}, nearest {s['nearest']['template']} "
            f"{s['nearest']['errors']['stem_ends']:.3f}",
            fill="black",
            font=font,
        )
        base = y0 + 14 + top * px
        x = 10.0
        near_path = bench.fonts[s["nearest"]["template"]].path
        lines = (
            ((0, 0, 0), [s["sheet"].get(ch, []) for ch in SHEET_CHARS]),
            ((20, 70, 200), [real_of(fonts[r["font"]].path, ch) for ch in SHEET_CHARS]),
            ((150, 150, 150), [real_of(near_path, ch) for ch in SHEET_CHARS]),
        )
        for colour, glyphs in lines:
            for contours in glyphs:
                mask, off = glyph_image(contours, px, top, bottom)
                if mask is not None:
                    img.paste(Image.new("RGB", mask.size, colour), (int(x + off), int(base - top * px)), mask)
                x += 0.9 * px
            x += 24
    out.parent.mkdir(parents=True, exist_ok=True)
    img.save(out)
    return {"output": str(out), "fonts": [r["font"] for r in worst], "size": list(img.size)}


def run(args, bench: Bench) -> tuple[dict, object]:
    """``bench fidelity`` from parsed arguments: (report, printer)."""
    from .examples import DEFAULT_CORPUS

    corpus = load_corpus(args.corpus or DEFAULT_CORPUS)
    rep = run_fidelity(
        bench,
        corpus,
        jobs=args.jobs,
        limit=args.limit,
        solver=(args.solver if args.solver in ("fast", "paper") else "fast"),
        example_sets=parse_sets(args.sets),
        sheet=Path(args.output) if args.output else None,
    )
    return rep, print_fidelity
