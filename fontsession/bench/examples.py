"""``fontsession bench examples``: every character of real fonts as an example.

    fontsession bench examples [--corpus DIR] [--limit N] [--jobs N] [--json]

For every font of the corpus (default: the checkout's held-out corpus,
``tests/corpus/corpus.toml``; any folder of fonts works too), each of the 62
characters of :data:`CHARSET` alone is the example → convert → generate →
write an OTF and a TTF (to a temporary folder, reopened and checked); then all
the font's characters that converted alone, at once, → generate → OTF + TTF.
It goes through the pipeline users get (:func:`pipeline.parse_spec`,
:func:`pipeline.generate`, :func:`pipeline.font_spec` and the font writer).

It reports the conversion rate of the examples (letters A–Z a–z and digits
separately, overall and per category), every failure with its reason, the
failures grouped by reason, and the crashes: any exception that is not a
:class:`FontsessionError` is a crash (a bug), summarised in one line (type,
message, file:line).

Fonts are processed in parallel worker processes (``--jobs``, default all
cores); each worker loads the template database once.
"""

from __future__ import annotations

import dataclasses
import json
import multiprocessing
import os
import re
import string
import sys
import tempfile
import time
import traceback
from collections import Counter, defaultdict
from pathlib import Path

from ..errors import FontsessionError, SpecError

#: The held-out corpus of the checkout (an installed copy does not ship it: then
#: ``tests/corpus`` of the current directory, else ``--corpus DIR``).
DEFAULT_CORPUS = Path(__file__).resolve().parents[2] / "tests" / "corpus"
CORPUS_CATALOG = "corpus.toml"
LETTERS = string.ascii_uppercase + string.ascii_lowercase
DIGITS = string.digits
FORMATS = (".otf", ".ttf")

# -- command line ------------------------------------------------------------------------


def add_arguments(p) -> None:
    """The options only ``bench examples`` uses (``--limit`` and ``--json`` are shared)."""
    p.add_argument(
        "--corpus", metavar="DIR", help="examples: folder with corpus.toml or font files (default: tests/corpus)"
    )
    p.add_argument(
        "--jobs", type=int, default=None, metavar="N", help="examples: worker processes (default: all cores)"
    )
    p.add_argument("--chars", metavar="CHARS", help="examples: only these characters (default: all 62)")


def run(args) -> int:
    if args.limit is not None and args.limit < 1:
        raise SpecError("--limit must be at least 1")
    if args.jobs is not None and args.jobs < 1:
        raise SpecError("--jobs must be at least 1")
    rep = run_examples(
        corpus=args.corpus,
        limit=args.limit,
        jobs=args.jobs,
        templates=args.templates,
        cache=args.cache,
        chars=args.chars or None,
    )
    if args.json:
        print(json.dumps(rep))
    else:
        print_examples(rep)
    return 0


# -- the corpus ------------------------------------------------------------------------------


def load_corpus(corpus: str | Path | None = None):
    """The corpus fonts: ``corpus.toml`` (the catalog format plus ``category``),
    else ``catalog.toml``, else every font file of the folder."""
    from ..engine.glyphs.catalog import CATALOG_NAME, load_catalog

    if corpus:
        root = Path(corpus).expanduser().resolve()
    else:
        root = next((d for d in (DEFAULT_CORPUS, Path.cwd() / "tests" / "corpus") if d.is_dir()), DEFAULT_CORPUS)
    if not root.is_dir():
        raise SpecError(f"{root}: the corpus folder does not exist (give --corpus DIR)")
    name = CORPUS_CATALOG if (root / CORPUS_CATALOG).is_file() else CATALOG_NAME
    return load_catalog(root, name=name)


# -- one font, in a worker ---------------------------------------------------------------------

_TEMPLATES: dict = {}  # (templates dir, cache file) -> pipeline.Templates
_TEMPLATE_ARGS: tuple = (None, None)  # what this process benches against


def _load_templates(progress=None):
    """The template database of :data:`_TEMPLATE_ARGS`, loaded once per process."""
    if _TEMPLATE_ARGS not in _TEMPLATES:
        from .. import pipeline
        from ..store.cache import TemplateCache

        templates, cache_path = _TEMPLATE_ARGS
        cache = TemplateCache(cache_path) if cache_path else None
        try:
            _TEMPLATES[_TEMPLATE_ARGS] = pipeline.load_templates(
                Path(templates) if templates else None, cache, progress=progress
            )
        finally:
            if cache is not None:
                cache.close()
    return _TEMPLATES[_TEMPLATE_ARGS]


def _init_worker(templates, cache_path) -> None:
    global _TEMPLATE_ARGS
    _TEMPLATE_ARGS = (templates, cache_path)
    _load_templates()


def crash_line(exc: BaseException) -> str:
    """``Type: message at file:line (function)``: where in fontsession an unexpected
    exception rose (and, when that was in a library, the library's frame)."""
    package = Path(__file__).resolve().parent
    frames = traceback.extract_tb(exc.__traceback__)

    def ours(frame) -> bool:
        return Path(frame.filename).resolve().is_relative_to(package)

    def short(frame) -> str:
        path = Path(frame.filename).resolve()
        name = path.relative_to(package.parent).as_posix() if ours(frame) else path.name
        return f"{name}:{frame.lineno} ({frame.name})"

    message = " ".join(str(exc).split())[:200]
    text = f"{type(exc).__name__}: {message}" if message else type(exc).__name__
    mine = [f for f in frames if ours(f)]
    if mine:
        text += f" at {short(mine[-1])}"
    if frames and (not mine or frames[-1] is not mine[-1]):
        text += f", raised in {short(frames[-1])}"
    return text


def _reason(exc: FontsessionError, source: str) -> str:
    text = " ".join(str(exc).split())
    prefix = f"{source}: "
    return text[len(prefix) :] if text.startswith(prefix) else text


def _check_font(path: Path, chars, examples) -> None:
    """Reopen a written font: every generated char is mapped, every example has ink."""
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.ttLib import TTFont

    with TTFont(path) as font:
        cmap = font.getBestCmap()
        missing = [c for c in chars if ord(c) not in cmap]
        if missing:
            raise RuntimeError(f"{path.name}: {''.join(missing)} missing from the cmap")
        glyphs = font.getGlyphSet()
        for c in examples:
            pen = BoundsPen(glyphs)
            glyphs[cmap[ord(c)]].draw(pen)
            if pen.bounds is None:
                raise RuntimeError(f"{path.name}: the example {c!r} is empty")


def _attempt(examples, tmp: Path, stem: str) -> dict:
    """generate → OTF + TTF for these examples: {"status", "stage", "reason", ...}."""
    from .. import pipeline
    from ..engine.output.export import write_fonts

    templates = _load_templates()
    stage = "convert"
    try:
        gen = pipeline.generate(examples, templates)
        stage = "write"
        paths = write_fonts(pipeline.font_spec(gen), [tmp / f"{stem}{ext}" for ext in FORMATS])
        for path in paths:
            _check_font(path, gen.glyphs, [ex.char for ex in gen.examples])
            path.unlink()
    except FontsessionError as exc:
        if stage == "convert" and any(ex.model is not None for ex in examples):
            stage = "generate"  # converted; the estimation refused it
        source = examples[0].source if len(examples) == 1 else ""
        return {"status": "fail", "stage": stage, "reason": _reason(exc, source)}
    except Exception as exc:
        if stage == "convert" and any(ex.model is not None for ex in examples):
            stage = "generate"
        return {"status": "crash", "stage": stage, "reason": crash_line(exc)}
    return {"status": "ok", "not_generated": "".join(gen.failed)}


def _read_examples(path: Path, chars: str) -> tuple[dict, dict]:
    """char → ExampleGlyph from ``FONTFILE:CHARS`` (one spec; per char when that fails)."""
    from .. import pipeline

    try:
        return {ex.char: ex for ex in pipeline.parse_spec(f"{path}:{chars}")}, {}
    except FontsessionError:
        pass
    got, failed = {}, {}
    for ch in chars:
        try:
            got[ch] = pipeline.parse_spec(f"{path}:{ch}")[0]
        except FontsessionError as exc:
            failed[ch] = {"status": "fail", "stage": "read", "reason": _reason(exc, str(path))}
        except Exception as exc:
            failed[ch] = {"status": "crash", "stage": "read", "reason": crash_line(exc)}
    return got, failed


def bench_font(entry: dict, chars: str | None = None) -> dict:
    """Every char of one font alone, then all that converted at once."""
    from ..engine.conversion.templates import CHARSET

    chars = chars or CHARSET
    t0 = time.perf_counter()
    path = Path(entry["path"])
    singles: dict[str, dict] = {}
    with tempfile.TemporaryDirectory(prefix="fontsession-bench-") as tmp:
        examples, singles = _read_examples(path, chars)
        for ch in chars:
            if ch in examples:
                singles[ch] = _attempt([dataclasses.replace(examples[ch], model=None)], Path(tmp), "one")
        converted = [
            ch for ch in chars if singles[ch]["status"] == "ok" or singles[ch]["stage"] not in ("read", "convert")
        ]
        together = [dataclasses.replace(examples[ch], model=None) for ch in converted]
        if together:
            every = _attempt(together, Path(tmp), "all")
        else:
            every = {"status": "fail", "stage": "convert", "reason": "no character converted"}
    every["chars"] = "".join(converted)
    return {
        **entry,
        "singles": {ch: singles[ch] for ch in chars},
        "all": every,
        "seconds": round(time.perf_counter() - t0, 2),
    }


# -- the whole corpus ----------------------------------------------------------------------------


def run_examples(corpus=None, limit=None, jobs=None, templates=None, cache=None, chars=None, log=None) -> dict:
    """Bench every corpus font (see the module doc); returns the report dict."""
    global _TEMPLATE_ARGS
    from ..store.template_db import stderr_progress

    log = log or (lambda msg: print(msg, file=sys.stderr, flush=True))
    t0 = time.perf_counter()
    fonts = load_corpus(corpus)[:limit] if limit else load_corpus(corpus)
    entries = [
        {
            "id": f.id,
            "family": f.family,
            "category": f.category or (f.tags[0] if f.tags else ""),
            "path": str(f.path),
            "version": f.version,
        }
        for f in fonts
    ]
    # Convert what the template cache lacks once, here, before the workers read it.
    _TEMPLATE_ARGS = (templates, cache)
    _load_templates(progress=stderr_progress())
    jobs = max(1, min(jobs or os.cpu_count() or 1, len(entries)))
    results = []
    if jobs == 1:
        for e in entries:
            results.append(bench_font(e, chars))
            log(_progress_line(results[-1], len(results), len(entries)))
    else:
        methods = multiprocessing.get_all_start_methods()
        ctx = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
        # One BLAS thread per worker: the workers already use every core.
        saved = {k: os.environ.get(k) for k in _THREAD_VARS}
        os.environ.update({k: "1" for k in _THREAD_VARS})
        try:
            with ctx.Pool(jobs, initializer=_init_worker, initargs=(templates, cache)) as pool:
                for res in pool.imap_unordered(_bench_entry, [(e, chars) for e in entries]):
                    results.append(res)
                    log(_progress_line(res, len(results), len(entries)))
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
    order = {e["id"]: i for i, e in enumerate(entries)}
    results.sort(key=lambda r: order[r["id"]])
    return summarise(results, time.perf_counter() - t0, jobs)


_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def _bench_entry(args):
    return bench_font(*args)


def _progress_line(res: dict, done: int, total: int) -> str:
    bad = sum(r["status"] != "ok" for r in res["singles"].values())
    return (
        f"[{done}/{total}] {res['id']}: {len(res['singles']) - bad}/{len(res['singles'])} ok, "
        f"all at once {res['all']['status']}, {res['seconds']:.0f} s"
    )


def _rate(ok: int, n: int) -> float | None:
    return round(ok / n, 4) if n else None


def reason_group(reason: str) -> str:
    """A failure reason without what is particular to one glyph — the character, the
    variant names, the owners a contour visits — so that failures of one kind group
    together ("the glyph has 2 separate pieces, the model 1" for K, k and 0 alike;
    a stroke too short keeps its name: stem_t–arch_j is the spur of m and n)."""
    m = re.search(r"does not fit its skeleton model \((.*)\)$", reason)
    if not m:
        return re.sub(r"'.'", "'…'", reason)
    parts = set()
    for part in m.group(1).split("; "):
        part = re.sub(r"^[\w-]+: ", "", part)  # the variant's name
        part = re.sub(
            r"contour \d+ visits .*: not in the order of the model",
            "a contour visits the owners out of the model's order",
            part,
        )
        parts.add(part)
    return " / ".join(sorted(parts))


def summarise(results: list[dict], seconds: float, jobs: int) -> dict:
    """Counts, rates (letters, digits; per category), failures and crashes."""
    kinds = {"letters": LETTERS, "digits": DIGITS}
    counts: dict = {"all": Counter()}
    failures, crashes = [], []
    for res in results:
        cat = counts.setdefault(res["category"] or "-", Counter())
        for ch, r in res["singles"].items():
            kind = "letters" if ch in LETTERS else "digits" if ch in DIGITS else "other"
            converted = r["status"] == "ok" or r["stage"] not in ("read", "convert")
            for c in (counts["all"], cat):
                c[f"{kind}"] += 1
                c[f"{kind}_converted"] += converted
                c[f"{kind}_ok"] += r["status"] == "ok"
            if r["status"] != "ok":
                item = {
                    "font": res["id"],
                    "category": res["category"],
                    "char": ch,
                    "mode": "alone",
                    "stage": r["stage"],
                    "reason": r["reason"],
                }
                (crashes if r["status"] == "crash" else failures).append(item)
        a = res["all"]
        counts["all"]["fonts_all_ok"] += a["status"] == "ok"
        if a["status"] != "ok":
            item = {
                "font": res["id"],
                "category": res["category"],
                "char": a["chars"],
                "mode": "all",
                "stage": a["stage"],
                "reason": a["reason"],
            }
            (crashes if a["status"] == "crash" else failures).append(item)

    def rates(c: Counter) -> dict:
        out = {}
        for kind in kinds:
            out[kind] = c[kind]
            out[f"{kind}_converted"] = c[f"{kind}_converted"]
            out[f"{kind}_rate"] = _rate(c[f"{kind}_converted"], c[kind])
            out[f"{kind}_written"] = c[f"{kind}_ok"]
        return out

    groups = defaultdict(list)
    for f in failures:
        groups[(f["stage"], reason_group(f["reason"]))].append(f"{f['font']}:{f['char']}")
    return {
        "measure": "examples",
        "fonts": len(results),
        "generations": sum(len(r["singles"]) + 1 for r in results),
        **rates(counts["all"]),
        "all_at_once_ok": counts["all"]["fonts_all_ok"],
        "categories": {k: rates(v) for k, v in sorted(counts.items()) if k != "all"},
        "failures": failures,
        "failure_groups": [
            {"stage": s, "reason": r, "count": len(v), "glyphs": v}
            for (s, r), v in sorted(groups.items(), key=lambda kv: -len(kv[1]))
        ],
        "crashes": crashes,
        "not_generated": {r["id"]: r["all"].get("not_generated", "") for r in results if r["all"].get("not_generated")},
        "jobs": jobs,
        "seconds": round(seconds, 1),
    }


def _pct(ok: int, n: int) -> str:
    return f"{ok}/{n} ({100 * ok / n:.1f}%)" if n else "-"


def print_examples(rep: dict) -> None:
    for f in rep["failures"]:
        what = f["char"] if f["mode"] == "alone" else f"all at once ({len(f['char'])} chars)"
        print(f"FAIL {f['font']} {what} [{f['stage']}]: {f['reason']}")
    for f in rep["crashes"]:
        what = f["char"] if f["mode"] == "alone" else f"all at once ({len(f['char'])} chars)"
        print(f"CRASH {f['font']} {what} [{f['stage']}]: {f['reason']}")
    if rep["failure_groups"]:
        print("failures by reason:")
        for g in rep["failure_groups"]:
            print(f"  {g['count']:4d}  [{g['stage']}] {g['reason']}")
    print("per category (examples that convert: letters, digits):")
    for cat, c in rep["categories"].items():
        print(
            f"  {cat:<8} letters {_pct(c['letters_converted'], c['letters'])}, "
            f"digits {_pct(c['digits_converted'], c['digits'])}"
        )
    print(
        f"{rep['fonts']} fonts, {rep['generations']} generations (each char alone, then all at once), "
        f"{rep['jobs']} jobs, {rep['seconds']:.0f} s"
    )
    print(
        f"examples convert: letters {_pct(rep['letters_converted'], rep['letters'])}, "
        f"digits {_pct(rep['digits_converted'], rep['digits'])}; "
        f"written as OTF+TTF: letters {rep['letters_written']}, digits {rep['digits_written']}; "
        f"all at once: {rep['all_at_once_ok']}/{rep['fonts']} fonts"
    )
    print(f"crashes: {len(rep['crashes'])}")
