"""The command palette (``ctrl+p``): every action of the app, by name, with its key."""

from __future__ import annotations

from functools import partial

from textual.command import DiscoveryHit, Hit, Hits, Provider

from fontsession.tui.sample import PRESETS

#: (title, help, action on the main screen, key)
COMMANDS = (
    ("Import key characters", "a font's characters (FONTFILE:CHARS) or a drawing (CHAR=FILE.svg)", "import", "a"),
    ("Export", "a revision as OTF, TTF, UFO, PNG or SVG, or every revision into a folder", "export", "e"),
    (
        "Cancel the running job",
        "stop an import or re-estimation that takes long; the session stays as it was",
        "cancel",
        "escape",
    ),
    ("Undo", "go back one revision", "undo", "ctrl+z"),
    ("Redo", "go forward one revision", "redo", "ctrl+y"),
    ("Transform key character", "scale, slant, stroke weight", "transform", "t"),
    ("Remove key character", "take the key character on the canvas out of the font", "remove", "delete"),
    ("Preview full screen", "show the generated font large (again: back)", "zoom_preview", "z"),
    (
        "Glyph overview",
        "every glyph of the revision: how each was made, its templates; import one as a key character",
        "glyph_overview",
        "g",
    ),
    (
        "Compare revisions",
        "the current revision's preview above the one highlighted in the history; o checks it out",
        "compare",
        "c",
    ),
    ("Sample text", "type the words the preview sets (↑↓: the presets)", "sample_text", "p"),
    (
        "Re-import saved files",
        "read again the key characters whose files were saved in another application",
        "reimport",
        "r",
    ),
    (
        "Follow saved files: automatically or on r",
        "whether a key character's file saved elsewhere is re-imported at once or when you press r",
        "toggle_watch_mode",
        "R",
    ),
    ("Next skeleton vertex", "select the next vertex on the canvas", "focus_canvas_then('cycle(1)')", "tab"),
    ("Next skeleton edge", "choose the next edge on the canvas", "focus_canvas_then('cycle_edge')", "w"),
    (
        "Assign stretch",
        "give the selected stretch of outline to the chosen vertex or edge",
        "focus_canvas_then('assign')",
        "s",
    ),
    *(
        (f"Sample text: {name}", (text or "the alphabet, the figures and a pangram")[:60], f"sample_preset({i})", "p")
        for i, (name, text) in enumerate(PRESETS)
    ),
    ("Help", "the keys and the mouse", "app.help", "?"),
    ("Quit", "the session is saved as you go", "app.quit", "q"),
)


class FontsessionCommands(Provider):
    """Feeds the palette with :data:`COMMANDS` when the main screen is showing."""

    def _available(self):
        screen = self.screen
        for title, help_text, action, key in COMMANDS:
            if action.startswith("app.") or hasattr(screen, "action_" + action.split("(")[0]):
                yield title, f"{help_text}  [{key}]", action

    async def _run(self, action: str) -> None:
        await self.screen.run_action(action)

    async def discover(self) -> Hits:
        for title, help_text, action in self._available():
            yield DiscoveryHit(title, partial(self._run, action), help=help_text)

    async def search(self, query: str) -> Hits:
        matcher = self.matcher(query)
        for title, help_text, action in self._available():
            score = matcher.match(title)
            if score > 0:
                yield Hit(score, matcher.highlight(title), partial(self._run, action), text=title, help=help_text)
