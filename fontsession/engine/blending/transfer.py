"""Feature-preserving skin transfer (paper §5.1, eq. 3; DESIGN §2.4).

A skin blended with the style weights ΩS comes with its own skeleton (the
skeleton blended with the same weights).  To put it onto the skeleton
blended with ΩT:

* every *main feature* (the skin of a vertex corner: serifs, joints,
  terminals) moves with its vertex — translated, never scaled or rotated,
  so serifs keep their shape;
* every *internal feature* (a side of an edge) follows its edge: the
  similarity that maps the edge's two end vertices onto their new places;
* a Laplacian least-squares solve stitches the pieces:

      [ WL·L ]          [ WL·δ  ]
      [ WP   ] · V'  =  [ WP·V* ]

  with V* the per-feature targets, WP = 1, WL from 1 in the middle of a main
  feature to 10 inside an internal feature, and δ the original Laplacian
  coordinates carried along by each feature's own linear part (so a rotated
  stroke keeps its outline's detail rotated with it — the uniform Laplacian
  alone is not rotation-aware).

The normal matrix depends only on the layout of the (character, variant), so
it is factorised once per layout and reused for every glyph and revision.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from fontsession.engine.conversion.correspondence import Layout, layout, loop_neighbours
from fontsession.engine.conversion.skeleton_model import SkeletonModel

W_MAIN = 1.0
W_INTERNAL = 10.0
W_POSITION = 1.0


def laplacian_weights(lay: Layout) -> np.ndarray:
    """WL per skin point: 1 at the middle of a main feature, rising to 10 inside an internal one."""
    out = []
    for face in lay.faces:
        for el in face:
            if el.kind == "side":
                out.append(np.full(el.count, W_INTERNAL))
            else:
                t = (np.arange(el.count) + 0.5) / el.count
                ramp = np.abs(2.0 * t - 1.0)  # 0 at the middle, 1 at the ends
                out.append(W_MAIN + (W_INTERNAL - W_MAIN) * ramp**2)
    return np.concatenate(out)


class _Solver:
    """Factorised normal equations of eq. 3 for one layout."""

    def __init__(self, lay: Layout):
        import scipy.sparse as sp  # scipy is imported when first used, not with the package
        from scipy.sparse.linalg import splu

        self.layout = lay
        prev, nxt = loop_neighbours(tuple(lay.face_sizes()))
        n = len(prev)
        i = np.arange(n)
        # L: row i is  v_i -> ½(v_prev + v_next) − v_i  (the uniform Laplacian of each loop)
        self.L = sp.csr_matrix(
            (
                np.concatenate([-np.ones(n), np.full(n, 0.5), np.full(n, 0.5)]),
                (np.tile(i, 3), np.concatenate([i, nxt, prev])),
            ),
            shape=(n, n),
        )
        wl2 = laplacian_weights(lay) ** 2
        self.WL2 = sp.diags(wl2)
        # Lᵀ·WL²·L + W_P²·I, entry by entry: row i of L (−1 at i, ½ at its neighbours) adds
        # wl²_i times the outer product of that row with itself
        cols = [i, prev, nxt]
        vals = [-1.0, 0.5, 0.5]
        rows_, cols_, data = [i], [i], [np.full(n, W_POSITION**2)]
        for a, va in zip(cols, vals):
            for b, vb in zip(cols, vals):
                rows_.append(a)
                cols_.append(b)
                data.append(va * vb * wl2)
        A = sp.csc_matrix((np.concatenate(data), (np.concatenate(rows_), np.concatenate(cols_))), shape=(n, n))
        self.lu = splu(A)
        self.Lt = self.L.T.tocsr()  # transposed once, not at every solve
        # which points are sides (and of which side element, which edge), which corners (of
        # which vertex): the per-feature transforms of eq. 3 for all elements at once
        side_el, side_pt, side_edge, corner_pt, corner_vertex = [], [], [], [], []
        for el, sl in lay.element_slices():
            pts = np.arange(sl.start, sl.stop)
            if el.kind == "side":
                side_pt.append(pts)
                side_el.append(np.full(len(pts), len(side_edge)))
                side_edge.append(el.edge)
            else:
                corner_pt.append(pts)
                corner_vertex.append(np.full(len(pts), el.vertex))
        cat = lambda parts: np.concatenate(parts) if parts else np.zeros(0, dtype=np.int64)  # noqa: E731
        self.side_pt, self.side_el, self.side_edge = cat(side_pt), cat(side_el), np.asarray(side_edge, dtype=np.int64)
        self.corner_pt, self.corner_vertex = cat(corner_pt), cat(corner_vertex)
        self.prev = prev

    def solve(self, delta: np.ndarray, targets: np.ndarray) -> np.ndarray:
        rhs = self.Lt @ (self.WL2 @ delta) + W_POSITION**2 * targets
        return np.stack([self.lu.solve(rhs[:, 0]), self.lu.solve(rhs[:, 1])], axis=1)


@lru_cache(maxsize=512)
def _solver(lay: Layout) -> _Solver:
    return _Solver(lay)


def _similarities(p0, p1, q0, q1) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per row of the (k, 2) arrays: the similarity ``p ↦ M·p + t`` mapping p0→q0 and p1→q1,
    as ``M = [[a, −b], [b, a]]`` and ``t = (tx, ty)``; a translation where p0 and p1 coincide."""
    dp, dq = p1 - p0, q1 - q0
    lp = dp[:, 0] * dp[:, 0] + dp[:, 1] * dp[:, 1]
    still = lp < 1e-12
    lp = np.where(still, 1.0, lp)
    a = np.where(still, 1.0, (dp[:, 0] * dq[:, 0] + dp[:, 1] * dq[:, 1]) / lp)
    b = np.where(still, 0.0, (dp[:, 0] * dq[:, 1] - dp[:, 1] * dq[:, 0]) / lp)
    tx = q0[:, 0] - (a * p0[:, 0] - b * p0[:, 1])
    ty = q0[:, 1] - (b * p0[:, 0] + a * p0[:, 1])
    return a, b, tx, ty


def transfer(model: SkeletonModel, skin: np.ndarray, source: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Move ``skin`` (in the layout of ``model``) from skeleton ``source`` to ``target``."""
    lay = layout(model)
    if (np.abs(source - target) <= 1e-8 + 1e-5 * np.abs(target)).all():  # np.allclose, without its overhead
        return skin.copy()
    solver = _solver(lay)
    # every side's edge: its ends on the source skeleton and on the target
    ends = np.asarray(model.edges, dtype=np.int64).reshape(-1, 2)[solver.side_edge]
    p0, p1, q0, q1 = source[ends[:, 0]], source[ends[:, 1]], target[ends[:, 0]], target[ends[:, 1]]
    a, b, tx, ty = (x[solver.side_el] for x in _similarities(p0, p1, q0, q1))  # per side point
    targets = np.empty_like(skin)
    sx, sy = skin[solver.side_pt, 0], skin[solver.side_pt, 1]
    targets[solver.side_pt, 0] = a * sx - b * sy + tx
    targets[solver.side_pt, 1] = b * sx + a * sy + ty
    v = solver.corner_vertex
    targets[solver.corner_pt] = skin[solver.corner_pt] + (target[v] - source[v])
    # the Laplacian coordinates carried along by each feature's own linear part (corners: none)
    delta = np.asarray(solver.L @ skin)
    dx, dy = delta[solver.side_pt, 0], delta[solver.side_pt, 1]
    delta[solver.side_pt, 0] = a * dx - b * dy
    delta[solver.side_pt, 1] = b * dx + a * dy
    return _keep_coincident(solver.solve(delta, targets), skin, lay.face_sizes(), solver.prev)


def _keep_coincident(moved: np.ndarray, skin: np.ndarray, sizes, prev=None, eps: float = 1e-9) -> np.ndarray:
    """Points that coincide in ``skin`` (an empty corner: all its samples on one spot) coincide in ``moved``.

    The least-squares stitch moves each of them a little differently (its
    neighbours differ), which spreads the spot into a cluster a hundredth of
    a sample apart whose tiny segments point every way: a glyph that looks
    clean but turns half as much again as its templates.  Each run of
    coincident points takes the run's mean.
    """
    out = moved.copy()
    if prev is None:
        prev = loop_neighbours(tuple(sizes))[0]
    # each point the same as the previous one of its face?
    every_same = np.linalg.norm(skin - skin[prev], axis=1) <= eps
    if not every_same.any():
        return out
    start = 0
    for n in sizes:
        same = every_same[start : start + n]
        if same.any() and not same.all():
            first = int(np.argmin(same))  # a run starts here; roll so no run wraps
            order = (np.arange(n) + first) % n
            run = np.cumsum(~same[order]) - 1
            counts = np.bincount(run)
            if (counts > 1).any():
                pts = moved[start + order]
                means = np.stack([np.bincount(run, pts[:, k]) for k in range(2)], axis=1) / counts[:, None]
                out[start + order] = means[run]
        start += n
    return out
