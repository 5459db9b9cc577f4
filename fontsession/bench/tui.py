"""``fontsession bench tui``: the terminal app's two targets, driven headless with Pilot.

* **edit → preview**: from the key press (an arrow nudge) or the mouse
  release (a dragged skeleton vertex) of an edit to the preview showing the
  new revision's glyphs, in a session of 5 key characters (target ≤ 0.3 s);
* **open**: from starting the app on a session of 10 key characters to the
  first complete screen — key characters, canvas, weights, history and the
  preview drawn (target ≤ 1.5 s with a warm template cache).

The sessions are made once, through the Session API, in a temporary folder
from the bundled fonts; the template cache is the usual one (or --cache).
"""

from __future__ import annotations

import asyncio
import statistics
import tempfile
import time
from pathlib import Path

from ..engine.glyphs.catalog import load_catalog

#: key characters of the benchmark sessions: (template id, characters)
KEYS = (
    ("lora-latin-400-normal", "Ag"),
    ("roboto-latin-400-normal", "R"),
    ("roboto-slab-latin-400-normal", "Hn"),
    ("comic-neue-latin-400-normal", "ok"),
    ("abril-fatface-latin-400-normal", "eM"),
    ("nunito-latin-400-normal", "b"),
)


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


async def _open_time(path: Path, templates, cache) -> float:
    from ..tui.app import FontsessionApp
    from ..tui.preview import FontPreview

    t0 = time.perf_counter()
    app = FontsessionApp(path, templates=templates, cache=cache)
    async with app.run_test(size=(120, 40)) as pilot:
        await app.runner.wait_idle()
        await pilot.pause()
        preview = app.main.query_one(FontPreview)
        assert preview.revision is not None and preview.glyphs, "the preview is empty"
        return preview.shown_at - t0


async def _edit_times(path: Path, templates, cache, repeats: int) -> dict[str, list[float]]:
    from ..tui.app import FontsessionApp
    from ..tui.canvas import GlyphCanvas
    from ..tui.preview import FontPreview

    out = {"key": [], "mouse": []}
    app = FontsessionApp(path, templates=templates, cache=cache)
    async with app.run_test(size=(120, 40)) as pilot:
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


def run_bench(templates=None, cache=None, repeats: int = 5) -> dict:
    with tempfile.TemporaryDirectory(prefix="fontsession-bench-tui-") as tmp:
        tmp = Path(tmp)
        t = time.perf_counter()
        five = make_session(tmp / "five.fontsession", 5, templates, cache)
        ten = make_session(tmp / "ten.fontsession", 10, templates, cache)
        setup = time.perf_counter() - t
        opens = [asyncio.run(_open_time(ten, templates, cache)) for _ in range(3)]
        edits = asyncio.run(_edit_times(five, templates, cache, repeats))
    med = statistics.median
    return {
        "setup_seconds": round(setup, 2),
        "edit_key_to_preview": {
            "median": round(med(edits["key"]), 3),
            "max": round(max(edits["key"]), 3),
            "runs": len(edits["key"]),
            "key_chars": 5,
            "target": 0.3,
        },
        "edit_release_to_preview": {
            "median": round(med(edits["mouse"]), 3),
            "max": round(max(edits["mouse"]), 3),
            "runs": len(edits["mouse"]),
            "key_chars": 5,
            "target": 0.3,
        },
        "open_to_first_screen": {
            "median": round(med(opens), 3),
            "max": round(max(opens), 3),
            "runs": len(opens),
            "key_chars": 10,
            "target": 1.5,
        },
    }


def print_bench(rep: dict) -> None:
    for name, title in (
        ("edit_key_to_preview", "key press → preview (nudge)"),
        ("edit_release_to_preview", "mouse release → preview (drag)"),
        ("open_to_first_screen", "open → first complete screen"),
    ):
        r = rep[name]
        ok = "ok" if r["median"] <= r["target"] else "OVER"
        print(
            f"{title:34} median {r['median']:.3f} s, max {r['max']:.3f} s over {r['runs']} runs "
            f"({r['key_chars']} key chars; target ≤ {r['target']} s: {ok})"
        )
