"""Every contour form fontTools can hand over reaches OTF and TTF with its area.

An example glyph goes into the font as drawn (``GlyphShape.outline``): the
pen calls of a TrueType, CFF or UFO glyph.  The forms: quadratic runs with
implied on-curve points, a quadratic contour with no on-curve point at all
(``qCurveTo(..., None)``, how TrueType circles are often drawn — it crashed
``_tidy`` before), cubics, quadratics and cubics mixed in one contour, and
composite glyphs (decomposed on import).  Each is written as OTF and TTF,
reopened with fontTools, and its contours, area and bounds compared with the
exact values of the input (fontTools' AreaPen and BoundsPen).
"""

from __future__ import annotations

import math

import pytest
from fontTools.fontBuilder import FontBuilder
from fontTools.pens.areaPen import AreaPen
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.recordingPen import RecordingPen
from fontTools.pens.ttGlyphPen import TTGlyphPen
from fontTools.ttLib import TTFont

from fontsession import pipeline
from fontsession.engine.blending.synthesis import SynthGlyph
from fontsession.engine.output.export import FontSpec, GlyphShape, write_fonts

K = 4.0 * (math.sqrt(2.0) - 1.0) / 3.0  # cubic circle handle


def quad_offs(cx, cy, r, n=8, clockwise=False):
    """Off-curve points of a TrueType circle: their midpoints lie on the circle."""
    a = math.pi / n
    rr = r / math.cos(a)
    sign = -1.0 if clockwise else 1.0
    return [(cx + rr * math.cos(sign * (2 * i + 1) * a), cy + rr * math.sin(sign * (2 * i + 1) * a)) for i in range(n)]


def all_off_circle(cx, cy, r, clockwise=False):
    return [("qCurveTo", (*quad_offs(cx, cy, r, clockwise=clockwise), None)), ("closePath", ())]


def implied_circle(cx, cy, r, clockwise=False):
    """One on-curve point, then a run of off-curves with implied on-curves between them."""
    start = (cx + r, cy)
    return [("moveTo", (start,)), ("qCurveTo", (*quad_offs(cx, cy, r, clockwise=clockwise), start)), ("closePath", ())]


def cubic_circle(cx, cy, r, clockwise=False):
    k = K * r
    segs = [
        ((cx + r, cy + k), (cx + k, cy + r), (cx, cy + r)),
        ((cx - k, cy + r), (cx - r, cy + k), (cx - r, cy)),
        ((cx - r, cy - k), (cx - k, cy - r), (cx, cy - r)),
        ((cx + k, cy - r), (cx + r, cy - k), (cx + r, cy)),
    ]
    if clockwise:
        pts = [(cx + r, cy)] + [p for s in segs for p in s]
        pts = pts[::-1]
        segs = [tuple(pts[i + 1 : i + 4]) for i in range(0, 12, 3)]
    out = [("moveTo", ((cx + r, cy),))]
    out += [("curveTo", s) for s in segs]
    return out + [("closePath", ())]


def mixed_d(x0=80, y0=0, h=700):
    """A D: straight stem, a quadratic bowl top, a cubic bowl bottom."""
    return [
        ("moveTo", ((x0, y0),)),
        ("lineTo", ((x0, h),)),
        ("lineTo", ((x0 + 200, h),)),
        ("qCurveTo", ((x0 + 420, h), (x0 + 520, h - 120), (x0 + 520, h / 2))),
        ("curveTo", ((x0 + 520, 150), (x0 + 420, y0), (x0 + 200, y0))),
        ("closePath", ()),
    ]


FORMS = {
    "implied": implied_circle(400, 350, 330),
    "all_off_curve": all_off_circle(400, 350, 330),
    "all_off_curve_ring": all_off_circle(400, 350, 330) + all_off_circle(400, 350, 200, clockwise=True),
    "implied_ring": implied_circle(400, 350, 330) + implied_circle(400, 350, 200, clockwise=True),
    "cubic_ring": cubic_circle(400, 350, 330) + cubic_circle(400, 350, 200, clockwise=True),
    "mixed": mixed_d(),
    "mixed_with_all_off_curve_hole": mixed_d() + all_off_circle(330, 350, 120),  # the D is clockwise
}


def measure(commands):
    """(contours, |area|, bounds) of pen calls, exact for quadratics and cubics."""
    area, bounds = AreaPen(), BoundsPen(None)
    for op, pts in commands:
        getattr(area, op)(*pts)
        getattr(bounds, op)(*pts)
    return sum(op in ("closePath", "endPath") for op, _ in commands), abs(area.value), bounds.bounds


def read_back(path, char):
    with TTFont(path) as font:
        rec = RecordingPen()
        font.getGlyphSet()[font.getBestCmap()[ord(char)]].draw(rec)
        return rec.value


def assert_same_shape(got, want, what):
    n, area, box = measure(got)
    n0, area0, box0 = measure(want)
    assert n == n0, what
    assert area == pytest.approx(area0, rel=0.01), what
    assert box == pytest.approx(box0, abs=2.0), what  # integer coordinates, TrueType quadratics


@pytest.mark.parametrize("form", sorted(FORMS))
def test_each_contour_form_exports_to_otf_and_ttf(form, tmp_path):
    commands = FORMS[form]
    spec = FontSpec("Forms", glyphs=(GlyphShape("O", (), 800, outline=tuple(commands)),))
    paths = write_fonts(spec, [tmp_path / "f.otf", tmp_path / "f.ttf"])
    for path in paths:
        got = read_back(path, "O")
        assert got, (form, path.suffix)
        assert_same_shape(got, commands, (form, path.suffix))


# -- composites: a TrueType font whose glyphs are references, through the pipeline ----------


def rect(pen, x0, y0, x1, y1):
    pen.moveTo((x0, y0))
    pen.lineTo((x1, y0))
    pen.lineTo((x1, y1))
    pen.lineTo((x0, y1))
    pen.closePath()


def draw(pen, commands):
    for op, pts in commands:
        getattr(pen, op)(*pts)


def composite_font(path):
    """H drawn plainly; i = a stem + a dot component (all off-curve); o = a ring whose
    hole is a mirrored (flipped) reference; 8 = two scaled references of the ring."""
    fb = FontBuilder(1000, isTTF=True)
    order = [".notdef", "H", "stem", "dot", "ring", "disc", "hole", "i", "o", "eight"]
    fb.setupGlyphOrder(order)
    fb.setupCharacterMap({ord("H"): "H", ord("i"): "i", ord("o"): "o", ord("8"): "eight"})
    glyphs = {}
    for name in order:
        pen = TTGlyphPen(glyphs)  # components come after the glyphs they reference
        if name == "H":
            rect(pen, 50, 0, 150, 700), rect(pen, 450, 0, 550, 700), rect(pen, 150, 300, 450, 400)
        elif name == "stem":
            rect(pen, 100, 0, 200, 500)
        elif name == "dot":
            draw(pen, all_off_circle(150, 620, 60, clockwise=True))
        elif name == "ring":  # TrueType: outer clockwise
            draw(pen, all_off_circle(300, 250, 250, clockwise=True))
            draw(pen, all_off_circle(300, 250, 150))
        elif name == "disc":
            draw(pen, all_off_circle(300, 250, 250, clockwise=True))
        elif name == "hole":  # counter-clockwise: a mirrored reference makes it a counter
            draw(pen, implied_circle(0, 250, 150))
        elif name == "i":
            pen.addComponent("stem", (1, 0, 0, 1, 0, 0))
            pen.addComponent("dot", (1, 0, 0, 1, 0, 0))
        elif name == "o":  # (a glyph cannot hold both points and references)
            pen.addComponent("disc", (1, 0, 0, 1, 0, 0))
            pen.addComponent("hole", (-1, 0, 0, 1, 300, 0))
        elif name == "eight":
            pen.addComponent("ring", (0.8, 0, 0, 0.8, 60, 0))
            pen.addComponent("ring", (0.8, 0, 0, 0.8, 60, 420))  # 20 units apart
        glyphs[name] = pen.glyph()
    fb.setupGlyf(glyphs)
    fb.setupHorizontalMetrics({name: (600, 0) for name in order})
    fb.setupHorizontalHeader(ascent=900, descent=-200)
    fb.setupOS2(sCapHeight=700, sxHeight=500)
    fb.setupNameTable({"familyName": "Composites", "styleName": "Regular"})
    fb.setupPost()
    fb.save(str(path))
    return path


def test_composites_are_decomposed_into_the_font(tmp_path):
    src = composite_font(tmp_path / "composites.ttf")
    examples = pipeline.parse_spec(f"{src}:io8")
    first = examples[0]
    gen = pipeline.Generated(
        {ex.char: SynthGlyph(ex.char, "example", (), ex.outline.advance, True) for ex in examples},
        [],
        None,
        examples,
        None,
        units_per_em=first.units_per_em,
        cap_height=first.cap_height,
        ascender=900,
        descender=-200,
        x_height=500,
        family="Composites Out",
    )
    dot = measure(all_off_circle(150, 620, 60))[1]
    ring = measure(all_off_circle(300, 250, 250))[1] - measure(all_off_circle(300, 250, 150))[1]
    want = {"i": (2, 100 * 500 + dot), "o": (2, ring), "8": (4, 2 * 0.64 * ring)}
    for ext in (".otf", ".ttf"):
        out = pipeline.write_output(gen, tmp_path / f"out{ext}")
        for ch, (n0, area0) in want.items():
            got = read_back(out, ch)
            n, area, _ = measure(got)
            assert n == n0, (ext, ch)
            assert area == pytest.approx(area0, rel=0.01), (ext, ch)


def test_write_fonts_writes_what_write_font_writes(tmp_path):
    from fontsession.engine.output.export import write_font

    spec = FontSpec(
        "Forms",
        glyphs=(
            GlyphShape("O", (), 800, outline=tuple(FORMS["cubic_ring"])),
            GlyphShape("D", (), 700, outline=tuple(FORMS["mixed"])),
        ),
    )
    both = write_fonts(spec, [tmp_path / "both.otf", tmp_path / "both.ttf"])
    for path in both:
        alone = write_font(spec, tmp_path / f"alone{path.suffix}")
        for ch in "OD":
            assert read_back(path, ch) == read_back(alone, ch)


def test_a_composites_cff_charstring_draws_its_components_drawn_out(tmp_path):
    """CFF has no components: a composite's charstring is its components' programs joined
    (engine.output.fontbuild), and it draws, point for point, what drawing the components out
    gives (here, where no two segments in a row run along one line: the specialiser merges
    those, in a simple glyph's charstring as in a composite's)."""
    import numpy as np
    from fontTools.pens.recordingPen import RecordingPen
    from fontTools.ttLib import TTFont

    from fontsession.engine.output.curves import draw_contours
    from fontsession.engine.output.export import FontSpec, GlyphShape, glyph_name, write_fonts
    from fontsession.engine.output.fontbuild import build_font

    t = np.linspace(0, 2 * np.pi, 80, endpoint=False)
    o = (
        np.stack([250 + 200 * np.cos(t), 250 + 250 * np.sin(t)], 1),
        np.stack([250 + 120 * np.cos(t), 250 + 170 * np.sin(t)], 1)[::-1],
    )
    acute = np.array([[100.0, 560], [160, 560], [260, 700], [190, 700]])
    glyphs = (
        GlyphShape("o", o, 500.0),
        GlyphShape("\u00b4", (acute,), 300.0),
        GlyphShape("\u00f3", (), 500.0, components=(("o", 0.0, 0.0), ("\u00b4", 95.0, -20.0))),
        GlyphShape("\u0301", (), 0.0, components=(("\u00b4", -180.0, 0.0),)),
    )
    spec = FontSpec("Joined", glyphs=glyphs)
    (path,) = write_fonts(spec, [tmp_path / "j.otf"])
    built = build_font(spec)
    font = TTFont(path)
    gs = font.getGlyphSet()
    for name in (glyph_name("\u00f3"), glyph_name("\u0301")):
        rec = RecordingPen()
        gs[name].draw(rec)
        want = RecordingPen()
        draw_contours(built.outlines[name], want)
        pts = [p for _op, ps in rec.value for p in ps]
        assert pts == [tuple(map(float, p)) for _op, ps in want.value for p in ps], name
        assert [op for op, _ in rec.value] == [op for op, _ in want.value]
        assert font["hmtx"][name][0] == built.advances[name]
    cs = font["CFF "].cff.topDictIndex[0].CharStrings[glyph_name("\u00f3")]
    cs.decompile()
    assert cs.program[0] == 500  # the composite's own width
