"""The installed command in a real Sixel terminal: xterm as a VT340, on Xvfb, looked at through screenshots.

Two xterms (``-ti vt340``, 80×24) open the same session side by side on one
virtual display: one as it comes (the app finds Sixel and shows the preview
as a picture), one told to draw the preview in braille
(``FONTSESSION_PREVIEW=braille``), which is the layout with no picture in
it.  On ``xwd -root | xwdtopnm`` screenshots:

* outside the preview the two windows are the same, pixel for pixel: the
  picture moved nothing (no scroll, the title bar on its line above the
  panel headings, the footer once, on the last line — and no other line of
  the screen is the footer again);
* the preview's cells hold a picture, exactly there, and it is the raster of
  the revision's glyphs at the terminal's cell size (grey levels compared);
* a dialog (``a``) hides it, and Escape brings it back, all of it, as before.

The X tools are installed with apt-get where they are missing and the tests
run as root; elsewhere the test is skipped, saying why.  The screenshots are
left in the test's temporary folder (``xterm-*.png``).
"""

from __future__ import annotations

import shlex
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from tui_fixtures import LORA, open_app, settle
from x11 import Display, ensure_tools

from fontsession.session import Session
from fontsession.tui import preview as preview_module
from fontsession.tui.preview import PRINT_INK, PRINT_PAPER, Picture

FONTSESSION = Path(sys.executable).with_name("fontsession")
COLS, ROWS = 80, 24
#: where the two windows go: the plain one below the other
TOP, BELOW = 0, 420


@pytest.fixture(scope="module")
def x_tools():
    if not FONTSESSION.exists():
        pytest.skip("needs the installed fontsession command")
    reason = ensure_tools()
    if reason:
        pytest.skip(reason)


def _sixel_colour(rgb) -> np.ndarray:
    """A colour as a Sixel string gives it (percent of each channel) and xterm shows it."""
    return np.array([round(round(v * 100 / 255) * 255 / 100) for v in rgb], dtype=float)


PAPER, INK = _sixel_colour(PRINT_PAPER), _sixel_colour(PRINT_INK)


def _window(shot: np.ndarray, top: int) -> np.ndarray:
    """The xterm window whose top edge is at ``top``: what is not the white root below it."""
    part = shot[top : top + BELOW - 10]
    inside = (part != 255).any(axis=2)
    ys, xs = np.nonzero(inside)
    if not len(ys):
        return part[:0, :0]
    return part[ys.min() : ys.max() + 1, xs.min() : xs.max() + 1]


def _cells(win: np.ndarray) -> tuple[int, int] | None:
    h, w = win.shape[:2]
    if not h or w % COLS or h % ROWS:
        return None
    return w // COLS, h // ROWS


def _paper(win: np.ndarray) -> np.ndarray:
    return np.abs(win.astype(float) - PAPER).max(axis=2) <= 1


def _wait(display: Display, ready, what: str, deadline: float, why=None) -> np.ndarray:
    """Screenshots until ``ready(shot)`` holds on two alike in a row (the screen has settled);
    else an error that says what the screen showed (``why(shot)``), the last shot saved."""
    before = shot = None
    while time.monotonic() < deadline:
        shot = display.shot()
        if ready(shot) and before is not None and np.array_equal(shot, before):
            return shot
        before = shot if ready(shot) else None
        time.sleep(0.3)
    raise AssertionError(f"the screen never showed {what}: {why(shot) if why and shot is not None else ''}")


def _what_it_shows(shot: np.ndarray, folder: Path, procs) -> str:
    """For a failure: the windows, how much of the top one is the picture's paper, whether it is
    the braille layout (the app found no Sixel), how the programs ended and what they wrote."""
    Image.fromarray(shot).save(folder / "xterm-failed.png")
    sixel, plain = _window(shot, TOP), _window(shot, BELOW)
    said = [f"windows {sixel.shape[:2]} and {plain.shape[:2]}, cells {_cells(sixel)}"]
    if sixel.size:
        said.append(f"paper {_paper(sixel).mean():.3f} of the top one")
        said.append("the same as the braille one" if np.array_equal(sixel, plain) else "unlike the braille one")
    said.append("exit codes " + ", ".join(str(p.poll()) for p in procs))
    for log in sorted(folder.glob("app-*.txt")):
        said.append(f"{log.name}: {log.read_text(errors='replace').strip()[-600:]!r}")
    return "; ".join(said)


async def _layout(session: Path, env: dict, cell: tuple[int, int], monkeypatch):
    """Where the preview's picture is at 80×24 and the raster it is made from at ``cell``: the
    app's own, headless, told to draw Sixel in cells of that size."""
    monkeypatch.setenv("FONTSESSION_PREVIEW", "sixel")
    monkeypatch.setattr(preview_module, "cell_size", lambda: cell)
    app = open_app(session, env)
    async with app.run_test(size=(COLS, ROWS)) as pilot:
        await settle(pilot)
        picture = app.main.query_one(Picture)
        assert picture.coverage is not None
        return picture.region, picture.coverage.copy()


def _check(shot: np.ndarray, region, cov: np.ndarray, cell, name: str, folder: Path) -> None:
    sixel, plain = _window(shot, TOP), _window(shot, BELOW)
    Image.fromarray(shot).save(folder / f"xterm-{name}.png")
    assert sixel.shape == plain.shape == (ROWS * cell[1], COLS * cell[0], 3)
    cw, ch = cell
    y0, y1 = region.y * ch, region.bottom * ch
    x0, x1 = region.x * cw, region.right * cw
    # outside the preview the window is the layout without a picture, pixel for pixel
    outside = np.ones(sixel.shape[:2], dtype=bool)
    outside[y0:y1, x0:x1] = False
    differ = (sixel != plain).any(axis=2) & outside
    rows = sorted({int(y) // ch for y in np.nonzero(differ)[0]})
    assert not differ.any(), f"{name}: the lines {rows} differ from the layout without a picture"
    # the footer once: no line above the last one is the last one again
    lines = [sixel[r * ch : (r + 1) * ch] for r in range(ROWS)]
    assert not any(np.array_equal(lines[r], lines[-1]) for r in range(ROWS - 1))
    assert not np.array_equal(lines[0], lines[1])  # the title bar, then the panel headings
    # the picture: on the preview's cells and nowhere else, and it is the raster
    paper = _paper(sixel)
    ys, xs = np.nonzero(paper)
    assert len(ys), f"{name}: no picture"
    assert (ys.min(), ys.max() + 1, xs.min(), xs.max() + 1) == (y0, y1, x0, x1)
    seen = (PAPER[0] - sixel[y0:y1, x0:x1, 0].astype(float)) / (PAPER[0] - INK[0])
    assert seen.shape == cov.shape
    diff = np.abs(np.clip(seen, 0, 1) - cov)
    assert diff.mean() < 0.03 and np.quantile(diff, 0.99) < 0.1, f"{name}: mean {diff.mean():.3f}"
    assert (seen > 0.5).sum() > 0.05 * seen.size  # ink, not just paper


async def test_the_preview_in_xterm_as_a_vt340(tmp_path, tui_env, x_tools, monkeypatch):
    session = tmp_path / "xterm.fontsession"
    with Session.create(session, templates=tui_env["templates"], cache=tui_env["cache"]) as s:
        s.add([f"{LORA}:A"], message="add A")
    env = dict(XDG_STATE_HOME=str(tmp_path / "state"))
    app = f"{FONTSESSION} tui {session} --templates {tui_env['templates']} --cache {tui_env['cache']}"
    with Display(width=600, height=2 * BELOW) as display:
        procs = []
        for top, preview in ((TOP, ""), (BELOW, "braille")):
            name = preview or "sixel"
            # the app's exit status, where it ends (its output is the terminal's: Textual draws on stderr)
            status = shlex.quote(str(tmp_path / f"app-{name}-exit.txt"))
            cmd = f"FONTSESSION_PREVIEW={preview} {app}; echo $? > {status}; sleep 60"
            argv = ["xterm", "-ti", "vt340", "-geometry", f"{COLS}x{ROWS}+0+{top}", "-bw", "0", "-b", "0", "+sb"]
            xterm_log = tmp_path / f"app-{name}-xterm-stderr.txt"
            procs.append(display.start([*argv, "-e", "sh", "-c", cmd], env=dict(display.env, **env), log=xterm_log))
        deadline = time.monotonic() + 90
        why = lambda shot: _what_it_shows(shot, tmp_path, procs)  # noqa: E731

        def started(shot):
            sixel, plain = _window(shot, TOP), _window(shot, BELOW)
            return _cells(sixel) is not None and sixel.shape == plain.shape and _paper(sixel).mean() > 0.1

        shot = _wait(display, started, "the preview's picture", deadline, why)
        cell = _cells(_window(shot, TOP))
        region, cov = await _layout(session, tui_env, cell, monkeypatch)
        _check(shot, region, cov, cell, "start", tmp_path)

        display.point(COLS * cell[0] // 2, cell[1] // 2)  # the keys go to the window under the pointer
        display.keys("a")
        shot = _wait(display, lambda s: not _paper(_window(s, TOP)).any(), "the import dialog", deadline, why)
        Image.fromarray(shot).save(tmp_path / "xterm-dialog.png")
        display.keys("Escape")
        shot = _wait(display, lambda s: _paper(_window(s, TOP)).mean() > 0.1, "the picture again", deadline, why)
        _check(shot, region, cov, cell, "after-dialog", tmp_path)
    print(f"screenshots: {shlex.quote(str(tmp_path))}/xterm-*.png")
