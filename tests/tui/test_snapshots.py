"""Screenshots of the main screen, its dialogs and the other screens at 80×24 and 120×40.

The session is made in a fixed folder (so the paths the dialogs show are
the same on every run) from two key characters of the small template set.
Update with ``pytest tests/tui/test_snapshots.py --snapshot-update`` after
a deliberate change, and look at the new pictures before committing them.
"""

import fcntl
import shutil
import tempfile
from pathlib import Path

import pytest
from tui_fixtures import LORA, ROBOTO, open_app, settle

from fontsession.session import Session

SIZES = [(80, 24), (120, 40)]


# One xdist worker runs them all, one after another (.ci/run: --dist loadgroup): they share
# the fixed folder below.
pytestmark = pytest.mark.xdist_group("tui-snapshots")


@pytest.fixture
def snap_session(tui_env):
    folder = Path(tempfile.gettempdir()) / "fontsession-snapshots"
    # The folder is fixed, so another run of these tests on the machine (another checkout's
    # suite, or a worker not grouped as above) would remove it under this one: a lock beside it
    # holds it for the whole test.
    with open(Path(tempfile.gettempdir()) / "fontsession-snapshots.lock", "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        shutil.rmtree(folder, ignore_errors=True)
        folder.mkdir()
        path = folder / "snap.fontsession"
        with Session.create(path, templates=tui_env["templates"], cache=tui_env["cache"]) as s:
            s.add([f"{LORA}:A"], message="add A")
            s.add([f"{ROBOTO}:R"], message="add R")
        try:
            yield path
        finally:
            shutil.rmtree(folder, ignore_errors=True)


def _shot(snap_compare, path, env, size, keys=()):
    async def before(pilot):
        await settle(pilot)
        for k in keys:
            await pilot.press(k)
            await settle(pilot)

    return snap_compare(open_app(path, env), terminal_size=size, run_before=before)


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_main_screen(snap_compare, snap_session, tui_env, size):
    assert _shot(snap_compare, snap_session, tui_env, size)


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_import_dialog(snap_compare, snap_session, tui_env, size):
    assert _shot(snap_compare, snap_session, tui_env, size, keys=["a"])


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_export_dialog(snap_compare, snap_session, tui_env, size):
    assert _shot(snap_compare, snap_session, tui_env, size, keys=["e"])


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_help_screen(snap_compare, snap_session, tui_env, size):
    assert _shot(snap_compare, snap_session, tui_env, size, keys=["question_mark"])


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_sample_text_being_typed(snap_compare, snap_session, tui_env, size):
    assert _shot(snap_compare, snap_session, tui_env, size, keys=["p", *"Hamburgefonstiv"])


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_glyph_overview(snap_compare, snap_session, tui_env, size):
    assert _shot(snap_compare, snap_session, tui_env, size, keys=["g", "right"])


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_one_glyph_large(snap_compare, snap_session, tui_env, size):
    assert _shot(snap_compare, snap_session, tui_env, size, keys=["g", "right", "enter"])


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_compare_revisions(snap_compare, snap_session, tui_env, size):
    assert _shot(snap_compare, snap_session, tui_env, size, keys=["c"])
