"""Regenerate the README's screenshots of the terminal app, as the app itself saves them (SVG).

    .venv/bin/python tools/screenshots.py [--out docs/images] [--size 120x40] [--xterm]

A small session is made in a temporary folder exactly as the README's
session walkthrough makes it — ``fontsession new``, two ``fontsession add``
(PT Serif's ``R``, Bitter's ``g``, copied from ``templates/fonts``), ``edit R
transform --slant 8`` and ``undo`` — so it has three revisions and revision 2
is the current one.  Then the app opens it headless (``App.run_test``), each
picture from a fresh start: it waits until the session worker is idle and the
preview shows the current revision, presses the keys a person would, waits
until what they open is drawn, and saves the screen with
``App.save_screenshot``:

* ``tui.svg``: the main screen;
* ``tui-overview.svg``: ``g``, the "207 glyphs" overview, with ``Q`` highlighted
  (the line below the grid names its heaviest templates);
* ``tui-glyph.svg``: Enter there, the ``Q`` large beside the templates that
  weigh most in its own blend;
* ``tui-compare.svg``: ``p`` and ``Hamburgefonstiv`` typed as the preview's
  words, then ``c``: revision 2 above, revision 1 (before the ``g``) below,
  neither checked out.

Those at ``--size`` (120×40 by default).  Then the main screen at 80×24
twice, the preview drawn as text the two ways a terminal without pictures can
show it (``FONTSESSION_PREVIEW``): grey half blocks
(``preview-blocks-80x24.svg``) and braille dots (``preview-braille-80x24.svg``).
With ``--xterm``, also the same session in a real Sixel terminal: ``xterm -ti
vt340`` at 80×24 on a virtual display (Xvfb), its window as ``xwd -root |
xwdtopnm`` shows it, saved as ``preview-sixel-xterm-80x24.png`` (needs
``xterm``, ``Xvfb``, ``xwd`` and ``xwdtopnm``: Debian's xterm, xvfb, x11-apps,
netpbm).  The template cache is the usual one (``$FONTSESSION_CACHE``); a cold
cache is built first, which takes a minute or two.  To look at an SVG as a
picture: ``rsvg-convert -o /tmp/tui.png docs/images/tui.svg``.
"""

from __future__ import annotations

import argparse
import asyncio
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FONTS = ROOT / "templates" / "fonts"
#: the walkthrough's key characters: (font file, character), one ``fontsession add`` each
KEYS = (("pt-serif-latin-400-normal.woff2", "R"), ("bitter-latin-400-normal.woff2", "g"))
#: then an edit that makes revision 3, undone: the session is at revision 2, a newer one beside it
EDIT = ("edit", "R", "transform", "--slant", "8")
#: the glyph the overview highlights and opens large
GLYPH = "Q"
#: the words the compare view sets ("": the default lines)
SAMPLE = "Hamburgefonstiv"


def fontsession(*args: str, cwd: Path) -> None:
    """Run ``fontsession ARGS`` as a user would, from the same interpreter's environment."""
    cmd = [sys.executable, "-m", "fontsession.cli", *args]
    subprocess.run(cmd, cwd=cwd, check=True, stdout=subprocess.DEVNULL)


def make_session(folder: Path) -> Path:
    path = folder / "my.fontsession"
    fontsession("new", path.name, cwd=folder)
    for font, char in KEYS:
        shutil.copy(FONTS / font, folder / font)
        fontsession("add", path.name, f"{font}:{char}", cwd=folder)
    fontsession(EDIT[0], path.name, *EDIT[1:], cwd=folder)
    fontsession("undo", path.name, cwd=folder)
    return path


async def until(pilot, ready, what: str, seconds: float = 30.0) -> None:
    """Pause until ``ready()`` is true (the app keeps running meanwhile), or give up saying ``what``."""
    for _ in range(int(seconds / 0.05)):
        if ready():
            return
        await pilot.pause(0.05)
    raise SystemExit(f"screenshots: {what} never showed")


async def settle(pilot) -> None:
    """Until every queued Session call has run and the screen has shown its result."""
    app = pilot.app
    await app.runner.wait_idle()
    others = [w for w in app.workers if w.group != "session"]
    if others:
        await app.workers.wait_for_complete(others)
    await pilot.pause()


async def main_screen(pilot) -> None:
    """Nothing to press: the main screen as it opens."""


async def overview(pilot, large: bool = False) -> None:
    """``g``, then :data:`GLYPH` highlighted (and with ``large``, Enter: the glyph screen)."""
    from fontsession.tui.screens.overview import GlyphGrid, GlyphScreen, OverviewScreen

    app = pilot.app
    await pilot.press("g")
    await until(pilot, lambda: isinstance(app.screen, OverviewScreen), "the glyph overview")
    await settle(pilot)
    app.screen.query_one(GlyphGrid).select_char(GLYPH)
    await pilot.pause()
    if large:
        await pilot.press("enter")
        await until(pilot, lambda: isinstance(app.screen, GlyphScreen), f"{GLYPH} large")
        await settle(pilot)


async def glyph(pilot) -> None:
    await overview(pilot, large=True)


async def compare(pilot) -> None:
    """:data:`SAMPLE` as the preview's words, then ``c``: the current revision above, its parent
    (the one before the Bitter ``g``) below, neither checked out."""
    from fontsession.tui.preview import FontPreview
    from fontsession.tui.screens.compare import CompareScreen

    app = pilot.app
    if SAMPLE:  # the words set large, where two blends differ visibly (p, typed, Enter: kept)
        await pilot.press("p", *SAMPLE, "enter")
        await settle(pilot)
    await pilot.press("c")
    await until(pilot, lambda: isinstance(app.screen, CompareScreen), "the compare view")
    chosen = app.screen.chosen
    below = app.screen.query_one("#compare-chosen", FontPreview)
    await until(pilot, lambda: below.revision == chosen and bool(below.glyphs), f"revision {chosen} below")
    await settle(pilot)


async def shoot(path: Path, out: Path, size: tuple[int, int], preview: str = "", steps=main_screen) -> None:
    from fontsession.tui.app import FontsessionApp
    from fontsession.tui.preview import FontPreview

    os.environ["FONTSESSION_PREVIEW"] = preview  # read when the preview is mounted ("": as detected)
    app = FontsessionApp(path)
    async with app.run_test(size=size) as pilot:
        await settle(pilot)
        shown = app.main.query_one(FontPreview)
        # the preview is drawn after the session's state arrives
        await until(pilot, lambda: shown.revision is not None and bool(shown.glyphs), "the preview")
        await pilot.pause()
        await steps(pilot)
        await pilot.pause()
        app.save_screenshot(filename=out.name, path=str(out.parent))
        await pilot.press("q")


def xterm_shot(path: Path, out: Path, deadline: float = 60.0) -> None:
    """The session in ``xterm -ti vt340`` (80×24) on Xvfb, once its preview shows a picture."""
    import io
    import time

    import numpy as np
    from PIL import Image

    from fontsession.tui.preview import PRINT_PAPER

    paper = np.array([round(round(v * 100 / 255) * 255 / 100) for v in PRINT_PAPER])
    read, write = os.pipe()
    server = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write), "-screen", "0", "800x500x24", "-nolisten", "tcp", "-wr"],
        pass_fds=(write,),
        stderr=subprocess.DEVNULL,
    )
    os.close(write)
    with os.fdopen(read) as pipe:
        display = ":" + pipe.readline().strip()
    env = dict(os.environ, DISPLAY=display, FONTSESSION_PREVIEW="")
    app = f"{shlex.quote(sys.executable)} -m fontsession.cli tui {shlex.quote(str(path))}; sleep 60"
    argv = ["xterm", "-ti", "vt340", "-geometry", "80x24+0+0", "-bw", "0", "-b", "0", "+sb", "-e", "sh", "-c", app]
    term = subprocess.Popen(argv, env=env, stderr=subprocess.DEVNULL)
    try:
        end, before = time.monotonic() + deadline, None
        while time.monotonic() < end:
            xwd = subprocess.run(["xwd", "-root", "-silent", "-display", display], capture_output=True, check=True)
            pnm = subprocess.run(["xwdtopnm"], input=xwd.stdout, capture_output=True, check=True).stdout
            shot = np.asarray(Image.open(io.BytesIO(pnm)).convert("RGB"))
            ys, xs = np.nonzero((shot != 255).any(axis=2))
            window = shot[: ys.max() + 1, : xs.max() + 1] if len(ys) else shot[:0]
            ready = window.size and (np.abs(window.astype(int) - paper).max(axis=2) <= 1).mean() > 0.1
            if ready and before is not None and np.array_equal(window, before):
                Image.fromarray(window).save(out, optimize=True)
                return
            before = window if ready else None
            time.sleep(0.5)
        raise SystemExit("xterm never showed the preview's picture")
    finally:
        term.terminate()
        server.terminate()
        term.wait()
        server.wait()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "images", help="folder of the pictures")
    ap.add_argument("--size", default="120x40", help="terminal size, COLUMNSxROWS (default 120x40)")
    ap.add_argument("--xterm", action="store_true", help="also the preview in xterm -ti vt340 on Xvfb (Sixel)")
    args = ap.parse_args(argv)
    cols, rows = (int(n) for n in args.size.lower().split("x"))
    out = args.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="fontsession-screenshots-") as tmp:
        folder = Path(tmp)
        path = make_session(folder)
        here = os.getcwd()
        os.chdir(folder)  # the app shows the session's name, not the temporary folder
        shots = [
            ("tui.svg", (cols, rows), "", main_screen),
            ("tui-overview.svg", (cols, rows), "", overview),
            ("tui-glyph.svg", (cols, rows), "", glyph),
        ]
        shots += [(f"preview-{mode}-80x24.svg", (80, 24), mode, main_screen) for mode in ("blocks", "braille")]
        try:
            for name, size, preview, steps in shots:
                asyncio.run(shoot(Path(path.name), out / name, size, preview, steps))
                print(out / name)
            if args.xterm:
                xterm_shot(Path(path.name), out / "preview-sixel-xterm-80x24.png")
                print(out / "preview-sixel-xterm-80x24.png")
            # last: it keeps its words as the session's sample text, and the others show the default lines
            asyncio.run(shoot(Path(path.name), out / "tui-compare.svg", (cols, rows), "", compare))
            print(out / "tui-compare.svg")
        finally:
            os.chdir(here)
    return 0


if __name__ == "__main__":
    sys.exit(main())
