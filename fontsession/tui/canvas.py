"""The glyph canvas: a key character, its skeleton and correspondence, editable with the mouse.

Draws a KeyChar (anything with ``contours``, ``on_curve``, ``owners``,
``vertices``, ``edges`` and ``units_per_em``) at braille resolution through
``textual_hires_canvas.Canvas``: the outline coloured by correspondence in
the colours of ``fontsession inspect`` (each vertex's main feature cool,
each edge's internal feature warm: :func:`engine.output.drawing.owner_color`),
the skeleton's edges and named vertices, and the selection.

The canvas never changes the session.  It turns the mouse and keys into
requests — :class:`GlyphCanvas.MoveRequested` (drag released, arrow nudge)
and :class:`GlyphCanvas.AssignRequested` — that the screen sends to the
session worker; the new revision comes back through :meth:`show`.
While a drag is under way (and once dropped, until that revision is back)
the canvas draws what the edit will make, without committing anything: a
point's drag redraws the outline through the moved point (the Session's
own :func:`engine.glyphs.edit.move_point`); a vertex's drag moves the
vertex, its label and its edges — the Session's edit pins the vertex and
keeps the outline as drawn, so the outline stays.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from fontTools.pens.recordingPen import RecordingPen
from textual import events
from textual.binding import Binding
from textual.message import Message
from textual_hires_canvas import Canvas, HiResMode

from fontsession.engine.glyphs import edit
from fontsession.engine.glyphs.outline import flatten_commands
from fontsession.engine.output.drawing import owner_color
from fontsession.tui.raster import Dots, View

SKELETON = "rgb(210,210,220)"
UNKNOWN = "rgb(150,150,150)"
SELECT = "bold rgb(255,230,0)"
STRETCH = "bold rgb(255,255,255)"
LABEL = "rgb(170,170,200)"
VERTEX_MARK = "●"
POINT_MARK = "◆"

#: how far an arrow key moves the selection, as a share of the em (shift: ×10)
NUDGE_EM = 0.01


def _rgb(c: tuple[int, int, int]) -> str:
    return "rgb({},{},{})".format(*c)


#: the longest vertex label (longer names end in an ellipsis)
LABEL_CELLS = 10


def place_labels(marks: list[tuple[int, int]], names: list[str], width: int) -> list[tuple[int, str] | None]:
    """Where each vertex's name goes beside its mark: ``(x, text)`` on the mark's row, or None.

    Right of the mark where that is free, else left of it, else as much of it as fits to the
    right, ending in an ellipsis (at least two letters and it); free means inside the canvas,
    on no vertex's mark and on no label placed before — labels are placed in the order given,
    so the first ones win (two junctions a few cells apart at 80×24 once wrote "stem_jeg_j").
    """
    taken = {(x, y) for x, y in marks}
    out: list[tuple[int, str] | None] = []

    def free(x0: int, x1: int, y: int) -> bool:
        return x0 >= 0 and x1 <= width and all((x, y) not in taken for x in range(x0, x1))

    for (cx, cy), name in zip(marks, names):
        label = name if len(name) <= LABEL_CELLS else name[: LABEL_CELLS - 1] + "…"
        n = len(label)
        if free(cx + 1, cx + 1 + n, cy):
            place = (cx + 1, label)
        elif free(cx - n, cx, cy):
            place = (cx - n, label)
        else:
            room = 0
            while room < n and free(cx + 1 + room, cx + 2 + room, cy):
                room += 1
            place = (cx + 1, label[: room - 1] + "…") if room >= 3 else None
        if place is not None:
            taken.update((x, cy) for x in range(place[0], place[0] + len(place[1])))
        out.append(place)
    return out


@dataclass(frozen=True)
class Selection:
    """What the canvas has selected: a vertex, an edge or an outline point."""

    kind: str  # "vertex" | "edge" | "point"
    name: str = ""  # vertex or edge name
    contour: int = -1
    index: int = -1

    def describe(self) -> str:
        if self.kind == "point":
            return f"point {self.contour}:{self.index}"
        return f"{self.kind} {self.name}"


class GlyphCanvas(Canvas):
    """A key character drawn at sub-cell resolution; click, drag, nudge, select stretches."""

    can_focus = True
    ALLOW_MAXIMIZE = True

    BINDINGS = [
        Binding("left", "nudge(-1, 0)", "Nudge", show=False),
        Binding("right", "nudge(1, 0)", "Nudge", show=False),
        Binding("up", "nudge(0, 1)", "Nudge", show=False),
        Binding("down", "nudge(0, -1)", "Nudge", show=False),
        Binding("shift+left", "nudge(-10, 0)", "Nudge ×10", show=False),
        Binding("shift+right", "nudge(10, 0)", "Nudge ×10", show=False),
        Binding("shift+up", "nudge(0, 10)", "Nudge ×10", show=False),
        Binding("shift+down", "nudge(0, -10)", "Nudge ×10", show=False),
        Binding("tab", "cycle(1)", "Vertex", id="canvas.next_vertex"),
        Binding("shift+tab", "cycle(-1)", "Prev vertex", show=False),
        Binding("w", "cycle_edge", "Edge", id="canvas.next_edge"),
        Binding("s", "assign", "Assign", id="canvas.assign"),
        Binding("escape", "clear", "Clear", show=False),
    ]

    @dataclass
    class MoveRequested(Message):
        """Move a vertex (``selection.kind == "vertex"``) or a point by (dx, dy) font units."""

        canvas: GlyphCanvas
        char: str
        selection: Selection
        dx: float
        dy: float

    @dataclass
    class AssignRequested(Message):
        """Give the outline stretch ``contour[start..end]`` to skeleton ``element``."""

        canvas: GlyphCanvas
        char: str
        contour: int
        start: int
        end: int
        element: str

    @dataclass
    class SelectionChanged(Message):
        canvas: GlyphCanvas
        text: str

    def __init__(self, *, id: str | None = None, classes: str | None = None):
        super().__init__(width=1, height=1, default_hires_mode=HiResMode.BRAILLE, id=id, classes=classes)
        self.key_char = None
        self.selection: Selection | None = None
        self.stretch: tuple[int, int, int] | None = None  # (contour, start, end)
        self.element: str | None = None  # the skeleton element a stretch is assigned to
        self._drag_from: np.ndarray | None = None  # where the pointer went down (font units)
        self._drag_by = np.zeros(2)
        #: the vertex or point drawn moved by ``_drag_by``: while it is dragged, and once dropped
        #: until the revision made on release comes back (:meth:`show`)
        self._moving: Selection | None = None
        self._view: View | None = None
        self._curve_cache = None

    # -- data in ------------------------------------------------------------------------

    def show(self, key_char) -> None:
        """Draw ``key_char`` (or nothing); keep the selection when the same char comes back."""
        same = self.key_char is not None and key_char is not None and self.key_char.char == key_char.char
        self.key_char = key_char
        if not same:
            self.selection, self.stretch, self.element = None, None, None
        elif self.selection is not None and not self._valid(self.selection):
            self.selection = None
        self._drag_from, self._drag_by, self._moving = None, np.zeros(2), None
        self.redraw()
        self._announce()

    def _valid(self, sel: Selection) -> bool:
        kc = self.key_char
        if sel.kind == "vertex":
            return sel.name in kc.vertices
        if sel.kind == "edge":
            return any(e[0] == sel.name for e in kc.edges)
        return 0 <= sel.contour < len(kc.contours) and 0 <= sel.index < len(kc.contours[sel.contour])

    # -- geometry -----------------------------------------------------------------------

    def _fit(self) -> View | None:
        kc = self.key_char
        w, h = self.size.width, self.size.height
        if kc is None or w <= 0 or h <= 0:
            return None
        pts = [np.asarray(c, float).reshape(-1, 2) for c in kc.contours if len(c)]
        if kc.vertices:
            pts.append(np.array(list(kc.vertices.values()), float).reshape(-1, 2))
        if not pts:
            return None
        allp = np.vstack(pts)
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        upm = float(getattr(kc, "units_per_em", 1000.0) or 1000.0)
        # a stable frame: the em's baseline to cap height, widened to what is drawn
        cap = float(getattr(kc, "cap_height", 0.0) or 0.7 * upm)
        lo = np.minimum(lo, [lo[0], min(0.0, lo[1])])
        hi = np.maximum(hi, [hi[0], cap])
        pad = 0.04 * upm
        return View(lo[0] - pad, lo[1] - pad, hi[0] + pad, hi[1] + pad, w, h, HiResMode.BRAILLE, margin=0.02)

    def _labels(self) -> tuple[dict[str, int], int]:
        kc = self.key_char
        names = list(kc.vertices)
        index = {n: i for i, n in enumerate(names)}
        for j, (e, _a, _b) in enumerate(kc.edges):
            index[e] = len(names) + j
        return index, len(names)

    def _vertex_pos(self, name: str) -> np.ndarray:
        p = np.asarray(self.key_char.vertices[name], float)
        if self._moving == Selection("vertex", name):
            p = p + self._drag_by
        return p

    def _contour(self, c: int) -> np.ndarray:
        p = np.asarray(self.key_char.contours[c], float).reshape(-1, 2).copy()
        m = self._moving
        if m is not None and m.kind == "point" and m.contour == c:
            p[m.index] += self._drag_by
        return p

    # -- drawing ------------------------------------------------------------------------

    def redraw(self) -> None:
        w, h = self.size.width, self.size.height
        if w <= 0 or h <= 0:
            return
        self._view = view = self._fit()
        dots = Dots(w, h, HiResMode.BRAILLE)
        kc = self.key_char
        if kc is not None and view is not None:
            self._draw_outline(dots, view)
            self._draw_skeleton(dots, view)
        chars, styles = dots.cells()
        with self.batch_refresh():
            self.reset(size=self.size, refresh=False)
            for y, (row, srow) in enumerate(zip(chars, styles)):
                for x, (ch, st) in enumerate(zip(row, srow)):
                    if ch != " ":
                        self.set_pixel(x, y, ch, st or "white")

    def _curves(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Per contour: the outline flattened (font units) and, per sample, the stored point it belongs to.

        The outline is drawn through the key char's own pen (its curves, not
        the control polygon); each sample takes the nearest stored point of
        its contour, so it takes that point's owner.  Plain data without a
        ``draw`` is drawn through its points.

        While an outline point is dragged, the outline is the one its move
        makes on release (:func:`engine.glyphs.edit.move_point`, the Session's
        own edit), drawn and not kept; a vertex's move pins the skeleton and
        leaves the outline as it is.
        """
        kc = self.key_char
        m = self._moving
        if m is not None and m.kind == "point" and self._drag_by.any():
            return self._flatten(self._moved_drawer(m), [self._contour(c) for c in range(len(kc.contours))])
        key = (kc.char, getattr(kc, "version", None), id(kc))
        if self._curve_cache is not None and self._curve_cache[0] == key:
            return self._curve_cache[1]
        stored = [np.asarray(c, float).reshape(-1, 2) for c in kc.contours]
        out = self._flatten(kc.draw if callable(getattr(kc, "draw", None)) else None, stored)
        self._curve_cache = (key, out)
        return out

    def _moved_drawer(self, m: Selection):
        """``draw(pen)`` of the outline with point ``m`` moved by the drag (None: draw the points)."""
        outline = getattr(self.key_char, "outline", None)
        if outline is None:
            return None
        dx, dy = (float(v) for v in self._drag_by)
        try:
            return edit.move_point(outline, m.contour, m.index, dx, dy).draw
        except Exception:  # a move the edit would refuse: drawn through the points
            return None

    def _flatten(self, draw, stored: list[np.ndarray]) -> list[tuple[np.ndarray, np.ndarray]]:
        kc = self.key_char
        flat = None
        if draw is not None:
            try:
                rec = RecordingPen()
                draw(rec)
                upm = float(getattr(kc, "units_per_em", 1000.0) or 1000.0)
                flat = flatten_commands(rec.value, tolerance=0.002 * upm)
            except Exception:
                flat = None
        out = []
        if flat is not None and len(flat) == len(stored):
            for poly, pts in zip(flat, stored):
                if len(pts) == 0:
                    out.append((pts, np.zeros(0, int)))
                    continue
                d = ((poly[:, None, :] - pts[None, :, :]) ** 2).sum(axis=2)
                out.append((poly, np.argmin(d, axis=1)))
        else:
            out = [(pts, np.arange(len(pts))) for pts in stored]
        return out

    def _draw_outline(self, dots: Dots, view: View) -> None:
        kc = self.key_char
        index, nv = self._labels()
        colors: dict[str, str] = {}
        for c, (poly, near) in enumerate(self._curves()):
            if len(poly) < 2:
                continue
            pts = view.to_dots(poly)
            nxt = np.roll(pts, -1, axis=0)
            owners = kc.owners[c] if c < len(kc.owners) else []
            labels = np.array([owners[i] if i < len(owners) else "" for i in near], dtype=object)
            # one layer per owner, so each stretch of outline keeps its colour
            for o in dict.fromkeys(labels.tolist()):
                if o not in colors:
                    colors[o] = _rgb(owner_color(index[o], nv)) if o in index else UNKNOWN
                idx = np.flatnonzero(labels == o)
                dots.segments(pts[idx], nxt[idx], colors[o])
            if self.stretch is not None and self.stretch[0] == c:
                inside = np.isin(near, self._stretch_indices(len(kc.contours[c])))
                idx = np.flatnonzero(inside)
                dots.segments(pts[idx], nxt[idx], STRETCH)

    def _stretch_indices(self, n: int) -> np.ndarray:
        """The stored points of the stretch, from its start to its end (both included)."""
        _c, a, b = self.stretch
        count = (b - a) % n + 1
        return (a + np.arange(count)) % n

    def _draw_skeleton(self, dots: Dots, view: View) -> None:
        kc = self.key_char
        sel = self.selection
        for e, a, b in kc.edges:
            if a not in kc.vertices or b not in kc.vertices:
                continue
            pa, pb = view.to_dots(self._vertex_pos(a)), view.to_dots(self._vertex_pos(b))
            style = (
                SELECT if (sel is not None and sel.kind == "edge" and sel.name == e) or self.element == e else SKELETON
            )
            dots.segments(pa, pb, style)
        index, nv = self._labels()
        names = list(kc.vertices)
        chosen = {n for n in names if (sel is not None and sel.kind == "vertex" and sel.name == n) or self.element == n}
        cells = []
        for name in names:
            p = view.to_dots(self._vertex_pos(name))
            cells.append((int(p[0] // dots.sx), int(p[1] // dots.sy)))
        # the chosen vertex's label is placed first: where two would collide, it is the one kept
        order = sorted(range(len(names)), key=lambda i: names[i] not in chosen)
        places = place_labels([cells[i] for i in order], [names[i] for i in order], dots.width)
        for i, place in zip(order, places):
            if place is not None:
                dots.write(place[0], cells[i][1], place[1], SELECT if names[i] in chosen else LABEL)
        for name, (cx, cy) in zip(names, cells):  # the marks over everything
            color = SELECT if name in chosen else _rgb(owner_color(index[name], nv))
            dots.write(cx, cy, VERTEX_MARK, color)
        if sel is not None and sel.kind == "point" and self._valid(sel):
            p = view.to_dots(self._contour(sel.contour)[sel.index])
            dots.write(int(p[0] // dots.sx), int(p[1] // dots.sy), POINT_MARK, SELECT)

    def on_resize(self, event: events.Resize) -> None:
        self.redraw()

    # -- hit testing --------------------------------------------------------------------

    def hit(self, x: float, y: float, points_only: bool = False) -> Selection | None:
        """The vertex, outline point or edge nearest to cell position (x, y)."""
        kc, view = self.key_char, self._view
        if kc is None or view is None:
            return None
        sx, sy = view.dot_size
        q = np.array([(x + 0.5) * sx, (y + 0.5) * sy])
        best: tuple[float, Selection] | None = None

        def consider(d: float, s: Selection):
            nonlocal best
            if best is None or d < best[0]:
                best = (d, s)

        for c, contour in enumerate(kc.contours):
            pts = view.to_dots(np.asarray(contour, float).reshape(-1, 2))
            if not len(pts):
                continue
            d = np.hypot(*(pts - q).T)
            i = int(np.argmin(d))
            consider(float(d[i]), Selection("point", contour=c, index=i))
        if not points_only:
            for name, p in kc.vertices.items():
                # vertices win over outline points a few dots away
                consider(float(np.hypot(*(view.to_dots(p) - q))) - 3.0, Selection("vertex", name))
            for e, a, b in kc.edges:
                if a in kc.vertices and b in kc.vertices:
                    pa, pb = view.to_dots(kc.vertices[a]), view.to_dots(kc.vertices[b])
                    ab = pb - pa
                    t = float(np.clip(np.dot(q - pa, ab) / max(np.dot(ab, ab), 1e-9), 0.15, 0.85))
                    consider(float(np.hypot(*(pa + t * ab - q))) + 1.0, Selection("edge", e))
        return best[1] if best else None

    # -- mouse --------------------------------------------------------------------------

    def on_mouse_down(self, event: events.MouseDown) -> None:
        if event.button != 1 or self.key_char is None:
            return
        self.focus()
        extend = event.shift or event.ctrl or event.meta
        if extend and self.selection is not None and self.selection.kind == "point":
            h = self.hit(event.x, event.y, points_only=True)
            if h is not None and h.contour == self.selection.contour and h.index != self.selection.index:
                self.stretch = (h.contour, self.selection.index, h.index)
                self.redraw()
                self._announce()
            return
        h = self.hit(event.x, event.y)
        if h is None:
            return
        if h.kind in ("vertex", "edge"):
            self.element = h.name
        if h.kind == "point":
            self.stretch = None
        self.selection = h
        if h.kind in ("vertex", "point"):
            self._drag_from = self._view.from_cell(event.x, event.y)
            self._drag_by, self._moving = np.zeros(2), h
            self.capture_mouse()
        self.redraw()
        self._announce()

    def on_mouse_move(self, event: events.MouseMove) -> None:
        if self._drag_from is None or self._view is None:
            return
        by = self._view.from_cell(event.x, event.y) - self._drag_from
        if not np.array_equal(by, self._drag_by):  # the pointer moved to another cell
            self._drag_by = by
            self.redraw()

    def on_mouse_up(self, event: events.MouseUp) -> None:
        if self._drag_from is None:
            return
        self.release_mouse()
        if self._view is not None:
            self._drag_by = self._view.from_cell(event.x, event.y) - self._drag_from
        by = self._drag_by
        moved = self._view is not None and float(np.hypot(*by)) >= 0.5 / self._view.scale
        if moved:
            self.post_message(
                self.MoveRequested(
                    self, self.key_char.char, self.selection, round(float(by[0]), 1), round(float(by[1]), 1)
                )
            )
            # keep drawing the moved element where it was dropped until the revision is back
            self._drag_from = None
            return
        self._drag_from, self._drag_by, self._moving = None, np.zeros(2), None
        self.redraw()

    # -- keys ---------------------------------------------------------------------------

    def action_nudge(self, dx: int, dy: int) -> None:
        sel = self.selection
        if self.key_char is None or sel is None or sel.kind not in ("vertex", "point"):
            self.notify("Select a vertex or an outline point first (click it, or tab).", severity="warning")
            return
        step = NUDGE_EM * float(getattr(self.key_char, "units_per_em", 1000.0) or 1000.0)
        self.post_message(self.MoveRequested(self, self.key_char.char, sel, dx * step, dy * step))

    def action_cycle(self, step: int) -> None:
        if self.key_char is None or not self.key_char.vertices:
            return
        names = list(self.key_char.vertices)
        cur = self.selection.name if self.selection is not None and self.selection.kind == "vertex" else None
        i = (names.index(cur) + step) % len(names) if cur in names else (0 if step > 0 else len(names) - 1)
        self.selection = Selection("vertex", names[i])
        self.element = names[i]
        self.redraw()
        self._announce()

    def action_cycle_edge(self) -> None:
        if self.key_char is None or not self.key_char.edges:
            return
        names = [e[0] for e in self.key_char.edges]
        i = (names.index(self.element) + 1) % len(names) if self.element in names else 0
        self.element = names[i]
        if self.selection is None or self.selection.kind != "point":
            self.selection = Selection("edge", names[i])
        self.redraw()
        self._announce()

    def action_assign(self) -> None:
        if self.key_char is None:
            return
        if self.stretch is None:
            self.notify(
                "Select a stretch first: click an outline point, then shift-click (or ctrl-click) another.",
                severity="warning",
            )
            return
        if self.element is None:
            self.notify("Choose the skeleton element: tab (vertices), w (edges), or click it.", severity="warning")
            return
        c, a, b = self.stretch
        self.post_message(self.AssignRequested(self, self.key_char.char, c, a, b, self.element))

    def action_clear(self) -> None:
        self.selection, self.stretch, self.element = None, None, None
        self.redraw()
        self._announce()

    def describe(self) -> str:
        parts = []
        if self.selection is not None:
            parts.append(self.selection.describe())
        if self.stretch is not None:
            c, a, b = self.stretch
            parts.append(f"stretch {c}:{a}–{b}")
        if self.element is not None and (self.selection is None or self.selection.name != self.element):
            parts.append(f"→ {self.element}")
        return "  ".join(parts)

    def _announce(self) -> None:
        self.post_message(self.SelectionChanged(self, self.describe()))
