"""Live drag (issue 21): while a vertex or an outline point is dragged, the canvas draws the move.

Mouse down, move, and before the release: the canvas already shows what
the edit will make — no revision yet, in the session file or on screen;
after the release the one revision comes back, and the canvas drawn from
it is the picture the drag showed.  A point's move redraws the outline
through the moved point; a vertex's move pins the skeleton (the Session's
edit keeps the outline as it is), so the skeleton follows and the outline
stays.
"""

from __future__ import annotations

import numpy as np
import pytest
from tui_fixtures import LORA, open_app, settle

from fontsession.session import Session
from fontsession.tui.canvas import GlyphCanvas, Selection

SIZE = (100, 32)


def _cell(canvas: GlyphCanvas, p) -> tuple[int, int]:
    d = canvas._view.to_dots(p)
    sx, sy = canvas._view.dot_size
    return int(d[0] // sx), int(d[1] // sy)


def _chars(canvas: GlyphCanvas) -> np.ndarray:
    return np.array([list(row) for row in canvas._buffer])


def _revisions(path, env) -> tuple[int, int]:
    with Session.open(path, cache=env["cache"]) as s:
        return s.current, len(list(s.revisions()))


def _session(path, env):
    with Session.create(path, templates=env["templates"], cache=env["cache"]) as s:
        s.add([f"{LORA}:A"])


def _point_to_drag(canvas: GlyphCanvas):
    """An on-curve outline point a click selects, not at the glyph's edge (so a move inward keeps
    the canvas's frame), and the cells to move it by, towards the glyph's middle."""
    kc = canvas.key_char
    allp = np.vstack([np.asarray(c, float) for c in kc.contours])
    middle = allp.mean(axis=0)
    for c, contour in enumerate(kc.contours):
        for i, p in enumerate(np.asarray(contour, float)):
            if not kc.on_curve[c][i]:
                continue
            x, y = _cell(canvas, p)
            if canvas.hit(x, y) != Selection("point", contour=c, index=i):
                continue
            if allp[:, 0].min() + 60 < p[0] < allp[:, 0].max() - 60:
                return c, i, (x, y), (3 if middle[0] > p[0] else -3, 0)
    raise AssertionError("no outline point to drag")


async def test_dragging_an_outline_point_draws_the_outline_through_it_before_the_release(session_path, tui_env):
    _session(session_path, tui_env)
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        canvas = app.main.query_one(GlyphCanvas)
        before = _chars(canvas)
        c, i, (x, y), (dx, dy) = _point_to_drag(canvas)
        start = np.asarray(canvas.key_char.contours[c][i], float)
        await pilot.mouse_down(canvas, offset=(x, y))
        assert canvas.selection == Selection("point", contour=c, index=i)
        await pilot.hover(canvas, offset=(x + dx, y + dy))
        await pilot.pause()
        during = _chars(canvas)
        # the outline has moved: cells on the far side of the point's old place are lit now
        changed = np.argwhere(during != before)
        assert len(changed) > 3
        assert any(abs(cx - (x + dx)) <= 1 and abs(cy - y) <= 2 for cy, cx in changed)
        # nothing was committed: no revision on screen nor in the session file
        assert app.main.view.current == 1 and app.runner.pending == 0
        assert _revisions(session_path, tui_env) == (1, 1)
        await pilot.mouse_up(canvas, offset=(x + dx, y + dy))
        await settle(pilot)
        assert _revisions(session_path, tui_env) == (2, 2)
        assert "move point" in app.main.view.revision.message
        moved = np.asarray(app.main.key_char().contours[c][i], float) - start
        assert moved[0] == pytest.approx(dx * canvas._view.units_per_cell(), rel=0.1)
        # the revision made on release draws what the drag showed
        after = _chars(canvas)
        assert (after != during).sum() <= 2


async def test_dragging_a_vertex_moves_the_skeleton_before_the_release_and_keeps_the_outline(session_path, tui_env):
    _session(session_path, tui_env)
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        canvas = app.main.query_one(GlyphCanvas)
        apex = canvas.key_char.vertices["apex"]
        x, y = _cell(canvas, apex)
        before = _chars(canvas)
        outline_before = canvas._curves()
        await pilot.mouse_down(canvas, offset=(x, y))
        assert canvas.selection == Selection("vertex", "apex")
        await pilot.hover(canvas, offset=(x + 4, y + 2))
        await pilot.pause()
        during = _chars(canvas)
        # the vertex's mark is where the pointer is, and not where it was
        assert during[y + 2][x + 4] == "●" and during[y][x] != "●"
        assert (during != before).sum() > 10  # its label and its edges went with it
        # the outline is the one the edit keeps
        for (p0, n0), (p1, n1) in zip(outline_before, canvas._curves()):
            assert np.array_equal(p0, p1) and np.array_equal(n0, n1)
        assert app.main.view.current == 1 and _revisions(session_path, tui_env) == (1, 1)
        await pilot.mouse_up(canvas, offset=(x + 4, y + 2))
        await settle(pilot)
        assert _revisions(session_path, tui_env) == (2, 2)
        assert "move vertex apex" in app.main.view.revision.message
        after = _chars(canvas)
        assert after[y + 2][x + 4] == "●"
        assert (after != during).sum() <= 2
