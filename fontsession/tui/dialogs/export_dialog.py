"""Export (``e``): a format, a revision (the current one by default) and a path; or every revision into a folder."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from textual.widgets import Button, Checkbox, Input, Label, Select, Static

FORMATS = (
    ("OpenType (CFF) .otf", "otf"),
    ("TrueType .ttf", "ttf"),
    ("UFO source .ufo", "ufo"),
    ("PNG specimen .png", "png"),
    ("SVG specimen .svg", "svg"),
)


@dataclass(frozen=True)
class ExportRequest:
    fmt: str
    revision: int | None  # None with every_revision
    path: Path
    every_revision: bool = False


def default_path(session_path: str | Path, revision: int | None, fmt: str, every: bool = False) -> Path:
    p = Path(session_path)
    if every:
        return p.with_name(f"{p.stem}-revisions")
    return p.with_name(f"{p.stem}-rev-{revision or 0:04d}.{fmt}")


class ExportDialog(ModalScreen[ExportRequest | None]):
    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, session_path: str | Path, revision: int | None, revisions: list[int]):
        super().__init__()
        self.session_path = Path(session_path)
        self.revision = revision
        self.revisions = revisions
        self._auto_path = str(default_path(session_path, revision, "otf"))

    def compose(self) -> ComposeResult:
        with Vertical(id="dialog"):
            yield Label("Export", classes="dialog-title")
            with Horizontal(classes="row"):
                yield Label("format", classes="field")
                yield Select(FORMATS, value="otf", allow_blank=False, id="format", compact=True)
            with Horizontal(classes="row"):
                yield Label("revision", classes="field")
                yield Input(str(self.revision or ""), id="revision", type="integer", compact=True)
            with Horizontal(classes="row"):
                yield Label("path", classes="field")
                yield Input(self._auto_path, id="path", compact=True)
            yield Checkbox("every revision, into a folder (rev-0001.otf, …)", id="every", compact=True)
            yield Static("", id="error")
            with Horizontal(classes="buttons"):
                yield Button("Export", variant="primary", id="ok", compact=True)
                yield Button("Cancel", id="cancel", compact=True)

    def on_mount(self) -> None:
        self.query_one("#path", Input).focus()

    def _refresh_path(self) -> None:
        path = self.query_one("#path", Input)
        if path.value != self._auto_path:  # the user typed their own
            return
        fmt = self.query_one("#format", Select).value
        every = self.query_one("#every", Checkbox).value
        try:
            rev = int(self.query_one("#revision", Input).value or 0) or self.revision
        except ValueError:
            rev = self.revision
        self._auto_path = str(default_path(self.session_path, rev, fmt, every))
        path.value = self._auto_path
        self.query_one("#revision", Input).disabled = every

    @on(Select.Changed, "#format")
    @on(Checkbox.Changed, "#every")
    @on(Input.Changed, "#revision")
    def _changed(self) -> None:
        self._refresh_path()

    @on(Input.Submitted)
    @on(Button.Pressed, "#ok")
    def submit(self) -> None:
        fmt = self.query_one("#format", Select).value
        every = self.query_one("#every", Checkbox).value
        text = self.query_one("#path", Input).value.strip()
        error = None
        rev = None
        if not text:
            error = "Where to? Type a path."
        if not every:
            try:
                rev = int(self.query_one("#revision", Input).value)
            except ValueError:
                error = error or "Which revision? Type its number."
            if rev is not None and self.revisions and rev not in self.revisions:
                error = error or f"There is no revision {rev}."
        if error:
            self.query_one("#error", Static).update(error)
            return
        path = Path(text).expanduser()
        if not every and path.suffix.lower().lstrip(".") != fmt:
            path = path.with_suffix("." + fmt)
        self.dismiss(ExportRequest(fmt, rev, path, every))

    @on(Button.Pressed, "#cancel")
    def action_cancel(self) -> None:
        self.dismiss(None)
