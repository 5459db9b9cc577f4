"""A user's corrections: pinned vertices stay put, painted outline changes owners."""

import numpy as np
import pytest
from helpers import FONTS

from fontsession.engine.conversion.convert import best
from fontsession.engine.conversion.corrections import (
    Corrections,
    convert_corrected,
    element_label,
    element_names,
    point_owners,
)
from fontsession.engine.conversion.templates import convert_outline, models
from fontsession.engine.glyphs.outline import open_font
from fontsession.engine.glyphs.points import outline_points
from fontsession.errors import GlyphError


@pytest.fixture(scope="module")
def lora_A():
    return open_font(FONTS / "lora-latin-400-normal.woff2").outline("A")


def _best(convs):
    m = best([c.model for c in convs])
    return m, next(c for c in convs if c.model is m)


def test_no_corrections_is_the_plain_conversion(lora_A):
    plain, _ = _best(convert_outline(lora_A, "A", models()["A"]))
    same, _ = _best(convert_corrected(lora_A, "A", models()["A"], Corrections()))
    assert np.array_equal(plain.skin, same.skin) and np.array_equal(plain.skeleton, same.skeleton)


def test_a_pinned_vertex_stays_where_the_user_put_it(lora_A):
    model = models()["A"][0]
    apex = [v.name for v in model.vertices].index("apex")
    plain, _ = _best(convert_outline(lora_A, "A", models()["A"]))
    m, _ = _best(convert_corrected(lora_A, "A", models()["A"], Corrections().pin("apex", 0.30, 0.90)))
    assert m.compatible
    assert m.skeleton[apex].tolist() == [0.30, 0.90]
    others = [i for i in range(len(model.vertices)) if i != apex]
    # the rest of the fit is still the glyph's own
    assert np.abs(m.skeleton[others] - plain.skeleton[others]).max() < 0.05


def test_point_owners_name_an_element_for_every_point(lora_A):
    m, conv = _best(convert_outline(lora_A, "A", models()["A"]))
    owners = point_owners(conv, lora_A)
    counts = [len(p) for p, _ in outline_points(lora_A)]
    assert [len(o) for o in owners] == counts
    names = set(element_names(conv.skeleton_model))
    assert all(o in names for c in owners for o in c)
    # the outer contour of an A touches both feet and the apex
    assert {"foot_l", "foot_r", "apex"} <= set(owners[0])


def test_painting_a_wrong_owner_breaks_the_order_and_painting_back_repairs_it(lora_A):
    m, conv = _best(convert_outline(lora_A, "A", models()["A"]))
    owners = point_owners(conv, lora_A)[0]
    n = len(owners)
    # the foot's stretch, walking forward from where it starts (it may wrap)
    lo = next(i for i in range(n) if owners[i] == "foot_l" and owners[i - 1] != "foot_l")
    hi = lo
    while owners[(hi + 1) % n] == "foot_l":
        hi = (hi + 1) % n
    assert hi != lo
    wrong = Corrections().assign(0, lo, hi, "apex")
    broken, _ = _best(convert_corrected(lora_A, "A", models()["A"], wrong))
    assert not broken.compatible and "not in the order" in broken.reason
    repaired, _ = _best(convert_corrected(lora_A, "A", models()["A"], wrong.assign(0, lo, hi, "foot_l")))
    assert repaired.compatible


def test_element_names_accept_either_edge_direction():
    model = models()["A"][0]
    assert element_label(model, "foot_l-bar_l") == element_label(model, "bar_l–foot_l")
    assert element_label(model, "apex") == [v.name for v in model.vertices].index("apex")
    with pytest.raises(GlyphError, match="no skeleton element"):
        element_label(model, "nose")


def test_corrections_no_variant_can_honour_are_refused(lora_A):
    with pytest.raises(GlyphError):
        convert_corrected(lora_A, "A", models()["A"], Corrections().pin("nose", 0, 0))
    with pytest.raises(GlyphError, match="no point"):
        convert_corrected(lora_A, "A", models()["A"], Corrections().assign(0, 0, 999, "apex"))


def test_corrections_round_trip_through_json():
    c = Corrections().pin("apex", 0.5, 0.9).assign(1, 2, 5, "bar_l-bar_r")
    assert Corrections.from_json(c.to_json()) == c
    assert not Corrections.from_json(None)
