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
    out = subprocess.run(
        [sys.executable, "-m", "fontsession.cli", *map(str, args)], capture_output=True, text=True, env=env, timeout=600
    )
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
    assert text.startswith("<svg") and text.count("<circle") >= 4  # o's four corner vertices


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
    assert run("templates", "list", cache=bogus).returncode == 0  # list needs no cache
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
    assert len(fonts) == 41
    assert {"lora-400-normal", "roboto-mono-400-normal", "abril-fatface-400-normal"} <= {f["id"] for f in fonts}


# -- every error path of generate, inspect and templates check: one line, exit 1 -----------
#
# The line names the file (and the character, where there is one) and says what to do.


def bad_inputs(tmp_path: Path) -> dict[str, Path]:
    folder = tmp_path / "a-folder.ttf"
    folder.mkdir()
    junk = tmp_path / "junk.ttf"
    junk.write_bytes(b"this is not a font at all")
    cut = tmp_path / "cut.woff2"
    cut.write_bytes(LORA.read_bytes()[:3000])
    empty_svg = tmp_path / "empty.svg"
    empty_svg.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">'
        '<path d="M10 10 L90 10" stroke="black" fill="none"/></svg>'
    )
    return {"missing": tmp_path / "missing.ttf", "folder": folder, "junk": junk, "cut": cut, "empty_svg": empty_svg}


@pytest.mark.parametrize("case", ["missing", "folder", "junk", "cut"])
@pytest.mark.parametrize("command", ["generate", "inspect"])
def test_unreadable_fonts(tmp_path, cache, command, case):
    bad = bad_inputs(tmp_path)[case]
    if command == "generate":
        out = run("generate", "-o", tmp_path / "x.otf", "--example", f"{bad}:A", cache=cache)
    else:
        out = run("inspect", f"{bad}:A", "-o", tmp_path / "x.png", cache=cache)
    line = assert_one_line_error(out)
    assert bad.name in line
    assert not (tmp_path / "x.otf").exists() and not (tmp_path / "x.png").exists()


@pytest.mark.parametrize("command", ["generate", "inspect"])
def test_a_font_lacking_the_character(tmp_path, cache, command):
    if command == "generate":
        out = run("generate", "-o", tmp_path / "x.otf", "--example", f"{LORA}:Ж", cache=cache)
    else:
        out = run("inspect", f"{LORA}:AЖ", "-o", tmp_path / "x.png", cache=cache)
    line = assert_one_line_error(out)
    assert LORA.name in line and "'Ж'" in line and "U+0416" in line


def test_inspect_a_character_with_no_model(tmp_path, cache):
    line = assert_one_line_error(run("inspect", f"{LORA}:&", "-o", tmp_path / "x.png", cache=cache))
    assert LORA.name in line and "'&'" in line and "A–Z" in line


def test_inspect_an_unknown_variant(tmp_path, cache):
    line = assert_one_line_error(
        run("inspect", f"{LORA}:A", "--variant", "nosuch", "-o", tmp_path / "x.png", cache=cache)
    )
    assert "'nosuch'" in line and "default" in line
    assert not (tmp_path / "x.png").exists()


def test_generate_an_svg_with_no_outline(tmp_path, cache):
    svg_file = bad_inputs(tmp_path)["empty_svg"]
    line = assert_one_line_error(run("generate", "-o", tmp_path / "x.otf", "--example", f"A={svg_file}", cache=cache))
    assert svg_file.name in line
    line = assert_one_line_error(
        run("generate", "-o", tmp_path / "x.otf", "--example", f"A={tmp_path / 'none.svg'}", cache=cache)
    )
    assert "none.svg" in line


@pytest.mark.parametrize("command", ["generate", "inspect"])
def test_output_in_a_missing_folder_or_onto_a_folder(tmp_path, cache, command):
    (tmp_path / "taken.png").mkdir()
    (tmp_path / "taken.otf").mkdir()
    (tmp_path / "file").write_text("x")
    ext = ".otf" if command == "generate" else ".png"
    for out, says in (
        (tmp_path / "nowhere" / f"x{ext}", "does not exist"),
        (tmp_path / f"taken{ext}", "is a folder"),
        (tmp_path / "file" / f"x{ext}", "is not a folder"),
    ):
        if command == "generate":
            res = run("generate", "-o", out, "--example", f"{LORA}:A", cache=cache)
        else:
            res = run("inspect", f"{LORA}:A", "-o", out, cache=cache)
        line = assert_one_line_error(res)
        assert str(out) in line and says in line and "-o" in line
    assert not (tmp_path / "nowhere").exists()
    assert not cache.exists()  # it failed before the templates were even loaded


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs a path nobody can write (/proc)")
def test_inspect_an_unwritable_output(tmp_path, cache):
    line = assert_one_line_error(run("inspect", f"{LORA}:A", "-o", "/proc/fontsession-x.png", cache=cache))
    assert "/proc/fontsession-x.png" in line and "cannot write" in line


@pytest.mark.parametrize("command", ["generate", "check"])
def test_bad_templates_folder(tmp_path, cache, command):
    bad = bad_inputs(tmp_path)
    empty = tmp_path / "empty"
    empty.mkdir()
    broken = tmp_path / "broken"
    broken.mkdir()
    shutil.copy(bad["cut"], broken / "cut.woff2")
    for templates, names in (
        (tmp_path / "nowhere", "nowhere"),
        (bad["junk"], "junk.ttf"),
        (empty, "empty"),
        (broken, "cut.woff2"),
    ):
        if command == "generate":
            res = run(
                "generate", "-o", tmp_path / "x.otf", "--example", f"{LORA}:A", "--templates", templates, cache=cache
            )
        else:
            res = run("templates", "check", "--templates", templates, cache=cache)
        line = assert_one_line_error(res)
        assert names in line
    assert not (tmp_path / "x.otf").exists()


@pytest.fixture(scope="module")
def one_template(tmp_path_factory):
    """A template database of one font (Roboto; the examples come from Lora) and its cache."""
    root = tmp_path_factory.mktemp("one-template")
    (root / "db").mkdir()
    shutil.copy(templates_dir() / "fonts" / "roboto-latin-400-normal.woff2", root / "db")
    # converted once here, so that no progress line comes before an error line below
    run("templates", "check", "--templates", root / "db", cache=root / "cache.sqlite", check_rc=0)
    return root / "db", root / "cache.sqlite"


@pytest.mark.slow
def test_generate_errors_after_the_templates_load(tmp_path, one_template):
    db, db_cache = one_template
    line = assert_one_line_error(
        run("generate", "-o", tmp_path / "x.otf", "--example", f"{LORA}:&", "--templates", db, cache=db_cache)
    )
    assert LORA.name in line and "'&'" in line and "A–Z" in line
    if Path("/proc/self").is_dir():
        line = assert_one_line_error(
            run(
                "generate", "-o", "/proc/fontsession-x.otf", "--example", f"{LORA}:A", "--templates", db, cache=db_cache
            )
        )
        assert "/proc/fontsession-x.otf" in line and "cannot write" in line


def test_an_internal_error_is_one_line_and_debug_shows_the_traceback(monkeypatch, capsys):
    from fontsession import cli, pipeline

    def broken(*a, **k):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(pipeline, "parse_spec", broken)
    monkeypatch.delenv("FONTSESSION_DEBUG", raising=False)
    rc = cli.main(["generate", "-o", "x.otf", "--example", "a.ttf:A"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 1 and len(err) == 1
    assert "internal error: ZeroDivisionError: a bug" in err[0] and "FONTSESSION_DEBUG" in err[0]
    monkeypatch.setenv("FONTSESSION_DEBUG", "1")
    with pytest.raises(ZeroDivisionError):
        cli.main(["generate", "-o", "x.otf", "--example", "a.ttf:A"])


def test_help_lists_every_command_and_bench_keeps_its_arguments(capsys):
    """The parser declares only the given command's arguments; the others' names and help stay."""
    from fontsession.cli.main import build_parser, commands

    with pytest.raises(SystemExit):
        build_parser().parse_args(["--help"])
    shown = capsys.readouterr().out
    assert all(c.name in shown for c in commands())
    with pytest.raises(SystemExit):
        build_parser("bench").parse_args(["bench", "--help"])
    assert "--baseline" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        build_parser("add").parse_args(["add", "--help"])
    assert "SESSION" in capsys.readouterr().out


def test_one_shot_commands_collect_garbage_rarely_and_the_app_as_usual(tmp_path):
    """``fontsession add`` and the other one-shot commands raise the collector's thresholds;
    ``tui`` and ``bench`` (whose in-process figures stand for the app's) keep Python's."""
    code = (
        "import gc, sys, fontsession.cli.main\nm = sys.modules['fontsession.cli.main']\n"
        "m._collect_less = lambda: print('rarely')\n"
        "m.commands = lambda old=m.commands: [c for c in old() if c.name != 'tui'] + [m.Command('tui', '', "
        "lambda p: None, lambda a: 0)]\n"
        "m.main(sys.argv[1:])"
    )

    def run(*args):
        return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=120)

    assert run("log", str(tmp_path / "none.fontsession")).stdout.split() == ["rarely"]
    assert run("tui").stdout.split() == []
    probe = "import gc, sys, fontsession.cli.main\nsys.modules['fontsession.cli.main']._collect_less()\nprint(gc.get_threshold())"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120)
    assert out.stdout.strip() == "(100000, 50, 100)"
