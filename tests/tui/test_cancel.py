"""Escape (and the palette) stops a running import or re-estimation, and the session stays as it
was (issue 25).  The slow steps are made slow on purpose: a Python loop before the real work,
which is where a cancel lands (the engine's limits keep every step in C short)."""

from __future__ import annotations

import threading
import time

from test_app import SIZE, _session_with
from tui_fixtures import LORA, ROBOTO, open_app, settle

from fontsession import pipeline
from fontsession.session import Session


def _slow(real, seconds=60.0):
    def slow(*args, **kwargs):
        end = time.monotonic() + seconds
        while time.monotonic() < end:  # Python steps, where the cancel lands ...
            time.sleep(0.002)  # ... that leave the interpreter to the app's thread between them
        return real(*args, **kwargs)

    return slow


async def _until_running(pilot, timeout=30.0) -> str:
    end = time.monotonic() + timeout
    while pilot.app.runner.running is None or not pilot.app.runner.running.startswith(("import", "remove", "job")):
        assert time.monotonic() < end, "the job never started"
        await pilot.pause(0.05)
    return pilot.app.runner.running


def _state(session_path, env):
    with Session.open(session_path, cache=env["cache"]) as s:
        return s.current, [r.id for r in s.revisions()], [k.char for k in s.key_chars()]


async def test_escape_cancels_a_long_import_and_the_session_is_as_it_was(session_path, tui_env, monkeypatch):
    await _session_with(session_path, tui_env, f"{LORA}:A")
    before = _state(session_path, tui_env)
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        monkeypatch.setattr(pipeline, "parse_spec", _slow(pipeline.parse_spec))
        app.main._imported([f"{ROBOTO}:R"])
        await _until_running(pilot)
        t0 = time.monotonic()
        await pilot.press("escape")
        await settle(pilot)
        assert time.monotonic() - t0 < 20
        assert [n.title for n in app._notifications][-1] == "cancelled"
        assert app.main.view.current == 1 and [k.char for k in app.main.view.key_chars] == ["A"]
        assert _state(session_path, tui_env) == before
        # the worker is free: the next import runs, and makes its revision
        monkeypatch.undo()
        app.main._imported([f"{ROBOTO}:R"])
        await settle(pilot)
        assert app.main.view.current == 2 and {k.char for k in app.main.view.key_chars} == {"A", "R"}


async def test_the_palette_cancels_a_long_re_estimation(session_path, tui_env, monkeypatch):
    await _session_with(session_path, tui_env, f"{LORA}:A", f"{ROBOTO}:R")
    before = _state(session_path, tui_env)
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        monkeypatch.setattr(pipeline, "assemble", _slow(pipeline.assemble))
        app.main.action_remove()  # one key char fewer: the weights are estimated again
        await _until_running(pilot)
        await pilot.press("ctrl+p")
        await pilot.pause()
        await pilot.press(*"Cancel the running")
        await pilot.pause(0.3)  # the palette searches in its own worker
        await pilot.press("enter")
        await settle(pilot)
        assert [n.title for n in app._notifications][-1] == "cancelled"
        assert _state(session_path, tui_env) == before
        assert app.main.view.current == before[0]
        # a stop halfway through an estimate must not leave the session's caches half built
        monkeypatch.undo()
        app.main._imported([f"{LORA}:o"])
        await settle(pilot)
        assert app.main.view.current == 3, [n.message for n in app._notifications][-1]


async def test_a_job_stopped_after_its_commit_puts_the_old_revision_back(session_path, tui_env):
    await _session_with(session_path, tui_env, f"{LORA}:A", f"{ROBOTO}:R")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)

        committed = threading.Event()

        def job(s):
            s.remove(["R"])  # revision 3 is made ...
            committed.set()
            _slow(lambda: None)()  # ... and then the job runs on

        app.runner.submit("job that commits early", job)
        await _until_running(pilot)
        end = time.monotonic() + 60
        while not committed.is_set():
            assert time.monotonic() < end
            await pilot.pause(0.05)
        assert app.runner.cancel() == "job that commits early"
        assert app.runner.cancel() is None  # once only
        await settle(pilot)
        note = [n.message for n in app._notifications][-1]
        assert "too late" in note and "revision 2 is current again" in note
        current, revisions, chars = _state(session_path, tui_env)
        assert current == 2 and sorted(chars) == ["A", "R"] and len(revisions) == 3


async def test_escape_with_nothing_running_still_clears_the_selection(session_path, tui_env):
    await _session_with(session_path, tui_env, f"{LORA}:A")
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        from fontsession.tui.canvas import GlyphCanvas, Selection

        canvas = app.main.query_one(GlyphCanvas)
        canvas.focus()
        canvas.selection = Selection("vertex", name="apex")
        await pilot.press("escape")
        await pilot.pause()
        assert canvas.selection is None
        assert app.runner.cancel() is None


async def test_a_cancel_in_the_middle_of_real_work_leaves_nothing_half_built(session_path, tui_env):
    """No slowed step here: a real import of many characters, stopped wherever it is after a
    moment; the next import then works (a Session whose caches were stopped halfway through
    being filled failed its next estimate on arrays of different sizes, before the runner
    opened the session afresh after a cancel)."""
    await _session_with(session_path, tui_env, f"{LORA}:A")
    before = _state(session_path, tui_env)
    app = open_app(session_path, tui_env)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        app.main._imported([f"{ROBOTO}:BCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"])
        await _until_running(pilot)
        await pilot.pause(1.0)
        cancelled = app.runner.cancel() is not None
        await settle(pilot)
        if cancelled:
            # stopped before its revision was saved, nothing is left of it; stopped after (the
            # job was writing its snapshot), the revision stays in the append-only history and
            # the previous one is current again: either way the session is as it was
            cur, revs, keys = _state(session_path, tui_env)
            assert (cur, keys) == (before[0], before[2])
            assert revs[: len(before[1])] == before[1] and len(revs) - len(before[1]) <= 1
        app.main._imported([f"{ROBOTO}:R"])
        await settle(pilot)
        assert "R" in {k.char for k in app.main.view.key_chars}, [n.message for n in app._notifications][-1]
