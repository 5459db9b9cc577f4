"""``fontsession bench examples`` counts what converts, what fails and why, and what crashes.

A two-font corpus against a two-template database: Inter (held out) whose
``A``, ``o`` and ``0`` convert and whose ``&`` has no skeleton model; and a
font made here whose ``o`` is a solid disc (no counter: it cannot fit the
model) and which lacks ``A``, ``0`` and ``&``.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from fontTools.fontBuilder import FontBuilder
from fontTools.pens.ttGlyphPen import TTGlyphPen
from helpers import warm_cache

from fontsession import pipeline
from fontsession.bench import examples as bench_examples
from fontsession.engine.glyphs.catalog import templates_dir

CORPUS = Path(__file__).resolve().parent / "corpus"
CHARS = "Ao0&"

pytestmark = pytest.mark.slow


def disc_font(path: Path) -> Path:
    """H (for the cap height) and an o that is a solid disc."""
    fb = FontBuilder(1000, isTTF=True)
    fb.setupGlyphOrder([".notdef", "H", "o"])
    fb.setupCharacterMap({ord("H"): "H", ord("o"): "o"})
    glyphs = {".notdef": TTGlyphPen(None).glyph()}
    pen = TTGlyphPen(None)
    for x0, y0, x1, y1 in ((50, 0, 150, 700), (450, 0, 550, 700), (150, 300, 450, 400)):
        pen.moveTo((x0, y0)), pen.lineTo((x0, y1)), pen.lineTo((x1, y1)), pen.lineTo((x1, y0))
        pen.closePath()
    glyphs["H"] = pen.glyph()
    pen = TTGlyphPen(None)
    pts = [(300 + 250 * math.cos(-a * math.pi / 16), 250 + 250 * math.sin(-a * math.pi / 16)) for a in range(32)]
    pen.moveTo(pts[0])
    for p in pts[1:]:
        pen.lineTo(p)
    pen.closePath()
    glyphs["o"] = pen.glyph()
    fb.setupGlyf(glyphs)
    fb.setupHorizontalMetrics({n: (600, 0) for n in glyphs})
    fb.setupHorizontalHeader(ascent=900, descent=-200)
    fb.setupOS2(sCapHeight=700, sxHeight=500)
    fb.setupNameTable({"familyName": "Disc", "styleName": "Regular"})
    fb.setupPost()
    fb.save(str(path))
    return path


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    root = tmp_path_factory.mktemp("bench-examples")
    db = root / "templates"
    db.mkdir()
    for name in ("roboto", "lora"):
        shutil.copy(templates_dir() / "fonts" / f"{name}-latin-400-normal.woff2", db)
    corpus = root / "corpus"
    (corpus / "fonts").mkdir(parents=True)
    shutil.copy(CORPUS / "fonts" / "inter-latin-400-normal.woff2", corpus / "fonts")
    disc_font(corpus / "fonts" / "disc.ttf")
    (corpus / "corpus.toml").write_text(
        '[[font]]\nid = "inter"\nfamily = "Inter"\ncategory = "sans"\nweight = 400\nstyle = "normal"\n'
        'file = "fonts/inter-latin-400-normal.woff2"\n\n'
        '[[font]]\nid = "disc"\nfamily = "Disc"\ncategory = "display"\nweight = 400\nstyle = "normal"\n'
        'file = "fonts/disc.ttf"\n'
    )
    cache = warm_cache(root / "cache.sqlite")
    report = bench_examples.run_examples(
        corpus=corpus, jobs=1, templates=str(db), cache=str(cache), chars=CHARS, log=lambda msg: None
    )
    return {"db": db, "corpus": corpus, "cache": cache, "report": report}


def test_counts_conversions_and_failures(setup):
    rep = setup["report"]
    assert rep["fonts"] == 2 and rep["generations"] == 2 * (len(CHARS) + 1)
    # letters: Inter's A and o convert; the disc font's A is missing and its o has no counter
    assert (rep["letters"], rep["letters_converted"], rep["letters_written"]) == (4, 2, 2)
    assert rep["letters_rate"] == 0.5
    assert (rep["digits"], rep["digits_converted"]) == (2, 1)
    assert rep["categories"]["sans"]["letters_rate"] == 1.0
    assert rep["categories"]["display"]["letters_converted"] == 0
    assert rep["crashes"] == []
    fails = {(f["font"], f["char"], f["mode"]): f for f in rep["failures"]}
    assert set(fails) == {
        ("inter", "&", "alone"),
        ("disc", "A", "alone"),
        ("disc", "o", "alone"),
        ("disc", "0", "alone"),
        ("disc", "&", "alone"),
        ("disc", "", "all"),
    }
    assert "no skeleton model" in fails[("inter", "&", "alone")]["reason"]
    assert fails[("inter", "&", "alone")]["stage"] == "convert"
    assert fails[("disc", "A", "alone")]["stage"] == "read" and "'A'" in fails[("disc", "A", "alone")]["reason"]
    assert fails[("disc", "o", "alone")]["stage"] == "convert"
    assert "counter" in fails[("disc", "o", "alone")]["reason"]
    # every failure is in exactly one group
    assert sum(g["count"] for g in rep["failure_groups"]) == len(rep["failures"])
    # all at once: Inter's three converting chars together
    assert rep["all_at_once_ok"] == 1


def test_a_crash_is_reported_in_one_line(setup, monkeypatch):
    real = pipeline.generate

    def buggy(examples, templates, *args, **kwargs):
        if any(ex.char == "o" for ex in examples):
            return {}["no such key"]  # a bug, not a FontsessionError
        return real(examples, templates, *args, **kwargs)

    monkeypatch.setattr(pipeline, "generate", buggy)
    rep = bench_examples.run_examples(
        corpus=setup["corpus"],
        jobs=1,
        templates=str(setup["db"]),
        cache=str(setup["cache"]),
        chars="Ao",
        limit=1,
        log=lambda m: None,
    )
    crashes = {(c["char"], c["mode"]): c for c in rep["crashes"]}
    assert set(crashes) == {("o", "alone")}  # all at once: only A, which converted alone
    line = crashes[("o", "alone")]["reason"]
    assert line.startswith("KeyError: 'no such key'") and "test_bench_examples.py:" in line
    assert "bench/examples.py:" in line and "\n" not in line
    assert rep["letters_written"] == 1 and rep["all_at_once_ok"] == 1


def test_the_command_runs_workers_and_prints_json(setup, tmp_path):
    env = dict(os.environ, FONTSESSION_CACHE=str(setup["cache"]))
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "fontsession.cli",
            "bench",
            "examples",
            "--corpus",
            setup["corpus"],
            "--templates",
            setup["db"],
            "--chars",
            "o0",
            "--jobs",
            "2",
            "--json",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    assert out.returncode == 0, out.stderr
    rep = json.loads(out.stdout)
    assert rep["jobs"] == 2 and rep["fonts"] == 2
    assert (rep["letters"], rep["letters_converted"], rep["digits_converted"]) == (2, 1, 1)
    text = subprocess.run(
        [
            sys.executable,
            "-m",
            "fontsession.cli",
            "bench",
            "examples",
            "--corpus",
            setup["corpus"],
            "--templates",
            setup["db"],
            "--chars",
            "o",
            "--jobs",
            "1",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    assert text.returncode == 0, text.stderr
    assert "FAIL disc o [convert]:" in text.stdout and text.stdout.rstrip().endswith("crashes: 0")
