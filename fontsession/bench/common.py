"""What every benchmark shares: rasterising and IoU, the template context (:class:`Bench`),
the glyph images of the sheets, and formatting.

How shapes are compared (:func:`raster`, :func:`iou`): contours in cap-height
units (baseline y = 0), each glyph centred on the centre of its own bounding
box, filled with the nonzero rule (FreeType, via fontTools' FreeTypePen) at
64 px per cap height on a fixed 2.2 × 2.0 cap canvas — room for the widest
template glyph (≈ 1.7 cap, Arvo's W) and the deepest (≈ 1.5 cap, Courier
Prime's j).  The score is the IoU of the filled pixels.  Centring removes
placement (side bearings, baseline shifts) from the score; size, proportion,
weight and shape remain.
"""

from __future__ import annotations

import dataclasses
import math
import string
import sys
import time
from contextlib import contextmanager
from pathlib import Path

LETTERS = string.ascii_uppercase + string.ascii_lowercase
PX_PER_CAP = 64
CANVAS = (2.2, 2.0)  # cap units: width, height, around the glyph's bbox centre
EXAMPLE_SETS = ("A", "AKMg")
CONSISTENCY_TEMPLATES = (
    "lora-400-normal",
    "roboto-400-normal",
    "roboto-slab-400-normal",
    "nunito-400-normal",
    "playfair-display-400-normal",
)
CONSISTENCY_CHARS = "AMFK"
SPEED_TEMPLATES = (
    "roboto-400-normal",
    "lora-400-normal",
    "playfair-display-400-normal",
    "roboto-slab-400-normal",
    "nunito-400-normal",
)
SHEET_TEMPLATES = ("roboto-400-normal", "lora-400-normal", "roboto-slab-400-normal", "playfair-display-400-normal")
PAPER_FIGURES = {"skeleton_match": "1-1.4 s", "style_match": "5.6-9.5 s", "whole_font": "63-70 s"}
DEFAULT_PAPER_TIME = 10.0


# -- rasterising and IoU ---------------------------------------------------------------------


def contour_pen(contours, transform=None):
    from fontTools.pens.freetypePen import FreeTypePen
    from fontTools.pens.transformPen import TransformPen

    pen = FreeTypePen(None)
    out = TransformPen(pen, transform) if transform is not None else pen
    for c in contours:
        out.moveTo((float(c[0][0]), float(c[0][1])))
        for p in c[1:]:
            out.lineTo((float(p[0]), float(p[1])))
        out.closePath()
    return pen


def clean_contours(contours):
    import numpy as np

    out = []
    for c in contours:
        a = np.asarray(c, dtype=np.float64).reshape(-1, 2)
        if len(a) >= 3 and np.all(np.isfinite(a)):
            out.append(a)
    return out


def _canvas_px(px: float, canvas: tuple[float, float]) -> tuple[int, int]:
    """Canvas size in pixels, rounded up to even numbers so that its centre is a pixel corner."""
    return 2 * math.ceil(canvas[0] * px / 2), 2 * math.ceil(canvas[1] * px / 2)


def raster(contours, px: float = PX_PER_CAP, canvas: tuple[float, float] = CANVAS):
    """The filled pixels (nonzero rule) of closed polygons, centred on their bounding box.

    ``contours`` are (N, 2) point arrays in cap-height units, y up.  Returns a
    boolean array of shape (canvas[1]·px, canvas[0]·px) (rounded up to even
    sizes: 128 × 142 by default), row 0 at the top; a pixel is filled when
    FreeType covers at least half of it.
    """
    import numpy as np

    w, h = _canvas_px(px, canvas)
    cs = clean_contours(contours)
    if not cs:
        return np.zeros((h, w), dtype=bool)
    pts = np.concatenate(cs)
    cx, cy = (pts.min(axis=0) + pts.max(axis=0)) / 2.0
    pen = contour_pen(cs)
    arr = pen.array(width=w, height=h, transform=(px, 0, 0, px, w / 2.0 - cx * px, h / 2.0 - cy * px), contain=False)
    return np.asarray(arr) >= 0.5


def iou_masks(a, b) -> float:
    """|A∩B| / |A∪B| of two boolean rasters; two empty rasters are identical (1.0)."""
    import numpy as np

    union = int(np.count_nonzero(a | b))
    if union == 0:
        return 1.0
    return int(np.count_nonzero(a & b)) / union


def iou(contours_a, contours_b, px: float = PX_PER_CAP, canvas: tuple[float, float] = CANVAS) -> float:
    """IoU of two glyphs' filled areas, each centred on its own bounding box (DESIGN §6)."""
    return iou_masks(raster(contours_a, px, canvas), raster(contours_b, px, canvas))


# -- the benchmark context ---------------------------------------------------------------------


def log_line(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


class Bench:
    """Templates, the real glyphs of every template as rasters, and held-out generation."""

    def __init__(self, templates_dir: str | None = None, cache_path: str | None = None):
        from .. import pipeline
        from ..store.template_db import stderr_progress

        self.templates_dir = templates_dir
        self.cache_path = cache_path
        cache = None
        if cache_path:
            from ..store.cache import TemplateCache

            cache = TemplateCache(cache_path)
        t0 = time.perf_counter()
        try:
            self.templates = pipeline.load_templates(
                Path(templates_dir) if templates_dir else None, cache, progress=stderr_progress()
            )
        finally:
            if cache is not None:
                cache.close()
        self.load_seconds = time.perf_counter() - t0
        log_line(
            f"templates: {len(self.templates.fonts)} loaded in {self.load_seconds:.1f} s "
            f"({self.templates.computed} conversions computed)"
        )
        self.ids = list(self.templates.set.ids)
        self.fonts = {f.id: f for f in self.templates.fonts}
        self._sources: dict = {}
        self._real: dict[tuple[str, str], object] = {}
        self._real_contours: dict[tuple[str, str], object] = {}
        self._pairs: dict[str, object] = {}

    # real glyphs

    def source(self, tid: str):
        from ..engine.glyphs.outline import open_font

        if tid not in self._sources:
            self._sources[tid] = open_font(self.fonts[tid].path)
        return self._sources[tid]

    def real_contours(self, tid: str, ch: str):
        """The template's own glyph as polygons in cap units, or None if it lacks it."""
        from ..engine.glyphs.outline import polygons
        from ..errors import FontsessionError

        key = (tid, ch)
        if key not in self._real_contours:
            src = self.source(tid)
            got = None
            if src.has(ch):
                try:
                    outline = src.outline(ch)
                    got = (polygons(outline), outline.advance)
                except FontsessionError:
                    got = None
            self._real_contours[key] = got
        return self._real_contours[key]

    def real(self, tid: str, ch: str):
        """The template's glyph as a raster (cached), or None."""
        key = (tid, ch)
        if key not in self._real:
            got = self.real_contours(tid, ch)
            self._real[key] = None if got is None else raster(got[0])
        return self._real[key]

    def pairs(self, ch: str):
        """(n, n) IoU between the real glyphs ``ch`` of every two templates (NaN where one lacks it)."""
        import numpy as np

        if ch not in self._pairs:
            n = len(self.ids)
            masks = [self.real(t, ch) for t in self.ids]
            have = np.array([m is not None for m in masks])
            size = next((m.size for m in masks if m is not None), 0)
            flat = np.zeros((n, size), dtype=np.float32)
            for i, m in enumerate(masks):
                if m is not None:
                    flat[i] = m.ravel()
            inter = flat @ flat.T
            area = flat.sum(axis=1)
            union = area[:, None] + area[None, :] - inter
            with np.errstate(invalid="ignore", divide="ignore"):
                p = np.where(union > 0, inter / np.maximum(union, 1), 1.0)
            p[~have, :] = np.nan
            p[:, ~have] = np.nan
            self._pairs[ch] = p
        return self._pairs[ch]

    # generation

    def left_out(self, tid: str, family: bool = False) -> list[str]:
        """The templates a held-out ``tid`` takes out of the database: itself, or (``family``)
        every template of its family — Roboto Thin and Black blend to Roboto Regular, which
        no font outside the database has to lean on."""
        if not family:
            return [tid]
        fam = self.fonts[tid].family
        return [f.id for f in self.templates.fonts if f.family == fam]

    def held_out(self, tid: str, family: bool = False):
        out = set(self.left_out(tid, family))
        ts = self.templates.set.without(*out)
        return dataclasses.replace(self.templates, fonts=[f for f in self.templates.fonts if f.id not in out], set=ts)

    def examples(self, tid: str, chars: str):
        from .. import pipeline

        return pipeline.parse_spec(f"{self.fonts[tid].path}:{chars}")

    def generate(self, tid: str, chars: str, solver: str, paper_time: float, held=None):
        from .. import pipeline

        held = held if held is not None else self.held_out(tid)
        ex = self.examples(tid, chars)
        with paper_time_kwargs(solver, paper_time) as kw:
            return pipeline.generate(ex, held, solver, **kw)


@contextmanager
def paper_time_kwargs(solver: str, seconds: float | None):
    """Keyword arguments that pass the paper search's time limit to ``generate``."""
    yield {} if solver != "paper" or seconds is None else {"paper_time_limit": seconds}


def solver_list(arg: str | None, default: str) -> list[str]:
    arg = arg or default
    return ["fast", "paper"] if arg == "both" else [arg]


def mean_of(xs):
    xs = [x for x in xs if x is not None and not (isinstance(x, float) and math.isnan(x))]
    return sum(xs) / len(xs) if xs else float("nan")


def rounded(x, nd=4):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return None
    return round(float(x), nd)


def fmt(x, nd=3):
    return "  -  " if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{nd}f}"


def pick(bench: Bench, ids: list[str], limit: int | None, preferred=None) -> list[str]:
    if preferred:
        chosen = [t for t in preferred if t in bench.ids] or list(bench.ids)
    else:
        chosen = list(bench.ids)
    return chosen[:limit] if limit else chosen


def glyph_image(contours, px: float, top: float, bottom: float):
    """(mask as a PIL 'L' image, x offset in px of its left edge from the glyph origin)."""
    import numpy as np
    from PIL import Image

    cs = clean_contours(contours)
    if not cs:
        return None, 0
    pts = np.concatenate(cs)
    x0 = math.floor(pts[:, 0].min() * px) - 1
    x1 = math.ceil(pts[:, 0].max() * px) + 1
    w, h = max(1, x1 - x0), int(round((top - bottom) * px))
    arr = contour_pen(cs).array(width=w, height=h, transform=(px, 0, 0, px, -x0, -bottom * px), contain=False)
    return Image.fromarray((np.clip(arr, 0, 1) * 255).astype(np.uint8), "L"), x0
