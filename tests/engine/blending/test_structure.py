"""Serifs or none (fontsession.engine.blending.structure).

* fonts the templates have never seen are placed on the right side of the
  split from their own A, K and M: text serifs on the serifs', sans on the sans';
* the mask keeps to that class only when the outlines decide and the
  class's blend fits at least as well as the other's;
* without tags there are no classes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from helpers import cheapest_compatible, template_set

from fontsession.engine.blending.structure import (
    DECISIVE,
    serif_score,
    serif_templates,
    structural_mask,
)
from fontsession.engine.conversion.templates import convert_char, models
from fontsession.engine.glyphs.outline import open_font

CORPUS = Path(__file__).resolve().parents[2] / "corpus" / "fonts"
SERIFS = (
    "lora-latin-400-normal",
    "pt-serif-latin-400-normal",
    "eb-garamond-latin-400-normal",
    "merriweather-latin-400-normal",
)
SANS = (
    "roboto-latin-400-normal",
    "open-sans-latin-400-normal",
    "lato-latin-400-normal",
    "source-sans-3-latin-400-normal",
)
IDS = SERIFS + SANS
CHARS = "AKM"


@pytest.fixture(scope="module")
def ts():
    return template_set(IDS, CHARS, tags={t: ("serif",) if t in SERIFS else ("sans",) for t in IDS})


def examples(font: str, chars: str = CHARS):
    src = open_font(CORPUS / f"{font}-latin-400-normal.woff2")
    out = []
    for ch in chars:
        g = cheapest_compatible([c.model for c in convert_char(src, ch, models()[ch])])
        assert g is not None, (font, ch)
        out.append((next(m for m in models()[ch] if m.variant == g.variant), g))
    return out


def test_serif_templates_come_from_the_tags(ts):
    assert serif_templates(ts).tolist() == [t in SERIFS for t in IDS]


@pytest.mark.parametrize("font", ["noto-serif", "spectral", "libre-caslon-text"])
def test_unseen_text_serifs_score_on_the_serif_side(ts, font):
    score = serif_score(ts, examples(font))
    assert score >= DECISIVE, score
    assert structural_mask(ts, examples(font)).tolist() == serif_templates(ts).tolist()


@pytest.mark.parametrize("font", ["inter", "fira-sans", "dm-sans"])
def test_unseen_sans_score_on_the_sans_side(ts, font):
    score = serif_score(ts, examples(font))
    assert score <= -DECISIVE, score
    assert structural_mask(ts, examples(font)).tolist() == (~serif_templates(ts)).tolist()


def test_the_fit_can_veto_the_class(ts):
    ex = examples("noto-serif")
    serif = serif_templates(ts)
    asked = []

    def prefers_sans(mask):
        asked.append(mask.copy())
        return 1.0 if mask[serif].any() else 0.5

    assert structural_mask(ts, ex, fit=prefers_sans) is None  # disagreement: every template
    assert len(asked) == 2
    agrees = structural_mask(ts, ex, fit=lambda m: 0.5 if m[serif].any() else 1.0)
    assert agrees.tolist() == serif.tolist()
    # within an allowed set the other side is too small to compare: the outlines decide
    allowed = serif | (np.arange(ts.n) == IDS.index("roboto-latin-400-normal"))
    assert structural_mask(ts, ex, allowed, fit=prefers_sans).tolist() == serif.tolist()


def test_no_tags_no_classes():
    untagged = template_set(IDS[:2] + IDS[4:6], "A")
    assert serif_templates(untagged) is None
    ex = examples("noto-serif", "A")
    assert serif_score(untagged, ex) is None
    assert structural_mask(untagged, ex) is None


def test_generate_blends_one_class_and_solves_each_class_once(ts, monkeypatch):
    from fontsession import pipeline

    full, alone = [], []  # estimates with the angular refinement, and by least squares alone
    real = pipeline.estimate_adjusted

    def counted(problem, *args, **kwargs):
        (alone if kwargs.get("angular") is False else full).append(tuple(problem.allowed_index().tolist()))
        return real(problem, *args, **kwargs)

    monkeypatch.setattr(pipeline, "estimate_adjusted", counted)
    templates = pipeline.Templates(fonts=[], set=ts, seconds=0.0, computed=0)
    spec = pipeline.parse_spec(f"{CORPUS / 'noto-serif-latin-400-normal.woff2'}:AKM")
    gen = pipeline.generate(spec, templates, chars="")
    serif = serif_templates(ts)
    serif_cols = tuple(np.flatnonzero(serif).tolist())
    assert gen.estimate.skin_weights[~serif].sum() == 0 and gen.estimate.skin_weights[serif].sum() > 0.99
    # first the classes are compared by their least squares: the sans class and the serif class once each
    assert sorted(alone[:2]) == sorted([serif_cols, tuple(np.flatnonzero(~serif).tolist())])
    # one full estimate, within the class kept (over the templates of it near the examples)
    assert len(full) == 1 and full[0] and set(full[0]) <= set(serif_cols)
    # and each example alone, for the consensus, in the class kept only (over the templates of
    # it near that letter: pipeline.NEIGHBOURS)
    rest = alone[2:]
    assert len(rest) == 3 and all(a and set(a) <= set(serif_cols) for a in rest)
    monkeypatch.setattr(pipeline, "NEIGHBOURS", 0.0)
    alone.clear()
    pipeline.generate(pipeline.parse_spec(f"{CORPUS / 'noto-serif-latin-400-normal.woff2'}:AKM"), templates, chars="")
    assert alone[2:] == [serif_cols] * 3  # after the two classes' least squares


@pytest.fixture(scope="module")
def ts_e():
    return template_set(IDS, CHARS + "e", tags={t: ("serif",) if t in SERIFS else ("sans",) for t in IDS})


@pytest.mark.parametrize("font, side", [("noto-serif", 1), ("spectral", 1), ("inter", -1), ("fira-sans", -1)])
def test_a_letter_serifs_do_not_change_has_next_to_no_say(ts_e, font, side):
    """An ``e`` has no stem end to put a serif on: its templates turn nearly alike with serifs or
    without, its score is noise magnified by that small gap, clipped to ±1, and with an equal vote
    it would move the mean of four letters by up to ½.  Weighed by its gap it moves the mean by
    almost nothing, and the class stays decided."""
    with_e = examples(font, CHARS + "e")
    e_alone = serif_score(ts_e, with_e[-1:])
    assert e_alone is not None and abs(e_alone) <= 1.0
    score, without = serif_score(ts_e, with_e), serif_score(ts_e, with_e[:-1])
    assert abs(score - without) < 0.04, (score, without, e_alone)  # an equal vote: up to 0.5
    assert side * score >= DECISIVE
