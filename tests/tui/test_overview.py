"""The glyph overview (issue 21): every glyph of the revision, how it was made, one large, imported.

Checked against the session itself: the title counts the revision's
glyphs, each tile is drawn in its kind's colour (the key character as an
example, an accented letter as a composite), the large view draws the
glyph chosen and lists the templates of its own blend (its variant's
member weights, computed here independently), and ``a`` there opens the
import dialog for that character, whose import lands on the main screen.
"""

from __future__ import annotations

import numpy as np
from tui_fixtures import LORA, ROBOTO, open_app, settle

from fontsession.session import Session
from fontsession.tui.dialogs.import_dialog import ImportDialog
from fontsession.tui.panels import short_template
from fontsession.tui.preview import GlyphLines
from fontsession.tui.raster import text_mask
from fontsession.tui.screens.main import MainScreen
from fontsession.tui.screens.overview import KIND_STYLE, GlyphGrid, GlyphScreen, OverviewScreen

SIZE = (100, 32)


def _session_with(path, env, *specs):
    with Session.create(path, templates=env["templates"], cache=env["cache"]) as s:
        for spec in specs:
            s.add([spec])


def _tile_inks(grid: GlyphGrid, ch: str) -> set[str]:
    """The styles of the lit cells of ``ch``'s tile."""
    i = grid.data.chars.index(ch)
    r, c = divmod(i, grid.cols)
    out = set()
    for y in range(r * grid.th, (r + 1) * grid.th):
        for x in range(c * grid.tw, (c + 1) * grid.tw - 1):
            if grid._chars[y][x] not in (" ", "\u2800"):
                out.add(grid._styles[y][x])
    return out


async def test_the_overview_shows_every_glyph_marked_by_how_it_was_made(session_path, tui_env):
    _session_with(session_path, tui_env, f"{LORA}:A")
    with Session.open(session_path, cache=tui_env["cache"]) as s:
        origins = s.glyph_origins()
    assert origins["A"].kind == "example" and "lora-latin-400-normal.woff2" in origins["A"].detail
    assert origins["a"].kind == "blended" and origins["a"].templates
    assert origins["\u00e9"].kind == "composite" and origins["\u00e9"].detail == "e + \u00b4"
    borrowed = [c for c, o in origins.items() if o.kind == "borrowed"]
    assert borrowed and all(origins[c].detail == f"from {origins[c].templates[0][0]}" for c in borrowed)
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await pilot.press("g")
        await settle(pilot)
        screen = app.screen
        assert isinstance(screen, OverviewScreen)
        assert screen.title == f"{len(origins)} glyphs" and len(origins) > 150
        grid = screen.query_one(GlyphGrid)
        assert grid.char == "A"  # it opens on the key character the canvas shows
        assert _tile_inks(grid, "A") == {KIND_STYLE["example"][0]}
        assert _tile_inks(grid, "a") == {KIND_STYLE["blended"][0]}
        # composites: in their colour, with their mark in the tile's corner (scrolled to)
        grid.select_char("\u00e9")
        await pilot.pause()
        assert _tile_inks(grid, "\u00e9") == {KIND_STYLE["composite"][0]}
        i = grid.data.chars.index("\u00e9")
        r, c = divmod(i, grid.cols)
        assert grid._chars[r * grid.th][(c + 1) * grid.tw - 1] == "+"
        assert grid.top <= r < grid.top + grid.visible_rows  # the highlight is in view
        line = str(screen.query_one("#overview-line").render())
        assert "\u00e9" in line and "composite: e + \u00b4" in line
        assert _tile_inks(grid, borrowed[0]) == {KIND_STYLE["borrowed"][0]}
        # a space has nothing to draw; every glyph with an outline lights its tile
        assert all(_tile_inks(grid, ch) for ch in "AaBbxyz019&")
        await pilot.press("escape")
        await pilot.pause()
        assert isinstance(app.screen, MainScreen)


async def test_select_a_glyph_see_it_large_with_its_templates_and_import_it(session_path, tui_env):
    _session_with(session_path, tui_env, f"{LORA}:A")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await pilot.press("g")
        await settle(pilot)
        grid = app.screen.query_one(GlyphGrid)
        await pilot.press("right", "down")  # from A: B, then the glyph a row below it
        await pilot.pause()
        ch = grid.data.chars[1 + grid.cols]
        assert grid.char == ch
        await pilot.press("enter")
        await pilot.pause()
        large = app.screen
        assert isinstance(large, GlyphScreen) and large.char == ch
        dots = large.query_one(GlyphLines)
        w, h = dots.size.width, dots.size.height
        assert dots.lit > 200 and dots.lit == int(
            text_mask(grid.data.glyphs, grid.data.metrics, w * 2, h * 4, ((ch,),)).sum()
        )
        # its templates: the blend of its own variant, heaviest first (computed here on its own)
        with Session.open(session_path, cache=tui_env["cache"]) as s:
            ts = s.templates.set
            wts = np.array([s.revision().skin_weights.get(t, 0.0) for t in ts.ids])
            stack = ts.pick_variant(ch, wts)
            mw = stack.member_weights(wts)
            best = int(np.argmax(mw))
            heaviest = ts.ids[int(stack.members[best])]
        about = str(large.query_one("#glyph-about").render())
        assert "templates weighing most in it" in about
        first = about.split("templates weighing most in it")[1].strip().splitlines()[0]
        assert first.startswith(short_template(heaviest)) and first.endswith(f"{mw[best]:.2f}")
        # ← → step through the glyphs; the overview below follows
        await pilot.press("right")
        await pilot.pause()
        assert large.char == grid.data.chars[2 + grid.cols] and grid.char == large.char
        await pilot.press("left")
        await pilot.pause()
        # a: the import dialog for that character; a font file alone means its ch
        await pilot.press("a")
        await pilot.pause()
        dialog = app.screen
        assert isinstance(dialog, ImportDialog) and dialog.char == ch
        assert dialog.query_one("#chars").value == ch and app.focused.id == "spec"
        assert f"Import {ch} as a key character" in str(dialog.query_one(".dialog-title").render())
        await pilot.press(*str(ROBOTO), "enter")
        await settle(pilot)
        assert isinstance(app.screen, MainScreen)  # back where the import shows
        assert app.main.char == ch and app.main.view.current == 2
    with Session.open(session_path, cache=tui_env["cache"]) as s:
        kc = s.key_char(ch)
        assert kc.source.startswith("roboto-latin-400-normal.woff2") and s.glyph_origins()[ch].kind == "example"


async def test_a_click_opens_a_glyph_and_escape_from_the_dialog_comes_back(session_path, tui_env):
    _session_with(session_path, tui_env, f"{LORA}:A")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await pilot.press("ctrl+p")
        await pilot.pause()
        await pilot.press(*"Glyph overview")
        await settle(pilot)
        await pilot.press("enter")
        await settle(pilot)
        assert isinstance(app.screen, OverviewScreen)
        grid = app.screen.query_one(GlyphGrid)
        await pilot.click(grid, offset=(grid.tw * 2 + 1, 1))  # the third tile
        await pilot.pause()
        assert isinstance(app.screen, GlyphScreen) and app.screen.char == grid.data.chars[2]
        await pilot.press("a")
        await pilot.pause()
        await pilot.press("escape")  # no import: back to the large glyph
        await pilot.pause()
        assert isinstance(app.screen, GlyphScreen)
        await pilot.press("escape", "escape")
        await pilot.pause()
        assert isinstance(app.screen, MainScreen) and app.main.view.current == 1
