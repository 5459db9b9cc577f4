"""``fontsession bench quality``: leave one template (or its family) out, give the program its
example letters, and score every other letter against the held-out font's own; baselines
*nearest* and *oracle* from the other templates.
"""

from __future__ import annotations

import time

from .common import (
    CANVAS,
    DEFAULT_PAPER_TIME,
    EXAMPLE_SETS,
    LETTERS,
    PX_PER_CAP,
    Bench,
    fmt,
    iou_masks,
    log_line,
    mean_of,
    pick,
    raster,
    rounded,
)
from .corpus import EXCESS_LIMIT, excess_summary, glyph_blobs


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
        "nearest": {
            "template": bench.ids[others[near]],
            "match": rounded(ex_score[near]),
            "iou": rounded(all_score[near]),
        },
        "oracle": {"template": bench.ids[others[orac]], "iou": rounded(all_score[orac])},
        "nearest_per_letter": {ch: rounded(all_rows[k, near]) for k, ch in enumerate(letters)},
        "oracle_per_letter": {ch: rounded(all_rows[k, orac]) for k, ch in enumerate(letters)},
    }


def run_quality(
    bench: Bench,
    *,
    limit=None,
    solvers=("fast",),
    paper_time=DEFAULT_PAPER_TIME,
    example_sets=EXAMPLE_SETS,
    family: bool = False,
) -> dict:
    """Leave one template out (``family``: leave its whole family out) and regenerate it."""
    from ..errors import FontsessionError

    t_start = time.perf_counter()
    ids = pick(bench, bench.ids, limit)
    log_line("caching the real glyphs of every template …")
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
            row = {
                "template": tid,
                "examples": chars,
                "letters": len(letters),
                "missing_in_template": [ch for ch in letters_all if ch not in letters],
            }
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
                    log_line(f"  {tid} {chars} {solver}: FAILED {exc}")
                    continue
                scores = score_generated(bench, tid, gen, letters)
                row[solver] = {
                    "excess_turning": excess_summary(glyph_blobs(gen)),
                    "iou": rounded(mean_of(scores.values())),
                    "scored": len(scores),
                    "missing_in_generated": [ch for ch in letters if ch not in gen.glyphs],
                    "top_templates": [[t, rounded(w, 3)] for t, w in gen.top_templates(3)],
                    "J": rounded(gen.estimate.penalty, 6),
                    "I": rounded(gen.estimate.skeleton_penalty, 8),
                    "seconds": rounded(time.perf_counter() - t1, 3),
                }
                per_letter[solver] = {ch: rounded(v) for ch, v in scores.items()}
            row["per_letter"] = per_letter
            rows.append(row)
            log_line(
                f"[{k + 1}/{len(ids)}] {tid} from {chars}: "
                + "  ".join(f"{s} {fmt((row[s] or {}).get('iou'))}" for s in solvers)
                + f"  nearest {fmt(row['nearest']['iou'])} ({row['nearest']['template']})"
                + f"  oracle {fmt(row['oracle']['iou'])} ({row['oracle']['template']})"
            )
    summary = {}
    for chars in example_sets:
        rs = [r for r in rows if r["examples"] == chars]
        ok = [r for r in rs if all("iou" in r.get(s, {}) and r[s]["iou"] is not None for s in solvers)]
        entry = {
            "templates": len(rs),
            "failed": len(rs) - len(ok),
            "letters_per_template": rounded(mean_of([r["letters"] for r in ok]), 2),
            "nearest": rounded(mean_of([r["nearest"]["iou"] for r in ok])),
            "oracle": rounded(mean_of([r["oracle"]["iou"] for r in ok])),
        }
        for s in solvers:
            entry[s] = rounded(mean_of([r[s]["iou"] for r in ok]))
            entry[f"{s}_beats_nearest"] = sum(r[s]["iou"] > r["nearest"]["iou"] for r in ok)
            entry[f"{s}_beats_oracle"] = sum(r[s]["iou"] > r["oracle"]["iou"] for r in ok)
            entry[f"{s}_missing_letters"] = sum(len(r[s]["missing_in_generated"]) for r in ok)
            shares = [r[s]["excess_turning"]["share_ok"] for r in ok]
            entry[f"{s}_excess_turning"] = {
                "mean_share_ok": rounded(mean_of(shares)),
                "runs_95": sum(x >= 0.95 for x in shares),
                "runs": len(shares),
            }
        # mean over templates, letter by letter
        by_letter = {}
        for ch in LETTERS:
            if ch in chars:
                continue
            by_letter[ch] = {
                m: rounded(mean_of([r["per_letter"].get(m, {}).get(ch) for r in ok]))
                for m in [*solvers, "nearest", "oracle"]
            }
        entry["per_letter"] = by_letter
        summary[chars] = entry
    return {
        "measure": "quality",
        "held_out": "family" if family else "template",
        "px_per_cap": PX_PER_CAP,
        "canvas_cap": list(CANVAS),
        "solvers": list(solvers),
        "paper_time_limit": paper_time if "paper" in solvers else None,
        "summary": summary,
        "templates": rows,
        "seconds": {
            "load_templates": rounded(bench.load_seconds, 2),
            "real_rasters": rounded(real_seconds, 2),
            "total": rounded(time.perf_counter() - t_start, 2),
        },
    }


def print_quality(rep: dict) -> None:
    solvers = rep["solvers"]
    what = "family" if rep.get("held_out") == "family" else "template"
    print(
        f"Quality: leave one {what} out, IoU of filled areas at {rep['px_per_cap']} px/cap "
        f"(mean over templates of the mean over letters)"
    )
    head = (
        f"{'examples':<9} {'templates':>9} {'letters':>7}  "
        + "  ".join(f"{s:>6}" for s in solvers)
        + f"  {'nearest':>7}  {'oracle':>6}  "
        + "  ".join(f"{s + '>nearest':>13}" for s in solvers)
    )
    print(head)
    for chars, e in rep["summary"].items():
        n_ok = e["templates"] - e["failed"]
        print(
            f"{chars:<9} {n_ok:>9} {fmt(e['letters_per_template'], 1):>7}  "
            + "  ".join(f"{fmt(e[s]):>6}" for s in solvers)
            + f"  {fmt(e['nearest']):>7}  {fmt(e['oracle']):>6}  "
            + "  ".join(f"{str(e[s + '_beats_nearest']) + '/' + str(n_ok):>13}" for s in solvers)
        )
        if e["failed"]:
            print(f"          ({e['failed']} generation(s) failed; excluded)")
    for chars, e in rep["summary"].items():
        for s in solvers:
            b = e.get(f"{s}_excess_turning")
            if b:
                print(
                    f"excess turning from {chars} ({s}): mean share of glyphs ≤ {EXCESS_LIMIT} {fmt(b['mean_share_ok'])}; "
                    f"templates with ≥ 95%: {b['runs_95']}/{b['runs']}"
                )
    print()
    print("Per template (fontsession vs nearest vs oracle):")
    w = max((len(r["template"]) for r in rep["templates"]), default=8)
    for r in rep["templates"]:
        cells = "  ".join(f"{s} {fmt(r[s].get('iou')) if 'iou' in r[s] else 'FAILED'}" for s in solvers)
        print(
            f"  {r['template']:<{w}} {r['examples']:<5} {cells}  nearest {fmt(r['nearest']['iou'])} "
            f"({r['nearest']['template']})  oracle {fmt(r['oracle']['iou'])} ({r['oracle']['template']})"
        )
    print()
    for chars, e in rep["summary"].items():
        s = solvers[0]
        worst = sorted((v[s], ch) for ch, v in e["per_letter"].items() if v[s] is not None)[:8]
        print(f"Worst letters from {chars} ({s}): " + "  ".join(f"{ch} {v:.3f}" for v, ch in worst))
    sec = rep["seconds"]
    print(f"\n{sec['total']:.0f} s (templates {sec['load_templates']:.1f} s, real rasters {sec['real_rasters']:.1f} s)")
