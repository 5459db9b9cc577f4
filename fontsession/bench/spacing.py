"""``fontsession bench spacing``: advance widths and side bearings against the true fonts.

    fontsession bench spacing [--corpus DIR] [--chars CHARS] [--limit N] [--json]

For every font of the held-out corpus (``tests/corpus``; fonts whose
families are not templates), a font is generated from its example characters
(``--chars``, default ``A``) with the whole template database, and every
other letter and digit (and, separately, every modelled punctuation mark both
fonts have) is compared with the true glyph, in cap-height units:

* **advance**: |generated advance − true advance|;
* **side bearings**: |generated − true| left and right side bearing (ink box
  to the origin and to the advance).

The baseline is the *nearest template* — the template whose example glyphs
best match the corpus font's (mean IoU, as ``bench quality`` picks it) —
with its own advances and side bearings used as they are.  Reported: the
mean absolute errors over all characters and fonts, per category, and for how
many fonts the generated spacing beats the nearest template's.

The corpus is for measuring only: nothing is tuned on it.
"""

from __future__ import annotations

import json
import string
import sys
import time

import numpy as np

from ..errors import FontsessionError, SpecError

LETTERS_DIGITS = string.ascii_uppercase + string.ascii_lowercase + string.digits
DEFAULT_EXAMPLES = "A"


def _metrics_of_polys(polys, advance: float):
    """(advance, lsb, rsb) of polygons in cap units, None without ink."""
    pts = [np.asarray(p) for p in polys if len(p)]
    if not pts:
        return None
    allp = np.vstack(pts)
    x0, x1 = float(allp[:, 0].min()), float(allp[:, 0].max())
    return float(advance), x0, float(advance) - x1


def true_metrics(src, ch: str):
    """(advance, lsb, rsb) of a real font's glyph in cap units, or None."""
    from ..engine.glyphs.outline import polygons

    if not src.has(ch):
        return None
    try:
        outline = src.outline(ch)
        return _metrics_of_polys(polygons(outline), outline.advance)
    except FontsessionError:
        return None


def _errors(got, want) -> tuple[float, float, float] | None:
    if got is None or want is None:
        return None
    return abs(got[0] - want[0]), abs(got[1] - want[1]), abs(got[2] - want[2])


def spacing_font(bench, font, examples: str, chars: str) -> dict:
    """Errors of one corpus font: generated and nearest template, per character."""
    from .. import pipeline
    from ..engine.glyphs.outline import open_font, polygons
    from .common import iou_masks, raster

    src = open_font(font.path)
    ex = pipeline.parse_spec(f"{font.path}:{examples}")
    gen = pipeline.generate(ex, bench.templates)
    # the nearest template by the example glyphs
    scores = np.zeros(len(bench.ids))
    for c in examples:
        mask = raster(polygons(src.outline(c)))
        for i, tid in enumerate(bench.ids):
            real = bench.real(tid, c)
            scores[i] += iou_masks(mask, real) if real is not None else -1.0
    nearest = bench.ids[int(np.argmax(scores))]
    near_src = bench.source(nearest)
    per_char = {}
    for ch in chars:
        if ch in examples:
            continue
        want = true_metrics(src, ch)
        g = gen.glyphs.get(ch)
        ours = _errors(None if g is None else _metrics_of_polys(g.contours, g.advance), want)
        theirs = _errors(true_metrics(near_src, ch), want)
        if ours is None or theirs is None:
            continue
        per_char[ch] = {"generated": [round(v, 5) for v in ours], "nearest": [round(v, 5) for v in theirs]}
    return {
        "id": font.id,
        "category": font.category or (font.tags[0] if font.tags else ""),
        "nearest": nearest,
        "chars": per_char,
    }


def _summary(fonts: list[dict], subset) -> dict:
    gen = np.array([c["generated"] for f in fonts for ch, c in f["chars"].items() if ch in subset]).reshape(-1, 3)
    near = np.array([c["nearest"] for f in fonts for ch, c in f["chars"].items() if ch in subset]).reshape(-1, 3)
    wins = 0
    counted = 0
    for f in fonts:
        rows = [c for ch, c in f["chars"].items() if ch in subset]
        if not rows:
            continue
        counted += 1
        wins += np.mean([r["generated"][0] for r in rows]) < np.mean([r["nearest"][0] for r in rows])

    def mean(a, k):
        return round(float(a[:, k].mean()), 4) if len(a) else None

    return {
        "glyphs": int(len(gen)),
        "advance": {"generated": mean(gen, 0), "nearest": mean(near, 0)},
        "lsb": {"generated": mean(gen, 1), "nearest": mean(near, 1)},
        "rsb": {"generated": mean(gen, 2), "nearest": mean(near, 2)},
        "fonts": counted,
        "fonts_better": int(wins),
    }


def run_spacing(corpus=None, examples: str = DEFAULT_EXAMPLES, limit=None, templates=None, cache=None) -> dict:
    from ..engine.conversion.templates import modelled_chars
    from .common import Bench
    from .examples import load_corpus

    t0 = time.perf_counter()
    fonts = load_corpus(corpus)
    if limit:
        fonts = fonts[:limit]
    bench = Bench(templates, cache)
    punctuation = "".join(c for c in modelled_chars() if c not in LETTERS_DIGITS)
    results, skipped = [], []
    for k, font in enumerate(fonts):
        try:
            results.append(spacing_font(bench, font, examples, LETTERS_DIGITS + punctuation))
        except FontsessionError as exc:
            skipped.append({"id": font.id, "reason": str(exc)})
        if sys.stderr.isatty():
            print(f"\rspacing: {k + 1}/{len(fonts)} fonts", end="", file=sys.stderr, flush=True)
    if sys.stderr.isatty():
        print(file=sys.stderr)
    categories = sorted({r["category"] for r in results})
    return {
        "examples": examples,
        "letters_digits": _summary(results, set(LETTERS_DIGITS)),
        "punctuation": _summary(results, set(punctuation)),
        "per_category": {
            c: _summary([r for r in results if r["category"] == c], set(LETTERS_DIGITS)) for c in categories
        },
        "skipped": skipped,
        "fonts": results,
        "seconds": round(time.perf_counter() - t0, 1),
    }


def print_spacing(rep: dict) -> None:
    def line(label, s):
        a, l, r = s["advance"], s["lsb"], s["rsb"]
        if not s["glyphs"]:
            return f"{label:<16} (none)"
        return (
            f"{label:<16} advance {a['generated']:.4f} vs {a['nearest']:.4f}   "
            f"lsb {l['generated']:.4f} vs {l['nearest']:.4f}   rsb {r['generated']:.4f} vs {r['nearest']:.4f}   "
            f"better for {s['fonts_better']}/{s['fonts']} fonts ({s['glyphs']} glyphs)"
        )

    print(f"mean absolute error in cap heights, generated from {rep['examples']!r} vs the nearest template:")
    print(line("letters, digits", rep["letters_digits"]))
    print(line("punctuation", rep["punctuation"]))
    for cat, s in rep["per_category"].items():
        print(line(f"  {cat or '-'}", s))
    for s in rep["skipped"]:
        print(f"skipped {s['id']}: {s['reason']}")
    print(f"{rep['seconds']:.0f} s")


def run(args) -> int:
    if args.limit is not None and args.limit < 1:
        raise SpecError("--limit must be at least 1")
    rep = run_spacing(
        corpus=args.corpus,
        examples=args.chars or DEFAULT_EXAMPLES,
        limit=args.limit,
        templates=args.templates,
        cache=args.cache,
    )
    if args.json:
        print(json.dumps(rep))
    else:
        print_spacing(rep)
    return 0
