"""Compare revisions (issue 21): two revisions' previews one above the other, and checking one out.

Checked against the session itself: each preview's picture is the one its
revision's own glyphs make (rasterised here from ``Session.glyphs(n)``), the
two differ as those revisions differ, and ``o`` makes the revision below the
current one in the session file.
"""

from __future__ import annotations

import numpy as np
from tui_fixtures import LORA, ROBOTO, open_app, settle

from fontsession.session import Session
from fontsession.tui.panels import HistoryList
from fontsession.tui.preview import FontPreview, GlyphLines
from fontsession.tui.raster import text_mask
from fontsession.tui.screens.compare import CompareScreen
from fontsession.tui.screens.main import MainScreen

SIZE = (100, 32)


def _three_revisions(path, env):
    with Session.create(path, templates=env["templates"], cache=env["cache"]) as s:
        s.add([f"{LORA}:A"], message="add A")
        s.add([f"{ROBOTO}:R"], message="add R")
        s.add([f"{ROBOTO}:o"], message="add o")


def _expected(path, env, n, lines: GlyphLines, preview: FontPreview) -> np.ndarray:
    """The picture revision ``n``'s glyphs make in ``lines`` (read from the session file)."""
    with Session.open(path, cache=env["cache"]) as s:
        glyphs, metrics = s.glyphs(n), s.font_metrics(n)
    w, h = lines.size.width, lines.size.height
    return text_mask(glyphs, metrics, w * 2, h * 4, preview.choices)


def _pictures(screen):
    top = screen.query_one("#compare-current", FontPreview)
    below = screen.query_one("#compare-chosen", FontPreview)
    return top, below


async def _highlight(pilot, n: int) -> None:
    hist = pilot.app.main.query_one(HistoryList)
    hist.highlighted = [o.id for o in hist.options].index(f"rev-{n}")
    await settle(pilot)


async def test_compare_shows_the_current_and_the_highlighted_revision(session_path, tui_env):
    _three_revisions(session_path, tui_env)
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await _highlight(pilot, 1)
        await pilot.press("c")
        await settle(pilot)
        screen = app.screen
        assert isinstance(screen, CompareScreen)
        top, below = _pictures(screen)
        assert (top.revision, below.revision) == (3, 1)
        assert str(top.query_one("#preview-title").render()).startswith("current · revision 3 · add o")
        assert str(below.query_one("#preview-title").render()).startswith("chosen · revision 1 · add A")
        # each picture is its own revision's glyphs, and they differ as the revisions do
        masks = {}
        for p in (top, below):
            lines = p.query_one(GlyphLines)
            masks[p.revision] = lines.mask
            assert lines.lit > 500
            assert np.array_equal(lines.mask, _expected(session_path, tui_env, p.revision, lines, p))
        other = _expected(session_path, tui_env, 1, top.query_one(GlyphLines), top)
        assert masks[3].shape == other.shape and (masks[3] != other).sum() > 100  # not revision 1's picture
        # ↑ ↓ choose another one below, never the current one
        await pilot.press("up")
        await settle(pilot)
        assert below.revision == 2
        await pilot.press("up")
        await settle(pilot)
        assert below.revision == 2  # 3 is on top
        lines = below.query_one(GlyphLines)
        assert np.array_equal(lines.mask, _expected(session_path, tui_env, 2, lines, below))
        await pilot.press("escape")
        await pilot.pause()
        assert isinstance(app.screen, MainScreen) and app.main.view.current == 3
    with Session.open(session_path, cache=tui_env["cache"]) as s:
        assert s.current == 3  # looking checked nothing out


async def test_checking_out_from_compare_makes_it_current_in_the_session_file(session_path, tui_env):
    _three_revisions(session_path, tui_env)
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        # the palette's command; with the current revision highlighted, its parent comes below
        await pilot.press("ctrl+p")
        await pilot.pause()
        await pilot.press(*"Compare revisions")
        await pilot.pause()
        await pilot.press("enter")
        await settle(pilot)
        screen = app.screen
        assert isinstance(screen, CompareScreen)
        top, below = _pictures(screen)
        assert (top.revision, below.revision) == (3, 2)
        await pilot.press("o")
        await settle(pilot)
        with Session.open(session_path, cache=tui_env["cache"]) as s:
            assert s.current == 2
        # it goes on top, the one that was current below (o again goes back)
        assert (top.revision, below.revision) == (2, 3)
        lines = top.query_one(GlyphLines)
        assert np.array_equal(lines.mask, _expected(session_path, tui_env, 2, lines, top))
        assert app.main.view.current == 2
        await pilot.press("escape")
        await pilot.pause()
        assert isinstance(app.screen, MainScreen)
        assert app.main.query_one(FontPreview).revision == 2
        hist = app.main.query_one(HistoryList)
        assert HistoryList.revision_of(hist.highlighted_option.id) == 2


async def test_compare_needs_two_revisions(session_path, tui_env):
    with Session.create(session_path, templates=tui_env["templates"], cache=tui_env["cache"]) as s:
        s.add([f"{LORA}:A"])
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await pilot.press("c")
        await pilot.pause()
        assert isinstance(app.screen, MainScreen)
        assert any("two revisions" in n.message for n in app._notifications)


async def test_your_words_are_set_alike_in_both_previews_without_a_waterfall(session_path, tui_env):
    """The sample text goes to the compare view as it is on the main screen, set in one size
    there (a waterfall fits below one revision's words and not the other's: the two pictures
    would no longer be set alike), while the main preview keeps its waterfall."""
    _three_revisions(session_path, tui_env)
    app = open_app(session_path, tui_env)
    async with app.run_test(size=(100, 60)) as pilot:  # room below one line of the words
        await settle(pilot)
        await pilot.press("p", *"Hamburgefonstiv", "enter")
        await settle(pilot)
        main = app.main.query_one(FontPreview)
        assert main.flow and main.query_one(GlyphLines).mask is not None
        await pilot.press("c")
        await settle(pilot)
        top, below = _pictures(app.screen)
        assert top.sample_text == below.sample_text == "Hamburgefonstiv"
        for p in (top, below):
            lines = p.query_one(GlyphLines)
            w, h = lines.size.width, lines.size.height
            with Session.open(session_path, cache=tui_env["cache"]) as s:
                glyphs, metrics = s.glyphs(p.revision), s.font_metrics(p.revision)
            one_size = text_mask(glyphs, metrics, w * 2, h * 4, p.choices, False)
            assert not p.flow and np.array_equal(lines.mask, one_size)
            # where a waterfall would have fallen below the words: not drawn here
            assert not np.array_equal(one_size, text_mask(glyphs, metrics, w * 2, h * 4, p.choices, True))
