"""Pictures of conversions: the paper's Figures 3 and 4, as PNG or SVG.

A glyph is drawn with its skin coloured by correspondence (every vertex's
main feature in a cool colour, every edge's internal feature in a warm one),
the pruned chordal axis in grey, and the fitted skeleton with vertex names.
Several glyphs make a contact sheet.  Two tiny canvases (Pillow and SVG)
share one set of primitives so both formats show the same thing.
"""

from __future__ import annotations

import colorsys
import html
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from fontsession.engine.conversion.convert import Conversion

INK = (30, 30, 30)
AXIS = (170, 170, 170)
SKELETON = (20, 60, 200)
FAIL = (200, 30, 30)
REPAIR = (200, 110, 0)


def owner_color(label: int, n_vertices: int) -> tuple[int, int, int]:
    """Vertices (main features) blue–green, edges (internal features) red–orange."""
    if label < n_vertices:
        h = 0.45 + 0.25 * ((label * 0.618) % 1.0)
        s, v = 0.9, 0.85
    else:
        h = 0.0 + 0.12 * (((label - n_vertices) * 0.618) % 1.0)
        s, v = 0.85, 0.95
    r, g, b = colorsys.hsv_to_rgb(h, s, v)
    return int(r * 255), int(g * 255), int(b * 255)


class PngCanvas:
    def __init__(self, width: int, height: int):
        self.image = Image.new("RGB", (width, height), "white")
        self.draw = ImageDraw.Draw(self.image)
        try:
            self.font = ImageFont.load_default(size=11)
            self.big = ImageFont.load_default(size=16)
        except TypeError:  # Pillow < 10.1
            self.font = self.big = ImageFont.load_default()

    def polyline(self, pts, color, width=1, closed=False):
        pts = [tuple(map(float, p)) for p in pts]
        if closed:
            pts = pts + pts[:1]
        if len(pts) >= 2:
            self.draw.line(pts, fill=color, width=width, joint="curve")

    def polygon(self, pts, fill):
        self.draw.polygon([tuple(map(float, p)) for p in pts], fill=fill)

    def circle(self, c, r, fill):
        x, y = float(c[0]), float(c[1])
        self.draw.ellipse([x - r, y - r, x + r, y + r], fill=fill)

    def text(self, at, s, color=INK, big=False):
        self.draw.text((float(at[0]), float(at[1])), s, fill=color, font=self.big if big else self.font)

    def save(self, path: Path):
        self.image.save(path)


class SvgCanvas:
    def __init__(self, width: int, height: int):
        self.width, self.height = width, height
        self.parts: list[str] = []

    @staticmethod
    def _c(color):
        return "rgb({},{},{})".format(*color)

    def polyline(self, pts, color, width=1, closed=False):
        tag = "polygon" if closed else "polyline"
        d = " ".join(f"{p[0]:.1f},{p[1]:.1f}" for p in pts)
        self.parts.append(f'<{tag} points="{d}" fill="none" stroke="{self._c(color)}" stroke-width="{width}"/>')

    def polygon(self, pts, fill):
        d = " ".join(f"{p[0]:.1f},{p[1]:.1f}" for p in pts)
        self.parts.append(f'<polygon points="{d}" fill="{self._c(fill)}" stroke="none"/>')

    def circle(self, c, r, fill):
        self.parts.append(f'<circle cx="{c[0]:.1f}" cy="{c[1]:.1f}" r="{r}" fill="{self._c(fill)}"/>')

    def text(self, at, s, color=INK, big=False):
        size = 16 if big else 11
        self.parts.append(
            f'<text x="{at[0]:.1f}" y="{at[1] + size:.1f}" font-family="sans-serif" '
            f'font-size="{size}" fill="{self._c(color)}">{html.escape(s)}</text>'
        )

    def save(self, path: Path):
        body = "\n".join(self.parts)
        Path(path).write_text(
            f'<svg xmlns="http://www.w3.org/2000/svg" width="{self.width}" height="{self.height}" '
            f'viewBox="0 0 {self.width} {self.height}">\n<rect width="100%" height="100%" fill="white"/>\n'
            f"{body}\n</svg>\n"
        )


def draw_conversion(canvas, conv: Conversion, origin: tuple[float, float], scale: float, title: str = "") -> None:
    """Draw one conversion with its cap-height box's baseline-left at ``origin``."""
    ox, oy = origin

    def tx(p):
        p = np.asarray(p, dtype=float)
        return np.stack([ox + p[..., 0] * scale, oy - p[..., 1] * scale], axis=-1)

    gm = conv.model
    status = "ok" if gm.compatible else "FAIL"
    canvas.text(
        (ox, oy - 1.3 * scale), f"{title}{gm.char} / {gm.variant}  {status}", INK if gm.compatible else FAIL, big=True
    )
    note, color = (gm.reason, FAIL) if not gm.compatible else ("; ".join(conv.repairs or ()), REPAIR)
    if note:
        import textwrap

        per_line = max(24, int(1.7 * scale / 5.2))  # what fits in a cell of the small font
        for k, line in enumerate(textwrap.wrap(note, per_line)[:3]):
            canvas.text((ox, oy - 1.3 * scale + 18 + 12 * k), line, color)
    tri = conv.tri
    if tri is None:
        return
    # light fill of the ink
    for t in tri.triangles:
        canvas.polygon(tx(tri.points[t]), (236, 236, 236))
    # repairs: bridges that joined pieces (orange), marks set aside as decoration (grey outline)
    for hull in conv.bridges or ():
        canvas.polygon(tx(hull), (255, 200, 140))
    for poly in conv.set_aside or ():
        canvas.polyline(tx(poly), AXIS, width=2, closed=True)
    V = len(conv.skeleton_model.vertices)
    starts = tri.contour_start
    nxt = np.arange(1, len(tri.points) + 1)
    for c in range(len(starts) - 1):
        nxt[starts[c + 1] - 1] = starts[c]
    seg = conv.segment_labels
    for i in range(len(tri.points)):
        pts = tx(tri.points[[i, nxt[i]]])
        color = owner_color(int(seg[i]), V) if seg is not None else INK
        canvas.polyline(pts, color, width=3 if seg is not None else 1)
    # chordal axis (active triangles): centroid to chord midpoints
    axis = conv.axis
    if axis is not None:
        for t in np.flatnonzero(axis.active):
            c0 = axis.centroids[t]
            for u in axis.adj[t]:
                canvas.polyline(tx(np.array([c0, axis.chord_midpoint(t, u)])), AXIS, 1)
    f = conv.fit
    if f is not None:
        model = conv.skeleton_model
        for e, run in f.runs.items():
            a, b = model.edges[e]
            tris = run.triangles
            mids = [axis.chord_midpoint(tris[j], tris[j + 1]) for j in range(len(tris) - 1)]
            pts = np.vstack([f.positions[a], *mids, f.positions[b]])
            canvas.polyline(tx(pts), SKELETON, 2)
        for v, vert in enumerate(model.vertices):
            p = tx(f.positions[v])
            col = {"terminal": (0, 140, 0), "junction": (200, 0, 160), "corner": (0, 90, 220)}.get(
                vert.kind, (90, 90, 90)
            )
            canvas.circle(p, 4, col)
            canvas.text((p[0] + 5, p[1] - 6), vert.name, col)


def contact_sheet(
    convs: list[Conversion], path: str | Path, title: str = "", cell: int = 260, columns: int = 8
) -> None:
    """Draw conversions in a grid; ``path``'s suffix (.png or .svg) picks the format."""
    path = Path(path)
    n = max(len(convs), 1)
    cols = min(columns, n)
    rows = (n + cols - 1) // cols
    scale = cell / 1.7
    header = 28 if title else 0
    width, height = cols * cell, rows * int(cell * 1.15) + header
    canvas = SvgCanvas(width, height) if path.suffix.lower() == ".svg" else PngCanvas(width, height)
    if title:
        canvas.text((8, 6), title, INK, big=True)
    for i, conv in enumerate(convs):
        r, c = divmod(i, cols)
        ox = c * cell + 0.12 * cell
        oy = header + r * int(cell * 1.15) + 1.42 * scale
        draw_conversion(canvas, conv, (ox, oy), scale)
    canvas.save(path)
