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

    def solve(self, delta: np.ndarray, targets: np.ndarray) -> np.ndarray:
        rhs = self.L.T @ (self.WL2 @ delta) + W_POSITION**2 * targets
        return np.stack([self.lu.solve(rhs[:, 0]), self.lu.solve(rhs[:, 1])], axis=1)


@lru_cache(maxsize=512)
def _solver(lay: Layout) -> _Solver:
    return _Solver(lay)


def _similarity(p0, p1, q0, q1) -> tuple[np.ndarray, np.ndarray]:
    """2×2 linear part M and translation t with M·p + t mapping p0→q0, p1→q1."""
    dp, dq = p1 - p0, q1 - q0
    lp = float(dp @ dp)
    if lp < 1e-12:
        return np.eye(2), q0 - p0
    a = float(dp @ dq) / lp
    b = float(dp[0] * dq[1] - dp[1] * dq[0]) / lp
    M = np.array([[a, -b], [b, a]])
    return M, q0 - M @ p0


def transfer(model: SkeletonModel, skin: np.ndarray, source: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Move ``skin`` (in the layout of ``model``) from skeleton ``source`` to ``target``."""
    lay = layout(model)
    if np.allclose(source, target):
        return skin.copy()
    targets = np.empty_like(skin)
    linear = np.empty((len(skin), 2, 2))
    for el, sl in lay.element_slices():
        if el.kind == "side":
            a, b = model.edges[el.edge]
            M, t = _similarity(source[a], source[b], target[a], target[b])
            targets[sl] = skin[sl] @ M.T + t
            linear[sl] = M
        else:
            targets[sl] = skin[sl] + (target[el.vertex] - source[el.vertex])
            linear[sl] = np.eye(2)
    solver = _solver(lay)
    delta = np.asarray(solver.L @ skin)
    delta = np.einsum("nij,nj->ni", linear, delta)
    return _keep_coincident(solver.solve(delta, targets), skin, lay.face_sizes())


def _keep_coincident(moved: np.ndarray, skin: np.ndarray, sizes, eps: float = 1e-9) -> np.ndarray:
    """Points that coincide in ``skin`` (an empty corner: all its samples on one spot) coincide in ``moved``.

    The least-squares stitch moves each of them a little differently (its
    neighbours differ), which spreads the spot into a cluster a hundredth of
    a sample apart whose tiny segments point every way: a glyph that looks
    clean but turns half as much again as its templates.  Each run of
    coincident points takes the run's mean.
    """
    out = moved.copy()
    start = 0
    for n in sizes:
        face = skin[start : start + n]
        same = np.linalg.norm(face - np.roll(face, 1, axis=0), axis=1) <= eps  # same as the previous point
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
