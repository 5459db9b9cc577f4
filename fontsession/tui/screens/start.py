"""The start screen (``fontsession tui`` without a path): recent sessions, most recent first, and "new"."""

from __future__ import annotations

from pathlib import Path

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.message import Message
from textual.screen import Screen
from textual.widgets import Button, Footer, Header, Input, Label, OptionList
from textual.widgets.option_list import Option

from fontsession.tui import recent


class StartScreen(Screen):
    BINDINGS = [Binding("n", "new", "New session", id="start.new"), Binding("q", "app.quit", "Quit")]

    class Chosen(Message):
        def __init__(self, path: Path):
            super().__init__()
            self.path = path

    def compose(self) -> ComposeResult:
        yield Header()
        with Vertical(id="start"):
            yield Label("Recent sessions", classes="dialog-title")
            yield OptionList(id="recent")
            yield Label("New session (a file that does not exist yet) or any session file:", classes="hint")
            with Horizontal(classes="row"):
                yield Input(str(Path.cwd() / "untitled.fontsession"), id="new-path", compact=True)
                yield Button("Open / create", variant="primary", id="create", compact=True)
        yield Footer()

    def on_mount(self) -> None:
        paths = recent.load()
        lst = self.query_one("#recent", OptionList)
        for p in paths:
            lst.add_option(Option(p, id=p))
        if not paths:
            lst.add_option(Option("(none yet)", id="", disabled=True))
            self.query_one("#new-path", Input).focus()
        else:
            lst.focus()

    @on(OptionList.OptionSelected, "#recent")
    def _recent(self, event: OptionList.OptionSelected) -> None:
        if event.option.id:
            self.post_message(self.Chosen(Path(event.option.id)))

    @on(Input.Submitted, "#new-path")
    @on(Button.Pressed, "#create")
    def _create(self) -> None:
        text = self.query_one("#new-path", Input).value.strip()
        if not text:
            self.notify("Type the path of the session file.", severity="warning")
            return
        self.post_message(self.Chosen(Path(text).expanduser()))

    def action_new(self) -> None:
        box = self.query_one("#new-path", Input)
        box.focus()
        box.action_end()
