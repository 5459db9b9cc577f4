"""The live preview: the sample text (by default the alphabet, the digits and a pangram) set in the generated glyphs.

Always drawn at sub-cell resolution (braille dots, FreeType's nonzero fill
of the generated polygons: :func:`raster.text_mask`); where the terminal
speaks a graphics protocol (Kitty's or Sixel, as ``textual-image`` detects
it before the app starts) the same lines are also shown as a real,
anti-aliased picture (:func:`raster.text_image`).

The sample text is edited in place (``p`` or the palette's "Sample text"):
an input replaces the title line, the preview follows every key, ``↑``/``↓``
step through the presets (:mod:`.sample`), Enter keeps the text (a setting
of the session) and Escape goes back to the one before.  Where the text
leaves room below it, it is set again in one line at smaller and smaller
sizes (a waterfall, :func:`raster.waterfall`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.message import Message
from textual.widgets import Input, Static
from textual_hires_canvas import Canvas, HiResMode

from fontsession.tui.raster import PREVIEW_LINES, Dots, text_image, text_mask
from fontsession.tui.sample import PRESETS, describe, line_choices, preset_index

try:  # the import asks the terminal what it can show: it must happen before the app starts
    from textual_image._terminal import get_cell_size as _cell_size
    from textual_image.renderable import Image as _AutoRenderable
    from textual_image.renderable.sixel import Image as _Sixel
    from textual_image.renderable.tgp import Image as _TGP
    from textual_image.widget import Image as _ImageWidget

    GRAPHICS = _AutoRenderable in (_Sixel, _TGP)
except Exception:  # no terminal at all (a closed stdout): dots only
    GRAPHICS = False
    _ImageWidget = None

INK = "rgb(235,235,225)"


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

    def __init__(self, *, id: str | None = None, label: str = "preview"):
        super().__init__(id=id)
        self.label = label  # the title's first word ("current", "chosen" in the compare view)
        self.revision: int | None = None
        self.glyphs: dict = {}
        self.metrics: dict = {}
        self.note = ""
        #: the words set (None: the default lines); while editing, what is typed
        self.sample_text: str | None = None
        self._before_edit: str | None = None
        self.shown_at = 0.0

    def on_mount(self) -> None:
        self.set_class(GRAPHICS and _ImageWidget is not None, "graphics")

    def compose(self) -> ComposeResult:
        yield Static("", id="preview-title")
        with Horizontal(id="sample-row"):
            yield SampleInput(
                placeholder="type the words to set (empty: the alphabet)", id="sample-input", compact=True
            )
            yield Static("↑↓ presets · enter keep · esc back", id="sample-hint")
        if GRAPHICS and _ImageWidget is not None:
            yield _ImageWidget(id="preview-image")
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
        self._picture()
        self.shown_at = time.perf_counter()  # when these glyphs were drawn (the benchmark reads it)

    @property
    def choices(self) -> tuple:
        return line_choices(self.sample_text)

    @property
    def flow(self) -> bool:
        """Your own words (not the default lines) fall in a waterfall of sizes where there is room."""
        return bool(self.sample_text)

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

    def _picture(self) -> None:
        if not (GRAPHICS and _ImageWidget is not None):
            return
        img = self.query_one("#preview-image")
        w, h = self.size.width, max(self.size.height - 1, 1)
        cell = _cell_size()
        if self.glyphs:
            img.image = text_image(
                self.glyphs, self.metrics, w * cell.width, h * cell.height, choices=self.choices, flow=self.flow
            )
        else:
            img.image = None

    def on_resize(self, event) -> None:
        self._picture()
