"""The live preview: the alphabet, the digits and a sample line set in the generated glyphs.

Always drawn at sub-cell resolution (braille dots, FreeType's nonzero fill
of the generated polygons: :func:`raster.text_mask`); where the terminal
speaks a graphics protocol (Kitty's or Sixel, as ``textual-image`` detects
it before the app starts) the same lines are also shown as a real,
anti-aliased picture (:func:`raster.text_image`).
"""

from __future__ import annotations

import time

from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import Static
from textual_hires_canvas import Canvas, HiResMode

from fontsession.tui.raster import Dots, text_image, text_mask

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
        self.lit = 0  # dots set by the last redraw (tests and the benchmark read it)

    def show(self, glyphs: dict, metrics: dict) -> None:
        self.glyphs, self.metrics = glyphs or {}, metrics or {}
        self.redraw()

    def redraw(self) -> None:
        w, h = self.size.width, self.size.height
        if w <= 0 or h <= 0:
            return
        dots = Dots(w, h, HiResMode.BRAILLE)
        if self.glyphs:
            mask = text_mask(self.glyphs, self.metrics, w * dots.sx, h * dots.sy)
            dots.fill(mask, INK)
            self.lit = int(mask.sum())
        else:
            self.lit = 0
        chars, _styles = dots.cells()
        with self.batch_refresh():
            self.reset(size=self.size, refresh=False)
            for y, row in enumerate(chars):
                for x, ch in enumerate(row):
                    if ch != " ":
                        self.set_pixel(x, y, ch, INK)

    def on_resize(self, event) -> None:
        self.redraw()


class FontPreview(Vertical):
    """A title line and the generated glyphs; ``show`` redraws after every change."""

    ALLOW_MAXIMIZE = True
    can_focus = True

    def __init__(self, *, id: str | None = None):
        super().__init__(id=id)
        self.revision: int | None = None
        self.glyphs: dict = {}
        self.metrics: dict = {}
        self.shown_at = 0.0

    def on_mount(self) -> None:
        self.set_class(GRAPHICS and _ImageWidget is not None, "graphics")

    def compose(self) -> ComposeResult:
        yield Static("", id="preview-title")
        if GRAPHICS and _ImageWidget is not None:
            yield _ImageWidget(id="preview-image")
        yield GlyphLines(id="preview-dots")

    def show(self, revision: int | None, glyphs: dict, metrics: dict, note: str = "") -> None:
        self.revision, self.glyphs, self.metrics = revision, glyphs or {}, metrics or {}
        title = "preview" if revision is None else f"preview · revision {revision}"
        if note:
            title += f" · {note}"
        if not glyphs:
            title += " · nothing generated yet: import a key character (a)"
        self.query_one("#preview-title", Static).update(title)
        self.query_one(GlyphLines).show(self.glyphs, self.metrics)
        self._picture()
        self.shown_at = time.perf_counter()  # when these glyphs were drawn (the benchmark reads it)

    def _picture(self) -> None:
        if not (GRAPHICS and _ImageWidget is not None):
            return
        img = self.query_one("#preview-image")
        w, h = self.size.width, max(self.size.height - 1, 1)
        cell = _cell_size()
        if self.glyphs:
            img.image = text_image(self.glyphs, self.metrics, w * cell.width, h * cell.height)
        else:
            img.image = None

    def on_resize(self, event) -> None:
        self._picture()
