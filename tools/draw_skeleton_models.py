"""Draw every standard skeleton model into one contact sheet, for review.

    .venv/bin/python tools/draw_skeleton_models.py [-o /tmp/skeleton_models.png]
        [--models templates/skeletons.toml] [--only "aAg4"] [--font FONT]

Each cell shows one (character, variant): vertices at their priors, labelled
with their names and coloured by kind (terminal red, junction blue, corner
green with a tick toward its direction, dot purple), edges as lines.  u is
drawn across a box 0.7 cap wide; the guides are the baseline, x-height
(0.7), cap height (1) and descender (-0.25).  With ``--font`` the character
of that font is drawn faintly behind, its ink box stretched onto the same
box, so the priors can be compared with a real glyph.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from PIL import Image, ImageChops, ImageDraw, ImageFont

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fontsession.engine.conversion.skeleton_model import SkeletonModel, load_models

WIDTH = 0.7  # cap units the ink box is drawn across
SCALE = 210  # pixels per cap unit
Y_TOP, Y_BOT = 1.14, -0.32
MARGIN_X = 62
CELL_W = int(WIDTH * SCALE) + 2 * MARGIN_X
TITLE_H = 34
CELL_H = int((Y_TOP - Y_BOT) * SCALE) + TITLE_H + 6
COLUMNS = 8
COLOURS = {
    "terminal": (214, 39, 40),
    "junction": (31, 119, 180),
    "corner": (44, 160, 44),
    "dot": (148, 103, 189),
}


def _font(size: int) -> ImageFont.ImageFont:
    for name in ("DejaVuSans.ttf", "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"):
        try:
            return ImageFont.truetype(name, size)
        except OSError:
            continue
    return ImageFont.load_default()


class GlyphSource:
    """Flattened outlines of one font, in cap units, for the faint backdrop."""

    def __init__(self, path: Path):
        from fontTools.pens.basePen import BasePen
        from fontTools.ttLib import TTFont

        self.font = TTFont(str(path))
        self.glyphs = self.font.getGlyphSet()
        self.cmap = self.font.getBestCmap()
        os2 = self.font.get("OS/2", None)
        cap = getattr(os2, "sCapHeight", 0) if os2 is not None else 0
        if not cap and "H" in self.cmap:
            cap = self._bounds(self._contours("H"))[3]
        self.cap = float(cap or self.font["head"].unitsPerEm * 0.7)

        class Flatten(BasePen):
            def __init__(pen, glyphset):
                super().__init__(glyphset)
                pen.contours, pen.cur = [], []

            def _moveTo(pen, p):
                pen.cur = [p]

            def _lineTo(pen, p):
                pen.cur.append(p)

            def _curveToOne(pen, p1, p2, p3):
                p0 = pen.cur[-1]
                for i in range(1, 13):
                    t = i / 12
                    s = 1 - t
                    pen.cur.append(
                        tuple(
                            s**3 * a + 3 * s * s * t * b + 3 * s * t * t * c + t**3 * d
                            for a, b, c, d in zip(p0, p1, p2, p3)
                        )
                    )

            def _closePath(pen):
                if len(pen.cur) > 2:
                    pen.contours.append(pen.cur)
                pen.cur = []

            _endPath = _closePath

        self._pen = Flatten

    def _contours(self, char: str):
        name = self.cmap.get(ord(char))
        if name is None:
            return []
        pen = self._pen(self.glyphs)
        self.glyphs[name].draw(pen)
        return pen.contours

    @staticmethod
    def _bounds(contours):
        xs = [p[0] for c in contours for p in c]
        ys = [p[1] for c in contours for p in c]
        return min(xs), min(ys), max(xs), max(ys)

    def contours(self, char: str):
        """Contours with x as u (0..1 over the ink box) and y in cap units."""
        cs = self._contours(char)
        if not cs:
            return []
        x0, _, x1, _ = self._bounds(cs)
        w = max(x1 - x0, 1e-9)
        return [[((x - x0) / w, y / self.cap) for x, y in c] for c in cs]


def _to_px(ox: int, oy: int, u: float, y: float) -> tuple[float, float]:
    return ox + MARGIN_X + u * WIDTH * SCALE, oy + TITLE_H + (Y_TOP - y) * SCALE


def _draw_backdrop(sheet: Image.Image, ox: int, oy: int, contours) -> None:
    mask = Image.new("1", sheet.size, 0)
    for c in contours:
        one = Image.new("1", sheet.size, 0)
        ImageDraw.Draw(one).polygon([_to_px(ox, oy, u, y) for u, y in c], fill=1)
        mask = ImageChops.logical_xor(mask, one)
    sheet.paste((222, 222, 230), mask=mask)


def _label_offset(model: SkeletonModel, v: int) -> tuple[float, float]:
    """A unit direction (pixels, y down) away from the edges at ``v``."""
    px, py = model.vertices[v].prior
    dx = dy = 0.0
    for e in model.incident(v):
        qx, qy = model.vertices[model.other(e, v)].prior
        ex, ey = (qx - px) * WIDTH, qy - py
        n = math.hypot(ex, ey) or 1.0
        dx += ex / n
        dy += ey / n
    if math.hypot(dx, dy) < 0.3:
        # Edges balance out (or none): put the label above-right.
        return (0.7, -0.7)
    n = math.hypot(dx, dy)
    return (-dx / n, dy / n)


def draw_cell(sheet: Image.Image, ox: int, oy: int, model: SkeletonModel, glyphs=None) -> None:
    d = ImageDraw.Draw(sheet)
    small, big = _font(11), _font(17)
    d.rectangle([ox + 2, oy + 2, ox + CELL_W - 3, oy + CELL_H - 3], outline=(200, 200, 200))
    d.text((ox + 8, oy + 6), model.key, fill=(0, 0, 0), font=big)
    d.text((ox + CELL_W - 60, oy + 10), f"holes {model.holes}", fill=(120, 120, 120), font=small)
    if glyphs is not None:
        _draw_backdrop(sheet, ox, oy, glyphs.contours(model.char))
    # Guides: ink box sides and the usual heights.
    for y, colour in (
        (0.0, (150, 150, 150)),
        (0.7, (215, 215, 215)),
        (1.0, (215, 215, 215)),
        (-0.25, (230, 230, 230)),
        (1.05, (235, 235, 235)),
    ):
        a, b = _to_px(ox, oy, -0.15, y), _to_px(ox, oy, 1.15, y)
        d.line([a, b], fill=colour, width=1)
    for u in (0.0, 1.0):
        d.line([_to_px(ox, oy, u, Y_BOT + 0.04), _to_px(ox, oy, u, Y_TOP - 0.04)], fill=(232, 232, 232), width=1)
    for a, b in model.edges:
        d.line(
            [_to_px(ox, oy, *model.vertices[a].prior), _to_px(ox, oy, *model.vertices[b].prior)],
            fill=(40, 40, 40),
            width=3,
        )
    for v, vert in enumerate(model.vertices):
        x, y = _to_px(ox, oy, *vert.prior)
        colour = COLOURS.get(vert.kind, (0, 0, 0))
        r = 8 if vert.kind == "dot" else 5
        if vert.kind == "corner" and vert.toward:
            tx, ty = vert.toward
            n = math.hypot(tx * WIDTH, ty) or 1.0
            d.line([(x, y), (x + 16 * tx * WIDTH / n, y - 16 * ty / n)], fill=colour, width=2)
        d.ellipse([x - r, y - r, x + r, y + r], fill=colour, outline=(0, 0, 0))
        lx, ly = _label_offset(model, v)
        text = vert.name
        tw = d.textlength(text, font=small)
        cx, cy = x + lx * (12 + tw / 2), y + ly * 12
        d.text((cx - tw / 2, cy - 6), text, fill=colour, font=small)


def draw_sheet(models: list[SkeletonModel], glyphs=None, columns: int = COLUMNS) -> Image.Image:
    rows = max(1, math.ceil(len(models) / columns))
    cols = min(columns, max(1, len(models)))
    sheet = Image.new("RGB", (cols * CELL_W, rows * CELL_H), "white")
    for i, m in enumerate(models):
        draw_cell(sheet, (i % cols) * CELL_W, (i // cols) * CELL_H, m, glyphs)
    return sheet


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("-o", "--output", default="/tmp/skeleton_models.png")
    p.add_argument("--models", default=None, help="skeletons.toml (default: the templates')")
    p.add_argument("--only", default=None, help="characters to draw (default: all)")
    p.add_argument("--font", default=None, help="draw this font's glyphs faintly behind")
    p.add_argument("--columns", type=int, default=COLUMNS)
    args = p.parse_args(argv)
    by_char = load_models(args.models)
    order = sorted(by_char, key=lambda c: (not c.isupper(), not c.islower(), c))
    models = [m for c in order if args.only is None or c in args.only for m in by_char[c]]
    glyphs = GlyphSource(Path(args.font)) if args.font else None
    draw_sheet(models, glyphs, args.columns).save(args.output)
    print(f"{len(models)} models -> {args.output}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
