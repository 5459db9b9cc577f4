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
from rich.style import Style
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


def _quantised(c: np.ndarray) -> np.ndarray:
    return np.round(np.asarray(c, dtype=np.float64) * 16.0) / 16.0  # the snapshot's grid


def _with_a_loop(c: np.ndarray) -> np.ndarray:
    """``c`` with a small loop (two extra turns) tied into it at its first point."""
    c = np.asarray(c, dtype=np.float64)
    t = np.linspace(0.0, 4.0 * np.pi, 48, endpoint=False)
    loop = c[0] + 8.0 * np.stack([np.cos(t) - 1.0, np.sin(t)], axis=1)
    return np.vstack([c[:1], loop, c])


def test_a_blended_glyph_is_measured_against_its_templates_turning_and_a_loop_flags_it(session_path, tui_env):
    """Every blended glyph carries its excess turning, measured on the snapshot's grid of 1/16
    unit as on the glyph as generated (within 5%); a loop tied into one makes it a blob."""
    import dataclasses

    from fontsession import pipeline
    from fontsession.engine.blending.blobs import EXCESS_LIMIT
    from fontsession.session.origins import glyph_origins

    _session_with(session_path, tui_env, f"{LORA}:A")
    with Session.open(session_path, cache=tui_env["cache"]) as s:
        origins = s.glyph_origins()
        templates, rev = s.templates, s.revision()
        gen = pipeline.generate(pipeline.parse_spec(f"{LORA}:A"), templates)
    blended = {c: o for c, o in origins.items() if o.kind == "blended"}
    assert len(blended) > 60 and all(o.turning is not None for o in blended.values())
    assert sum(o.blob for o in blended.values()) <= 0.05 * len(blended)
    assert all(0.8 < o.turning < 1.5 for o in blended.values())
    spec = pipeline.font_spec(gen)
    exact = glyph_origins(spec, rev.skin_weights, {"A": "lora"}, templates)
    on_grid = dataclasses.replace(
        spec,
        glyphs=tuple(
            dataclasses.replace(g, contours=tuple(_quantised(c) for c in g.contours)) if g.contours else g
            for g in spec.glyphs
        ),
    )
    grid = glyph_origins(on_grid, rev.skin_weights, {"A": "lora"}, templates)
    for ch in "BHOaegnos":
        assert abs(grid[ch].turning / exact[ch].turning - 1.0) < 0.05, ch
    looped = dataclasses.replace(
        spec,
        glyphs=tuple(
            dataclasses.replace(g, contours=(_with_a_loop(g.contours[0]), *g.contours[1:])) if g.char == "H" else g
            for g in spec.glyphs
        ),
    )
    h = glyph_origins(looped, rev.skin_weights, {"A": "lora"}, templates)["H"]
    assert not exact["H"].blob and h.blob and h.turning > EXCESS_LIMIT


async def test_a_blob_is_marked_in_the_overview(session_path, tui_env):
    import dataclasses

    from fontsession.tui.screens.overview import BLOB_INK, BLOB_MARK, OverviewData, legend

    _session_with(session_path, tui_env, f"{LORA}:A")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await pilot.press("g")
        await settle(pilot)
        screen = app.screen
        grid = screen.query_one(GlyphGrid)
        data = grid.data
        grid.select_char("n")
        await pilot.pause()
        assert "turning " in str(screen.query_one("#overview-line").render())  # × its templates
        # the same glyphs with the n's turning made a blob's: its tile gets the red mark
        origins = dict(data.origins)
        origins["n"] = dataclasses.replace(origins["n"], turning=1.4)
        grid.data = OverviewData(data.revision, data.glyphs, data.metrics, origins, data.chars)
        grid._layout()
        i = data.chars.index("n")
        r, c = divmod(i, grid.cols)
        assert grid._chars[r * grid.th][(c + 1) * grid.tw - 1] == BLOB_MARK
        assert grid._styles[r * grid.th][(c + 1) * grid.tw - 1] == BLOB_INK
        j = data.chars.index("m")
        r, c = divmod(j, grid.cols)
        assert grid._chars[r * grid.th][(c + 1) * grid.tw - 1] != BLOB_MARK
        assert f"{BLOB_MARK} 1 turning more than their templates" in legend(origins).plain
        assert BLOB_MARK not in legend(data.origins).plain


def test_every_tile_is_its_glyph_drawn_alone(session_path, tui_env):
    """All the tiles are placed in one go: each one must be exactly its glyph drawn on its own
    (its scale, its centring, its polygons closed on their own first points), wherever it is
    in the grid, and a glyph that is not drawable leaves its tile empty."""
    from fontsession.tui.screens.overview import tile_masks

    _session_with(session_path, tui_env, f"{LORA}:A")
    with Session.open(session_path, cache=tui_env["cache"]) as s:
        glyphs, metrics = s.glyphs(), s.font_metrics()
    glyphs = dict(glyphs, **{"\u2603": [np.array([[0.0, 0.0], [np.nan, 1.0], [2.0, 0.0]])], "|": [np.zeros((2, 2))]})
    chars = ("A", "W", "i", " ", "\u2603", "|", "g", "\u00e9", "m", ".", "Q")
    for cols, tw, th in ((4, 9, 6), (3, 6, 4), (11, 12, 8)):
        grid = tile_masks(glyphs, metrics, chars, cols, tw, th)
        for i, ch in enumerate(chars):
            r, c = divmod(i, cols)
            tile = grid[r * th * 4 : (r + 1) * th * 4, c * tw * 2 : (c + 1) * tw * 2]
            alone = tile_masks(glyphs, metrics, (ch,), 1, tw, th)
            assert np.array_equal(tile, alone), (ch, cols)
            assert tile.any() == (ch in "AWigém.Q"), ch


async def test_every_cell_of_the_grid_is_on_its_own_background(session_path, tui_env):
    """A cell drawn without a background shows the terminal's own (white in a light terminal,
    under light grey dots): the grid's cells carry the widget's, the highlighted tile its own."""
    from fontsession.tui.screens.overview import HIGHLIGHT

    _session_with(session_path, tui_env, f"{LORA}:A")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await pilot.press("g")
        await settle(pilot)
        grid = app.screen.query_one(GlyphGrid)
        own = grid.rich_style.bgcolor
        assert own is not None
        highlight = Style(bgcolor=HIGHLIGHT).bgcolor
        seen = set()
        for y in range(grid.size.height):
            strip = grid.render_line(y)
            assert strip.cell_length == grid.size.width
            for seg in strip:
                seen.add(seg.style.bgcolor if seg.style else None)
        assert seen == {own, highlight}


async def test_the_large_view_names_every_template_whole(session_path, tui_env):
    """Beside the bars, each template's name in full where a bar of a few cells still fits
    ("libre-baskerville 400" was cut to "libre-baskerville …" beside a bar of 7 cells)."""
    import dataclasses

    from fontsession.tui.screens.overview import MIN_BAR

    _session_with(session_path, tui_env, f"{LORA}:A")
    for size in ((80, 24), (120, 40)):
        app = open_app(session_path, tui_env)
        async with app.run_test(size=size) as pilot:
            await settle(pilot)
            await pilot.press("g")
            await settle(pilot)
            app.screen.query_one(GlyphGrid).select_char("a")
            await pilot.press("enter")
            await settle(pilot)
            large = app.screen
            assert isinstance(large, GlyphScreen) and large.char == "a"
            # the bundled database's longest names (a blend here is of the four test templates)
            templates = (
                ("libre-baskerville-latin-400-normal", 0.41),
                ("roboto-slab-latin-400-normal", 0.33),
                ("lora-latin-400-normal", 0.26),
            )
            origins = dict(large.data.origins)
            origins["a"] = dataclasses.replace(origins["a"], templates=templates)
            large.data = dataclasses.replace(large.data, origins=origins)
            large._show()
            await pilot.pause()
            about = str(large.query_one("#glyph-about").render())
            rows = about.split("templates weighing most in it")[1].strip().splitlines()
            width = large.query_one("#glyph-info").size.width
            for (tid, w), row in zip(templates, rows):
                name = short_template(tid)
                assert row.startswith(name + " ") and row.endswith(f"{w:.2f}") and len(row) <= width, row
                assert row[len(name) :].count("…") == 0 and len(row) - len(f"{w:.2f}") - len(name) >= MIN_BAR
