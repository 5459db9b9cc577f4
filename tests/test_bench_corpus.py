"""The held-out corpus benchmark (fontsession.bench.corpus): what it reads and how it sums up."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import ROOT

from fontsession.bench.corpus import CATEGORIES, load_corpus, summarise
from fontsession.cli import main
from fontsession.engine.blending.blobs import glyph_turning, total_turning


def test_the_corpus_has_every_category_and_no_template_family():
    corpus = load_corpus(ROOT / "tests" / "corpus")
    assert len(corpus) >= 60
    assert {f.category for f in corpus} == set(CATEGORIES)
    assert all(f.path.is_file() for f in corpus)
    from fontsession.engine.glyphs.catalog import load_catalog

    families = {t.family for t in load_catalog()}
    assert not families & {f.family for f in corpus}


def test_a_bad_corpus_is_one_line_and_exit_1(tmp_path, capsys):
    assert main(["bench", "quality", "--corpus", str(tmp_path / "nowhere")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "corpus directory not found" in err[0]
    assert main(["bench", "speed", "--corpus", str(tmp_path)]) == 1


def _row(font, cat, iou, near, orac):
    return {
        "font": font,
        "category": cat,
        "consistency": {"mean": 0.8},
        "sets": {
            "A": {
                "iou": iou,
                "nearest": {"iou": near},
                "oracle": {"iou": orac},
                "excess_turning": {"mean": 1.0, "share_ok": 1.0, "max": 1.1},
                "estimation_seconds": 0.1,
                "synthesis_seconds": 0.2,
            }
        },
    }


def test_summary_per_category_and_failures():
    rows = [
        _row("a", "sans", 0.8, 0.7, 0.9),
        _row("b", "sans", 0.6, 0.7, 0.7),
        _row("c", "serif", 0.5, 0.4, 0.6),
        {"font": "d", "category": "serif", "sets": {"A": {"error": "no K"}}},
    ]
    sm = summarise(rows, ("A",))
    assert sm["A"]["fonts"] == 3 and sm["A"]["failed"] == ["d"]
    assert sm["A"]["fontsession"] == pytest.approx((0.8 + 0.6 + 0.5) / 3, abs=1e-4)
    assert sm["A"]["by_category"]["sans"]["fontsession"] == pytest.approx(0.7)
    assert sm["A"]["by_category"]["sans"]["beats_nearest"] == 1
    assert sm["A"]["by_category"]["serif"]["fonts"] == 1
    assert sm["common"]["fonts"] == 3
    assert sm["consistency"]["mean"] == pytest.approx(0.8)


def test_the_right_variant_is_counted_per_letter_and_summed():
    """A generated letter has the corpus font's variant or not; example letters, letters the
    font lacks and letters of one variant are not counted."""
    from types import SimpleNamespace

    from fontsession.bench.corpus import _variant_agreement

    gen = SimpleNamespace(
        glyphs={
            "g": SimpleNamespace(variant="single"),
            "a": SimpleNamespace(variant="double"),
            "l": SimpleNamespace(variant="tail"),
            "A": SimpleNamespace(variant="default"),
        }
    )
    truth = {"g": "double", "a": "double", "l": "stem", "Q": "attached"}
    got = _variant_agreement(truth, gen, ["g", "a", "l", "Q", "H"])  # Q not generated, H one variant
    assert got == {"right": 1, "of": 3, "wrong": {"g": ["single", "double"], "l": ["tail", "stem"]}}
    rows = [_row("a", "sans", 0.8, 0.7, 0.9), _row("b", "serif", 0.6, 0.7, 0.7)]
    rows[0]["sets"]["A"]["variants"] = got
    rows[1]["sets"]["A"]["variants"] = {"right": 2, "of": 3, "wrong": {"l": ["tail", "stem"]}}
    v = summarise(rows, ("A",))["variants"]["A"]
    assert v["right"] == 3 and v["of"] == 6
    assert v["wrong_by_letter"] == {"g": {"double->single": 1}, "l": {"stem->tail": 2}}


# -- excess turning --------------------------------------------------------------------------


def _circle(n=200, r=0.3):
    t = np.linspace(0, 2 * math.pi, n, endpoint=False)
    return np.stack([r * np.cos(t), r * np.sin(t)], axis=1)


def test_a_convex_contour_turns_once_and_repeats_do_not_count():
    sq = np.array([[0, 0], [1, 0], [1, 0], [1, 1], [0, 1]], float)
    assert total_turning(sq) == pytest.approx(2 * math.pi)
    assert total_turning(_circle()) == pytest.approx(2 * math.pi)


def test_a_knot_and_a_notch_add_turning():
    c = _circle()
    notched = c.copy()
    notched[50] *= 0.8  # a dent
    assert total_turning(notched) > total_turning(c) + 1.0
    # a figure-eight-like knot: a small loop spliced into the circle
    loop = c[100] + _circle(40, 0.02)[::-1] + np.array([0.02, 0.0])
    knotted = np.concatenate([c[:100], loop, c[100:]])
    assert total_turning(knotted) > total_turning(c) + 2 * math.pi - 0.5
    assert glyph_turning([c, c]) == pytest.approx(4 * math.pi)
