"""Tests for fontsession.engine.output.specimen: PNG and SVG specimens of a font."""

from __future__ import annotations

import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[3]
try:  # the package may not be installed into the venv
    import fontsession  # noqa: F401
except ImportError:  # pragma: no cover
    sys.path.insert(0, str(ROOT))

from fontTools.fontBuilder import FontBuilder  # noqa: E402
from fontTools.pens.boundsPen import BoundsPen  # noqa: E402
from fontTools.pens.recordingPen import RecordingPen  # noqa: E402
from fontTools.pens.ttGlyphPen import TTGlyphPen  # noqa: E402
from fontTools.svgLib.path import parse_path  # noqa: E402
from PIL import Image  # noqa: E402

from fontsession.engine.output import specimen as sp  # noqa: E402
from fontsession.engine.output.specimen import render_specimen, render_text  # noqa: E402
from fontsession.errors import FontFileError  # noqa: E402

SVG_NS = "{http://www.w3.org/2000/svg}"
LORA = ROOT / "templates" / "fonts" / "lora-latin-400-normal.woff2"

UPEM = 1000
CAP = 700
NOTDEF_ADV = 500
# glyph: (advance, contours as lists of points); H is a box, O a ring
BOX = [(100, 0), (100, 700), (500, 700), (500, 0)]
RING_OUT = [(50, 0), (50, 700), (650, 700), (650, 0)]
RING_IN = [(250, 200), (450, 200), (450, 500), (250, 500)]  # opposite direction
GLYPHS = {
    "H": (600, [BOX]),
    "O": (700, [RING_OUT, RING_IN]),
    "o": (500, [[(50, 0), (50, 400), (450, 400), (450, 0)]]),
    "T": (
        600,
        [[(250, 0), (250, 600), (50, 600), (50, 700), (550, 700), (550, 600), (350, 600), (350, 0)]],
    ),  # fmt: skip
}
DRAWN = set(GLYPHS)


def build_font(path: Path, family: str = "Tiny Test") -> Path:
    order = [".notdef", "space"] + list(GLYPHS)
    fb = FontBuilder(UPEM, isTTF=True)
    fb.setupGlyphOrder(order)
    fb.setupCharacterMap({0x20: "space", **{ord(c): c for c in GLYPHS}})
    glyphs, metrics = {}, {}
    for name in order:
        pen = TTGlyphPen(None)
        if name in GLYPHS:
            adv, contours = GLYPHS[name]
            for contour in contours:
                pen.moveTo(contour[0])
                for pt in contour[1:]:
                    pen.lineTo(pt)
                pen.closePath()
        else:
            adv = NOTDEF_ADV if name == ".notdef" else 250
        glyphs[name] = pen.glyph()
        # hmtx lsb must equal the glyph's xMin (fontTools draws at lsb)
        xmin = min(x for c in GLYPHS[name][1] for x, _ in c) if name in GLYPHS else 0
        metrics[name] = (adv, xmin)
    fb.setupGlyf(glyphs)
    fb.setupHorizontalMetrics(metrics)
    fb.setupHorizontalHeader(ascent=800, descent=-200)
    fb.setupNameTable({"familyName": family, "styleName": "Regular"})
    fb.setupOS2(sTypoAscender=800, sTypoDescender=-200, usWinAscent=800, usWinDescent=200,
                sCapHeight=CAP, sxHeight=400)  # fmt: skip
    fb.setupPost()
    fb.save(str(path))
    return path


@pytest.fixture
def tiny(tmp_path) -> Path:
    return build_font(tmp_path / "tiny.ttf")


def dark(img: Image.Image) -> np.ndarray:
    return np.asarray(img.convert("L")) < 128


def bands(mask: np.ndarray) -> list[tuple[int, int]]:
    """Runs [start, end) of rows (or columns) that contain ink."""
    rows = mask.any(axis=1) if mask.ndim == 2 else mask
    out, start = [], None
    for i, v in enumerate(list(rows) + [False]):
        if v and start is None:
            start = i
        elif not v and start is not None:
            out.append((start, i))
            start = None
    return out


# --------------------------------------------------------------------------
# render_text
# --------------------------------------------------------------------------


def test_render_text_box_and_ring(tiny):
    img = render_text(tiny, "HO", 100)  # 0.1 px per unit
    assert img.mode == "L"
    base, x0 = img.info["baseline"], img.info["origin"]
    # ascender 800 → 80 px above the baseline, descender 200 → 20 px below
    assert 80 <= base <= 84
    assert 100 <= img.height <= 106
    assert 130 <= img.width <= 136  # advances 600 + 700
    ink = dark(img)
    # H: box x 10..50, y 0..70 px above the baseline
    assert ink[base - 35, x0 + 30]
    assert not ink[base - 35, x0 + 5]
    assert not ink[base - 75, x0 + 30]
    assert not ink[base + 5, x0 + 30]
    # O: ring x 65..125, hole x 85..105, y 20..50 px above the baseline
    assert not ink[base - 35, x0 + 95]  # the hole is light (nonzero rule)
    assert ink[base - 35, x0 + 75]
    assert ink[base - 10, x0 + 95]
    rows = bands(ink)
    assert len(rows) == 1 and abs((rows[0][1] - rows[0][0]) - 70) <= 1


def test_render_text_missing_glyph_leaves_its_advance(tiny):
    img = render_text(tiny, "HxH", 100)  # no 'x': a gap of .notdef's advance
    ink = dark(img)
    x0 = img.info["origin"]
    cols = bands(ink.any(axis=0))
    assert len(cols) == 2
    assert abs(cols[0][0] - (x0 + 10)) <= 1
    assert abs(cols[1][0] - (x0 + 10 + 60 + 50)) <= 1  # H advance + notdef advance


def test_render_text_empty_and_bad_size(tiny):
    img = render_text(tiny, "", 50)
    assert img.width >= 1 and not dark(img).any()
    with pytest.raises(ValueError):
        render_text(tiny, "H", 0)


# --------------------------------------------------------------------------
# PNG specimen
# --------------------------------------------------------------------------


def test_png_specimen(tiny, tmp_path):
    out = render_specimen(tiny, tmp_path / "spec.png")
    assert out == tmp_path / "spec.png" and out.exists()
    img = Image.open(out)
    img.load()
    w, h = img.size
    assert 300 <= w <= 2000 and 300 <= h <= 1500
    ink = dark(img)
    assert ink.any()
    # bands: the title, the H of "ABC…M", the O and T of "NOP…Z", the o of
    # "nop…z", the T and o's of the pangram (no glyph of "abc…m" or the digits)
    rows = bands(ink)
    assert len(rows) == 5, rows
    title, hline, oline, lower, pangram = rows
    assert title[1] < hline[0]
    s = sp.CAP_PX / CAP  # px per font unit on the alphabet lines
    assert abs((hline[1] - hline[0]) - sp.CAP_PX) <= 2  # cap height ≈ 60 px
    assert abs((oline[1] - oline[0]) - sp.CAP_PX) <= 2
    assert abs((lower[1] - lower[0]) - 400 * s) <= 2
    ps = sp.PANGRAM_CAP_PX / CAP
    assert abs((pangram[1] - pangram[0]) - sp.PANGRAM_CAP_PX) <= 2

    # the H is the 8th character: 7 missing ones before it leave .notdef gaps
    cols = bands(ink[hline[0] : hline[1]].any(axis=0))
    assert len(cols) == 1
    left = sp.MARGIN + 7 * NOTDEF_ADV * s + 100 * s
    assert abs(cols[0][0] - left) <= 2
    assert abs((cols[0][1] - cols[0][0]) - 400 * s) <= 2
    cy, cx = (hline[0] + hline[1]) // 2, (cols[0][0] + cols[0][1]) // 2
    assert ink[cy, cx]  # the box is dark at its centre
    assert not ink[cy, cols[0][0] - 3] and not ink[cy, cols[0][1] + 3]

    # the O is the 2nd character of its line: its ring's centre is light
    cols = bands(ink[oline[0] : oline[1]].any(axis=0))
    assert len(cols) == 2  # O, T
    cy, cx = (oline[0] + oline[1]) // 2, (cols[0][0] + cols[0][1]) // 2
    assert not ink[cy, cx]
    assert ink[cy, cols[0][0] + 3]
    assert abs(cols[0][0] - (sp.MARGIN + NOTDEF_ADV * s + 50 * s)) <= 2
    # T is the 7th: N, P, Q, R, S missing, O's advance 700
    t_left = sp.MARGIN + (NOTDEF_ADV + 700 + 4 * NOTDEF_ADV + 50) * s
    assert abs(cols[1][0] - t_left) <= 2

    # pangram at a smaller size: T + four o's
    cols = bands(ink[pangram[0] : pangram[1]].any(axis=0))
    assert len(cols) == 5
    assert abs((cols[0][1] - cols[0][0]) - 500 * ps) <= 2  # the T's bar
    # the bar is at the top: the T's top rows are wide, its bottom rows narrow
    t_ink = ink[pangram[0] : pangram[1], cols[0][0] : cols[0][1]]
    assert t_ink[2].sum() > 4 * t_ink[-3].sum()


def test_png_specimen_compare(tiny, tmp_path):
    other = build_font(tmp_path / "other.ttf", family="Other")
    one = Image.open(render_specimen(tiny, tmp_path / "one.png"))
    two = Image.open(render_specimen(tiny, tmp_path / "two.png", compare=other, title="A vs B"))
    assert two.width >= one.width
    assert 1.7 * one.height <= two.height <= 2.5 * one.height
    rows = bands(dark(two))
    # title, then per font: label, H, O/T, o, pangram
    assert len(rows) == 11, rows


# --------------------------------------------------------------------------
# SVG specimen
# --------------------------------------------------------------------------


def test_svg_specimen(tiny, tmp_path):
    out = render_specimen(tiny, tmp_path / "spec.svg", title="Tiny <&> specimen")
    root = ET.parse(out).getroot()
    assert root.tag == SVG_NS + "svg"
    vb = [float(v) for v in root.get("viewBox").split()]
    assert len(vb) == 4 and vb[0] == 0 and vb[1] == 0 and vb[2] > 0 and vb[3] > 0
    assert float(root.get("width")) == vb[2] and float(root.get("height")) == vb[3]

    texts = list(sp.SPECIMEN_LINES) + [sp.PANGRAM]
    expected = sum(ch in DRAWN for t in texts for ch in t)
    paths = list(root.iter(SVG_NS + "path"))
    assert len(paths) == expected == 9
    assert [p.get("data-glyph") for p in paths] == ["H", "O", "T", "o", "T", "o", "o", "o", "o"]
    # every glyph lies inside the viewBox; the H spans 60 px, y flipped
    boxes = []
    for p in paths:
        pen = BoundsPen(None)
        parse_path(p.get("d"), pen)
        boxes.append(pen.bounds)
        x0, y0, x1, y1 = pen.bounds
        assert 0 <= x0 < x1 <= vb[2] and 0 <= y0 < y1 <= vb[3]
    h_box, o_box, t_box = boxes[:3]
    assert abs((h_box[3] - h_box[1]) - sp.CAP_PX) <= 0.5
    assert abs((h_box[2] - h_box[0]) - 400 * sp.CAP_PX / CAP) <= 0.5
    assert h_box[3] < o_box[1]  # the second line is below the first (y down)
    assert abs(o_box[3] - t_box[3]) < 0.01  # same baseline
    # y flipped: the T's bar (font y 600..700) is at the top, i.e. small SVG y
    rec = RecordingPen()
    parse_path(paths[2].get("d"), rec)
    pts = [pt for _, args in rec.value for pt in args]
    bar_ends = [y for x, y in pts if x < t_box[0] + 0.01]
    assert bar_ends and all(y < t_box[1] + 0.2 * (t_box[3] - t_box[1]) for y in bar_ends)
    text = " ".join(t.text or "" for t in root.iter(SVG_NS + "text"))
    assert "Tiny <&> specimen" in text


def test_svg_specimen_compare_labels(tiny, tmp_path):
    other = build_font(tmp_path / "other.ttf", family="Other")
    root = ET.parse(render_specimen(tiny, tmp_path / "c.svg", compare=other)).getroot()
    assert len(list(root.iter(SVG_NS + "path"))) == 2 * 9
    texts = [t.text for t in root.iter(SVG_NS + "text")]
    assert texts[0] == "Tiny Test"
    assert any("Other" in t and "other.ttf" in t for t in texts)
    assert any("tiny.ttf" in t for t in texts)


# --------------------------------------------------------------------------
# errors and the real font
# --------------------------------------------------------------------------


def test_errors(tiny, tmp_path):
    with pytest.raises(FontFileError):
        render_specimen(tiny, tmp_path / "spec.jpg")
    junk = tmp_path / "junk.ttf"
    junk.write_bytes(b"not a font at all")
    with pytest.raises(FontFileError) as info:
        render_specimen(junk, tmp_path / "spec.png")
    assert "junk.ttf" in str(info.value) and "\n" not in str(info.value)
    with pytest.raises(FontFileError):
        render_specimen(tmp_path / "missing.otf", tmp_path / "spec.png")
    with pytest.raises(FontFileError):
        render_specimen(tiny, tmp_path / "spec.png", compare=junk)


@pytest.mark.skipif(not LORA.exists(), reason="template font not present")
def test_lora_specimen(tmp_path):
    out = render_specimen(LORA, tmp_path / "lora.png")
    img = Image.open(out)
    ink = dark(img)
    rows = bands(ink)
    assert len(rows) == 7  # title + 6 lines, none clipped or touching
    assert rows[-1][1] < img.height - 10
    # the capitals of the first line are ≈ 60 px high (J and Q do not reach below here)
    first = rows[1]
    assert 58 <= first[1] - first[0] <= 64
    cols = np.nonzero(ink.any(axis=0))[0]
    assert cols.min() >= 20 and cols.max() <= img.width - 20


def test_ufo_source(tmp_path):
    ufoLib2 = pytest.importorskip("ufoLib2")
    font = ufoLib2.Font()
    font.info.unitsPerEm = UPEM
    font.info.familyName = "Ufo Tiny"
    font.info.ascender, font.info.descender = 800, -200
    glyph = font.newGlyph("H")
    glyph.unicodes = [ord("H")]
    glyph.width = 600
    pen = glyph.getPen()
    pen.moveTo(BOX[0])
    for pt in BOX[1:]:
        pen.lineTo(pt)
    pen.closePath()
    font.save(tmp_path / "tiny.ufo")
    img = render_text(tmp_path / "tiny.ufo", "H", 100)
    ink = dark(img)
    assert ink[img.info["baseline"] - 35, img.info["origin"] + 30]
    root = ET.parse(render_specimen(tmp_path / "tiny.ufo", tmp_path / "u.svg")).getroot()
    assert len(list(root.iter(SVG_NS + "path"))) == 1
    assert [t.text for t in root.iter(SVG_NS + "text")] == ["Ufo Tiny"]


def test_typeset_specimen_adds_kerned_lines_and_advance_ticks(tmp_path):
    """With typeset=True: the typeset lines and the spacing words, set with
    the font's pair kerning, every advance marked by a tick."""
    import numpy as np

    from fontsession.engine.output.export import FontSpec, GlyphShape, write_font

    def box(x0, x1, y1=700):
        return np.array([[x0, 0], [x1, 0], [x1, y1], [x0, y1]], float)

    glyphs = tuple(GlyphShape(c, (box(50, 450),), 500) for c in "AVHNmniu")
    font = write_font(FontSpec("Kerned", glyphs=glyphs, kerning=(("A", "V", -200),)), tmp_path / "k.otf")
    plain = ET.parse(render_specimen(font, tmp_path / "plain.svg")).getroot()
    typeset = ET.parse(render_specimen(font, tmp_path / "typeset.svg", typeset=True)).getroot()
    assert not list(plain.iter(SVG_NS + "line"))
    ticks = [float(t.get("x1")) for t in typeset.iter(SVG_NS + "line")]
    drawn = [c for c in sp.SPACING_WORDS if c in "AVHNmniu"]
    assert len(ticks) == len(drawn) + 1  # one per glyph and the end of the line
    # in HAVANA the V follows the A 300 units on (500 − 200), every other glyph 500
    s = sp.CAP_PX / 700
    gaps = np.diff(ticks)
    word = [c for c in "HAVANA"]
    start = len([c for c in "minimum" if c in "AVHNmniu"])
    havana = gaps[start : start + len(word) - 1]
    assert havana == pytest.approx([500 * s, 300 * s, 500 * s, 500 * s, 500 * s], abs=0.05)
