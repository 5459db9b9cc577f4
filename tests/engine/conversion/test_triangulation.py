"""Geometry of the constrained Delaunay triangulation (fontsession.engine.conversion.triangulation).

The triangulation must cover exactly the ink of the glyph: its triangles tile
the polygons with holes, every vertex is an outline sample, every outline
segment is the edge of exactly one inside triangle, and the dual graph has as
many independent cycles as the glyph has counters.  Everything is checked
against independent computations (shoelace areas, even-odd ray casting, in
tests/helpers.py), not against the module's own helpers.
"""

from __future__ import annotations

import functools
import json
import subprocess
import sys
import textwrap
from collections import Counter

import numpy as np
import pytest
from helpers import bar, dense, ell, even_odd_inside, plus, ring, shoelace, template_font

from fontsession.engine.conversion.convert import sample_spacing
from fontsession.engine.conversion.triangulation import Triangulation, triangulate
from fontsession.engine.glyphs.outline import polygons, resample

# -- real glyphs ------------------------------------------------------------------


@functools.cache
def _glyph_polys(font: str, char: str, resampled: bool) -> tuple[np.ndarray, ...]:
    polys = polygons(template_font(font).outline(char))
    if resampled:
        spacing = sample_spacing(polys)
        polys = [resample(p, spacing) for p in polys]
    return tuple(polys)


def glyph_polys(font: str, char: str, resampled: bool) -> list[np.ndarray]:
    return [p.copy() for p in _glyph_polys(font, char, resampled)]


# name -> (polygons factory, expected pieces, expected counters)
SYNTHETIC = {
    "bar-raw": (bar, 1, 0),
    "bar": (lambda: dense(bar()), 1, 0),
    "L": (lambda: dense(ell()), 1, 0),
    "ring-raw": (ring, 1, 1),
    "ring": (lambda: dense(ring()), 1, 1),
    "plus": (lambda: dense(plus()), 1, 0),
}
GLYPHS = {
    # (font, char): (pieces, counters)
    ("lora-latin-400-normal", "O"): (1, 1),
    ("lora-latin-400-normal", "B"): (1, 2),
    ("lora-latin-400-normal", "x"): (1, 0),
    ("lora-latin-400-normal", "i"): (2, 0),
    ("lora-latin-400-normal", "g"): (1, 2),
    ("roboto-latin-400-normal", "e"): (1, 1),
    ("playfair-display-latin-900-normal", "A"): (1, 1),
}


def _cases():
    for name, (make, pieces, holes) in SYNTHETIC.items():
        yield pytest.param((make, pieces, holes), id=name)
    for (font, ch), (pieces, holes) in GLYPHS.items():
        for resampled in (False, True):
            tag = f"{font.split('-latin')[0]}-{ch}-{'dense' if resampled else 'raw'}"
            make = lambda f=font, c=ch, r=resampled: glyph_polys(f, c, r)  # noqa: E731
            yield pytest.param((make, pieces, holes), id=tag)


CASES = list(_cases())


@pytest.fixture(params=CASES)
def case(request):
    make, pieces, holes = request.param
    polys = make()
    return polys, triangulate(polys), pieces, holes


def contour_segments(polys) -> list[tuple[int, int]]:
    """Directed outline segments (i, successor of i), in global point indices."""
    segs, off = [], 0
    for p in polys:
        n = len(p)
        segs += [(off + i, off + (i + 1) % n) for i in range(n)]
        off += n
    return segs


def triangle_edges(tri: Triangulation) -> list[tuple[int, int]]:
    """Directed edges of every triangle, following its vertex order."""
    out = []
    for a, b, c in tri.triangles:
        out += [(int(a), int(b)), (int(b), int(c)), (int(c), int(a))]
    return out


# -- tests --------------------------------------------------------------------------


def test_points_are_exactly_the_outline_samples(case):
    polys, tri, _, _ = case
    assert np.array_equal(tri.points, np.concatenate(polys))
    assert tri.contour_start.tolist() == np.cumsum([0] + [len(p) for p in polys]).tolist()
    assert tri.triangles.min() >= 0 and tri.triangles.max() < len(tri.points)
    # No Steiner point and no unused sample: every sample is a triangle corner.
    assert set(np.unique(tri.triangles).tolist()) == set(range(len(tri.points)))


def test_triangles_cover_exactly_the_ink_area(case):
    polys, tri, _, _ = case
    ink = sum(shoelace(p) for p in polys)  # holes are clockwise: they subtract
    p = tri.points[tri.triangles]
    signed = 0.5 * (
        (p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1]) - (p[:, 1, 1] - p[:, 0, 1]) * (p[:, 2, 0] - p[:, 0, 0])
    )
    assert ink > 0
    assert abs(signed.sum() - ink) < 1e-9
    assert abs(tri.area() - ink) < 1e-9
    # Counter-clockwise as documented, and none degenerate.
    assert signed.min() > 0


def test_no_triangle_centroid_outside_or_in_a_hole(case):
    polys, tri, _, _ = case
    cent = tri.points[tri.triangles].mean(axis=1)
    inside = even_odd_inside(polys, cent)
    assert inside.all(), f"{(~inside).sum()} centroids outside the ink"


def test_every_outline_segment_is_the_edge_of_exactly_one_triangle(case):
    polys, tri, _, _ = case
    directed = Counter(triangle_edges(tri))
    undirected = Counter(tuple(sorted(e)) for e in triangle_edges(tri))
    segs = contour_segments(polys)
    for i, j in segs:
        assert undirected[(min(i, j), max(i, j))] == 1, (i, j)
        # Ink on the left of every contour: the triangle runs along it the same way.
        assert directed[(i, j)] == 1, (i, j)
    seg_set = {tuple(sorted(s)) for s in segs}
    boundary = {e for e, n in undirected.items() if n == 1}
    assert boundary == seg_set  # no other edge lies on the boundary
    assert set(undirected.values()) <= {1, 2}


def test_neighbours_share_the_opposite_edge(case):
    _, tri, _, _ = case
    segs = {
        tuple(sorted(s))
        for s in contour_segments([tri.points[a:b] for a, b in zip(tri.contour_start[:-1], tri.contour_start[1:])])
    }
    for t in range(len(tri.triangles)):
        for k in range(3):
            edge = {int(tri.triangles[t][(k + 1) % 3]), int(tri.triangles[t][(k + 2) % 3])}
            u = int(tri.neighbors[t, k])
            if u < 0:
                assert tuple(sorted(edge)) in segs
            else:
                assert edge <= set(tri.triangles[u].tolist())
                assert t in tri.neighbors[u].tolist()


def test_dual_graph_has_one_cycle_per_counter(case):
    _, tri, pieces, holes = case
    m = len(tri.triangles)
    n_edges = int((tri.neighbors >= 0).sum())
    assert n_edges % 2 == 0
    n_edges //= 2
    # connected components of the dual graph, by an independent BFS
    comp = [-1] * m
    n_comp = 0
    for s in range(m):
        if comp[s] >= 0:
            continue
        comp[s] = n_comp
        stack = [s]
        while stack:
            x = stack.pop()
            for u in tri.neighbors[x]:
                if u >= 0 and comp[u] < 0:
                    comp[u] = n_comp
                    stack.append(int(u))
        n_comp += 1
    assert n_comp == pieces
    assert n_edges - m + n_comp == holes
    if pieces == 1 and holes == 0:
        assert n_edges == m - 1  # a tree


def test_ring_dual_graph_is_a_single_cycle_with_trees():
    polys = dense(ring())
    tri = triangulate(polys)
    m = len(tri.triangles)
    assert int((tri.neighbors >= 0).sum()) // 2 == m
    # Strip leaves repeatedly: what remains is exactly one simple cycle.
    deg = (tri.neighbors >= 0).sum(axis=1).astype(int)
    alive = np.ones(m, dtype=bool)
    leaves = [t for t in range(m) if deg[t] == 1]
    while leaves:
        t = leaves.pop()
        alive[t] = False
        for u in tri.neighbors[t]:
            if u >= 0 and alive[u]:
                deg[u] -= 1
                if deg[u] == 1:
                    leaves.append(int(u))
    assert alive.sum() > 3
    assert all(deg[t] == 2 for t in np.flatnonzero(alive))
    # The cycle goes round the hole: its centroids surround the hole's centre.
    cent = tri.points[tri.triangles[alive]].mean(axis=1) - 0.5
    ang = np.sort(np.arctan2(cent[:, 1], cent[:, 0]))
    assert np.max(np.diff(np.concatenate([ang, [ang[0] + 2 * np.pi]]))) < np.pi / 2


# -- invalid input ---------------------------------------------------------------------

_BAD_INPUT_SCRIPT = textwrap.dedent(
    """
    import json, sys
    import numpy as np
    from fontsession.engine.conversion.triangulation import triangulate
    from fontsession.errors import GlyphError

    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    cases = {
        "nan": [np.array([[0, 0], [1, 0], [np.nan, 1], [0, 1]], float)],
        "inf": [np.array([[0, 0], [1, 0], [1, np.inf], [0, 1]], float)],
        "closing-duplicate": [np.vstack([sq, sq[:1]])],
        "duplicate-in-contour": [np.array([[0, 0], [2, 0], [1, 1], [2, 2], [0, 2], [1, 1]], float)],
        "contours-touch": [sq, sq + [1, 1]],
        "two-points": [np.array([[0, 0], [1, 0]], float)],
        "no-contours": [],
        "self-crossing": [np.array([[0, 0], [1, 1], [1, 0], [0, 1]], float)],
    }
    for name, polys in cases.items():
        try:
            triangulate(polys)
            out = "no error"
        except GlyphError as exc:
            out = "GlyphError"
        except Exception as exc:
            out = f"{type(exc).__name__}: {exc}"
        print(json.dumps([name, out]), flush=True)
    """
)


@pytest.fixture(scope="module")
def bad_input_results():
    proc = subprocess.run(
        [sys.executable, "-c", _BAD_INPUT_SCRIPT],
        capture_output=True,
        text=True,
        timeout=120,
    )
    results = dict(json.loads(line) for line in proc.stdout.splitlines() if line.startswith("["))
    return results, proc


@pytest.mark.parametrize(
    "name",
    [
        "nan",
        "inf",
        "closing-duplicate",
        "duplicate-in-contour",
        "contours-touch",
        "two-points",
        "no-contours",
        "self-crossing",
    ],
)
def test_unusable_outlines_raise_glyph_error(bad_input_results, name):
    results, proc = bad_input_results
    assert name in results, f"the subprocess died before {name!r} (exit {proc.returncode}): {proc.stderr[-2000:]}"
    assert results[name] == "GlyphError"
