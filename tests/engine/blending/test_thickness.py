"""The examples' stroke thickness by direction on every glyph (fontsession.engine.blending.thickness).

* a template's own glyph against its own blend asks for nothing;
* a known thickness change by direction is read back from one ``o`` (every direction);
* from an ``A`` it is carried only in the directions an ``A`` has: its diagonals and its bar,
  not the vertical stems it has none of;
* the change carried onto an ``H`` thickens its stems and thins its crossbar by the factors of
  their directions, measured on the contours with independent geometry;
* the global adjustments are undone exactly for strips mapped as synthesis maps them.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from helpers import cheapest_compatible, shoelace, template_glyph

from fontsession.engine.blending import thickness
from fontsession.engine.blending.synthesis import contours_of
from fontsession.engine.blending.thickness import StrokeThickness, basis, stroke_thickness, undo_adjustments
from fontsession.engine.conversion.templates import models

TID = "roboto-latin-400-normal"


def _glyph(ch):
    g = cheapest_compatible(template_glyph(TID, ch))
    return g, next(m for m in models()[ch] if m.variant == g.variant)


def _ink_runs(contours, *, y=None, x=None):
    """Lengths of the ink runs a horizontal (``y``) or vertical (``x``) line cuts through the
    closed polygons (even-odd), in order along the line."""
    cuts = []
    for c in contours:
        a, b = c, np.roll(c, -1, axis=0)
        if y is not None:
            s = (a[:, 1] > y) != (b[:, 1] > y)
            t = (y - a[s, 1]) / (b[s, 1] - a[s, 1])
            cuts.extend(a[s, 0] + t * (b[s, 0] - a[s, 0]))
        else:
            s = (a[:, 0] > x) != (b[:, 0] > x)
            t = (x - a[s, 0]) / (b[s, 0] - a[s, 0])
            cuts.extend(a[s, 1] + t * (b[s, 1] - a[s, 1]))
    cuts = np.sort(cuts)
    return cuts[1::2] - cuts[0::2]


def test_a_templates_own_glyph_asks_for_nothing():
    g, m = _glyph("A")
    fit = stroke_thickness([g], [m], [g.skin.copy()], {}, 0.7)
    assert fit.points > 50
    assert np.abs(fit.coef).max() < 1e-9 and not fit


def test_a_known_change_by_direction_is_read_back_from_an_o(monkeypatch):
    monkeypatch.setattr(thickness, "RIDGE", 0.0)
    g, m = _glyph("o")
    true = StrokeThickness(np.array([0.05, 0.25, -0.1]))
    example = replace(g, skin=true.apply(m, g.skin))
    fit = stroke_thickness([example], [m], [g.skin], {}, 0.7)
    # apply smooths the factor along each stroke (a direction read point by point is ragged),
    # which flattens the swing of β and γ round a bowl a little: read back within 15 %
    np.testing.assert_allclose(fit.coef, true.coef, rtol=0.15, atol=0.005)
    # with the ridge the fit is pulled towards no change, along the way to the true one
    monkeypatch.setattr(thickness, "RIDGE", 0.05)
    shrunk = stroke_thickness([example], [m], [g.skin], {}, 0.7)
    assert np.linalg.norm(shrunk.coef) < np.linalg.norm(true.coef)
    cos = shrunk.coef @ true.coef / (np.linalg.norm(shrunk.coef) * np.linalg.norm(true.coef))
    assert cos > 0.9


def test_from_an_a_the_change_reaches_its_own_directions_and_not_the_vertical():
    g, m = _glyph("A")
    true = StrokeThickness(np.array([0.0, 0.4, 0.0]))  # verticals x1.49, horizontals x0.67
    example = replace(g, skin=true.apply(m, g.skin))
    fit = stroke_thickness([example], [m], [g.skin], {}, 0.7)
    seen = fit.seen
    # the A's strokes: a bar near 0°, two diagonals between 55° and 80° and 100° and 125°
    assert ((seen <= 10) | (seen >= 170)).any()
    assert ((seen > 55) & (seen < 80)).any() and ((seen > 100) & (seen < 125)).any()
    assert not ((seen > 85) & (seen < 95)).any()
    bar, vertical = fit.factor(np.array([[1.0, 0.0], [0.0, 1.0]]))
    assert bar < 0.85  # the bar thinned, as it was
    assert abs(vertical - 1.0) < 0.05  # no vertical stroke in an A: the blend's stems stay
    d = np.array([[np.cos(np.radians(seen[(seen > 55) & (seen < 80)][0])), 0.0]])
    d[0, 1] = np.sqrt(1 - d[0, 0] ** 2)
    assert fit.factor(d)[0] > 1.1  # a diagonal the A has: thickened, as it was


def test_the_change_thickens_the_stems_of_h_and_thins_its_bar_by_their_directions():
    g, m = _glyph("H")
    beta = np.log(1.3)
    edit = StrokeThickness(np.array([0.0, beta, 0.0]))
    before = contours_of(m, g.skin)
    after = contours_of(m, edit.apply(m, g.skin))
    assert edit.factor(np.array([[0.0, 1.0]]))[0] == pytest.approx(1.3)
    assert edit.factor(np.array([[1.0, 0.0]]))[0] == pytest.approx(1 / 1.3)
    y_stem = 0.25  # below the crossbar: two stems
    stems0, stems1 = _ink_runs(before, y=y_stem), _ink_runs(after, y=y_stem)
    assert len(stems0) == len(stems1) == 2
    np.testing.assert_allclose(stems1 / stems0, 1.3, rtol=0.03)
    pts = np.concatenate(before)
    x_mid = 0.5 * (pts[:, 0].min() + pts[:, 0].max())  # between the stems: the crossbar alone
    bar0, bar1 = _ink_runs(before, x=x_mid), _ink_runs(after, x=x_mid)
    assert len(bar0) == len(bar1) == 1
    assert bar1[0] / bar0[0] == pytest.approx(1 / 1.3, rel=0.03)
    # the glyph keeps its place and its orientation: the stems scale about their centre lines
    assert np.concatenate(after)[:, 1].min() == pytest.approx(pts[:, 1].min(), abs=0.01)
    assert all(np.sign(shoelace(a)) == np.sign(shoelace(b)) for a, b in zip(before, after, strict=True))


def _strip(direction, t=0.1, length=0.6):
    """A strip of thickness ``t`` along the unit ``direction``, centred at (0.3, 0.35)."""
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    n = np.array([-d[1], d[0]])
    c = np.array([0.3, 0.35])
    return np.array(
        [
            c - d * length / 2 - n * t / 2,
            c + d * length / 2 - n * t / 2,
            c + d * length / 2 + n * t / 2,
            c - d * length / 2 + n * t / 2,
        ]
    )


@pytest.mark.parametrize("direction", [(0, 1), (1, 0), (1, 2), (-2, 1)])
@pytest.mark.parametrize("adj", [{"width": 0.2}, {"slant": 0.2}, {"xheight": 0.15}, {"width": -0.1, "slant": 0.25}])
def test_the_affine_adjustments_are_undone_for_a_strip_of_any_direction(direction, adj):
    w, s, h = adj.get("width", 0.0), adj.get("slant", 0.0), adj.get("xheight", 0.0)
    J = np.array([[1 + w, s], [0, 1 + h]])
    strip = _strip(direction) @ J.T  # the strip lies between the baseline and the x-height
    d = J @ (np.asarray(direction, float) / np.linalg.norm(direction))
    u = (d / np.linalg.norm(d))[None]
    # its thickness after the map, from its area and its length (independent of the formula)
    length = np.linalg.norm(strip[1] - strip[0])
    after = abs(shoelace(strip)) / length
    got = undo_adjustments(np.array([after]), u, np.array([[0.3, 0.35]]), adj, True, 0.7)
    assert got[0] == pytest.approx(0.1, rel=1e-9)


def test_the_weight_is_undone_as_the_offset_it_is():
    u = np.array([[0.0, 1.0], [1.0, 0.0]])
    got = undo_adjustments(np.array([0.12, 0.05]), u, np.zeros((2, 2)), {"weight": 0.01}, False, 0.7)
    np.testing.assert_allclose(got, [0.10, 0.03])


def test_basis_reads_vertical_horizontal_and_diagonal():
    u = np.array([[0.0, 1.0], [1.0, 0.0], [np.sqrt(0.5), np.sqrt(0.5)]])
    np.testing.assert_allclose(basis(u), [[1, 1, 0], [1, -1, 0], [1, 0, 1]], atol=1e-12)


def _folded(contours) -> float:
    """Area (cap units²) of the loops the contours fold into beside their main piece: 0 for a
    simple contour."""
    from shapely.geometry import LinearRing
    from shapely.ops import polygonize, unary_union

    out = 0.0
    for c in contours:
        pieces = sorted(p.area for p in polygonize(unary_union(LinearRing(c))))
        out += sum(pieces[:-1])
    return out


@pytest.mark.parametrize("ch", ["W", "M", "A", "K", "N", "X", "v", "x"])
def test_thickened_strokes_do_not_fold_where_they_meet_inside_the_ink(ch):
    """Strokes x1.4 in every direction: at the crotch of a W or an M the two inner sides close
    in on each other; they are held there, and no contour folds by more than a speck (2e-5 cap
    units², a 3-unit square at 700 units to the cap; never holding, 1e-4 to 5e-3)."""
    g, m = _glyph(ch)
    edit = StrokeThickness(np.array([np.log(1.4), 0.0, 0.0]))
    before = contours_of(m, g.skin)
    after = contours_of(m, edit.apply(m, g.skin))
    assert _folded(before) == 0.0
    assert _folded(after) < 2e-5
    # the strokes did thicken: more ink
    assert sum(abs(shoelace(c)) for c in after[:1]) > 1.15 * sum(abs(shoelace(c)) for c in before[:1])


def test_without_holding_the_crotch_a_thickened_w_folds(monkeypatch):
    """The test above can fail: never holding a corner, the same W folds."""
    monkeypatch.setattr(thickness, "SPAN_KEPT", -np.inf)
    g, m = _glyph("W")
    edit = StrokeThickness(np.array([np.log(1.4), 0.0, 0.0]))
    assert _folded(contours_of(m, edit.apply(m, g.skin))) > 1e-3


def _apply_side_by_side(fit: StrokeThickness, model, skin):
    """StrokeThickness.apply as first written: every side's displacement on its own."""
    monkey = thickness.StrokeThickness._side_displacements

    def one_by_one(self, skin, sides):
        return [self._side_displacement(skin[fa], skin[fb][::-1]) for fa, fb in sides]

    thickness.StrokeThickness._side_displacements = one_by_one
    try:
        return fit.apply(model, skin)
    finally:
        thickness.StrokeThickness._side_displacements = monkey


@pytest.mark.parametrize("seen", [None, np.array([0.0, 45.0, 90.0, 135.0])])
def test_the_sides_computed_together_give_the_values_side_by_side(seen):
    """apply computes the sides of one length stacked (one convolution for all): the same
    numbers, bit for bit, as each side on its own, on every modelled glyph of a template."""
    fit = StrokeThickness(np.array([0.3, -0.2, 0.1]), 100, seen)
    done = 0
    for ch in "AHKMNRSWaeghkmnosxz&3":
        try:
            g, m = _glyph(ch)
        except (StopIteration, KeyError, AssertionError):
            continue
        got, want = fit.apply(m, g.skin), _apply_side_by_side(fit, m, g.skin)
        assert np.array_equal(got, want), ch
        assert not np.array_equal(got, g.skin)
        done += 1
    assert done >= 15
