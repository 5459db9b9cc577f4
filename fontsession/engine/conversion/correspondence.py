"""Skin–skeleton correspondence, its validation, and the fixed point layout.

(paper §4.2, §5.1 "Skin–Skeleton Correspondence"; DESIGN §4.3)

Every triangle of the glyph gets an *owner*: a skeleton vertex (main feature)
or a skeleton edge (internal feature).  The fit gives each vertex a run of
triangles bounded by chords; flood-filling the dual graph from those seeds,
never across a bounding chord, hands every other triangle — pruned serifs and
spurs included — to the region it hangs on.  Each outline segment takes the
owner of its one triangle.

The model's planar embedding predicts, for every contour, the cyclic order in
which the owners must appear: walking a contour with the ink on the left,
each *dart* (a vertex ``v`` and an edge ``e`` leaving it) contributes the
corner of ``v`` before ``e`` and then the side of ``e``; at the far end the
walk turns to the next edge counter-clockwise.  A conversion is *compatible*
when every contour reproduces exactly one face of the model in that order
(a junction corner may be empty: strokes meeting in a sharp crotch).

Compatible skins are resampled into a layout fixed per (character, variant):
faces in model order, and in every face a fixed number of points per corner
and per side, so that any two compatible models blend point by point.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from fontsession.engine.conversion.fitting import Fit, FitError
from fontsession.engine.conversion.skeleton_model import SkeletonModel, rotation
from fontsession.engine.conversion.triangulation import Triangulation

#: Points per element of the layout.
N_CAP = 24  # corner of a terminal: the stroke end with its serif
N_CORNER = 12  # corner of a junction or a corner vertex
N_SIDE = 40  # one side of an edge
N_DOT = 48  # an isolated dot


@dataclass(frozen=True)
class Element:
    """One stretch of skin in the layout."""

    kind: str  # "corner" | "side" | "dot"
    vertex: int  # the vertex a corner belongs to, or the dart's start
    edge: int  # the dart's edge (-1 for dots)
    forward: bool  # dart runs along the edge's direction
    count: int  # resampled points


@dataclass(frozen=True)
class Layout:
    """The fixed point layout of one (character, variant)."""

    faces: tuple[tuple[Element, ...], ...]

    @property
    def size(self) -> int:
        return sum(el.count for f in self.faces for el in f)

    def face_sizes(self) -> list[int]:
        return [sum(el.count for el in f) for f in self.faces]

    def element_slices(self) -> list[tuple[Element, slice]]:
        out, i = [], 0
        for f in self.faces:
            for el in f:
                out.append((el, slice(i, i + el.count)))
                i += el.count
        return out


# Keyed by the model's whole definition, not its name: two models called
# "A/default" with different graphs have different layouts.
_LAYOUTS: dict[tuple, Layout] = {}


def layout(model: SkeletonModel) -> Layout:
    """Faces of the model's embedding (rotation from its priors), as elements."""
    key = (model.char, model.variant, model.vertices, model.edges)
    cached = _LAYOUTS.get(key)
    if cached is not None:
        return cached
    rot = {v: rotation(model, v) for v in range(len(model.vertices))}
    darts = []
    for e, (a, b) in enumerate(model.edges):
        darts.append((a, e))
        darts.append((b, e))
    seen: set[tuple[int, int]] = set()
    faces = []
    for v, vert in enumerate(model.vertices):
        if vert.kind == "dot":
            faces.append((Element("dot", v, -1, True, N_DOT),))
    for d in darts:
        if d in seen:
            continue
        face = []
        cur = d
        while cur not in seen:
            seen.add(cur)
            v, e = cur
            a, b = model.edges[e]
            w = b if v == a else a
            n_corner = N_CAP if model.degree(v) == 1 else N_CORNER
            face.append(Element("corner", v, e, v == a, n_corner))
            face.append(Element("side", v, e, v == a, N_SIDE))
            r = rot[w]
            nxt = r[(r.index(e) + 1) % len(r)]
            cur = (w, nxt)
        faces.append(tuple(face))
    out = Layout(tuple(faces))
    _LAYOUTS[key] = out
    return out


# -- labels ----------------------------------------------------------------------


def label_triangles(tri: Triangulation, adjacency, fit: Fit) -> np.ndarray:
    """Owner of every triangle: vertex ``v`` as ``v``, edge ``e`` as ``V + e``."""
    model = fit.model
    V = len(model.vertices)
    m = len(tri.triangles)
    labels = np.full(m, -1, dtype=np.int64)
    blocked: set[tuple[int, int]] = set()
    seeds: list[tuple[int, int]] = []
    for v, tris in enumerate(fit.vertex_triangles):
        for t in tris:
            seeds.append((t, v))
    for e, run in fit.runs.items():
        tris = run.triangles
        n = len(tris) - 1
        ja = run.k_start  # chord between tris[ja-1] and tris[ja]... see below
        jb = n - run.k_end
        # the start vertex owns tris[0 .. ka], the end vertex tris[n-kb .. n]
        blocked.add((tris[ja], tris[ja + 1]))
        blocked.add((tris[ja + 1], tris[ja]))
        blocked.add((tris[jb - 1], tris[jb]))
        blocked.add((tris[jb], tris[jb - 1]))
        for t in tris[ja + 1 : jb]:
            seeds.append((t, V + e))
        a, b = model.edges[e]
        for t in tris[: ja + 1]:
            seeds.append((t, a))
        for t in tris[jb:]:
            seeds.append((t, b))
    # A plain list while flooding (numpy element access is slow); claiming a
    # triangle that already has another owner is an overlap.
    owner = labels.tolist()
    queue: deque[int] = deque()

    def overlap(a: int, b: int) -> FitError:
        return FitError(f"the regions of {_owner_name(model, a)} and {_owner_name(model, b)} overlap")

    for t, lab in seeds:
        cur = owner[t]
        if cur == -1:
            owner[t] = lab
            queue.append(t)
        elif cur != lab:
            raise overlap(cur, lab)
    while queue:
        t = queue.popleft()
        lab = owner[t]
        for u in adjacency[t]:
            if (t, u) not in blocked:
                cur = owner[u]
                if cur == -1:
                    owner[u] = lab
                    queue.append(u)
                elif cur != lab:
                    raise overlap(cur, lab)
    labels = np.array(owner, dtype=np.int64).reshape(m)
    if np.any(labels < 0):
        raise FitError("part of the glyph belongs to no skeleton element")
    return labels


def _owner_name(model: SkeletonModel, lab: int) -> str:
    V = len(model.vertices)
    if lab < V:
        return model.vertices[lab].name
    a, b = model.edges[lab - V]
    return f"{model.vertices[a].name}–{model.vertices[b].name}"


def segment_labels(tri: Triangulation, labels: np.ndarray) -> np.ndarray:
    """Owner of every outline segment (segment ``i`` runs from point i to its successor)."""
    n = len(tri.points)
    seg = np.full(n, -1, dtype=np.int64)
    starts = tri.contour_start
    nxt = np.arange(1, n + 1)
    for c in range(len(starts) - 1):
        nxt[starts[c + 1] - 1] = starts[c]
    # Every outline edge of a triangle (no inside neighbour across it), in
    # triangle order: edge k runs between corners k + 1 and k + 2.
    t, k = np.nonzero(tri.neighbors < 0)
    i = tri.triangles[t, (k + 1) % 3]
    j = tri.triangles[t, (k + 2) % 3]
    forward = nxt[i] == j
    backward = ~forward & (nxt[j] == i)
    if not np.all(forward | backward):
        raise FitError("the outline's contours are not oriented consistently")
    seg[np.where(forward, i, j)] = labels[t]
    if np.any(seg < 0):
        raise FitError("an outline segment has no triangle")
    return seg


# -- matching contours to faces --------------------------------------------------------


@dataclass(frozen=True)
class Stretch:
    """Where an element of the layout lies on the outline."""

    contour: int
    start: int  # point index (global) where the stretch starts
    end: int  # point index where it ends (== start for an empty corner)


def _runs(seg: np.ndarray, lo: int, hi: int) -> list[tuple[int, int, int]]:
    """Cyclic runs of equal labels on one contour: (label, first point, end point)."""
    labs = seg[lo:hi]
    n = hi - lo
    change = np.flatnonzero(labs != np.roll(labs, 1))
    if len(change) == 0:
        return [(int(labs[0]), lo, lo)]  # whole contour, one owner
    runs = []
    for i, s in enumerate(change):
        e = change[(i + 1) % len(change)]
        runs.append((int(labs[s]), lo + int(s), lo + int(e % n)))
    return runs


def match_faces(
    tri: Triangulation, seg: np.ndarray, model: SkeletonModel, lenient: bool = False
) -> dict[tuple[int, int], Stretch]:
    """Map every layout element (face, position) to its stretch of outline.

    Raises FitError naming the first contour whose owners are out of order.
    ``lenient`` lets a stroke from a terminal have no outline on either side
    (a stub: the terminal sits on its junction).
    """
    lay = layout(model)
    V = len(model.vertices)
    starts = tri.contour_start
    n_contours = len(starts) - 1
    if n_contours != len(lay.faces):
        raise FitError(f"the glyph has {n_contours} contours, the model {len(lay.faces)}")
    out: dict[tuple[int, int], Stretch] = {}
    used_faces: set[int] = set()
    for c in range(n_contours):
        runs = _runs(seg, int(starts[c]), int(starts[c + 1]))
        found = None
        for fi, face in enumerate(lay.faces):
            if fi in used_faces:
                continue
            got = _align(runs, face, V)
            if got is not None:
                found = (fi, got)
                break
        if found is None:
            names = " ".join(_owner_name(model, r[0]) for r in runs)
            raise FitError(f"contour {c} visits {names}: not in the order of the model")
        fi, stretches = found
        used_faces.add(fi)
        for pos, (s, e) in stretches.items():
            out[(fi, pos)] = Stretch(c, s, e)
    sides: dict[int, int] = {}
    for (fi, pos), st in out.items():
        el = lay.faces[fi][pos]
        if el.kind == "side":
            sides[el.edge] = sides.get(el.edge, 0) + (st.start != st.end)
    for e, n in sides.items():
        if n == 0 and not (
            lenient and "terminal" in (model.vertices[model.edges[e][0]].kind, model.vertices[model.edges[e][1]].kind)
        ):
            raise FitError(f"the stroke {_owner_name(model, V + e)} has no outline on either side")
    return out


def _align(runs, face, V) -> dict[int, tuple[int, int]] | None:
    """Align a contour's runs with a face's elements.

    Every run must match the next element of the face, in order.  An element
    with no run is *empty* — a sharp crotch at a junction, or the inner side
    of a stroke so short that its two ends meet — and sits at one point.
    Terminal caps are never empty.  Of all alignments, the one with the
    fewest empty elements wins.
    """
    labs = [el.edge + V if el.kind == "side" else el.vertex for el in face]
    if len(face) == 1 and face[0].kind == "dot":
        if len(runs) == 1 and runs[0][0] == labs[0]:
            return {0: (runs[0][1], runs[0][2])}
        return None
    k0 = next((i for i, r in enumerate(runs) if r[0] >= V), None)
    if k0 is None:
        return None
    runs = runs[k0:] + runs[:k0]
    nf = len(face)
    best = None
    for p in range(nf):
        if labs[p] != runs[0][0]:
            continue
        i = 0
        got: dict[int, tuple[int, int]] = {}
        empties = 0
        for q in range(nf):
            fpos = (p + q) % nf
            el = face[fpos]
            if i < len(runs) and runs[i][0] == labs[fpos]:
                got[fpos] = (runs[i][1], runs[i][2])
                i += 1
            elif el.count != N_CAP:
                at = runs[i][1] if i < len(runs) else runs[0][1]
                got[fpos] = (at, at)
                empties += 1
            else:
                break
        else:
            if i == len(runs) and (best is None or empties < best[0]):
                best = (empties, got)
    return None if best is None else best[1]


# -- resampling into the layout ----------------------------------------------------------


def _stretch_polyline(tri: Triangulation, st: Stretch) -> np.ndarray:
    lo, hi = int(tri.contour_start[st.contour]), int(tri.contour_start[st.contour + 1])
    n = hi - lo
    s, e = st.start - lo, st.end - lo
    if s == e:
        return tri.points[[st.start]]
    length = (e - s) % n
    idx = lo + (s + np.arange(length + 1)) % n
    return tri.points[idx]


def _resample_open(poly: np.ndarray, count: int) -> np.ndarray:
    """``count`` points at arc-length fractions k/count, k = 0..count-1."""
    if len(poly) == 1:
        return np.repeat(poly, count, axis=0)
    step = poly[1:] - poly[:-1]
    s = np.empty(len(poly))
    s[0] = 0.0
    np.cumsum(np.sqrt((step * step).sum(axis=1)), out=s[1:])  # arc length (np.linalg.norm's arithmetic)
    if s[-1] <= 0:
        return np.repeat(poly[:1], count, axis=0)
    t = np.arange(count) / count * s[-1]
    out = np.empty((count, 2))
    out[:, 0] = np.interp(t, s, poly[:, 0])
    out[:, 1] = np.interp(t, s, poly[:, 1])
    return out


def _resample_closed(poly: np.ndarray, count: int) -> np.ndarray:
    start = int(np.lexsort((poly[:, 0], poly[:, 1]))[0])  # lowest, then leftmost
    ring = np.concatenate([poly[start:], poly[:start], poly[start : start + 1]])
    return _resample_open(ring, count)


def resample_skin(tri: Triangulation, model: SkeletonModel, stretches) -> np.ndarray:
    lay = layout(model)
    out = []
    for fi, face in enumerate(lay.faces):
        for pos, el in enumerate(face):
            st = stretches[(fi, pos)]
            if el.kind == "dot":
                lo, hi = tri.contour_start[st.contour], tri.contour_start[st.contour + 1]
                out.append(_resample_closed(tri.points[lo:hi], el.count))
            else:
                out.append(_resample_open(_stretch_polyline(tri, st), el.count))
    return np.concatenate(out)


@lru_cache(maxsize=1024)
def loop_neighbours(sizes: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """Previous and next point of every point of a layout whose faces are closed loops of
    ``sizes`` points each (indices into the layout's points)."""
    prev, nxt, start = [], [], 0
    for n in sizes:
        k = np.arange(n)
        prev.append(start + (k - 1) % n)
        nxt.append(start + (k + 1) % n)
        start += n
    if not prev:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    return np.concatenate(prev), np.concatenate(nxt)
