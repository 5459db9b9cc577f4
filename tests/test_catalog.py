"""The bundled template font database and the catalog reader."""

from __future__ import annotations

import shutil
import string
from pathlib import Path

import pytest
from fontTools.ttLib import TTFont

from fontsession.engine.glyphs.catalog import TAGS, TemplateFont, load_catalog, templates_dir
from fontsession.errors import TemplateError

CHECKOUT_TEMPLATES = Path(__file__).resolve().parents[1] / "templates"
REQUIRED_CHARS = string.ascii_uppercase + string.ascii_lowercase + string.digits


#: Fonts in the bundled database (36 first, then five monospaced ones).
BUNDLED = 41


@pytest.fixture(scope="module")
def bundled() -> list[TemplateFont]:
    return load_catalog(CHECKOUT_TEMPLATES)


def test_default_directory_is_the_bundled_one(monkeypatch):
    monkeypatch.delenv("FONTSESSION_TEMPLATES", raising=False)
    assert (templates_dir() / "catalog.toml").is_file()
    assert len(load_catalog()) == BUNDLED


def test_override_and_environment_take_precedence(monkeypatch, tmp_path):
    monkeypatch.setenv("FONTSESSION_TEMPLATES", str(tmp_path / "env"))
    assert templates_dir() == (tmp_path / "env").resolve()
    assert templates_dir(tmp_path / "arg") == (tmp_path / "arg").resolve()
    assert templates_dir(str(tmp_path)) == tmp_path.resolve()


def test_bundled_catalog_has_its_unique_fonts(bundled):
    assert len(bundled) == BUNDLED
    assert len({font.id for font in bundled}) == BUNDLED
    assert all(isinstance(font, TemplateFont) for font in bundled)


def test_bundled_files_and_licenses_exist(bundled):
    for font in bundled:
        assert font.path.is_absolute() and font.path.is_file(), font.id
        assert font.license_path is not None and font.license_path.is_file(), font.id
        assert font.license in {"OFL-1.1", "Apache-2.0"}, font.id
        assert font.package.startswith("@fontsource/") and font.version, font.id
        assert font.id == f"{font.package.removeprefix('@fontsource/')}-{font.weight}-{font.style}"


def test_bundled_tags_and_styles(bundled):
    for font in bundled:
        assert font.tags, font.id
        assert set(font.tags) <= TAGS, font.id
        assert font.style in {"normal", "italic"}, font.id
    by_id = {font.id: font for font in bundled}
    assert by_id["roboto-mono-400-normal"].tags == ("mono", "sans")
    assert by_id["lora-400-italic"].style == "italic"
    assert by_id["roboto-slab-400-normal"].license == "Apache-2.0"


@pytest.mark.parametrize("index", range(BUNDLED))
def test_bundled_font_opens_and_maps_alphanumerics(bundled, index):
    font = bundled[index]
    with TTFont(font.path) as tt:
        cmap = tt.getBestCmap()
        missing = [c for c in REQUIRED_CHARS if ord(c) not in cmap]
        assert not missing, f"{font.id} lacks {''.join(missing)}"


def test_directory_without_catalog_is_scanned(tmp_path):
    source = CHECKOUT_TEMPLATES / "fonts" / "lora-latin-400-italic.woff2"
    shutil.copy(source, tmp_path / "mine.woff2")
    (tmp_path / "notes.txt").write_text("not a font")
    fonts = load_catalog(tmp_path)
    assert len(fonts) == 1
    (font,) = fonts
    assert font.id == "mine"
    assert font.family == "Lora"
    assert font.style == "italic"
    assert font.weight == 400
    assert font.tags == ()
    assert font.path == (tmp_path / "mine.woff2").resolve()


def test_broken_catalog_raises_template_error(tmp_path):
    (tmp_path / "catalog.toml").write_text("[[font]\nid = \n")
    with pytest.raises(TemplateError) as caught:
        load_catalog(tmp_path)
    assert "\n" not in str(caught.value)
    assert "catalog.toml" in str(caught.value)


def test_catalog_with_missing_font_file_raises(tmp_path):
    (tmp_path / "catalog.toml").write_text(
        '[[font]]\nid = "x"\nfamily = "X"\nweight = 400\nstyle = "normal"\ntags = ["sans"]\nfile = "fonts/x.woff2"\n'
    )
    with pytest.raises(TemplateError, match="not found"):
        load_catalog(tmp_path)


def test_empty_or_missing_directory_raises(tmp_path):
    with pytest.raises(TemplateError):
        load_catalog(tmp_path)
    with pytest.raises(TemplateError):
        load_catalog(tmp_path / "nowhere")


def test_no_textual_or_rich_import():
    import subprocess
    import sys

    code = (
        "import sys; import fontsession.engine.glyphs.catalog as c; c.load_catalog(); "
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('textual', 'rich')))"
    )
    result = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        cwd=Path(__file__).resolve().parents[1],
    )
    assert result.stdout.strip() == "[]"


# -- the held-out corpus (tests/corpus/corpus.toml, same format plus `category`) ---------

CORPUS = Path(__file__).resolve().parent / "corpus"


def test_corpus_is_66_non_template_fonts_with_licenses(bundled):
    corpus = load_catalog(CORPUS, name="corpus.toml")
    assert len(corpus) == 66 and len({font.id for font in corpus}) == 66
    template_packages = {font.package for font in bundled}
    template_families = {font.family.lower() for font in bundled}
    for font in corpus:
        assert font.package.startswith("@fontsource/") and font.package not in template_packages
        assert font.family.lower() not in template_families
        assert font.category in TAGS
        assert font.license_path is not None and "LICEN" in font.license_path.read_text().upper()
        with TTFont(font.path) as ttf:
            assert ttf["OS/2"].usWeightClass == 400
            assert set(REQUIRED_CHARS) <= {chr(c) for c in ttf.getBestCmap()}
    assert {font.category for font in corpus} == TAGS


def test_category_must_be_a_known_tag(tmp_path):
    shutil.copy(CHECKOUT_TEMPLATES / "fonts" / "roboto-latin-400-normal.woff2", tmp_path / "r.woff2")
    (tmp_path / "corpus.toml").write_text(
        '[[font]]\nid = "r"\nfamily = "R"\nweight = 400\nstyle = "normal"\nfile = "r.woff2"\ncategory = "gothic"\n'
    )
    with pytest.raises(TemplateError, match="category"):
        load_catalog(tmp_path, name="corpus.toml")
    (tmp_path / "corpus.toml").write_text((tmp_path / "corpus.toml").read_text().replace("gothic", "sans"))
    assert load_catalog(tmp_path, name="corpus.toml")[0].category == "sans"
