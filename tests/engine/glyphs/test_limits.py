"""Limits on the size of an outline (issue 25): the three drawings of the issue end quickly
with one line, and no template or corpus glyph comes near a limit."""

from __future__ import annotations

import random
import time
from pathlib import Path

import pytest

from fontsession.engine.glyphs import limits
from fontsession.engine.glyphs.svg_import import load_svg
from fontsession.errors import GlyphError


def _svg(tmp_path, name, body):
    f = tmp_path / name
    f.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 700 1000">{body}</svg>')
    return f


def _scribble(n, seed=1):
    r = random.Random(seed)
    pts = [(r.uniform(100, 600), r.uniform(100, 900)) for _ in range(n)]
    return '<path d="M' + " L".join(f"{x:.1f},{y:.1f}" for x, y in pts) + ' Z"/>'


def _dots(n, seed=1):
    r = random.Random(seed)
    return "".join(
        f'<rect x="{r.uniform(100, 600):.1f}" y="{r.uniform(100, 900):.1f}" width="6" height="6"/>' for _ in range(n)
    )


@pytest.mark.parametrize(
    "name, body, says",
    [
        ("scribble.svg", _scribble(5000), "5,000 segments crossing ~"),
        ("scribble1500.svg", _scribble(1500), "1,500 segments crossing ~"),
        ("dots.svg", _dots(3000), "3,000 contours"),
    ],
)
def test_the_issues_drawings_end_quickly_with_one_line(tmp_path, name, body, says):
    f = _svg(tmp_path, name, body)
    t0 = time.perf_counter()
    with pytest.raises(GlyphError) as err:
        load_svg(f, char="g")
    assert time.perf_counter() - t0 < 20  # loose: the strict 5 s is bench fuzz's
    line = str(err.value)
    assert "\n" not in line
    assert line.startswith(f"g={f}: ") and says in line and "a glyph outline has at most" in line


def test_the_crossing_estimate_is_close_and_exact_when_small():
    r = random.Random(3)
    pts = [(r.uniform(0, 1), r.uniform(0, 1)) for _ in range(300)]
    cmds = [("moveTo", (pts[0],))] + [("lineTo", (p,)) for p in pts[1:]] + [("closePath", ())]
    exact, is_exact = limits.crossings(cmds)
    assert is_exact and exact > 1000
    old = limits.EXACT_PAIRS
    try:
        limits.EXACT_PAIRS = 10  # force the sampled estimate
        est, is_exact = limits.crossings(cmds)
    finally:
        limits.EXACT_PAIRS = old
    assert not is_exact and abs(est - exact) < 0.1 * exact
    square = [
        ("moveTo", ((0, 0),)),
        ("lineTo", ((1, 0),)),
        ("lineTo", ((1, 1),)),
        ("lineTo", ((0, 1),)),
        ("closePath", ()),
    ]
    bowtie = [
        ("moveTo", ((0, 0),)),
        ("lineTo", ((1, 1),)),
        ("lineTo", ((1, 0),)),
        ("lineTo", ((0, 1),)),
        ("closePath", ()),
    ]
    assert limits.crossings(square) == (0, True)
    assert limits.crossings(bowtie) == (1, True)


def test_copies_of_one_square_count_as_crossings(tmp_path):
    """Coincident edges cost pathops as much as crossings: a hundred copies of one square (what an
    entity expansion makes) took a minute; now they are refused at once."""
    d = "M350,150 h10 v10 h-10 Z " * 100
    f = _svg(tmp_path, "copies.svg", f'<path d="{d}"/>')
    t0 = time.perf_counter()
    with pytest.raises(GlyphError, match="crossing 19,800 times"):
        load_svg(f, char="o")
    assert time.perf_counter() - t0 < 20


def test_megabytes_of_path_data_are_refused_before_parsing(tmp_path):
    f = _svg(tmp_path, "huge.svg", '<path d="' + "M350,150 h10 v10 h-10 Z " * 100_000 + '"/>')
    t0 = time.perf_counter()
    with pytest.raises(GlyphError, match="100,000 contours"):
        load_svg(f, char="o")
    assert time.perf_counter() - t0 < 20


def test_a_thin_long_comb_is_refused_before_conversion(tmp_path):
    pts = []
    n = 30
    for i in range(n):
        x0 = 100 + i * 500 / n
        pts += [(x0, 100), (x0, 900), (x0 + 250 / n, 900), (x0 + 250 / n, 100)]
    pts += [(600, 100), (600, 50), (100, 50)]
    f = _svg(tmp_path, "comb.svg", '<path d="M' + " L".join(f"{x:.3f},{y:.3f}" for x, y in pts) + ' Z"/>')
    with pytest.raises(GlyphError, match="stroke widths long"):
        load_svg(f, char="m")


@pytest.mark.slow
def test_no_template_and_no_corpus_glyph_reaches_a_limit():
    from fontsession.bench.fuzz import default_fonts, measure_fonts

    fonts = default_fonts(Path(__file__).resolve().parents[2] / "corpus")  # installed or not
    assert len(fonts) >= 100  # the 41 templates and the 66 corpus fonts
    measured = measure_fonts(fonts)
    for key, (value, where) in measured.items():
        limit = getattr(limits.LIMITS, key)
        assert value <= getattr(limits.MEASURED, key) + 0.5, f"{where}: {key} {value} is more than MEASURED says"
        assert value * 4 <= limit, f"{where}: {key} {value} is within 4× of the limit {limit}"
