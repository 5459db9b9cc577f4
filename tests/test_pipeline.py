"""Examples in, models out (fontsession.pipeline: parse_spec, convert_example; DESIGN §5).

``FONTFILE:CHARS`` and ``CHAR=FILE.svg`` give example glyphs with what is
known about them; anything else is a :class:`SpecError`; a glyph that does not
fit its skeleton model is a :class:`GlyphError` that names the character and
says why.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import FONTS, svg, template_set

from fontsession.engine.blending.morph import TemplateSet
from fontsession.engine.glyphs.outline import open_font
from fontsession.errors import FontFileError, FontsessionError, GlyphError, SpecError
from fontsession.pipeline import ExampleGlyph, convert_example, parse_spec

ROBOTO = FONTS / "roboto-latin-400-normal.woff2"
ROBOTO_ITALIC = FONTS / "roboto-latin-400-italic.woff2"
LORA = FONTS / "lora-latin-400-normal.woff2"
IDS = ["roboto-latin-400-normal", "lora-latin-400-normal", "roboto-latin-900-normal"]
RING = '<path fill-rule="evenodd" d="M10 10H90V90H10Z M30 30H70V70H30Z"/>'
SQUARE = '<path d="M10 10H90V90H10Z"/>'


@pytest.fixture(scope="module")
def ts() -> TemplateSet:
    return template_set(IDS, "AHgo")


# -- parse_spec -------------------------------------------------------------------------------


def test_font_spec_gives_one_example_per_char():
    font = open_font(ROBOTO)
    exs = parse_spec(f"{ROBOTO}:ABC")
    assert [e.char for e in exs] == ["A", "B", "C"]
    for e in exs:
        assert isinstance(e, ExampleGlyph)
        assert e.cap_height == font.cap_height == 1456.0
        assert e.units_per_em == font.units_per_em
        assert e.italic is False
        assert e.family == font.family
        assert e.ascender == font.ascender and e.descender == font.descender
        assert e.model is None
        assert e.char in e.source and ROBOTO.name in e.source
        assert e.outline == font.outline(e.char)
    assert exs[0].outline != exs[1].outline


def test_font_spec_knows_italics():
    exs = parse_spec(f"{ROBOTO_ITALIC}:Ag")
    assert len(exs) == 2
    assert all(e.italic is True for e in exs)
    assert parse_spec(f"{LORA}:A")[0].cap_height == open_font(LORA).cap_height == 700.0


def test_font_spec_path_may_contain_colons(tmp_path):
    d = tmp_path / "a:b"
    d.mkdir()
    copy = d / "font.woff2"
    copy.write_bytes(ROBOTO.read_bytes())
    exs = parse_spec(f"{copy}:Ho")
    assert [e.char for e in exs] == ["H", "o"]


def test_svg_spec_gives_one_example(tmp_path):
    p = svg(tmp_path, RING)
    exs = parse_spec(f"o={p}")
    assert len(exs) == 1
    e = exs[0]
    assert e.char == "o"
    assert e.italic is None  # a drawing's posture is not known
    assert str(p) in e.source and "o" in e.source
    assert e.outline.contour_count == 2
    xmin, ymin, xmax, ymax = e.outline.bounds()
    assert ymin == pytest.approx(0.0, abs=1e-9) and ymax == pytest.approx(1.0, abs=1e-9)
    assert e.outline.area() == pytest.approx(1.0 - 0.25, rel=1e-6)  # (80² - 40²) / 80²


@pytest.mark.parametrize(
    "spec",
    [
        "hello",
        "",
        "AB",
        "ABC=x.svg",
        "=x.svg",
        f"{ROBOTO}:",
        ":ABC",
        "just some words",
    ],
)
def test_nonsense_specs_raise_spec_error(spec):
    with pytest.raises(SpecError) as info:
        parse_spec(spec)
    msg = str(info.value)
    assert "\n" not in msg
    assert "FONTFILE:CHARS" in msg and "CHAR=FILE.svg" in msg


def test_missing_files_raise_font_file_error(tmp_path):
    with pytest.raises(FontFileError) as info:
        parse_spec(f"{tmp_path / 'nope.woff2'}:ABC")
    assert "nope.woff2" in str(info.value)
    with pytest.raises(FontFileError) as info:
        parse_spec(f"A={tmp_path / 'nope.svg'}")
    assert "nope.svg" in str(info.value)


def test_not_a_font_raises_font_file_error(tmp_path):
    bad = tmp_path / "bad.ttf"
    bad.write_bytes(b"this is not a font at all")
    with pytest.raises(FontFileError):
        parse_spec(f"{bad}:A")


def test_a_char_the_font_lacks_raises_glyph_error():
    with pytest.raises(GlyphError) as info:
        parse_spec(f"{ROBOTO}:A\u4e00")
    assert "\u4e00" in str(info.value) or "U+4E00" in str(info.value)


# -- convert_example ----------------------------------------------------------------------------


def test_a_fitting_drawing_converts(tmp_path, ts):
    ex = parse_spec(f"o={svg(tmp_path, RING)}")[0]
    gm = convert_example(ex, ts)
    assert gm.compatible and gm.char == "o" and gm.variant == "default"
    assert gm.skin.shape == ts.stack("o", "default").skins.shape[1:]
    assert np.isfinite(gm.skin).all()


def test_a_font_example_converts_into_a_variant_the_templates_have(ts):
    for ch in "AHg":
        ex = parse_spec(f"{LORA}:{ch}")[0]
        gm = convert_example(ex, ts)
        assert gm.compatible and gm.char == ch
        assert ts.stack(ch, gm.variant) is not None


@pytest.mark.parametrize(
    "char,body,why",
    [
        ("A", SQUARE, "counter"),  # A has a counter, a plain square none
        ("H", RING, "counter"),  # H has none, a ring one
        ("o", SQUARE, "counter"),
    ],
)
def test_a_glyph_that_cannot_fit_raises_glyph_error(tmp_path, ts, char, body, why):
    ex = parse_spec(f"{char}={svg(tmp_path, body)}")[0]
    with pytest.raises(GlyphError) as info:
        convert_example(ex, ts)
    msg = str(info.value)
    assert f"'{char}'" in msg  # names the character
    assert why in msg  # and says why
    assert "glyph.svg" in msg  # and where it came from
    assert "\n" not in msg


def test_a_char_without_a_skeleton_model_raises_glyph_error(tmp_path, ts):
    ex = parse_spec(f"&={svg(tmp_path, SQUARE)}")[0]
    with pytest.raises(GlyphError, match="no skeleton model for '&'"):
        convert_example(ex, ts)


def test_a_fitting_glyph_no_template_has_raises_glyph_error(tmp_path):
    no_o = template_set(IDS, "AH")
    ex = parse_spec(f"o={svg(tmp_path, RING)}")[0]
    with pytest.raises(GlyphError) as info:
        convert_example(ex, no_o)
    msg = str(info.value)
    assert "'o'" in msg and "no template" in msg


def test_message_says_when_the_fitting_variant_has_no_template():
    lora_only = template_set(["lora-latin-400-normal"], "g")  # double-storey g only
    assert [s.variant for s in lora_only.variants("g")] == ["double"]
    ex = parse_spec(f"{ROBOTO}:g")[0]  # single-storey g
    with pytest.raises(GlyphError) as info:
        convert_example(ex, lora_only)
    msg = str(info.value)
    assert "single" in msg and "no template" in msg


def test_errors_are_fontsession_errors(tmp_path, ts):
    for call in (
        lambda: parse_spec("nonsense"),
        lambda: parse_spec(f"{tmp_path / 'x.otf'}:A"),
        lambda: convert_example(parse_spec(f"A={svg(tmp_path, SQUARE)}")[0], ts),
    ):
        with pytest.raises(FontsessionError):
            call()


def test_family_names_are_unique_per_export_and_fit_31_characters():
    from types import SimpleNamespace

    from fontsession.pipeline import _unique_family

    def gen(sources, w):
        w = np.asarray(w, float)
        return SimpleNamespace(
            examples=[SimpleNamespace(source=s) for s in sources],
            estimate=SimpleNamespace(skin_weights=w, skeleton_weights=w),
        )

    a = _unique_family("Fontsession Roboto Slab", gen(["roboto.woff2:A"], [0.5, 0.5]))
    assert a == _unique_family("Fontsession Roboto Slab", gen(["roboto.woff2:A"], [0.5, 0.5]))
    assert a != _unique_family("Fontsession Roboto Slab", gen(["roboto.woff2:A"], [0.6, 0.4]))
    assert a != _unique_family("Fontsession Roboto Slab", gen(["roboto.woff2:R"], [0.5, 0.5]))
    assert a.startswith("Fontsession Roboto Slab ")
    long = _unique_family("Fontsession Roboto Slab", gen(["x:A"], [1.0]), "SemiBold Italic")
    assert len(f"{long} SemiBold Italic") <= 31 and long.split()[0] in ("Fontsession", "FS")
    bold = _unique_family("Fontsession Roboto Slab", gen(["x:A"], [1.0]), "SemiBold")
    assert len(f"{bold} SemiBold") <= 31 and bold.startswith("Fontsession ")
