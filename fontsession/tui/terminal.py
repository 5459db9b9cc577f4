"""What the terminal can draw, asked once before the app starts: Sixel, Kitty's graphics, its cell size.

One round trip: a Kitty graphics query, a cell-size query (``CSI 16 t``) and
the primary device attributes (DA1, ``CSI c``) are written together, and the
replies are read until the DA1 reply comes. Every VT100-like terminal answers
DA1, and answers in order, so its reply is the fence: what was to come before
it has come, and no reply is left over for the app to read as keys. A
terminal that lists ``4`` among its attributes draws Sixel; one that answers
the Kitty query ``OK`` draws Kitty's graphics.

The wait is generous (:data:`TIMEOUT`): a terminal still starting on a busy
machine, or one at the end of a slow ssh link, answers in tens or hundreds of
milliseconds, and a shorter wait took such a terminal for one with no
pictures (textual-image's own query gives up after 0.1 s). Only a terminal
that never answers costs the whole wait, once.

Nothing here may run once the app runs: its input thread owns stdin then.
"""

from __future__ import annotations

import os
import re
import select
import sys
import time
from dataclasses import dataclass

#: how long to wait for the DA1 reply, in seconds
TIMEOUT = 2.0

KITTY_QUERY = b"\x1b_Gi=31,s=1,v=1,a=q,t=d,f=24;AAAA\x1b\\"
CELL_QUERY = b"\x1b[16t"
DA1 = b"\x1b[c"

_DA1_REPLY = re.compile(rb"\x1b\[\?([0-9;]*)c")
_KITTY_REPLY = re.compile(rb"\x1b_Gi=31;([^\x1b]*)\x1b\\")
_CELL_REPLY = re.compile(rb"\x1b\[6;([0-9]+);([0-9]+)t")


@dataclass(frozen=True)
class Abilities:
    """What a terminal said it draws; ``cell`` is (width, height) in pixels, or None where it did not say."""

    sixel: bool = False
    kitty: bool = False
    cell: tuple[int, int] | None = None
    answered: bool = False

    @property
    def protocol(self) -> str | None:
        """ "sixel", "kitty" or None. Sixel first: terminals that answer both (Konsole, WezTerm)
        draw Sixel right and Kitty's Unicode placeholders not."""
        return "sixel" if self.sixel else "kitty" if self.kitty else None


def parse(replies: bytes) -> Abilities:
    """The abilities in what a terminal sent back."""
    da1 = _DA1_REPLY.search(replies)
    kitty = _KITTY_REPLY.search(replies)
    cell = _CELL_REPLY.search(replies)
    size = None
    if cell and int(cell.group(1)) > 0 and int(cell.group(2)) > 0:
        size = (int(cell.group(2)), int(cell.group(1)))
    return Abilities(
        sixel=bool(da1) and b"4" in da1.group(1).split(b";"),
        kitty=bool(kitty) and kitty.group(1) == b"OK",
        cell=size,
        answered=bool(da1),
    )


def ask(fd_in: int, fd_out: int, timeout: float = TIMEOUT) -> Abilities:
    """Write the queries to ``fd_out`` and read ``fd_in`` (a terminal, put in cbreak mode meanwhile)
    until the DA1 reply or ``timeout`` seconds."""
    import termios
    import tty

    before = termios.tcgetattr(fd_in)
    replies = b""
    try:
        tty.setcbreak(fd_in, termios.TCSANOW)
        os.write(fd_out, KITTY_QUERY + CELL_QUERY + DA1)
        deadline = time.monotonic() + timeout
        while not _DA1_REPLY.search(replies):
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([fd_in], [], [], left)[0]:
                break
            chunk = os.read(fd_in, 1024)
            if not chunk:
                break
            replies += chunk
    finally:
        termios.tcsetattr(fd_in, termios.TCSANOW, before)
    return parse(replies)


def _window_cell(fd: int) -> tuple[int, int] | None:
    """The cell size from the window's size in pixels (TIOCGWINSZ), where the terminal fills it in."""
    import fcntl
    import struct
    import termios

    try:
        rows, cols, width, height = struct.unpack("HHHH", fcntl.ioctl(fd, termios.TIOCGWINSZ, b"\0" * 8))
    except OSError:
        return None
    if rows and cols and width and height:
        return width // cols, height // rows
    return None


_asked: Abilities | None = None


def abilities() -> Abilities:
    """This process's terminal (stdin and stdout both one), asked on the first call; nothing
    where they are not a terminal."""
    global _asked
    if _asked is None:
        _asked = Abilities()
        stdin, stdout = sys.__stdin__, sys.__stdout__
        if stdin and stdout and stdin.isatty() and stdout.isatty() and os.name == "posix":
            try:
                stdout.flush()
                said = ask(stdin.fileno(), stdout.fileno())
            except (OSError, ValueError):
                said = Abilities()
            cell = _window_cell(stdout.fileno()) or said.cell
            _asked = Abilities(said.sixel, said.kitty, cell, said.answered)
    return _asked
