"""The terminal app end to end, headless (App.run_test + Pilot), on a small template set.

Every flow of issue 8: import from a font and from an SVG through the
dialog; drag a skeleton vertex; nudge with keys; assign a stretch; undo and
redo; a second key character changes the weights; a key character that
needs correction is corrected until it is used; export the current and a
past revision and reopen the files; quit, reopen, and find everything as it
was.  The tests wait for the session worker explicitly (no sleeps) and then
check the session itself, not only the screen.
"""

from __future__ import annotations

import numpy as np
import pytest
from fontTools.ttLib import TTFont
from helpers import svg
from tui_fixtures import LORA, ROBOTO, open_app, settle

from fontsession.session import Session
from fontsession.tui.app import FontsessionApp
from fontsession.tui.canvas import GlyphCanvas, Selection
from fontsession.tui.dialogs.export_dialog import ExportDialog
from fontsession.tui.dialogs.import_dialog import ImportDialog
from fontsession.tui.panels import HistoryList, KeyCharList, WeightsPanel
from fontsession.tui.preview import FontPreview, GlyphLines

SIZE = (100, 32)


def _cell(canvas: GlyphCanvas, p) -> tuple[int, int]:
    d = canvas._view.to_dots(p)
    sx, sy = canvas._view.dot_size
    return int(d[0] // sx), int(d[1] // sy)


async def _import(pilot, spec: str) -> None:
    await pilot.press("a")
    await pilot.pause()
    assert isinstance(pilot.app.screen, ImportDialog)
    assert pilot.app.focused.id == "spec"  # the cursor starts in the SPEC field
    await pilot.press(*spec, "enter")
    await settle(pilot)


async def test_import_from_a_font_through_the_dialog(session_path, tui_env):
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        main = app.main
        assert main.view.current is None
        await _import(pilot, f"{LORA}:A")
        assert main.view.current == 1
        assert [k.char for k in main.view.key_chars] == ["A"]
        assert main.query_one(KeyCharList).option_count == 1
        assert "✓ used" in str(main.query_one(KeyCharList).get_option_at_index(0).prompt)
        # the canvas shows A with its skeleton; the preview shows revision 1's glyphs
        canvas = main.query_one(GlyphCanvas)
        assert canvas.key_char.char == "A" and canvas.key_char.vertices
        preview = main.query_one(FontPreview)
        assert preview.revision == 1 and len(preview.glyphs) > 50
        assert main.query_one(GlyphLines).lit > 100
        assert "lora 400" in str(main.query_one(WeightsPanel).render())
    with Session.open(session_path, cache=tui_env["cache"]) as s:
        assert s.current == 1 and s.key_char("A").state == "ok"


async def test_import_an_svg_drawing_through_the_dialog(session_path, tui_env, tmp_path):
    drawing = svg(tmp_path, '<path fill-rule="evenodd" d="M10 10 H90 V90 H10 Z M28 28 V72 H72 V28 Z"/>', name="o.svg")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await _import(pilot, f"O={drawing}")
        kc = app.main.key_char()
        assert kc.char == "O" and kc.state == "ok" and "o.svg" in kc.source
        assert app.main.query_one(FontPreview).revision == app.main.view.current == 1


async def test_a_bad_spec_is_said_in_the_dialog_and_a_bad_file_in_a_notification(session_path, tui_env, tmp_path):
    junk = tmp_path / "junk.otf"
    junk.write_bytes(b"not a font at all")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await pilot.press("a")
        await pilot.press(*"nowhere.otf:A", "enter")
        await pilot.pause()
        dialog = app.screen
        assert isinstance(dialog, ImportDialog)  # still open, saying why
        assert "no such file" in str(dialog.query_one("#error").render())
        dialog.query_one("#spec").value = f"{junk}:A"
        await pilot.press("enter")
        await settle(pilot)
        assert app.main.view.current is None  # nothing changed
        notes = [n.message for n in app._notifications]
        assert any("junk.otf" in m for m in notes), notes
        assert app.is_running


async def _session_with(session_path, tui_env, *specs):
    with Session.create(session_path, templates=tui_env["templates"], cache=tui_env["cache"]) as s:
        for spec in specs:
            s.add([spec])


async def test_drag_a_skeleton_vertex_makes_a_revision(session_path, tui_env):
    await _session_with(session_path, tui_env, f"{LORA}:A")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        canvas = app.main.query_one(GlyphCanvas)
        before = dict(canvas.key_char.vertices)
        x, y = _cell(canvas, before["apex"])
        await pilot.mouse_down(canvas, offset=(x, y))
        assert canvas.selection == Selection("vertex", "apex")
        await pilot.hover(canvas, offset=(x + 3, y + 1))
        await pilot.mouse_up(canvas, offset=(x + 3, y + 1))
        await settle(pilot)
        assert app.main.view.current == 2
        assert "move vertex apex" in app.main.view.revision.message
        after = app.main.key_char().vertices["apex"]
        step = canvas._view.units_per_cell()
        assert after[0] - before["apex"][0] == pytest.approx(3 * step, rel=0.1)
        assert after[1] < before["apex"][1]  # down on screen is down in font units
        assert app.main.query_one(FontPreview).revision == 2


async def test_nudge_with_keys_and_a_burst_is_not_lost(session_path, tui_env):
    await _session_with(session_path, tui_env, f"{LORA}:A")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        canvas = app.main.query_one(GlyphCanvas)
        canvas.focus()
        await pilot.press("tab")
        name = canvas.selection.name
        x0 = app.main.key_char().vertices[name][0]
        await pilot.press("right")
        await settle(pilot)
        assert app.main.view.current == 2
        assert app.main.key_char().vertices[name][0] == pytest.approx(x0 + 10)
        # three more presses while the first is still being estimated: three more revisions
        await pilot.press("shift+right", "left", "left")
        await settle(pilot)
        assert app.main.view.current == 5
        assert app.main.key_char().vertices[name][0] == pytest.approx(x0 + 10 + 100 - 20)


async def test_assign_a_stretch_of_outline(session_path, tui_env):
    await _session_with(session_path, tui_env, f"{LORA}:A")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        canvas = app.main.query_one(GlyphCanvas)
        kc = canvas.key_char

        def clickable(c, i):  # a click on the point's cell selects that very point
            return canvas.hit(*_cell(canvas, kc.contours[c][i]), points_only=True) == Selection(
                "point", contour=c, index=i
            )

        # grow the apex's main feature by the few points after it (a plausible correction)
        c = next(c for c, owners in enumerate(kc.owners) if "apex" in owners)
        owners = kc.owners[c]
        n = len(owners)
        last = max(i for i in range(n) if owners[i] == "apex" and owners[(i + 1) % n] != "apex")
        a = next(j % n for j in range(last, last - n, -1) if owners[j % n] == "apex" and clickable(c, j % n))
        b = next(j % n for j in range(last + 1, last + 4) if clickable(c, j % n))
        await pilot.click(canvas, offset=_cell(canvas, kc.contours[c][a]))
        assert canvas.selection == Selection("point", contour=c, index=a)
        await pilot.click(canvas, offset=_cell(canvas, kc.contours[c][b]), control=True)
        assert canvas.stretch == (c, a, b)
        await pilot.press("tab")  # choose the skeleton element: tab to the apex
        while canvas.element != "apex":
            await pilot.press("tab")
        assert canvas.stretch == (c, a, b)  # choosing the element keeps the stretch
        await pilot.press("s")
        await settle(pilot)
        assert app.main.view.current == 2, [n.message for n in app._notifications]
        assert f"assign {c}/{a}–{b} to apex" in app.main.view.revision.message
        assert app.main.key_char().version != kc.version  # a new version of A, with the stretch painted


async def test_undo_and_redo(session_path, tui_env):
    await _session_with(session_path, tui_env, f"{LORA}:A", f"{ROBOTO}:R")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        assert app.main.view.current == 2
        await pilot.press("ctrl+z")
        await settle(pilot)
        assert app.main.view.current == 1 and [k.char for k in app.main.view.key_chars] == ["A"]
        assert app.main.query_one(FontPreview).revision == 1
        hist = app.main.query_one(HistoryList)
        assert HistoryList.revision_of(hist.highlighted_option.id) == 1
        await pilot.press("ctrl+y")
        await settle(pilot)
        assert app.main.view.current == 2 and [k.char for k in app.main.view.key_chars] == ["A", "R"]
    with Session.open(session_path, cache=tui_env["cache"]) as s:
        assert s.current == 2


async def test_a_second_key_char_changes_the_weights(session_path, tui_env):
    await _session_with(session_path, tui_env, f"{LORA}:A")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        w1 = dict(app.main.view.revision.skin_weights)
        text1 = str(app.main.query_one(WeightsPanel).render())
        await _import(pilot, f"{ROBOTO}:R")
        w2 = dict(app.main.view.revision.skin_weights)
        assert w1 != w2 and len([v for v in w2.values() if v > 0.01]) >= 2
        text2 = str(app.main.query_one(WeightsPanel).render())
        assert text1 != text2 and "roboto 400" in text2
        assert app.main.key_char().char == "R"  # the canvas shows what was just imported


#: A K drawn as a stem and, 0.9 stroke widths to its right, the arms:
#: too far apart to be joined automatically (the model wants one piece).
DETACHED_K = '<path d="M10 0 H25 V100 H10 Z M37 60 L85 100 L103 100 L53 53 L103 0 L85 0 L37 46 Z"/>'


async def test_correct_a_key_char_until_it_is_used(session_path, tui_env, tmp_path):
    await _session_with(session_path, tui_env, f"{LORA}:A")
    drawing = svg(tmp_path, DETACHED_K, name="k.svg")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await _import(pilot, f"K={drawing}")
        kc = app.main.key_char()
        assert kc.char == "K" and kc.state == "needs correction"  # opened on the canvas
        title = str(app.main.query_one("#canvas-title").render())
        assert "needs correction" in title and "pieces" in title
        assert "⚠" in str(app.main.query_one(KeyCharList).get_option_at_index(1).prompt)
        # thicken the strokes a little: the two pieces grow into one
        await pilot.press("t")
        await pilot.pause()
        dialog = app.screen
        dialog.query_one("#weight").value = "40"
        await pilot.press("enter")
        await settle(pilot)
        kc = app.main.key_char()
        assert kc.char == "K" and kc.state == "ok" and kc.vertices
        assert "K" in app.main.view.revision.key_chars
        assert "✓ used" in str(app.main.query_one(KeyCharList).get_option_at_index(1).prompt)


async def test_export_the_current_and_a_past_revision(session_path, tui_env, tmp_path):
    await _session_with(session_path, tui_env, f"{LORA}:A", f"{ROBOTO}:R")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await pilot.press("e")
        await pilot.pause()
        dialog = app.screen
        assert isinstance(dialog, ExportDialog)
        assert dialog.query_one("#revision").value == "2"
        current = tmp_path / "current.otf"
        dialog.query_one("#path").value = str(current)
        await pilot.press("enter")
        await settle(pilot)
        await pilot.press("e")
        await pilot.pause()
        dialog = app.screen
        past = tmp_path / "past.ttf"
        dialog.query_one("#revision").value = "1"
        dialog.query_one("#format").value = "ttf"
        await pilot.pause()
        dialog.query_one("#path").value = str(past)
        await pilot.press("enter")
        await settle(pilot)
        await pilot.press("e")
        await pilot.pause()
        dialog = app.screen
        dialog.query_one("#every").value = True
        await pilot.pause()
        folder = tmp_path / "all"
        dialog.query_one("#path").value = str(folder)
        await pilot.press("enter")
        await settle(pilot)
        assert app.main.view.current == 2  # exporting changes nothing
    for path, flavour in ((current, "CFF "), (past, "glyf")):
        font = TTFont(path)
        assert flavour in font
        cmap = font.getBestCmap()
        assert ord("A") in cmap and ord("z") in cmap
    # the past revision is the one made from A alone: its R is generated, not Roboto's
    with Session.open(session_path, cache=tui_env["cache"]) as s:
        assert s.revision(1).key_chars.keys() == {"A"}
    assert sorted(p.name for p in folder.iterdir()) == ["rev-0001.otf", "rev-0002.otf"]


async def test_quit_and_reopen_finds_everything_as_it_was(session_path, tui_env):
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await _import(pilot, f"{LORA}:A")
        canvas = app.main.query_one(GlyphCanvas)
        canvas.focus()
        await pilot.press("tab", "up")
        await settle(pilot)
        seen = app.main.view
        await pilot.press("q")
        await pilot.pause()
    assert not app.is_running
    again = open_app(session_path, tui_env)
    async with again.run_test(size=SIZE) as pilot:
        await settle(pilot)
        view = again.main.view
        assert view.current == seen.current == 2
        assert [r.id for r in view.revisions] == [r.id for r in seen.revisions]
        assert view.key_chars[0].vertices == seen.key_chars[0].vertices
        assert view.glyphs.keys() == seen.glyphs.keys()
        for ch in ("a", "R"):  # the same glyphs, to the snapshot's storage precision (< 0.05 font units)
            assert [p.shape for p in view.glyphs[ch]] == [q.shape for q in seen.glyphs[ch]]
            assert all(np.allclose(p, q, atol=0.05) for p, q in zip(view.glyphs[ch], seen.glyphs[ch]))
        assert again.main.query_one(FontPreview).revision == 2


async def test_the_command_palette_runs_actions(session_path, tui_env):
    await _session_with(session_path, tui_env, f"{LORA}:A", f"{ROBOTO}:R")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await pilot.press("ctrl+p")
        await pilot.pause()
        await pilot.press(*"Undo")
        await settle(pilot)  # the palette searches in its own worker
        await pilot.press("enter")
        await settle(pilot)
        assert app.main.view.current == 1


async def test_start_screen_lists_recent_sessions(session_path, tui_env):
    await _session_with(session_path, tui_env, f"{LORA}:A")
    first = open_app(session_path, tui_env)
    async with first.run_test(size=SIZE) as pilot:
        await settle(pilot)
    from fontsession.tui.screens.start import StartScreen

    app = FontsessionApp(None, templates=tui_env["templates"], cache=tui_env["cache"])
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        assert isinstance(app.screen, StartScreen)
        recent = app.screen.query_one("#recent")
        assert recent.get_option_at_index(0).id == str(session_path.resolve())
        recent.focus()
        recent.highlighted = 0
        await pilot.press("enter")
        await settle(pilot)
        assert app.main is not None and app.main.view.current == 1


async def test_a_file_that_is_not_a_session_is_a_notification_and_the_start_screen(tmp_path, tui_env):
    from fontsession.tui.screens.start import StartScreen

    bad = tmp_path / "notes.fontsession"
    bad.write_text("these are my notes, not a session")
    app = open_app(bad, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        assert isinstance(app.screen, StartScreen)
        assert any("notes.fontsession" in n.message or "session" in n.message for n in app._notifications)
        assert app.is_running
    assert bad.read_text() == "these are my notes, not a session"  # untouched


async def test_the_title_stops_saying_working_when_every_job_is_done(session_path, tui_env):
    """Opening queues two jobs, the session and (in the background, showing nothing) the
    template database: when both are done the title names the revision only."""
    await _session_with(session_path, tui_env, f"{LORA}:A")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        assert not app.runner.busy
        assert app.main.sub_title == "revision 1", app.main.sub_title
        await _import(pilot, f"{ROBOTO}:R")
        await settle(pilot)
        assert app.main.sub_title == "revision 2", app.main.sub_title
