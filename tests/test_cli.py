"""The command line: one readable line and a non-zero exit for every user mistake."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from fontsession.engine.glyphs.catalog import templates_dir

LORA = templates_dir() / "fonts" / "lora-latin-400-normal.woff2"


def run(*args, cache: Path, check_rc: int | None = None):
    env = dict(os.environ, FONTSESSION_CACHE=str(cache))
    out = subprocess.run([sys.executable, "-m", "fontsession.cli", *map(str, args)],
                         capture_output=True, text=True, env=env, timeout=600)
    if check_rc is not None:
        assert out.returncode == check_rc, out.stderr
    return out


def assert_one_line_error(out):
    assert out.returncode != 0
    assert "Traceback" not in out.stderr
    lines = [ln for ln in out.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, out.stderr
    assert lines[0].startswith("fontsession: ")
    return lines[0]


@pytest.fixture
def cache(tmp_path):
    return tmp_path / "cache.sqlite"


def test_inspect_not_a_font(tmp_path, cache):
    bad = tmp_path / "broken.ttf"
    bad.write_bytes(b"this is not a font at all")
    line = assert_one_line_error(run("inspect", f"{bad}:A", "-o", tmp_path / "x.png", cache=cache))
    assert "broken.ttf" in line


def test_inspect_truncated_font(tmp_path, cache):
    bad = tmp_path / "cut.woff2"
    bad.write_bytes(LORA.read_bytes()[:500])
    line = assert_one_line_error(run("inspect", f"{bad}:A", "-o", tmp_path / "x.png", cache=cache))
    assert "cut.woff2" in line


def test_inspect_missing_character(tmp_path, cache):
    line = assert_one_line_error(run("inspect", f"{LORA}:Ж", "-o", tmp_path / "x.png", cache=cache))
    assert "Ж" in line


def test_inspect_bad_spec_and_format(tmp_path, cache):
    assert_one_line_error(run("inspect", str(LORA), "-o", tmp_path / "x.png", cache=cache))
    assert_one_line_error(run("inspect", f"{LORA}:A", "-o", tmp_path / "x.gif", cache=cache))
    assert not (tmp_path / "x.gif").exists()


def test_inspect_draws_a_contact_sheet(tmp_path, cache):
    out = tmp_path / "sheet.png"
    res = run("inspect", f"{LORA}:ABg", "-o", out, cache=cache, check_rc=0)
    assert "3 glyphs, 3 compatible" in res.stdout
    img = Image.open(out).convert("L")
    w, h = img.size
    assert w > 3 * 200 and h > 200
    # the three cells have ink of their own
    for i in range(3):
        cell = img.crop((i * w // 3, 40, (i + 1) * w // 3, h))
        assert np.asarray(cell).min() < 100


def test_inspect_svg(tmp_path, cache):
    out = tmp_path / "sheet.svg"
    run("inspect", f"{LORA}:o", "-o", out, cache=cache, check_rc=0)
    text = out.read_text()
    assert text.startswith("<svg") and text.count("<circle") >= 4     # o's four corner vertices


def test_templates_check_on_a_folder_of_fonts(tmp_path, cache):
    folder = tmp_path / "mine"
    folder.mkdir()
    shutil.copy(LORA, folder / "lora.woff2")
    res = run("templates", "check", "--templates", folder, "--json", cache=cache, check_rc=0)
    report = json.loads(res.stdout)
    assert report["templates"] == 1 and report["glyphs"] == 62
    assert report["compatible"] == report["glyphs"] - len(report["failures"])
    assert report["rate"] == pytest.approx(report["compatible"] / 62)
    assert report["computed"] > 0
    again = json.loads(run("templates", "check", "--templates", folder, "--json", cache=cache).stdout)
    assert again["computed"] == 0 and again["compatible"] == report["compatible"]


def test_templates_check_with_a_broken_template(tmp_path, cache):
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "junk.ttf").write_bytes(b"\0" * 64)
    line = assert_one_line_error(run("templates", "check", "--templates", folder, cache=cache))
    assert "junk.ttf" in line


def test_cache_that_is_not_ours(tmp_path):
    bogus = tmp_path / "cache.sqlite"
    bogus.write_bytes(b"definitely not sqlite" * 10)
    before = bogus.read_bytes()
    assert run("templates", "list", cache=bogus).returncode == 0   # list needs no cache
    out = run("templates", "check", "--templates", tmp_path / "nowhere", cache=bogus)
    assert_one_line_error(out)
    folder = tmp_path / "t"
    folder.mkdir()
    shutil.copy(LORA, folder / "lora.woff2")
    line = assert_one_line_error(run("templates", "check", "--templates", folder, cache=bogus))
    assert "cache.sqlite" in line
    assert bogus.read_bytes() == before


def test_templates_list(cache):
    res = run("templates", "list", "--json", cache=cache, check_rc=0)
    fonts = json.loads(res.stdout)["templates"]
    assert len(fonts) == 36
    assert {"lora-400-normal", "roboto-mono-400-normal", "abril-fatface-400-normal"} <= {f["id"] for f in fonts}
