"""Sub-cell drawing for the terminal: dots on a grid, composed into cells.

A terminal cell holds 2×4 braille dots, 2×2 quadrants or 1×2 half blocks
(the tables of ``textual_hires_canvas.hires``).  :class:`Dots` is a grid of
such sub-cell pixels where every pixel remembers the layer that drew it
last; :meth:`Dots.cells` turns it into one character and one style per cell
(the character from every pixel set in the cell, the style of the topmost
layer in it), so an outline coloured by correspondence, a skeleton on top
and a selection on top of that compose as they would on paper.

:func:`text_layout` sets lines of text in generated glyph polygons (font
units); :func:`text_mask` fills them in dots (:func:`fill_nonzero`, a
vectorised scanline fill, nonzero rule) and :func:`text_coverage` as
FreeType's anti-aliased coverage (the outline handed to it as arrays,
:func:`_ft_fill`), which :func:`text_image` turns into a real image and
:func:`sixel` and :func:`kitty_image` into a terminal's pictures.  Nothing
here imports Textual widgets.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from textual_hires_canvas.hires import HiResMode, hires_sizes, pixels

__all__ = [
    "Dots",
    "View",
    "HiResMode",
    "text_layout",
    "text_mask",
    "text_coverage",
    "text_image",
    "half_blocks",
    "sixel",
    "kitty_image",
    "kitty_cells",
    "PREVIEW_LINES",
]


def _lookup(mode: HiResMode) -> tuple[np.ndarray, int, int]:
    """(chars by bit code, dots across, dots down) for a hires mode."""
    size = hires_sizes[mode]
    table = np.full(1 << (size.width * size.height), " ", dtype=object)
    for key, ch in pixels[mode].items():
        code = sum(int(v) << k for k, v in enumerate(key))
        table[code] = ch or " "
    return table, size.width, size.height


_TABLES = {m: _lookup(m) for m in HiResMode}


@dataclass(frozen=True)
class View:
    """Font units ↔ dots: the box ``(x0, y0, x1, y1)`` fitted into ``width`` × ``height`` cells."""

    x0: float
    y0: float
    x1: float
    y1: float
    width: int
    height: int
    mode: HiResMode = HiResMode.BRAILLE
    margin: float = 0.06

    @property
    def dot_size(self) -> tuple[int, int]:
        _, sx, sy = _TABLES[self.mode]
        return sx, sy

    @property
    def scale(self) -> float:
        """Dots per font unit (the same both ways: braille dots are about square)."""
        sx, sy = self.dot_size
        w = max(self.x1 - self.x0, 1e-9)
        h = max(self.y1 - self.y0, 1e-9)
        avail_w = self.width * sx * (1 - 2 * self.margin)
        avail_h = self.height * sy * (1 - 2 * self.margin)
        return max(min(avail_w / w, avail_h / h), 1e-9)

    def _offset(self) -> tuple[float, float]:
        sx, sy = self.dot_size
        s = self.scale
        ox = (self.width * sx - (self.x1 - self.x0) * s) / 2
        oy = (self.height * sy - (self.y1 - self.y0) * s) / 2
        return ox, oy

    def to_dots(self, pts) -> np.ndarray:
        """Font units (…, 2) → dot coordinates (x right, y down)."""
        p = np.asarray(pts, dtype=np.float64)
        s = self.scale
        ox, oy = self._offset()
        return np.stack([ox + (p[..., 0] - self.x0) * s, oy + (self.y1 - p[..., 1]) * s], axis=-1)

    def from_cell(self, x: float, y: float) -> np.ndarray:
        """The font-unit position under cell coordinates (x, y) (the cell's centre for integers)."""
        sx, sy = self.dot_size
        s = self.scale
        ox, oy = self._offset()
        dx, dy = (x + 0.5) * sx, (y + 0.5) * sy
        return np.array([self.x0 + (dx - ox) / s, self.y1 - (dy - oy) / s])

    def units_per_cell(self) -> float:
        """Font units spanned by one cell across."""
        return self.dot_size[0] / self.scale


class Dots:
    """A grid of sub-cell pixels, each labelled with the layer that drew it last."""

    def __init__(self, width: int, height: int, mode: HiResMode = HiResMode.BRAILLE):
        self.width, self.height, self.mode = max(width, 0), max(height, 0), mode
        _, self.sx, self.sy = _TABLES[mode]
        self.labels = np.full((self.height * self.sy, self.width * self.sx), -1, dtype=np.int32)
        self.styles: list[str] = []
        self.text: list[tuple[int, int, str, str]] = []

    def _layer(self, style: str) -> int:
        self.styles.append(style)
        return len(self.styles) - 1

    def plot(self, pts, style: str) -> None:
        """Set the dots at (…, 2) dot coordinates (x, y)."""
        p = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
        if not len(p):
            return
        ix = np.floor(p[:, 0]).astype(np.int64)
        iy = np.floor(p[:, 1]).astype(np.int64)
        ok = (ix >= 0) & (iy >= 0) & (ix < self.labels.shape[1]) & (iy < self.labels.shape[0])
        self.labels[iy[ok], ix[ok]] = self._layer(style)

    def segments(self, a, b, style: str) -> None:
        """Lines from each point of ``a`` to the matching point of ``b`` (dot coordinates)."""
        a = np.asarray(a, dtype=np.float64).reshape(-1, 2)
        b = np.asarray(b, dtype=np.float64).reshape(-1, 2)
        if not len(a):
            return
        n = np.ceil(np.abs(b - a).max(axis=1) * 1.5).astype(np.int64) + 1
        seg = np.repeat(np.arange(len(a)), n)
        start = np.cumsum(n) - n
        t = (np.arange(int(n.sum())) - start[seg]) / np.maximum(n[seg] - 1, 1)
        self.plot(a[seg] + (b - a)[seg] * t[:, None], style)

    def polyline(self, pts, style: str, closed: bool = False) -> None:
        p = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
        if len(p) < 2:
            self.plot(p, style)
            return
        b = np.roll(p, -1, axis=0) if closed else p[1:]
        self.segments(p if closed else p[:-1], b, style)

    def fill(self, mask: np.ndarray, style: str, at: tuple[int, int] = (0, 0)) -> None:
        """Set every dot where ``mask`` (rows, cols of dots) is true, its top-left at ``at``."""
        ys, xs = np.nonzero(mask)
        self.plot(np.stack([xs + at[0] + 0.5, ys + at[1] + 0.5], axis=1), style)

    def write(self, cx: int, cy: int, text: str, style: str) -> None:
        """Whole-cell text over the dots (labels, markers)."""
        self.text.append((cx, cy, text, style))

    def cells(self) -> tuple[list[list[str]], list[list[str]]]:
        """One character and one style per cell (rows of columns)."""
        H, W, sx, sy = self.height, self.width, self.sx, self.sy
        table = _TABLES[self.mode][0]
        if not H or not W:
            return [], []
        on = self.labels >= 0
        blocks = on.reshape(H, sy, W, sx).transpose(0, 2, 1, 3).reshape(H, W, sy * sx)
        weights = (1 << np.arange(sy * sx)).astype(np.int64)
        codes = (blocks.astype(np.int64) * weights).sum(axis=2)
        top = self.labels.reshape(H, sy, W, sx).max(axis=(1, 3))
        chars = table[codes].tolist()
        palette = np.array(self.styles + [""], dtype=object)
        styles = palette[np.where(top >= 0, top, len(self.styles))].tolist()
        for cx, cy, text, style in self.text:
            if not 0 <= cy < H:
                continue
            for k, ch in enumerate(text):
                x = cx + k
                if 0 <= x < W:
                    chars[cy][x] = ch
                    styles[cy][x] = style
        return chars, styles


# -- text set in generated glyphs --------------------------------------------------------

#: line arrangements the preview tries, fewest lines first; it keeps the one
#: that sets the glyphs largest in the room it has
PREVIEW_LINES = (
    ("ABCDEFGHIJKLMNOPQRSTUVWXYZ", "abcdefghijklmnopqrstuvwxyz", "0123456789  The quick brown fox"),
    ("ABCDEFGHIJKLM", "NOPQRSTUVWXYZ", "abcdefghijklm", "nopqrstuvwxyz", "0123456789"),
    (
        "ABCDEFGHIJKLMNOPQRSTUVWXYZ",
        "abcdefghijklmnopqrstuvwxyz",
        "0123456789",
        "The quick brown fox jumps over the lazy dog",
    ),
)


@dataclass(frozen=True)
class Layout:
    """Glyph placements in font units: (char, x, baseline, size) and the box they need; a glyph
    is drawn at ``size`` times the layout's scale (1 but on a waterfall's smaller lines)."""

    placed: tuple[tuple[str, float, float, float], ...]
    width: float
    height: float  # from the top of the first line to the bottom of the last


def text_layout(lines, metrics: dict, sizes=None) -> Layout:
    """Set ``lines`` with the advances of ``metrics`` (missing chars: half an em), line ``i``
    at ``sizes[i]`` (default: all at 1)."""
    upm = float(metrics.get("units_per_em") or 1000.0)
    asc = float(metrics.get("ascender") or 0.8 * upm)
    desc = float(metrics.get("descender") or -0.2 * upm)
    adv = metrics.get("advances") or {}
    line_h = (asc - desc) * 1.05
    placed, width, top = [], 0.0, 0.0
    for i, line in enumerate(lines):
        k = 1.0 if sizes is None else float(sizes[i])
        x = 0.0
        base = -(top + asc * k)
        for ch in line:
            placed.append((ch, x, base, k))
            x += float(adv.get(ch, upm * (0.3 if ch == " " else 0.5))) * k
        width = max(width, x)
        top += line_h * k
    return Layout(tuple(placed), width, top)


#: A waterfall's steps: each line this much smaller than the one above it
WATERFALL_STEP = 0.7
#: its smallest line's em in pixels (smaller is not read in dots)
WATERFALL_MIN_EM = 14.0


def waterfall(lines, metrics: dict, width_px: float, height_px: float, s: float):
    """``lines`` (set at scale ``s``) and below them the text again in one line at smaller and
    smaller sizes, as many as the room holds: (lines, sizes) or None when there is no room
    for one."""
    upm = float(metrics.get("units_per_em") or 1000.0)
    text = " ".join(lines)
    base = text_layout(lines, metrics)
    one = text_layout([text], metrics)
    out, sizes, used = list(lines), [1.0] * len(lines), base.height * s
    k = 1.0
    while True:
        k *= WATERFALL_STEP
        if k * s * upm < WATERFALL_MIN_EM:
            break
        if one.width * k * s > width_px:
            continue  # too wide yet at this size: a smaller one may fit
        if used + one.height * k * s > height_px:
            break
        out.append(text)
        sizes.append(k)
        used += one.height * k * s
    return (tuple(out), tuple(sizes)) if len(out) > len(lines) else None


SUPERSAMPLE = 3
COVERAGE = 0.3  # the share of a pixel's samples inside the glyph that lights it

#: FreeType keeps an outline's point count in a short: set long lines in several outlines
_MAX_POINTS = 20000


def _ft_fill(points: np.ndarray, ends: np.ndarray, width_px: int, height_px: int) -> np.ndarray:
    """FreeType's anti-aliased coverage (0..1, nonzero rule) of closed polygons: ``points``
    (n, 2) in pixels, y up from the bitmap's bottom edge, contour ``i`` ending at point
    ``ends[i]``.  The outline goes to FreeType as arrays (26.6 fixed point, rounded half up
    as fontTools' FreeTypePen rounds), not point by point through a pen: the same bitmap
    at a small fraction of the time (a pen's Python calls were 0.1–0.3 s a preview)."""
    import ctypes

    import freetype
    from freetype.ft_enums import FT_PIXEL_MODE_GRAY
    from freetype.ft_errors import FT_Exception
    from freetype.ft_structs import FT_Bitmap, FT_Outline, FT_Vector
    from freetype.raw import FT_Outline_Get_Bitmap

    long = np.dtype(f"i{ctypes.sizeof(ctypes.c_long)}")
    xy = np.ascontiguousarray(np.floor(np.asarray(points, dtype=np.float64) * 64.0 + 0.5).astype(long))
    tags = np.ones(len(xy), dtype=np.uint8)  # every point on the curve: straight lines
    ends = np.ascontiguousarray(ends, dtype=np.int16)
    outline = FT_Outline(
        ctypes.c_short(len(ends)),
        ctypes.c_short(len(xy)),
        xy.ctypes.data_as(ctypes.POINTER(FT_Vector)),
        tags.ctypes.data_as(ctypes.POINTER(ctypes.c_ubyte)),
        ends.ctypes.data_as(ctypes.POINTER(ctypes.c_short)),
        ctypes.c_int(0),  # nonzero winding
    )
    out = np.zeros((height_px, width_px), dtype=np.uint8)
    bitmap = FT_Bitmap(
        ctypes.c_int(height_px),
        ctypes.c_int(width_px),
        ctypes.c_int(width_px),
        out.ctypes.data_as(ctypes.POINTER(ctypes.c_ubyte)),
        ctypes.c_short(256),
        ctypes.c_ubyte(FT_PIXEL_MODE_GRAY),
        ctypes.c_char(0),
        ctypes.c_void_p(None),
    )
    err = FT_Outline_Get_Bitmap(freetype.get_handle(), ctypes.byref(outline), ctypes.byref(bitmap))
    if err:
        raise FT_Exception(err)
    return out / 255.0


def _coverage(
    glyphs: dict, layout: Layout, s: float, dx: float, dy_top: float, width_px: int, height_px: int
) -> np.ndarray:
    """FreeType coverage (0..1, nonzero rule) of the laid-out glyphs on a (height_px, width_px) bitmap."""
    cov = np.zeros((height_px, width_px))
    shapes: dict[str, tuple[np.ndarray, np.ndarray] | None] = {}  # char -> its points, its contours' sizes
    batch: list[np.ndarray] = []
    sizes: list[np.ndarray] = []
    points = 0

    def flush():
        nonlocal cov, points
        if batch:
            n = np.concatenate(sizes)
            cov = np.maximum(cov, _ft_fill(np.concatenate(batch), np.cumsum(n) - 1, width_px, height_px))
        batch.clear()
        sizes.clear()
        points = 0

    for ch, x, base, k in layout.placed:
        if ch not in shapes:
            polys = [np.asarray(poly, dtype=np.float64) for poly in glyphs.get(ch, ())]
            polys = [p for p in polys if p.ndim == 2 and len(p) >= 3 and np.isfinite(p).all()]
            shapes[ch] = (np.concatenate(polys), np.array([len(p) for p in polys])) if polys else None
        shape = shapes[ch]
        if shape is None:
            continue
        pts, n = shape
        # a glyph's contours go to FreeType together: a counter drawn alone would be filled
        if points + len(pts) > _MAX_POINTS:
            flush()
        # font units → pixels, y up from the bitmap's bottom edge
        px = (pts[:, 0] * k + x) * s + dx
        py = height_px - (dy_top - (pts[:, 1] * k + base) * s)
        batch.append(np.stack([px, py], axis=1))
        sizes.append(n)
        points += len(pts)
    flush()
    return np.clip(cov, 0.0, 1.0)


def _edges(glyphs: dict, layout: Layout, s: float, dx: float, dy_top: float) -> np.ndarray:
    """Every polygon edge of the laid-out glyphs as (x0, y0, x1, y1) in pixels, y down."""
    parts = []
    for ch, x, base, k in layout.placed:
        for poly in glyphs.get(ch, ()):
            p = np.asarray(poly, dtype=np.float64)
            if len(p) < 3 or not np.isfinite(p).all():
                continue
            px = (p[:, 0] * k + x) * s + dx
            py = dy_top - (p[:, 1] * k + base) * s
            q = np.stack([px, py], axis=1)
            parts.append(np.hstack([q, np.roll(q, -1, axis=0)]))
    return np.vstack(parts) if parts else np.zeros((0, 4))


def fill_nonzero(edges: np.ndarray, width: int, height: int) -> np.ndarray:
    """Scanline fill (nonzero winding, pixel centres) of closed polygons given as edges.

    Vectorised over every (edge, row) crossing at once: a whole preview of
    62 glyphs fills in a few milliseconds, where feeding FreeType point by
    point through a pen costs a hundred times more.
    """
    mask = np.zeros((height, width), dtype=bool)
    if not len(edges) or width <= 0 or height <= 0:
        return mask
    x0, y0, x1, y1 = edges.T
    keep = y0 != y1
    x0, y0, x1, y1 = x0[keep], y0[keep], x1[keep], y1[keep]
    wind = np.where(y1 > y0, 1, -1)
    lo, hi = np.minimum(y0, y1), np.maximum(y0, y1)
    # rows whose centre r + 0.5 lies in [lo, hi)
    r0 = np.clip(np.ceil(lo - 0.5), 0, height).astype(np.int64)
    r1 = np.clip(np.ceil(hi - 0.5), 0, height).astype(np.int64)
    n = r1 - r0
    ok = n > 0
    if not ok.any():
        return mask
    x0, y0, x1, y1, wind, r0, n = x0[ok], y0[ok], x1[ok], y1[ok], wind[ok], r0[ok], n[ok]
    e = np.repeat(np.arange(len(n)), n)
    row = r0[e] + (np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n))
    yc = row + 0.5
    t = (yc - y0[e]) / (y1[e] - y0[e])
    xc = x0[e] + t * (x1[e] - x0[e])
    w = wind[e]
    order = np.lexsort((xc, row))
    row, xc, w = row[order], xc[order], w[order]
    # running winding within each row
    csum = np.cumsum(w)
    starts = np.r_[0, np.flatnonzero(np.diff(row)) + 1]
    base = np.repeat(csum[starts] - w[starts], np.diff(np.r_[starts, len(row)]))
    inside = (csum - base) != 0
    # a filled span from each crossing where the winding turns non-zero to the next crossing
    nxt = np.r_[xc[1:], xc[-1]]
    same_row = np.r_[row[1:] == row[:-1], False]
    span = inside & same_row
    a = np.clip(np.ceil(xc[span] - 0.5), 0, width).astype(np.int64)
    b = np.clip(np.ceil(nxt[span] - 0.5), 0, width).astype(np.int64)
    rr = row[span]
    diff = np.zeros((height, width + 1), dtype=np.int64)
    np.add.at(diff, (rr, a), 1)
    np.add.at(diff, (rr, b), -1)
    return np.cumsum(diff, axis=1)[:, :width] > 0


#: the share of the width left empty on either side of the lines (a line that fills the width
#: would touch the frame)
SIDE_MARGIN = 0.015


def best_lines(glyphs: dict, metrics: dict, width_px: float, height_px: float, choices=PREVIEW_LINES, flow=False):
    """(lines, layout, scale) of the arrangement that sets the glyphs largest within the width
    less its :data:`SIDE_MARGIN` and the height; with ``flow`` the room left below it holds a
    :func:`waterfall` of the same text."""
    room = width_px * (1 - 2 * SIDE_MARGIN)
    best = None
    for lines in choices:
        lay = text_layout(lines, metrics)
        s = min(room / max(lay.width, 1e-9), height_px / max(lay.height, 1e-9))
        if best is None or s > best[2] * 1.001:
            best = (lines, lay, s)
    if flow and best is not None:
        fall = waterfall(best[0], metrics, room, height_px, best[2])
        if fall is not None:
            best = (fall[0], text_layout(fall[0], metrics, fall[1]), best[2])
    return best


def text_mask(
    glyphs: dict, metrics: dict, width_px: int, height_px: int, choices=PREVIEW_LINES, flow=False
) -> np.ndarray:
    """A boolean (height_px, width_px) picture of the preview lines: pixels whose centre is inside (nonzero)."""
    if width_px <= 0 or height_px <= 0:
        return np.zeros((max(height_px, 0), max(width_px, 0)), dtype=bool)
    _, lay, s = best_lines(glyphs, metrics, width_px, height_px, choices, flow)
    dx = (width_px - lay.width * s) / 2
    dy = (height_px - lay.height * s) / 2
    # 3×3 samples per pixel; lit from a third of them on (thin strokes at small sizes survive)
    k = SUPERSAMPLE
    fine = fill_nonzero(_edges(glyphs, lay, s * k, dx * k, dy * k), width_px * k, height_px * k)
    return fine.reshape(height_px, k, width_px, k).sum(axis=(1, 3)) >= COVERAGE * k * k


def text_coverage(
    glyphs: dict, metrics: dict, width_px: int, height_px: int, choices=PREVIEW_LINES, flow=False
) -> np.ndarray:
    """The preview lines as FreeType coverage (0..1, anti-aliased): a (height_px, width_px) float array."""
    width_px, height_px = max(int(width_px), 1), max(int(height_px), 1)
    _, lay, s = best_lines(glyphs, metrics, width_px, height_px, choices, flow)
    dx = (width_px - lay.width * s) / 2
    dy = (height_px - lay.height * s) / 2
    return _coverage(glyphs, lay, s, dx, dy, width_px, height_px)


def text_image(
    glyphs: dict,
    metrics: dict,
    width_px: int,
    height_px: int,
    ink=(20, 20, 20),
    paper=(250, 250, 247),
    choices=PREVIEW_LINES,
    flow=False,
):
    """The preview lines as an anti-aliased Pillow image (for terminals that show pictures)."""
    from PIL import Image

    cov = text_coverage(glyphs, metrics, width_px, height_px, choices, flow)[..., None]
    rgb = np.asarray(paper, float) * (1 - cov) + np.asarray(ink, float) * cov
    return Image.fromarray(rgb.astype(np.uint8), "RGB")


# -- grey pictures for the terminal: levels, half blocks, Sixel, Kitty's graphics protocol --

#: grey levels of a picture sent to the terminal: a VT340 has 16 colour registers
LEVELS = 16


def grey_levels(coverage: np.ndarray, levels: int = LEVELS) -> np.ndarray:
    """Coverage (0..1) → level indices 0 (paper) … ``levels - 1`` (ink), uint8."""
    c = np.nan_to_num(np.asarray(coverage, dtype=np.float64), nan=0.0)
    return np.clip(np.rint(c * (levels - 1)), 0, levels - 1).astype(np.uint8)


def grey_palette(ink, paper, levels: int = LEVELS) -> list[tuple[int, int, int]]:
    """The colour of every level: paper at 0, ink at ``levels - 1``, evenly mixed between."""
    t = np.linspace(0.0, 1.0, levels)[:, None]
    mix = np.asarray(paper, float) * (1 - t) + np.asarray(ink, float) * t
    return [tuple(int(round(v)) for v in row) for row in mix]


def block_mean(coverage: np.ndarray, rows: int, cols: int) -> np.ndarray:
    """``coverage`` averaged over a ``rows`` × ``cols`` grid of (near-)equal blocks."""
    c = np.asarray(coverage, dtype=np.float64)
    h, w = c.shape
    if not (rows and cols and h and w):
        return np.zeros((rows, cols))
    ys = np.minimum((np.arange(rows) * h) // rows, h - 1)
    xs = np.minimum((np.arange(cols) * w) // cols, w - 1)
    sums = np.add.reduceat(np.add.reduceat(c, ys, axis=0), xs, axis=1)
    ny = np.diff(np.r_[ys, h])
    nx = np.diff(np.r_[xs, w])
    return sums / np.maximum(ny[:, None] * nx[None, :], 1)


def half_blocks(coverage: np.ndarray, rows: int, cols: int, levels: int = LEVELS) -> tuple[np.ndarray, np.ndarray]:
    """(top, bottom) grey levels of ``rows`` × ``cols`` cells, each cell split in an upper and
    a lower half (drawn as ``▀`` in the top's colour on the bottom's)."""
    g = grey_levels(block_mean(coverage, rows * 2, cols), levels)
    return g[0::2], g[1::2]


def sixel(levels: np.ndarray, palette) -> str:
    """A Sixel picture (DCS … ST) of a (height, width) array of palette indices.

    Every pixel is painted (each level that occurs is one pass of a band), and
    zero bits leave the screen as it is (P2 = 1), so a band cut short by the
    picture's last row paints nothing below it.  The raster attributes give the
    exact size; no graphics newline follows the last band.  A pass's trailing
    empty sixels are left out and a run of four or more of one is ``!N`` and it.

    Every pass of every band is one row of one array, its runs found in one go
    (a preview's 600-odd passes: a regular expression over each, with a Python
    call a run, took twice as long).
    """
    lv = np.asarray(levels, dtype=np.uint8)
    h, w = lv.shape if lv.ndim == 2 else (0, 0)
    out = [b'\x1bP0;1;0q"1;1;%d;%d' % (w, h)]
    if h and w:
        for c in np.unique(lv):
            r, g, b = (int(round(v * 100 / 255)) for v in palette[int(c)])
            out.append(b"#%d;2;%d;%d;%d" % (int(c), r, g, b))
        weights = 1 << np.arange(6, dtype=np.uint8)
        rows, colour, band_of = [], [], []  # a pass each: its sixels, its level, its band
        for i, top in enumerate(range(0, h, 6)):
            band = lv[top : top + 6]
            used = np.unique(band)
            on = (band[None, :, :] == used[:, None, None]).astype(np.uint8)
            rows.append(np.einsum("cyx,y->cx", on, weights[: len(band)]).astype(np.uint8) + 63)
            colour += used.tolist()
            band_of += [i] * len(used)
        flat = np.concatenate(rows).ravel()
        new = np.ones(len(flat), dtype=bool)
        new[1:] = flat[1:] != flat[:-1]
        new[::w] = True  # every pass starts a run
        starts = np.flatnonzero(new)
        lengths = np.diff(np.r_[starts, len(flat)])
        value = flat[starts]
        row = starts // w
        trailing = np.r_[row[1:] != row[:-1], True] & (value == 63)  # a pass's last run, empty
        runs: list[list[bytes]] = [[] for _ in colour]
        for r, v, n in zip(row[~trailing].tolist(), value[~trailing].tolist(), lengths[~trailing].tolist()):
            runs[r].append(b"!%d%c" % (n, v) if n > 3 else bytes((v,)) * n)
        bands: list[list[bytes]] = [[] for _ in range(band_of[-1] + 1)]
        for r, (c, i) in enumerate(zip(colour, band_of)):
            bands[i].append(b"#%d" % c + b"".join(runs[r]))
        out.append(b"-".join(b"$".join(passes) for passes in bands))
    out.append(b"\x1b\\")
    return b"".join(out).decode("ascii")


_KITTY_CHUNK = 4096


def kitty_image(rgb: np.ndarray, image_id: int, cols: int, rows: int) -> str:
    """Kitty's graphics protocol: replace image ``image_id`` by ``rgb`` (a PNG) and place it
    virtually over ``cols`` × ``rows`` cells (the cells then hold :func:`kitty_cells`).
    Quiet (q=2): the terminal answers nothing that would reach the app as keys."""
    import base64
    import io

    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.asarray(rgb, dtype=np.uint8), "RGB").save(buf, format="png", compress_level=1)
    data = base64.b64encode(buf.getvalue()).decode("ascii")
    parts = [f"\x1b_Ga=d,d=I,i={image_id},q=2\x1b\\"]
    chunks = [data[i : i + _KITTY_CHUNK] for i in range(0, len(data), _KITTY_CHUNK)] or [""]
    for k, chunk in enumerate(chunks):
        more = int(k < len(chunks) - 1)
        keys = f"a=t,f=100,t=d,i={image_id},q=2,m={more}" if k == 0 else f"m={more},q=2"
        parts.append(f"\x1b_G{keys};{chunk}\x1b\\")
    parts.append(f"\x1b_Ga=p,U=1,i={image_id},c={cols},r={rows},q=2\x1b\\")
    return "".join(parts)


def kitty_cells(row: int, col0: int, col1: int, diacritics) -> str:
    """The placeholder cells of row ``row``, columns ``col0`` … ``col1 - 1`` of a virtual
    placement (U+10EEEE, then the row's and the column's diacritic); the image's id is the
    cells' foreground colour."""
    mark = chr(0x10EEEE)
    r = chr(diacritics[row])
    return "".join(mark + r + chr(diacritics[c]) for c in range(col0, col1))
