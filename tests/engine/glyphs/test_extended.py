"""The templates' latin-ext subsets (engine.glyphs.extended, the catalog's ``ext_file``): what
they add to a template — the Latin Extended-A letters' facts, the marks they hold only as
components, the new letters' conversions — read from the real Fontsource files."""

from __future__ import annotations

import shutil

import pytest
from fontTools.ttLib import TTFont

from fontsession.engine.conversion.templates import OUTPUT_CHARSET, convert_font
from fontsession.engine.glyphs.catalog import load_catalog, templates_dir
from fontsession.engine.glyphs.extended import mark_glyphs, subset_source, template_facts
from fontsession.engine.glyphs.font_facts import MARK_SOURCES
from fontsession.engine.glyphs.outline import open_font

FONTS = templates_dir() / "fonts"
ROBOTO = FONTS / "roboto-latin-400-normal.woff2"
ROBOTO_EXT = FONTS / "roboto-latin-ext-400-normal.woff2"
NEW = "\u02c7\u02d8\u02dd\u0326\u0312\u0315\u014b\u0138\u017f"


def test_every_catalog_font_with_a_latin_ext_subset_names_it_and_it_is_the_same_instance():
    """The ext file of each template: present, licensed as its font (the package's LICENSE
    covers all its files), and the same instance — family, revision, units per em, cap height
    and weight as the latin file's.  Arvo and Comic Neue ship no latin-ext subset."""
    fonts = load_catalog()
    without = sorted(f.id for f in fonts if not f.ext_paths)
    assert without == ["arvo-400-normal", "comic-neue-400-normal"]
    for f in fonts:
        for path in f.ext_paths:
            assert path.is_file() and f.license_path is not None and f.license_path.is_file()
            assert path.name == f.path.name.replace("-latin-", "-latin-ext-")
            a, b = TTFont(f.path, lazy=True), TTFont(path, lazy=True)
            assert a["head"].fontRevision == b["head"].fontRevision, f.id
            assert a["head"].unitsPerEm == b["head"].unitsPerEm, f.id
            assert a["name"].getDebugName(1) == b["name"].getDebugName(1), f.id
            assert a["OS/2"].sCapHeight == b["OS/2"].sCapHeight, f.id
            assert a["OS/2"].usWeightClass == b["OS/2"].usWeightClass, f.id


def test_a_plain_folder_pairs_a_latin_ext_file_with_its_latin_file(tmp_path):
    for name in ("roboto-latin-400-normal", "roboto-latin-ext-400-normal", "lora-latin-400-normal"):
        shutil.copy(FONTS / f"{name}.woff2", tmp_path)
    shutil.copy(FONTS / "kalam-latin-ext-400-normal.woff2", tmp_path)  # alone: a template of its own
    fonts = {f.id: f for f in load_catalog(tmp_path)}
    assert set(fonts) == {"roboto-latin-400-normal", "lora-latin-400-normal", "kalam-latin-ext-400-normal"}
    assert [p.name for p in fonts["roboto-latin-400-normal"].ext_paths] == ["roboto-latin-ext-400-normal.woff2"]
    assert fonts["lora-latin-400-normal"].ext_paths == ()


def test_the_subset_draws_its_component_only_marks_on_an_advance_of_their_own():
    main = open_font(ROBOTO)
    sub = subset_source(ROBOTO_EXT, main)
    assert sub is not None and sub.cap_height == main.cap_height
    names = mark_glyphs(TTFont(ROBOTO_EXT), TTFont(ROBOTO), main.cap_height)
    assert set(names) >= {"\u02d8", "\u0326", "\u0312", "\u0315"}  # Roboto maps none of them
    for mark in ("\u02d8", "\u0326"):
        outline = sub.outline(mark)
        advance, lsb = sub.glyph_metrics(mark)
        x0, _y0, x1, _y1 = outline.bounds()
        assert advance > x1 - x0 > 0 and x0 == pytest.approx(lsb, abs=1e-6) and x0 > 0
        assert x1 < advance
    # what the subset maps comes out as drawn, in the main file's cap-height units
    eng = sub.outline("\u014b")
    n = main.outline("n")
    assert eng.bounds()[3] == pytest.approx(n.bounds()[3], abs=0.02)  # ŋ's arch as high as n's
    assert eng.bounds()[1] < -0.15  # and its hook below the baseline


def test_an_unreadable_subset_adds_nothing(tmp_path):
    bad = tmp_path / "x-latin-ext-400-normal.woff2"
    bad.write_bytes(b"not a font")
    assert subset_source(bad, open_font(ROBOTO)) is None
    got = convert_font(str(ROBOTO), "\u014b", None, (str(bad),))
    assert [gm.compatible for _ch, gms in got for gm in gms] == [False]  # Roboto's latin file has no ŋ
    facts = template_facts(ROBOTO, OUTPUT_CHARSET, open_font(ROBOTO).cap_height, None, (str(bad),))
    assert facts["marks"] and "\u0141" not in facts["chars"]


def test_the_new_letters_and_marks_convert_from_the_subset():
    got = dict(convert_font(str(ROBOTO), NEW, None, (str(ROBOTO_EXT),)))
    assert set(got) == set(NEW)
    assert all(any(gm.compatible for gm in gms) for gms in got.values()), {
        ch: [gm.reason for gm in gms] for ch, gms in got.items() if not any(gm.compatible for gm in gms)
    }


def test_the_facts_of_the_latin_ext_letters_come_from_the_subset():
    """Roboto's latin-ext file builds ž š ő ș ď from components: their placements are read
    (ď's vertical caron right of the stem, ș's comma below), and the bars of Ł Đ Ħ Ŧ."""
    cap = open_font(ROBOTO).cap_height
    facts = template_facts(ROBOTO, OUTPUT_CHARSET, cap, None, (str(ROBOTO_EXT),))
    marks = facts["marks"]
    for ch in "\u017e\u0161\u0151\u0219\u010f\u0123":
        assert ch in marks, ch
    assert marks["\u010f"][1] == "\u0315" and marks["\u010f"][2] > 0.2  # right of d's ink centre
    assert marks["\u0219"][1] == "\u0326" and marks["\u0219"][3] < 0  # below s
    assert set(facts["bars"]) >= {"\u0141", "\u0142", "\u0110", "\u0111", "\u0126", "\u0127"}
    assert set(MARK_SOURCES) >= {"\u02c7", "\u02d8", "\u02db", "\u02dd", "\u0326"}


@pytest.mark.parametrize(
    "font, char",
    [
        ("roboto-latin-400-normal", "\u0126"),  # Ħ drawn wider than its H
        ("nunito-latin-400-normal", "\u0111"),  # đ drawn wider than its d
        ("lora-latin-400-normal", "\u0141"),  # a steep bar, narrower than the stem it crosses
        ("lora-latin-400-italic", "\u0142"),  # an italic's slanted stem
        ("roboto-slab-latin-400-normal", "\u0167"),  # below a crossbar, over a hooked foot
    ],
)
def test_the_bar_of_a_barred_letter_is_measured_on_the_glyph_itself(font, char):
    """The bar runs through its letter's stem, beyond it on the sides the letter has it, as
    thick as a stroke (a tenth of the cap height, give or take), at its letter's usual height —
    also where the barred glyph is not its base with a bar added."""
    from fontsession.engine.glyphs.extended import bars

    path = FONTS / f"{font}.woff2"
    src = open_font(path)
    files = [TTFont(path), TTFont(str(path).replace("-latin-", "-latin-ext-"))]
    got = bars(files, files[0], src.cap_height, char, src.x_height / src.cap_height)
    e0, e1, y0, y1, t = got[char]
    assert all(type(v) is float for v in got[char])  # plain floats: the facts are JSON
    assert 0.05 <= t <= 0.15
    if char == "\u0126":
        assert e0 < 0 < e1 and 0.7 < y0 < 0.85 and y1 == pytest.approx(y0)  # past both stems, over the crossbar
    elif char == "\u0111":
        assert e0 < -0.25 and e1 > 0 and 0.75 < y0 < 0.9  # across the ascender, left of it mostly
    elif char in "\u0141\u0142":
        assert e0 < 0.02 and e1 > 0.1 and y1 > y0 + 0.1  # rising to the right across the stem
    else:
        assert e0 < -0.15 and e1 > 0.1 and 0.3 < y0 < 0.6
