"""Feature-preserving skin transfer (fontsession.engine.blending.transfer; DESIGN §2.4).

Real skeleton models and real converted template glyphs (Roboto and Lora):

* the same skeleton gives back the same skin; a translated skeleton
  translates every skin point by exactly the same offset (the Laplacian of
  a constant offset is zero, so the stitching solve must reproduce it);
* a skeleton scaled about a point moves the sides of the strokes by that
  similarity, while main features (vertex corners: serifs, terminals,
  joints) move with their vertex and keep their shape — only the seams
  where the least-squares stitching meets the scaled sides give a little;
* moving one vertex moves its own corners by that offset and leaves far
  away corners where they were;
* the factorised solve is cached per layout.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from helpers import template_font

from fontsession.engine.blending import transfer as tr
from fontsession.engine.conversion.correspondence import layout
from fontsession.engine.conversion.templates import convert_char, models

FONT_IDS = {
    "roboto": "roboto-latin-400-normal",
    "lora": "lora-latin-400-normal",
}
CASES = [(f, ch) for f in FONT_IDS for ch in "HAoK"]


@functools.cache
def converted(name: str, ch: str):
    """(GlyphModel, SkeletonModel) of the best compatible variant."""
    convs = [c for c in convert_char(template_font(FONT_IDS[name]), ch, models()[ch]) if c.model.compatible]
    assert convs, f"{name} {ch!r} did not convert"
    conv = min(convs, key=lambda c: c.model.cost)
    return conv.model, conv.skeleton_model


def vertex_index(model, name: str) -> int:
    return [v.name for v in model.vertices].index(name)


CENTRE = np.array([0.3, 0.4])  # the skeleton is scaled about this point


def scaled_transfer(font: str, ch: str, s: float):
    """(GlyphModel, SkeletonModel, scaled skeleton, transferred skin)."""
    g, m = converted(font, ch)
    target = CENTRE + s * (g.skeleton - CENTRE)
    return g, m, target, tr.transfer(m, g.skin, g.skeleton, target)


# -- identity and translation --------------------------------------------------------------


@pytest.mark.parametrize("font,ch", CASES)
def test_same_skeleton_gives_the_skin_back(font, ch):
    g, m = converted(font, ch)
    out = tr.transfer(m, g.skin, g.skeleton, g.skeleton.copy())
    assert out.shape == g.skin.shape
    assert np.allclose(out, g.skin, rtol=0, atol=1e-12)
    # a copy, not the caller's array: the caller may edit the result
    assert not np.shares_memory(out, g.skin)


@pytest.mark.parametrize("font,ch", CASES)
def test_translated_skeleton_translates_every_point_exactly(font, ch):
    g, m = converted(font, ch)
    d = np.array([0.137, -0.051])
    out = tr.transfer(m, g.skin, g.skeleton, g.skeleton + d)
    assert out.shape == g.skin.shape
    err = np.abs(out - (g.skin + d)).max()
    assert err < 1e-9, err


# -- scaling: sides follow the similarity, main features keep their shape -------------------------


@pytest.mark.parametrize("s", [1.25, 0.8])
@pytest.mark.parametrize("font,ch", CASES)
def test_scaled_skeleton_moves_sides_by_the_similarity(font, ch, s):
    g, m, _, out = scaled_transfer(font, ch, s)
    assert out.shape == g.skin.shape and np.isfinite(out).all()
    sides = 0
    for el, sl in layout(m).element_slices():
        if el.kind != "side":
            continue
        # the middle third of every side: away from the seams with the corners
        mid = np.arange(sl.start, sl.stop)[el.count // 3 : el.count - el.count // 3]
        want = CENTRE + s * (g.skin[mid] - CENTRE)
        err = np.linalg.norm(out[mid] - want, axis=1).max()
        # the stitching bends the sides a little near the corners (< 2e-3 at
        # these scales); a translation-only transfer would be off by
        # |s - 1| * distance from CENTRE, i.e. several hundredths
        assert err < 0.012 * abs(s - 1) + 5e-4, (el, err)
        sides += 1
    assert sides == 2 * len(m.edges)


@pytest.mark.parametrize("s", [1.25, 0.8])
@pytest.mark.parametrize("font,ch", CASES)
def test_scaled_skeleton_moves_main_features_with_their_vertex(font, ch, s):
    g, m, target, out = scaled_transfer(font, ch, s)
    corners = 0
    for el, sl in layout(m).element_slices():
        if el.kind == "side":
            continue
        moved = (out[sl] - g.skin[sl]).mean(axis=0)
        want = target[el.vertex] - g.skeleton[el.vertex]
        assert np.linalg.norm(moved - want) < 0.01, (el, moved, want)
        corners += 1
    assert corners > 0


@pytest.mark.parametrize("s", [1.25, 0.8])
@pytest.mark.parametrize("font,ch", [c for c in CASES if c[1] != "o"])
def test_scaled_skeleton_keeps_the_shape_of_terminal_caps(font, ch, s):
    """Serifs and stroke ends are translated, not scaled (DESIGN §2.4).

    The vectors between the points of the middle half of every terminal cap
    stay what they were up to about 1e-3 cap (the stitching with the scaled
    sides reaches a little into the cap); scaling the cap with the skeleton
    would change them by |s - 1| times the cap's size, ten times more.
    """
    g, m, target, out = scaled_transfer(font, ch, s)
    caps, total_err, total_scaled = 0, 0.0, 0.0
    for el, sl in layout(m).element_slices():
        if el.kind != "corner" or m.degree(el.vertex) != 1:
            continue
        idx = np.arange(sl.start, sl.stop)[el.count // 4 : el.count - el.count // 4]
        before = g.skin[idx] - g.skin[idx[0]]
        after = out[idx] - out[idx[0]]
        err = np.linalg.norm(after - before, axis=1).max()
        scaled = abs(s - 1) * np.linalg.norm(before, axis=1).max()
        assert err < 0.016 * abs(s - 1), (m.vertices[el.vertex].name, err)
        total_err += err
        total_scaled += scaled
        caps += 1
    assert caps >= 2
    assert total_err < 0.2 * total_scaled, (total_err, total_scaled)


# -- moving one vertex ---------------------------------------------------------------------------


@pytest.mark.parametrize("font", list(FONT_IDS))
def test_moving_the_apex_moves_its_corners_and_leaves_the_feet(font):
    g, m = converted(font, "A")
    apex = vertex_index(m, "apex")
    feet = {vertex_index(m, "foot_l"), vertex_index(m, "foot_r")}
    target = g.skeleton.copy()
    target[apex, 1] += 0.1
    out = tr.transfer(m, g.skin, g.skeleton, target)
    assert out.shape == g.skin.shape and np.isfinite(out).all()
    seen_apex = seen_feet = 0
    for el, sl in layout(m).element_slices():
        if el.kind == "side":
            continue
        d = out[sl] - g.skin[sl]
        if el.vertex == apex:
            assert np.linalg.norm(d.mean(axis=0) - [0.0, 0.1]) < 0.01, d.mean(axis=0)
            # translated as a whole, not stretched
            assert np.linalg.norm(d - d.mean(axis=0), axis=1).max() < 0.015
            seen_apex += 1
        elif el.vertex in feet:
            assert np.linalg.norm(d, axis=1).max() < 1e-3
            seen_feet += 1
    assert seen_apex == 2  # outside of the apex, and the top of the counter
    assert seen_feet == 2
    # the sides of the two diagonals go up with the apex, about half way on average
    for el, sl in layout(m).element_slices():
        if el.kind == "side" and apex in m.edges[el.edge]:
            dy = (out[sl] - g.skin[sl])[:, 1].mean()
            assert 0.03 < dy < 0.07, (el, dy)


@pytest.mark.parametrize("font,ch", CASES)
def test_random_skeletons_keep_the_point_count_and_stay_finite(font, ch):
    g, m = converted(font, ch)
    rng = np.random.default_rng(7)
    for _ in range(3):
        target = g.skeleton + rng.normal(scale=0.05, size=g.skeleton.shape)
        out = tr.transfer(m, g.skin, g.skeleton, target)
        assert out.shape == g.skin.shape
        assert np.isfinite(out).all()


# -- the factorisation is cached ---------------------------------------------------------------


def test_factorisation_is_built_once_per_layout():
    g, m = converted("lora", "K")
    target = g.skeleton + [0.01, 0.0]
    target[0] += [0.0, 0.02]
    tr.transfer(m, g.skin, g.skeleton, target)  # built (or already cached)
    before = tr._solver.cache_info()
    out1 = tr.transfer(m, g.skin, g.skeleton, target)
    after = tr._solver.cache_info()
    assert after.hits == before.hits + 1
    assert after.misses == before.misses
    # another glyph with the same (char, variant) shares the factorisation
    g2, m2 = converted("roboto", "K")
    assert layout(m2) == layout(m)
    tr.transfer(m2, g2.skin, g2.skeleton, g2.skeleton * 1.01)
    again = tr._solver.cache_info()
    assert again.hits == after.hits + 1 and again.misses == after.misses
    # and reusing it changes nothing
    out2 = tr.transfer(m, g.skin, g.skeleton, target)
    assert np.array_equal(out1, out2)


# -- empty corners stay empty ----------------------------------------------------------------------


def _coincident_runs(skin, sizes):
    """Index pairs (i, i-1) of consecutive skin points that coincide, within each face."""
    pairs, start = [], 0
    for n in sizes:
        for i in range(n):
            a, b = start + i, start + (i - 1) % n
            if np.linalg.norm(skin[a] - skin[b]) <= 1e-9:
                pairs.append((a, b))
        start += n
    return pairs


@pytest.mark.parametrize("font,ch", [("roboto", "x"), ("lora", "K")])
def test_points_of_an_empty_corner_stay_on_one_spot_and_add_no_turning(font, ch):
    from fontsession.engine.blending.blobs import glyph_turning
    from fontsession.engine.blending.synthesis import contours_of

    g, m = converted(font, ch)
    pairs = _coincident_runs(g.skin, layout(m).face_sizes())
    assert pairs  # these glyphs have empty corners
    rng = np.random.default_rng(3)
    jittered = g.skeleton + rng.normal(scale=0.01, size=g.skeleton.shape)
    for target in (CENTRE + 1.08 * (g.skeleton - CENTRE), jittered):
        out = tr.transfer(m, g.skin, g.skeleton, target)
        assert np.linalg.norm(out - g.skin, axis=1).max() > 1e-3  # the skin did move
        for a, b in pairs:
            assert np.linalg.norm(out[a] - out[b]) <= 1e-12, (a, b)
    # a skeleton 1% larger bends the outline a little where corners are moved,
    # not scaled (3% more turning); spread spots would add 20–45%
    out = tr.transfer(m, g.skin, g.skeleton, CENTRE + 1.01 * (g.skeleton - CENTRE))
    before, after = glyph_turning(contours_of(m, g.skin)), glyph_turning(contours_of(m, out))
    assert after == pytest.approx(before, rel=0.05)


def test_coincident_runs_are_averaged_across_the_start_of_a_face():
    skin = np.array([[0, 0], [1, 0], [1, 1], [0, 0], [0, 0.0]])  # points 3, 4 and 0 coincide
    moved = skin + np.array([[0.3, 0], [0, 0], [0, 0], [0.0, 0], [0.0, 0.3]])
    out = tr._keep_coincident(moved, skin, [5])
    assert np.allclose(out[[0, 3, 4]], [0.1, 0.1])
    assert np.allclose(out[1:3], moved[1:3])


def _transfer_element_by_element(m, skin, source, target):
    """Eq. 3 written out one element at a time (the way transfer read before it handled every
    element at once): the reference the vectorised transfer is checked against."""
    lay = layout(m)
    targets = np.empty_like(skin)
    linear = np.empty((len(skin), 2, 2))
    for el, sl in lay.element_slices():
        if el.kind == "side":
            a, b = m.edges[el.edge]
            dp, dq = source[b] - source[a], target[b] - target[a]
            lp = float(dp @ dp)
            if lp < 1e-12:
                M, t = np.eye(2), target[a] - source[a]
            else:
                c, s = float(dp @ dq) / lp, float(dp[0] * dq[1] - dp[1] * dq[0]) / lp
                M = np.array([[c, -s], [s, c]])
                t = target[a] - M @ source[a]
            targets[sl] = skin[sl] @ M.T + t
            linear[sl] = M
        else:
            targets[sl] = skin[sl] + (target[el.vertex] - source[el.vertex])
            linear[sl] = np.eye(2)
    solver = tr._solver(lay)
    delta = np.einsum("nij,nj->ni", linear, np.asarray(solver.L @ skin))
    return tr._keep_coincident(solver.solve(delta, targets), skin, lay.face_sizes())


@pytest.mark.parametrize("font,ch", CASES + [("roboto", "x")])
def test_every_element_moved_at_once_is_eq_3_element_by_element(font, ch):
    g, m = converted(font, ch)
    rng = np.random.default_rng(11)
    for target in (CENTRE + 1.1 * (g.skeleton - CENTRE), g.skeleton + rng.normal(scale=0.02, size=g.skeleton.shape)):
        want = _transfer_element_by_element(m, g.skin, g.skeleton, target)
        got = tr.transfer(m, g.skin, g.skeleton, target)
        assert np.abs(got - g.skin).max() > 1e-3
        assert np.allclose(got, want, rtol=0, atol=1e-12)
