"""``fontsession bench session``: how fast a session is, as the terminal app uses it (issue 7).

In-process with a warm template cache (the first run converts the templates):

* **open** a session of 10 key characters and 50 revisions: the file, the
  template database from the cache, and the rows of the current key
  characters (:meth:`Session.prepare`) — everything the first change needs;
* **add** one key character to sessions holding 1, 5 and 10 key characters,
  every stage printed, beside the same add estimated **from scratch**
  (every key character converted again, every row rebuilt, as
  ``fontsession generate`` does);
* **export** the current revision as OTF and as TTF: the font written from
  its snapshot (curves fitted, tables built, saved) — the writing every
  ``generate`` and every snapshot font does;
* the command line end to end: ``fontsession add`` in a new process;
* the **file size** after 50 revisions.

Each add, export and CLI add runs :data:`REPEATS` times; min and median
are printed, the first add of an opened session apart (the adds after it
on the same session re-use what the first decoded).  Every target line says
whether the median meets it.  The sessions are built in a temporary folder
from bundled fonts.  Wall seconds are printed with the CPU seconds beside
them: on a shared machine the second says what the code costs, the first
what the user waited.

``--baseline DIR`` runs the same bench with the code of another checkout
(``PYTHONPATH=DIR``, in a process of its own, before this code's run) and
prints its figures beside this code's: today's code and the new code
measured in the same run on the same machine (issue 20).
"""

from __future__ import annotations

import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: Ten key characters, from two fonts, so that the blend is a real one.
KEY_CHARS = [
    ("pt-serif-latin-400-normal", "R"),
    ("bitter-latin-400-normal", "g"),
    ("pt-serif-latin-400-normal", "a"),
    ("bitter-latin-400-normal", "K"),
    ("pt-serif-latin-400-normal", "e"),
    ("bitter-latin-400-normal", "M"),
    ("pt-serif-latin-400-normal", "n"),
    ("bitter-latin-400-normal", "o"),
    ("pt-serif-latin-400-normal", "S"),
    ("bitter-latin-400-normal", "t"),
]
ADDED = ("pt-serif-latin-400-normal", "h")
REVISIONS = 50
#: Seconds (and megabytes) each measure should stay within (issue 20: an add ≤ 0.3 s
#: in-process, ``fontsession add`` ≤ 1.0 s, writing a font ≤ 0.3 s).
TARGETS = {"open": 0.5, "add_total": 0.3, "add_estimate": 0.05, "export": 0.3, "cli_add": 1.0, "size_mb": 5.0}
#: How many times each add, export and CLI add is measured.
REPEATS = 3


def _spec(font_id: str, char: str) -> str:
    from ..engine.glyphs.catalog import templates_dir

    return f"{templates_dir() / 'fonts' / (font_id + '.woff2')}:{char}"


def log_line(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def build(path: Path, cache=None) -> None:
    """A session of 10 key characters (one revision each) and 50 revisions in all."""
    from ..session import Session

    with Session.create(path, cache=cache, force=True) as s:
        for fid, ch in KEY_CHARS:
            s.add([_spec(fid, ch)])
        k = 0
        while len(s.revisions()) < REVISIONS:
            ch = KEY_CHARS[k % len(KEY_CHARS)][1]
            s.transform(ch, slant=1.0 if k % 2 == 0 else -1.0)
            k += 1


def _exports(s, tmp: Path) -> dict:
    """The current revision exported as OTF and as TTF, :data:`REPEATS` times each:
    wall and CPU seconds (min, median)."""
    out = {}
    for ext in ("otf", "ttf"):
        walls, cpus = [], []
        for k in range(REPEATS):
            t0, c0 = time.perf_counter(), time.process_time()
            s.export(tmp / f"export-{k}.{ext}")
            walls.append(time.perf_counter() - t0)
            cpus.append(time.process_time() - c0)
        out[ext] = {
            "min": round(min(walls), 4),
            "median": round(statistics.median(walls), 4),
            "cpu_min": round(min(cpus), 4),
            "cpu_median": round(statistics.median(cpus), 4),
        }
    return out


def _stages(seconds: dict) -> dict:
    keys = ("read", "convert", "rows", "style_match", "skeleton_match", "generate", "snapshot", "store", "total")
    return {k: round(float(seconds.get(k, 0.0)), 4) for k in keys}


def run(cache=None, baseline=None) -> dict:
    """The bench's figures; with ``baseline`` (a checkout's folder) also those of
    its code, measured first in a process of its own, under ``"baseline"``."""
    base_report = run_baseline(baseline, cache) if baseline else None
    report = _run(cache)
    if base_report is not None:
        report["baseline"] = base_report
    return report


def run_baseline(folder, cache=None) -> dict:
    """``fontsession bench session --json`` with the code of the checkout at
    ``folder`` (``PYTHONPATH``), in a new process."""
    from ..errors import FontsessionError

    folder = Path(folder).resolve()
    if not (folder / "fontsession" / "__init__.py").is_file():
        raise FontsessionError("not a fontsession checkout (no fontsession/__init__.py)", where=str(folder))
    from ..store.cache import default_cache_path
    from .speed import baseline_cache

    env = dict(os.environ, PYTHONPATH=str(folder))
    cache = Path(cache) if cache is not None else default_cache_path()
    tmp = Path(tempfile.mkdtemp(prefix="fontsession-session-baseline-"))
    try:
        # today's code refuses a cache with a migration newer than its own: a copy without it
        env["FONTSESSION_CACHE"] = str(baseline_cache(cache, tmp) if cache.exists() else tmp / "templates.sqlite")
        log_line(f"the baseline: bench session with the code of {folder}")
        out = subprocess.run(
            [sys.executable, "-m", "fontsession.cli", "bench", "session", "--json"],
            capture_output=True,
            text=True,
            env=env,
            cwd=str(folder),
        )
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if out.returncode != 0:
        last = (out.stderr.strip().splitlines() or ["no output"])[-1]
        raise FontsessionError(f"the baseline's bench failed: {last}", where=str(folder))
    rep = json.loads(out.stdout.strip().splitlines()[-1])
    rep["code"] = str(folder)
    return rep


def _run(cache=None) -> dict:
    from .. import pipeline
    from ..session import Session

    report: dict = {"targets": TARGETS}
    with tempfile.TemporaryDirectory(prefix="fontsession-bench-") as tmp:
        tmp = Path(tmp)
        base = tmp / "ten.fontsession"
        t0 = time.perf_counter()
        build(base, cache)
        log_line(
            f"built a {len(KEY_CHARS)}-key-character, {REVISIONS}-revision session in {time.perf_counter() - t0:.1f} s"
        )
        report["size_mb"] = round(base.stat().st_size / 1e6, 3)

        # -- open (warm cache) --
        Session.open(base, cache=cache).close()  # warm the OS file cache as a user's second open would
        t0, c0 = time.perf_counter(), time.process_time()
        s = Session.open(base, cache=cache)
        t1 = time.perf_counter()
        _ = s.templates
        t2 = time.perf_counter()
        s.prepare()
        kcs = s.key_chars()
        glyphs = s.glyphs()
        t3, c3 = time.perf_counter(), time.process_time()
        s.close()
        report["open"] = {
            "cpu": round(c3 - c0, 4),
            "file": round(t1 - t0, 4),
            "templates": round(t2 - t1, 4),
            "rows_and_current_revision": round(t3 - t2, 4),
            "total": round(t3 - t0, 4),
            "key_chars": len(kcs),
            "glyphs": len(glyphs),
        }

        # -- add one key char to sessions of 1, 5, 10 --
        adds = []
        for n in (1, 5, 10):
            copy = tmp / f"n{n}.fontsession"
            shutil.copyfile(base, copy)
            with Session.open(copy, cache=cache) as s:
                with s.file.write():
                    s.file.move(n, "checkout")  # revision n holds the first n key characters
                s.prepare()
                runs = []
                for _ in range(REPEATS):
                    if s.current != n:
                        s.checkout(n)  # the same add again, from the same parent
                    c0 = time.process_time()
                    rev = s.add([_spec(*ADDED)])
                    runs.append(dict(_stages(rev.seconds), cpu=round(time.process_time() - c0, 4)))
                incremental = runs[0]
                # the same add from scratch: every key character converted, every row rebuilt
                specs = [_spec(*kc) for kc in KEY_CHARS[:n]] + [_spec(*ADDED)]
                t0, c0 = time.perf_counter(), time.process_time()
                examples = [ex for sp in specs for ex in pipeline.parse_spec(sp)]
                t1 = time.perf_counter()
                gen = pipeline.generate(examples, s.templates, s.solver)
                t2 = time.perf_counter()
                from ..store import snapshot

                snapshot.encode(pipeline.font_spec(gen))
                t3, c3 = time.perf_counter(), time.process_time()
                scratch = {
                    "cpu": c3 - c0,
                    "read": t1 - t0,
                    "convert": gen.seconds["convert"],
                    "style_match": gen.seconds["style_match"],
                    "skeleton_match": gen.seconds["skeleton_match"],
                    "generate": gen.seconds["generate"],
                    "snapshot": t3 - t2,
                    "total": t3 - t0,
                }
                same = all(
                    abs(rev.skin_weights.get(t, 0.0) - float(w)) < 1e-6
                    for t, w in zip(s.templates.set.ids, gen.estimate.skin_weights)
                )
                totals = [r["total"] for r in runs]
                adds.append(
                    {
                        "key_chars_before": n,
                        "incremental": incremental,
                        "runs": runs,
                        "total_min": round(min(totals), 4),
                        "total_median": round(statistics.median(totals), 4),
                        "from_scratch": {k: round(v, 4) for k, v in scratch.items()},
                        "estimate_incremental": round(
                            incremental["rows"] + incremental["style_match"] + incremental["skeleton_match"], 4
                        ),
                        "estimate_from_scratch": round(
                            scratch["convert"] + scratch["style_match"] + scratch["skeleton_match"], 4
                        ),
                        "same_weights": same,
                    }
                )
                if n == 10:
                    report["export"] = _exports(s, tmp)
        report["add"] = adds

        # -- the CLI, a new process --
        copy = tmp / "cli.fontsession"
        shutil.copyfile(base, copy)
        env = dict(os.environ)
        if cache is not None:
            env["FONTSESSION_CACHE"] = str(cache)
        cmd = [sys.executable, "-m", "fontsession.cli", "add", str(copy), _spec("bitter-latin-400-normal", "h")]
        subprocess.run(cmd, capture_output=True, env=env)  # once to warm the OS caches
        walls, cpus, ok = [], [], True
        for _ in range(REPEATS):
            t0 = time.perf_counter()
            r0 = os.times()
            out = subprocess.run(cmd, capture_output=True, text=True, env=env)
            r1 = os.times()
            walls.append(time.perf_counter() - t0)
            cpus.append((r1.children_user - r0.children_user) + (r1.children_system - r0.children_system))
            ok = ok and out.returncode == 0
        report["cli_add"] = round(statistics.median(walls), 3)
        report["cli_add_min"] = round(min(walls), 3)
        report["cli_add_cpu"] = round(statistics.median(cpus), 3)
        report["cli_add_ok"] = ok
    return report


def verdict(value: float | None, target: float) -> str:
    """``met`` or ``NOT met`` for a measured ``value`` against its ``target`` (an upper bound)."""
    if value is None:
        return "not measured"
    return "met" if value <= target else "NOT met"


def _add_medians(rep: dict) -> dict[int, float]:
    """Key characters before → median total of the adds (the one add of older reports)."""
    return {a["key_chars_before"]: a.get("total_median", a["incremental"]["total"]) for a in rep["add"]}


def print_report(rep: dict) -> None:
    base = rep.get("baseline")
    if base is not None:
        print(f"baseline: {base.get('code')} (measured first, in its own process); then this code")
    o = rep["open"]
    print(
        f"open a {o['key_chars']}-key-character, {REVISIONS}-revision session: {o['total']:.3f} s "
        f"(cpu {o['cpu']:.3f}) "
        f"(file {o['file']:.3f}, templates {o['templates']:.3f}, rows + current revision "
        f"{o['rows_and_current_revision']:.3f})"
        + (f"; baseline {base['open']['total']:.3f} s (cpu {base['open']['cpu']:.3f})" if base else "")
        + f"; target ≤ {TARGETS['open']} s: {verdict(o['total'], TARGETS['open'])}"
    )
    stages = ("read", "convert", "rows", "style_match", "skeleton_match", "generate", "snapshot", "store")
    print("add one key character (s):  " + "  ".join(f"{k:>8}" for k in (*stages, "total", "cpu")))
    rows = [("", rep)] + ([("baseline ", base)] if base else [])
    for label, r in rows:
        for a in r["add"]:
            for how in ("incremental", "from_scratch"):
                row = a[how]
                print(
                    f"  {a['key_chars_before']:>2} → {a['key_chars_before'] + 1:<2} {label + how:<21}  "
                    + "  ".join(
                        f"{row.get(k, 0.0):8.3f}" if k in row else f"{'':>8}" for k in (*stages, "total", "cpu")
                    )
                )
            if "total_median" in a:
                print(
                    f"          {label}{len(a['runs'])} adds: total min {a['total_min']:.3f}, median "
                    f"{a['total_median']:.3f} s (the first {a['incremental']['total']:.3f})"
                )
            print(
                f"          {label}re-estimation {a['estimate_incremental']:.3f} s incremental vs "
                f"{a['estimate_from_scratch']:.3f} s from scratch; same weights: {a['same_weights']}"
            )
    medians = _add_medians(rep)
    base_medians = _add_medians(base) if base else {}
    for n, m in medians.items():
        was = f" (baseline {base_medians[n]:.3f})" if n in base_medians else ""
        print(
            f"  target: add at {n} key characters ≤ {TARGETS['add_total']} s: median {m:.3f} s{was}: "
            f"{verdict(m, TARGETS['add_total'])}"
        )
    for a in rep["add"]:
        print(
            f"  target: re-estimation at {a['key_chars_before']} ≤ {TARGETS['add_estimate']} s: "
            f"{a['estimate_incremental']:.3f} s: {verdict(a['estimate_incremental'], TARGETS['add_estimate'])}"
        )
    if "export" in rep:
        for ext, e in rep["export"].items():
            was = ""
            if base and "export" in base:
                was = f" (baseline median {base['export'][ext]['median']:.3f}, cpu {base['export'][ext]['cpu_median']:.3f})"
            print(
                f"export the current revision as {ext.upper()}: min {e['min']:.3f}, median {e['median']:.3f} s "
                f"(cpu {e['cpu_median']:.3f}){was}; target ≤ {TARGETS['export']} s: "
                f"{verdict(e['median'], TARGETS['export'])}"
            )
    was = f"; baseline {base['cli_add']:.2f} s (cpu {base['cli_add_cpu']:.2f})" if base else ""
    runs = f"median of {REPEATS}, min {rep['cli_add_min']:.2f}, " if "cli_add_min" in rep else ""
    print(
        f"fontsession add (new process, end to end): {rep['cli_add']:.2f} s ({runs}cpu {rep['cli_add_cpu']:.2f})"
        f"{'' if rep['cli_add_ok'] else ' (the command FAILED)'}{was}; target ≤ {TARGETS['cli_add']} s: "
        f"{verdict(rep['cli_add'] if rep['cli_add_ok'] else None, TARGETS['cli_add'])}"
    )
    was = f"; baseline {base['size_mb']:.2f} MB" if base else ""
    print(
        f"session file after {REVISIONS} revisions: {rep['size_mb']:.2f} MB{was}; target ≤ {TARGETS['size_mb']} MB: "
        f"{verdict(rep['size_mb'], TARGETS['size_mb'])}"
    )
