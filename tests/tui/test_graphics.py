"""The preview as a real picture (issue 21): Sixel and Kitty's graphics protocol, forced, in Pilot.

Every frame the app would write to the terminal is recorded (what
``App._display`` writes, rendered from the same update) and played on the
small terminal of :mod:`vt`, which decodes the Sixel strings and the Kitty
images independently of the app.  Then, on that screen:

* the picture decoded is the raster it was made from (the preview's own
  coverage: same size, grey levels within one step) and it sits exactly on
  the preview's cells, with no pixel of it anywhere else;
* nothing scrolled, and every line of text outside the picture is what
  Textual composed for it (the title bar on the first line, the footer once,
  on the last line, the panel headings where they belong);
* a toast over the picture, a dialog over the screen and a resize leave it
  whole once they are gone.
"""

from __future__ import annotations

import numpy as np
import pytest
from rich.control import Control
from textual._compositor import CompositorUpdate
from textual.app import App
from textual.geometry import Region
from textual.widgets._toast import Toast
from tui_fixtures import LORA, ROBOTO, open_app, settle
from vt import PLACEHOLDER, Terminal

from fontsession.session import Session
from fontsession.tui import preview as preview_module
from fontsession.tui.panels import HistoryList
from fontsession.tui.preview import PRINT_INK, PRINT_PAPER, FontPreview, GlyphLines, Picture
from fontsession.tui.raster import COVERAGE, text_mask
from fontsession.tui.screens.compare import CompareScreen

CELL = (7, 15)  # not a multiple of a sixel band (6 rows): the last band of a line is cut short
SIZE = (80, 24)


@pytest.fixture
def graphics(monkeypatch, session_path, tui_env):
    """``graphics("sixel" | "kitty")``: the app on a one-revision session, its preview forced to
    that protocol, and a list that receives every frame it writes."""
    with Session.create(session_path, templates=tui_env["templates"], cache=tui_env["cache"]) as s:
        s.add([f"{LORA}:A"], message="add A")
    monkeypatch.setattr(preview_module, "cell_size", lambda: CELL)

    def make(protocol: str):
        monkeypatch.setenv("FONTSESSION_PREVIEW", protocol)
        app = open_app(session_path, tui_env)
        frames: list[str] = []
        display = app._display

        def record(screen, renderable):  # what App._display writes to a terminal (not headless)
            if isinstance(renderable, CompositorUpdate):
                cursor = screen.outer_size.clamp_offset(app.cursor_position)
                frames.append(renderable.render_segments(app.console) + Control.move_to(*cursor).segment.text)
            display(screen, renderable)

        app._display = record
        return app, frames

    return make


def _play(frames: list[str], term: Terminal | None = None) -> Terminal:
    term = term or Terminal(*SIZE, cell=CELL)
    for frame in frames:
        term.feed(frame)
    frames.clear()
    return term


def _composed_lines(app) -> list[str]:
    """The text Textual composed for every line (graphics strings left out)."""
    strips = app.screen._compositor.render_strips()
    return ["".join(seg.text for seg in strip if not seg.control) for strip in strips]


def _decoded(term: Terminal, picture: Picture) -> tuple[np.ndarray, np.ndarray]:
    """The pixels on the preview's cells as coverage (0 paper … 1 ink), and which of them were painted."""
    r = picture.region
    cw, ch = CELL
    ys, xs = slice(r.y * ch, r.bottom * ch), slice(r.x * cw, r.right * cw)
    rgb = term.picture()[ys, xs].astype(float)
    painted = term.painted[ys, xs].copy()
    if term.kitty_images:  # Kitty's pictures are shown through their cells, not painted
        painted = rgb.sum(axis=2) > 0
    cov = (PRINT_PAPER[0] - rgb[..., 0]) / (PRINT_PAPER[0] - PRINT_INK[0])
    return cov, painted


def _assert_picture_is_the_raster(term: Terminal, app) -> None:
    picture = app.main.query_one(Picture)
    r = picture.region
    cw, ch = CELL
    assert picture.coverage is not None and picture.coverage.shape == (r.height * ch, r.width * cw)
    cov, painted = _decoded(term, picture)
    assert painted.all(), f"{(~painted).sum()} pixels of the preview were not drawn"
    diff = np.abs(cov - picture.coverage)
    assert diff.max() <= 1 / 15 + 0.01  # 16 grey levels: at most one step off
    assert diff.mean() < 0.02
    # and that raster is the glyphs: the braille path's own fill of the same lines at the same
    # size (a scanline fill, not FreeType) lights the pixels a third covered
    mask = text_mask(picture.glyphs, picture.metrics, r.width * cw, r.height * ch, picture.choices, picture.flow)
    ink = cov >= COVERAGE
    assert mask.sum() > 2000 and ink.sum() > 2000

    assert (ink & mask).sum() / (ink | mask).sum() > 0.9
    # and nowhere much apart (a filled counter is a third of a cell or more)
    apart = (ink != mask)[: r.height * ch, : r.width * cw].reshape(r.height, ch, r.width, cw).mean(axis=(1, 3))
    assert apart.max() < 0.3, f"cell {np.unravel_index(apart.argmax(), apart.shape)} {apart.max():.2f} apart"
    # no pixel of any picture outside the preview's cells
    outside = term.painted.copy()
    outside[r.y * ch : r.bottom * ch, r.x * cw : r.right * cw] = False
    assert not outside.any()


def _assert_lines(term: Terminal, app, pictures: list[Picture]) -> None:
    """No scroll; every line outside the pictures as Textual composed it, the footer's only once."""
    assert term.scrolled == 0
    expected = _composed_lines(app)
    shown = term.lines()
    for y in range(SIZE[1]):
        over = [p.region for p in pictures if p.region.y <= y < p.region.bottom]
        if over:
            row = shown[y][over[0].x : over[0].right]
            assert row.strip() == "", f"text over the picture on line {y}: {row!r}"
        else:
            assert shown[y] == expected[y], f"line {y}:\n{shown[y]!r}\n{expected[y]!r}"
    assert all(line != shown[-1] for line in shown[:-1])


def _assert_layout(term: Terminal, app) -> None:
    """The main screen: its lines, the title bar first, the panel headings below it, the footer last."""
    _assert_lines(term, app, [app.main.query_one(Picture)])
    shown = term.lines()
    assert "fontsession" in shown[0]
    assert "key chars" in shown[1] and "weights" in shown[1]
    assert [y for y, line in enumerate(shown) if "Import" in line and "Export" in line] == [SIZE[1] - 1]


async def _open(pilot) -> None:
    await settle(pilot)
    app = pilot.app
    for _ in range(100):
        if app.main.query_one(Picture).coverage is not None:
            break
        await pilot.pause(0.05)
    await pilot.pause()


@pytest.mark.parametrize("protocol", ["sixel", "kitty"])
async def test_the_picture_sent_is_the_raster_and_the_layout_holds(graphics, protocol):
    app, frames = graphics(protocol)
    async with app.run_test(size=SIZE) as pilot:
        await _open(pilot)
        preview = app.main.query_one(FontPreview)
        assert preview.mode == protocol and preview.has_class("graphics")
        assert not app.main.query_one(GlyphLines).display  # the braille dots are not shown
        term = _play(frames)
        if protocol == "sixel":
            assert term.sixels >= app.main.query_one(Picture).region.height  # a picture a line
            assert not term.kitty_images
        else:
            assert term.sixels == 0 and len(term.kitty_images) == app.main.query_one(Picture).region.height
            cells = [c for row in term.text for c in row if c.startswith(PLACEHOLDER)]
            assert len(cells) == app.main.query_one(Picture).region.area
        _assert_picture_is_the_raster(term, app)
        _assert_layout(term, app)


def _assert_toast_over_picture(term: Terminal, app) -> None:
    """The toast's text exactly where Textual composed it, no picture under it, the picture around it."""
    toast = app.screen.query_one(Toast)
    t, picture = toast.region, app.main.query_one(Picture)
    p = picture.region
    assert p.y <= t.y < p.bottom and t.bottom <= p.bottom and p.x < t.x < t.right < p.right  # inside the picture
    lines = term.lines()
    for k, strip in enumerate(toast.render_lines(Region(0, 0, t.width, t.height))):
        composed = "".join(seg.text for seg in strip if not seg.control)
        assert lines[t.y + k][t.x : t.right] == composed
    cov, painted = _decoded(term, picture)
    cw, ch = CELL
    under = np.zeros_like(painted)
    under[(t.y - p.y) * ch : (t.bottom - p.y) * ch, (t.x - p.x) * cw : (t.right - p.x) * cw] = True
    assert not painted[under].any() and painted[~under].all()
    assert np.abs(cov - picture.coverage)[~under].max() <= 1 / 15 + 0.01


@pytest.mark.parametrize("protocol", ["sixel", "kitty"])
async def test_a_toast_over_the_picture_and_gone_again(graphics, protocol):
    """The toast's region is redrawn alone (a partial update cuts the picture's lines where the toast
    starts and ends), then the whole screen with it (its cells between two pieces of each line)."""
    app, frames = graphics(protocol)
    async with app.run_test(size=SIZE, notifications=True) as pilot:
        await _open(pilot)
        term = _play(frames)
        app.notify("a toast over the preview", timeout=30)
        await pilot.pause(0.3)
        term = _play(frames, term)
        _assert_toast_over_picture(term, app)
        app.screen.refresh()  # the whole screen at once
        await pilot.pause(0.3)
        assert frames and frames[-1].startswith("\x1b[1;1H")  # a full update: from the first cell
        term = _play(frames, term)
        _assert_toast_over_picture(term, app)
        app.clear_notifications()
        await pilot.pause(0.3)
        term = _play(frames, term)
        assert not any("a toast" in line for line in term.lines())
        _assert_picture_is_the_raster(term, app)
        _assert_layout(term, app)


async def test_a_dialog_hides_the_picture_and_closing_it_brings_it_back(graphics):
    app, frames = graphics("sixel")
    async with app.run_test(size=SIZE) as pilot:
        await _open(pilot)
        term = _play(frames)
        await pilot.press("a")
        await settle(pilot)
        term = _play(frames, term)
        assert any("Import key characters" in line for line in term.lines())
        assert not term.painted.any()  # the dialog's screen is text: no pixel of the picture through it
        await pilot.press("escape")
        await settle(pilot)
        term = _play(frames, term)
        _assert_picture_is_the_raster(term, app)
        _assert_layout(term, app)


async def test_the_preview_full_screen_and_back(graphics):
    """``z`` gives the preview the whole screen: a new picture at the new size, nothing scrolled."""
    app, frames = graphics("sixel")
    async with app.run_test(size=SIZE) as pilot:
        await _open(pilot)
        term = _play(frames)
        small = app.main.query_one(Picture).region
        await pilot.press("z")
        await settle(pilot)
        await pilot.pause(0.2)
        term = _play(frames, term)
        big = app.main.query_one(Picture).region
        assert big.height > small.height * 2
        _assert_picture_is_the_raster(term, app)
        assert term.scrolled == 0 and not any("key chars" in line for line in term.lines())
        await pilot.press("z")
        await settle(pilot)
        await pilot.pause(0.2)
        term = _play(frames, term)
        _assert_picture_is_the_raster(term, app)
        _assert_layout(term, app)


def test_the_preview_mode_comes_from_the_variable_or_the_terminal(monkeypatch):
    for asked, mode in [("sixel", "sixel"), (" Kitty ", "kitty"), ("blocks", "blocks"), ("braille", "braille")]:
        monkeypatch.setenv("FONTSESSION_PREVIEW", asked)
        assert preview_module.preview_mode() == mode
    monkeypatch.setattr(preview_module, "graphics_protocol", lambda: None)
    for junk in ("", "auto", "png", "\x1b[31m"):  # anything else: as detected (here: no pictures)
        monkeypatch.setenv("FONTSESSION_PREVIEW", junk)
        assert preview_module.preview_mode() == preview_module.TEXT_MODE == "braille"
    monkeypatch.setattr(preview_module, "graphics_protocol", lambda: "sixel")
    monkeypatch.delenv("FONTSESSION_PREVIEW")
    assert preview_module.preview_mode() == "sixel"


class PictureAlone(App):
    """A picture over the whole screen, down to its last line (the app's screens keep a footer there)."""

    def compose(self):
        yield Picture(id="alone", protocol="sixel")


async def test_the_screens_last_line_is_drawn_in_text(monkeypatch):
    """xterm scrolls the screen when a Sixel picture reaches its last line: that line is half blocks."""
    monkeypatch.setattr(preview_module, "cell_size", lambda: CELL)
    square = [np.array([[100, 0], [600, 0], [600, 700], [100, 700]], float)]
    metrics = {"units_per_em": 1000, "ascender": 800, "descender": -200, "advances": {"I": 700}}
    app = PictureAlone()
    frames: list[str] = []
    display = app._display

    def record(screen, renderable):
        if isinstance(renderable, CompositorUpdate):
            frames.append(renderable.render_segments(app.console))
        display(screen, renderable)

    app._display = record
    async with app.run_test(size=(20, 6)) as pilot:
        picture = app.query_one(Picture)
        picture.styles.height = "1fr"
        picture.show({"I": square}, metrics, choices=(("I",),))
        await pilot.pause(0.2)
        term = _play(frames, Terminal(20, 6, cell=CELL))
        cw, ch = CELL
        assert term.scrolled == 0
        assert term.painted[: 5 * ch].all() and not term.painted[5 * ch :].any()
        assert "▀" in term.lines()[5] or term.lines()[5].strip() == ""
        cov = (PRINT_PAPER[0] - term.picture()[: 5 * ch, :, 0].astype(float)) / (PRINT_PAPER[0] - PRINT_INK[0])
        assert np.abs(cov - picture.coverage[: 5 * ch]).max() <= 1 / 15 + 0.01


async def test_a_screenshot_of_the_app_holds_no_graphics_string(graphics):
    """Textual's own screenshot (SVG, the command palette's) while the preview is a Sixel picture:
    the picture's cells are empty there, and none of its data turns into text."""
    app, frames = graphics("sixel")
    async with app.run_test(size=SIZE) as pilot:
        await _open(pilot)
        assert any("\x1bP0;1;0q" in frame for frame in frames)  # the terminal got the pictures
        svg = app.export_screenshot()
        assert "revision" in svg and "Import" in svg
        assert "\x1b" not in svg and "0;1;0q" not in svg and "&quot;1;1;" not in svg


async def test_compare_shows_two_pictures_each_its_own(graphics, session_path, tui_env):
    """The compare view: two previews one above the other, two pictures, each its revision's raster."""
    with Session.open(session_path, cache=tui_env["cache"]) as s:
        s.add([f"{ROBOTO}:R"], message="add R")
    app, frames = graphics("sixel")
    async with app.run_test(size=SIZE) as pilot:
        await _open(pilot)
        hist = app.main.query_one(HistoryList)
        hist.highlighted = [o.id for o in hist.options].index("rev-1")
        await settle(pilot)
        await pilot.press("c")
        await settle(pilot)
        await pilot.pause(0.3)
        term = _play(frames)
        assert isinstance(app.screen, CompareScreen) and term.scrolled == 0
        pictures = list(app.screen.query(Picture))
        assert len(pictures) == 2 and pictures[0].region.bottom <= pictures[1].region.y
        for picture in pictures:
            cov, painted = _decoded(term, picture)
            assert painted.all()
            assert np.abs(cov - picture.coverage).max() <= 1 / 15 + 0.01
        assert np.abs(pictures[0].coverage - pictures[1].coverage).sum() > 100  # two revisions, two pictures
        _assert_lines(term, app, pictures)
