"""The chordal axis transform and its pruning (fontsession.engine.conversion.chordal_axis).

Synthetic shapes whose axis is known (a bar, an L, a T, a plus, rings) and a
few real glyphs: the axis stays inside the ink, pruning leaves exactly the
stroke ends asked for (at the right places), keeps every triangle hanging on
an active one, and the reduced graph has the junctions the shape has.
"""

from __future__ import annotations

import functools

import helpers
import numpy as np
import pytest
from helpers import dense, even_odd_inside, template_font, tri_polys

from fontsession.engine.conversion.chordal_axis import ChordalAxis, merge_junctions
from fontsession.engine.conversion.convert import prepare
from fontsession.engine.conversion.triangulation import triangulate
from fontsession.engine.glyphs.outline import polygons

# -- shapes (tests/helpers.py), densely resampled -------------------------------------


def bar():
    return dense(helpers.bar())


def ell():
    return dense(helpers.ell())


def tee():
    return dense(helpers.tee())


def plus():
    return dense(helpers.plus())


def square_ring():
    return dense(helpers.ring())


def round_ring(n=120):
    th = np.linspace(0, 2 * np.pi, n, endpoint=False)
    outer = np.c_[0.5 + 0.5 * np.cos(th), 0.5 + 0.5 * np.sin(th)]
    inner = np.c_[0.5 + 0.35 * np.cos(th), 0.5 + 0.35 * np.sin(th)][::-1].copy()
    return [outer, inner]


@functools.cache
def _glyph_tri(font: str, char: str):
    return prepare(polygons(template_font(font).outline(char)))


def axis_points(axis: ChordalAxis) -> np.ndarray:
    """Centroids of active triangles and midpoints of chords between active neighbours."""
    pts = [axis.centroids[t] for t in np.flatnonzero(axis.active)]
    for t in np.flatnonzero(axis.active):
        for u in axis.adj[t]:
            assert axis.active[u], "an active triangle is adjacent to a pruned one"
            if u > t:
                pts.append(axis.chord_midpoint(int(t), int(u)))
    return np.array(pts)


def check_hang_partition(axis: ChordalAxis, component: int) -> None:
    members = set(np.flatnonzero(axis.component == component).tolist())
    hung: list[int] = []
    for t in members:
        if axis.active[t]:
            assert t in axis.hang[t], "an active triangle must hang on itself"
            group = axis.hang[t]
            hung += group
            # What hangs on a triangle is connected to it through the full dual graph.
            gset, seen, stack = set(group), {t}, [t]
            while stack:
                x = stack.pop()
                for u in axis.full_adj[x]:
                    if u in gset and u not in seen:
                        seen.add(u)
                        stack.append(u)
            assert seen == gset
        else:
            assert axis.hang[t] == []
    assert sorted(hung) == sorted(members)  # every triangle exactly once


def fresh(polys) -> ChordalAxis:
    return ChordalAxis(triangulate(polys))


# -- the axis lies inside the ink ---------------------------------------------------------

SHAPES = {
    "bar": (bar, 2),
    "L": (ell, 2),
    "T": (tee, 3),
    "plus": (plus, 4),
    "square-ring": (square_ring, 0),
    "round-ring": (round_ring, 0),
}


@pytest.mark.parametrize("name", SHAPES)
@pytest.mark.parametrize("pruned", [False, True], ids=["fresh", "pruned"])
def test_axis_lies_inside_the_outline(name, pruned):
    make, n = SHAPES[name]
    polys = make()
    axis = fresh(polys)
    if pruned:
        assert axis.prune_to(0, n)
    pts = axis_points(axis)
    assert len(pts) > 10
    assert even_odd_inside(polys, pts).all()


@pytest.mark.parametrize("font", ["lora-latin-400-normal", "roboto-latin-900-normal"])
@pytest.mark.parametrize("char,n", [("x", 4), ("e", 1), ("g", 1), ("B", 0), ("a", 2)])
def test_axis_of_real_glyphs_lies_inside(font, char, n):
    tri = _glyph_tri(font, char)
    axis = ChordalAxis(tri)
    polys = tri_polys(tri)
    assert even_odd_inside(polys, axis_points(axis)).all()
    axis.prune_to(0, n)
    assert even_odd_inside(polys, axis_points(axis)).all()
    check_hang_partition(axis, 0)


# -- pruning ------------------------------------------------------------------------------


def terminal_centroids(axis, c=0) -> np.ndarray:
    return np.array([axis.centroids[t] for t in axis.terminals(c)])


def test_bar_prunes_to_its_two_ends():
    axis = fresh(bar())
    assert len(axis.terminals(0)) > 2  # the square ends start with two ears each
    assert axis.prune_to(0, 2)
    ends = terminal_centroids(axis)
    assert len(ends) == 2
    ys = sorted(ends[:, 1])
    assert ys[0] < 0.1 and ys[1] > 0.9
    check_hang_partition(axis, 0)


def test_L_prunes_to_the_top_of_its_stem_and_the_end_of_its_foot():
    axis = fresh(ell())
    assert axis.prune_to(0, 2)
    ends = terminal_centroids(axis)
    assert len(ends) == 2
    top = ends[np.argmax(ends[:, 1])]
    right = ends[np.argmax(ends[:, 0])]
    assert top[1] > 0.85 and top[0] < 0.3
    assert right[0] > 0.8 and right[1] < 0.2
    check_hang_partition(axis, 0)


def test_plus_prunes_to_its_four_arm_ends():
    axis = fresh(plus())
    assert axis.prune_to(0, 4)
    ends = terminal_centroids(axis)
    assert len(ends) == 4
    # one end near each arm tip: (0.5, 0), (1, 0.5), (0.5, 1), (0, 0.5)
    tips = np.array([[0.5, 0.0], [1.0, 0.5], [0.5, 1.0], [0.0, 0.5]])
    d = np.linalg.norm(ends[:, None] - tips[None], axis=2)
    assert sorted(np.argmin(d, axis=1).tolist()) == [0, 1, 2, 3]
    assert d.min(axis=1).max() < 0.12
    check_hang_partition(axis, 0)


def test_pruning_never_loses_triangles_along_the_way():
    axis = fresh(plus())
    start = len(axis.terminals(0))
    for n in range(start - 1, 3, -1):
        assert axis.prune_to(0, n)
        assert len(axis.terminals(0)) == n
        check_hang_partition(axis, 0)
        # the active triangles still form one connected tree
        act = np.flatnonzero(axis.active)
        n_edges = sum(len(axis.adj[t]) for t in act) // 2
        assert n_edges == len(act) - 1


def test_prune_to_reports_impossible_targets():
    axis = fresh(bar())
    have = len(axis.terminals(0))
    assert axis.prune_to(0, have + 1) is False  # cannot add stroke ends
    assert len(axis.terminals(0)) == have  # ... and nothing was pruned trying
    assert axis.prune_to(0, 1) is False  # a bare stroke keeps both ends
    assert len(axis.terminals(0)) == 2
    check_hang_partition(axis, 0)


def test_snapshot_is_independent():
    base = fresh(plus())
    n0 = len(base.terminals(0))
    snap = base.snapshot()
    assert snap.prune_to(0, 4)
    assert len(base.terminals(0)) == n0
    assert base.active.all()
    check_hang_partition(base, 0)


# -- the reduced graph --------------------------------------------------------------------


def check_chains(axis, g) -> None:
    """Chains run through adjacent active triangles and end in their nodes."""
    covered = set()
    for ch in g.chains:
        for a, b in zip(ch.triangles, ch.triangles[1:]):
            assert b in axis.adj[a]
        covered |= set(ch.triangles)
        if ch.a >= 0:
            assert ch.triangles[0] in g.nodes[ch.a].triangles
            assert ch.triangles[-1] in g.nodes[ch.b].triangles
    for n in g.nodes:
        covered |= set(n.triangles)
    assert covered == set(np.flatnonzero(axis.active).tolist())
    # A node's degree is the number of chain ends at it.
    ends = [0] * len(g.nodes)
    for ch in g.chains:
        if ch.a >= 0:
            ends[ch.a] += 1
            ends[ch.b] += 1
    assert ends == [n.degree for n in g.nodes]


@pytest.mark.parametrize("make", [square_ring, round_ring], ids=["square", "round"])
def test_ring_axis_is_one_closed_chain(make):
    polys = make()
    axis = fresh(polys)
    assert axis.prune_to(0, 0)
    assert axis.terminals(0) == []
    g = axis.graph(0)
    assert g.nodes == []
    assert len(g.chains) == 1
    ch = g.chains[0]
    assert ch.a == ch.b == -1
    assert ch.triangles[0] == ch.triangles[-1]
    loop = ch.triangles[:-1]
    assert len(set(loop)) == len(loop) == int(axis.active.sum())
    for a, b in zip(ch.triangles, ch.triangles[1:]):
        assert b in axis.adj[a]
    # the loop winds once around the hole's centre (0.5, 0.5)
    c = axis.centroids[ch.triangles] - 0.5
    ang = np.unwrap(np.arctan2(c[:, 1], c[:, 0]))
    assert abs(abs(ang[-1] - ang[0]) - 2 * np.pi) < 1e-6
    check_hang_partition(axis, 0)


def test_round_ring_has_no_terminals_even_before_pruning():
    axis = fresh(round_ring())
    assert axis.terminals(0) == []


def test_T_has_one_junction_of_degree_three_at_the_top():
    axis = fresh(tee())
    assert axis.prune_to(0, 3)
    g = axis.graph(0)
    kinds = sorted((n.kind, n.degree) for n in g.nodes)
    assert kinds == [("junction", 3), ("terminal", 1), ("terminal", 1), ("terminal", 1)]
    j = next(n for n in g.nodes if n.kind == "junction")
    pos = axis.centroids[j.triangles[0]]
    assert abs(pos[0] - 0.5) < 0.08 and abs(pos[1] - 0.93) < 0.08
    assert len(g.chains) == 3
    check_chains(axis, g)
    assert merge_junctions(axis, g, 1) is False  # nothing to merge


def test_plus_merges_into_one_junction_of_degree_four():
    axis = fresh(plus())
    assert axis.prune_to(0, 4)
    g = axis.graph(0)
    assert sorted(n.degree for n in g.nodes if n.kind == "junction") == [3, 3]
    assert merge_junctions(axis, g, 1)
    junctions = [n for n in g.nodes if n.kind == "junction"]
    assert len(junctions) == 1 and junctions[0].degree == 4
    assert sum(n.kind == "terminal" for n in g.nodes) == 4
    assert len(g.nodes) == 5
    assert len(g.chains) == 4
    ji = g.nodes.index(junctions[0])
    for ch in g.chains:
        assert ji in (ch.a, ch.b)
        other = ch.b if ch.a == ji else ch.a
        assert g.nodes[other].kind == "terminal"
    # the merged junction's triangles form a run of adjacent triangles at the centre
    run = junctions[0].triangles
    for a, b in zip(run, run[1:]):
        assert b in axis.full_adj[a]
    mid = axis.centroids[run[len(run) // 2]]
    assert np.linalg.norm(mid - 0.5) < 0.1
    check_chains(axis, g)


@pytest.mark.parametrize("font", ["lora-latin-400-normal", "roboto-latin-400-normal", "courier-prime-latin-400-normal"])
def test_real_x_crosses_in_one_degree_four_junction(font):
    tri = _glyph_tri(font, "x")
    axis = ChordalAxis(tri)
    assert axis.prune_to(0, 4)
    g = axis.graph(0)
    assert merge_junctions(axis, g, 1)
    degs = sorted(n.degree for n in g.nodes)
    assert degs == [1, 1, 1, 1, 4]
    j = next(n for n in g.nodes if n.degree == 4)
    p = axis.centroids[j.triangles[len(j.triangles) // 2]]
    xs = tri.points[:, 0]
    u = (p[0] - xs.min()) / (xs.max() - xs.min())
    assert 0.3 < u < 0.7 and 0.2 < p[1] < 0.5  # the crossing is mid-x-height
    check_chains(axis, g)
