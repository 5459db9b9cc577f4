"""``fontsession bench tui``: the terminal app's targets, driven headless with Pilot at 120×40.

* **edit → preview**: from the key press (an arrow nudge) or the mouse
  release (a dragged skeleton vertex) of an edit to the preview showing the
  new revision's glyphs, in a session of 5 key characters.  Target: no
  slower than on 2026-12-21, when ``docs/benchmarks.md`` gives 2.0–2.2 s
  median (the 0.3 s of issue 20 has been out of reach since synthesis
  carries the stroke thickness);
* **overview**: from pressing ``g`` to the first frame of the "N glyphs"
  screen with every tile drawn, each time on a revision just made (an
  arrow nudge before it), so nothing of the revision is read or drawn yet
  (issue 21: ≤ 0.5 s for the font's 200-odd glyphs);
* **sample text**: from a key typed in the sample-text input (``p``), and
  from ``↓`` stepping to the next preset, to the first frame with the
  preview redrawn in the new text (issue 21: ≤ 0.1 s) — in braille dots,
  the drawing of a terminal without pictures, and as the Sixel picture a
  graphics terminal gets (the whole frame rendered to its bytes);
* **open**: from starting the app on a session of 10 key characters to the
  first complete screen — key characters, canvas, weights, history and the
  preview drawn (≤ 1.5 s with a warm template cache).

A "frame" is what the app would write to the terminal: headless, Textual
still composes every update, and the benchmark renders it to the
terminal's bytes (:class:`Frames`) and notes the time.  A target is met
when the median is within it (the report gives the maximum too).

The sessions are made once, through the Session API, in a temporary folder
from the bundled fonts; the template cache is the usual one (or --cache).
"""

from __future__ import annotations

import asyncio
import os
import statistics
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

from ..engine.glyphs.catalog import load_catalog
from ..errors import FontsessionError

#: key characters of the benchmark sessions: (template id, characters)
KEYS = (
    ("lora-latin-400-normal", "Ag"),
    ("roboto-latin-400-normal", "R"),
    ("roboto-slab-latin-400-normal", "Hn"),
    ("comic-neue-latin-400-normal", "ok"),
    ("abril-fatface-latin-400-normal", "eM"),
    ("nunito-latin-400-normal", "b"),
)

#: the targets (seconds, upper bounds on the median)
TARGETS = {"edit": 2.2, "overview": 0.5, "sample_text": 0.1, "open": 1.5}
#: what the sample-text runs type, one key at a time
TYPED = "Hamburgefonstiv"
#: how long a frame may take to come before the benchmark gives up (seconds)
DEADLINE = 30.0
SIZE = (120, 40)


class BenchStalled(FontsessionError):
    """The app never showed what the benchmark waited for."""


def verdict(figure: dict) -> str:
    """``met`` or ``NOT met``: the figure's median (to the millisecond, as printed) within its target."""
    met = figure.get("met", figure["median"] <= figure["target"])
    return "met" if met else "NOT met"


def _specs(templates: Path | None, count: int) -> list[str]:
    fonts = {f.id: f.path for f in load_catalog(templates)}
    specs, n = [], 0
    for tid, chars in KEYS:
        path = fonts.get(tid) or next(iter(fonts.values()))
        for ch in chars:
            if n < count:
                specs.append(f"{path}:{ch}")
                n += 1
    return specs


def make_session(path: Path, count: int, templates=None, cache=None) -> Path:
    from ..session import Session

    with Session.create(path, templates=templates, cache=cache) as s:
        specs = _specs(Path(templates) if templates else None, count)
        s.add(specs[:1])
        for spec in specs[1:]:
            s.add([spec])
    return path


class Frames:
    """The time of every frame ``app`` composes, and the screen it shows.

    Headless, Textual composes each update as it would for a terminal and
    then writes nothing; here each one is also rendered to the bytes a
    terminal would get (a Sixel picture's included), so a frame's time is
    when it could have been written."""

    def __init__(self, app):
        self.app = app
        self.seen: list[tuple[float, object]] = []
        display = app._display

        def hook(screen, renderable):
            if renderable is not None:
                render = getattr(renderable, "render_segments", None)
                if render is not None:
                    render(app.console)
                self.seen.append((time.perf_counter(), screen))
            return display(screen, renderable)

        app._display = hook

    def after(self, t: float, screen=None) -> float | None:
        """The time of the first frame at or after ``t`` (of ``screen``, if given)."""
        return next((f for f, s in self.seen if f >= t and (screen is None or s is screen)), None)

    async def wait(self, pilot, ready, what: str) -> float:
        """Until ``ready()`` gives a time and a frame follows it: that frame's time."""
        end = time.perf_counter() + DEADLINE
        while time.perf_counter() < end:
            t = ready()
            if t is not None:
                f = self.after(t, self.app.screen)
                if f is not None:
                    return f
            await pilot.pause(0.001)
        raise BenchStalled(f"bench tui: the app never showed {what} (waited {DEADLINE:.0f} s)")


@contextmanager
def _preview_mode(mode: str):
    """``FONTSESSION_PREVIEW=mode`` while the app is made and runs ("": as the terminal says)."""
    before = os.environ.get("FONTSESSION_PREVIEW")
    os.environ["FONTSESSION_PREVIEW"] = mode
    try:
        yield
    finally:
        if before is None:
            os.environ.pop("FONTSESSION_PREVIEW", None)
        else:
            os.environ["FONTSESSION_PREVIEW"] = before


async def _open_time(path: Path, templates, cache) -> float:
    from ..tui.app import FontsessionApp
    from ..tui.preview import FontPreview

    t0 = time.perf_counter()
    app = FontsessionApp(path, templates=templates, cache=cache)
    async with app.run_test(size=SIZE) as pilot:
        await app.runner.wait_idle()
        await pilot.pause()
        preview = app.main.query_one(FontPreview)
        assert preview.revision is not None and preview.glyphs, "the preview is empty"
        return preview.shown_at - t0


async def _nudge(pilot, step: int) -> None:
    """An arrow nudge of the selected vertex: a new revision, waited for."""
    app = pilot.app
    before = app.main.view.current
    await pilot.press("right" if step % 2 == 0 else "left")
    await app.runner.wait_idle()
    await pilot.pause()
    if app.main.view.current == before:
        raise BenchStalled("bench tui: a nudge made no revision")


async def _edit_times(path: Path, templates, cache, repeats: int) -> dict[str, list[float]]:
    from ..tui.app import FontsessionApp
    from ..tui.canvas import GlyphCanvas
    from ..tui.preview import FontPreview

    out = {"key": [], "mouse": []}
    app = FontsessionApp(path, templates=templates, cache=cache)
    async with app.run_test(size=SIZE) as pilot:
        await app.runner.wait_idle()
        await pilot.pause()
        main = app.main
        canvas = main.query_one(GlyphCanvas)
        preview = main.query_one(FontPreview)
        canvas.focus()
        await pilot.press("tab")
        for i in range(repeats):
            before = main.view.current
            t0 = time.perf_counter()
            await pilot.press("right" if i % 2 == 0 else "left")
            await app.runner.wait_idle()
            await pilot.pause()
            assert preview.revision != before
            out["key"].append(preview.shown_at - t0)
        for i in range(repeats):
            sel = canvas.selection
            p = canvas._view.to_dots(canvas.key_char.vertices[sel.name])
            sx, sy = canvas._view.dot_size
            x, y = int(p[0] // sx), int(p[1] // sy)
            before = main.view.current
            await pilot.mouse_down(canvas, offset=(x, y))
            await pilot.hover(canvas, offset=(x + (2 if i % 2 == 0 else -2), y))
            t0 = time.perf_counter()
            await pilot.mouse_up(canvas, offset=(x + (2 if i % 2 == 0 else -2), y))
            await app.runner.wait_idle()
            await pilot.pause()
            assert preview.revision != before
            out["mouse"].append(preview.shown_at - t0)
        await pilot.press("q")
    return out


async def _overview_times(path: Path, templates, cache, repeats: int) -> tuple[list[float], int]:
    """``g`` → the overview's first frame with its tiles drawn, each on a revision just made."""
    from ..tui.app import FontsessionApp
    from ..tui.canvas import GlyphCanvas
    from ..tui.screens.overview import GlyphGrid, OverviewScreen

    times, glyphs = [], 0
    app = FontsessionApp(path, templates=templates, cache=cache)
    frames = Frames(app)
    async with app.run_test(size=SIZE) as pilot:
        await app.runner.wait_idle()
        await pilot.pause()
        app.main.query_one(GlyphCanvas).focus()
        await pilot.press("tab")
        for i in range(repeats):
            await _nudge(pilot, i)
            t0 = time.perf_counter()
            await pilot.press("g")

            def drawn(t0=t0):
                screen = app.screen
                if not isinstance(screen, OverviewScreen):
                    return None
                grid = screen.query_one(GlyphGrid)
                return grid.drawn_at if grid.drawn_at >= t0 else None

            times.append(await frames.wait(pilot, drawn, "the glyph overview") - t0)
            glyphs = len(app.screen.data.chars)
            await pilot.press("escape")
            await pilot.pause()
        await pilot.press("q")
    return times, glyphs


async def _sample_times(path: Path, templates, cache, mode: str) -> dict[str, list[float]]:
    """Each key of :data:`TYPED`, then ``↓`` through every preset → the preview's next frame."""
    from ..tui.app import FontsessionApp
    from ..tui.preview import FontPreview
    from ..tui.sample import PRESETS

    out = {"typed": [], "preset": []}
    with _preview_mode(mode):
        app = FontsessionApp(path, templates=templates, cache=cache)
        frames = Frames(app)
        async with app.run_test(size=SIZE) as pilot:
            await app.runner.wait_idle()
            await pilot.pause()
            preview = app.main.query_one(FontPreview)
            if preview.mode != mode:
                raise BenchStalled(f"bench tui: the preview drew {preview.mode}, not {mode}")
            await pilot.press("p")
            await pilot.pause()
            keys = [("typed", ch) for ch in TYPED] + [("preset", "down")] * len(PRESETS)
            for kind, key in keys:
                t0 = time.perf_counter()
                await pilot.press(key)
                shown = await frames.wait(
                    pilot, lambda t0=t0: preview.shown_at if preview.shown_at >= t0 else None, "the sample text"
                )
                out[kind].append(shown - t0)
            await pilot.press("escape")
            await pilot.pause()
            await pilot.press("q")
    return out


def _figure(times: list[float], target: float, **about) -> dict:
    med = round(statistics.median(times), 3)  # judged as printed: to the millisecond
    return {
        "median": med,
        "max": round(max(times), 3),
        "runs": len(times),
        **about,
        "target": target,
        "met": med <= target,
    }


def run_bench(templates=None, cache=None, repeats: int = 5) -> dict:
    with tempfile.TemporaryDirectory(prefix="fontsession-bench-tui-") as tmp:
        tmp = Path(tmp)
        t = time.perf_counter()
        five = make_session(tmp / "five.fontsession", 5, templates, cache)
        ten = make_session(tmp / "ten.fontsession", 10, templates, cache)
        setup = time.perf_counter() - t
        opens = [asyncio.run(_open_time(ten, templates, cache)) for _ in range(3)]
        edits = asyncio.run(_edit_times(five, templates, cache, repeats))
        overview, glyphs = asyncio.run(_overview_times(ten, templates, cache, repeats))
        braille = asyncio.run(_sample_times(five, templates, cache, "braille"))
        pictures = asyncio.run(_sample_times(five, templates, cache, "sixel"))
    edit = TARGETS["edit"]
    sample = TARGETS["sample_text"]
    return {
        "setup_seconds": round(setup, 2),
        "size": f"{SIZE[0]}x{SIZE[1]}",
        "edit_key_to_preview": _figure(edits["key"], edit, key_chars=5),
        "edit_release_to_preview": _figure(edits["mouse"], edit, key_chars=5),
        "overview_open": _figure(overview, TARGETS["overview"], key_chars=10, glyphs=glyphs),
        "sample_text_key_braille": _figure(braille["typed"], sample, key_chars=5),
        "sample_text_preset_braille": _figure(braille["preset"], sample, key_chars=5),
        "sample_text_key_sixel": _figure(pictures["typed"], sample, key_chars=5),
        "sample_text_preset_sixel": _figure(pictures["preset"], sample, key_chars=5),
        "open_to_first_screen": _figure(opens, TARGETS["open"], key_chars=10),
    }


#: report key → what its line says
LINES = (
    ("edit_key_to_preview", "key press → preview (nudge)"),
    ("edit_release_to_preview", "mouse release → preview (drag)"),
    ("overview_open", "g → glyph overview drawn"),
    ("sample_text_key_braille", "sample text: a key → preview (braille)"),
    ("sample_text_preset_braille", "sample text: ↓ preset → preview (braille)"),
    ("sample_text_key_sixel", "sample text: a key → preview (Sixel)"),
    ("sample_text_preset_sixel", "sample text: ↓ preset → preview (Sixel)"),
    ("open_to_first_screen", "open → first complete screen"),
)


def print_bench(rep: dict) -> None:
    print(f"the app headless at {rep.get('size', '120x40')}; a target is met when the median is within it")
    for name, title in LINES:
        r = rep.get(name)
        if r is None:
            continue
        about = f"{r['key_chars']} key chars"
        if "glyphs" in r:
            about += f", {r['glyphs']} glyphs"
        what = "runs" if not name.startswith("sample_text_key") else "keys"
        print(
            f"{title:42} median {r['median']:.3f} s, max {r['max']:.3f} s over {r['runs']} {what} "
            f"({about}); target ≤ {r['target']} s: {verdict(r)}"
        )
