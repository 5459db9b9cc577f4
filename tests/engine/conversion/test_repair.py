"""The conversion rescue (fontsession.engine.conversion.repair and convert._rescue).

Glyphs that fit no variant as drawn: pieces that nearly touch are bridged
(a K whose arm stands detached beside its stem), a mark inside a counter is
set aside as decoration (a dotted zero), a counter left open by a narrow
slot is closed (a hand-drawn D), a small loop the model lacks is filled (a
script s), and lenient fitting lets a stroke end sit on its junction (an n
whose stem runs straight into the arch) and keeps a short stroke when the
fit is near the priors (a serif 5).
Every test checks geometry: which triangles and skin points end where, the
areas, the degrees of the fitted skeleton.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import boundary_distance, even_odd_inside, rect, shoelace, template_font

from fontsession.engine.conversion.chordal_axis import ChordalAxis
from fontsession.engine.conversion.convert import REPAIR_COST, convert_polygons, prepare
from fontsession.engine.conversion.correspondence import label_triangles
from fontsession.engine.conversion.fitting import SHORT_STROKE_COST, FitError, Frame, fit
from fontsession.engine.conversion.repair import (
    BRIDGE_GAP,
    COUNTER_GAP,
    MAX_LOOP,
    count_pieces,
    pieces,
    repair,
    stroke_width,
)
from fontsession.engine.conversion.templates import convert_char, models
from fontsession.engine.glyphs.outline import polygons


def ccw(p) -> np.ndarray:
    p = np.asarray(p, dtype=np.float64)
    return p if shoelace(p) > 0 else p[::-1].copy()


def detached_k(gap: float) -> list[np.ndarray]:
    """A stem and, ``gap`` to its right, an arm-and-leg chevron whose flat tip faces it."""
    x = 0.25 + gap
    chevron = ccw(
        [[x, 0.40], [x + 0.48, 0.0], [x + 0.66, 0.0], [x + 0.16, 0.47], [x + 0.66, 1.0], [x + 0.48, 1.0], [x, 0.54]]
    )
    return [rect(0.1, 0.0, 0.25, 1.0), chevron]


def one(convs, variant=None):
    return next(c for c in convs if variant is None or c.model.variant == variant)


# -- bridging ---------------------------------------------------------------------------


def test_pieces_groups_holes_with_their_outer_contour():
    polys = [rect(0, 0, 1, 1), rect(0.2, 0.2, 0.8, 0.8)[::-1].copy(), rect(0.4, 0.4, 0.6, 0.6)]
    groups = pieces(polys)
    assert sorted(map(sorted, groups)) == [[0, 1], [2]]
    assert count_pieces(polys) == 2


def test_nearly_touching_pieces_are_bridged_into_one():
    polys = detached_k(0.01)
    before = [p.copy() for p in polys]
    rep = repair(polys, 1)
    assert not isinstance(rep, str)
    assert count_pieces(rep.polys) == 1 and len(rep.polys) == 1
    assert len(rep.bridges) == 1
    # the input is not touched
    assert all(np.array_equal(a, b) for a, b in zip(before, polys))
    # the bridged ink is the drawn ink plus a small weld that spans the gap
    drawn = sum(shoelace(p) for p in polys)
    joined = sum(shoelace(p) for p in rep.polys)
    assert 0 < joined - drawn < 0.03 * drawn
    assert even_odd_inside(rep.polys, [[0.255, 0.47]])[0]  # in the gap
    assert not even_odd_inside(rep.polys, [[0.255, 0.2]])[0]  # the gap away from the weld
    # far from the bridge the outline is the drawn one
    hull = rep.bridges[0]
    far = np.concatenate(rep.polys)
    far = far[np.linalg.norm(far - hull.mean(axis=0), axis=1) > 0.2]
    assert len(far) > 5 and boundary_distance(polys, far).max() < 1e-5


def test_pieces_a_stroke_width_apart_are_not_bridged():
    polys = detached_k(0.12)
    assert BRIDGE_GAP * stroke_width(polys) < 0.12
    reason = repair(polys, 1)
    assert isinstance(reason, str) and "stroke widths apart" in reason
    conv = one(convert_polygons(polys, "K", models()["K"]))
    assert not conv.model.compatible and "stroke widths apart" in conv.model.reason


def test_bridged_k_converts_with_the_models_degrees_and_its_skin_on_the_drawn_outline():
    polys = detached_k(0.01)
    conv = one(convert_polygons(polys, "K", models()["K"]))
    gm = conv.model
    assert gm.compatible, gm.reason
    assert any("bridged" in r for r in conv.repairs)
    # one piece, one junction of degree 4 (arm and leg meet the stem), four ends
    (g,) = conv.fit.axis_graphs
    assert sorted(n.degree for n in g.nodes) == [1, 1, 1, 1, 4]
    m = conv.skeleton_model
    pos = {v.name: gm.skeleton[i] for i, v in enumerate(m.vertices)}
    assert pos["top"][1] > 0.8 and pos["foot"][1] < 0.2 and pos["top"][0] < 0.25
    assert pos["arm"][0] > 0.6 and pos["arm"][1] > 0.8
    assert pos["leg"][0] > 0.6 and pos["leg"][1] < 0.2
    assert 0.15 < pos["meet"][0] < 0.45 and 0.35 < pos["meet"][1] < 0.6
    # every skin point lies on the drawn outline, or on the bridge
    hull = conv.bridges[0]
    off = boundary_distance(polys, gm.skin) > 1e-5
    assert off.mean() < 0.05
    assert (boundary_distance([hull], gm.skin[off]) < 1e-5).all()


def test_arvo_k_converts_bridged_and_its_outline_is_unchanged():
    font = template_font("arvo-latin-400-normal")
    drawn = polygons(font.outline("K"))
    area = font.outline("K").area()
    assert count_pieces(drawn) == 2
    conv = one(convert_char(font, "K", models()["K"]))
    gm = conv.model
    assert gm.compatible, gm.reason
    assert conv.bridges and any("bridged" in r for r in conv.repairs)
    assert sorted(n.degree for n in conv.fit.axis_graphs[0].nodes) == [1, 1, 1, 1, 4]
    assert font.outline("K").area() == area
    off = boundary_distance(drawn, gm.skin) > 1e-4
    assert off.mean() < 0.05
    assert (boundary_distance(conv.bridges, gm.skin[off]) < 1e-4).all()
    # the triangulation is the bridged ink: the drawn area plus under 2 %
    assert area < conv.tri.area() < 1.02 * area


# -- marks inside counters ----------------------------------------------------------------


def dotted_zero():
    return [rect(0.0, 0.0, 0.6, 1.0), rect(0.12, 0.12, 0.48, 0.88)[::-1].copy(), rect(0.25, 0.43, 0.35, 0.57)]


def test_a_dotted_zero_converts_as_a_plain_zero_with_its_dot_set_aside():
    polys = dotted_zero()
    convs = convert_polygons(polys, "0", models()["0"])
    plain = one(convs, "plain")
    assert plain.model.compatible, plain.model.reason
    assert any("decoration" in r for r in plain.repairs)
    assert len(plain.set_aside) == 1 and np.allclose(abs(shoelace(plain.set_aside[0])), 0.1 * 0.14)
    # the skin is the ring's: every point on the ring's two contours, none on the dot
    assert boundary_distance(polys[:2], plain.model.skin).max() < 1e-9
    assert boundary_distance(polys[2:], plain.model.skin).min() > 0.05
    # the fitted ink is the ring's
    assert plain.tri.area() == pytest.approx(0.6 - 0.36 * 0.76, rel=1e-9)
    # a slashed zero's model (two counters) does not fit
    assert not one(convs, "slashed").model.compatible


def test_a_plain_zero_still_converts_as_drawn():
    polys = dotted_zero()[:2]
    plain = one(convert_polygons(polys, "0", models()["0"]), "plain")
    assert plain.model.compatible and not plain.repairs


# -- stubs: stroke ends without a stroke of their own ---------------------------------------


def square_n(spur: float = 0.0):
    """A square-cornered n: stems 0.15 wide, the arch 0.15 thick, the left stem ``spur`` higher."""
    top = 0.7
    return [
        ccw(
            [
                [0, 0],
                [0.15, 0],
                [0.15, 0.55],
                [0.7, 0.55],
                [0.7, 0],
                [0.85, 0],
                [0.85, top],
                [0.15, top],
                [0.15, top + spur],
                [0, top + spur],
            ]
        )
    ]


def test_fork_first_pruning_keeps_the_lone_stub_of_a_square_corner():
    tri = prepare(square_n())
    forks = ChordalAxis(tri)
    assert forks.fork_branches(forks.branches(0))  # square feet: two corners each
    assert forks.prune_to(0, 3, forks_first=True)

    def tips(ax):
        return sorted(tuple(np.round(ax.centroids[t], 1)) for t in ax.terminals(0))

    # the two feet (one corner each) and the top-left corner of the stem
    got = tips(forks)
    assert sum(1 for x, y in got if y < 0.2) == 2 and sum(1 for x, y in got if y > 0.5 and x < 0.2) == 1
    # no fork is left: one end per foot
    assert not forks.fork_branches(forks.branches(0))


def test_an_n_without_a_spur_converts_with_its_stem_end_at_the_top_left():
    conv = one(convert_polygons(square_n(), "n", models()["n"]))
    gm = conv.model
    assert gm.compatible, gm.reason
    m = conv.skeleton_model
    pos = {v.name: gm.skeleton[i] for i, v in enumerate(m.vertices)}
    assert pos["stem_t"][0] < 0.15 and pos["stem_t"][1] > 0.6
    assert pos["arch_j"][0] < 0.2 and pos["arch_j"][1] > 0.5
    assert pos["foot_l"][0] < 0.15 and pos["foot_l"][1] < 0.15
    assert pos["foot_r"][0] > 0.7 and pos["foot_r"][1] < 0.15
    assert boundary_distance(square_n(), gm.skin).max() < 1e-9


def test_a_spurred_n_converts_as_drawn_and_the_spur_belongs_to_the_stem_end():
    polys = square_n(spur=0.12)
    conv = one(convert_polygons(polys, "n", models()["n"]))
    assert conv.model.compatible and not conv.repairs
    m = conv.skeleton_model
    labels = label_triangles(conv.tri, conv.axis.full_adj, conv.fit)
    cent = conv.tri.centroids()
    spur = cent[:, 1] > 0.76
    assert spur.any()
    assert set(labels[spur]) == {m.index("stem_t")}


def test_square_foot_corners_are_no_foot_bar():
    # a monospaced r has a foot bar; the two corners of a square foot are not one
    r = [ccw([[0, 0], [0.15, 0], [0.15, 0.55], [0.7, 0.55], [0.7, 0.7], [0, 0.7]])]
    convs = convert_polygons(r, "r", models()["r"])
    assert one(convs, "plain").model.compatible
    assert not one(convs, "bar").model.compatible
    bar = next(m for m in models()["r"] if m.variant == "bar")
    tri = prepare(r)
    for guided in (False, True):
        with pytest.raises(FitError, match="stroke ends|corners of one square stroke end"):
            fit(bar, ChordalAxis(tri), Frame(tri.points), guided=guided, lenient=True)


def test_a_t_without_a_left_bar_converts_with_a_stub_where_the_bar_would_be():
    t = [
        ccw(
            [
                [0.1, 0.0],
                [0.8, 0.0],
                [0.8, 0.14],
                [0.25, 0.14],
                [0.25, 0.6],
                [0.7, 0.6],
                [0.7, 0.72],
                [0.25, 0.72],
                [0.25, 1.0],
                [0.1, 1.0],
            ]
        )
    ]
    conv = one(convert_polygons(t, "t", models()["t"]))
    gm = conv.model
    assert gm.compatible, gm.reason
    assert any("stub stands in for the stroke toward bar_l" in r for r in conv.repairs)
    # the stub sticks out of the stem's left side (x = 0.1)
    (hull,) = conv.bridges
    assert hull[:, 0].min() < 0.1 - 0.5 * stroke_width(t) and hull[:, 0].max() < 0.25
    pos = {v.name: gm.skeleton[i] for i, v in enumerate(conv.skeleton_model.vertices)}
    assert pos["bar_l"][0] < 0.1 < pos["cross"][0] < 0.25 < 0.6 < pos["bar_r"][0]
    # every skin point is on the drawn outline or on the stub
    off = boundary_distance(t, gm.skin) > 1e-5
    assert (boundary_distance([hull], gm.skin[off]) < 1e-5).all()


def test_a_t_lacking_two_stroke_ends_says_which():
    stem = [rect(0.1, 0.0, 0.25, 1.0)]
    gm = one(convert_polygons(stem, "t", models()["t"])).model
    assert not gm.compatible
    assert "no stroke toward" in gm.reason and "," in gm.reason.split("no stroke toward")[1]


# -- counters left open, loops the model does not have ----------------------------------------


def slotted_ring(gap: float) -> list[np.ndarray]:
    """A square ring (stroke 0.12) whose left side is cut by a horizontal slot ``gap`` high."""
    y0, y1 = 0.5 - gap / 2, 0.5 + gap / 2
    outline = [
        [0.0, 0.0],
        [0.7, 0.0],
        [0.7, 1.0],
        [0.0, 1.0],
        [0.0, y1],
        [0.12, y1],
        [0.12, 0.88],
        [0.58, 0.88],
        [0.58, 0.12],
        [0.12, 0.12],
        [0.12, y0],
        [0.0, y0],
    ]
    return [ccw(outline)]


def test_a_counter_open_by_a_narrow_slot_is_closed_for_fitting():
    polys = slotted_ring(0.04)
    width = stroke_width(polys)
    assert COUNTER_GAP * width > 0.04
    rep = repair(polys, 1, 1)
    assert not isinstance(rep, str)
    assert any("counter open by" in n for n in rep.notes)
    holes = [p for p in rep.polys if shoelace(p) < 0]
    assert len(holes) == 1
    # the counter is the ring's (0.46 x 0.76), the weld only fills the slot
    assert abs(abs(shoelace(holes[0])) - 0.46 * 0.76) < 0.02
    drawn = sum(shoelace(p) for p in polys)
    joined = sum(shoelace(p) for p in rep.polys)
    assert 0 < joined - drawn < 0.12 * 0.04 * 1.5
    assert even_odd_inside(rep.polys, [[0.06, 0.5]])[0]  # in the slot
    assert not even_odd_inside(rep.polys, [[0.35, 0.5]])[0]  # the counter stays empty


def test_the_o_of_a_slotted_ring_converts_and_a_wide_slot_stays_open():
    conv = one(convert_polygons(slotted_ring(0.04), "O", models()["O"]))
    assert conv.model.compatible, conv.model.reason
    assert any("counter open by" in r for r in conv.repairs)
    # every skin point on the drawn outline or on the weld
    off = boundary_distance(slotted_ring(0.04), conv.model.skin) > 1e-5
    assert off.mean() < 0.05
    wide = slotted_ring(0.3)
    assert COUNTER_GAP * stroke_width(wide) < 0.3
    gm = one(convert_polygons(wide, "O", models()["O"])).model
    assert not gm.compatible and "0 counters" in gm.reason


def bar_with_hole(side: float) -> list[np.ndarray]:
    """An l-like bar 0.5 wide with a square hole of ``side`` in it."""
    c = 0.25
    hole = rect(c - side / 2, 0.5 - side / 2, c + side / 2, 0.5 + side / 2)[::-1].copy()
    return [rect(0.0, 0.0, 0.5, 1.0), hole]


def test_a_small_loop_the_model_lacks_is_filled_and_a_large_counter_is_not():
    small = bar_with_hole(0.05)
    width = stroke_width(small)
    assert MAX_LOOP * width**2 >= 0.05**2
    rep = repair(small, 1, 0)
    assert not isinstance(rep, str) and any("loop" in n for n in rep.notes)
    assert len(rep.polys) == 1 and shoelace(rep.polys[0]) == pytest.approx(0.5)
    conv = one(convert_polygons(small, "l", models()["l"]))
    assert conv.model.compatible, conv.model.reason
    big = bar_with_hole(0.35)
    assert MAX_LOOP * stroke_width(big) ** 2 < 0.35**2
    rep = repair(big, 1, 0)
    assert not isinstance(rep, str) and len(rep.polys) == 2 and not rep.notes


def test_a_serif_fives_short_upright_is_a_short_stroke_near_the_priors():
    # Kalam's 5: the upright between the top bar and the bowl is shorter
    # than its two corners' regions; the lenient fit keeps it, as its cost
    # is that of an ordinary conversion.
    font = template_font("kalam-latin-400-normal")
    conv = one(convert_char(font, "5", models()["5"]))
    gm = conv.model
    assert gm.compatible, gm.reason
    assert any(run.short for run in conv.fit.runs.values())
    assert gm.cost <= SHORT_STROKE_COST + REPAIR_COST
    m = conv.skeleton_model
    pos = {v.name: gm.skeleton[i] for i, v in enumerate(m.vertices)}
    assert pos["top_end"][0] > pos["top_l"][0]  # the bar runs right from the upright
    assert pos["top_l"][1] > 0.7 and pos["bot_end"][1] < 0.4
