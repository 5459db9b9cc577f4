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
        k = int(np.flatnonzero(self.neighbors[t] == u)[0])
        return self.edge_points(t, k)


def winding_numbers(polys: list[np.ndarray], queries: np.ndarray) -> np.ndarray:
    """Winding number of every query point with respect to the closed polygons."""
    wn = np.zeros(len(queries), dtype=np.int64)
    qx = queries[:, 0][:, None]
    qy = queries[:, 1][:, None]
    for poly in polys:
        a = poly
        b = np.roll(poly, -1, axis=0)
        ax, ay, bx, by = a[:, 0][None], a[:, 1][None], b[:, 0][None], b[:, 1][None]
        cross = (bx - ax) * (qy - ay) - (qx - ax) * (by - ay)
        up = (ay <= qy) & (by > qy) & (cross > 0)
        down = (ay > qy) & (by <= qy) & (cross < 0)
        wn += up.sum(axis=1) - down.sum(axis=1)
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
    if len(np.unique(rounded, axis=0)) != len(pts):
        raise GlyphError("the outline has coincident points (contours touch)")
    segs = []
    for i, p in enumerate(polys):
        idx = np.arange(starts[i], starts[i + 1])
        segs.append(np.stack([idx, np.roll(idx, -1)], axis=1))
    segments = np.concatenate(segs)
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
