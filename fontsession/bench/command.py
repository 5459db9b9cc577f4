"""``fontsession bench``: its arguments and which measure runs."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from .common import DEFAULT_PAPER_TIME, Bench, solver_list
from .consistency import print_consistency, run_consistency
from .quality import print_quality, run_quality
from .sheet import run_sheet
from .speed import print_speed, run_speed

# -- command line ------------------------------------------------------------------------------


def add_arguments(p: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The options of ``fontsession bench`` (the CLI's ``bench`` command)."""
    p.add_argument(
        "which",
        choices=(
            "quality",
            "fidelity",
            "copies",
            "consistency",
            "speed",
            "sheet",
            "examples",
            "spacing",
            "session",
            "tui",
            "fuzz",
            "cold",
        ),
        help="what to measure",
    )
    p.add_argument("--templates", metavar="DIR", help="template font directory (default: the bundled one)")
    p.add_argument(
        "--cache",
        metavar="FILE",
        help="template cache file (default: $FONTSESSION_CACHE or ~/.cache/fontsession/templates.sqlite)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument(
        "--baseline",
        metavar="DIR",
        help="speed, session, cold: a checkout of today's code (e.g. a git worktree of the commit "
        "before), measured in the same run and printed beside this code",
    )
    p.add_argument(
        "--repeats",
        type=int,
        default=None,
        metavar="N",
        help="speed: runs of generate per code (default 5); cold: runs per code (default 3)",
    )
    p.add_argument("--limit", type=int, default=None, metavar="N", help="only the first N templates")
    p.add_argument(
        "--solver",
        choices=("fast", "paper", "both"),
        default=None,
        help="estimation solver(s) (default: fast; speed: both)",
    )
    p.add_argument(
        "--paper-time",
        type=float,
        default=DEFAULT_PAPER_TIME,
        metavar="SECONDS",
        help=f"time limit of the paper's style search (default {DEFAULT_PAPER_TIME:g})",
    )
    p.add_argument(
        "--hold-out",
        choices=("template", "family"),
        default="template",
        help="quality: leave one template out (default) or its whole family "
        "(no Roboto Thin and Black to rebuild Roboto Regular)",
    )
    p.add_argument(
        "-o",
        "--output",
        metavar="OUT.png",
        help="the sheet's output file (sheet; quality --corpus: the worst glyphs; fidelity: the worst stem ends)",
    )
    p.add_argument("--n", type=int, default=100, metavar="N", help="fuzz: how many inputs (default 100)")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="fuzz: which inputs (default 0)")
    p.add_argument(
        "--sets",
        metavar="SETS",
        help="fidelity, copies: example sets, comma-separated (default: A,AKMg,AHMgonse,H,n,o,g; copies: AKMg)",
    )
    from .examples import add_arguments as examples_arguments  # --corpus, --jobs

    examples_arguments(p)
    return p


def run(args) -> int:
    """Run one measure from parsed arguments (raises FontsessionError for a user's mistake)."""
    from ..errors import SpecError

    if args.which == "examples":
        from .examples import run as run_examples

        return run_examples(args)
    if args.which == "spacing":  # bench/spacing.py: advances and side bearings (--chars: the examples)
        from .spacing import run as run_spacing

        return run_spacing(args)
    if args.which == "cold":  # the first run: templates converted with an empty cache (bench/cold.py)
        from .cold import run as run_cold

        return run_cold(args)
    if args.which == "sheet" and not args.output:
        raise SpecError("bench sheet needs -o OUT.png")
    if args.limit is not None and args.limit < 1:
        raise SpecError("--limit must be at least 1")
    if args.which == "session":  # sessions: bench/session.py
        from . import session

        rep = session.run(args.cache, baseline=args.baseline)
        print(json.dumps(rep)) if args.json else session.print_report(rep)
        return 0
    if args.which == "fuzz":  # broken and runaway inputs, each in a process of its own (bench/fuzz.py)
        from .fuzz import print_report
        from .fuzz import run as run_fuzz

        if args.n < 1:
            raise SpecError("--n must be at least 1")
        rep = run_fuzz(args.n, seed=args.seed, jobs=args.jobs or 2, cache=args.cache)
        print(json.dumps(rep)) if args.json else print_report(rep)
        return 0
    if args.which == "tui":  # the terminal app, driven headless (bench/tui.py)
        from .tui import print_bench, run_bench

        rep = run_bench(args.templates, args.cache)
        print(json.dumps(rep)) if args.json else print_bench(rep)
        return 0
    if getattr(args, "jobs", None) is not None and args.jobs < 1:
        raise SpecError("--jobs must be at least 1")
    if getattr(args, "corpus", None):
        from .corpus import load_corpus
        from .corpus import run as run_corpus

        if args.which not in ("quality", "fidelity", "copies"):
            raise SpecError("--corpus goes with bench quality, bench fidelity and bench copies")
        load_corpus(args.corpus)  # a bad corpus fails before the templates load
    bench = Bench(args.templates, args.cache)
    if args.which == "fidelity":  # bench/fidelity.py: typographic parameters on unseen fonts
        from .fidelity import run as run_fidelity

        rep, printer = run_fidelity(args, bench)
    elif args.which == "copies":  # bench/copies.py: glyphs that are one template's own
        from .copies import run as run_copies

        rep, printer = run_copies(args, bench)
    elif args.which == "quality" and getattr(args, "corpus", None):
        rep, printer = run_corpus(args, bench)
    elif args.which == "quality":
        rep = run_quality(
            bench,
            limit=args.limit,
            solvers=solver_list(args.solver, "fast"),
            paper_time=args.paper_time,
            family=args.hold_out == "family",
        )
        printer = print_quality
    elif args.which == "consistency":
        rep = run_consistency(
            bench, limit=args.limit, solvers=solver_list(args.solver, "fast"), paper_time=args.paper_time
        )
        printer = print_consistency
    elif args.which == "speed":
        rep = run_speed(
            bench,
            limit=args.limit,
            solvers=solver_list(args.solver, "both"),
            paper_time=args.paper_time,
            baseline=args.baseline,
            repeats=args.repeats or 5,
        )
        printer = print_speed
    else:
        solver = solver_list(args.solver, "fast")[0]
        rep = run_sheet(bench, Path(args.output), limit=args.limit, solver=solver, paper_time=args.paper_time)

        def printer(r):
            print(
                f"{r['output']}: {r['size'][0]}×{r['size'][1]} px, {len(r['templates'])} held-out templates "
                f"({', '.join(r['templates'])}) from {' and '.join(r['examples'])}"
            )

    if args.json:
        print(json.dumps(rep))
    else:
        printer(rep)
    return 0
