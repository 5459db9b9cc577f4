"""``fontsession bench copies``: which glyphs of a generated font are one template's own (issue 24).

For every corpus font, from each example set (default ``A K M g``), the font is generated as
``generate`` makes it (:func:`~fontsession.pipeline.font_spec`: every character, the borrowed
and built ones too) and each glyph that is not an example or a composite (an accented letter is
its base and mark: in the style when they are) is rasterised in a frame normalised by the cap
height (:func:`~.common.raster`, each centred on its ink box) and compared with the same
character of the three templates that weigh most in the blend. A glyph whose raster IoU with one
of them is at least :data:`COPY_IOU` is a *copy* of that template's. The issue's figure counts
them on the fonts whose blend gives no template more than :data:`HALF` of the weight (a blend
that is mostly one template rightly looks like it); blended glyphs there score 0.75–0.85
against their nearest template. Each copy is reported with why: *borrowed* — the character
has no skeleton model and is that template's outline as drawn —, *alike* — generated, and the
two weightiest templates draw it alike (IoU ≥ :data:`COPY_IOU` between them: an ``I``, a
period), so that any blend is as alike to each — or with no why, *generated*.
"""

from __future__ import annotations

import time
from collections import Counter

import numpy as np

from .common import Bench, fmt, iou_masks, log_line, raster, rounded
from .corpus import CorpusFont, generate_from, load_corpus, map_fonts

#: A glyph at least this alike (raster IoU) to a template's is a copy of it.
COPY_IOU = 0.95
#: The issue's fonts: those whose blend gives no template more than this share of the weight.
HALF = 0.5
#: How many of the weightiest templates each glyph is compared with.
TOP = 3
#: The example sets measured by default.
SETS = ("AKMg",)

_STATE: dict = {}


def _polygons_of(shape, spec) -> list[np.ndarray]:
    """A glyph of ``spec`` as polygons in cap units (an outline flattened; composites: none)."""
    from ..engine.glyphs.outline import flatten_commands

    cap = float(spec.cap_height)
    if shape.outline is not None:
        return [p / cap for p in flatten_commands(list(shape.outline), 0.5)]
    return [np.asarray(c, dtype=np.float64) / cap for c in shape.contours]


def _template_raster(tid: str, ch: str):
    """The raster of template ``tid``'s ``ch`` (its latin file, else its other subsets), or None."""
    from ..engine.glyphs.outline import open_font, polygons

    cache = _STATE.setdefault("rasters", {})
    key = (tid, ch)
    if key not in cache:
        font = _STATE["by_id"][tid]
        got = None
        for path in (font.path, *font.ext_paths):
            try:
                src = _STATE.setdefault("sources", {}).get(path) or open_font(path)
                _STATE["sources"][path] = src
                if src.has(ch):
                    polys = polygons(src.outline(ch))
                    got = raster(polys) if polys else None
                    break
            except Exception:  # a glyph that cannot be read: nothing to compare with
                break
        cache[key] = got
    return cache[key]


def _templates_agree(top: list[str], ch: str) -> bool:
    """Whether the two weightiest templates that draw ``ch`` draw it alike (IoU ≥ :data:`COPY_IOU`):
    then any blend of them is as alike to each, and being alike says nothing of copying."""
    have = [r for r in (_template_raster(t, ch) for t in top) if r is not None][:2]
    return len(have) == 2 and iou_masks(*have) >= COPY_IOU


def run_font(index: int) -> dict:
    from .. import pipeline

    bench: Bench = _STATE["bench"]
    font: CorpusFont = _STATE["corpus"][index]
    row = {"font": font.id, "category": font.category, "sets": {}}
    t0 = time.perf_counter()
    for chars in _STATE["sets"]:
        try:
            gen = generate_from(bench, font, chars, "fast")
            spec = pipeline.font_spec(gen)
        except Exception as exc:  # a font the engine cannot make: reported, the others go on
            row["sets"][chars] = {"error": str(exc)}
            continue
        w = np.asarray(gen.estimate.skin_weights)
        ids = list(gen.templates.set.ids)
        top = [ids[i] for i in np.argsort(-w)[:TOP] if w[i] > 1e-4]
        examples = {ex.char for ex in gen.examples}
        checked, copies = 0, []
        for g in spec.glyphs:
            if g.char in examples or g.components or g.char.isspace():
                continue
            polys = _polygons_of(g, spec)
            if not polys:
                continue
            mine = raster(polys)
            best, who = 0.0, None
            for tid in top:
                theirs = _template_raster(tid, g.char)
                if theirs is not None:
                    v = iou_masks(mine, theirs)
                    if v > best:
                        best, who = v, tid
            checked += 1
            if best >= COPY_IOU:
                kind = "borrowed" if g.outline is not None else "generated"
                if kind == "generated" and _templates_agree(top, g.char):
                    kind = "alike"  # generated, and the templates draw it alike (an I, a period)
                copies.append({"char": g.char, "template": who, "iou": rounded(best), "kind": kind})
        row["sets"][chars] = {
            "max_weight": rounded(float(w.max())),
            "checked": checked,
            "copies": copies,
        }
    row["seconds"] = rounded(time.perf_counter() - t0, 2)
    return row


def summarise(rows: list[dict], sets) -> dict:
    out = {}
    for chars in sets:
        cells = [(r, r["sets"].get(chars, {})) for r in rows]
        ok = [(r, c) for r, c in cells if "checked" in c]
        mixed = [(r, c) for r, c in ok if c["max_weight"] <= HALF]
        copies = [x for _, c in mixed for x in c["copies"]]
        by_char = Counter(x["char"] for x in copies)
        out[chars] = {
            "fonts": len(ok),
            "failed": len(cells) - len(ok),
            "mixed_fonts": len(mixed),
            "checked": sum(c["checked"] for _, c in mixed),
            "copies": len(copies),
            "fonts_with_copies": sum(1 for _, c in mixed if c["copies"]),
            "by_kind": dict(Counter(x["kind"] for x in copies)),
            "by_char": dict(by_char.most_common()),
            "borrowed_chars": "".join(sorted({x["char"] for x in copies if x["kind"] == "borrowed"})),
            "generated_chars": "".join(sorted({x["char"] for x in copies if x["kind"] == "generated"})),
            "alike_chars": "".join(sorted({x["char"] for x in copies if x["kind"] == "alike"})),
            "all_fonts_copies": sum(len(c["copies"]) for _, c in ok),
        }
    return out


def run_copies(bench: Bench, corpus: list[CorpusFont], *, jobs=None, limit=None, sets=SETS) -> dict:
    t0 = time.perf_counter()
    fonts = corpus[:limit] if limit else list(corpus)
    log_line(f"copies: {len(fonts)} fonts, from {', '.join(sets)}")
    _STATE.update(bench=bench, corpus=fonts, sets=tuple(sets), by_id={f.id: f for f in bench.templates.fonts})
    rows, jobs = map_fonts(run_font, fonts, jobs, _progress)
    return {
        "measure": "copies",
        "copy_iou": COPY_IOU,
        "half": HALF,
        "examples": list(sets),
        "fonts": len(fonts),
        "jobs": jobs,
        "summary": summarise(rows, sets),
        "rows": rows,
        "seconds": rounded(time.perf_counter() - t0, 2),
    }


def _progress(row: dict, k: int, total: int) -> None:
    cells = "  ".join(
        f"{c} " + (f"{len(s['copies'])} copies (max weight {fmt(s['max_weight'], 2)})" if "copies" in s else "FAILED")
        for c, s in row["sets"].items()
    )
    log_line(f"[{k}/{total}] {row['font']}: {cells}  ({row.get('seconds', 0):.0f} s)")


def print_copies(rep: dict) -> None:
    print(
        f"Copies of one template's glyph (raster IoU ≥ {rep['copy_iou']} with one of the {TOP} weightiest "
        f"templates, frame normalised by cap height) on {rep['fonts']} unseen fonts"
    )
    for chars, s in rep["summary"].items():
        print(
            f"  from {chars}: {s['mixed_fonts']} of {s['fonts']} fonts give no template more than {rep['half']:.0%} "
            f"of the weight; there {s['copies']} copies in {s['checked']} glyphs, in {s['fonts_with_copies']} fonts; "
            f"over all {s['fonts']} fonts {s['all_fonts_copies']}"
            + (f"; {s['failed']} fonts failed" if s["failed"] else "")
        )
        if s["borrowed_chars"]:
            print(f"    borrowed, no skeleton model (why): {' '.join(s['borrowed_chars'])}")
        if s["alike_chars"]:
            print(f"    generated, drawn alike by the two weightiest templates (why): {' '.join(s['alike_chars'])}")
        if s["generated_chars"]:
            print(f"    generated yet a copy, no why: {' '.join(s['generated_chars'])}")
        kinds = s["by_kind"]
        unexplained = kinds.get("generated", 0)
        print(
            f"    copies by why: borrowed {kinds.get('borrowed', 0)}, templates alike {kinds.get('alike', 0)}, "
            f"none {unexplained}; target (no copy, but where said why): {'met' if not unexplained else 'not met'}"
        )
        if s["by_char"]:
            print("    most often: " + ", ".join(f"{c} {n}" for c, n in list(s["by_char"].items())[:12]))
    print(f"  ({rep['seconds']:.0f} s, {rep['jobs']} processes)")


def run(args, bench: Bench) -> tuple[dict, object]:
    """``bench copies`` from parsed arguments: (report, printer)."""
    from .examples import DEFAULT_CORPUS
    from .fidelity import parse_sets

    corpus = load_corpus(args.corpus or DEFAULT_CORPUS)
    sets = parse_sets(args.sets) if args.sets else SETS
    return run_copies(bench, corpus, jobs=args.jobs, limit=args.limit, sets=sets), print_copies
