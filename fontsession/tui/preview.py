"""The live preview: the sample text (by default the alphabet, the digits and a pangram) set in the generated glyphs.

Where the terminal speaks a graphics protocol (Sixel or Kitty's, as
:mod:`.terminal` asks it before the app starts) the lines are a real
grey picture, anti-aliased (FreeType's coverage, :func:`raster.text_coverage`),
drawn by :class:`Picture` inside Textual's own frames.  Elsewhere they are
braille dots (:class:`GlyphLines`, :func:`raster.text_mask`): at 80×24 they
read better than grey half blocks, which have a quarter of the dots
(``docs/images/preview-braille-80x24.svg`` beside ``preview-blocks-80x24.svg``).
``FONTSESSION_PREVIEW=sixel|kitty|blocks|braille`` overrides the choice.

The sample text is edited in place (``p`` or the palette's "Sample text"):
an input replaces the title line, the preview follows every key, ``↑``/``↓``
step through the presets (:mod:`.sample`), Enter keeps the text (a setting
of the session) and Escape goes back to the one before.  Where the text
leaves room below it, it is set again in one line at smaller and smaller
sizes (a waterfall, :func:`raster.waterfall`; not in the compare view,
where two revisions are set alike).
"""

from __future__ import annotations

import os
import random
import time
from dataclasses import dataclass

import numpy as np
from rich.color import Color
from rich.segment import ControlType, Segment
from rich.style import Style
from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.dom import NoScreen
from textual.message import Message
from textual.strip import Strip
from textual.widget import Widget
from textual.widgets import Input, Static
from textual_hires_canvas import Canvas, HiResMode

from fontsession.tui.raster import (
    PREVIEW_LINES,
    Dots,
    grey_levels,
    grey_palette,
    half_blocks,
    kitty_cells,
    kitty_image,
    sixel,
    text_coverage,
    text_mask,
)
from fontsession.tui.sample import PRESETS, describe, line_choices, preset_index
from fontsession.tui.terminal import abilities

_KITTY_MARKS: list[int] | None = None


def kitty_marks() -> list[int]:
    """Kitty's numbering of rows and columns by combining marks (a table of its protocol, as
    textual-image has it); () without textual-image."""
    global _KITTY_MARKS
    if _KITTY_MARKS is None:
        try:  # importing textual_image.renderable asks the terminal again: only before the app runs
            from textual_image.renderable.tgp import _NUMBER_TO_DIACRITIC
        except Exception:
            _NUMBER_TO_DIACRITIC = []
        _KITTY_MARKS = list(_NUMBER_TO_DIACRITIC)
    return _KITTY_MARKS


INK_RGB = (235, 235, 225)
INK = "rgb({},{},{})".format(*INK_RGB)
#: a real picture is printed: dark ink on paper
PRINT_INK, PRINT_PAPER = (20, 20, 20), (250, 250, 247)

#: how the preview is drawn: a terminal's pictures (Sixel, Kitty's graphics protocol) or text
MODES = ("sixel", "kitty", "blocks", "braille")
#: the text drawing where the terminal shows no pictures (chosen by looking at both at 80×24:
#: docs/images/preview-blocks-80x24.svg and preview-braille-80x24.svg)
TEXT_MODE = "braille"


def graphics_protocol() -> str | None:
    """ "sixel" or "kitty" where the terminal said (before the app started) that it draws pictures
    that way (:mod:`.terminal`), else None."""
    return abilities().protocol


def preview_mode() -> str:
    """One of :data:`MODES`: ``$FONTSESSION_PREVIEW`` where it names one, else the terminal's
    graphics protocol, else :data:`TEXT_MODE` (anything else in the variable counts as unset)."""
    asked = os.environ.get("FONTSESSION_PREVIEW", "").strip().lower()
    if asked in MODES:
        return asked
    return graphics_protocol() or TEXT_MODE


def cell_size() -> tuple[int, int]:
    """A terminal cell in pixels (width, height), as the terminal told (or 10 × 20, a VT340's)."""
    return abilities().cell or (10, 20)


if preview_mode() == "kitty":  # the table now: once the app runs, its input thread owns stdin
    kitty_marks()


class GlyphLines(Canvas):
    """The preview lines in braille dots."""

    ALLOW_MAXIMIZE = True

    def __init__(self, *, id: str | None = None):
        super().__init__(width=1, height=1, default_hires_mode=HiResMode.BRAILLE, id=id)
        self.glyphs: dict = {}
        self.metrics: dict = {}
        self.choices: tuple = PREVIEW_LINES  # the arrangements of the text to set (raster.best_lines)
        self.flow = False  # a waterfall of the text below it where there is room (raster.waterfall)
        self.lit = 0  # dots set by the last redraw (tests and the benchmark read it)
        self.mask = None  # the picture of the last redraw, one boolean a dot (tests read it)

    def show(self, glyphs: dict, metrics: dict, choices: tuple = PREVIEW_LINES, flow: bool = False) -> None:
        self.glyphs, self.metrics, self.choices, self.flow = glyphs or {}, metrics or {}, choices, flow
        self.redraw()

    def redraw(self) -> None:
        w, h = self.size.width, self.size.height
        if w <= 0 or h <= 0:
            return
        dots = Dots(w, h, HiResMode.BRAILLE)
        if self.glyphs:
            mask = text_mask(self.glyphs, self.metrics, w * dots.sx, h * dots.sy, self.choices, self.flow)
            dots.fill(mask, INK)
            self.lit, self.mask = int(mask.sum()), mask
        else:
            self.lit, self.mask = 0, None
        chars, _styles = dots.cells()
        with self.batch_refresh():
            self.reset(size=self.size, refresh=False)
            for y, row in enumerate(chars):
                for x, ch in enumerate(row):
                    if ch != " ":
                        self.set_pixel(x, y, ch, INK)

    def on_resize(self, event) -> None:
        self.redraw()


#: the cursor moves of a graphics string, to Rich and Textual: none (it takes no cells)
_NO_CELLS = ((ControlType.CURSOR_FORWARD, 0),)


class PictureLine(Strip):
    """Columns ``a`` … ``a + cell_length - 1`` of line ``y`` of a picture, drawn by ``draw(y, a, b)``
    (segments that take exactly those cells).

    Textual cuts the strips of a line where another widget overlaps it
    (:meth:`divide`) and where a partial update starts or ends (:meth:`crop`),
    counting every character of a segment as a cell, so a graphics string cut
    there would come out truncated: an unterminated DCS or APC that swallows the
    rest of the frame.  Here every piece is drawn anew as the picture of its own
    columns.
    """

    __slots__ = ("_draw", "_y", "_a")

    def __init__(self, draw, y: int, a: int, b: int):
        self._draw, self._y, self._a = draw, y, a
        super().__init__(draw(y, a, b), b - a)

    def crop(self, start: int, end: int | None = None) -> Strip:
        n = self.cell_length
        start, end = max(0, start), n if end is None else min(end, n)
        if start == 0 and end == n:
            return self
        if end <= start:
            return Strip([], 0)
        return PictureLine(self._draw, self._y, self._a + start, self._a + end)

    def divide(self, cuts) -> list[Strip]:
        pieces, pos = [], 0
        for cut in (c for c in cuts if c <= self.cell_length):
            pieces.append(self.crop(pos, cut))
            pos = cut
        return pieces


class Picture(Widget):
    """The preview lines as a grey picture: Sixel, Kitty's graphics protocol, or half blocks.

    Textual composes the screen line by line: it moves the cursor to a line,
    writes each widget's strip of it one after another, then ``\\n``; the
    strip of a widget must leave the cursor where its cells end, on its line.
    So every line of the picture carries its own part of it (a
    :class:`PictureLine`, which stays whole where Textual cuts it):

    * Sixel: the line's band of pixels as a picture of its own, written at the
      cursor between DECSC and DECRC (a terminal may move the cursor after a
      picture as it likes) and followed by a move right over the line's cells.
      Textual redraws any line alone (a toast gone, a partial update): the
      line's picture comes with it, and text written over it (a toast, a
      dialog) wipes it where it is written.  xterm scrolls the screen when a
      picture reaches its last row, so a line there is drawn in half blocks.
    * Kitty: every line is an image of its own (id: the widget's base id plus
      the line), sent with the line and placed virtually; its cells are
      placeholder characters that name the image (their colour) and the column.
    * Text: each cell split in two grey half blocks (``▀``), from the same
      coverage.  Also what a graphics terminal shows where the screen is not
      the active one (under a dialog, which tints what is behind it).

    Everything goes out in Textual's own frames, in order, so nothing is
    written to the terminal beside them.
    """

    ALLOW_MAXIMIZE = True

    def __init__(self, *, id: str | None = None, protocol: str | None = None):
        super().__init__(id=id)
        self.protocol = protocol  # "sixel", "kitty" or None: half blocks
        self.glyphs: dict = {}
        self.metrics: dict = {}
        self.choices: tuple = PREVIEW_LINES
        self.flow = False
        self.coverage = None  # FreeType's coverage of the lines, cell[1] rows and cell[0] columns a cell
        self.cell = (1, 2)
        self.lit = 0  # pixels at least half inked in the last redraw (tests read it)
        self.resolution: str | None = None  # the protocol the coverage was made for (None: half blocks)
        #: Kitty: the id of line 0's image (line y's is this + y), 24 bits (a colour) with room for the lines
        self.image_id = random.randrange(1, (1 << 24) - 4096)
        self.drawn = (0, 0)  # the size (columns, rows) the coverage was made for
        self._levels = None
        self._blocks = None
        self._strips: dict = {}
        self._styles: dict = {}

    def show(self, glyphs: dict, metrics: dict, choices: tuple = PREVIEW_LINES, flow: bool = False) -> None:
        self.glyphs, self.metrics, self.choices, self.flow = glyphs or {}, metrics or {}, choices, flow
        self.redraw()

    def redraw(self) -> None:
        self._rasterise()
        self.refresh()

    def _rasterise(self) -> None:
        """The coverage of the lines at the widget's size (remembered: :attr:`drawn`)."""
        cols, rows = self.size.width, self.size.height
        self.coverage = self._levels = self._blocks = None
        self._strips.clear()
        self.lit = 0
        self.drawn = (cols, rows)
        if cols > 0 and rows > 0 and self.glyphs:
            self.resolution = self.protocol
            if self.protocol == "kitty" and (cols > len(kitty_marks()) or rows > 4096):
                self.resolution = None  # more columns than the placeholders can number
            cw, ch = self.cell = cell_size() if self.resolution else (1, 2)
            cov = text_coverage(self.glyphs, self.metrics, cols * cw, rows * ch, self.choices, self.flow)
            self.coverage = cov
            self.lit = int((cov >= 0.5).sum())

    def on_resize(self, event) -> None:
        self.redraw()

    # -- drawing ---------------------------------------------------------------------

    def _graphics(self) -> str | None:
        """The protocol this redraw speaks (None: half blocks)."""
        if self.resolution is None or self.coverage is None:
            return None
        try:
            return self.protocol if self.screen.is_active else None
        except NoScreen:
            return None

    def _colours(self) -> list[tuple[int, int, int]]:
        if self.resolution:  # the printed picture's colours, even on a line drawn in text
            return grey_palette(PRINT_INK, PRINT_PAPER)
        bg = self.background_colors[1]
        return grey_palette(INK_RGB, (bg.r, bg.g, bg.b))

    def _style(self, top: int, bottom: int, palette) -> Style:
        key = (top, bottom, palette[0], palette[-1])
        style = self._styles.get(key)
        if style is None:
            fg, bg = Color.from_rgb(*palette[top]), Color.from_rgb(*palette[bottom])
            style = self._styles[key] = Style(color=fg, bgcolor=bg)
        return style

    def _text_line(self, y: int, x0: int, x1: int, palette) -> Strip:
        if self._blocks is None:
            cols, rows = self.drawn
            self._blocks = half_blocks(self.coverage, rows, cols)
        top, bottom = self._blocks[0][y, x0:x1], self._blocks[1][y, x0:x1]
        segments = []
        for x in range(len(top)):
            t, b = int(top[x]), int(bottom[x])
            segments.append(Segment("▀" if t != b else " ", self._style(t, b, palette)))
        return Strip(Segment.simplify(segments), x1 - x0)

    def _grey(self) -> np.ndarray:
        if self._levels is None:
            self._levels = grey_levels(self.coverage)
        return self._levels

    def _sixel_cells(self, y: int, a: int, b: int) -> list[Segment]:
        cw, ch = self.cell
        band = self._grey()[y * ch : (y + 1) * ch, a * cw : b * cw]
        # blank the cells first (ECH: no cursor move), so no text stays under the picture
        data = f"\x1b[{b - a}X\x1b7" + sixel(band, self._colours()) + "\x1b8" + f"\x1b[{b - a}C"
        return [Segment(data, None, _NO_CELLS)]

    def _kitty_cells(self, y: int, a: int, b: int) -> list[Segment]:
        cw, ch = self.cell
        i = self.image_id + y
        rgb = np.asarray(self._colours(), dtype=np.uint8)[self._grey()[y * ch : (y + 1) * ch]]
        # the whole line's image with every piece of it (a piece may be all that is drawn), then
        # the cells, their colour the image's id: written as is, for Rich would turn it into the
        # nearest colour of a smaller palette where it does not know the terminal's
        colour = f"\x1b[38;2;{i >> 16 & 255};{i >> 8 & 255};{i & 255}m"
        return [
            Segment(kitty_image(rgb, i, self.drawn[0], 1) + colour, None, _NO_CELLS),
            Segment(kitty_cells(0, a, b, kitty_marks())),
            Segment("\x1b[39m", None, _NO_CELLS),
        ]

    def render_lines(self, crop) -> list[Strip]:
        x0, x1 = crop.x, crop.right
        if self.drawn != (self.size.width, self.size.height):  # resized, and not yet told
            self._rasterise()
        if self.coverage is None:
            blank = Strip.blank(crop.width, self.rich_style)
            return [blank] * crop.height
        graphics = self._graphics()
        palette = self._colours()
        try:
            last_row = self.app.size.height - 1 - self.region.y  # the screen's last row, in the picture
        except Exception:
            last_row = -1
        key = (graphics, x0, x1, last_row)
        lines = []
        for y in range(crop.y, crop.bottom):
            cached = self._strips.get((y, *key))
            if cached is None:
                if graphics == "sixel" and y != last_row:
                    cached = PictureLine(self._sixel_cells, y, x0, x1)
                elif graphics == "kitty":
                    cached = PictureLine(self._kitty_cells, y, x0, x1)
                else:
                    cached = self._text_line(y, x0, x1, palette)
                    for line_filter in self.app.get_line_filters():
                        cached = cached.apply_filter(line_filter, self.background_colors[1])
                self._strips[(y, *key)] = cached
            lines.append(cached)
        return lines


class SampleInput(Input):
    """The sample text being typed: ``↑``/``↓`` step through the presets."""

    BINDINGS = [
        Binding("up", "preset(-1)", "Previous preset", show=False),
        Binding("down", "preset(1)", "Next preset", show=False),
    ]

    def action_preset(self, step: int) -> None:
        i = preset_index(self.value)
        i = (0 if step > 0 else len(PRESETS) - 1) if i is None else (i + step) % len(PRESETS)
        self.value = PRESETS[i][1] or ""
        self.cursor_position = len(self.value)


class FontPreview(Vertical):
    """A title line and the generated glyphs; ``show`` redraws after every change."""

    ALLOW_MAXIMIZE = True
    can_focus = True

    @dataclass
    class SampleChosen(Message):
        """Enter in the sample-text input: keep ``text`` (None: the default lines)."""

        text: str | None

    def __init__(self, *, id: str | None = None, label: str = "preview", waterfall: bool = True):
        super().__init__(id=id)
        self.label = label  # the title's first word ("current", "chosen" in the compare view)
        #: your own words fall in a waterfall of sizes where there is room (not in the compare
        #: view: two revisions' metrics may leave room for it in one preview and not the other)
        self.waterfall = waterfall
        self.revision: int | None = None
        self.glyphs: dict = {}
        self.metrics: dict = {}
        self.note = ""
        #: the words set (None: the default lines); while editing, what is typed
        self.sample_text: str | None = None
        self._before_edit: str | None = None
        self.shown_at = 0.0
        self.mode = TEXT_MODE  # one of MODES, set on mount

    def on_mount(self) -> None:
        self.mode = preview_mode()
        self.query_one(Picture).protocol = self.mode if self.mode in ("sixel", "kitty") else None
        self.set_class(self.mode != "braille", "graphics")  # the Picture shown, not the braille dots

    def compose(self) -> ComposeResult:
        yield Static("", id="preview-title")
        with Horizontal(id="sample-row"):
            yield SampleInput(
                placeholder="type the words to set (empty: the alphabet)", id="sample-input", compact=True
            )
            yield Static("↑↓ presets · enter keep · esc back", id="sample-hint")
        yield Picture(id="preview-image")
        yield GlyphLines(id="preview-dots")

    def show(self, revision: int | None, glyphs: dict, metrics: dict, note: str = "") -> None:
        self.revision, self.glyphs, self.metrics, self.note = revision, glyphs or {}, metrics or {}, note
        self._draw()

    def _draw(self) -> None:
        revision, glyphs = self.revision, self.glyphs
        title = self.label if revision is None else f"{self.label} · revision {revision}"
        if self.sample_text:
            title += f" · {describe(self.sample_text)}"
        if self.note:
            title += f" · {self.note}"
        if not glyphs:
            title += " · nothing generated yet: import a key character (a)"
        else:
            missing = sorted({c for c in self.sample_text or "" if not c.isspace() and c not in glyphs})
            if missing:
                title += " · not in the font: " + "".join(missing[:12]) + ("…" if len(missing) > 12 else "")
        self.query_one("#preview-title", Static).update(title)
        self.query_one(GlyphLines).show(self.glyphs, self.metrics, self.choices, self.flow)
        self.query_one(Picture).show(self.glyphs, self.metrics, self.choices, self.flow)
        self.shown_at = time.perf_counter()  # when these glyphs were drawn (the benchmark reads it)

    @property
    def choices(self) -> tuple:
        return line_choices(self.sample_text)

    @property
    def flow(self) -> bool:
        """Your own words (not the default lines) fall in a waterfall of sizes where there is room."""
        return self.waterfall and bool(self.sample_text)

    def set_sample_text(self, text: str | None) -> None:
        """Set ``text`` (None or "": the default lines) and redraw."""
        self.sample_text = text or None
        self._draw()

    # -- editing the sample text in place ------------------------------------------------

    @property
    def editing(self) -> bool:
        return self.has_class("-editing")

    def edit_text(self) -> None:
        """The input over the title line, holding the text shown; the preview follows every key."""
        self._before_edit = self.sample_text
        box = self.query_one(SampleInput)
        box.value = self.sample_text or ""
        box.cursor_position = len(box.value)
        self.add_class("-editing")
        box.focus()

    def stop_editing(self, keep: bool) -> None:
        """Enter (``keep``: the text typed is posted as :class:`SampleChosen`) or Escape (back)."""
        if not self.editing:
            return
        self.remove_class("-editing")
        if keep:
            self.post_message(self.SampleChosen(self.sample_text))
        else:
            self.set_sample_text(self._before_edit)
        self.focus()

    @on(Input.Changed, "#sample-input")
    def _typed(self, event: Input.Changed) -> None:
        event.stop()
        if self.editing:
            self.set_sample_text(event.value)

    @on(Input.Submitted, "#sample-input")
    def _submitted(self, event: Input.Submitted) -> None:
        event.stop()
        self.stop_editing(keep=True)
