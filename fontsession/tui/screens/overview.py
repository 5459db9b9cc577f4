"""The glyph overview (``g``): every glyph of the current revision at a glance, and one of them large.

:class:`GlyphGrid` draws every glyph in braille dots, one tile each, all on
one scale (the em's height fills a tile; a glyph too wide for its tile is
shrunk to fit), coloured and marked by how it was made
(:mod:`fontsession.session.origins`): an example (green, ``●``), blended
(plain), composite (blue, ``+``) or borrowed from a template (orange,
``↓``); a blended glyph that turns more than its templates (the blob
measure, :attr:`~fontsession.session.origins.GlyphOrigin.blob`) has a red
``!``.  The tiles grow with the room there is; where even the smallest do
not fit, the grid scrolls.  A line under the grid names the highlighted
glyph, how it was made and its heaviest templates.

Enter (or a click) opens :class:`GlyphScreen`: the glyph large, what it is
made of and the templates that weigh most in it, with bars (their names
whole), and its turning; ``←``/``→`` step
through the glyphs and ``a`` opens the import dialog for that character,
to give it as a key character.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from rich.segment import Segment
from rich.style import Style
from rich.text import Text
from textual import events
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.geometry import Size
from textual.message import Message
from textual.screen import Screen
from textual.strip import Strip
from textual.widget import Widget
from textual.widgets import Footer, Header, Static

from fontsession.tui.panels import bar, short_template
from fontsession.tui.preview import GlyphLines
from fontsession.tui.raster import Dots, HiResMode, fill_nonzero

#: kind → (ink, mark in the tile's corner, legend word)
KIND_STYLE = {
    "example": ("rgb(110,220,120)", "●", "example"),
    "blended": ("rgb(235,235,225)", "", "blended"),
    "composite": ("rgb(110,180,255)", "+", "composite"),
    "borrowed": ("rgb(255,170,70)", "↓", "borrowed"),
}
HIGHLIGHT = "rgb(70,70,110)"
#: a blended glyph that turns more than its templates (a blob): its mark and colour
BLOB_MARK, BLOB_INK = "!", "rgb(255,90,90)"
#: tile heights in cells (the width follows: 1.4 × as many cells, and a gap)
MIN_TILE, MAX_TILE = 4, 8
#: the shortest weight bar beside a template's name in the large view (cells)
MIN_BAR = 4
SUPERSAMPLE = 2


@dataclass(frozen=True)
class OverviewData:
    """What the overview shows, read by the session worker in one go."""

    revision: int
    glyphs: dict  # char -> polygons (font units)
    metrics: dict
    origins: dict  # char -> GlyphOrigin
    chars: tuple[str, ...]  # in the font's order


def label(ch: str) -> str:
    """A character as the status line names it (spaces by name)."""
    return {" ": "space", "\u00a0": "no-break space", "\u00ad": "soft hyphen"}.get(ch, ch) + f"  U+{ord(ch):04X}"


def describe(origin, top: int = 3) -> str:
    """One line: how the glyph was made and its heaviest templates."""
    if origin is None:
        return ""
    parts = [origin.kind]
    if origin.detail:
        parts.append(origin.detail)
    line = ": ".join(parts)
    if origin.templates and origin.kind != "borrowed":
        line += " · " + ", ".join(f"{short_template(t)} {w:.2f}" for t, w in origin.templates[:top])
    if origin.turning is not None:
        line += f" · turning {origin.turning:.2f}×" + (" (a blob?)" if origin.blob else "")  # × its templates'
    return line


def tile_masks(glyphs: dict, metrics: dict, chars, cols: int, tw: int, th: int) -> np.ndarray:
    """Every glyph of ``chars`` in its tile, as one boolean picture in braille dots.

    Tiles are ``tw`` × ``th`` cells (the last column of each is the gap), ``cols``
    a row; one fill of every glyph's edges at once (:func:`raster.fill_nonzero`),
    ``SUPERSAMPLE``² samples per dot, lit from a third of them on.  Every point of
    every glyph is placed in one go (a font's 200-odd glyphs are some 75,000 points:
    one numpy step each, not one per polygon).
    """
    k = SUPERSAMPLE
    rows = max((len(chars) + cols - 1) // cols, 1)
    width, height = cols * tw * 2, rows * th * 4
    dw, dh = (tw - 1) * 2, th * 4  # a glyph's dots (the gap column left empty)
    upm = float(metrics.get("units_per_em") or 1000.0)
    asc = float(metrics.get("ascender") or 0.8 * upm)
    desc = float(metrics.get("descender") or -0.2 * upm)
    em = max(asc - desc, 1e-9)
    s0 = dh * 0.92 / em
    polys, tile = [], []  # the drawable polygons, and the tile of each
    for i, ch in enumerate(chars):
        for p in glyphs.get(ch, ()):
            p = np.asarray(p, dtype=np.float64)
            if p.ndim == 2 and p.shape[1] == 2 and len(p) >= 3 and np.isfinite(p).all():
                polys.append(p)
                tile.append(i)
    if not polys:
        return np.zeros((height, width), dtype=bool)
    sizes = np.array([len(p) for p in polys])
    pts = np.concatenate(polys)
    starts = np.cumsum(sizes) - sizes
    # each tile's glyph: its horizontal extent, its scale (shrunk where it is too wide), its place
    tile = np.array(tile)
    first = np.r_[0, np.flatnonzero(np.diff(tile)) + 1]  # the first polygon of each drawn glyph
    at = starts[first]
    x0 = np.minimum.reduceat(pts[:, 0], at)
    x1 = np.maximum.reduceat(pts[:, 0], at)
    scale = np.minimum(s0, dw * 0.96 / np.maximum(x1 - x0, 1e-9))
    r, c = np.divmod(tile[first], cols)
    ox = c * tw * 2 + dw / 2 - (x0 + x1) / 2 * scale
    top = r * dh + (dh - em * scale) / 2  # the em box centred in the tile
    glyph = np.repeat(np.arange(len(first)), np.diff(np.r_[at, len(pts)]))  # each point's glyph
    s = scale[glyph]
    q = np.stack([ox[glyph] + pts[:, 0] * s, top[glyph] + (asc - pts[:, 1]) * s], axis=1) * k
    nxt = np.arange(1, len(pts) + 1)
    nxt[starts + sizes - 1] = starts  # each polygon closes on its first point
    fine = fill_nonzero(np.hstack([q, q[nxt]]), width * k, height * k)
    return fine.reshape(height, k, width, k).sum(axis=(1, 3)) * 3 >= k * k


class GlyphGrid(Widget, can_focus=True):
    """Every glyph in a tile; arrows move the highlight, Enter (or a click) opens it."""

    BINDINGS = [
        Binding("left", "move(-1, 0)", "", show=False),
        Binding("right", "move(1, 0)", "", show=False),
        Binding("up", "move(0, -1)", "", show=False),
        Binding("down", "move(0, 1)", "", show=False),
        Binding("pageup", "page(-1)", "", show=False),
        Binding("pagedown", "page(1)", "", show=False),
        Binding("home", "jump(0)", "", show=False),
        Binding("end", "jump(-1)", "", show=False),
        Binding("enter", "open", "Open", show=True),
        Binding("plus,equals_sign", "zoom(1)", "Larger", show=False),
        Binding("minus", "zoom(-1)", "Smaller", show=False),
    ]

    @dataclass
    class Highlighted(Message):
        char: str

    @dataclass
    class Opened(Message):
        char: str

    def __init__(self, data: OverviewData, *, id: str | None = None):
        super().__init__(id=id)
        self.data = data
        self.index = 0
        self.top = 0  # the first tile row shown
        self.tw, self.th, self.cols = 5, 3, 1
        self.zoom = 0  # a tile height chosen with + and - (0: the largest that fits)
        self._chars: list[list[str]] = []
        self._styles: list[list[str]] = []
        self._style_cache: dict[tuple, Style] = {}
        self.drawn_at = 0.0  # when the tiles were last laid out and drawn (the benchmark reads it)

    # -- the layout ----------------------------------------------------------------------

    @property
    def rows(self) -> int:
        return max((len(self.data.chars) + self.cols - 1) // self.cols, 1)

    @property
    def visible_rows(self) -> int:
        return max(self.size.height // self.th, 1)

    def _layout(self) -> None:
        """The largest tiles with which every glyph fits, at least :data:`MIN_TILE` rows tall
        (smaller ones are not legible: the grid scrolls instead); ``+``/``-`` change it."""
        w, h, n = max(self.size.width, 1), max(self.size.height, 1), max(len(self.data.chars), 1)
        choice = None
        sizes = [self.zoom] if self.zoom else range(MAX_TILE, MIN_TILE - 1, -1)
        for th in sizes:
            tw = max(round(th * 1.4), 4) + 1
            cols = max(w // tw, 1)
            if self.zoom or ((n + cols - 1) // cols) * th <= h:
                choice = (tw, th, cols)
                break
        if choice is None:
            tw = max(round(MIN_TILE * 1.4), 4) + 1
            choice = (tw, MIN_TILE, max(w // tw, 1))
        self.tw, self.th, self.cols = choice
        mask = tile_masks(self.data.glyphs, self.data.metrics, self.data.chars, self.cols, self.tw, self.th)
        dots = Dots(self.cols * self.tw, self.rows * self.th, HiResMode.BRAILLE)
        kinds = [self._kind(ch) for ch in self.data.chars]
        for kind, (ink, _mark, _word) in KIND_STYLE.items():
            sel = np.zeros_like(mask)
            for i, k in enumerate(kinds):
                if k == kind:
                    r, c = divmod(i, self.cols)
                    y0, x0 = r * self.th * 4, c * self.tw * 2
                    sel[y0 : y0 + self.th * 4, x0 : x0 + self.tw * 2] = True
            dots.fill(mask & sel, ink)
        for i, (ch, k) in enumerate(zip(self.data.chars, kinds)):
            ink, mark, _ = KIND_STYLE.get(k, KIND_STYLE["blended"])
            o = self.data.origins.get(ch)
            if o is not None and o.blob:
                ink, mark = BLOB_INK, BLOB_MARK
            if mark:
                r, c = divmod(i, self.cols)
                dots.write(c * self.tw + self.tw - 1, r * self.th, mark, ink)
        self._chars, self._styles = dots.cells()
        self.top = 0  # from the top, as far down as the highlight needs
        self._scroll_to()
        self.drawn_at = time.perf_counter()

    def _kind(self, ch: str) -> str:
        o = self.data.origins.get(ch)
        return o.kind if o is not None else "blended"

    def on_resize(self, event) -> None:
        self._layout()
        self.refresh()

    def get_content_height(self, container: Size, viewport: Size, width: int) -> int:
        return container.height

    # -- drawing -------------------------------------------------------------------------

    def _style(self, base: Style, spec: str, highlighted: bool) -> Style:
        """A cell's style on the widget's own (its background: a cell without one would show
        the terminal's, white in a light terminal)."""
        key = (base, spec, highlighted)
        st = self._style_cache.get(key)
        if st is None:
            st = base + (Style.parse(spec) if spec else Style())
            if highlighted:
                st = st + Style(bgcolor=HIGHLIGHT)
            self._style_cache[key] = st
        return st

    def render_line(self, y: int) -> Strip:
        row = self.top * self.th + y
        width = self.size.width
        base = self.rich_style
        if not self._chars or row >= len(self._chars):
            return Strip.blank(width, base)
        r, c_sel = divmod(self.index, self.cols)
        in_sel_row = r * self.th <= row < (r + 1) * self.th
        chars, styles = self._chars[row], self._styles[row]
        segs, run, run_style = [], "", None
        for x, ch in enumerate(chars):
            hl = in_sel_row and c_sel * self.tw <= x < (c_sel + 1) * self.tw - 1
            st = self._style(base, styles[x], hl)
            if st is run_style:
                run += ch
            else:
                if run:
                    segs.append(Segment(run, run_style))
                run, run_style = ch, st
        if run:
            segs.append(Segment(run, run_style))
        return Strip(segs).adjust_cell_length(width, base)

    # -- moving --------------------------------------------------------------------------

    @property
    def char(self) -> str | None:
        chars = self.data.chars
        return chars[self.index] if chars else None

    def select(self, index: int) -> None:
        n = len(self.data.chars)
        if not n:
            return
        self.index = max(0, min(index, n - 1))
        self._scroll_to()
        self.refresh()
        self.post_message(self.Highlighted(self.char))

    def select_char(self, ch: str) -> None:
        if ch in self.data.chars:
            self.select(self.data.chars.index(ch))

    def _scroll_to(self) -> None:
        r = self.index // self.cols
        if r < self.top:
            self.top = r
        elif r >= self.top + self.visible_rows:
            self.top = r - self.visible_rows + 1
        self.top = max(0, min(self.top, max(self.rows - self.visible_rows, 0)))

    def action_move(self, dx: int, dy: int) -> None:
        self.select(self.index + dx + dy * self.cols)

    def action_page(self, step: int) -> None:
        self.select(self.index + step * self.visible_rows * self.cols)

    def action_jump(self, where: int) -> None:
        self.select(where if where >= 0 else len(self.data.chars) - 1)

    def action_zoom(self, step: int) -> None:
        self.zoom = max(3, min((self.zoom or self.th) + step, 16))
        self._layout()
        self.refresh()

    def action_open(self) -> None:
        if self.char is not None:
            self.post_message(self.Opened(self.char))

    def tile_at(self, x: int, y: int) -> int | None:
        c, r = x // self.tw, self.top + y // self.th
        i = r * self.cols + c
        return i if 0 <= c < self.cols and 0 <= i < len(self.data.chars) else None

    def on_click(self, event: events.Click) -> None:
        at = event.get_content_offset(self)  # inside the padding
        i = None if at is None else self.tile_at(at.x, at.y)
        if i is not None:
            self.select(i)
            self.action_open()

    def on_mouse_scroll_down(self, event) -> None:
        self.top = min(self.top + 1, max(self.rows - self.visible_rows, 0))
        self.refresh()

    def on_mouse_scroll_up(self, event) -> None:
        self.top = max(self.top - 1, 0)
        self.refresh()


def legend(origins: dict) -> Text:
    counts = {k: 0 for k in KIND_STYLE}
    for o in origins.values():
        counts[o.kind] = counts.get(o.kind, 0) + 1
    t = Text()
    for kind, (ink, mark, word) in KIND_STYLE.items():
        if t:
            t.append("   ")
        t.append(f"{mark or '■'} ", style=ink)
        t.append(f"{counts.get(kind, 0)} {word}", style=ink)
    blobs = sum(1 for o in origins.values() if o.blob)
    if blobs:
        t.append("   ")
        t.append(f"{BLOB_MARK} {blobs} turning more than their templates", style=BLOB_INK)
    return t


class OverviewScreen(Screen):
    """ "N glyphs": the grid, a legend and the highlighted glyph's line."""

    BINDINGS = [
        Binding("escape,g", "app.pop_screen", "Back", id="overview.back"),
        Binding("a", "import", "Import it", id="overview.import"),
        Binding("question_mark", "app.help", "Help", show=False),
        Binding("q", "app.quit", "Quit", show=False),
    ]

    def __init__(self, data: OverviewData, char: str | None = None):
        super().__init__()
        self.data = data
        self.start_char = char

    def compose(self) -> ComposeResult:
        yield Header()
        yield Static(legend(self.data.origins), id="overview-legend")
        yield GlyphGrid(self.data, id="grid")
        yield Static("", id="overview-line")
        yield Footer()

    def on_mount(self) -> None:
        self.title = f"{len(self.data.chars)} glyphs"
        self.sub_title = f"revision {self.data.revision} · enter: large · a: import"
        grid = self.query_one(GlyphGrid)
        grid.focus()
        if self.start_char:
            grid.select_char(self.start_char)
        self._line(grid.char)

    def _line(self, ch: str | None) -> None:
        if ch is None:
            return
        o = self.data.origins.get(ch)
        t = Text()
        t.append(f" {label(ch)}  ", style="bold")
        t.append(describe(o), style=KIND_STYLE.get(o.kind if o else "blended", KIND_STYLE["blended"])[0])
        self.query_one("#overview-line", Static).update(t)

    def on_glyph_grid_highlighted(self, message: GlyphGrid.Highlighted) -> None:
        self._line(message.char)

    def on_glyph_grid_opened(self, message: GlyphGrid.Opened) -> None:
        self.app.push_screen(GlyphScreen(self.data, message.char))

    def action_import(self) -> None:
        ch = self.query_one(GlyphGrid).char
        if ch is not None:
            import_char(self.app, ch)


def import_char(app, ch: str) -> None:
    """The import dialog for ``ch``; what it imports goes to the main screen, shown there."""
    from fontsession.tui.dialogs.import_dialog import ImportDialog

    main = app.main
    start = main.import_folder() if main is not None else None

    def done(specs):
        if not specs or main is None:
            return
        while app.screen is not main and len(app.screen_stack) > 1:
            app.pop_screen()
        main._imported(specs)

    app.push_screen(ImportDialog(start or ".", char=ch), done)


class GlyphScreen(Screen):
    """One glyph large: how it was made and the templates that weigh most in it."""

    BINDINGS = [
        Binding("escape", "app.pop_screen", "Back", id="glyph.back"),
        Binding("a", "import", "Import it", id="glyph.import"),
        Binding("left", "step(-1)", "Previous", id="glyph.prev"),
        Binding("right", "step(1)", "Next", id="glyph.next"),
        Binding("question_mark", "app.help", "Help", show=False),
        Binding("q", "app.quit", "Quit", show=False),
    ]

    def __init__(self, data: OverviewData, char: str):
        super().__init__()
        self.data = data
        self.char = char

    def compose(self) -> ComposeResult:
        yield Header()
        with Horizontal(id="glyph-body"):
            yield GlyphLines(id="glyph-large")
            with Vertical(id="glyph-info"):
                yield Static("", id="glyph-about")
        yield Footer()

    def on_mount(self) -> None:
        self._show()

    def _show(self) -> None:
        ch = self.char
        o = self.data.origins.get(ch)
        self.title = f"{label(ch)} · {o.kind if o else 'blended'}"
        self.sub_title = f"revision {self.data.revision} · a: import {ch} · ←→ the others"
        self.query_one(GlyphLines).show(self.data.glyphs, self.data.metrics, ((ch,),))
        self.query_one("#glyph-about", Static).update(self.about())

    def about(self) -> Text:
        ch, o = self.char, self.data.origins.get(self.char)
        ink = KIND_STYLE.get(o.kind if o else "blended", KIND_STYLE["blended"])[0]
        t = Text()
        t.append(f"{label(ch)}\n", style="bold")
        t.append(f"{o.kind if o else 'blended'}", style=f"bold {ink}")
        if o is not None and o.detail:
            t.append(f": {o.detail}")
        t.append("\n\n")
        templates = o.templates if o is not None else ()
        if templates:
            t.append("templates weighing most in it\n", style="bold")
            width = max((self.query_one("#glyph-info").size.width or 36) - 2, 20)
            names = [short_template(tid) for tid, _w in templates]
            # the names whole where a bar of at least MIN_BAR cells is left beside them
            name_w = max(min(max(len(n) for n in names), width - 7 - MIN_BAR), 8)
            bar_w = max(width - name_w - 7, 3)
            for name, (_tid, w) in zip(names, templates):
                name = name if len(name) <= name_w else name[: name_w - 1] + "…"
                t.append(f"{name:<{name_w}} ")
                t.append(bar(w, bar_w), style="rgb(120,160,255)")
                t.append(f" {w:.2f}\n")
            if o.turning is not None:  # the blob measure, as the overview's line gives it
                t.append(f"\nturning {o.turning:.2f}× its templates'", style=BLOB_INK if o.blob else "dim")
                t.append(" (a blob?)\n" if o.blob else "\n", style=BLOB_INK)
        elif o is not None and o.kind == "example":
            t.append("a key character: in the font as given\n", style="dim")
        t.append("\na: import it as a key character", style="dim")
        return t

    def on_resize(self, event) -> None:
        self.query_one("#glyph-about", Static).update(self.about())

    def action_step(self, step: int) -> None:
        chars = self.data.chars
        i = (chars.index(self.char) + step) % len(chars)
        self.char = chars[i]
        self._show()
        # the overview below follows, so that Escape comes back to this glyph
        for screen in self.app.screen_stack:
            if isinstance(screen, OverviewScreen):
                screen.query_one(GlyphGrid).select_char(self.char)

    def action_import(self) -> None:
        import_char(self.app, self.char)
