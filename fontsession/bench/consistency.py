"""``fontsession bench consistency`` (paper §6.3): for five held-out templates, generate from
A, M, F and K alone; the mean pairwise IoU of the four fonts over all other letters.
"""

from __future__ import annotations

import time
from itertools import combinations

from .common import (
    CONSISTENCY_CHARS,
    CONSISTENCY_TEMPLATES,
    DEFAULT_PAPER_TIME,
    LETTERS,
    Bench,
    fmt,
    iou_masks,
    log_line,
    mean_of,
    pick,
    raster,
    rounded,
)


def run_consistency(
    bench: Bench, *, limit=None, solvers=("fast",), paper_time=DEFAULT_PAPER_TIME, chars=CONSISTENCY_CHARS
) -> dict:
    from ..errors import FontsessionError

    t_start = time.perf_counter()
    ids = pick(bench, bench.ids, limit, CONSISTENCY_TEMPLATES)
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
                vs_truth[c] = rounded(
                    mean_of(
                        [
                            iou_masks(m, bench.real(tid, ch))
                            for ch, m in masks[c].items()
                            if bench.real(tid, ch) is not None
                        ]
                    )
                )
                tops[c] = [[t, rounded(w, 3)] for t, w in gen.top_templates(3)]
            pairs = {}
            for a, b in combinations(list(masks), 2):
                common = [ch for ch in letters if ch in masks[a] and ch in masks[b]]
                pairs[a + b] = rounded(mean_of([iou_masks(masks[a][ch], masks[b][ch]) for ch in common]))
            row = {
                "template": tid,
                "solver": solver,
                "consistency": rounded(mean_of(pairs.values())),
                "pairs": pairs,
                "vs_truth": vs_truth,
                "top_templates": tops,
                "errors": errors,
            }
            rows.append(row)
            log_line(
                f"{tid} ({solver}): consistency {fmt(row['consistency'])}  vs truth "
                + " ".join(f"{c} {fmt(v)}" for c, v in vs_truth.items())
                + (f"  failed: {', '.join(errors)}" if errors else "")
            )
    overall = {s: rounded(mean_of([r["consistency"] for r in rows if r["solver"] == s])) for s in solvers}
    return {
        "measure": "consistency",
        "examples": list(chars),
        "letters": len(letters),
        "solvers": list(solvers),
        "overall": overall,
        "templates": rows,
        "seconds": rounded(time.perf_counter() - t_start, 2),
    }


def print_consistency(rep: dict) -> None:
    chars = rep["examples"]
    pair_names = ["".join(p) for p in combinations(chars, 2)]
    print(
        f"Consistency (paper §6.3): fonts generated from {', '.join(chars)} alone, mean pairwise IoU "
        f"over the other {rep['letters']} letters"
    )
    w = max((len(r["template"]) for r in rep["templates"]), default=8)
    print(
        f"{'template':<{w}} {'solver':<6} {'mean':>6}  "
        + " ".join(f"{p:>5}" for p in pair_names)
        + "   vs truth: "
        + " ".join(f"{c:>5}" for c in chars)
    )
    for r in rep["templates"]:
        print(
            f"{r['template']:<{w}} {r['solver']:<6} {fmt(r['consistency']):>6}  "
            + " ".join(f"{fmt(r['pairs'].get(p)):>5}" for p in pair_names)
            + "             "
            + " ".join(f"{fmt(r['vs_truth'].get(c)):>5}" for c in chars)
            + (f"  failed: {', '.join(r['errors'])}" if r["errors"] else "")
        )
    print("overall: " + "  ".join(f"{s} {fmt(v)}" for s, v in rep["overall"].items()) + f"   ({rep['seconds']:.0f} s)")
