"""Import key characters (``a``): a SPEC typed directly, or a file picked and the characters to take.

The cursor starts in the SPEC field, so ``FONTFILE:CHARS`` + Enter imports
(several SPECs separated by spaces; quote a path with spaces).  The file
part completes as it is typed (→ accepts).  ``Browse…`` opens a file picker
(fonts: TTF/OTF/WOFF/WOFF2/UFO; drawings: SVG); the characters field then
says which characters to take (for an SVG: the one character it draws).
The dialog dismisses with the list of SPECs; the session does the rest.

Opened for one character (``a`` in the glyph overview), it says so, the
characters field holds it, and a file typed alone in the SPEC field means
that character of it (``font.otf`` → ``font.otf:é``, ``drawing.svg`` →
``é=drawing.svg``).
"""

from __future__ import annotations

import shlex
from pathlib import Path

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from textual.widgets import Button, Input, Label, Static
from textual_fspicker import FileOpen, Filters

from fontsession.tui.dialogs.paths import DRAWING_SUFFIXES, FONT_SUFFIXES, SpecSuggester


def check_spec(spec: str) -> str | None:
    """Why ``spec`` cannot be imported as written (None: let the session try)."""
    if len(spec) >= 2 and spec[1] == "=":
        path = spec[2:]
        if not path:
            return f"{spec}: which SVG file? (CHAR=FILE.svg)"
    else:
        path, sep, chars = spec.rpartition(":")
        if not sep or not path:
            return f"{spec}: write FONTFILE:CHARS or CHAR=FILE.svg"
        if not chars:
            return f"{spec}: which characters? (FONTFILE:CHARS)"
    if not Path(path).expanduser().exists():
        return f"{path}: no such file"
    return None


class ImportDialog(ModalScreen[list[str] | None]):
    """Dismisses with the SPECs to import, or None."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, start: str | Path = ".", char: str | None = None):
        super().__init__()
        self.start = Path(start)
        self.picked: Path | None = None
        self.char = char  # opened for this one character

    def compose(self) -> ComposeResult:
        ch = self.char
        with Vertical(id="dialog"):
            yield Label(f"Import {ch} as a key character" if ch else "Import key characters", classes="dialog-title")
            if ch:
                yield Label(f"SPEC: a font file (its {ch}) or an SVG drawing of {ch}  (→ completes)", classes="hint")
            else:
                yield Label("SPEC: FONTFILE:CHARS or CHAR=FILE.svg  (→ completes the file name)", classes="hint")
            yield Input(
                placeholder=f"fonts/MyFont.otf:{ch}   or   {ch}=drawing.svg"
                if ch
                else "fonts/MyFont.otf:Rg   or   R=drawing.svg",
                id="spec",
                suggester=SpecSuggester(),
                compact=True,
            )
            yield Label("or pick a file and say which characters to take", classes="hint")
            with Horizontal(classes="row"):
                yield Button("Browse…", id="browse", compact=True)
                yield Input(ch or "", placeholder="characters, e.g. Rag", id="chars", compact=True)
            yield Static("", id="picked")
            yield Static("", id="error")
            with Horizontal(classes="buttons"):
                yield Button("Import", variant="primary", id="ok", compact=True)
                yield Button("Cancel", id="cancel", compact=True)

    def on_mount(self) -> None:
        self.query_one("#spec", Input).focus()

    @on(Button.Pressed, "#browse")
    def browse(self) -> None:
        filters = Filters(
            ("Fonts and drawings", lambda p: p.suffix.lower() in FONT_SUFFIXES + DRAWING_SUFFIXES),
            ("Fonts", lambda p: p.suffix.lower() in FONT_SUFFIXES),
            ("Drawings (SVG)", lambda p: p.suffix.lower() in DRAWING_SUFFIXES),
            ("Any", lambda _p: True),
        )
        self.app.push_screen(FileOpen(self.start, title="A font or a drawing", filters=filters), self._picked)

    def _picked(self, path: Path | None) -> None:
        if path is None:
            return
        self.picked = Path(path)
        kind = (
            "drawing: the character it draws"
            if self.picked.suffix.lower() == ".svg"
            else "font: the characters to take"
        )
        self.query_one("#picked", Static).update(f"{self.picked}  ({kind})")
        self.query_one("#chars", Input).focus()

    def specs(self) -> list[str]:
        text = self.query_one("#spec", Input).value.strip()
        if text:
            try:
                specs = shlex.split(text)
            except ValueError:
                specs = [text]
            return [self._for_char(s) for s in specs]
        chars = self.query_one("#chars", Input).value.strip()
        if self.picked is None or not chars:
            return []
        if self.picked.suffix.lower() == ".svg":
            return [f"{chars[0]}={self.picked}"]
        return [f"{self.picked}:{chars}"]

    def _for_char(self, spec: str) -> str:
        """A bare file name, in a dialog opened for one character: that character of it."""
        ch = self.char
        if not ch or (len(spec) >= 2 and spec[1] == "=") or ":" in spec:
            return spec
        return f"{ch}={spec}" if spec.lower().endswith(".svg") else f"{spec}:{ch}"

    @on(Input.Submitted)
    @on(Button.Pressed, "#ok")
    def submit(self) -> None:
        specs = self.specs()
        error = None if specs else "Type a SPEC, or pick a file and the characters to take."
        for spec in specs:
            error = error or check_spec(spec)
        if error:
            self.query_one("#error", Static).update(error)
            return
        self.dismiss(specs)

    @on(Button.Pressed, "#cancel")
    def action_cancel(self) -> None:
        self.dismiss(None)
