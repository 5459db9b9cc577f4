"""A family from one generation (issue 23): the templates' family members, which member stands for
each template, and the four style-linked fonts, opened again and measured on rasters."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from fontTools.pens.freetypePen import FreeTypePen
from fontTools.ttLib import TTFont

from fontsession.cli.main import main
from fontsession.engine.blending import family as fam
from fontsession.engine.glyphs.catalog import load_catalog

CORPUS = Path(__file__).resolve().parent / "corpus" / "fonts"
EXAMPLE = f"{CORPUS / 'alegreya-latin-400-normal.woff2'}:A"
STYLES = ("Regular", "Bold", "Italic", "BoldItalic")

pytestmark = pytest.mark.xdist_group("family")


# -- the catalog's companions ------------------------------------------------------------------------


def test_companions_never_enter_the_templates():
    templates = load_catalog()
    every = load_catalog(companions=True)
    assert len(templates) == 41 and not any(f.companion for f in templates)
    assert [f.id for f in every[: len(templates)]] == [f.id for f in templates]
    companions = [f for f in every if f.companion]
    assert len(companions) == 71
    assert len({f.id for f in every}) == len(every)
    families = {f.family for f in templates}
    for f in companions:
        assert f.family in families, f.id  # a member of a template's family
        assert f.path.is_file() and f.license_path is not None and f.license_path.is_file(), f.id
        assert f.id == f"{f.package.removeprefix('@fontsource/')}-{f.weight}-{f.style}"
        assert (f.weight, f.style) in {(700, "normal"), (400, "italic"), (700, "italic")}, f.id


def test_the_templates_set_is_the_one_without_companions():
    from fontsession import pipeline
    from fontsession.store.cache import TemplateCache

    with TemplateCache() as cache:
        ts = pipeline.load_templates(None, cache).set
    assert ts.ids == [f.id for f in load_catalog()]


def test_a_companion_flag_must_be_a_boolean(tmp_path):
    from fontsession.errors import TemplateError

    src = load_catalog()[0]
    (tmp_path / "f.woff2").write_bytes(src.path.read_bytes())
    (tmp_path / "catalog.toml").write_text(
        '[[font]]\nid = "x"\nfamily = "X"\nweight = 400\nstyle = "normal"\nfile = "f.woff2"\ncompanion = "yes"\n'
    )
    with pytest.raises(TemplateError, match="companion must be true or false"):
        load_catalog(tmp_path)


# -- which member stands for a template --------------------------------------------------------------


@pytest.fixture(scope="module")
def every():
    fonts = load_catalog(companions=True)
    return fonts, {f.id: f for f in fonts}


@pytest.mark.parametrize(
    ("template", "bold", "italic", "member", "bolder", "slant"),
    [
        ("lora-400-normal", True, False, "lora-700-normal", 0.0, 0.0),
        ("lora-400-normal", False, True, "lora-400-italic", 0.0, 0.0),
        ("lora-400-normal", True, True, "lora-700-italic", 0.0, 0.0),
        ("roboto-100-normal", True, False, "roboto-400-normal", 0.0, 0.0),  # a thin's bold is +300
        ("roboto-400-italic", True, False, "roboto-700-italic", 0.0, 0.0),  # an italic stays italic
        ("roboto-400-italic", False, True, "roboto-400-italic", 0.0, 0.0),
        ("patrick-hand-400-normal", True, True, "patrick-hand-400-normal", 1.0, 1.0),  # no member at all
        ("oswald-400-normal", False, True, "oswald-400-normal", 0.0, 1.0),  # no italic: slanted
        ("old-standard-tt-400-normal", True, True, "old-standard-tt-400-italic", 1.0, 0.0),  # italic first
        ("fredoka-600-normal", True, False, "fredoka-700-normal", 2 / 3, 0.0),  # the heaviest there is
        ("roboto-900-normal", True, False, "roboto-900-normal", 1 / 3, 0.0),
    ],
)
def test_counterpart(every, template, bold, italic, member, bolder, slant):
    fonts, by_id = every
    got = fam.counterparts([by_id[template]], fonts, bold, italic)[template]
    assert (got.member, got.slant) == (member, slant)
    assert got.bolder == pytest.approx(bolder)


def test_companion_weights_move_onto_members_and_count_what_is_made_up():
    parts = {
        "a": fam.Counterpart("a", "a-bold", 0.0, 0.0),
        "b": fam.Counterpart("b", "b", 1.0, 0.0),
        "c": fam.Counterpart("c", "a-bold", 0.5, 1.0),  # two templates, one member
    }
    w, bolder, slant = fam.companion_weights(["a", "b", "c"], np.array([0.5, 0.3, 0.2]), parts, ["a-bold", "b"])
    assert w == pytest.approx([0.7, 0.3])
    assert bolder == pytest.approx(0.3 + 0.1)
    assert slant == pytest.approx(0.2)


def test_stroke_offset_of_an_offset_square():
    def square(h):
        return [np.array([[-h, -h], [h, -h], [h, h], [-h, h]], dtype=float)]

    # a 2×2 square against the same square grown by 0.1 on every side
    assert fam.stroke_offset({"x": square(1.0)}, {"x": square(1.1)}) == pytest.approx(0.05)  # A/P = h/2
    assert fam.stroke_offset({"x": square(1.0)}, {"y": square(1.1)}) is None


def test_slope_and_angle_are_inverse():
    assert fam.slope(-12.0) == pytest.approx(math.tan(math.radians(12.0)))
    assert fam.angle(fam.slope(-12.0)) == pytest.approx(-12.0)


# -- the family, written and opened again -------------------------------------------------------------


@pytest.fixture(scope="module")
def family_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("family") / "fam"
    assert main(["generate", "--family", str(out), "--example", EXAMPLE]) == 0
    return out


def _fonts(folder: Path, ext: str = "otf") -> dict[str, TTFont]:
    found = {s: sorted(folder.glob(f"*-{s}.{ext}")) for s in STYLES}
    assert all(len(v) == 1 for v in found.values()), found
    return {s: TTFont(v[0]) for s, v in found.items()}


def test_the_four_files(family_dir):
    names = sorted(p.name for p in family_dir.iterdir())
    assert len(names) == 8
    stems = {n.rsplit(".", 1)[0] for n in names}
    assert len(stems) == 4 and len({s.split("-")[0] for s in stems}) == 1  # <Family>-<Style>
    assert {n.rsplit(".", 1)[1] for n in names} == {"otf", "ttf"}


@pytest.mark.parametrize("ext", ["otf", "ttf"])
def test_style_linking(family_dir, ext):
    fonts = _fonts(family_dir, ext)
    want = {
        "Regular": ("Regular", 400, False, False),
        "Bold": ("Bold", 700, True, False),
        "Italic": ("Italic", 400, False, True),
        "BoldItalic": ("Bold Italic", 700, True, True),
    }
    families = set()
    ps = set()
    for key, (style, weight, bold, italic) in want.items():
        f = fonts[key]
        name = f["name"]
        family = name.getName(1, 3, 1, 0x409).toUnicode()
        families.add(family)
        assert name.getName(2, 3, 1, 0x409).toUnicode() == style
        assert name.getName(16, 3, 1, 0x409).toUnicode() == family
        assert name.getName(17, 3, 1, 0x409).toUnicode() == style
        ps.add(name.getName(6, 3, 1, 0x409).toUnicode())
        sel = f["OS/2"].fsSelection
        assert bool(sel & 0x01) == italic and bool(sel & 0x20) == bold and bool(sel & 0x40) == (key == "Regular")
        mac = f["head"].macStyle
        assert bool(mac & 1) == bold and bool(mac & 2) == italic
        assert f["OS/2"].usWeightClass == weight
        angle = f["post"].italicAngle
        if italic:
            assert -20 < angle < -5, (key, angle)
            assert f["hhea"].caretSlopeRun > 0 and f["hhea"].caretSlopeRise > 0
            assert f["hhea"].caretSlopeRun / f["hhea"].caretSlopeRise == pytest.approx(
                math.tan(math.radians(-angle)), abs=0.01
            )
        else:
            assert angle == 0 and f["hhea"].caretSlopeRun == 0
    assert len(families) == 1 and len(ps) == 4  # one family, installable side by side


def _raster(font: TTFont, glyph: str, scale: float = 0.25, size=(500, 320), origin=(100, 60)) -> np.ndarray:
    gs = font.getGlyphSet()
    pen = FreeTypePen(gs)
    gs[glyph].draw(pen)
    return pen.array(width=size[0], height=size[1], transform=(scale, 0, 0, scale, *origin)) > 0.5


def _stem(font: TTFont, glyph: str) -> float:
    """Median horizontal run of ink (pixels) through the middle half of the glyph's height."""
    ink = _raster(font, glyph)
    rows = np.flatnonzero(ink.any(axis=1))
    lo, hi = rows.min(), rows.max()
    runs = []
    for r in range(lo + (hi - lo) // 4, hi - (hi - lo) // 4):
        row = np.concatenate([[0], ink[r].astype(int), [0]])
        edges = np.flatnonzero(np.diff(row))
        if len(edges) >= 2:
            runs.append(min(edges[1::2] - edges[0::2]))
    return float(np.median(runs))


def _lean(font: TTFont, glyph: str) -> float:
    """How far the ink's middle moves right per unit of height, from the bottom quarter to the top."""
    ink = _raster(font, glyph)
    rows = np.flatnonzero(ink.any(axis=1))
    lo, hi = rows.min(), rows.max()
    quarter = (hi - lo) // 4
    cols = np.arange(ink.shape[1])

    def middle(a, b):
        band = ink[a:b]
        return float((band * cols).sum() / band.sum())

    top, bottom = middle(lo, lo + quarter), middle(hi - quarter, hi)
    return (top - bottom) / (hi - lo - quarter)


def test_bold_stems_are_thicker_and_italics_lean(family_dir):
    fonts = _fonts(family_dir)
    for glyph in ("l", "I", "n", "H"):
        regular, bold = _stem(fonts["Regular"], glyph), _stem(fonts["Bold"], glyph)
        assert bold > 1.25 * regular, (glyph, regular, bold)
        assert _stem(fonts["BoldItalic"], glyph) > 1.25 * _stem(fonts["Italic"], glyph), glyph
    for glyph in ("l", "I", "H", "T"):
        assert abs(_lean(fonts["Regular"], glyph)) < 0.04, glyph
        assert abs(_lean(fonts["Bold"], glyph)) < 0.04, glyph
        for style in ("Italic", "BoldItalic"):
            lean = _lean(fonts[style], glyph)
            assert 0.1 < lean < 0.4, (style, glyph, lean)  # 6–22°


def test_the_key_character_moves_with_the_family(family_dir):
    """The Regular keeps the example's A as drawn; the Bold's A is the bold blend's, heavier."""
    from fontTools.pens.areaPen import AreaPen

    fonts = _fonts(family_dir)

    def area(f, g):
        pen = AreaPen(f.getGlyphSet())
        f.getGlyphSet()[g].draw(pen)
        return abs(pen.value)

    src = TTFont(CORPUS / "alegreya-latin-400-normal.woff2")
    scale = fonts["Regular"]["head"].unitsPerEm / src["head"].unitsPerEm
    assert area(fonts["Regular"], "A") == pytest.approx(area(src, "A") * scale * scale, rel=0.01)
    assert area(fonts["Bold"], "A") > 1.3 * area(fonts["Regular"], "A")
    assert abs(_lean(fonts["Italic"], "A")) > 0.05


def test_a_session_exports_its_family(tmp_path, capsys):
    session = tmp_path / "s.fsn"
    assert main(["new", str(session)]) == 0
    assert main(["add", str(session), EXAMPLE]) == 0
    out = tmp_path / "fam"
    assert main(["export", str(session), "--family", str(out), "--revision", "1"]) == 0
    assert "Regular, Bold, Italic, BoldItalic (8 files)" in capsys.readouterr().out
    fonts = _fonts(out)
    assert fonts["Bold"]["name"].getDebugName(1) == fonts["Regular"]["name"].getDebugName(1)
    assert "revision 1" in fonts["Bold"]["name"].getDebugName(5)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["generate", "--example", EXAMPLE], "give -o OUT, --family DIR, or both"),
        (["generate", "--family", "{file}", "--example", EXAMPLE], "is a file; --family takes a folder"),
        (["generate", "--family", "{missing}/x", "--example", EXAMPLE], "does not exist"),
    ],
)
def test_bad_family_arguments_are_one_line(tmp_path, capsys, args, message):
    (tmp_path / "file").write_text("x")
    args = [a.format(file=tmp_path / "file", missing=tmp_path / "missing") for a in args]
    assert main(args) == 1
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_a_revision_without_a_font_is_one_line(tmp_path, capsys):
    session = tmp_path / "s.fsn"
    assert main(["new", str(session)]) == 0
    capsys.readouterr()
    assert main(["export", str(session), "--family", str(tmp_path / "fam")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("fontsession: ") and err.count("\n") == 1


def test_styled_keeps_a_regular_upright():
    from fontsession.engine.output.spec import FontSpec
    from fontsession.family import _styled

    spec = replace(FontSpec(family="X"), italic_angle=-11.0)
    assert _styled(spec, "Fam", "Regular", -11.0).italic_angle == 0.0
    assert _styled(spec, "Fam", "Bold Italic", -11.0).weight_class == 700


@pytest.mark.parametrize("ext", ["otf", "ttf"])
def test_one_line_spacing_and_a_stat_table_for_the_family(family_dir, ext):
    fonts = _fonts(family_dir, ext)
    lines = {
        (
            f["hhea"].ascent,
            f["hhea"].descent,
            f["hhea"].lineGap,
            f["OS/2"].sTypoAscender,
            f["OS/2"].sTypoDescender,
            f["OS/2"].usWinAscent,
            f["OS/2"].usWinDescent,
        )
        for f in fonts.values()
    }
    assert len(lines) == 1
    line = next(iter(lines))
    asc, win_desc = line[0], line[-1]
    for f in fonts.values():
        assert f["head"].yMax <= asc and -f["head"].yMin <= win_desc
    for key, f in fonts.items():
        stat = f["STAT"].table
        assert [a.AxisTag for a in stat.DesignAxisRecord.Axis] == ["wght", "ital"]
        values = {(v.AxisIndex, v.Value) for v in stat.AxisValueArray.AxisValue}
        want_wght = 700 if "Bold" in key else 400
        want_ital = 1 if "Italic" in key else 0
        assert values == {(0, want_wght), (1, want_ital)}


def test_a_database_without_members_embolden_and_slants(small_templates, tmp_path):
    """A folder of fonts (no catalog, no companions): every style is made up — the Bold is the
    blend emboldened by the default amount, the Italic slanted by the default slope."""
    from fontsession import family, pipeline
    from fontsession.store.cache import TemplateCache

    folder, cache_file = small_templates
    with TemplateCache(cache_file) as cache:
        templates = pipeline.load_templates(folder, cache)
        gen = pipeline.generate(pipeline.parse_spec(EXAMPLE), templates)
        fam_ = family.family_specs(gen, folder, cache)
    assert fam_.made_up["Bold"] == {"bolder": 1.0, "slant": 0.0}
    assert fam_.made_up["Italic"] == {"bolder": 0.0, "slant": 1.0}
    assert all(set(w) <= set(templates.set.ids) for w in fam_.members.values())  # the templates themselves
    assert fam_.specs["Italic"].italic_angle == pytest.approx(fam.angle(family.DEFAULT_SLOPE), abs=0.05)
    fonts = _fonts_of(family.write_family(fam_, tmp_path / "fam", ("otf",)))
    assert _stem(fonts["Bold"], "l") > 1.25 * _stem(fonts["Regular"], "l")
    assert 0.15 < _lean(fonts["Italic"], "l") < 0.25


def _fonts_of(paths) -> dict[str, TTFont]:
    return {p.stem.rsplit("-", 1)[1]: TTFont(p) for p in paths}
