"""The benchmark (DESIGN.md §6): quality, consistency and speed, plus a specimen sheet.

    fontsession bench quality      [--limit N] [--solver fast|paper|both] [--paper-time S] [--json]
    fontsession bench consistency  [--limit N] [--solver ...] [--json]
    fontsession bench speed        [--limit N] [--solver ...] [--paper-time S] [--json]
    fontsession bench sheet -o OUT.png
    fontsession bench session      [--json]   (fontsession/bench_session.py)

All take ``--templates DIR`` and ``--cache FILE`` like the rest of the CLI and
use the same template cache (the first run on a fresh cache converts the
templates: about 40–60 s on 2 cores).

How shapes are compared (:func:`raster`, :func:`iou`): contours in cap-height
units (baseline y = 0), each glyph centred on the centre of its own bounding
box, filled with the nonzero rule (FreeType, via fontTools' FreeTypePen) at
64 px per cap height on a fixed 2.2 × 2.0 cap canvas — room for the widest
template glyph (≈ 1.7 cap, Arvo's W) and the deepest (≈ 1.5 cap, Courier
Prime's j).  The score is the IoU of the filled pixels.  Centring removes
placement (side bearings, baseline shifts) from the score; size, proportion,
weight and shape remain.

* ``quality`` — leave one template out; give the program its "A" (and, as a
  second run, its "A", "K", "M", "g"), generate, and score every other letter
  A–Z a–z against the held-out font's own.  Baselines from the template
  fonts alone: *nearest* (the other template whose example letters best
  match the held-out one's, used as is for every letter) and *oracle* (the
  other template with the best mean over the scored letters, chosen with
  hindsight).
* ``consistency`` (paper §6.3) — for five held-out templates, generate from
  A, M, F and K alone; the mean pairwise IoU of the four fonts over all other
  letters (1.0 = the same font whichever letter was given).
* ``speed`` — per-stage seconds of both solvers side by side, their
  penalties (the fast solver must not end higher than the paper's search),
  and one end-to-end run.
* ``sheet`` — generated alphabets from "A" and from "AKMg" above the true
  font's alphabet, for four held-out templates.

Run times measured on the 2-core development machine, warm cache (while
other work shared the cores, load ≈ 2.5–3.5): ``quality`` (fast, 36
templates × 2 example sets = 72 generations, ≈ 1 s each, plus ≈ 15 s to
rasterise every template's real letters) ≈ 1 min 40 s; ``quality --solver
both`` adds ≈ 12.4 s per generation at the default 10 s paper limit (≈ 15 min
more; ``--paper-time 1`` ≈ 1.5 s each, ≈ 2 min more); ``consistency`` (fast,
5 templates × 4 letters) ≈ 25 s; ``speed`` (3 templates × 2 example sets ×
both solvers, default paper limit) ≈ 1 min 40 s; ``sheet`` ≈ 17 s.

``--json`` prints exactly one JSON object on stdout; progress goes to stderr.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import shutil
import string
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from itertools import combinations
from pathlib import Path

LETTERS = string.ascii_uppercase + string.ascii_lowercase
PX_PER_CAP = 64
CANVAS = (2.2, 2.0)            # cap units: width, height, around the glyph's bbox centre
EXAMPLE_SETS = ("A", "AKMg")
CONSISTENCY_TEMPLATES = ("lora-400-normal", "roboto-400-normal", "roboto-slab-400-normal",
                         "nunito-400-normal", "playfair-display-400-normal")
CONSISTENCY_CHARS = "AMFK"
SPEED_TEMPLATES = ("roboto-400-normal", "lora-400-normal", "playfair-display-400-normal",
                   "roboto-slab-400-normal", "nunito-400-normal")
SHEET_TEMPLATES = ("roboto-400-normal", "lora-400-normal", "roboto-slab-400-normal",
                   "playfair-display-400-normal")
PAPER_FIGURES = {"skeleton_match": "1-1.4 s", "style_match": "5.6-9.5 s", "whole_font": "63-70 s"}
DEFAULT_PAPER_TIME = 10.0


# -- rasterising and IoU ---------------------------------------------------------------------


def _pen(contours, transform=None):
    from fontTools.pens.freetypePen import FreeTypePen
    from fontTools.pens.transformPen import TransformPen

    pen = FreeTypePen(None)
    out = TransformPen(pen, transform) if transform is not None else pen
    for c in contours:
        out.moveTo((float(c[0][0]), float(c[0][1])))
        for p in c[1:]:
            out.lineTo((float(p[0]), float(p[1])))
        out.closePath()
    return pen


def _clean(contours):
    import numpy as np

    out = []
    for c in contours:
        a = np.asarray(c, dtype=np.float64).reshape(-1, 2)
        if len(a) >= 3 and np.all(np.isfinite(a)):
            out.append(a)
    return out


def _canvas_px(px: float, canvas: tuple[float, float]) -> tuple[int, int]:
    """Canvas size in pixels, rounded up to even numbers so that its centre is a pixel corner."""
    return 2 * math.ceil(canvas[0] * px / 2), 2 * math.ceil(canvas[1] * px / 2)


def raster(contours, px: float = PX_PER_CAP, canvas: tuple[float, float] = CANVAS):
    """The filled pixels (nonzero rule) of closed polygons, centred on their bounding box.

    ``contours`` are (N, 2) point arrays in cap-height units, y up.  Returns a
    boolean array of shape (canvas[1]·px, canvas[0]·px) (rounded up to even
    sizes: 128 × 142 by default), row 0 at the top; a pixel is filled when
    FreeType covers at least half of it.
    """
    import numpy as np

    w, h = _canvas_px(px, canvas)
    cs = _clean(contours)
    if not cs:
        return np.zeros((h, w), dtype=bool)
    pts = np.concatenate(cs)
    cx, cy = (pts.min(axis=0) + pts.max(axis=0)) / 2.0
    pen = _pen(cs)
    arr = pen.array(width=w, height=h, transform=(px, 0, 0, px, w / 2.0 - cx * px, h / 2.0 - cy * px),
                    contain=False)
    return np.asarray(arr) >= 0.5


def iou_masks(a, b) -> float:
    """|A∩B| / |A∪B| of two boolean rasters; two empty rasters are identical (1.0)."""
    import numpy as np

    union = int(np.count_nonzero(a | b))
    if union == 0:
        return 1.0
    return int(np.count_nonzero(a & b)) / union


def iou(contours_a, contours_b, px: float = PX_PER_CAP, canvas: tuple[float, float] = CANVAS) -> float:
    """IoU of two glyphs' filled areas, each centred on its own bounding box (DESIGN §6)."""
    return iou_masks(raster(contours_a, px, canvas), raster(contours_b, px, canvas))


# -- the benchmark context ---------------------------------------------------------------------


def _log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


class Bench:
    """Templates, the real glyphs of every template as rasters, and held-out generation."""

    def __init__(self, templates_dir: str | None = None, cache_path: str | None = None):
        from . import pipeline
        from .store.template_db import stderr_progress

        self.templates_dir = templates_dir
        self.cache_path = cache_path
        cache = None
        if cache_path:
            from .store.cache import TemplateCache

            cache = TemplateCache(cache_path)
        t0 = time.perf_counter()
        try:
            self.templates = pipeline.load_templates(Path(templates_dir) if templates_dir else None, cache,
                                                     progress=stderr_progress())
        finally:
            if cache is not None:
                cache.close()
        self.load_seconds = time.perf_counter() - t0
        _log(f"templates: {len(self.templates.fonts)} loaded in {self.load_seconds:.1f} s "
             f"({self.templates.computed} conversions computed)")
        self.ids = list(self.templates.set.ids)
        self.fonts = {f.id: f for f in self.templates.fonts}
        self._sources: dict = {}
        self._real: dict[tuple[str, str], object] = {}
        self._real_contours: dict[tuple[str, str], object] = {}
        self._pairs: dict[str, object] = {}

    # real glyphs

    def source(self, tid: str):
        from .engine.glyphs.outline import open_font

        if tid not in self._sources:
            self._sources[tid] = open_font(self.fonts[tid].path)
        return self._sources[tid]

    def real_contours(self, tid: str, ch: str):
        """The template's own glyph as polygons in cap units, or None if it lacks it."""
        from .engine.glyphs.outline import polygons
        from .errors import FontsessionError

        key = (tid, ch)
        if key not in self._real_contours:
            src = self.source(tid)
            got = None
            if src.has(ch):
                try:
                    outline = src.outline(ch)
                    got = (polygons(outline), outline.advance)
                except FontsessionError:
                    got = None
            self._real_contours[key] = got
        return self._real_contours[key]

    def real(self, tid: str, ch: str):
        """The template's glyph as a raster (cached), or None."""
        key = (tid, ch)
        if key not in self._real:
            got = self.real_contours(tid, ch)
            self._real[key] = None if got is None else raster(got[0])
        return self._real[key]

    def pairs(self, ch: str):
        """(n, n) IoU between the real glyphs ``ch`` of every two templates (NaN where one lacks it)."""
        import numpy as np

        if ch not in self._pairs:
            n = len(self.ids)
            masks = [self.real(t, ch) for t in self.ids]
            have = np.array([m is not None for m in masks])
            size = next((m.size for m in masks if m is not None), 0)
            flat = np.zeros((n, size), dtype=np.float32)
            for i, m in enumerate(masks):
                if m is not None:
                    flat[i] = m.ravel()
            inter = flat @ flat.T
            area = flat.sum(axis=1)
            union = area[:, None] + area[None, :] - inter
            with np.errstate(invalid="ignore", divide="ignore"):
                p = np.where(union > 0, inter / np.maximum(union, 1), 1.0)
            p[~have, :] = np.nan
            p[:, ~have] = np.nan
            self._pairs[ch] = p
        return self._pairs[ch]

    # generation

    def left_out(self, tid: str, family: bool = False) -> list[str]:
        """The templates a held-out ``tid`` takes out of the database: itself, or (``family``)
        every template of its family — Roboto Thin and Black blend to Roboto Regular, which
        no font outside the database has to lean on."""
        if not family:
            return [tid]
        fam = self.fonts[tid].family
        return [f.id for f in self.templates.fonts if f.family == fam]

    def held_out(self, tid: str, family: bool = False):
        out = set(self.left_out(tid, family))
        ts = self.templates.set.without(*out)
        return dataclasses.replace(self.templates, fonts=[f for f in self.templates.fonts if f.id not in out],
                                   set=ts)

    def examples(self, tid: str, chars: str):
        from . import pipeline

        return pipeline.parse_spec(f"{self.fonts[tid].path}:{chars}")

    def generate(self, tid: str, chars: str, solver: str, paper_time: float, held=None):
        from . import pipeline

        held = held if held is not None else self.held_out(tid)
        ex = self.examples(tid, chars)
        with _paper_time(solver, paper_time) as kw:
            return pipeline.generate(ex, held, solver, **kw)


@contextmanager
def _paper_time(solver: str, seconds: float | None):
    """Keyword arguments that pass the paper search's time limit to ``generate``."""
    yield {} if solver != "paper" or seconds is None else {"paper_time_limit": seconds}


def _solvers(arg: str | None, default: str) -> list[str]:
    arg = arg or default
    return ["fast", "paper"] if arg == "both" else [arg]


def _mean(xs):
    xs = [x for x in xs if x is not None and not (isinstance(x, float) and math.isnan(x))]
    return sum(xs) / len(xs) if xs else float("nan")


def _r(x, nd=4):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return None
    return round(float(x), nd)


def _fmt(x, nd=3):
    return "  -  " if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{nd}f}"


def _pick(bench: Bench, ids: list[str], limit: int | None, preferred=None) -> list[str]:
    if preferred:
        chosen = [t for t in preferred if t in bench.ids] or list(bench.ids)
    else:
        chosen = list(bench.ids)
    return chosen[:limit] if limit else chosen


# -- quality -------------------------------------------------------------------------------------


def score_generated(bench: Bench, tid: str, gen, letters) -> dict[str, float]:
    out = {}
    for ch in letters:
        g = gen.glyphs.get(ch)
        real = bench.real(tid, ch)
        if g is None or real is None:
            continue
        out[ch] = iou_masks(real, raster(g.contours))
    return out


def baselines(bench: Bench, tid: str, chars: str, letters: list[str], family: bool = False) -> dict:
    """*nearest* (by the example letters) and *oracle* (by all scored letters) for one held-out
    font, from the templates left when it (``family``: its family) is held out."""
    import numpy as np

    i = bench.ids.index(tid)
    out = set(bench.left_out(tid, family))
    others = [j for j, t in enumerate(bench.ids) if t not in out]
    ex_rows = np.array([[bench.pairs(c)[i, j] for j in others] for c in chars if c in LETTERS])
    all_rows = np.array([[bench.pairs(ch)[i, j] for j in others] for ch in letters])
    with np.errstate(all="ignore"):
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            ex_score = np.nanmean(ex_rows, axis=0) if len(ex_rows) else np.full(len(others), np.nan)
            all_score = np.nanmean(all_rows, axis=0) if len(all_rows) else np.full(len(others), np.nan)
    ex_score = np.where(np.isnan(ex_score), -1.0, ex_score)
    all_fill = np.where(np.isnan(all_score), -1.0, all_score)
    near = int(np.argmax(ex_score))
    orac = int(np.argmax(all_fill))
    return {
        "nearest": {"template": bench.ids[others[near]], "match": _r(ex_score[near]), "iou": _r(all_score[near])},
        "oracle": {"template": bench.ids[others[orac]], "iou": _r(all_score[orac])},
        "nearest_per_letter": {ch: _r(all_rows[k, near]) for k, ch in enumerate(letters)},
        "oracle_per_letter": {ch: _r(all_rows[k, orac]) for k, ch in enumerate(letters)},
    }


def run_quality(bench: Bench, *, limit=None, solvers=("fast",), paper_time=DEFAULT_PAPER_TIME,
                example_sets=EXAMPLE_SETS, family: bool = False) -> dict:
    """Leave one template out (``family``: leave its whole family out) and regenerate it."""
    from .errors import FontsessionError

    t_start = time.perf_counter()
    ids = _pick(bench, bench.ids, limit)
    _log("caching the real glyphs of every template …")
    t0 = time.perf_counter()
    for t in bench.ids:
        for ch in LETTERS:
            bench.real(t, ch)
    for ch in LETTERS:
        bench.pairs(ch)
    real_seconds = time.perf_counter() - t0
    rows = []
    for k, tid in enumerate(ids):
        held = bench.held_out(tid, family)
        for chars in example_sets:
            letters_all = [ch for ch in LETTERS if ch not in chars]
            letters = [ch for ch in letters_all if bench.real(tid, ch) is not None]
            row = {"template": tid, "examples": chars, "letters": len(letters),
                   "missing_in_template": [ch for ch in letters_all if ch not in letters]}
            base = baselines(bench, tid, chars, letters, family)
            row["nearest"] = base["nearest"]
            row["oracle"] = base["oracle"]
            per_letter = {"nearest": base["nearest_per_letter"], "oracle": base["oracle_per_letter"]}
            for solver in solvers:
                t1 = time.perf_counter()
                try:
                    gen = bench.generate(tid, chars, solver, paper_time, held)
                except FontsessionError as exc:
                    row[solver] = {"error": str(exc)}
                    _log(f"  {tid} {chars} {solver}: FAILED {exc}")
                    continue
                scores = score_generated(bench, tid, gen, letters)
                from .bench_corpus import excess_summary, glyph_blobs   # (imports this module)

                row[solver] = {
                    "excess_turning": excess_summary(glyph_blobs(gen)),
                    "iou": _r(_mean(scores.values())),
                    "scored": len(scores),
                    "missing_in_generated": [ch for ch in letters if ch not in gen.glyphs],
                    "top_templates": [[t, _r(w, 3)] for t, w in gen.top_templates(3)],
                    "J": _r(gen.estimate.penalty, 6), "I": _r(gen.estimate.skeleton_penalty, 8),
                    "seconds": _r(time.perf_counter() - t1, 3),
                }
                per_letter[solver] = {ch: _r(v) for ch, v in scores.items()}
            row["per_letter"] = per_letter
            rows.append(row)
            _log(f"[{k + 1}/{len(ids)}] {tid} from {chars}: "
                 + "  ".join(f"{s} {_fmt((row[s] or {}).get('iou'))}" for s in solvers)
                 + f"  nearest {_fmt(row['nearest']['iou'])} ({row['nearest']['template']})"
                 + f"  oracle {_fmt(row['oracle']['iou'])} ({row['oracle']['template']})")
    summary = {}
    for chars in example_sets:
        rs = [r for r in rows if r["examples"] == chars]
        ok = [r for r in rs if all("iou" in r.get(s, {}) and r[s]["iou"] is not None for s in solvers)]
        entry = {"templates": len(rs), "failed": len(rs) - len(ok),
                 "letters_per_template": _r(_mean([r["letters"] for r in ok]), 2),
                 "nearest": _r(_mean([r["nearest"]["iou"] for r in ok])),
                 "oracle": _r(_mean([r["oracle"]["iou"] for r in ok]))}
        for s in solvers:
            entry[s] = _r(_mean([r[s]["iou"] for r in ok]))
            entry[f"{s}_beats_nearest"] = sum(r[s]["iou"] > r["nearest"]["iou"] for r in ok)
            entry[f"{s}_beats_oracle"] = sum(r[s]["iou"] > r["oracle"]["iou"] for r in ok)
            entry[f"{s}_missing_letters"] = sum(len(r[s]["missing_in_generated"]) for r in ok)
            shares = [r[s]["excess_turning"]["share_ok"] for r in ok]
            entry[f"{s}_excess_turning"] = {"mean_share_ok": _r(_mean(shares)),
                                            "runs_95": sum(x >= 0.95 for x in shares), "runs": len(shares)}
        # mean over templates, letter by letter
        by_letter = {}
        for ch in LETTERS:
            if ch in chars:
                continue
            by_letter[ch] = {m: _r(_mean([r["per_letter"].get(m, {}).get(ch) for r in ok]))
                             for m in [*solvers, "nearest", "oracle"]}
        entry["per_letter"] = by_letter
        summary[chars] = entry
    return {"measure": "quality", "held_out": "family" if family else "template",
            "px_per_cap": PX_PER_CAP, "canvas_cap": list(CANVAS),
            "solvers": list(solvers), "paper_time_limit": paper_time if "paper" in solvers else None,
            "summary": summary, "templates": rows,
            "seconds": {"load_templates": _r(bench.load_seconds, 2), "real_rasters": _r(real_seconds, 2),
                        "total": _r(time.perf_counter() - t_start, 2)}}


def print_quality(rep: dict) -> None:
    solvers = rep["solvers"]
    what = "family" if rep.get("held_out") == "family" else "template"
    print(f"Quality: leave one {what} out, IoU of filled areas at {rep['px_per_cap']} px/cap "
          f"(mean over templates of the mean over letters)")
    head = f"{'examples':<9} {'templates':>9} {'letters':>7}  " + "  ".join(f"{s:>6}" for s in solvers) \
        + f"  {'nearest':>7}  {'oracle':>6}  " + "  ".join(f"{s + '>nearest':>13}" for s in solvers)
    print(head)
    for chars, e in rep["summary"].items():
        n_ok = e["templates"] - e["failed"]
        print(f"{chars:<9} {n_ok:>9} {_fmt(e['letters_per_template'], 1):>7}  "
              + "  ".join(f"{_fmt(e[s]):>6}" for s in solvers)
              + f"  {_fmt(e['nearest']):>7}  {_fmt(e['oracle']):>6}  "
              + "  ".join(f"{str(e[s + '_beats_nearest']) + '/' + str(n_ok):>13}" for s in solvers))
        if e["failed"]:
            print(f"          ({e['failed']} generation(s) failed; excluded)")
    from .bench_corpus import EXCESS_LIMIT

    for chars, e in rep["summary"].items():
        for s in solvers:
            b = e.get(f"{s}_excess_turning")
            if b:
                print(f"excess turning from {chars} ({s}): mean share of glyphs ≤ {EXCESS_LIMIT} {_fmt(b['mean_share_ok'])}; "
                      f"templates with ≥ 95%: {b['runs_95']}/{b['runs']}")
    print()
    print("Per template (fontsession vs nearest vs oracle):")
    w = max((len(r["template"]) for r in rep["templates"]), default=8)
    for r in rep["templates"]:
        cells = "  ".join(f"{s} {_fmt(r[s].get('iou')) if 'iou' in r[s] else 'FAILED'}" for s in solvers)
        print(f"  {r['template']:<{w}} {r['examples']:<5} {cells}  nearest {_fmt(r['nearest']['iou'])} "
              f"({r['nearest']['template']})  oracle {_fmt(r['oracle']['iou'])} ({r['oracle']['template']})")
    print()
    for chars, e in rep["summary"].items():
        s = solvers[0]
        worst = sorted((v[s], ch) for ch, v in e["per_letter"].items() if v[s] is not None)[:8]
        print(f"Worst letters from {chars} ({s}): " + "  ".join(f"{ch} {v:.3f}" for v, ch in worst))
    sec = rep["seconds"]
    print(f"\n{sec['total']:.0f} s (templates {sec['load_templates']:.1f} s, real rasters {sec['real_rasters']:.1f} s)")


# -- consistency -------------------------------------------------------------------------------


def run_consistency(bench: Bench, *, limit=None, solvers=("fast",), paper_time=DEFAULT_PAPER_TIME,
                    chars=CONSISTENCY_CHARS) -> dict:
    from .errors import FontsessionError

    t_start = time.perf_counter()
    ids = _pick(bench, bench.ids, limit, CONSISTENCY_TEMPLATES)
    letters = [ch for ch in LETTERS if ch not in chars]
    rows = []
    for tid in ids:
        held = bench.held_out(tid)
        for solver in solvers:
            masks, errors, vs_truth, tops = {}, {}, {}, {}
            for c in chars:
                try:
                    gen = bench.generate(tid, c, solver, paper_time, held)
                except FontsessionError as exc:
                    errors[c] = str(exc)
                    continue
                masks[c] = {ch: raster(gen.glyphs[ch].contours) for ch in letters if ch in gen.glyphs}
                vs_truth[c] = _r(_mean([iou_masks(m, bench.real(tid, ch)) for ch, m in masks[c].items()
                                        if bench.real(tid, ch) is not None]))
                tops[c] = [[t, _r(w, 3)] for t, w in gen.top_templates(3)]
            pairs = {}
            for a, b in combinations(list(masks), 2):
                common = [ch for ch in letters if ch in masks[a] and ch in masks[b]]
                pairs[a + b] = _r(_mean([iou_masks(masks[a][ch], masks[b][ch]) for ch in common]))
            row = {"template": tid, "solver": solver, "consistency": _r(_mean(pairs.values())),
                   "pairs": pairs, "vs_truth": vs_truth, "top_templates": tops, "errors": errors}
            rows.append(row)
            _log(f"{tid} ({solver}): consistency {_fmt(row['consistency'])}  vs truth "
                 + " ".join(f"{c} {_fmt(v)}" for c, v in vs_truth.items())
                 + (f"  failed: {', '.join(errors)}" if errors else ""))
    overall = {s: _r(_mean([r["consistency"] for r in rows if r["solver"] == s])) for s in solvers}
    return {"measure": "consistency", "examples": list(chars), "letters": len(letters), "solvers": list(solvers),
            "overall": overall, "templates": rows, "seconds": _r(time.perf_counter() - t_start, 2)}


def print_consistency(rep: dict) -> None:
    chars = rep["examples"]
    pair_names = ["".join(p) for p in combinations(chars, 2)]
    print(f"Consistency (paper §6.3): fonts generated from {', '.join(chars)} alone, mean pairwise IoU "
          f"over the other {rep['letters']} letters")
    w = max((len(r["template"]) for r in rep["templates"]), default=8)
    print(f"{'template':<{w}} {'solver':<6} {'mean':>6}  " + " ".join(f"{p:>5}" for p in pair_names)
          + "   vs truth: " + " ".join(f"{c:>5}" for c in chars))
    for r in rep["templates"]:
        print(f"{r['template']:<{w}} {r['solver']:<6} {_fmt(r['consistency']):>6}  "
              + " ".join(f"{_fmt(r['pairs'].get(p)):>5}" for p in pair_names) + "             "
              + " ".join(f"{_fmt(r['vs_truth'].get(c)):>5}" for c in chars)
              + (f"  failed: {', '.join(r['errors'])}" if r["errors"] else ""))
    print("overall: " + "  ".join(f"{s} {_fmt(v)}" for s, v in rep["overall"].items())
          + f"   ({rep['seconds']:.0f} s)")


# -- speed ------------------------------------------------------------------------------------------


STAGES = ("convert", "skeleton_match", "style_match", "generate")


def end_to_end(bench: Bench, tid: str, chars: str, solvers, paper_time) -> dict:
    """``fontsession generate`` as a user runs it: a subprocess, warm cache, the template not held out."""
    out: dict = {"template": tid, "examples": chars,
                 "how": "fontsession generate (subprocess, warm cache, template NOT held out)"}
    spec = f"{bench.fonts[tid].path}:{chars}"
    exe = Path(sys.executable).with_name("fontsession")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "fontsession.cli"]
    tmp = Path(tempfile.mkdtemp(prefix="fontsession-bench-"))
    try:
        for s in solvers:
            args = [*cmd, "generate", "-o", str(tmp / f"{s}.otf"), "--example", spec, "--solver", s]
            if bench.templates_dir:
                args += ["--templates", bench.templates_dir]
            if bench.cache_path:
                args += ["--cache", bench.cache_path]
            t0 = time.perf_counter()
            proc = subprocess.run(args, capture_output=True, text=True)
            out[s] = {"seconds": _r(time.perf_counter() - t0, 2), "returncode": proc.returncode}
            if proc.returncode:
                out[s]["stderr"] = proc.stderr.strip()[-500:]
        return out
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def run_speed(bench: Bench, *, limit=None, solvers=("fast", "paper"), paper_time=DEFAULT_PAPER_TIME,
              example_sets=EXAMPLE_SETS) -> dict:
    from .errors import FontsessionError

    t_start = time.perf_counter()
    ids = _pick(bench, bench.ids, limit or 3, SPEED_TEMPLATES)
    rows = []
    for tid in ids:
        held = bench.held_out(tid)
        for chars in example_sets:
            row = {"template": tid, "examples": chars}
            for s in solvers:
                t0 = time.perf_counter()
                try:
                    gen = bench.generate(tid, chars, s, paper_time, held)
                except FontsessionError as exc:
                    row[s] = {"error": str(exc)}
                    continue
                total = time.perf_counter() - t0
                sec = {k: _r(gen.seconds.get(k), 4) for k in STAGES}
                row[s] = {**sec, "estimation": _r(gen.seconds.get("skeleton_match", 0)
                                                  + gen.seconds.get("style_match", 0), 4),
                          "total": _r(total, 3), "J": _r(gen.estimate.penalty, 6),
                          "J_optimum": _r(gen.estimate.optimum_penalty, 6),
                          "I": _r(gen.estimate.skeleton_penalty, 8), "evaluations": gen.estimate.evaluations,
                          "glyphs": len(gen.glyphs)}
            rows.append(row)
            _log(f"{tid} from {chars}: " + "  ".join(
                f"{s} {row[s].get('total', 'FAILED')} s J={row[s].get('J')}" for s in solvers))
    summary: dict = {}
    for s in solvers:
        ok = [r[s] for r in rows if "total" in r[s]]
        summary[s] = {k: _r(_mean([x[k] for x in ok]), 4) for k in (*STAGES, "estimation", "total")}
    if "fast" in solvers and "paper" in solvers:
        both = [r for r in rows if "total" in r["fast"] and "total" in r["paper"]]
        ratios = [r["paper"]["estimation"] / max(r["fast"]["estimation"], 1e-9) for r in both]
        summary["paper_over_fast_estimation"] = _r(_mean(ratios), 1)
        # the solvers' optima: a consensus or a posterior mean moves the fast weights off theirs
        # on purpose (and the paper's search stays pure)
        summary["fast_J_le_paper"] = sum(r["fast"]["J_optimum"] <= r["paper"]["J_optimum"] * (1 + 1e-9) + 1e-12
                                         for r in both)
        summary["fast_I_le_paper"] = sum(r["fast"]["I"] <= r["paper"]["I"] * (1 + 1e-9) + 1e-12 for r in both)
        summary["compared"] = len(both)
    _log("end to end …")
    e2e = end_to_end(bench, ids[0], EXAMPLE_SETS[0], solvers, paper_time)
    return {"measure": "speed", "solvers": list(solvers), "paper_time_limit": paper_time,
            "templates_in_database": len(bench.ids) - 1, "load_templates_warm": _r(bench.load_seconds, 2),
            "rows": rows, "summary": summary, "end_to_end": e2e, "paper_figures": PAPER_FIGURES,
            "seconds": _r(time.perf_counter() - t_start, 2)}


def print_speed(rep: dict) -> None:
    solvers = rep["solvers"]
    print(f"Speed: seconds per stage, {rep['templates_in_database']} templates in the database "
          f"(paper search time limit {rep['paper_time_limit']} s)")
    w = max((len(r["template"]) for r in rep["rows"]), default=8)
    print(f"{'template':<{w}} {'ex':<5} {'solver':<6} {'convert':>8} {'skeleton':>9} {'style':>8} "
          f"{'synth':>7} {'total':>7} {'J':>10} {'J optimum':>10} {'I':>11}")
    for r in rep["rows"]:
        for s in solvers:
            x = r[s]
            if "total" not in x:
                print(f"{r['template']:<{w}} {r['examples']:<5} {s:<6} FAILED {x.get('error')}")
                continue
            print(f"{r['template']:<{w}} {r['examples']:<5} {s:<6} {x['convert']:>8.3f} {x['skeleton_match']:>9.4f} "
                  f"{x['style_match']:>8.3f} {x['generate']:>7.3f} {x['total']:>7.2f} {x['J']:>10.4f} "
                  f"{x.get('J_optimum', x['J']):>10.4f} {x['I']:>11.3e}")
    sm = rep["summary"]
    print()
    for s in solvers:
        m = sm[s]
        print(f"mean {s:<6} convert {_fmt(m['convert'])}  skeleton match {_fmt(m['skeleton_match'], 4)}  "
              f"style match {_fmt(m['style_match'])}  synthesis {_fmt(m['generate'])}  total {_fmt(m['total'], 2)} s")
    if "paper_over_fast_estimation" in sm:
        print(f"estimation time paper/fast: ×{sm['paper_over_fast_estimation']}; "
              f"fast J ≤ paper J at their optima in {sm['fast_J_le_paper']}/{sm['compared']}, "
              f"fast I ≤ paper I in {sm['fast_I_le_paper']}/{sm['compared']}")
    pf = rep["paper_figures"]
    print(f"paper (Java, 2 GHz, 32 templates): skeleton match {pf['skeleton_match']}, style match "
          f"{pf['style_match']}, whole font {pf['whole_font']}")
    e = rep["end_to_end"]
    print(f"end to end ({e['how']}; {e['template']} from {e['examples']}): "
          + "  ".join(f"{s} {e[s]['seconds']} s" + (f" (exit {e[s]['returncode']})" if e[s].get("returncode") else "")
                      for s in solvers if s in e))
    print(f"templates load (warm) {rep['load_templates_warm']} s; bench {rep['seconds']:.0f} s")


# -- specimen sheet ------------------------------------------------------------------------------


def _glyph_image(contours, px: float, top: float, bottom: float):
    """(mask as a PIL 'L' image, x offset in px of its left edge from the glyph origin)."""
    import numpy as np
    from PIL import Image

    cs = _clean(contours)
    if not cs:
        return None, 0
    pts = np.concatenate(cs)
    x0 = math.floor(pts[:, 0].min() * px) - 1
    x1 = math.ceil(pts[:, 0].max() * px) + 1
    w, h = max(1, x1 - x0), int(round((top - bottom) * px))
    arr = _pen(cs).array(width=w, height=h, transform=(px, 0, 0, px, -x0, -bottom * px), contain=False)
    return Image.fromarray((np.clip(arr, 0, 1) * 255).astype(np.uint8), "L"), x0


def _draw_line(img, draw, glyphs, x: float, baseline: float, px: float, top: float, bottom: float,
               gap: float = 0.08):
    """Draw (contours, advance, colour) glyphs left to right; returns the x reached."""
    from PIL import Image

    for contours, advance, colour in glyphs:
        mask, off = _glyph_image(contours, px, top, bottom)
        if mask is not None:
            solid = Image.new("RGB", mask.size, colour)
            img.paste(solid, (int(round(x + off)), int(round(baseline - top * px))), mask)
        x += max(advance, 0.2) * px + gap * px
    return x


def run_sheet(bench: Bench, out: Path, *, limit=None, solver="fast", paper_time=DEFAULT_PAPER_TIME,
              example_sets=EXAMPLE_SETS, px: float = 30.0) -> dict:
    from PIL import Image, ImageDraw, ImageFont

    from .errors import FontsessionError

    ids = _pick(bench, bench.ids, limit or 4, SHEET_TEMPLATES)
    top, bottom = 1.35, -0.4
    line_h = (top - bottom) * px + 6
    label_h = 16
    blocks = []
    for tid in ids:
        held = bench.held_out(tid)
        lines = []
        for chars in example_sets:
            try:
                gen = bench.generate(tid, chars, solver, paper_time, held)
            except FontsessionError as exc:
                lines.append((f"from {chars}: FAILED {exc}", []))
                continue
            glyphs = []
            for ch in LETTERS:
                g = gen.glyphs.get(ch)
                if g is None:
                    continue
                glyphs.append((g.contours, g.advance, (200, 40, 30) if g.example else (20, 20, 20)))
            top3 = ", ".join(f"{t} {w:.2f}" for t, w in gen.top_templates(3))
            lines.append((f"generated from {chars} ({solver}; examples in red) - blend: {top3}", glyphs))
        truth = []
        for ch in LETTERS:
            got = bench.real_contours(tid, ch)
            if got is not None:
                truth.append((got[0], got[1], (30, 70, 160)))
        lines.append((f"{tid}: the true font", truth))
        blocks.append((tid, lines))
        _log(f"sheet: {tid}")
    width = 0
    for _, lines in blocks:
        for _, glyphs in lines:
            width = max(width, int(sum(max(a, 0.2) * px + 0.08 * px for _, a, _ in glyphs)))
    width += 40
    height = int(sum(len(lines) * (line_h + label_h) + 18 for _, lines in blocks)) + 30
    img = Image.new("RGB", (width, height), "white")
    draw = ImageDraw.Draw(img)
    try:
        font = ImageFont.load_default(size=13)
    except TypeError:
        font = ImageFont.load_default()
    draw.text((20, 6), f"fontsession bench sheet: held-out templates, generated above, truth below "
                       f"({px:g} px per cap)", fill=(0, 0, 0), font=font)
    y = 30.0
    for tid, lines in blocks:
        for label, glyphs in lines:
            draw.text((20, y), label, fill=(90, 90, 90), font=font)
            y += label_h
            baseline = y + top * px
            for level, shade in ((0.0, (190, 190, 190)), (1.0, (225, 225, 225))):
                yy = baseline - level * px
                draw.line([(20, yy), (width - 20, yy)], fill=shade, width=1)
            _draw_line(img, draw, glyphs, 20.0, baseline, px, top, bottom)
            y += line_h
        y += 18
        draw.line([(10, y - 10), (width - 10, y - 10)], fill=(120, 120, 120), width=1)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    img.save(out)
    return {"measure": "sheet", "output": str(out), "templates": ids, "examples": list(example_sets),
            "solver": solver, "size": [width, height]}


# -- command line ------------------------------------------------------------------------------


def add_arguments(p: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The options of ``fontsession bench`` (shared by :func:`main` and the CLI)."""
    p.add_argument("which", choices=("quality", "consistency", "speed", "sheet", "examples", "spacing",
                                      "session", "tui"), help="what to measure")
    p.add_argument("--templates", metavar="DIR", help="template font directory (default: the bundled one)")
    p.add_argument("--cache", metavar="FILE",
                   help="template cache file (default: $FONTSESSION_CACHE or ~/.cache/fontsession/templates.sqlite)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--limit", type=int, default=None, metavar="N", help="only the first N templates")
    p.add_argument("--solver", choices=("fast", "paper", "both"), default=None,
                   help="estimation solver(s) (default: fast; speed: both)")
    p.add_argument("--paper-time", type=float, default=DEFAULT_PAPER_TIME, metavar="SECONDS",
                   help=f"time limit of the paper's style search (default {DEFAULT_PAPER_TIME:g})")
    p.add_argument("--hold-out", choices=("template", "family"), default="template",
                   help="quality: leave one template out (default) or its whole family "
                        "(no Roboto Thin and Black to rebuild Roboto Regular)")
    p.add_argument("-o", "--output", metavar="OUT.png",
                   help="the sheet's output file (sheet; quality --corpus: the worst glyphs)")
    from .bench_examples import add_arguments as examples_arguments  # --corpus, --jobs

    examples_arguments(p)
    return p


def run(args) -> int:
    """Run one measure from parsed arguments (raises FontsessionError for a user's mistake)."""
    from .errors import SpecError

    if args.which == "examples":
        from .bench_examples import run as run_examples

        return run_examples(args)
    if args.which == "spacing":   # bench_spacing.py: advances and side bearings (--chars: the examples)
        from .bench_spacing import run as run_spacing

        return run_spacing(args)
    if args.which == "sheet" and not args.output:
        raise SpecError("bench sheet needs -o OUT.png")
    if args.limit is not None and args.limit < 1:
        raise SpecError("--limit must be at least 1")
    if args.which == "session":   # sessions: fontsession/bench_session.py
        from . import bench_session

        rep = bench_session.run(args.cache)
        print(json.dumps(rep)) if args.json else bench_session.print_report(rep)
        return 0
    if args.which == "tui":  # the terminal app, driven headless (fontsession/tui/bench.py)
        from .tui.bench import print_bench, run_bench

        rep = run_bench(args.templates, args.cache)
        print(json.dumps(rep)) if args.json else print_bench(rep)
        return 0
    if getattr(args, "jobs", None) is not None and args.jobs < 1:
        raise SpecError("--jobs must be at least 1")
    if getattr(args, "corpus", None):
        from .bench_corpus import load_corpus, run as run_corpus

        if args.which != "quality":
            raise SpecError("--corpus goes with bench quality")
        load_corpus(args.corpus)            # a bad corpus fails before the templates load
    bench = Bench(args.templates, args.cache)
    if args.which == "quality" and getattr(args, "corpus", None):
        rep, printer = run_corpus(args, bench)
    elif args.which == "quality":
        rep = run_quality(bench, limit=args.limit, solvers=_solvers(args.solver, "fast"), paper_time=args.paper_time,
                          family=args.hold_out == "family")
        printer = print_quality
    elif args.which == "consistency":
        rep = run_consistency(bench, limit=args.limit, solvers=_solvers(args.solver, "fast"),
                              paper_time=args.paper_time)
        printer = print_consistency
    elif args.which == "speed":
        rep = run_speed(bench, limit=args.limit, solvers=_solvers(args.solver, "both"), paper_time=args.paper_time)
        printer = print_speed
    else:
        solver = _solvers(args.solver, "fast")[0]
        rep = run_sheet(bench, Path(args.output), limit=args.limit, solver=solver, paper_time=args.paper_time)

        def printer(r):
            print(f"{r['output']}: {r['size'][0]}×{r['size'][1]} px, {len(r['templates'])} held-out templates "
                  f"({', '.join(r['templates'])}) from {' and '.join(r['examples'])}")
    if args.json:
        print(json.dumps(rep))
    else:
        printer(rep)
    return 0


def main(argv: list[str] | None = None) -> int:
    """``python -m fontsession.bench ...`` is ``fontsession bench ...``."""
    from .cli import main as cli_main

    return cli_main(["bench", *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    sys.exit(main())
