"""Skin–skeleton correspondence, its validation, and the fixed layout
(fontsession.engine.conversion.correspondence, via convert_polygons / convert_char).

The faces of every model are recomputed here from ``rotation()`` and compared
with ``layout()``; compatible conversions are checked against the outline they
came from (skin on the outline, once around every contour in order, every
element on segments of its own owner, segment labels in face order); wrong
models must fail with a reason and never raise.
"""

from __future__ import annotations

import itertools
from collections import Counter

import numpy as np
import pytest
from helpers import PLUS_MODEL, bar, ell, plus, ring, tee, template_font, tri_polys

from fontsession.engine.conversion import correspondence as corr
from fontsession.engine.conversion.convert import convert_polygons
from fontsession.engine.conversion.fitting import FitError
from fontsession.engine.conversion.skeleton_model import ModelVertex, SkeletonModel, rotation
from fontsession.engine.conversion.templates import convert_char, models

# -- models (shapes and the hand-built plus model are in tests/helpers.py) ---------------------


def variant(char, name=None):
    vs = models()[char]
    return vs[0] if name is None else next(m for m in vs if m.variant == name)


def all_models():
    out = [m for vs in models().values() for m in vs]
    return out + [PLUS_MODEL]


# -- faces, recomputed from rotation() ----------------------------------------------------------


def faces_from_rotation(model: SkeletonModel) -> list[list[tuple]]:
    """Every face as a cyclic list of (kind, vertex, edge, forward, count)."""
    rot = {v: rotation(model, v) for v in range(len(model.vertices))}
    faces = [[("dot", v, -1, True, corr.N_DOT)] for v, vert in enumerate(model.vertices) if vert.kind == "dot"]
    todo = {(v, e) for v in range(len(model.vertices)) for e in model.incident(v)}
    while todo:
        start = min(todo)
        face, dart = [], start
        while True:
            todo.discard(dart)
            v, e = dart
            a, b = model.edges[e]
            fwd = v == a
            cap = corr.N_CAP if model.degree(v) == 1 else corr.N_CORNER
            face.append(("corner", v, e, fwd, cap))
            face.append(("side", v, e, fwd, corr.N_SIDE))
            w = b if fwd else a
            r = rot[w]
            dart = (w, r[(r.index(e) + 1) % len(r)])
            if dart == start:
                break
            assert dart in todo, f"{model.key}: the face walk revisits a dart"
        faces.append(face)
    return faces


def canonical(face) -> tuple:
    """A cyclic sequence in its lexicographically smallest rotation."""
    face = [tuple(x) for x in face]
    return min(tuple(face[i:] + face[:i]) for i in range(len(face)))


def el_tuple(el: corr.Element) -> tuple:
    return (el.kind, el.vertex, el.edge, el.forward, el.count)


def owner_id(el_kind, vertex, edge, V) -> int:
    return V + edge if el_kind == "side" else vertex


@pytest.mark.parametrize("model", all_models(), ids=lambda m: m.key)
def test_layout_faces_follow_the_rotation_system(model):
    lay = corr.layout(model)
    mine = faces_from_rotation(model)
    assert Counter(canonical(f) for f in mine) == Counter(canonical([el_tuple(el) for el in f]) for f in lay.faces)
    # Euler for a planar embedding: F = E - V + 2C (each component its own outer face)
    V, E, C = len(model.vertices), len(model.edges), len(model.components())
    assert len(lay.faces) == E - V + 2 * C
    assert len(lay.faces) == model.cycle_count() + C  # contours: one outer per piece + counters


@pytest.mark.parametrize("model", all_models(), ids=lambda m: m.key)
def test_every_edge_twice_and_every_vertex_degree_times(model):
    lay = corr.layout(model)
    sides = Counter((el.edge, el.forward) for f in lay.faces for el in f if el.kind == "side")
    assert sides == Counter({(e, d): 1 for e in range(len(model.edges)) for d in (True, False)})
    corners = Counter(el.vertex for f in lay.faces for el in f if el.kind == "corner")
    dots = Counter(el.vertex for f in lay.faces for el in f if el.kind == "dot")
    for v, vert in enumerate(model.vertices):
        d = model.degree(v)
        if vert.kind == "dot":
            assert dots[v] == 1 and corners[v] == 0
        else:
            assert corners[v] == d
            if vert.kind == "terminal":
                assert corners[v] == 1
    # corners and sides alternate around every (non-dot) face
    for f in lay.faces:
        if f[0].kind != "dot":
            assert [el.kind for el in f] == ["corner", "side"] * (len(f) // 2)
    # sizes and slices
    assert lay.size == sum(el.count for f in lay.faces for el in f)
    assert sum(lay.face_sizes()) == lay.size
    slices = lay.element_slices()
    assert slices[0][1].start == 0 and slices[-1][1].stop == lay.size
    for (_, s1), (_, s2) in zip(slices, slices[1:]):
        assert s1.stop == s2.start


def test_layout_is_not_shared_by_different_models_with_one_key():
    m1 = SkeletonModel(
        "¤",
        "default",
        (ModelVertex("a", "terminal", (0.5, 0.9)), ModelVertex("b", "terminal", (0.5, 0.1))),
        ((0, 1),),
        holes=0,
    )
    m2 = SkeletonModel(
        "¤",
        "default",
        (
            ModelVertex("a", "terminal", (0.1, 0.9)),
            ModelVertex("c", "corner", (0.1, 0.1), (-1.0, -1.0)),
            ModelVertex("b", "terminal", (0.9, 0.1)),
        ),
        ((0, 1), (1, 2)),
        holes=0,
    )
    corr.layout(m1)
    lay2 = corr.layout(m2)
    want = sum(el[4] for f in faces_from_rotation(m2) for el in f)
    assert lay2.size == want


# -- compatible conversions --------------------------------------------------------------------


def project(poly: np.ndarray, pts: np.ndarray):
    """Distance of points to a closed polygon and their arc-length position on it."""
    a, b = poly, np.roll(poly, -1, axis=0)
    ab = b - a
    L = np.linalg.norm(ab, axis=1)
    cum = np.concatenate([[0.0], np.cumsum(L)])
    t = np.einsum("pij,ij->pi", pts[:, None] - a[None], ab) / np.maximum(L**2, 1e-300)
    t = np.clip(t, 0, 1)
    d = np.linalg.norm(pts[:, None] - (a[None] + t[..., None] * ab[None]), axis=2)
    i = np.argmin(d, axis=1)
    k = np.arange(len(pts))
    return d[k, i], (cum[i] + t[k, i] * L[i]) % cum[-1], cum[-1]


def cyclic_runs(labels: np.ndarray) -> list[int]:
    """Labels of one contour collapsed into runs, cyclically."""
    runs = [int(x) for i, x in enumerate(labels) if i == 0 or x != labels[i - 1]]
    if len(runs) > 1 and runs[0] == runs[-1]:
        runs.pop()
    return runs


def runs_fit_face(runs: list[int], face: list[tuple], V: int) -> bool:
    """Runs are a cyclic subsequence of the face's owners, skipping no terminal cap."""
    owners = [owner_id(k, v, e, V) for k, v, e, _, _ in face]
    caps = [k == "corner" and c == corr.N_CAP for k, _, _, _, c in face]
    n = len(face)
    if face[0][0] == "dot":
        return runs == owners
    for r0 in range(len(runs)):
        rr = runs[r0:] + runs[:r0]
        for p in range(n):
            if owners[p] != rr[0]:
                continue
            i, ok = 1, True
            for q in range(1, n):
                pos = (p + q) % n
                if i < len(rr) and owners[pos] == rr[i]:
                    i += 1
                elif caps[pos]:
                    ok = False
                    break
            if ok and i == len(rr):
                return True
    return False


def check_compatible(conv) -> None:
    gm, model, tri = conv.model, conv.skeleton_model, conv.tri
    assert gm.compatible, gm.reason
    assert gm.reason == ""
    lay = corr.layout(model)
    V = len(model.vertices)
    assert gm.skin.shape == (lay.size, 2)
    assert gm.skeleton.shape == (V, 2)
    polys = tri_polys(tri)
    seg = conv.segment_labels
    assert seg.shape == (len(tri.points),)
    assert seg.min() >= 0 and seg.max() < V + len(model.edges)

    # 1. every skin point is on the outline; each face runs once round one contour, in order
    face_contour = []
    for (fi, face), start in zip(enumerate(lay.faces), np.cumsum([0] + lay.face_sizes()[:-1])):
        pts = gm.skin[start : start + sum(el.count for el in face)]
        hits = [c for c, poly in enumerate(polys) if project(poly, pts)[0].max() < 1e-7]
        assert len(hits) == 1, f"face {fi} is not on exactly one contour: {hits}"
        c = hits[0]
        face_contour.append(c)
        _, s, perim = project(polys[c], pts)
        steps = np.diff(np.concatenate([s, s[:1]])) % perim
        assert abs(steps.sum() - perim) < 1e-6 * max(perim, 1), f"face {fi} does not go round once"
    assert sorted(face_contour) == list(range(len(polys)))

    # 2. every non-empty element lies on outline segments labelled with its owner
    succ = np.arange(1, len(tri.points) + 1)  # segment i runs from point i to succ[i]
    succ[tri.contour_start[1:] - 1] = tri.contour_start[:-1]
    for el, sl in lay.element_slices():
        pts = gm.skin[sl]
        if np.ptp(pts, axis=0).max() == 0:  # an empty element: a single point
            continue
        owner = V + el.edge if el.kind == "side" else el.vertex
        idx = np.flatnonzero(seg == owner)
        assert len(idx) > 0, f"{el} has points but no segment"
        nxt = succ[idx]
        a, b = tri.points[idx], tri.points[nxt]
        ab = b - a
        t = np.clip(np.einsum("pij,ij->pi", pts[:, None] - a[None], ab) / (ab**2).sum(1), 0, 1)
        d = np.linalg.norm(pts[:, None] - (a[None] + t[..., None] * ab[None]), axis=2).min(axis=1)
        assert d.max() < 1e-7, f"{el} strays off its own segments by {d.max()}"

    # 3. terminal caps are never empty; every edge has outline on at least one side
    for v, vert in enumerate(model.vertices):
        if vert.kind in ("terminal", "dot"):
            assert (seg == v).any(), vert.name
    for e in range(len(model.edges)):
        assert (seg == V + e).any(), model.edges[e]

    # 4. each contour's label runs follow a face of the model, contours and faces one to one
    faces = faces_from_rotation(model)
    runs = [cyclic_runs(seg[tri.contour_start[c] : tri.contour_start[c + 1]]) for c in range(len(polys))]
    fits = [[runs_fit_face(r, f, V) for f in faces] for r in runs]
    assert any(all(fits[c][p[c]] for c in range(len(runs))) for p in itertools.permutations(range(len(faces)))), (
        f"{model.key}: contour runs {runs} do not follow the faces"
    )


SYNTHETIC = {
    "bar/I.stem": (bar, "I", "stem"),
    "L/L": (ell, "L", None),
    "T/T": (tee, "T", None),
    "ring/O": (ring, "O", None),
    "plus/+": (plus, None, None),
}


@pytest.mark.parametrize("name", SYNTHETIC)
def test_synthetic_conversion_is_compatible_and_faithful(name):
    make, char, var = SYNTHETIC[name]
    model = PLUS_MODEL if char is None else variant(char, var)
    (conv,) = convert_polygons(make(), model.char, (model,))
    check_compatible(conv)


CORR_FONTS = [
    "lora-latin-400-normal",
    "roboto-latin-400-normal",
    "courier-prime-latin-400-normal",
    "playfair-display-latin-900-normal",
]
CORR_CHARS = "ABHKOReagix"


@pytest.mark.slow
@pytest.mark.parametrize("font", CORR_FONTS)
@pytest.mark.parametrize("char", CORR_CHARS)
def test_real_glyph_conversion_is_faithful(font, char):
    convs = convert_char(template_font(font), char, models()[char])
    ok = [c for c in convs if c.model.compatible]
    assert ok, [c.model.reason for c in convs]
    for c in ok:
        check_compatible(c)
    for c in convs:
        if not c.model.compatible:
            assert c.model.reason and c.model.skin is None


def test_swapped_labels_are_caught_by_the_face_check():
    model = variant("T")
    (conv,) = convert_polygons(tee(), "T", (model,))
    assert conv.model.compatible
    # the face check accepts the labels it was given ...
    corr.match_faces(conv.tri, conv.segment_labels, model)
    # ... and rejects them with two stroke ends swapped
    a, b = model.index("bar_l"), model.index("foot")
    seg = conv.segment_labels.copy()
    seg[conv.segment_labels == a], seg[conv.segment_labels == b] = b, a
    with pytest.raises(FitError, match="order"):
        corr.match_faces(conv.tri, seg, model)
    # ... or two edges
    V = len(model.vertices)
    e1 = V + model.edges.index((model.index("bar_l"), model.index("top")))
    e2 = V + model.edges.index((model.index("top"), model.index("foot")))
    seg = conv.segment_labels.copy()
    seg[conv.segment_labels == e1], seg[conv.segment_labels == e2] = e2, e1
    with pytest.raises(FitError, match="order"):
        corr.match_faces(conv.tri, seg, model)


# -- wrong models ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "shape,char",
    [(ring, "L"), (ring, "T"), (bar, "O"), (plus, "O"), (tee, "B")],
)
def test_wrong_model_on_a_shape_is_incompatible(shape, char):
    convs = convert_polygons(shape(), char, models()[char])
    assert convs
    for c in convs:
        assert c.model.compatible is False
        assert c.model.reason.strip()
        assert c.model.skin is None and c.model.skeleton is None


@pytest.mark.parametrize(
    "font,glyph,model_char",
    [
        ("lora-latin-400-normal", "O", "L"),
        ("lora-latin-400-normal", "H", "A"),
        ("roboto-latin-400-normal", "H", "A"),
        ("roboto-latin-400-normal", "B", "O"),
        ("courier-prime-latin-400-normal", "x", "H"),
        ("courier-prime-latin-400-normal", "i", "O"),
    ],
)
def test_wrong_model_on_a_real_glyph_is_incompatible(font, glyph, model_char):
    convs = convert_char(template_font(font), glyph, models()[model_char])
    assert len(convs) == len(models()[model_char])
    for c in convs:
        assert c.model.compatible is False, (glyph, c.skeleton_model.key)
        assert c.model.reason.strip()
        assert c.model.char == glyph and c.model.variant == c.skeleton_model.variant
