"""`fontsession generate` end to end: real fonts out, opened again and checked inside."""

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pathops
import pytest
import ufoLib2
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.recordingPen import DecomposingRecordingPen
from fontTools.ttLib import TTFont
from helpers import warm_cache

from fontsession.engine.glyphs.catalog import templates_dir
from fontsession.engine.glyphs.outline import open_font

FONTS = templates_dir() / "fonts"
# A small database keeps the cold conversion in CI to a few seconds; Lora and
# Roboto stay out of it, so the examples are fonts the database does not hold.
DATABASE = ["open-sans", "merriweather", "pt-serif", "roboto-slab", "nunito", "playfair-display"]
LORA = FONTS / "lora-latin-400-normal.woff2"
ROBOTO = FONTS / "roboto-latin-400-normal.woff2"
CHARS = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    root = tmp_path_factory.mktemp("generate")
    db = root / "templates"
    db.mkdir()
    for name in DATABASE:
        shutil.copy(FONTS / f"{name}-latin-400-normal.woff2", db)
        shutil.copy(FONTS / f"{name}-latin-ext-400-normal.woff2", db)  # its other subset (Latin Extended-A)
    return {"root": root, "db": db, "cache": warm_cache(root / "cache.sqlite")}


def run(env, *args):
    e = dict(os.environ, FONTSESSION_CACHE=str(env["cache"]))
    return subprocess.run(
        [sys.executable, "-m", "fontsession.cli", *map(str, args)], capture_output=True, text=True, env=e, timeout=900
    )


def generate(env, out, *examples, extra=()):
    args = ["generate", "-o", out, "--templates", env["db"], "--json", *extra]
    for ex in examples:
        args += ["--example", ex]
    res = run(env, *args)
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout)


@pytest.fixture(scope="module")
def otf(env):
    out = env["root"] / "lora-a.otf"
    report = generate(env, out, f"{LORA}:A")
    return out, report


def glyph_paths(font: TTFont):
    gs = font.getGlyphSet()
    cmap = font.getBestCmap()
    out = {}
    for code, name in cmap.items():
        path = pathops.Path()
        rec = DecomposingRecordingPen(gs)  # accented letters are composites
        gs[name].draw(rec)
        rec.replay(path.getPen())
        out[chr(code)] = path
    return out


def test_report(otf):
    _, report = otf
    for key in ("skin_weights", "skeleton_weights", "top_templates", "penalty", "seconds", "generated", "failed"):
        assert key in report
    assert sum(report["skin_weights"].values()) == pytest.approx(1.0, abs=1e-4)
    assert sum(report["skeleton_weights"].values()) == pytest.approx(1.0, abs=1e-4)
    assert set(report["skin_weights"]) <= {f"{n}-latin-400-normal" for n in DATABASE}
    assert report["top_templates"][0] == max(report["skin_weights"], key=report["skin_weights"].get)
    # letters, digits and every modelled punctuation mark and accent
    from fontsession.engine.conversion.templates import modelled_chars

    assert set(CHARS) <= set(report["generated"]) == set(modelled_chars()) and report["failed"] == ""
    assert {"load", "convert", "skeleton_match", "style_match", "generate", "write"} <= set(report["seconds"])
    assert report["penalty"] >= 0


def test_report_counts_the_characters_the_font_maps(otf):
    path, report = otf
    assert report["characters"] == len(TTFont(path).getBestCmap()) > len(report["generated"])


def test_otf_has_every_glyph_closed_oriented_and_sane(otf):
    path, _ = otf
    font = TTFont(path)
    assert "CFF " in font
    assert font["head"].unitsPerEm == open_font(LORA).units_per_em
    cmap = font.getBestCmap()
    assert set(CHARS) | {" "} <= {chr(c) for c in cmap}
    assert font["name"].getDebugName(1).startswith("Fontsession")
    paths = glyph_paths(font)
    cap = open_font(LORA).cap_height
    for ch in CHARS:
        p = paths[ch]
        assert p.area > 0.002 * cap * cap, f"{ch} is (nearly) empty"
        # closed contours that do not cross themselves: simplifying changes nothing
        simple = pathops.Path()
        p.draw(simple.getPen())
        simple.simplify(fix_winding=False, keep_starting_points=True)
        assert simple.area == pytest.approx(p.area, rel=1e-3), f"{ch} overlaps or crosses itself"
        assert p.clockwise is False, f"{ch}: CFF outer contours run counter-clockwise"
        xmin, ymin, xmax, ymax = p.bounds
        assert -0.4 * cap < ymin and ymax < 1.5 * cap, f"{ch} is out of the line"
        assert font["hmtx"][cmap[ord(ch)]][0] > 0.85 * (xmax - xmin) > 0  # A, V, f overhang a little, as in Lora
    # capitals stand on the baseline and reach the cap height
    assert paths["H"].bounds[1] == pytest.approx(0, abs=0.03 * cap)
    assert paths["H"].bounds[3] == pytest.approx(cap, abs=0.05 * cap)
    # text set in it is spaced: a space, and advances neither tiny nor huge
    adv = [font["hmtx"][cmap[ord(c)]][0] for c in CHARS]
    assert 0.2 * cap < min(adv) and max(adv) < 2.0 * cap
    assert 0 < font["hmtx"][cmap[32]][0] < cap


def test_the_example_is_kept_as_given(otf):
    path, _ = otf
    font = TTFont(path)
    src = TTFont(LORA)

    def bounds(f, ch):
        pen = BoundsPen(f.getGlyphSet())
        f.getGlyphSet()[f.getBestCmap()[ord(ch)]].draw(pen)
        return np.array(pen.bounds)

    assert np.allclose(bounds(font, "A"), bounds(src, "A"), atol=2.0)
    a = pathops.Path()
    font.getGlyphSet()[font.getBestCmap()[65]].draw(a.getPen())
    b = pathops.Path()
    pen = DecomposingRecordingPen(src.getGlyphSet())
    src.getGlyphSet()[src.getBestCmap()[65]].draw(pen)
    pen.replay(b.getPen())
    b.simplify()
    assert a.area == pytest.approx(b.area, rel=0.01)


def test_otf_and_ttf_pass_the_sanitizer(env, otf):
    ots = pytest.importorskip("ots")
    ttf = env["root"] / "lora-a.ttf"
    generate(env, ttf, f"{LORA}:A")
    for path in (otf[0], ttf):
        res = ots.sanitize(str(path), capture_output=True)
        assert res.returncode == 0, res.stderr
    font = TTFont(ttf)
    assert "glyf" in font
    paths = glyph_paths(font)
    assert all(paths[ch].clockwise for ch in "HOo"), "TrueType outer contours run clockwise"
    o = font["glyf"][font.getBestCmap()[ord("O")]]
    assert o.numberOfContours == 2


def test_ufo(env):
    out = env["root"] / "roboto.ufo"
    generate(env, out, f"{ROBOTO}:Rag")
    ufo = ufoLib2.Font.open(out)
    assert ufo.info.unitsPerEm == 2048
    have = {chr(g.unicodes[0]) for g in ufo if g.unicodes}
    assert set(CHARS) <= have
    blank = {0x20, 0xA0}
    assert all(
        len(ufo[name].contours) + len(ufo[name].components) > 0
        for name in ufo.keys()  # noqa: SIM118 -- a ufoLib2 Font iterates over its glyphs, not their names
        if ufo[name].unicodes and ufo[name].unicodes[0] not in blank
    )
    assert all(len(ufo[name].contours) > 0 for name in ufo.keys() if name in set(CHARS))  # noqa: SIM118


def test_examples_from_fonts_of_different_units_per_em(env):
    """Roboto (2048 units) and Lora (1000): both in cap units, output in the first's frame."""
    out = env["root"] / "mixed.otf"
    report = generate(env, out, f"{ROBOTO}:A", f"{LORA}:g")
    font = TTFont(out)
    assert font["head"].unitsPerEm == 2048
    roboto_cap = open_font(ROBOTO).cap_height
    lora = open_font(LORA)
    g = glyph_paths(font)["g"]
    # Lora's g, brought to Roboto's cap height: its height scales by the cap ratio
    pen = BoundsPen(TTFont(LORA).getGlyphSet())
    TTFont(LORA).getGlyphSet()[TTFont(LORA).getBestCmap()[ord("g")]].draw(pen)
    lora_h = (pen.bounds[3] - pen.bounds[1]) / lora.cap_height
    assert (g.bounds[3] - g.bounds[1]) / roboto_cap == pytest.approx(lora_h, rel=0.02)
    assert report["failed"] == ""


def test_specimens(env):
    from PIL import Image

    png = env["root"] / "spec.png"
    generate(env, png, f"{LORA}:A")
    img = np.asarray(Image.open(png).convert("L"))
    assert img.shape[0] > 200 and img.shape[1] > 400 and (img < 100).mean() > 0.01
    svg = env["root"] / "spec.svg"
    generate(env, svg, f"{LORA}:A")
    assert svg.read_text().count("<path") >= len(CHARS)


def test_svg_example(env):
    drawing = env["root"] / "o.svg"
    drawing.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">'
        '<path fill-rule="evenodd" d="M10 10 H90 V90 H10 Z M30 30 V70 H70 V30 Z"/></svg>'
    )
    out = env["root"] / "square.otf"
    report = generate(env, out, f"o={drawing}")
    assert set(CHARS) <= set(report["generated"])
    font = TTFont(out)
    o = glyph_paths(font)["o"]
    assert o.area == pytest.approx((80 * 80 - 40 * 40) * (o.bounds[3] - o.bounds[1]) ** 2 / 80**2, rel=0.02)


@pytest.mark.parametrize(
    "example, words",
    [
        (f"{LORA}:é", ["é"]),
        ("é=missing.svg", ["missing.svg"]),
    ],
)
def test_bad_examples(env, example, words):
    res = run(env, "generate", "-o", env["root"] / "bad.otf", "--templates", env["db"], "--example", example)
    assert res.returncode != 0 and "Traceback" not in res.stderr
    # one line says what is wrong (beside the progress of a first run's template conversion)
    lines = [ln for ln in res.stderr.strip().splitlines() if not ln.startswith("converting templates:")]
    assert len(lines) == 1 and all(w in lines[0] for w in words)
    assert not (env["root"] / "bad.otf").exists()


def test_svg_without_a_filled_path_and_open_path(env):
    empty = env["root"] / "empty.svg"
    empty.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><path fill="none" d="M0 0 L5 5"/></svg>'
    )
    opened = env["root"] / "open.svg"
    opened.write_text('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><path d="M1 1 L9 1 L9 9"/></svg>')
    for path, word in ((empty, "no filled"), (opened, "open")):
        res = run(env, "generate", "-o", env["root"] / "bad.otf", "--templates", env["db"], "--example", f"A={path}")
        assert res.returncode != 0 and "Traceback" not in res.stderr
        assert word in res.stderr and len(res.stderr.strip().splitlines()) == 1


def test_a_drawing_that_does_not_fit_says_what_is_wrong(env):
    ring = env["root"] / "ring.svg"
    ring.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">'
        '<path fill-rule="evenodd" d="M10 10 H90 V90 H10 Z M30 30 V70 H70 V30 Z"/></svg>'
    )
    res = run(env, "generate", "-o", env["root"] / "bad.otf", "--templates", env["db"], "--example", f"H={ring}")
    assert res.returncode != 0 and "Traceback" not in res.stderr
    assert "'H'" in res.stderr and "counter" in res.stderr


def test_unknown_output_format(env):
    res = run(env, "generate", "-o", env["root"] / "x.doc", "--templates", env["db"], "--example", f"{LORA}:A")
    assert res.returncode != 0 and "x.doc" in res.stderr and "Traceback" not in res.stderr


SENTENCE = "Hello, world! \u00c7a va? \u00d1and\u00fa \u2014 42% \u00abd\u00e9j\u00e0\u00bb"


def shaper(path):
    import io

    hb = pytest.importorskip("uharfbuzz")
    sfnt = io.BytesIO()
    TTFont(path).save(sfnt)
    return hb, hb.Font(hb.Face(hb.Blob(sfnt.getvalue())))


def shape(hb, font, text, kern=True):
    buf = hb.Buffer()
    buf.add_str(text)
    buf.guess_segment_properties()
    hb.shape(font, buf, {"kern": kern})
    return buf


@pytest.mark.parametrize("ext", [".otf", ".ttf"])
def test_a_font_people_can_type_with(env, ext):
    from fontsession.engine.conversion.templates import OUTPUT_CHARSET
    from fontsession.engine.glyphs.font_facts import kerning_pairs, read_font_facts

    path = env["root"] / f"typing{ext}"
    report = generate(env, path, f"{LORA}:A")
    font = TTFont(path)
    assert set(OUTPUT_CHARSET) <= {chr(c) for c in font.getBestCmap()}
    hb, hb_font = shaper(path)
    buf = shape(hb, hb_font, SENTENCE)
    assert [i.codepoint for i in buf.glyph_infos if i.codepoint == 0] == []
    # every accented letter is drawn: its base plus a mark above (or below) it
    paths = glyph_paths(font)
    for acc, base in (("\u00e9", "e"), ("\u00c7", "C"), ("\u00d1", "N"), ("\u00fa", "u")):
        assert paths[acc].area > paths[base].area * 1.02
        if acc == "\u00c7":
            assert paths[acc].bounds[1] < paths[base].bounds[1] - 0.05 * open_font(LORA).cap_height
        else:
            assert paths[acc].bounds[3] > paths[base].bounds[3] + 0.05 * open_font(LORA).cap_height
    # kerning: hundreds of pairs, in the direction of the weightiest templates
    cap = open_font(LORA).cap_height
    pairs = kerning_pairs(read_font_facts(path, OUTPUT_CHARSET, cap)["kerning"])
    assert len(pairs) >= 300
    top = max(report["skin_weights"], key=report["skin_weights"].get)
    top_font = env["db"] / f"{top}.woff2"  # a folder of fonts: ids are the file names
    theirs = {
        (a, b): v
        for a, b, v in kerning_pairs(read_font_facts(top_font, "AVToyLT", open_font(top_font).cap_height)["kerning"])
    }
    ours = {(a, b): v for a, b, v in pairs}
    for pair in [("A", "V"), ("T", "o"), ("L", "T")]:
        if theirs.get(pair, 0) < -0.02:
            assert ours.get(pair, 0) < 0, pair
        kerned = sum(p.x_advance for p in shape(hb, hb_font, "".join(pair)).glyph_positions)
        loose = sum(p.x_advance for p in shape(hb, hb_font, "".join(pair), kern=False).glyph_positions)
        assert kerned - loose == pytest.approx(ours.get(pair, 0) * cap, abs=1)
