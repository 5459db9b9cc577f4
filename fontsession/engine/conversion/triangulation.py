"""Constrained Delaunay triangulation of a glyph's outline (paper §5.1, step 1).

The outline arrives as closed polygons in cap-height units, outer contours
counter-clockwise and holes clockwise.  We triangulate with ``triangle`` using
``'pY'`` — the outline samples are kept exactly, no Steiner points are added —
and keep the triangles whose centroid has a non-zero winding number, which
handles holes without hole markers (DESIGN.md §7).

Every vertex of the result is an outline sample, so every internal edge of the
triangulation is a *chord* between two boundary points: the chordal axis and
the skin–skeleton correspondence are both built on those chords.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import triangle

from fontsession.errors import GlyphError


@dataclass(frozen=True)
class Triangulation:
    """Inside triangles of an outline, with their dual-graph adjacency.

    Attributes:
        points: (n, 2) outline samples, contour after contour.
        contour_start: (c + 1,) offsets: contour ``i`` owns points
            ``contour_start[i]:contour_start[i + 1]``, in outline order.
        triangles: (m, 3) point indices of the inside triangles, CCW.
        neighbors: (m, 3) inside neighbour across the edge opposite corner
            ``k`` (``-1`` where that edge is on the outline).
    """

    points: np.ndarray
    contour_start: np.ndarray
    triangles: np.ndarray
    neighbors: np.ndarray

    @property
    def n_contours(self) -> int:
        return len(self.contour_start) - 1

    def degree(self) -> np.ndarray:
        """Number of inside neighbours of every triangle (0–3)."""
        return (self.neighbors >= 0).sum(axis=1)

    def centroids(self) -> np.ndarray:
        return self.points[self.triangles].mean(axis=1)

    def area(self) -> float:
        p = self.points[self.triangles]
        a = p[:, 1] - p[:, 0]
        b = p[:, 2] - p[:, 0]
        return float(0.5 * np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]).sum())

    def edge_points(self, t: int, k: int) -> tuple[int, int]:
        """Point indices of the edge of triangle ``t`` opposite its corner ``k``."""
        tri = self.triangles[t]
        return int(tri[(k + 1) % 3]), int(tri[(k + 2) % 3])

    def shared_edge(self, t: int, u: int) -> tuple[int, int]:
        """The chord between neighbouring triangles ``t`` and ``u``."""
        nb, tri = self._lists
        try:
            k = nb[t].index(u)  # the first corner whose neighbour is u
        except ValueError:
            k = int(np.flatnonzero(self.neighbors[t] == u)[0])  # raises as it always has
        corners = tri[t]
        return corners[(k + 1) % 3], corners[(k + 2) % 3]

    @cached_property
    def _lists(self) -> tuple[list[list[int]], list[list[int]]]:
        """``neighbors`` and ``triangles`` as nested lists, for lookups of one
        triangle at a time (the chordal axis asks for chords many times over)."""
        return self.neighbors.tolist(), self.triangles.tolist()


def winding_numbers(polys: list[np.ndarray], queries: np.ndarray) -> np.ndarray:
    """Winding number of every query point with respect to the closed polygons.

    An edge ``a -> b`` counts +1 for a query it passes upward on the right
    (``ay <= qy < by``, query left of the edge) and -1 downward on the left;
    only the queries whose y lies in an edge's y range can count for it, so
    those (edge, query) pairs are found by sorting the queries by y and only
    they are tested (the same test as over all pairs, so the same numbers).
    """
    n_q = len(queries)
    wn = np.zeros(n_q, dtype=np.int64)
    if n_q == 0 or not polys:
        return wn
    a = np.concatenate(polys)
    b = np.concatenate([np.roll(p, -1, axis=0) for p in polys])
    ax, ay, bx, by = a[:, 0], a[:, 1], b[:, 0], b[:, 1]
    qx, qy = queries[:, 0], queries[:, 1]
    order = np.argsort(qy, kind="stable")
    sorted_y = qy[order]
    # Queries with min(ay, by) <= qy < max(ay, by), as runs of `order`.
    lo = np.searchsorted(sorted_y, np.minimum(ay, by), side="left")
    hi = np.searchsorted(sorted_y, np.maximum(ay, by), side="left")
    count = np.maximum(hi - lo, 0)
    total = int(count.sum())
    if total == 0:
        return wn
    e = np.repeat(np.arange(len(a)), count)
    first = np.cumsum(count) - count
    q = order[np.repeat(lo - first, count) + np.arange(total)]
    eax, eay, ebx, eby = ax[e], ay[e], bx[e], by[e]
    px, py = qx[q], qy[q]
    cross = (ebx - eax) * (py - eay) - (px - eax) * (eby - eay)
    up = (eay <= py) & (eby > py) & (cross > 0)
    down = (eay > py) & (eby <= py) & (cross < 0)
    wn += np.bincount(q[up], minlength=n_q) - np.bincount(q[down], minlength=n_q)
    return wn


def triangulate(polys: list[np.ndarray]) -> Triangulation:
    """Triangulate closed polygons (no repeated closing point, cleaned).

    Raises :class:`GlyphError` for input ``triangle`` must never see:
    non-finite coordinates, duplicated points, contours of < 3 points.
    """
    polys = [np.asarray(p, dtype=np.float64) for p in polys]
    if not polys:
        raise GlyphError("the outline has no contours")
    starts = np.cumsum([0] + [len(p) for p in polys])
    pts = np.concatenate(polys)
    if not np.all(np.isfinite(pts)):
        raise GlyphError("the outline has non-finite coordinates")
    if any(len(p) < 3 for p in polys):
        raise GlyphError("the outline has a contour of fewer than 3 points")
    rounded = np.round(pts, 9)
    # Two equal rows (after rounding) are neighbours once the rows are sorted.
    rows = rounded[np.lexsort((rounded[:, 1], rounded[:, 0]))]
    if np.any((rows[1:] == rows[:-1]).all(axis=1)):
        raise GlyphError("the outline has coincident points (contours touch)")
    # Segment i runs from point i to the next point of its contour.
    nxt = np.arange(1, len(pts) + 1)
    nxt[starts[1:] - 1] = starts[:-1]
    segments = np.stack([np.arange(len(pts)), nxt], axis=1)
    result = triangle.triangulate({"vertices": pts, "segments": segments}, "pYnQ")
    if len(result.get("vertices", ())) != len(pts):
        raise GlyphError("the outline crosses itself")
    tris = result["triangles"]
    nbrs = result["neighbors"]
    inside = winding_numbers(polys, pts[tris].mean(axis=1)) != 0
    # Renumber: keep inside triangles, neighbours outside become -1.
    new_index = np.full(len(tris), -1, dtype=np.int64)
    new_index[inside] = np.arange(int(inside.sum()))
    nb = nbrs[inside]
    nb = np.where(nb >= 0, new_index[np.maximum(nb, 0)], -1)
    return Triangulation(pts, starts, tris[inside].astype(np.int64), nb.astype(np.int64))
