"""Helpers shared by the test modules: ``from helpers import ...``.

``tests/conftest.py`` puts this folder on ``sys.path``, so the import works
from any test folder and whichever directory pytest is started in.

* independent geometry (not the package's own helpers): a shoelace area and
  even-odd ray casting;
* synthetic shapes whose skeleton is known (bar, L, T, plus, ring), in unit
  coordinates, and a hand-built skeleton model for the plus;
* the real template fonts, their conversions and a small ``TemplateSet``
  built from a few of them.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from fontsession.engine.blending.morph import TemplateSet, build_template_set
from fontsession.engine.conversion.skeleton_model import ModelVertex, SkeletonModel
from fontsession.engine.conversion.templates import convert_char, models
from fontsession.engine.glyphs.outline import open_font, resample

ROOT = Path(__file__).resolve().parents[1]
FONTS = ROOT / "templates" / "fonts"
NS = 'xmlns="http://www.w3.org/2000/svg"'

# -- independent geometry -------------------------------------------------------------


def shoelace(poly: np.ndarray) -> float:
    """Signed area of a closed polygon (counter-clockwise positive)."""
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def even_odd_inside(polys, pts) -> np.ndarray:
    """Even-odd ray casting (a ray towards +x) against all contours together."""
    pts = np.atleast_2d(np.asarray(pts, dtype=np.float64))
    crossings = np.zeros(len(pts), dtype=np.int64)
    px, py = pts[:, 0][:, None], pts[:, 1][:, None]
    for poly in polys:
        ax, ay = poly[:, 0][None], poly[:, 1][None]
        bx, by = np.roll(poly[:, 0], -1)[None], np.roll(poly[:, 1], -1)[None]
        straddle = (ay > py) != (by > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_at = ax + (py - ay) * (bx - ax) / (by - ay)
        crossings += (straddle & (px < x_at)).sum(axis=1)
    return crossings % 2 == 1


def tri_polys(tri) -> list[np.ndarray]:
    """The contours of a triangulation, as the polygons it was built from."""
    cs = tri.contour_start
    return [tri.points[cs[i] : cs[i + 1]] for i in range(len(cs) - 1)]


# -- synthetic shapes (unit square, ink counter-clockwise, holes clockwise) ---------------


def rect(x0, y0, x1, y1) -> np.ndarray:
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=np.float64)


def bar():
    return [rect(0.4, 0.0, 0.55, 1.0)]


def ell():
    return [np.array([[0.1, 0], [0.9, 0], [0.9, 0.14], [0.24, 0.14], [0.24, 1], [0.1, 1]], float)]


def tee():
    return [np.array([[0.43, 0], [0.57, 0], [0.57, 0.86], [1, 0.86], [1, 1], [0, 1], [0, 0.86], [0.43, 0.86]], float)]


def ring():
    return [rect(0, 0, 1, 1), rect(0.15, 0.15, 0.85, 0.85)[::-1].copy()]


def plus():
    a, b = 0.43, 0.57
    return [
        np.array(
            [[a, 0], [b, 0], [b, a], [1, a], [1, b], [b, b], [b, 1], [a, 1], [a, b], [0, b], [0, a], [a, a]], float
        )
    ]


def dense(polys, spacing=0.02):
    """The polygons resampled at ``spacing``."""
    return [resample(p, spacing) for p in polys]


PLUS_MODEL = SkeletonModel(
    "+",
    "default",
    (
        ModelVertex("top", "terminal", (0.5, 0.98)),
        ModelVertex("right", "terminal", (0.98, 0.5)),
        ModelVertex("bottom", "terminal", (0.5, 0.02)),
        ModelVertex("left", "terminal", (0.02, 0.5)),
        ModelVertex("cross", "junction", (0.5, 0.5)),
    ),
    ((0, 4), (1, 4), (2, 4), (3, 4)),
    holes=0,
)


# -- SVG drawings -------------------------------------------------------------------------


def svg(tmp_path: Path, body: str, *, attrs: str = 'viewBox="0 0 100 100"', name: str = "glyph.svg") -> Path:
    """An SVG file ``name`` in ``tmp_path`` holding ``body``."""
    p = tmp_path / name
    p.write_text(f'<?xml version="1.0"?>\n<svg {NS} {attrs}>{body}</svg>\n', encoding="utf-8")
    return p


# -- template fonts and a small template set ----------------------------------------------

# ascender, descender, x-height, cap height of every template in a test set
TEMPLATE_METRICS = (0.9, -0.25, 0.7, 1.0)

# a small real database: five quite different templates and the chars they are tried on
SMALL_SET_IDS = (
    "roboto-latin-400-normal",
    "lora-latin-400-normal",
    "roboto-latin-900-normal",
    "abril-fatface-latin-400-normal",
    "comic-neue-latin-400-normal",
)
SMALL_SET_CHARS = "AKMgHo"


@functools.cache
def template_font(tid: str):
    """The open template font ``templates/fonts/<tid>.woff2``."""
    return open_font(FONTS / f"{tid}.woff2")


@functools.cache
def template_glyph(tid: str, ch: str) -> list:
    """The GlyphModel of every variant of ``ch`` in template ``tid``."""
    return [c.model for c in convert_char(template_font(tid), ch, models()[ch])]


def template_glyphs(ids, chars: str) -> dict:
    """``{(tid, ch): [GlyphModel of every variant]}`` for the templates ``ids``."""
    return {(t, ch): template_glyph(t, ch) for t in ids for ch in chars}


def template_set(ids, chars: str, **kwargs) -> TemplateSet:
    """The TemplateSet of ``ids`` × ``chars``; ``kwargs`` go to build_template_set."""
    return build_template_set(list(ids), template_glyphs(ids, chars), {t: TEMPLATE_METRICS for t in ids}, **kwargs)


def cheapest_compatible(gms):
    """The compatible GlyphModel of least cost, or None."""
    ok = [g for g in gms if g.compatible]
    return min(ok, key=lambda g: g.cost) if ok else None


# -- sessions: a small template database ---------------------------------------------------

#: Three quite different bundled fonts: a template folder that converts in seconds.
SESSION_TEMPLATE_IDS = ("roboto-latin-400-normal", "lora-latin-400-normal", "roboto-slab-latin-400-normal")


def small_template_dir(folder: Path, ids=SESSION_TEMPLATE_IDS) -> Path:
    """A template folder (no catalog: just font files) holding copies of ``ids``."""
    import shutil

    folder.mkdir(parents=True, exist_ok=True)
    for tid in ids:
        shutil.copy(FONTS / f"{tid}.woff2", folder / f"{tid}.woff2")
    return folder


def boundary_distance(polys, pts) -> np.ndarray:
    """Distance of every point to the nearest edge of the closed polygons."""
    pts = np.atleast_2d(pts)
    best = np.full(len(pts), np.inf)
    for poly in polys:
        a, b = poly, np.roll(poly, -1, axis=0)
        ab = b - a
        t = np.einsum("pij,ij->pi", pts[:, None] - a[None], ab) / np.maximum((ab * ab).sum(1), 1e-300)
        t = np.clip(t, 0, 1)
        d = np.linalg.norm(pts[:, None] - (a[None] + t[..., None] * ab[None]), axis=2)
        best = np.minimum(best, d.min(axis=1))
    return best


def capitals_font(path: Path, tid: str = "oswald-latin-400-normal", scale: float = 1.0) -> Path:
    """A copy of template ``tid`` whose lowercase a–z are its capitals: the same
    glyphs (``scale`` 1, an all-caps face like Bebas Neue) or components of
    them scaled by ``scale`` about the origin (small caps), saved as TTF."""
    import string

    from fontTools.pens.ttGlyphPen import TTGlyphPen
    from fontTools.ttLib import TTFont

    font = TTFont(FONTS / f"{tid}.woff2")
    font.flavor = None
    cmap = font.getBestCmap()
    glyf, hmtx = font["glyf"], font["hmtx"]
    for lc in string.ascii_lowercase:
        upper = cmap[ord(lc.upper())]
        if scale == 1.0:
            target = upper
        else:
            target = f"{lc}.sc"
            pen = TTGlyphPen(font.getGlyphSet())
            pen.addComponent(upper, (scale, 0, 0, scale, 0, 0))
            glyf[target] = pen.glyph()
            adv, lsb = hmtx[upper]
            hmtx[target] = (round(adv * scale), round(lsb * scale))
        for table in font["cmap"].tables:
            if table.isUnicode() and ord(lc) in table.cmap:
                table.cmap[ord(lc)] = target
    font.save(str(path))
    return path


def shaped_kerning(path, left, right) -> int:
    """How much HarfBuzz's kern feature moves ``left right`` in the font at ``path``."""
    import uharfbuzz as hb

    font = hb.Font(hb.Face(hb.Blob.from_file_path(str(path))))

    def width(features):
        buf = hb.Buffer()
        buf.add_str(left + right)
        buf.guess_segment_properties()
        hb.shape(font, buf, features)
        return sum(p.x_advance for p in buf.glyph_positions)

    return width({"kern": True}) - width({"kern": False})


def warm_cache(dest: Path) -> Path:
    """``dest``: a private copy of the run's template cache (``$FONTSESSION_CACHE``, which
    ``.ci/run`` converts once before the tests start), where there is one.

    The cache is keyed by the font file's SHA-256, the character, the variant and the converter,
    so a database of a few bundled fonts reads their conversions from it instead of converting
    them again in every fixture that builds one (3,484 conversions, 76 s of the suite's CPU).
    A test that needs a cold cache makes an empty one; without a run cache ``dest`` stays
    absent and fills on first use, as before.  Copied with SQLite's backup API, so a copy taken
    while another worker writes to the run cache is still a consistent one.
    """
    import os
    import sqlite3

    src = os.environ.get("FONTSESSION_CACHE")
    if not src or not Path(src).is_file() or Path(src).resolve() == Path(dest).resolve():
        return dest
    with sqlite3.connect(f"file:{src}?mode=ro", uri=True) as a, sqlite3.connect(dest) as b:
        a.backup(b)
    a.close()
    b.close()
    return dest
