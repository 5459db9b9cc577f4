"""Shown while a session opens: the template cache may be built on the first run (a progress bar)."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.containers import Vertical
from textual.screen import Screen
from textual.widgets import Footer, Header, Label, ProgressBar


class LoadingScreen(Screen):
    def __init__(self, path: str):
        super().__init__()
        self.path = path

    def compose(self) -> ComposeResult:
        yield Header()
        with Vertical(id="loading"):
            yield Label(f"Opening {self.path}", id="loading-title")
            yield Label("", id="loading-message")
            yield ProgressBar(total=None, show_eta=False, id="loading-bar")
        yield Footer()

    def progress(self, done: int, total: int, message: str) -> None:
        self.query_one("#loading-bar", ProgressBar).update(total=max(total, 1), progress=done)
        text = message or "converting the template fonts (first run only)"
        self.query_one("#loading-message", Label).update(f"{text}  {done}/{total}")
