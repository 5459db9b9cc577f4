"""Transform the selected key character (``t``): scale, slant, stroke weight — one revision."""

from __future__ import annotations

from dataclasses import dataclass

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from textual.widgets import Button, Input, Label, Static


@dataclass(frozen=True)
class TransformRequest:
    scale: tuple[float, float]
    slant: float
    weight: float


class TransformDialog(ModalScreen[TransformRequest | None]):
    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, char: str):
        super().__init__()
        self.char = char

    def compose(self) -> ComposeResult:
        with Vertical(id="dialog"):
            yield Label(f"Transform {self.char}", classes="dialog-title")
            for label, wid, value, hint in (
                ("scale x", "sx", "1.0", "× width"),
                ("scale y", "sy", "1.0", "× height"),
                ("slant", "slant", "0", "degrees, positive leans right"),
                ("weight", "weight", "0", "font units added to each stroke side"),
            ):
                with Horizontal(classes="row"):
                    yield Label(label, classes="field")
                    yield Input(value, id=wid, type="number", compact=True)
                    yield Label(hint, classes="hint")
            yield Static("", id="error")
            with Horizontal(classes="buttons"):
                yield Button("Apply", variant="primary", id="ok", compact=True)
                yield Button("Cancel", id="cancel", compact=True)

    def on_mount(self) -> None:
        self.query_one("#sx", Input).focus()

    @on(Input.Submitted)
    @on(Button.Pressed, "#ok")
    def submit(self) -> None:
        try:
            vals = {w: float(self.query_one(f"#{w}", Input).value or 0) for w in ("sx", "sy", "slant", "weight")}
        except ValueError:
            self.query_one("#error", Static).update("Numbers only.")
            return
        if vals["sx"] <= 0 or vals["sy"] <= 0:
            self.query_one("#error", Static).update("A scale must be positive.")
            return
        req = TransformRequest((vals["sx"], vals["sy"]), vals["slant"], vals["weight"])
        if req == TransformRequest((1.0, 1.0), 0.0, 0.0):
            self.query_one("#error", Static).update("Nothing to do: change a value.")
            return
        self.dismiss(req)

    @on(Button.Pressed, "#cancel")
    def action_cancel(self) -> None:
        self.dismiss(None)
