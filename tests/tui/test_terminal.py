"""Asking the terminal what it draws (fontsession.tui.terminal), over a real pseudo-terminal.

A thread plays the terminal on the pty's other side: it reads what the app
wrote, waits (a terminal just started on a busy machine, or one at the end of
an ssh link, answers late: longer than textual-image's 0.1 s) and answers the
way xterm as a VT340, Kitty, a terminal with no pictures or a silent one
does, in one piece or a byte at a time. The answer is read until the DA1
reply and no further; the terminal's mode is as it was before.
"""

from __future__ import annotations

import os
import termios
import threading
import time

import pytest

from fontsession.tui import terminal
from fontsession.tui.terminal import DA1, KITTY_QUERY, Abilities, ask, parse

XTERM_VT340 = b"\x1b[6;20;10t\x1b[?63;1;2;4;6;9;15;16;22;28c"
KITTY = b"\x1b_Gi=31;OK\x1b\\\x1b[6;36;17t\x1b[?62;52;c"
PLAIN = b"\x1b[?62;22c"  # a VT220 with colour: no Sixel, and the Kitty query ignored


class FakeTerminal(threading.Thread):
    """The far side of a pty: reads the queries, then after ``delay`` s writes ``answer``."""

    def __init__(self, master: int, answer: bytes, delay: float, bytewise: bool = False):
        super().__init__(daemon=True)
        self.master, self.answer, self.delay, self.bytewise = master, answer, delay, bytewise
        self.heard = b""

    def run(self) -> None:
        while not self.heard.endswith(DA1):
            self.heard += os.read(self.master, 1024)
        time.sleep(self.delay)
        for part in [self.answer[i : i + 1] for i in range(len(self.answer))] if self.bytewise else [self.answer]:
            os.write(self.master, part)
            if self.bytewise:
                time.sleep(0.002)


@pytest.fixture
def pty():
    master, slave = os.openpty()
    yield master, slave
    os.close(master)
    os.close(slave)


def _ask(pty, answer: bytes, delay: float = 0.5, bytewise: bool = False, timeout: float = 3.0):
    master, slave = pty
    mode = termios.tcgetattr(slave)
    far = FakeTerminal(master, answer, delay, bytewise)
    far.start()
    start = time.monotonic()
    said = ask(slave, slave, timeout=timeout)
    took = time.monotonic() - start
    far.join(timeout=5)
    assert termios.tcgetattr(slave) == mode  # cbreak only while asking
    assert far.heard.startswith(KITTY_QUERY) and far.heard.endswith(DA1)
    return said, took


@pytest.mark.parametrize("bytewise", [False, True])
def test_xterm_as_a_vt340_answering_late_draws_sixel(pty, bytewise):
    said, took = _ask(pty, XTERM_VT340, delay=0.5, bytewise=bytewise)
    assert said == Abilities(sixel=True, kitty=False, cell=(10, 20), answered=True)
    assert said.protocol == "sixel"
    assert 0.5 <= took < 2.5  # waited for the answer, not for the timeout


def test_kitty_answers_its_query_before_the_fence(pty):
    said, _ = _ask(pty, KITTY, delay=0.3)
    assert (said.protocol, said.kitty, said.sixel, said.cell) == ("kitty", True, False, (17, 36))


def test_a_terminal_with_no_pictures(pty):
    said, took = _ask(pty, PLAIN, delay=0.2)
    assert said.answered and said.protocol is None and said.cell is None
    assert took < 2.0


def test_a_silent_terminal_costs_the_timeout_once_and_no_more(pty):
    said, took = _ask(pty, b"", delay=0.0, timeout=0.4)
    assert said == Abilities() and said.protocol is None
    assert 0.4 <= took < 1.5


def test_replies_mixed_with_noise_and_a_refused_kitty_query():
    said = parse(b"junk\x1b_Gi=31;ENOENT:no such file\x1b\\\x1b[?64;4c")
    assert said.sixel and not said.kitty and said.answered
    assert parse(b"\x1b[?644;1c") == Abilities(answered=True)  # 644 is not 4
    assert parse(b"\x1b[6;0;0t\x1b[?1;2c").cell is None


def test_not_a_terminal_means_no_pictures(monkeypatch):
    """Under pytest stdin is no terminal: nothing is asked, and the preview is text."""
    monkeypatch.setattr(terminal, "_asked", None)
    assert terminal.abilities() == Abilities()
