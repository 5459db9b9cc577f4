"""Model-guided skeleton fitting (fontsession.engine.conversion.fitting).

The real skeleton models of templates/skeletons.toml (and a hand-built one
for a plus, from tests/helpers.py) are fitted to synthetic shapes whose
skeleton is known and to real template glyphs.  A fit must place one
position per model vertex, inside the ink; its pruned axis must have the
model's terminals and junctions; and the named vertices must sit where their
names say.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from helpers import PLUS_MODEL, bar, boundary_distance, ell, even_odd_inside, plus, ring, tee, template_font, tri_polys

from fontsession.engine.conversion.chordal_axis import ChordalAxis
from fontsession.engine.conversion.convert import prepare
from fontsession.engine.conversion.fitting import Fit, FitError, Frame, fit
from fontsession.engine.conversion.skeleton_model import SkeletonModel, validate
from fontsession.engine.conversion.templates import convert_char, models

# -- independent geometry (ray casting in tests/helpers.py) -----------------------------


def assert_inside(polys, pts, tol=1e-6):
    pts = np.atleast_2d(pts)
    ok = even_odd_inside(polys, pts) | (boundary_distance(polys, pts) < tol)
    assert ok.all(), f"vertex positions outside the ink: {pts[~ok].tolist()}"


def variant(char: str, name: str | None = None) -> SkeletonModel:
    vs = models()[char]
    if name is None:
        assert len(vs) == 1
        return vs[0]
    return next(m for m in vs if m.variant == name)


def do_fit(model, polys) -> tuple[Fit, list[np.ndarray]]:
    tri = prepare(polys)
    return fit(model, ChordalAxis(tri), Frame(tri.points)), tri_polys(tri)


def pos(f: Fit, name: str) -> np.ndarray:
    return f.positions[f.model.index(name)]


def check_structure(f: Fit) -> None:
    """One position per vertex; axis graph degrees equal the model's, per component."""
    model = f.model
    assert f.positions.shape == (len(model.vertices), 2)
    assert np.isfinite(f.positions).all()
    comps = model.components()
    graphs = {g.component: g for g in f.axis_graphs}
    n_graphs = 0
    for mi, comp in enumerate(comps):
        if len(comp) == 1 and model.vertices[comp[0]].kind == "dot":
            assert f.components[mi] not in graphs
            continue
        n_graphs += 1
        g = graphs[f.components[mi]]
        want = sorted(model.degree(v) for v in comp if model.vertices[v].kind in ("terminal", "junction"))
        assert sorted(n.degree for n in g.nodes) == want
        kinds = sorted(n.kind for n in g.nodes)
        assert kinds == sorted(
            model.vertices[v].kind for v in comp if model.vertices[v].kind in ("terminal", "junction")
        )
    assert n_graphs == len(f.axis_graphs)
    assert sorted(f.components) == list(range(len(comps)))
    # every model edge follows a run of adjacent triangles
    assert sorted(f.runs) == list(range(len(model.edges)))
    for e, run in f.runs.items():
        for a, b in zip(run.triangles, run.triangles[1:]):
            assert b in f.axis.full_adj[a], (model.key, e)


# -- synthetic shapes -------------------------------------------------------------------


def test_bar_fits_the_stem_model():
    f, polys = do_fit(variant("I", "stem"), bar())
    check_structure(f)
    assert_inside(polys, f.positions)
    assert pos(f, "top")[1] > 0.85 and pos(f, "foot")[1] < 0.15
    assert np.allclose(f.positions[:, 0], 0.475, atol=0.03)


def test_L_fits_the_L_model():
    f, polys = do_fit(variant("L"), ell())
    check_structure(f)
    assert_inside(polys, f.positions)
    top, corner, end = pos(f, "top"), pos(f, "corner"), pos(f, "end")
    assert top[1] > 0.85 and top[0] < 0.24
    assert corner[0] < 0.3 and corner[1] < 0.2
    assert end[0] > 0.75 and end[1] < 0.14
    # the corner is the extreme of its path toward (-1, -1): the bend of the L
    assert np.linalg.norm(corner - [0.17, 0.07]) < 0.08


def test_ring_fits_the_O_model_with_corners_at_its_extremes():
    f, polys = do_fit(variant("O"), ring())
    check_structure(f)
    assert_inside(polys, f.positions)
    top, right, bottom, left = (pos(f, n) for n in ("top", "right", "bottom", "left"))
    assert top[1] > 0.85 and bottom[1] < 0.15
    assert right[0] > 0.85 and left[0] < 0.15
    assert abs(top[0] - 0.5) < 0.15 and abs(left[1] - 0.5) < 0.15


def test_plus_fits_a_degree_four_model():
    assert validate(PLUS_MODEL) == []
    f, polys = do_fit(PLUS_MODEL, plus())
    check_structure(f)
    assert_inside(polys, f.positions)
    assert np.linalg.norm(pos(f, "cross") - 0.5) < 0.1
    tips = {"top": (0.5, 1.0), "right": (1.0, 0.5), "bottom": (0.5, 0.0), "left": (0.0, 0.5)}
    for name, tip in tips.items():
        assert np.linalg.norm(pos(f, name) - tip) < 0.15, name


def test_T_fits_the_T_model():
    f, polys = do_fit(variant("T"), tee())
    check_structure(f)
    assert_inside(polys, f.positions)
    assert pos(f, "bar_l")[0] < 0.15 and pos(f, "bar_r")[0] > 0.85
    assert pos(f, "foot")[1] < 0.15
    assert pos(f, "top")[1] > 0.85 and abs(pos(f, "top")[0] - 0.5) < 0.08


@pytest.mark.parametrize(
    "shape,char,reason_word",
    [
        (ring, "L", "counters"),
        (bar, "O", "counters"),
        (ring, "H", "counters"),
        (plus, "O", "counters"),
        (bar, "H", None),
    ],  # a bar's square ends give 4 ears: too short
)
def test_topology_mismatch_raises_fit_error(shape, char, reason_word):
    with pytest.raises(FitError, match=reason_word):
        do_fit(variant(char), shape())


# -- real template glyphs ------------------------------------------------------------------

FIT_FONTS = [
    "lora-latin-400-normal",
    "roboto-latin-400-normal",
    "pt-serif-latin-400-normal",
    "montserrat-latin-800-normal",
    "oswald-latin-400-normal",
    "courier-prime-latin-400-normal",
    "playfair-display-latin-400-normal",
    "nunito-latin-200-normal",
]
FIT_CHARS = "AHKxOegi"


@functools.cache
def conversions(font: str, char: str):
    return tuple(convert_char(template_font(font), char, models()[char]))


@pytest.mark.slow
@pytest.mark.parametrize("font", FIT_FONTS)
@pytest.mark.parametrize("char", FIT_CHARS)
def test_real_glyph_fits(font, char):
    convs = conversions(font, char)
    ok = [c for c in convs if c.model.compatible]
    assert ok, f"{font} {char!r}: no variant fits: {[c.model.reason for c in convs]}"
    for c in ok:
        f = c.fit
        assert f is not None and f.model is c.skeleton_model
        check_structure(f)
        assert_inside(tri_polys(c.tri), f.positions)
        assert np.array_equal(c.model.skeleton, f.positions)
        names = {v.name: f.positions[i] for i, v in enumerate(f.model.vertices)}
        ys = f.positions[:, 1]
        if char == "H":
            for n in ("top_l", "top_r"):
                assert names[n][1] > 0.7, (n, names[n])
            for n in ("foot_l", "foot_r"):
                assert names[n][1] < 0.3, (n, names[n])
            assert names["top_l"][0] < names["top_r"][0]
            assert names["foot_l"][0] < names["foot_r"][0]
            assert 0.3 < names["bar_l"][1] < 0.7 and 0.3 < names["bar_r"][1] < 0.7
        elif char == "A":
            assert int(np.argmax(ys)) == f.model.index("apex")
            assert names["apex"][1] > 0.8
            assert names["foot_l"][0] < names["foot_r"][0]
        elif char == "O":
            xs = f.positions[:, 0]
            assert int(np.argmax(ys)) == f.model.index("top")
            assert int(np.argmin(ys)) == f.model.index("bottom")
            assert int(np.argmax(xs)) == f.model.index("right")
            assert int(np.argmin(xs)) == f.model.index("left")
        elif char == "x":
            cross = names["cross"]
            for n in ("top_l", "top_r"):
                assert names[n][1] > cross[1]
            for n in ("foot_l", "foot_r"):
                assert names[n][1] < cross[1]
        elif char == "i":
            dot = names["dot"]
            assert dot[1] == ys.max()
            assert dot[1] > names["stem_t"][1] > names["foot" if "foot" in names else "foot_j"][1]
        elif char == "K":
            assert names["top"][1] > names["meet"][1] > names["foot"][1]
            assert names["arm"][1] > names["meet"][1] > names["leg"][1]
            assert names["arm"][0] > names["meet"][0] and names["leg"][0] > names["meet"][0]


# -- models of several strokes ------------------------------------------------------------


def test_two_separate_bars_fit_the_two_strokes_of_an_equals_sign():
    from helpers import rect

    polys = [rect(0.05, 0.55, 0.65, 0.67), rect(0.05, 0.28, 0.65, 0.40)]
    tri = prepare(polys)
    m = variant("=")
    f = fit(m, ChordalAxis(tri), Frame(tri.points))
    assert_inside(polys, f.positions)
    pos = {v.name: f.positions[i] for i, v in enumerate(m.vertices)}
    # each bar's ends on its own bar, left and right
    for side, y in (("top", 0.61), ("bot", 0.34)):
        l, r = pos[f"{side}_l"], pos[f"{side}_r"]
        assert abs(l[1] - y) < 0.04 and abs(r[1] - y) < 0.04
        assert l[0] < 0.2 and r[0] > 0.5
    # every edge has its own run of triangles, within its own bar
    cent = tri.centroids()
    for e, (a, _b) in enumerate(m.edges):
        run = f.runs[e].triangles
        y = pos[m.vertices[a].name][1]
        assert len(run) > 3 and np.abs(cent[run][:, 1] - y).max() < 0.07


def test_templates_equals_braces_hash_percent_inverted_question_and_copyright_convert():
    for ch in "={}#%\u00bf\u00a9":
        font = template_font("lora-latin-400-normal")
        (conv,) = convert_char(font, ch, models()[ch])
        gm = conv.model
        assert gm.compatible, (ch, gm.reason)
        assert_inside(polys_of(font, ch), gm.skeleton)


def polys_of(font, ch):
    from fontsession.engine.glyphs.outline import polygons

    return polygons(font.outline(ch))


def test_pieces_are_matched_to_model_components_by_their_counters_first():
    # a ring with a bar inside it: both pieces centred alike, only the
    # counters tell the ring from the bar (as the ring and the C of a ©)
    from helpers import rect

    ring = [rect(0.0, 0.0, 1.0, 1.0), rect(0.12, 0.12, 0.88, 0.88)[::-1].copy()]
    polys = ring + [rect(0.3, 0.45, 0.7, 0.55)]
    tri = prepare(polys)
    m = variant("\u00a9")
    f = fit(m, ChordalAxis(tri), Frame(tri.points))
    pos = {v.name: f.positions[i] for i, v in enumerate(m.vertices)}
    assert pos["r_top"][1] > 0.85 and pos["r_bottom"][1] < 0.15
    assert 0.25 < pos["c_left"][0] < 0.75 and 0.4 < pos["c_left"][1] < 0.6


def test_a_short_bar_end_is_not_taken_for_a_foot_serif():
    """Roboto Slab's 4: the right end of its bar is a short stub past the stem, and plain
    pruning took the right end of its foot slab for it (at a low fit cost). Its stroke end far
    from its prior sends the fit to guided pruning: the bar's end is where the bar is, beside
    the stem at the bar's height, and the foot is at the bottom of the stem."""
    from helpers import template_glyph

    [g] = [m for m in template_glyph("roboto-slab-latin-400-normal", "4") if m.compatible]
    names = [v.name for v in next(m for m in models()["4"] if m.variant == g.variant).vertices]
    at = dict(zip(names, g.skeleton, strict=True))
    assert g.variant == "closed"
    assert abs(at["bar_r"][1] - at["cross"][1]) < 0.05  # the bar runs level from the stem
    assert at["bar_r"][0] > at["cross"][0] + 0.05
    assert at["bar_r"][1] > 0.2 and at["foot"][1] < 0.1
