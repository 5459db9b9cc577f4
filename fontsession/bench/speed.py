"""``fontsession bench speed``: per-stage seconds of both solvers side by side, their penalties,
one end-to-end ``fontsession generate``, and (``--baseline DIR``) ``generate`` of today's code
and of this code side by side in the same run, stage by stage, against issue 20's targets.
"""

from __future__ import annotations

import json
import os
import resource
import shutil
import sqlite3
import statistics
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


# -- generate, today's code and this code side by side ------------------------------------------

#: Issue 20's targets for ``fontsession generate`` (warm cache, one example).
TARGETS = {"wall": 1.2, "write": 0.3, "load": 0.2, "speedup": 3.0, "floor_times": 6.0}

#: The stages ``generate --json`` reports, as the bench names them.
E2E_STAGES = ("imports", "examples", "load", "estimate", "synthesis", "write")

_FLOOR = "import numpy, fontTools.ttLib.ttFont"


def _code_root() -> Path:
    """The folder this fontsession package is imported from (its PYTHONPATH)."""
    return Path(__file__).resolve().parents[2]


def default_example() -> str | None:
    """The brief's example, Aleo's ``A`` (an unseen font of the corpus), when the checkout has it."""
    font = _code_root() / "tests" / "corpus" / "fonts" / "aleo-latin-400-normal.woff2"
    return f"{font}:A" if font.exists() else None


def baseline_cache(cache: Path, folder: Path) -> Path:
    """A copy of ``cache`` that the code before the stored template set can open: the same
    conversions, without the table (and migration) it does not know — it refuses a cache
    with a migration newer than its own."""
    out = folder / "baseline-templates.sqlite"
    src = sqlite3.connect(cache)
    try:
        dst = sqlite3.connect(out)
        with dst:
            src.backup(dst)
        with dst:
            dst.execute("DROP TABLE IF EXISTS template_sets")
            dst.execute("DELETE FROM _sqlite_migrations WHERE name = 'm003_template_sets'")
        dst.execute("VACUUM")
        dst.close()
    finally:
        src.close()
    return out


def _cpu_children() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _run_generate(root: Path, cache: Path, spec: str, out: Path, templates: str | None) -> dict:
    """One ``fontsession generate --json`` of the code at ``root`` in a new process: wall and CPU
    seconds, and its stages (imports: the process's wall less the time generate reports)."""
    env = dict(os.environ, PYTHONPATH=str(root), FONTSESSION_CACHE=str(cache))
    args = [sys.executable, "-m", "fontsession.cli", "generate", "-o", str(out), "-e", spec, "--json"]
    if templates:
        args += ["--templates", templates]
    cpu0, t0 = _cpu_children(), time.perf_counter()
    # run in the code's own folder: ``python -m`` puts the working folder first on sys.path,
    # before PYTHONPATH, so run elsewhere (in this checkout) both codes were this one
    proc = subprocess.run(args, capture_output=True, text=True, env=env, timeout=600, cwd=str(root))
    wall, cpu = time.perf_counter() - t0, _cpu_children() - cpu0
    if proc.returncode:
        return {"error": (proc.stderr.strip().splitlines() or [f"exit {proc.returncode}"])[-1][:300]}
    sec = json.loads(proc.stdout)["seconds"]
    return {
        "wall": wall,
        "cpu": cpu,
        "imports": wall - sec["total"],
        **({"examples": sec["examples"]} if "examples" in sec else {}),  # (today's load includes them)
        "load": sec["load"],
        "estimate": sec.get("convert", 0) + sec.get("style_match", 0) + sec.get("skeleton_match", 0),
        "synthesis": sec["generate"],
        "write": sec["write"],
    }


def _floor(n: int) -> list[float]:
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", _FLOOR], check=True)
        out.append(time.perf_counter() - t0)
    return out


def _stats(xs: list[float]) -> dict:
    return {"min": rounded(min(xs), 3), "median": rounded(statistics.median(xs), 3), "n": len(xs)} if xs else {}


def side_by_side(
    baseline: str | None, cache: Path, *, repeats: int = 5, spec: str | None = None, templates: str | None = None
) -> dict:
    """``fontsession generate`` of the code at ``baseline`` (today's) and of this code, warm,
    ``repeats`` times each, interleaved (one untimed run each first), with the process floor."""
    spec = spec or default_example()
    codes = {"new": _code_root()}
    if baseline:
        codes = {"today": Path(baseline).resolve(), **codes}
    tmp = Path(tempfile.mkdtemp(prefix="fontsession-speed-"))
    try:
        caches = {"new": cache}
        if "today" in codes:
            caches["today"] = baseline_cache(cache, tmp)
        runs: dict[str, list[dict]] = {k: [] for k in codes}
        errors: dict[str, str] = {}
        for i in range(repeats + 1):
            for name, root in codes.items():
                got = _run_generate(root, caches[name], spec, tmp / f"{name}.otf", templates)
                if "error" in got:
                    errors[name] = got["error"]
                elif i:  # the first run of each only warms (the new code stores its set)
                    runs[name].append(got)
            log_line(f"generate side by side: round {i}/{repeats}")
        floor = _floor(max(3, repeats))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    out: dict = {"example": spec, "repeats": repeats, "floor": _stats(floor), "codes": {}, "errors": errors}
    for name, rs in runs.items():
        out["codes"][name] = {
            "root": str(codes[name]),
            **{k: _stats([r[k] for r in rs if k in r]) for k in ("wall", "cpu", *E2E_STAGES)},
        }
    out["targets"] = _targets(out)
    return out


def _targets(rep: dict) -> list[dict]:
    """Issue 20's target lines, each with whether it is met (on the medians)."""
    new = rep["codes"].get("new", {})
    today = rep["codes"].get("today", {})

    def med(code, k):
        return (code.get(k) or {}).get("median")

    lines = []

    def line(text, value, ok, how):
        lines.append({"target": text, "value": value, "met": bool(ok) if value is not None else False, "how": how})

    wall = med(new, "wall")
    line(f"generate warm ≤ {TARGETS['wall']} s", wall, wall is not None and wall <= TARGETS["wall"], "median wall")
    w = med(new, "write")
    line(f"writing ≤ {TARGETS['write']} s", w, w is not None and w <= TARGETS["write"], "median of the write stage")
    ld = med(new, "load")
    line(f"loading ≤ {TARGETS['load']} s", ld, ld is not None and ld <= TARGETS["load"], "median of the load stage")
    floor = rep["floor"].get("median")
    ratio = wall / floor if wall and floor else None
    line(
        f"generate ≤ {TARGETS['floor_times']:g}× the process floor",
        rounded(ratio, 2) if ratio else None,
        ratio is not None and ratio <= TARGETS["floor_times"],
        "median wall / median floor",
    )
    before = med(today, "wall")
    speedup = before / wall if before and wall else None
    line(
        f"≥ {TARGETS['speedup']:g}× faster than today",
        rounded(speedup, 2) if speedup else None,
        speedup is not None and speedup >= TARGETS["speedup"],
        "median wall of today's code / of this code" if today else "no --baseline given: not measured",
    )
    return lines


def print_side_by_side(rep: dict) -> None:
    codes = rep["codes"]
    names = list(codes)
    print(
        f"fontsession generate, warm cache, {rep['example']}: {rep['repeats']} runs of each code, interleaved "
        "(seconds, min / median)"
    )
    for name in names:
        print(f"  {name}: {codes[name]['root']}")
    print(f"  {'stage':<10}" + "".join(f"{n:>18}" for n in names))
    for k in ("wall", "cpu", *E2E_STAGES):
        cells = []
        for n in names:
            st = codes[n].get(k) or {}
            cells.append(f"{st['min']:>8.3f} / {st['median']:<7.3f}" if st else f"{'—':>18}")
        label = {"cpu": "CPU", "imports": "imports*"}.get(k, k)
        print(f"  {label:<10}" + "".join(f"{c:>18}" for c in cells))
    fl = rep["floor"]
    print(f"  process floor ({_FLOOR}): {fl['min']:.3f} / {fl['median']:.3f}")
    print(
        "  * imports: the process's wall less what generate reports (interpreter, imports, arguments); "
        "examples: reading the example fonts (in the load of a code that does not report it apart); "
        "the estimate includes scipy's import where the code imports it there, synthesis the stacks "
        "the new code reads on first use"
    )
    for name, err in rep.get("errors", {}).items():
        print(f"  {name} FAILED: {err}")
    for t in rep["targets"]:
        value = "—" if t["value"] is None else t["value"]
        print(f"  target {t['target']}: {value} ({t['how']}) — {'met' if t['met'] else 'NOT met'}")


def run_speed(
    bench: Bench,
    *,
    limit=None,
    solvers=("fast", "paper"),
    paper_time=DEFAULT_PAPER_TIME,
    example_sets=EXAMPLE_SETS,
    baseline: str | None = None,
    repeats: int = 0,
) -> dict:
    """The solvers' stages per template and example set, one end-to-end generate of each, and
    (``repeats`` > 0; the command's default is 5) :func:`side_by_side`."""
    from ..errors import FontsessionError
    from ..store.cache import default_cache_path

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
    cache = Path(bench.cache_path) if bench.cache_path else default_cache_path()
    sbs = side_by_side(baseline, cache, repeats=repeats, templates=bench.templates_dir) if repeats > 0 else None
    return {
        "generate_side_by_side": sbs,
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
    print(f"templates load (warm, in the bench's process) {rep['load_templates_warm']} s; bench {rep['seconds']:.0f} s")
    if rep.get("generate_side_by_side"):
        print()
        print_side_by_side(rep["generate_side_by_side"])
