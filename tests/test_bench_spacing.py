"""`fontsession bench spacing`: advances and side bearings against the true font."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from helpers import warm_cache

from fontsession.bench.spacing import _errors, _metrics_of_polys, _summary
from fontsession.engine.glyphs.catalog import templates_dir

FONTS = templates_dir() / "fonts"


def test_metrics_of_a_box():
    box = np.array([[0.1, 0], [0.5, 0], [0.5, 1], [0.1, 1]])
    assert _metrics_of_polys([box], 0.7) == pytest.approx((0.7, 0.1, 0.2))
    assert _metrics_of_polys([], 0.7) is None
    assert _errors((0.7, 0.1, 0.2), (0.6, 0.05, 0.25)) == pytest.approx((0.1, 0.05, 0.05))
    assert _errors(None, (0.6, 0.05, 0.25)) is None


def test_summary_counts_fonts_where_the_blend_wins():
    fonts = [
        {"chars": {"B": {"generated": [0.1, 0, 0], "nearest": [0.2, 0, 0]}}},
        {
            "chars": {
                "B": {"generated": [0.3, 0, 0], "nearest": [0.1, 0, 0]},
                ",": {"generated": [9, 9, 9], "nearest": [0, 0, 0]},
            }
        },
    ]
    s = _summary(fonts, {"B"})
    assert s["glyphs"] == 2 and s["fonts"] == 2 and s["fonts_better"] == 1
    assert s["advance"] == {"generated": 0.2, "nearest": 0.15}


@pytest.mark.slow
def test_bench_spacing_end_to_end(tmp_path):
    templates = tmp_path / "templates"
    corpus = tmp_path / "corpus"
    templates.mkdir()
    corpus.mkdir()
    for name in ("lora", "roboto"):
        shutil.copy(FONTS / f"{name}-latin-400-normal.woff2", templates)
    shutil.copy(FONTS / "pt-serif-latin-400-normal.woff2", corpus)  # a font the database lacks
    env = dict(os.environ, FONTSESSION_CACHE=str(warm_cache(tmp_path / "cache.sqlite")))
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "fontsession.cli",
            "bench",
            "spacing",
            "--templates",
            templates,
            "--corpus",
            corpus,
            "--json",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    assert res.returncode == 0, res.stderr
    rep = json.loads(res.stdout)
    (font,) = rep["fonts"]
    assert font["nearest"] in ("lora-latin-400-normal", "roboto-latin-400-normal")
    assert "A" not in font["chars"] and len(font["chars"]) > 50  # every other letter and digit
    s = rep["letters_digits"]
    assert s["fonts"] == 1 and 0 < s["advance"]["generated"] < 0.3 and 0 < s["advance"]["nearest"] < 0.3
    assert rep["punctuation"]["glyphs"] > 10
