"""The real installed command in a real terminal (tmux): open, import by typing a SPEC, undo, quit.

Then the session is checked with ``fontsession log --json``.  Skipped where
tmux is not installed.  The screen is polled (capture-pane) until it shows
what the step waits for, with a deadline — a terminal has no worker to wait on.
"""

import json
import os
import shutil
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest
from tui_fixtures import LORA

FONTSESSION = Path(sys.executable).with_name("fontsession")
pytestmark = pytest.mark.skipif(
    shutil.which("tmux") is None or not FONTSESSION.exists(), reason="needs tmux and the installed fontsession command"
)


def _screen(name: str) -> str:
    return subprocess.run(["tmux", "capture-pane", "-t", name, "-p"], capture_output=True, text=True).stdout


def _wait_for(name: str, text: str, deadline: float = 60.0) -> str:
    end = time.monotonic() + deadline
    while time.monotonic() < end:
        screen = _screen(name)
        if text in screen:
            return screen
        time.sleep(0.2)
    raise AssertionError(f"the screen never showed {text!r}:\n{_screen(name)}")


def _keys(name: str, *keys: str) -> None:
    subprocess.run(["tmux", "send-keys", "-t", name, *keys], check=True)


def test_the_installed_command_in_tmux(tmp_path, tui_env):
    session = tmp_path / "smoke.fontsession"
    name = f"fontsession-{uuid.uuid4().hex[:8]}"
    env = dict(os.environ, XDG_STATE_HOME=str(tmp_path / "state"), TERM="xterm-256color")
    cmd = (
        f"{FONTSESSION} tui {session} --templates {tui_env['templates']} --cache {tui_env['cache']}; "
        f"echo exited $?; sleep 30"
    )
    subprocess.run(["tmux", "new-session", "-d", "-s", name, "-x", "100", "-y", "30", cmd], check=True, env=env)
    try:
        _wait_for(name, "empty session")
        _keys(name, "a")
        _wait_for(name, "Import key characters")
        _keys(name, f"{LORA}:A", "Enter")
        _wait_for(name, "revision 1")
        _keys(name, "a")
        _wait_for(name, "Import key characters")
        _keys(name, f"{LORA}:g", "Enter")
        screen = _wait_for(name, "revision 2")
        assert "g ✓ used" in screen and "A ✓ used" in screen
        assert "⣿" in screen or any(0x2801 <= ord(c) <= 0x28FF for c in screen)  # braille drawing on screen
        _keys(name, "C-z")
        _wait_for(name, "revision 1")
        _keys(name, "q")
        _wait_for(name, "exited 0")
    finally:
        subprocess.run(["tmux", "kill-session", "-t", name], capture_output=True)
    out = subprocess.run([str(FONTSESSION), "log", str(session), "--json"], capture_output=True, text=True, check=True)
    log = json.loads(out.stdout)
    assert log["current"] == 1
    assert [r["id"] for r in log["revisions"]] == [1, 2]
    assert list(log["revisions"][1]["key_chars"]) == ["A", "g"]
