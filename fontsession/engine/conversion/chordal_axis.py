"""Chordal axis transform and its pruning (paper §5.1, steps 2–3; DESIGN §4.4).

The chordal axis of Prasad lives on the dual graph of the triangulation:
triangles with one, two and three inside neighbours are *terminal*, *sleeve*
and *junction* triangles; the axis runs through the midpoints of the chords
(internal edges) and meets at junction-triangle centres.

Pruning works on that dual graph directly.  A *branch* runs from a terminal
triangle to the first junction triangle; its *significance* is how far the
branch reaches out of the junction's disc, in units of the glyph's typical
half stroke width (area / perimeter) — not of the junction's own radius, or
the serifs of a fat face's hairlines would outrank its stems.  The least significant branch is
pruned first, until each connected component has as many stroke ends as the
skeleton model asks for.  Pruned triangles are not thrown away: they *hang* on
the triangle they were pruned into, so that the skin they carry (a serif, the
corner of a flat stroke end) later belongs to whatever owns that triangle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from fontsession.engine.conversion.triangulation import Triangulation

#: Branches shorter than this (significance) that share a junction are the
#: corners of one square stroke end (see :meth:`ChordalAxis.prune_to`).
FORK_SIGNIFICANCE = 3.0
#: With guided fork-first pruning, a lone stub whose guide bonus is below
#: this (no model stroke end expected near its tip) is pruned with the forks.
STUB_GUIDE = 1.0


@dataclass
class Branch:
    tip: int  # terminal triangle
    path: list[int]  # tip ... last sleeve before `end`
    end: int  # junction triangle (or the far terminal of a bare path)
    significance: float


@dataclass
class Chain:
    """A run of active triangles between two axis nodes (or a closed loop).

    ``triangles[0]`` lies in node ``a`` and ``triangles[-1]`` in node ``b``;
    chord ``j`` separates ``triangles[j]`` and ``triangles[j + 1]``.  A loop
    without nodes has ``a == b == -1`` and ``triangles[0] == triangles[-1]``.
    """

    a: int
    b: int
    triangles: list[int]

    @property
    def n_chords(self) -> int:
        return len(self.triangles) - 1


@dataclass
class Node:
    """A terminal or junction of the pruned axis (junctions may be merged)."""

    triangles: list[int]  # one triangle, or a merged junction's run
    degree: int
    kind: str  # "terminal" | "junction"


@dataclass
class AxisGraph:
    """The pruned chordal axis of one connected component of ink."""

    tri: Triangulation
    component: int
    members: np.ndarray  # triangle ids of the component
    nodes: list[Node] = field(default_factory=list)
    chains: list[Chain] = field(default_factory=list)
    pruned: list[float] = field(default_factory=list)  # significances, in pruning order


def max_distance(pts: np.ndarray, centre) -> float:
    """The largest distance from ``centre`` to a row of ``pts``.

    The same floating-point result as
    ``float(np.max(np.linalg.norm(pts - centre, axis=1)))`` (norm along an
    axis is the square root of the summed squares, and the square root is
    monotonic), without the overhead of ``np.linalg.norm``.
    """
    d = pts - centre
    return math.sqrt(float((d * d).sum(axis=1).max()))


class ChordalAxis:
    """Dual-graph state of a triangulation under pruning."""

    def __init__(self, tri: Triangulation):
        self.tri = tri
        m = len(tri.triangles)
        self.centroids = tri.centroids()
        self.adj: list[set[int]] = [{u for u in nb if u >= 0} for nb in tri.neighbors.tolist()]
        self.full_adj = [tuple(s) for s in self.adj]
        self.active = np.ones(m, dtype=bool)
        # Triangles hanging on each active triangle (its own id included).
        self.hang: list[list[int]] = [[t] for t in range(m)]
        # Typical half stroke width of the glyph: area / perimeter.
        p = tri.points[tri.triangles]
        a, b = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
        area = 0.5 * np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]).sum()
        ring = np.roll(np.arange(len(tri.points)), -1)
        for c in range(tri.n_contours):
            ring[tri.contour_start[c + 1] - 1] = tri.contour_start[c]
        perimeter = np.linalg.norm(tri.points[ring] - tri.points, axis=1).sum()
        self.stroke_radius = float(max(area / max(perimeter, 1e-9), 1e-6))
        # Half the local stroke width of every triangle (see :meth:`radius`).
        self._radii: list[float] = np.linalg.norm(p - self.centroids[:, None, :], axis=2).max(axis=1).tolist()
        component = [-1] * m
        n_components = 0
        adj = self.adj
        for t in range(m):
            if component[t] >= 0:
                continue
            stack = [t]
            component[t] = n_components
            while stack:
                x = stack.pop()
                for u in adj[x]:
                    if component[u] < 0:
                        component[u] = n_components
                        stack.append(u)
            n_components += 1
        self.component = np.array(component, dtype=np.int64).reshape(m)
        self.n_components = n_components
        # Triangle ids of every component, ascending.
        self._members: list[list[int]] = [[] for _ in range(n_components)]
        for t, c in enumerate(component):
            self._members[c].append(t)
        # Chords (inside edges) of every component.
        self._n_chords: list[int] = [sum(len(self.full_adj[t]) for t in ms) // 2 for ms in self._members]
        # Chord midpoints and lengths, computed once per triangulation and
        # shared by every snapshot (pruning does not move them).
        self._midpoints: dict[tuple[int, int], np.ndarray] = {}
        self._lengths: dict[tuple[int, int], float] = {}
        self.pruned: dict[int, list[float]] = {c: [] for c in range(self.n_components)}
        # Triangles a branch was pruned into -> the largest significance pruned there.
        self.former: dict[int, float] = {}
        self._branches: dict[int, Branch] = {}
        # Nothing pruned yet: every snapshot starts out with the same
        # branches, so those are walked once, into a dict they all share.
        self._pristine = True
        self._initial: dict[int, Branch] = {}

    def counters(self, component: int) -> int:
        """Independent cycles of a component's full dual graph: its counters."""
        return self._n_chords[component] - len(self._members[component]) + 1

    # -- geometry -----------------------------------------------------------

    def radius(self, t: int) -> float:
        """Half the local stroke width at triangle ``t``: the largest distance
        from its centroid to a corner."""
        return self._radii[t]

    def chord(self, t: int, u: int) -> tuple[int, int]:
        return self.tri.shared_edge(t, u)

    def chord_midpoint(self, t: int, u: int) -> np.ndarray:
        """Midpoint of the chord between ``t`` and ``u`` (a read-only array)."""
        got = self._midpoints.get((t, u))
        if got is None:
            i, j = self.chord(t, u)
            got = 0.5 * (self.tri.points[i] + self.tri.points[j])
            got.flags.writeable = False
            self._midpoints[t, u] = got
        return got

    def chord_length(self, t: int, u: int) -> float:
        got = self._lengths.get((t, u))
        if got is None:
            i, j = self.chord(t, u)
            got = self._lengths[t, u] = float(np.linalg.norm(self.tri.points[i] - self.tri.points[j]))
        return got

    def hanging_points(self, triangles: list[int]) -> np.ndarray:
        hang = self.hang
        ids = [h for t in triangles for h in hang[t]]
        return self.tri.points[self.tri.triangles[ids].ravel()]

    # -- branches and pruning ------------------------------------------------

    def degree(self, t: int) -> int:
        return len(self.adj[t])

    def terminals(self, component: int) -> list[int]:
        # Pruned triangles have no neighbours left, so every triangle of
        # degree one is active.
        adj = self.adj
        return [t for t in self._members[component] if len(adj[t]) == 1]

    def _walk_branch(self, tip: int) -> Branch:
        path = [tip]
        prev, cur = tip, next(iter(self.adj[tip]))
        while len(self.adj[cur]) == 2:
            path.append(cur)
            a, b = self.adj[cur]
            prev, cur = cur, (b if a == prev else a)
        end = cur
        centre = self.centroids[end]
        extent = max_distance(self.hanging_points(path), centre)
        sig = (extent - self.radius(end)) / self.stroke_radius
        if len(self.adj[end]) == 1:  # a bare path: both ends are terminals
            sig = np.inf
        return Branch(tip, path, end, sig)

    def branches(self, component: int) -> list[Branch]:
        out = []
        for tip in self.terminals(component):
            b = self._branches.get(tip)
            if b is None:
                if self._pristine:
                    b = self._initial.get(tip)
                    if b is None:
                        b = self._initial[tip] = self._walk_branch(tip)
                else:
                    b = self._walk_branch(tip)
                self._branches[tip] = b
            out.append(b)
        return out

    def prune(self, branch: Branch) -> None:
        self._pristine = False
        end = branch.end
        for t in branch.path:
            self.active[t] = False
            self.hang[end].extend(self.hang[t])
            self.hang[t] = []
        last = branch.path[-1]
        self.adj[end].discard(last)
        for t in branch.path:
            self.adj[t] = set()
        self.pruned[int(self.component[end])].append(branch.significance)
        self.former[end] = max(self.former.get(end, 0.0), branch.significance)
        # Branches that ended at `end` now run through it: walk them again.
        path = set(branch.path)
        for tip in [k for k, b in self._branches.items() if b.end == end or b.tip in path]:
            del self._branches[tip]

    def prune_to(self, component: int, n_terminals: int, keep=None, forks_first: bool = False) -> bool:
        """Prune least-significant branches until ``n_terminals`` remain.

        ``keep(branch) -> float`` optionally adds to a branch's significance
        (a model's guess of where its stroke ends are).  With ``forks_first``
        the two corners of one square stroke end (a *fork*: two short
        branches into one junction) are pruned to one before any lone
        branch, however short: a lone stub is a stroke end of its own (the
        top of an ``n`` stem that runs straight into its arch) — unless
        ``keep`` says no stroke end is expected near it (:data:`STUB_GUIDE`).  Returns
        False when the component has fewer stroke ends than asked.
        """
        while True:
            bs = self.branches(component)
            if len(bs) <= n_terminals:
                return len(bs) == n_terminals or (n_terminals == 0 and len(bs) == 0)
            candidates = [b for b in bs if np.isfinite(b.significance)]
            if not candidates:
                return False
            bonus = keep or (lambda b: 0.0)
            if forks_first:
                first = self.fork_branches(candidates)
                if keep is not None:
                    # Lone stubs no model stroke end is expected near (the
                    # outer corner of a square turn) go with the forks.
                    first += [
                        b
                        for b in candidates
                        if b not in first and b.significance < FORK_SIGNIFICANCE and keep(b) < STUB_GUIDE
                    ]
                if first:
                    candidates = first
            self.prune(min(candidates, key=lambda b: b.significance + bonus(b)))

    def fork_branches(self, branches: list[Branch]) -> list[Branch]:
        """Branches sharing their junction with another short branch (the corners of a square end)."""
        by_end: dict[int, list[Branch]] = {}
        for b in branches:
            if b.significance < FORK_SIGNIFICANCE:
                by_end.setdefault(b.end, []).append(b)
        return [b for end, group in by_end.items() if len(group) >= 2 and len(self.adj[end]) == 3 for b in group]

    def snapshot(self) -> ChordalAxis:
        other = object.__new__(ChordalAxis)
        other.tri = self.tri
        other.centroids = self.centroids
        other.full_adj = self.full_adj
        other.stroke_radius = self.stroke_radius
        other.component = self.component
        other.n_components = self.n_components
        other._radii = self._radii
        other._members = self._members
        other._n_chords = self._n_chords
        other._midpoints = self._midpoints
        other._lengths = self._lengths
        other.adj = [set(s) for s in self.adj]
        other.active = self.active.copy()
        other.hang = [list(h) for h in self.hang]
        other.pruned = {c: list(v) for c, v in self.pruned.items()}
        other.former = dict(self.former)
        other._branches = dict(self._branches)
        other._pristine = self._pristine
        other._initial = self._initial
        return other

    # -- the reduced graph ----------------------------------------------------

    def graph(self, component: int) -> AxisGraph:
        """Nodes (degree ≠ 2) and the chains between them, for one component."""
        members = np.flatnonzero(self.active & (self.component == component))
        g = AxisGraph(self.tri, component, members, pruned=list(self.pruned[component]))
        node_of: dict[int, int] = {}
        for t in members:
            d = len(self.adj[t])
            if d != 2:
                node_of[int(t)] = len(g.nodes)
                g.nodes.append(Node([int(t)], d, "terminal" if d == 1 else "junction"))
        if not g.nodes:
            # A loop without ends or junctions (O, o, 0): one closed chain.
            start = int(members[0])
            loop = [start]
            prev, cur = start, next(iter(self.adj[start]))
            while cur != start:
                loop.append(cur)
                a, b = self.adj[cur]
                prev, cur = cur, (b if a == prev else a)
            loop.append(start)
            g.chains.append(Chain(-1, -1, loop))
            return g
        seen: set[tuple[int, int]] = set()
        for t, n in node_of.items():
            for first in self.adj[t]:
                if (t, first) in seen:
                    continue
                run = [t]
                prev, cur = t, first
                while cur not in node_of:
                    run.append(cur)
                    a, b = self.adj[cur]
                    prev, cur = cur, (b if a == prev else a)
                run.append(cur)
                seen.add((t, first))
                seen.add((cur, prev))
                g.chains.append(Chain(n, node_of[cur], run))
        return g


def merge_junctions(axis: ChordalAxis, g: AxisGraph, n_merges: int) -> bool:
    """Merge pairs of degree-3 junctions joined by a short chain into degree 4.

    The chordal axis of a crossing (``x``, ``t``, ``K``) has two degree-3
    junctions a short distance apart; a model that asks for a degree-4
    junction gets the pair with the shortest connecting chain (relative to
    the local stroke width) merged, ``n_merges`` times.
    """
    for _ in range(n_merges):
        best = None
        for ci, ch in enumerate(g.chains):
            if ch.a < 0 or ch.a == ch.b:
                continue
            na, nb = g.nodes[ch.a], g.nodes[ch.b]
            if na.degree != 3 or nb.degree != 3 or na.kind != "junction" or nb.kind != "junction":
                continue
            pts = axis.centroids[ch.triangles]
            length = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
            r = 0.5 * (axis.radius(ch.triangles[0]) + axis.radius(ch.triangles[-1]))
            score = length / max(r, 1e-9)
            if best is None or score < best[0]:
                best = (score, ci)
        if best is None:
            return False
        ci = best[1]
        ch = g.chains.pop(ci)
        keep, gone = ch.a, ch.b
        merged = g.nodes[keep]
        merged.triangles = list(ch.triangles)
        merged.degree = 4
        g.nodes[gone] = Node([], 0, "merged")
        for other in g.chains:
            if other.a == gone:
                other.a = keep
            if other.b == gone:
                other.b = keep
    # Drop the emptied nodes, renumbering chains.
    remap = {}
    nodes = []
    for i, n in enumerate(g.nodes):
        if n.kind != "merged":
            remap[i] = len(nodes)
            nodes.append(n)
    g.nodes = nodes
    for ch in g.chains:
        ch.a, ch.b = remap[ch.a], remap[ch.b]
    return True
