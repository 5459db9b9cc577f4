"""The conversion's fast paths give exactly what the plain computations give.

Conversion results are cached by converter version, so a faster way to
compute something must not change a single bit of it.  Each helper here is
checked against the straightforward computation it replaces, written out in
the test, on random input with many ties and on real glyphs.
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from helpers import dense, ring

from fontsession.engine.conversion import templates
from fontsession.engine.conversion.chordal_axis import ChordalAxis, max_distance
from fontsession.engine.conversion.fitting import FitError, _place_corners, _running_max
from fontsession.engine.conversion.triangulation import Triangulation, triangulate, winding_numbers
from fontsession.errors import GlyphError

# -- straightforward versions ------------------------------------------------------


def _winding_all_pairs(polys, queries):
    wn = np.zeros(len(queries), dtype=np.int64)
    qx = queries[:, 0][:, None]
    qy = queries[:, 1][:, None]
    for poly in polys:
        b = np.roll(poly, -1, axis=0)
        ax, ay, bx, by = poly[:, 0][None], poly[:, 1][None], b[:, 0][None], b[:, 1][None]
        cross = (bx - ax) * (qy - ay) - (qx - ax) * (by - ay)
        up = (ay <= qy) & (by > qy) & (cross > 0)
        down = (ay > qy) & (by <= qy) & (cross < 0)
        wn += up.sum(axis=1) - down.sum(axis=1)
    return wn


def _place_corners_scan(scores, lo, hi):
    k, n = scores.shape
    gap = 2
    if k == 0:
        return 0.0, []
    if hi - lo < gap * (k - 1):
        raise FitError("a stroke is too short for its corners")
    best = np.full((k, n), -np.inf)
    arg = np.zeros((k, n), dtype=np.int64)
    best[0, lo : hi + 1] = scores[0, lo : hi + 1]
    for j in range(1, k):
        run_val, run_arg = -np.inf, -1
        for i in range(lo, hi + 1):
            p = i - gap
            if p >= lo and best[j - 1, p] > run_val:
                run_val, run_arg = best[j - 1, p], p
            if run_arg >= 0:
                best[j, i] = run_val + scores[j, i]
                arg[j, i] = run_arg
    i = int(np.argmax(best[k - 1]))
    total = float(best[k - 1, i])
    if not np.isfinite(total):
        raise FitError("a stroke is too short for its corners")
    idx = [i]
    for j in range(k - 1, 0, -1):
        i = int(arg[j, i])
        idx.append(i)
    return total, idx[::-1]


# -- winding numbers ---------------------------------------------------------------


@pytest.mark.parametrize("seed", range(4))
def test_winding_numbers_match_the_all_pairs_count(seed):
    rng = np.random.default_rng(seed)
    for trial in range(300):
        polys = []
        for _ in range(rng.integers(1, 4)):
            n = int(rng.integers(3, 25))
            if trial % 2:
                polys.append(rng.integers(0, 6, (n, 2)).astype(float))  # ties with the queries
            else:
                polys.append(rng.standard_normal((n, 2)))
        queries = rng.integers(0, 6, (150, 2)).astype(float) if trial % 3 else rng.standard_normal((150, 2))
        queries = np.concatenate([queries, np.concatenate(polys)])  # queries on the outline
        assert np.array_equal(winding_numbers(polys, queries), _winding_all_pairs(polys, queries))


def test_winding_numbers_of_a_ring():
    polys = ring()
    q = np.array([[0.5, 0.05], [0.5, 0.5], [2.0, 0.5], [0.0, 0.0], [0.15, 0.5]])
    assert winding_numbers(polys, q).tolist() == _winding_all_pairs(polys, q).tolist()
    assert winding_numbers(polys, q)[:3].tolist() == [1, 0, 0]
    assert winding_numbers(polys, np.zeros((0, 2))).shape == (0,)


def test_coincident_points_still_raise():
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    other = square * 0.5 + np.array([1.0, 1.0])  # shares the corner (1, 1)
    with pytest.raises(GlyphError, match="coincident"):
        triangulate([square, other])
    nearly = other + np.array([1e-11, 0.0])  # equal after rounding to 1e-9
    with pytest.raises(GlyphError, match="coincident"):
        triangulate([square, nearly])


# -- chords ---------------------------------------------------------------------------


def test_shared_edge_is_the_edge_opposite_the_first_matching_corner():
    tri = triangulate(dense(ring()))
    for t in range(len(tri.triangles)):
        for k in range(3):
            u = int(tri.neighbors[t, k])
            if u < 0:
                continue
            first = int(np.flatnonzero(tri.neighbors[t] == u)[0])
            assert tri.shared_edge(t, u) == tri.edge_points(t, first)


def test_shared_edge_of_non_neighbours_raises_as_before():
    tri = Triangulation(
        np.zeros((4, 2)), np.array([0, 4]), np.array([[0, 1, 2], [0, 2, 3]]), np.array([[-1, -1, 1], [-1, 0, -1]])
    )
    assert tri.shared_edge(0, 1) == (0, 1)
    with pytest.raises(IndexError):
        tri.shared_edge(0, 0)


def test_axis_geometry_matches_the_plain_formulas():
    tri = triangulate(dense(ring()))
    axis = ChordalAxis(tri)
    for t in range(len(tri.triangles)):
        p = tri.points[tri.triangles[t]]
        assert axis.radius(t) == float(np.max(np.linalg.norm(p - axis.centroids[t], axis=1)))
        for u in axis.full_adj[t]:
            i, j = tri.shared_edge(t, u)
            assert np.array_equal(axis.chord_midpoint(t, u), 0.5 * (tri.points[i] + tri.points[j]))
            assert axis.chord_length(t, u) == float(np.linalg.norm(tri.points[i] - tri.points[j]))
    with pytest.raises(ValueError):
        axis.chord_midpoint(0, next(iter(axis.full_adj[0])))[0] = 0.0  # cached: read-only


def test_max_distance_matches_the_norm():
    rng = np.random.default_rng(7)
    for _ in range(500):
        pts = rng.standard_normal((int(rng.integers(1, 40)), 2)) * rng.uniform(1e-3, 10)
        c = rng.standard_normal(2)
        assert max_distance(pts, c) == float(np.max(np.linalg.norm(pts - c, axis=1)))


# -- corner placement ------------------------------------------------------------------


def test_running_max_takes_the_first_index_of_the_maximum():
    vals = np.array([-np.inf, -np.inf, 1.0, 0.5, 1.0, 2.0, 2.0, -1.0])
    run_val, run_arg = _running_max(vals)
    assert run_val.tolist() == [-np.inf, -np.inf, 1.0, 1.0, 1.0, 2.0, 2.0, 2.0]
    assert run_arg.tolist() == [-1, -1, 2, 2, 2, 5, 5, 5]


@pytest.mark.parametrize("seed", range(3))
def test_place_corners_matches_the_scan(seed):
    rng = np.random.default_rng(seed)
    for _ in range(400):
        k, n = int(rng.integers(1, 5)), int(rng.integers(3, 30))
        scores = rng.integers(-3, 4, (k, n)).astype(float)  # many ties
        if rng.random() < 0.5:
            scores = rng.standard_normal((k, n))
        lo, hi = sorted(int(x) for x in rng.integers(0, n, 2))
        try:
            want = _place_corners_scan(scores, lo, hi)
        except FitError:
            with pytest.raises(FitError):
                _place_corners(scores, lo, hi)
            continue
        assert _place_corners(scores, lo, hi) == want


# -- fonts opened once per worker --------------------------------------------------------


def test_convert_font_reuses_the_open_font_until_the_file_changes(tmp_path, monkeypatch):
    src = sorted((templates.Path(__file__).parents[3] / "templates" / "fonts").glob("*.woff2"))[:2]
    path = tmp_path / "font.woff2"
    shutil.copy(src[0], path)
    monkeypatch.setattr(templates, "_OPENED", templates.threading.local())
    first = templates._open_font(str(path))
    assert templates._open_font(str(path)) is first
    shutil.copy(src[1], path)  # another font under the same name
    second = templates._open_font(str(path))
    assert second is not first and second.sha256 != first.sha256
    for i in range(templates._OPEN_FONTS_MAX + 1):
        other = tmp_path / f"f{i}.woff2"
        shutil.copy(src[0], other)
        templates._open_font(str(other))
    assert len(templates._open_fonts()) == templates._OPEN_FONTS_MAX
    assert str(path) not in templates._open_fonts()  # the least recently used went first


def test_threads_do_not_share_open_fonts(tmp_path, monkeypatch):
    import threading

    src = sorted((templates.Path(__file__).parents[3] / "templates" / "fonts").glob("*.woff2"))[0]
    path = tmp_path / "font.woff2"
    shutil.copy(src, path)
    monkeypatch.setattr(templates, "_OPENED", threading.local())
    mine = templates._open_font(str(path))
    got = []
    t = threading.Thread(target=lambda: got.append(templates._open_font(str(path))))
    t.start()
    t.join()
    assert got[0] is not mine and got[0].sha256 == mine.sha256
