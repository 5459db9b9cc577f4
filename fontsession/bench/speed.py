"""``fontsession bench speed``: per-stage seconds of both solvers side by side, their penalties,
and one end-to-end ``fontsession generate``.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from .common import (
    DEFAULT_PAPER_TIME,
    EXAMPLE_SETS,
    PAPER_FIGURES,
    SPEED_TEMPLATES,
    Bench,
    fmt,
    log_line,
    mean_of,
    pick,
    rounded,
)

STAGES = ("convert", "skeleton_match", "style_match", "generate")


def end_to_end(bench: Bench, tid: str, chars: str, solvers, paper_time) -> dict:
    """``fontsession generate`` as a user runs it: a subprocess, warm cache, the template not held out."""
    out: dict = {
        "template": tid,
        "examples": chars,
        "how": "fontsession generate (subprocess, warm cache, template NOT held out)",
    }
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
            out[s] = {"seconds": rounded(time.perf_counter() - t0, 2), "returncode": proc.returncode}
            if proc.returncode:
                out[s]["stderr"] = proc.stderr.strip()[-500:]
        return out
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def run_speed(
    bench: Bench, *, limit=None, solvers=("fast", "paper"), paper_time=DEFAULT_PAPER_TIME, example_sets=EXAMPLE_SETS
) -> dict:
    from ..errors import FontsessionError

    t_start = time.perf_counter()
    ids = pick(bench, bench.ids, limit or 3, SPEED_TEMPLATES)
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
                sec = {k: rounded(gen.seconds.get(k), 4) for k in STAGES}
                row[s] = {
                    **sec,
                    "estimation": rounded(gen.seconds.get("skeleton_match", 0) + gen.seconds.get("style_match", 0), 4),
                    "total": rounded(total, 3),
                    "J": rounded(gen.estimate.penalty, 6),
                    "J_optimum": rounded(gen.estimate.optimum_penalty, 6),
                    "I": rounded(gen.estimate.skeleton_penalty, 8),
                    "evaluations": gen.estimate.evaluations,
                    "glyphs": len(gen.glyphs),
                }
            rows.append(row)
            log_line(
                f"{tid} from {chars}: "
                + "  ".join(f"{s} {row[s].get('total', 'FAILED')} s J={row[s].get('J')}" for s in solvers)
            )
    summary: dict = {}
    for s in solvers:
        ok = [r[s] for r in rows if "total" in r[s]]
        summary[s] = {k: rounded(mean_of([x[k] for x in ok]), 4) for k in (*STAGES, "estimation", "total")}
    if "fast" in solvers and "paper" in solvers:
        both = [r for r in rows if "total" in r["fast"] and "total" in r["paper"]]
        ratios = [r["paper"]["estimation"] / max(r["fast"]["estimation"], 1e-9) for r in both]
        summary["paper_over_fast_estimation"] = rounded(mean_of(ratios), 1)
        # the solvers' optima: a consensus or a posterior mean moves the fast weights off theirs
        # on purpose (and the paper's search stays pure)
        summary["fast_J_le_paper"] = sum(
            r["fast"]["J_optimum"] <= r["paper"]["J_optimum"] * (1 + 1e-9) + 1e-12 for r in both
        )
        summary["fast_I_le_paper"] = sum(r["fast"]["I"] <= r["paper"]["I"] * (1 + 1e-9) + 1e-12 for r in both)
        summary["compared"] = len(both)
    log_line("end to end …")
    e2e = end_to_end(bench, ids[0], EXAMPLE_SETS[0], solvers, paper_time)
    return {
        "measure": "speed",
        "solvers": list(solvers),
        "paper_time_limit": paper_time,
        "templates_in_database": len(bench.ids) - 1,
        "load_templates_warm": rounded(bench.load_seconds, 2),
        "rows": rows,
        "summary": summary,
        "end_to_end": e2e,
        "paper_figures": PAPER_FIGURES,
        "seconds": rounded(time.perf_counter() - t_start, 2),
    }


def print_speed(rep: dict) -> None:
    solvers = rep["solvers"]
    print(
        f"Speed: seconds per stage, {rep['templates_in_database']} templates in the database "
        f"(paper search time limit {rep['paper_time_limit']} s)"
    )
    w = max((len(r["template"]) for r in rep["rows"]), default=8)
    print(
        f"{'template':<{w}} {'ex':<5} {'solver':<6} {'convert':>8} {'skeleton':>9} {'style':>8} "
        f"{'synth':>7} {'total':>7} {'J':>10} {'J optimum':>10} {'I':>11}"
    )
    for r in rep["rows"]:
        for s in solvers:
            x = r[s]
            if "total" not in x:
                print(f"{r['template']:<{w}} {r['examples']:<5} {s:<6} FAILED {x.get('error')}")
                continue
            print(
                f"{r['template']:<{w}} {r['examples']:<5} {s:<6} {x['convert']:>8.3f} {x['skeleton_match']:>9.4f} "
                f"{x['style_match']:>8.3f} {x['generate']:>7.3f} {x['total']:>7.2f} {x['J']:>10.4f} "
                f"{x.get('J_optimum', x['J']):>10.4f} {x['I']:>11.3e}"
            )
    sm = rep["summary"]
    print()
    for s in solvers:
        m = sm[s]
        print(
            f"mean {s:<6} convert {fmt(m['convert'])}  skeleton match {fmt(m['skeleton_match'], 4)}  "
            f"style match {fmt(m['style_match'])}  synthesis {fmt(m['generate'])}  total {fmt(m['total'], 2)} s"
        )
    if "paper_over_fast_estimation" in sm:
        print(
            f"estimation time paper/fast: ×{sm['paper_over_fast_estimation']}; "
            f"fast J ≤ paper J at their optima in {sm['fast_J_le_paper']}/{sm['compared']}, "
            f"fast I ≤ paper I in {sm['fast_I_le_paper']}/{sm['compared']}"
        )
    pf = rep["paper_figures"]
    print(
        f"paper (Java, 2 GHz, 32 templates): skeleton match {pf['skeleton_match']}, style match "
        f"{pf['style_match']}, whole font {pf['whole_font']}"
    )
    e = rep["end_to_end"]
    print(
        f"end to end ({e['how']}; {e['template']} from {e['examples']}): "
        + "  ".join(
            f"{s} {e[s]['seconds']} s" + (f" (exit {e[s]['returncode']})" if e[s].get("returncode") else "")
            for s in solvers
            if s in e
        )
    )
    print(f"templates load (warm) {rep['load_templates_warm']} s; bench {rep['seconds']:.0f} s")
