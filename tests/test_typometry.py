"""The raster measures of bench fidelity (fontsession.bench.typometry) on shapes whose answers
are known: a stem's thickness and slant, a ring's contrast, a serif's spread, x-height."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import rect

from fontsession.bench.typometry import errors, font_params


def _ring(cx, cy, rx_out, ry_out, rx_in, ry_in, n=400):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    outer = np.stack([cx + rx_out * np.cos(t), cy + ry_out * np.sin(t)], 1)
    inner = np.stack([cx + rx_in * np.cos(t), cy + ry_in * np.sin(t)], 1)[::-1]
    return [outer, inner]


def _serif_I(stem=0.12, serif=0.36, slab=0.06):
    """An I of one polygon: a stem on a slab foot under a slab head, centred at x = 0.3."""
    a, b = 0.3 - stem / 2, 0.3 + stem / 2
    l, r = 0.3 - serif / 2, 0.3 + serif / 2
    return [
        np.array(
            [
                [l, 0],
                [r, 0],
                [r, slab],
                [b, slab],
                [b, 1 - slab],
                [r, 1 - slab],
                [r, 1],
                [l, 1],
                [l, 1 - slab],
                [a, 1 - slab],
                [a, slab],
                [l, slab],
            ],
            dtype=float,
        )
    ]


@pytest.mark.parametrize("offset", [0.0, 0.0031, 0.0047])
def test_a_stem_reads_its_thickness_and_stands_upright_off_the_pixel_grid(offset):
    H = [
        rect(0.1 + offset, 0.0, 0.22 + offset, 1.0),
        rect(0.6 + offset, 0.0, 0.72 + offset, 1.0),
        rect(0.22 + offset, 0.45, 0.6 + offset, 0.53),
    ]
    p = font_params({"H": H})
    assert p["stem"]["H"] == pytest.approx(0.12, abs=0.003)
    assert p["thin"]["H.bar"] == pytest.approx(0.08, abs=0.003)
    assert abs(p["slant"]["H"]) < 0.05
    assert p["width"]["H"] == pytest.approx(0.62, abs=0.01)


def test_a_sheared_stem_reads_its_angle():
    s = math.tan(math.radians(12))
    stem = [np.array([[0.1, 0], [0.22, 0], [0.22 + s, 1], [0.1 + s, 1]])]
    assert font_params({"H": stem})["slant"]["H"] == pytest.approx(12.0, abs=0.1)


def test_a_rings_contrast_is_its_thin_over_its_thick():
    # sides 0.12 thick, top and bottom 0.04: contrast 1/3
    o = _ring(0.35, 0.35, 0.32, 0.36, 0.20, 0.32)
    p = font_params({"o": o})
    assert p["contrast"]["o"] == pytest.approx(0.04 / 0.12, rel=0.05)
    assert p["thin"]["o.top"] == pytest.approx(0.04, abs=0.003)


def test_a_serif_spreads_the_stem_end_and_a_plain_stem_does_not():
    plain = font_params({"I": [rect(0.24, 0.0, 0.36, 1.0)]})["stem_ends"]
    serif = font_params({"I": _serif_I()})["stem_ends"]
    assert plain["I.foot"] == pytest.approx(1.0, abs=0.05) and plain["I.head"] == pytest.approx(1.0, abs=0.05)
    assert serif["I.foot"] == pytest.approx(0.36 / 0.12, rel=0.05)
    assert serif["I.head"] == pytest.approx(0.36 / 0.12, rel=0.05)


def test_heights_are_ink_tops_and_bottoms():
    p = font_params({"x": [rect(0.0, 0.0, 0.5, 0.71)], "p": [rect(0.0, -0.27, 0.1, 0.7)]})
    assert p["xheight"]["x"] == pytest.approx(0.71, abs=0.005)
    assert p["descender"]["p"] == pytest.approx(0.27, abs=0.005)


def test_errors_are_log_ratios_and_slant_in_degrees():
    a = {"stem": {"H": 0.1}, "slant": {"H": 2.0}}
    b = {"stem": {"H": 0.2}, "slant": {"H": -1.0}}
    e = errors(a, b)
    assert e["stem"] == pytest.approx(math.log(2.0))
    assert e["slant"] == pytest.approx(3.0)
    assert e["contrast"] is None  # no item in common: no error
