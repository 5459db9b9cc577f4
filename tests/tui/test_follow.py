"""The app follows a key character's file (issue 21): a save elsewhere re-imports it, at once or on r.

The real watcher (watchfiles) runs; each test waits for what it expects
with a deadline, then checks the session file itself.
"""

from __future__ import annotations

import asyncio
import hashlib
import time

from helpers import svg
from tui_fixtures import open_app, settle

from fontsession.session import Session

SIZE = (100, 32)
RING = '<path fill-rule="evenodd" d="M10 10 H90 V90 H10 Z M28 28 V72 H72 V28 Z"/>'
THIN_RING = '<path fill-rule="evenodd" d="M10 10 H90 V90 H10 Z M20 20 V80 H80 V20 Z"/>'
NS = 'xmlns="http://www.w3.org/2000/svg"'


def _session_with_o(session_path, tui_env, tmp_path, mode="auto"):
    drawing = svg(tmp_path, RING, name="o.svg")
    with Session.create(session_path, templates=tui_env["templates"], cache=tui_env["cache"]) as s:
        s.add([f"O={drawing}"])
        if mode != "auto":
            s.set_watch_mode(mode)
    return drawing


def _save(path, body: str) -> None:
    path.write_text(f'<?xml version="1.0"?>\n<svg {NS} viewBox="0 0 100 100">{body}</svg>\n', encoding="utf-8")


def _record_notices(app) -> list[tuple[str, str]]:
    notes: list[tuple[str, str]] = []
    notify = app.notify

    def recording(message, *args, **kw):
        notes.append((str(message), kw.get("severity", "information")))
        return notify(message, *args, **kw)

    app.notify = recording
    return notes


async def _until(pilot, what, seconds: float = 15.0) -> None:
    """Until ``what()`` holds (the app keeps running meanwhile); fails at the deadline."""
    deadline = time.monotonic() + seconds
    while not what():
        assert time.monotonic() < deadline, "timed out"
        await pilot.pause(0.05)
    await settle(pilot)


async def _followed(pilot, path) -> None:
    """Until the app's watcher follows ``path`` (after the session's first view)."""
    await _until(pilot, lambda: path.resolve() in pilot.app.follower.watcher.files)


def _revisions(session_path, tui_env):
    with Session.open(session_path, cache=tui_env["cache"]) as s:
        return s.current, [r.message for r in s.revisions()], s.sources()[0].sha256


async def test_a_saved_drawing_is_re_imported_at_once_with_a_notice(session_path, tui_env, tmp_path):
    drawing = _session_with_o(session_path, tui_env, tmp_path)
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        notes = _record_notices(app)
        await settle(pilot)
        await _followed(pilot, drawing)
        assert app.main.view.current == 1
        _save(drawing, THIN_RING)
        await _until(pilot, lambda: app.main.view.current == 2)
        await _until(pilot, lambda: any("re-imported: revision 2" in m for m, _ in notes))
        kc = app.main.key_char()
        assert kc.char == "O" and kc.state == "ok" and kc.version != 1
    assert not app.follower._thread.is_alive()  # the watcher stops with the app
    current, messages, sha = _revisions(session_path, tui_env)
    assert current == 2 and messages[-1] == "re-import O from o.svg (saved)"
    assert sha == hashlib.sha256(drawing.read_bytes()).hexdigest()


async def test_on_key_mode_says_so_and_waits_for_r(session_path, tui_env, tmp_path):
    drawing = _session_with_o(session_path, tui_env, tmp_path, mode="key")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        notes = _record_notices(app)
        await settle(pilot)
        await _followed(pilot, drawing)
        assert app.main.view.watch_mode == "key"
        _save(drawing, THIN_RING)
        await _until(pilot, lambda: any("press r" in m for m, _ in notes))
        assert drawing.resolve() in app.main.saved
        await asyncio.sleep(0.5)  # nothing more comes: the save waits for the key
        await settle(pilot)
        assert app.main.view.current == 1 and len(app.main.view.revisions) == 1
        await pilot.press("r")
        await settle(pilot)
        assert app.main.view.current == 2 and app.main.saved == {}
        assert any("re-imported: revision 2" in m for m, _ in notes)
        # R: back to re-importing at once (a setting of the session, no revision)
        await pilot.press("R")
        await settle(pilot)
        assert app.main.view.watch_mode == "auto" and app.main.view.current == 2
    with Session.open(session_path, cache=tui_env["cache"]) as s:
        assert s.watch_mode == "auto" and len(s.revisions()) == 2


async def test_a_broken_save_is_a_notice_and_changes_nothing(session_path, tui_env, tmp_path):
    drawing = _session_with_o(session_path, tui_env, tmp_path)
    before = _revisions(session_path, tui_env)
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        notes = _record_notices(app)
        await settle(pilot)
        await _followed(pilot, drawing)
        _save(drawing, '<rect x="10" y="10" width="80" height="80" fill="none" stroke="black"/>')
        await _until(pilot, lambda: any(sev == "error" for _, sev in notes))
        error = next(m for m, sev in notes if sev == "error")
        assert "no filled path" in error and "\n" not in error and "Traceback" not in error
        assert app.main.view.current == 1 and len(app.main.view.revisions) == 1
    assert _revisions(session_path, tui_env) == before


async def test_a_file_gone_is_a_notice_and_followed_when_it_comes_back(session_path, tui_env, tmp_path):
    drawing = _session_with_o(session_path, tui_env, tmp_path)
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        notes = _record_notices(app)
        await settle(pilot)
        await _followed(pilot, drawing)
        drawing.unlink()
        await _until(pilot, lambda: any("o.svg is gone" in m for m, _ in notes))
        assert app.main.view.current == 1 and len(app.main.view.revisions) == 1
        _save(drawing, THIN_RING)  # saved again where it was
        await _until(pilot, lambda: app.main.view.current == 2)
    assert not app.follower._thread.is_alive()
    current, messages, sha = _revisions(session_path, tui_env)
    assert current == 2 and messages == ["add O from o.svg", "re-import O from o.svg (saved)"]
    assert sha == hashlib.sha256(drawing.read_bytes()).hexdigest()
