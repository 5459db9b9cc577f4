"""The widgets on their own, with plain data: canvas, preview, panels."""

import pytest
from keychar_data import key_char_from_template
from textual.app import App

from fontsession.tui.canvas import GlyphCanvas, Selection
from fontsession.tui.panels import HistoryList, KeyCharList, WeightsPanel, bar
from fontsession.tui.preview import GlyphLines


@pytest.fixture(scope="module")
def key_a():
    return key_char_from_template("lora-latin-400-normal", "A")


class CanvasApp(App):
    def __init__(self):
        super().__init__()
        self.moves, self.assigns = [], []

    def compose(self):
        yield GlyphCanvas(id="c")

    def on_glyph_canvas_move_requested(self, m):
        self.moves.append(m)

    def on_glyph_canvas_assign_requested(self, m):
        self.assigns.append(m)


def _cell_of(canvas, p):
    d = canvas._view.to_dots(p)
    sx, sy = canvas._view.dot_size
    return int(d[0] // sx), int(d[1] // sy)


async def test_canvas_colours_outline_by_owner(key_a):
    app = CanvasApp()
    async with app.run_test(size=(60, 30)) as pilot:
        c = app.query_one(GlyphCanvas)
        c.show(key_a)
        await pilot.pause()
        styles = {c.get_pixel(x, y)[1] for y in range(c.size.height) for x in range(c.size.width)}
        from fontsession.engine.output.drawing import owner_color

        n = len(key_a.vertices)
        # every owner colour that owns a good share of the outline shows up on screen
        for i in range(len(key_a.vertices)):
            assert "rgb({},{},{})".format(*owner_color(i, n)) in styles
        # the vertex names are written next to their markers
        text = "".join(c.get_pixel(x, y)[0] for y in range(c.size.height) for x in range(c.size.width))
        for name in key_a.vertices:
            assert name[:9] in text


def test_vertex_labels_never_run_over_a_mark_or_each_other():
    """Two junctions a few cells apart (R's stem_j and leg_j at 80×24) once read "stem_jeg_j":
    a name goes right of its mark where that is free, else left, else shortened to what fits."""
    import random

    from fontsession.tui.canvas import place_labels

    assert place_labels([(10, 5), (16, 5)], ["stem_j", "leg_j"], 40) == [(4, "stem_j"), (17, "leg_j")]
    assert place_labels([(2, 1), (8, 1)], ["stem_j", "leg_j"], 40) == [(3, "stem…"), (9, "leg_j")]
    assert place_labels([(38, 0)], ["foot_r"], 40) == [(32, "foot_r")]  # no room right of it
    assert place_labels([(1, 0), (3, 0)], ["top_l", "sh_t"], 40)[0] is None  # nowhere to put it
    rng = random.Random(5)
    for _ in range(300):
        width = rng.randint(5, 40)
        marks = [(rng.randrange(width), rng.randrange(4)) for _ in range(rng.randint(1, 8))]
        names = ["".join(rng.choices("abcdefgh_", k=rng.randint(1, 14))) for _ in marks]
        places = place_labels(marks, names, width)
        used: set = set()
        for (cx, cy), name, place in zip(marks, names, places):
            if place is None:
                continue
            x, text = place
            cells = {(x + k, cy) for k in range(len(text))}
            assert x >= 0 and x + len(text) <= width
            assert x == cx + 1 or x + len(text) == cx  # beside its own mark
            assert not cells & set(marks) and not cells & used  # over no mark, no other label
            assert (
                text == name[:10]
                or (len(name) > 10 and text == name[:9] + "…")
                or (text.endswith("…") and name.startswith(text[:-1]) and len(text) >= 3)
            )
            used |= cells


async def test_drag_a_vertex_requests_a_move(key_a):
    app = CanvasApp()
    async with app.run_test(size=(60, 30)) as pilot:
        c = app.query_one(GlyphCanvas)
        c.show(key_a)
        await pilot.pause()
        name = "apex" if "apex" in key_a.vertices else next(iter(key_a.vertices))
        x, y = _cell_of(c, key_a.vertices[name])
        await pilot.mouse_down(c, offset=(x, y))
        assert c.selection == Selection("vertex", name)
        await pilot.hover(c, offset=(x + 4, y))
        await pilot.mouse_up(c, offset=(x + 4, y))
        await pilot.pause()
        assert len(app.moves) == 1
        m = app.moves[0]
        assert m.selection == Selection("vertex", name)
        per_cell = c._view.units_per_cell()
        assert m.dx == pytest.approx(4 * per_cell, rel=0.05) and abs(m.dy) < per_cell


async def test_click_without_moving_only_selects(key_a):
    app = CanvasApp()
    async with app.run_test(size=(60, 30)) as pilot:
        c = app.query_one(GlyphCanvas)
        c.show(key_a)
        await pilot.pause()
        p = key_a.contours[0][5]
        await pilot.click(c, offset=_cell_of(c, p))
        assert c.selection is not None and app.moves == []


async def test_keys_nudge_cycle_and_assign(key_a):
    app = CanvasApp()
    async with app.run_test(size=(60, 30)) as pilot:
        c = app.query_one(GlyphCanvas)
        c.show(key_a)
        c.focus()
        await pilot.pause()
        await pilot.press("tab")
        first = list(key_a.vertices)[0]
        assert c.selection == Selection("vertex", first)
        await pilot.press("tab")
        assert c.selection == Selection("vertex", list(key_a.vertices)[1])
        await pilot.press("right", "shift+up")
        await pilot.pause()
        assert [(m.dx, m.dy) for m in app.moves] == [(10.0, 0.0), (0.0, 100.0)]
        # a stretch: click a point, ctrl-click another on the same contour, then s
        p0, p1 = key_a.contours[0][2], key_a.contours[0][12]
        await pilot.click(c, offset=_cell_of(c, p0))
        sel = c.selection
        assert sel.kind == "point"
        await pilot.click(c, offset=_cell_of(c, p1), control=True)
        assert c.stretch is not None and c.stretch[0] == 0 and c.stretch[1] == sel.index
        await pilot.press("w")  # choose an edge
        await pilot.press("s")
        await pilot.pause()
        assert len(app.assigns) == 1
        a = app.assigns[0]
        assert (a.contour, a.start, a.end) == c.stretch and a.element == key_a.edges[0][0]


class PreviewApp(App):
    def compose(self):
        yield GlyphLines(id="p")


async def test_preview_draws_the_glyphs():
    from helpers import FONTS

    from fontsession.engine.glyphs.outline import open_font, polygons

    f = open_font(FONTS / "lora-latin-400-normal.woff2")
    chars = "ABCabc012"
    glyphs = {ch: [p * 700 for p in polygons(f.outline(ch))] for ch in chars}
    metrics = {
        "units_per_em": 1000,
        "ascender": 900,
        "descender": -250,
        "advances": {ch: f.glyph_metrics(ch)[0] * 700 for ch in chars},
    }
    app = PreviewApp()
    async with app.run_test(size=(80, 10)) as pilot:
        p = app.query_one(GlyphLines)
        p.show(glyphs, metrics)
        await pilot.pause()
        lit = p.lit
        assert lit > 100
        cells = sum(p.get_pixel(x, y)[0] != " " for y in range(p.size.height) for x in range(p.size.width))
        assert cells > 30
        p.show({"A": glyphs["A"]}, metrics)  # fewer glyphs, fewer dots
        assert 0 < p.lit < lit
        p.show({}, metrics)
        assert p.lit == 0


class PanelsApp(App):
    def compose(self):
        yield KeyCharList(id="k")
        yield WeightsPanel(id="w")
        yield HistoryList(id="h")


async def test_panels_show_state_weights_and_history(key_a):
    from dataclasses import dataclass, field, replace

    @dataclass(frozen=True)
    class Rev:
        id: int
        message: str
        skin_weights: dict
        skeleton_weights: dict
        top_templates: list
        penalty: float | None
        parent: int | None = None
        key_chars: dict = field(default_factory=dict)

    bad = replace(key_a, char="g", state="needs correction", reason="the glyph has 1 counters, the model 2")
    revs = [
        Rev(1, "add A", {"lora-latin-400-normal": 1.0}, {"lora-latin-400-normal": 1.0}, ["lora-latin-400-normal"], 1.5),
        Rev(
            2,
            "add g",
            {"lora-latin-400-normal": 0.7, "roboto-latin-400-normal": 0.3},
            {"roboto-latin-400-normal": 1.0},
            ["lora-latin-400-normal"],
            2.25,
        ),
    ]
    app = PanelsApp()
    async with app.run_test(size=(60, 30)) as pilot:
        k, w, h = app.query_one(KeyCharList), app.query_one(WeightsPanel), app.query_one(HistoryList)
        k.show([key_a, bad], "g")
        w.show(revs[1])
        h.show(revs, 1)
        await pilot.pause()
        assert k.option_count == 2 and k.highlighted == 1
        assert "needs correction" in str(k.get_option_at_index(1).prompt)
        assert "1 counters" in str(k.get_option_at_index(1).prompt)
        # a capital form (the a of an all-caps face) says what it is used as
        k.show([replace(key_a, char="a", drawn_as="A")], "a")
        await pilot.pause()
        assert "used as A" in str(k.get_option_at_index(0).prompt)
        k.show([key_a, bad], "g")
        await pilot.pause()
        assert "used as" not in str(k.get_option_at_index(0).prompt)
        text = str(w.render())
        assert "lora 400" in text and "roboto 400" in text and "2.250" in text
        assert "0.70" in text and "0.30" in text
        assert h.option_count == 2
        assert HistoryList.revision_of(h.highlighted_option.id) == 1
        assert str(h.get_option_at_index(1).prompt).startswith("●")


def test_bar_lengths():
    assert bar(1.0, 10) == "█" * 10
    assert bar(0.0, 4) == "    "
    assert bar(0.5, 4).rstrip() == "██"
