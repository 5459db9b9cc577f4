"""Tests for fontsession.engine.glyphs.outline: import, hygiene, flattening, PSLG."""

from __future__ import annotations

import math
import pickle
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[3]
try:  # the package may not be installed into the venv
    import fontsession  # noqa: F401
except ImportError:  # pragma: no cover
    sys.path.insert(0, str(ROOT))

from fontsession.engine.glyphs.outline import (  # noqa: E402
    FontSource,
    Outline,
    clean,
    open_font,
    polygons,
    resample,
    signed_area,
)
from fontsession.errors import FontFileError, GlyphError  # noqa: E402

TEMPLATE_DIR = ROOT / "templates" / "fonts"
ALNUM = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"

UPEM = 1000
CAP = 700.0  # yMax of 'H' in the test fonts; OS/2 says 650 on purpose

# --------------------------------------------------------------------------
# a tiny test font, built with fontTools.fontBuilder
# --------------------------------------------------------------------------

# rectangles as (x0, y0, x1, y1), font units
O_OUTER = (50, 0, 650, 700)
O_INNER = (200, 150, 500, 550)
L_RECTS = [(50, 0, 150, 700), (50, 0, 500, 100)]  # overlapping: an L
I_RECT = (100, 0, 200, 700)
X_RECTS = [(100, 0, 300, 700), (0, 300, 600, 500)]  # overlapping: a cross
K = 0.5522847498  # cubic circle constant


def _rect(pen, r, clockwise=True):
    x0, y0, x1, y1 = r
    pts = [(x0, y0), (x0, y1), (x1, y1), (x1, y0)]  # clockwise (y up)
    if not clockwise:
        pts = pts[::-1]
    pen.moveTo(pts[0])
    for p in pts[1:]:
        pen.lineTo(p)
    pen.closePath()


def _circle_cubic(pen, cx, cy, r, clockwise=False):
    k = K * r
    pts = [
        ((cx + r, cy), (cx + r, cy + k), (cx + k, cy + r), (cx, cy + r)),
        ((cx, cy + r), (cx - k, cy + r), (cx - r, cy + k), (cx - r, cy)),
        ((cx - r, cy), (cx - r, cy - k), (cx - k, cy - r), (cx, cy - r)),
        ((cx, cy - r), (cx + k, cy - r), (cx + r, cy - k), (cx + r, cy)),
    ]
    if clockwise:
        pts = [tuple(reversed(seg)) for seg in reversed(pts)]
    pen.moveTo(pts[0][0])
    for seg in pts:
        pen.curveTo(*seg[1:])
    pen.closePath()


def _circle_quad(pen, cx, cy, r, n=8):
    """A TrueType-style circle: n off-curve points, implied on-curves (CW)."""
    a = math.pi / n
    rr = r / math.cos(a)
    offs = [(cx + rr * math.cos(-2 * a * i), cy + rr * math.sin(-2 * a * i)) for i in range(n)]
    pen.qCurveTo(*offs, None)
    pen.closePath()


def _draw_glyphs(outline_pen_factory, with_quads: bool):
    """name -> drawing function(pen); shared by the TrueType and CFF builds."""

    def H(pen):
        _rect(pen, (50, 0, 150, CAP))
        _rect(pen, (450, 0, 550, CAP))
        _rect(pen, (150, 300, 450, 400))

    def O(pen):
        _rect(pen, O_OUTER, clockwise=True)
        _rect(pen, O_INNER, clockwise=False)

    def L(pen):
        for r in L_RECTS:
            _rect(pen, r)

    def I(pen):
        _rect(pen, I_RECT)

    def x(pen):
        _rect(pen, (50, 0, 450, 480))

    def o(pen):
        _circle_cubic(pen, 300, 250, 250, clockwise=True)
        _circle_cubic(pen, 300, 250, 150, clockwise=False)

    def Q(pen):
        _circle_quad(pen, 350, 350, 350)

    return {"H": H, "O": O, "L": L, "I": I, "x": x, "o": o, "Q": Q}


def _build_ttf(path: Path, flavor: str | None = None) -> Path:
    from fontTools.fontBuilder import FontBuilder
    from fontTools.pens.cu2quPen import Cu2QuPen
    from fontTools.pens.ttGlyphPen import TTGlyphPen

    draws = _draw_glyphs(None, True)
    glyph_order = [".notdef", "space", "H", "O", "L", "I", "x", "o", "Q", "cross", "X", "C", "J"]
    cmap = {ord(c): c for c in "HOLIxoQXCJ"}
    cmap[ord(" ")] = "space"
    glyphs = {}
    for name in glyph_order:
        pen = TTGlyphPen(glyphs)
        if name in draws:
            if name == "o":  # cubic circles → quadratic for glyf
                draws[name](Cu2QuPen(pen, 0.5))
            else:
                draws[name](pen)
        elif name == "cross":  # two overlapping rectangles (unmapped)
            for r in X_RECTS:
                _rect(pen, r)
        elif name == "X":  # glyf cannot mix contours and components: two components
            pen.addComponent("cross", (1, 0, 0, 1, 0, 0))
            pen.addComponent("I", (1, 0, 0, 1, 700, 0))
        elif name == "C":  # a pure component glyph
            pen.addComponent("O", (1, 0, 0, 1, 10, 0))
        elif name == "J":  # a flipped component (negative determinant)
            pen.addComponent("L", (-1, 0, 0, 1, 600, 0))
        elif name == ".notdef":
            _rect(pen, (50, 0, 450, 700))
        glyphs[name] = pen.glyph()
    fb = FontBuilder(UPEM, isTTF=True)
    fb.setupGlyphOrder(glyph_order)
    fb.setupCharacterMap(cmap)
    fb.setupGlyf(glyphs)
    metrics = {}
    glyf = fb.font["glyf"]
    for name in glyph_order:
        g = glyf[name]
        g.recalcBounds(glyf)
        metrics[name] = (800 if name != "X" else 1000, getattr(g, "xMin", 0))
    fb.setupHorizontalMetrics(metrics)
    fb.setupHorizontalHeader(ascent=900, descent=-250)
    fb.setupNameTable({"familyName": "Outline Test", "styleName": "Regular"})
    fb.setupOS2(sCapHeight=650, sxHeight=470, sTypoAscender=850, sTypoDescender=-200)
    fb.setupPost()
    if flavor:
        fb.font.flavor = flavor
    fb.save(str(path))
    return path


def _build_otf(path: Path) -> Path:
    from fontTools.fontBuilder import FontBuilder
    from fontTools.pens.t2CharStringPen import T2CharStringPen

    draws = _draw_glyphs(None, False)
    names = [".notdef", "space", "H", "O", "o"]
    charstrings = {}
    for name in names:
        pen = T2CharStringPen(800, None)
        if name in draws:
            draws[name](pen)
        charstrings[name] = pen.getCharString()
    fb = FontBuilder(UPEM, isTTF=False)
    fb.setupGlyphOrder(names)
    fb.setupCharacterMap({ord(" "): "space", ord("H"): "H", ord("O"): "O", ord("o"): "o"})
    fb.setupCFF("OutlineTestCFF-Regular", {"FullName": "Outline Test CFF"}, charstrings, {})
    lsb = {n: charstrings[n].calcBounds(None)[0] if charstrings[n].calcBounds(None) else 0 for n in names}
    fb.setupHorizontalMetrics({n: (800, lsb[n]) for n in names})
    fb.setupHorizontalHeader(ascent=900, descent=-250)
    fb.setupNameTable({"familyName": "Outline Test CFF", "styleName": "Regular"})
    fb.setupOS2(sCapHeight=650, sxHeight=470)
    fb.setupPost()
    fb.save(str(path))
    return path


@pytest.fixture(scope="module")
def fontdir(tmp_path_factory):
    return tmp_path_factory.mktemp("outline_fonts")


@pytest.fixture(scope="module")
def ttf_path(fontdir):
    return _build_ttf(fontdir / "outline-test.ttf")


@pytest.fixture(scope="module")
def woff2_path(fontdir):
    return _build_ttf(fontdir / "outline-test.woff2", flavor="woff2")


@pytest.fixture(scope="module")
def otf_path(fontdir):
    return _build_otf(fontdir / "outline-test.otf")


@pytest.fixture(scope="module")
def src(ttf_path) -> FontSource:
    return open_font(ttf_path)


def _area_rects(*rects):
    return sum((r[2] - r[0]) * (r[3] - r[1]) for r in rects)


def _contours(outline: Outline) -> int:
    return sum(1 for op, _ in outline.commands if op == "closePath")


# --------------------------------------------------------------------------
# FontSource / Outline
# --------------------------------------------------------------------------


def test_font_metrics(src, ttf_path):
    import hashlib

    assert src.units_per_em == UPEM
    assert src.cap_height == pytest.approx(CAP)  # yMax of H, not OS/2 (650)
    assert src.x_height == pytest.approx(480)  # yMax of x, not OS/2 (470)
    assert (src.ascender, src.descender) == (900, -250)
    assert src.family == "Outline Test"
    assert src.sha256 == hashlib.sha256(ttf_path.read_bytes()).hexdigest()
    assert src.has("H") and src.has("O") and not src.has("Z") and not src.has("HO")


def test_cap_height_maps_H_to_unit_interval(src):
    h = src.outline("H")
    xmin, ymin, xmax, ymax = h.bounds()
    assert ymin == pytest.approx(0.0, abs=1e-12)
    assert ymax == pytest.approx(1.0, abs=1e-12)
    assert xmin == pytest.approx(50 / CAP) and xmax == pytest.approx(550 / CAP)  # not shifted
    assert h.advance == pytest.approx(800 / CAP)
    adv, lsb = src.glyph_metrics("H")
    assert adv == pytest.approx(800 / CAP) and lsb == pytest.approx(50 / CAP)
    # H is three overlapping rectangles → one contour after overlap removal
    assert _contours(h) == 1
    assert h.area() == pytest.approx(
        (_area_rects((50, 0, 150, CAP), (450, 0, 550, CAP)) + 300 * 100) / CAP**2, abs=1e-9
    )


def test_overlapping_rectangles_become_one_contour_with_union_area(src):
    ol = src.outline("L")
    assert _contours(ol) == 1
    union = _area_rects(*L_RECTS) - 100 * 100
    assert ol.area() == pytest.approx(union / CAP**2, abs=1e-6)
    polys = polygons(ol)
    assert len(polys) == 1
    assert signed_area(polys[0]) == pytest.approx(union / CAP**2, abs=1e-6)


def test_overlaps_plus_component(src):
    ox = src.outline("X")
    assert all(op != "addComponent" for op, _ in ox.commands)
    polys = polygons(ox)
    assert len(polys) == 2  # cross (union of two rects) + the I component
    cross = _area_rects(*X_RECTS) - 200 * 200
    bar = _area_rects(I_RECT)
    assert ox.area() == pytest.approx((cross + bar) / CAP**2, abs=1e-6)
    areas = sorted(signed_area(p) for p in polys)
    assert areas == pytest.approx(sorted([cross / CAP**2, bar / CAP**2]), abs=1e-6)
    # the component was placed with its offset
    assert ox.bounds()[2] == pytest.approx((700 + I_RECT[2]) / CAP)


def test_ring_has_outer_ccw_and_hole_cw(src):
    ring = src.outline("O")
    polys = polygons(ring)
    assert len(polys) == 2
    polys.sort(key=lambda p: -abs(signed_area(p)))
    outer, hole = polys
    assert signed_area(outer) == pytest.approx(_area_rects(O_OUTER) / CAP**2, abs=1e-9)
    assert signed_area(hole) == pytest.approx(-_area_rects(O_INNER) / CAP**2, abs=1e-9)
    assert ring.area() == pytest.approx((_area_rects(O_OUTER) - _area_rects(O_INNER)) / CAP**2, abs=1e-9)


def test_polygons_fix_orientation_of_a_badly_wound_outline():
    # outer clockwise, hole counter-clockwise, and a closing duplicate point
    cmds = [
        ("moveTo", ((0, 0),)),
        ("lineTo", ((0, 1),)),
        ("lineTo", ((1, 1),)),
        ("lineTo", ((1, 0),)),
        ("lineTo", ((0, 0),)),
        ("closePath", ()),
        ("moveTo", ((0.25, 0.25),)),
        ("lineTo", ((0.75, 0.25),)),
        ("lineTo", ((0.75, 0.75),)),
        ("lineTo", ((0.25, 0.75),)),
        ("closePath", ()),
        # a sliver of zero area is dropped
        ("moveTo", ((2, 0),)),
        ("lineTo", ((3, 0),)),
        ("lineTo", ((2.5, 1e-9),)),
        ("closePath", ()),
    ]
    polys = polygons(Outline(tuple(cmds), 1.0))
    assert len(polys) == 2
    assert len(polys[0]) == 4  # no repeated closing point
    assert signed_area(polys[0]) == pytest.approx(1.0)
    assert signed_area(polys[1]) == pytest.approx(-0.25)


def test_component_glyph_is_decomposed(src):
    c = src.outline("C")
    assert all(op != "addComponent" for op, _ in c.commands)
    assert _contours(c) == 2
    assert c.area() == pytest.approx(src.outline("O").area(), abs=1e-9)
    assert c.bounds()[0] == pytest.approx((O_OUTER[0] + 10) / CAP)


def test_flipped_component_keeps_its_area_and_direction(src):
    j = src.outline("J")
    assert j.area() == pytest.approx(src.outline("L").area(), abs=1e-9)
    (poly,) = polygons(j)
    assert signed_area(poly) > 0
    # mirrored: x' = 600 - x
    assert j.bounds()[0] == pytest.approx((600 - 500) / CAP)


def test_outer_contours_ccw_in_commands(src):
    """Overlap removal already fixes directions: outer CCW (y up)."""
    from fontTools.pens.areaPen import AreaPen

    pen = AreaPen()
    src.outline("L").draw(pen)
    assert pen.value > 0


def test_outline_is_cached_and_hashable(src):
    a = src.outline("O")
    assert src.outline("O") is a
    assert hash(a) == hash(Outline(a.commands, a.advance))
    assert Outline([("moveTo", [(0, 0)]), ("closePath", [])], 1.0).commands == (
        ("moveTo", ((0.0, 0.0),)),
        ("closePath", ()),
    )


def test_missing_and_empty_chars_raise_glyph_error(src):
    with pytest.raises(GlyphError) as e:
        src.outline("Z")
    msg = str(e.value)
    assert "'Z'" in msg and "outline-test.ttf" in msg
    with pytest.raises(GlyphError) as e:
        src.outline(" ")
    assert "empty" in str(e.value) and "outline-test.ttf" in str(e.value)
    assert src.glyph_metrics(" ")[0] == pytest.approx(800 / CAP)  # metrics still fine
    with pytest.raises(GlyphError):
        src.glyph_metrics("Z")


def test_woff2_gives_the_same_outlines(src, woff2_path):
    w = open_font(woff2_path)
    assert w.cap_height == src.cap_height
    for ch in "HOLXCJQ":
        assert w.outline(ch).area() == pytest.approx(src.outline(ch).area(), abs=1e-9)
        assert w.outline(ch).bounds() == pytest.approx(src.outline(ch).bounds(), abs=1e-9)


def test_cff_font_keeps_cubics(otf_path):
    f = open_font(otf_path)
    assert f.cap_height == pytest.approx(CAP)
    o = f.outline("o")
    assert any(op == "curveTo" for op, _ in o.commands)
    polys = polygons(o, tolerance=0.0005)
    assert len(polys) == 2
    outer, hole = sorted(polys, key=lambda p: -abs(signed_area(p)))
    r1, r2 = 250 / CAP, 150 / CAP
    # the cubic circle is within 3e-4 of a true circle; flattening loses < tol
    assert signed_area(outer) == pytest.approx(math.pi * r1**2, rel=2e-3)
    assert signed_area(hole) == pytest.approx(-math.pi * r2**2, rel=2e-3)


def test_truetype_quadratics_are_flattened(src):
    q = src.outline("Q")
    assert any(op == "qCurveTo" for op, _ in q.commands)
    (poly,) = polygons(q, tolerance=0.001)
    assert signed_area(poly) > 0
    c = np.array([350, 350]) / CAP
    rad = np.hypot(*(poly - c).T)
    # the 8-segment quadratic circle has radius between r and r/cos(pi/8)² ≈ r·1.0824 at its
    # midpoints... its on-curve points lie exactly on r; nothing escapes those bounds
    r = 350 / CAP
    assert rad.min() >= r - 1e-3 and rad.max() <= r / math.cos(math.pi / 8) + 1e-9


def test_pickled_source_reopens_lazily(src, ttf_path):
    clone = pickle.loads(pickle.dumps(src))
    assert clone == src
    assert "backend" not in clone._cache
    assert clone.outline("O").area() == pytest.approx(src.outline("O").area())


def test_ufo_source(tmp_path):
    ufoLib2 = pytest.importorskip("ufoLib2")
    font = ufoLib2.Font()
    font.info.unitsPerEm = 1000
    font.info.capHeight = 650
    font.info.familyName = "Ufo Test"
    for name, draw in (
        ("H", lambda p: [_rect(p, (50, 0, 150, CAP)), _rect(p, (50, 300, 500, 400))]),
        ("O", lambda p: [_rect(p, O_OUTER), _rect(p, O_INNER, clockwise=False)]),
    ):
        g = font.newGlyph(name)
        g.unicodes = [ord(name)]
        g.width = 700
        draw(g.getPen())
    path = tmp_path / "t.ufo"
    font.save(path)
    f = open_font(path)
    assert f.family == "Ufo Test" and f.cap_height == pytest.approx(CAP)
    assert f.outline("H").bounds()[3] == pytest.approx(1.0)
    assert len(polygons(f.outline("O"))) == 2
    assert f.glyph_metrics("H") == pytest.approx((700 / CAP, 50 / CAP))


# --------------------------------------------------------------------------
# open_font errors
# --------------------------------------------------------------------------


def test_open_font_on_text_file(tmp_path):
    p = tmp_path / "notes.ttf"
    p.write_text("this is not a font\n" * 20)
    with pytest.raises(FontFileError) as e:
        open_font(p)
    msg = str(e.value)
    assert "notes.ttf" in msg and "\n" not in msg


def test_open_font_on_truncated_woff2(tmp_path, woff2_path):
    data = woff2_path.read_bytes()
    for cut in (len(data) // 2, 60, 10):
        p = tmp_path / f"cut{cut}.woff2"
        p.write_bytes(data[:cut])
        with pytest.raises(FontFileError) as e:
            open_font(p)
        assert p.name in str(e.value) and "\n" not in str(e.value)


def test_open_font_on_garbage_and_missing(tmp_path, ttf_path):
    rng = np.random.default_rng(1)
    cases = {
        "missing.otf": None,
        "empty.ttf": b"",
        "random.woff": rng.integers(0, 256, 4000, dtype=np.uint8).tobytes(),
        "header-only.ttf": ttf_path.read_bytes()[:40],
        "truncated.ttf": ttf_path.read_bytes()[: len(ttf_path.read_bytes()) * 2 // 3],
    }
    for name, data in cases.items():
        p = tmp_path / name
        if data is not None:
            p.write_bytes(data)
        try:
            f = open_font(p)
        except FontFileError as e:
            assert name in str(e), str(e)
            continue
        # a truncated file whose damage lies past the tables open_font checks
        # must still fail readably when a glyph is read
        assert name == "truncated.ttf", name
        with pytest.raises((GlyphError, FontFileError)) as e:
            for ch in "HOLIXQCJ":
                f.outline(ch)
        assert name in str(e.value)


# --------------------------------------------------------------------------
# flattening
# --------------------------------------------------------------------------


def _bezier(ctrl: np.ndarray, t: np.ndarray) -> np.ndarray:
    p0, p1, p2, p3 = ctrl
    t = t[:, None]
    return (1 - t) ** 3 * p0 + 3 * (1 - t) ** 2 * t * p1 + 3 * (1 - t) * t**2 * p2 + t**3 * p3


def _dist_points_to_polygon(pts: np.ndarray, poly: np.ndarray) -> np.ndarray:
    a = poly
    b = np.roll(poly, -1, axis=0)
    ab = b - a  # (N,2)
    ap = pts[:, None, :] - a[None, :, :]  # (M,N,2)
    den = np.maximum((ab**2).sum(-1), 1e-300)
    t = np.clip((ap * ab[None]).sum(-1) / den[None], 0, 1)
    d = ap - t[..., None] * ab[None]
    return np.sqrt((d**2).sum(-1)).min(axis=1)


def _circle_outline(r: float, cx=0.0, cy=0.0):
    from fontTools.pens.recordingPen import RecordingPen

    rec = RecordingPen()
    _circle_cubic(rec, cx, cy, r)
    return Outline(tuple(rec.value), 1.0), rec.value


@pytest.mark.parametrize("tol", [0.01, 0.002, 0.0005])
def test_flattening_stays_within_tolerance(tol):
    outline, cmds = _circle_outline(0.45, 0.5, 0.5)
    (poly,) = polygons(outline, tolerance=tol)
    assert signed_area(poly) > 0
    segs = []
    cur = None
    for op, pts in cmds:
        if op == "moveTo":
            cur = pts[0]
        elif op == "curveTo":
            segs.append(np.array([cur, *pts], dtype=float))
            cur = pts[-1]
    t = np.linspace(0, 1, 1500)
    exact = np.vstack([_bezier(s, t) for s in segs])
    # every exact curve point is within tol of the polygon …
    assert _dist_points_to_polygon(exact, poly).max() <= tol * (1 + 1e-9)
    # … and every polygon vertex lies on the curve
    d = np.sqrt(((poly[:, None, :] - exact[None]) ** 2).sum(-1)).min(axis=1)
    assert d.max() <= 2e-3 * 0.45  # sampling resolution of `exact`
    # no closing duplicate
    assert not np.allclose(poly[0], poly[-1])


def test_flattening_is_adaptive():
    big, _ = _circle_outline(1.0)
    small, _ = _circle_outline(0.05)
    n_big = len(polygons(big, 0.001)[0])
    n_small = len(polygons(small, 0.001)[0])
    n_loose = len(polygons(big, 0.016)[0])
    assert n_big > 3 * n_small  # the size of the curve matters …
    assert n_big > 3 * n_loose  # … and so does the tolerance
    # a straight "curve" needs no subdivision at all
    line = Outline(
        (("moveTo", ((0, 0),)), ("curveTo", ((1, 0), (2, 0), (3, 0))), ("lineTo", ((3, 1),)), ("closePath", ())),
        1.0,
    )
    assert len(polygons(line)[0]) == 3


# --------------------------------------------------------------------------
# resample
# --------------------------------------------------------------------------


def _seglens(poly):
    return np.hypot(*(np.roll(poly, -1, axis=0) - poly).T)


def test_resample_square_keeps_corners_and_spacing():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    for spacing in (0.07, 0.1, 0.33):
        out = resample(square, spacing)
        for c in square:
            assert np.any(np.all(out == c, axis=1)), (spacing, c)  # exactly
        lens = _seglens(out)
        assert lens.min() >= 0.7 * spacing and lens.max() <= 1.3 * spacing
        assert signed_area(out) == pytest.approx(1.0)
    # at least 8 points even for a huge spacing
    assert len(resample(square, 10.0)) >= 8


def test_resample_curve_spacing_and_orientation():
    t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    circle = np.column_stack([np.cos(t), np.sin(t)]) * 0.4
    cw = circle[::-1]
    out = resample(cw, 0.05)
    lens = _seglens(out)
    assert lens.min() >= 0.7 * 0.05 and lens.max() <= 1.3 * 0.05
    assert signed_area(out) < 0
    assert np.abs(np.hypot(*out.T) - 0.4).max() < 1e-3
    # mixed: a D shape keeps its two corners
    half = np.column_stack([np.cos(t[:201] - np.pi / 2), np.sin(t[:201] - np.pi / 2)])
    d_shape = np.vstack([half, [[0, 1]], [[0, 0]]])
    out = resample(d_shape, 0.08)
    for c in ([0, -1], [0, 1]):
        assert np.any(np.all(np.isclose(out, c, atol=1e-12), axis=1))
    lens = _seglens(out)
    assert lens.min() >= 0.7 * 0.08 and lens.max() <= 1.3 * 0.08


# --------------------------------------------------------------------------
# clean
# --------------------------------------------------------------------------


def test_clean_drops_closing_duplicate_and_merges_points():
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]], float)
    v, s = clean([sq])
    assert v.shape == (4, 2) and s.shape == (4, 2)
    assert s.dtype.kind == "i"
    # two triangles sharing one vertex (within 1e-12) + an immediate repeat
    t1 = np.array([[0, 0], [1, 0], [1, 0], [0.5, 1]], float)
    t2 = np.array([[1 + 1e-12, 0], [2, 0], [1.5, 1]], float)
    v, s = clean([t1, t2])
    assert len(v) == 5
    assert len(s) == 6
    assert np.all(s[:, 0] != s[:, 1])  # no zero-length segments
    lens = np.hypot(*(v[s[:, 0]] - v[s[:, 1]]).T)
    assert lens.min() > 0.5
    # all vertices referenced, all indices valid
    assert set(np.unique(s)) == set(range(len(v)))


def test_clean_drops_degenerate_contours_and_rejects_bad_input():
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    sliver = np.array([[5, 5], [6, 6], [5, 5]], float)  # 2 distinct points
    v, s = clean([sq, sliver])
    assert len(v) == 4 and len(s) == 4
    bad = sq.copy()
    bad[2, 0] = np.nan
    with pytest.raises(GlyphError):
        clean([bad])
    with pytest.raises(GlyphError):
        clean([sq, np.array([[0, 0], [np.inf, 1], [1, 1]])])
    with pytest.raises(GlyphError):
        clean([sliver])
    with pytest.raises(GlyphError):
        clean([])


def test_clean_output_triangulates(src):
    import triangle

    for ch in "HOLXCJQo":
        polys = [resample(p, 0.03) for p in polygons(src.outline(ch))]
        v, s = clean(polys)
        tri = triangle.triangulate({"vertices": v, "segments": s}, "p")
        # without hole markers, 'p' keeps the holes filled: the triangles
        # cover exactly the outer contours
        pts = tri["vertices"][tri["triangles"]]
        a, b, c = pts[:, 0], pts[:, 1], pts[:, 2]
        u, w = b - a, c - a
        tri_area = 0.5 * np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]).sum()
        outer = sum(signed_area(p) for p in polys if signed_area(p) > 0)
        assert tri_area == pytest.approx(outer, rel=1e-9), ch


# --------------------------------------------------------------------------
# the bundled template fonts
# --------------------------------------------------------------------------

_TEMPLATE_SCRIPT = textwrap.dedent(
    """
    import sys, glob, time
    sys.path.insert(0, sys.argv[1])
    import numpy as np, triangle
    from fontsession.engine.glyphs.outline import open_font, polygons, resample, clean
    from fontsession.errors import GlyphError
    chars = sys.argv[3]
    n = 0
    for path in sorted(glob.glob(sys.argv[2] + "/*")):
        if not path.endswith((".ttf", ".otf", ".woff", ".woff2")) or "-latin-ext-" in path:
            continue  # (a latin-ext subset has no basic Latin: tests/engine/glyphs/test_extended.py)
        f = open_font(path)
        assert abs(f.outline("H").bounds()[3] - 1.0) < 1e-9, path
        for ch in chars:
            if not f.has(ch):
                continue
            polys = polygons(f.outline(ch))
            assert polys, (path, ch)
            for sample in (polys, [resample(p, 0.02) for p in polys]):
                v, s = clean(sample)
                print(path, ch, len(v), flush=True)
                t = triangle.triangulate({"vertices": v, "segments": s}, "p")
                assert len(t["triangles"]) > 0, (path, ch)
            n += 1
    print("OK", n)
    """
)


@pytest.mark.slow
def test_every_template_glyph_triangulates():
    fonts = [
        p
        for p in TEMPLATE_DIR.glob("*")
        if p.suffix in (".ttf", ".otf", ".woff", ".woff2") and "-latin-ext-" not in p.name
    ]
    if not fonts:
        pytest.skip("no template fonts bundled yet")
    # in a subprocess, so that a segfault in triangle is a failure, not a crash
    proc = subprocess.run(
        [sys.executable, "-c", _TEMPLATE_SCRIPT, str(ROOT), str(TEMPLATE_DIR), ALNUM],
        capture_output=True,
        text=True,
        timeout=600,
    )
    last = proc.stdout.strip().splitlines()[-1:] or [""]
    assert proc.returncode == 0, f"rc={proc.returncode}, last: {last}\n{proc.stderr[-2000:]}"
    assert last[0].startswith("OK")
    assert int(last[0].split()[1]) >= len(fonts) * 60
