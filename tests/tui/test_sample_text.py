"""The preview's sample text (issue 21): typed in place, presets, kept in the session file.

The preview must set the words typed (its dots are those of the text's own
picture, not the default lines'), Enter keeps them as a setting of the
session (no revision), Escape puts the one before back, and reopening the
session — or ``fontsession show --json`` — finds them.
"""

from __future__ import annotations

import json

from tui_fixtures import LORA, open_app, settle

from fontsession import cli
from fontsession.session import Session
from fontsession.tui.preview import FontPreview, GlyphLines, SampleInput
from fontsession.tui.raster import PREVIEW_LINES, text_mask
from fontsession.tui.sample import PRESETS, line_choices

SIZE = (100, 32)


def _session_with(path, env, *specs):
    with Session.create(path, templates=env["templates"], cache=env["cache"]) as s:
        for spec in specs:
            s.add([spec])


def _mask_of(lines: GlyphLines, choices, flow: bool = False):
    w, h = lines.size.width, lines.size.height
    return text_mask(lines.glyphs, lines.metrics, w * 2, h * 4, choices, flow)


def _dots_of(lines: GlyphLines, choices, flow: bool = False) -> int:
    return int(_mask_of(lines, choices, flow).sum())


async def test_type_a_sample_text_keep_it_and_find_it_after_reopening(session_path, tui_env, capsys):
    _session_with(session_path, tui_env, f"{LORA}:A")
    app = open_app(session_path, tui_env)
    text = "quiz HAVANA"  # a q typed into the input is a letter, not quit
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        preview = app.main.query_one(FontPreview)
        dots = app.main.query_one(GlyphLines)
        default = dots.lit
        assert default == _dots_of(dots, PREVIEW_LINES)
        await pilot.press("p")
        await pilot.pause()
        assert preview.editing and isinstance(app.focused, SampleInput)
        await pilot.press(*text)
        await pilot.pause()
        assert app.is_running and app.focused.value == text
        # the preview follows the keys: it sets the words typed, not the default lines
        assert dots.lit == _dots_of(dots, line_choices(text), flow=True) and dots.lit != default
        await pilot.press("enter")
        await settle(pilot)
        assert not preview.editing
        assert "preview · revision 1 · your text" in str(preview.query_one("#preview-title").render())
        await pilot.press("q")
        await pilot.pause()
    assert not app.is_running
    with Session.open(session_path, cache=tui_env["cache"]) as s:
        assert s.sample_text == text and len(s.revisions()) == 1  # a setting, no revision
    assert cli.main(["show", str(session_path), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["sample_text"] == text
    again = open_app(session_path, tui_env)
    async with again.run_test(size=SIZE) as pilot:
        await settle(pilot)
        preview = again.main.query_one(FontPreview)
        dots = again.main.query_one(GlyphLines)
        assert preview.sample_text == text
        assert dots.lit == _dots_of(dots, line_choices(text), flow=True)


async def test_presets_and_escape_puts_the_text_before_back(session_path, tui_env):
    _session_with(session_path, tui_env, f"{LORA}:A")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        preview = app.main.query_one(FontPreview)
        dots = app.main.query_one(GlyphLines)
        await pilot.press("p", "down")  # from the default lines: the next preset
        await pilot.pause()
        assert app.focused.value == PRESETS[1][1]
        await pilot.press("down", "down")
        await pilot.pause()
        assert app.focused.value == "Hamburgefonstiv" and preview.sample_text == "Hamburgefonstiv"
        assert dots.lit == _dots_of(dots, (("Hamburgefonstiv",),))
        await pilot.press("enter")
        await settle(pilot)
        await pilot.press("p", *" and more", "escape")
        await settle(pilot)
        assert not preview.editing and preview.sample_text == "Hamburgefonstiv"
        assert dots.lit == _dots_of(dots, (("Hamburgefonstiv",),))
        assert app.main.view.current == 1  # Escape closed the input: no job was cancelled, nothing undone
        # the palette sets a preset directly
        await pilot.press("ctrl+p")
        await pilot.pause()
        await pilot.press(*"Sample text: Latin")
        await settle(pilot)
        await pilot.press("enter")
        await settle(pilot)
        assert preview.sample_text == PRESETS[-1][1]
        assert "· Latin-1" in str(preview.query_one("#preview-title").render())
        # a character the font lacks is named in the title
        preview.set_sample_text("A\u0283 B")
        assert "not in the font: \u0283" in str(preview.query_one("#preview-title").render())
    with Session.open(session_path, cache=tui_env["cache"]) as s:
        assert s.sample_text == PRESETS[-1][1]


async def test_an_empty_text_is_the_default_lines_again(session_path, tui_env):
    _session_with(session_path, tui_env, f"{LORA}:A")
    with Session.open(session_path, cache=tui_env["cache"]) as s:
        s.set_sample_text("Hamburgefonstiv")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        dots = app.main.query_one(GlyphLines)
        assert dots.lit == _dots_of(dots, (("Hamburgefonstiv",),))
        await pilot.press("p", "ctrl+u", "enter")  # ctrl+u: clear the input
        await settle(pilot)
        assert dots.lit == _dots_of(dots, PREVIEW_LINES)
    with Session.open(session_path, cache=tui_env["cache"]) as s:
        assert s.sample_text is None


def _lines_of_ink(mask) -> int:
    rows = mask.any(axis=1).astype(int)
    return int((rows[1:] > rows[:-1]).sum() + rows[0])


async def test_your_words_fall_in_a_waterfall_of_sizes_where_there_is_room(session_path, tui_env):
    """One word leaves room below it in the full-screen preview: it is set again, smaller and
    smaller; the default lines have none."""
    _session_with(session_path, tui_env, f"{LORA}:A")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=(120, 40)) as pilot:
        await settle(pilot)
        await pilot.press("z")
        await settle(pilot)
        preview = app.main.query_one(FontPreview)
        dots = app.main.query_one(GlyphLines)
        assert not preview.flow and dots.lit == _dots_of(dots, PREVIEW_LINES)
        preview.set_sample_text("Hamburgefonstiv")
        await pilot.pause()
        assert dots.size.height > 30  # the preview full screen, not its share of the main screen
        word = line_choices("Hamburgefonstiv")
        one = _mask_of(dots, word)
        assert preview.flow and dots.lit == _dots_of(dots, word, flow=True)
        assert _lines_of_ink(dots.mask) >= _lines_of_ink(one) + 2  # two smaller lines at least
        assert dots.lit > int(one.sum())
