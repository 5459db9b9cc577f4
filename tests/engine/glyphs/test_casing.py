"""Lowercase drawn as capitals (fontsession.engine.glyphs.casing)."""

from __future__ import annotations

import pytest
from helpers import capitals_font, template_font

from fontsession.engine.glyphs.casing import THRESHOLD, lowercase_is_capitals, similarity
from fontsession.engine.glyphs.outline import open_font


def test_an_outline_is_its_own_capital_and_a_lowercase_a_is_not_an_a():
    font = template_font("roboto-latin-400-normal")
    assert similarity(font.outline("A"), font.outline("A")) == pytest.approx(1.0)
    assert similarity(font.outline("a"), font.outline("A")) < 0.5


@pytest.mark.parametrize(
    "tid",
    [
        "roboto-latin-400-normal",
        "lora-latin-400-normal",
        "oswald-latin-400-normal",
        "montserrat-latin-800-normal",
        "roboto-mono-latin-400-normal",
    ],
)
def test_ordinary_templates_have_a_lowercase_of_their_own(tid):
    font = template_font(tid)
    assert not lowercase_is_capitals(font)
    assert not lowercase_is_capitals(font)  # asked again: the answer kept for the font


@pytest.mark.parametrize("scale", [1.0, 0.78])
def test_a_face_whose_lowercase_is_its_capitals_is_all_caps(tmp_path, scale):
    font = open_font(capitals_font(tmp_path / "caps.ttf", scale=scale))
    assert lowercase_is_capitals(font)
    a, cap_a = font.outline("a"), font.outline("A")
    assert a.bounds()[3] == pytest.approx(scale * cap_a.bounds()[3], rel=1e-3)
    assert similarity(a, cap_a) >= THRESHOLD
