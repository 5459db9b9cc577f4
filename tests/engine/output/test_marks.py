"""Mark attachment (engine.output.marks): anchors from blended placements, the mark/mkmk lookups
and GDEF the binary fonts carry, the UFO's feature text — on small fonts of boxes whose
positions are known, opened again and shaped."""

from __future__ import annotations

import io

import numpy as np
import pytest
from fontTools.ttLib import TTFont

from fontsession.engine.output.export import FontSpec, GlyphShape, glyph_name, write_fonts
from fontsession.engine.output.marks import anchors, mark_class, mark_feature, split_offsets
from fontsession.engine.output.typesetting import DEFAULT_GAP, combining, composites, shape_bounds

CAP = 700.0


def rect(x0, y0, x1, y1) -> np.ndarray:
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=np.float64)


def test_split_offsets_recovers_a_base_term_plus_a_mark_term():
    rng = np.random.default_rng(3)
    base = {b: rng.normal(size=2) for b in "aeoAE"}
    mark = {m: rng.normal(size=2) for m in "´`ˆ"}
    mean = np.mean([mark[m] for b in base for m in mark], axis=0)
    rows = [(b, m, *(base[b] + mark[m])) for b in base for m in mark]
    got_b, got_m, residual = split_offsets(rows)
    assert residual < 1e-9
    for m in mark:  # the marks' terms are centred, the bases' take the rest
        assert np.allclose(got_m[m], mark[m] - mean)
    for b in base:
        assert np.allclose(got_b[b], base[b] + mean)
    assert split_offsets([]) == ({}, {}, 0.0)


def font_shapes():
    """Boxes: ``o`` (x-height 500), ``O`` (cap height), ``´ ¨ ¸ ˛`` and their combining marks."""
    shapes = {
        "o": GlyphShape("o", (rect(50, 0, 450, 500),), 500.0),
        "O": GlyphShape("O", (rect(50, 0, 650, 700),), 700.0),
        "x": GlyphShape("x", (rect(40, 0, 460, 500),), 500.0),
        "\u00b4": GlyphShape("\u00b4", (rect(100, 560, 220, 700),), 320.0),
        "\u00a8": GlyphShape("\u00a8", (rect(60, 560, 300, 640),), 360.0),
        "\u00b8": GlyphShape("\u00b8", (rect(80, -200, 180, 0),), 260.0),
        "\u02db": GlyphShape("\u02db", (rect(60, -220, 200, 20),), 260.0),
    }
    shapes.update(combining(shapes, "\u0301\u0308\u0327\u0328"))
    return shapes


#: Blended placements (cap heights): dx of the mark's ink centre from the base's, the gap dy.
PLACEMENTS = {
    "\u00f3": ("o", "\u00b4", 0.03, 0.05),  # ó
    "\u00f6": ("o", "\u00a8", -0.01, 0.07),  # ö
    "\u00d3": ("O", "\u00b4", 0.04, 0.03),  # Ó
    "\u00d6": ("O", "\u00a8", 0.0, 0.05),  # Ö
    "\u01eb": ("o", "\u02db", 0.2, 0.02),  # ǫ: an ogonek under the right of the bowl
}


def attach(shapes, marks, bases, base: str, mark: str):
    """Where a mark glyph's ink lands on ``base`` by the anchors: its ink box."""
    m = {c: (cls, x, y) for c, cls, x, y in marks}
    cls, mx, my = m[mark]
    bx, by = next((x, y) for c, k, x, y in bases if c == base and k == cls)
    box = shape_bounds(shapes[mark], shapes)
    return box[0] + bx - mx, box[1] + by - my, box[2] + bx - mx, box[3] + by - my


def test_a_base_with_a_combining_mark_lands_where_its_composite_puts_the_mark():
    """Offsets that are a term per base plus one per mark: the anchors reproduce every
    composite exactly, the ogonek's measured from the base's right edge."""
    shapes = font_shapes()
    rows = [(b, m, dx, dy) for b, m, dx, dy in PLACEMENTS.values() if m != "\u02db"]
    assert split_offsets(rows)[2] < 1e-9  # the acute sits 0.04 right of the dieresis, 0.02 lower, on both
    made = composites(shapes, PLACEMENTS, "".join(PLACEMENTS), CAP)
    all_shapes = {**shapes, **made}
    marks, bases, _ = anchors(all_shapes, PLACEMENTS, CAP, lambda g: shape_bounds(g, all_shapes))
    for ch, (b, m, _dx, _dy) in PLACEMENTS.items():
        comb = {"\u00b4": "\u0301", "\u00a8": "\u0308", "\u02db": "\u0328"}[m]
        got = attach(all_shapes, marks, bases, b, comb)
        _, (mark_name, tx, ty) = made[ch].components
        want = shape_bounds(shapes[mark_name])
        want = (want[0] + tx, want[1] + ty, want[2] + tx, want[3] + ty)
        assert np.allclose(got, want, atol=1e-6), ch


def test_letters_no_template_builds_on_take_their_cases_mean_and_marks_stack():
    shapes = font_shapes()
    marks, bases, stacks = anchors(shapes, PLACEMENTS, CAP, lambda g: shape_bounds(g, shapes))
    x_top = next((x, y) for c, k, x, y in bases if c == "x" and k == "top")
    o_top = next((x, y) for c, k, x, y in bases if c == "o" and k == "top")
    assert x_top[1] - 500 == pytest.approx(o_top[1] - 500)  # o is the only lowercase letter built on
    assert x_top[0] == pytest.approx(250 + (o_top[0] - 250))
    assert {c for c, k, _, _ in stacks} == {"\u0301", "\u0308"}  # top marks stack; cedilla, ogonek do not
    top = {c: (x, y) for c, k, x, y in stacks}
    acute = shape_bounds(shapes["\u0301"], shapes)
    assert top["\u0301"][1] > acute[3]  # the next mark attaches above this one
    assert mark_class("\u00b8") == "cedilla" and mark_class("\u02db") == "ogonek" and mark_class("\u00b4") == "top"


def test_without_placements_the_marks_sit_centred_a_default_gap_away():
    shapes = font_shapes()
    marks, bases, _ = anchors(shapes, {}, CAP, lambda g: shape_bounds(g, shapes))
    got = attach(shapes, marks, bases, "x", "\u0301")
    assert got[1] == pytest.approx(500 + DEFAULT_GAP * CAP)
    assert 0.5 * (got[0] + got[2]) == pytest.approx(250)
    assert anchors({"o": shapes["o"]}, PLACEMENTS, CAP, shape_bounds) == ((), (), ())


@pytest.fixture(scope="module")
def marked(tmp_path_factory):
    shapes = font_shapes()
    made = composites(shapes, PLACEMENTS, "".join(PLACEMENTS), CAP)
    all_shapes = {**shapes, **made}
    marks, bases, stacks = anchors(all_shapes, PLACEMENTS, CAP, lambda g: shape_bounds(g, all_shapes))
    spec = FontSpec(
        "Mark Test",
        glyphs=tuple(all_shapes.values()),
        kerning=(("o", "x", -30.0),),
        marks=marks,
        bases=bases,
        mark_bases=stacks,
    )
    out = tmp_path_factory.mktemp("marks")
    return spec, write_fonts(spec, [out / "m.otf", out / "m.ttf", out / "m.ufo"])


def _shape(path, text):
    hb = pytest.importorskip("uharfbuzz")
    font = hb.Font(hb.Face(hb.Blob.from_file_path(str(path))))
    buf = hb.Buffer()
    buf.add_str(text)
    buf.guess_segment_properties()
    hb.shape(font, buf, {})
    return [(i.codepoint, p.x_offset, p.y_offset, p.x_advance) for i, p in zip(buf.glyph_infos, buf.glyph_positions)]


def test_harfbuzz_attaches_and_stacks_by_the_anchors(marked):
    spec, (otf, ttf, _ufo) = marked
    for path in (otf, ttf):
        font = TTFont(path)
        order = font.getGlyphOrder()
        got = _shape(path, "x\u0308\u0301")
        assert [order[g] for g, *_ in got] == ["x", glyph_name("\u0308"), glyph_name("\u0301")]
        (_, _, _, adv_x), (_, dx1, dy1, adv1), (_, dx2, dy2, adv2) = got
        assert adv1 == adv2 == 0
        marks = {c: (x, y) for c, _k, x, y in spec.marks}
        bases = {(c, k): (x, y) for c, k, x, y in spec.bases}
        stacks = {c: (x, y) for c, _k, x, y in spec.mark_bases}
        # the diaeresis by x's top anchor, the acute by the diaeresis' mkmk anchor
        want1 = np.subtract(bases[("x", "top")], marks["\u0308"]) - (adv_x, 0)
        assert (dx1, dy1) == tuple(np.round(want1).astype(int))
        want2 = want1 + np.subtract(stacks["\u0308"], marks["\u0301"])
        assert abs(dx2 - want2[0]) <= 1 and abs(dy2 - want2[1]) <= 1
        # a cedilla between them does not break the stack (mark filtering sets)
        got = _shape(path, "x\u0308\u0327\u0301")
        assert got[3][1:3] == (dx2, dy2)


def test_the_gpos_bytes_with_marks_are_the_table_fonttools_builds(marked):
    """The mark lookups compiled into ``gpos_data``'s table: decompiled, the same table that
    fontTools builds and compiles from the same lookups and classes."""
    from fontTools.misc.xmlWriter import XMLWriter
    from fontTools.ttLib import newTable

    from fontsession.engine.output.fontbuild import build_font
    from fontsession.engine.output.kerning import build_gpos_fonttools, gpos_data, lookup_data
    from fontsession.engine.output.marks import mark_lookups

    spec, (otf, *_) = marked
    font = TTFont(otf)
    built = build_font(spec)
    lookups = mark_lookups(spec, built.cmap, font)
    kc = built.kern_classes()
    glyph_map = font.getReverseGlyphMap()
    data = gpos_data(kc, glyph_map, [(t, lookup_data(lk, font)) for t, lk in lookups], 0x8)
    reference = build_gpos_fonttools(kc, glyph_map, lookups, 0x8).compile(font)

    def xml(raw):
        table = newTable("GPOS")
        table.decompile(raw, font)
        out = io.StringIO()
        table.toXML(XMLWriter(out), font)
        return out.getvalue()

    assert xml(data) == xml(reference)
    assert xml(font["GPOS"].compile(font)) == xml(reference)  # what the written font holds


def test_the_ufo_feature_text_compiles_to_the_same_attachment(marked):
    from fontTools.feaLib.builder import addOpenTypeFeaturesFromString

    spec, (otf, _ttf, ufo) = marked
    import ufoLib2

    text = ufoLib2.Font.open(ufo).features.text
    font = TTFont(otf)
    for tag in ("GPOS", "GDEF"):
        del font[tag]
    addOpenTypeFeaturesFromString(font, text)
    again = otf.with_name("again.otf")
    font.save(again)
    for s in ("x\u0308\u0301", "o\u0328", "O\u0301\u0308", "x\u0308\u0327\u0301"):
        assert _shape(again, s) == _shape(otf, s), s
    assert mark_feature(spec, {}) == ""
