"""Compare revisions (``c``): two revisions' previews one above the other.

Above, the current revision; below, the chosen one (the row highlighted in
the history when the view opened, else the current one's parent), each
titled with its number and message and set in the same sample text, at one
size (no waterfall: it might fit below one revision's words and not below
the other's, and the two would no longer be set alike).
``↑``/``↓`` choose a newer or an older revision below; ``o`` (or Enter)
checks the chosen one out — it goes on top, and the one that was current
takes its place below, so pressing it again goes back.  Escape returns.

Nothing here changes the session but the checkout: the glyphs of the
revision below are read by the session worker (once a revision: kept while
the view is open).
"""

from __future__ import annotations

from dataclasses import dataclass

from textual.app import ComposeResult
from textual.binding import Binding
from textual.screen import Screen
from textual.widgets import Footer, Header

from fontsession.tui.panels import short_message
from fontsession.tui.preview import FontPreview


@dataclass(frozen=True)
class Shown:
    """One revision as the compare view draws it."""

    revision: int
    message: str
    glyphs: dict
    metrics: dict


class CompareScreen(Screen):
    """The current revision above, the chosen one below."""

    BINDINGS = [
        Binding("escape,c", "app.pop_screen", "Back", id="compare.back"),
        Binding("o,enter", "checkout", "Check it out", id="compare.checkout"),
        Binding("up", "step(1)", "Newer", id="compare.newer"),
        Binding("down", "step(-1)", "Older", id="compare.older"),
        Binding("question_mark", "app.help", "Help", show=False),
        Binding("q", "app.quit", "Quit", show=False),
    ]

    def __init__(self, current: Shown, chosen: int, messages: dict[int, str], sample_text: str | None = None):
        super().__init__()
        self.current = current
        self.chosen: int = chosen
        self.messages = messages  # revision -> message, every revision of the session
        self.sample_text = sample_text
        self._read: dict[int, Shown] = {current.revision: current}

    def compose(self) -> ComposeResult:
        yield Header()
        # set alike, one line size: a waterfall can fit below one revision's words and not the other's
        yield FontPreview(id="compare-current", label="current", waterfall=False)
        yield FontPreview(id="compare-chosen", label="chosen", waterfall=False)
        yield Footer()

    def on_mount(self) -> None:
        self.title = "compare revisions"
        for p in self.query(FontPreview):
            p.sample_text = self.sample_text
        self._show(self.query_one("#compare-current", FontPreview), self.current, "")
        self._choose(self.chosen)

    @property
    def shown(self) -> int | None:
        """The revision drawn below (None while it is being read)."""
        return self.query_one("#compare-chosen", FontPreview).revision

    def _show(self, preview: FontPreview, data: Shown | None, note: str) -> None:
        if data is None:
            preview.show(None, {}, {}, note=note)
        else:
            msg = short_message(data.message or "")
            preview.show(data.revision, data.glyphs, data.metrics, note=f"{msg}{note}")

    def _subtitle(self) -> None:
        self.sub_title = f"revision {self.current.revision} above, {self.chosen} below · o checks {self.chosen} out"

    def _choose(self, n: int) -> None:
        """Show revision ``n`` below (read by the worker the first time)."""
        self.chosen = n
        self._subtitle()
        below = self.query_one("#compare-chosen", FontPreview)
        if n in self._read:
            self._show(below, self._read[n], "")
            return
        below.show(None, {}, {}, note=f"reading revision {n}…")
        message = self.messages.get(n, "")

        def read(s, n=n):
            return Shown(n, message, s.glyphs(n), s.font_metrics(n))

        def got(data: Shown):
            self._read[data.revision] = data
            if self.chosen == data.revision and self.is_attached:
                self._show(below, data, "")

        self.app.runner.submit(f"preview revision {n}", read, view=False, then=got)

    def action_step(self, step: int) -> None:
        """A newer (``step`` > 0) or an older revision below, never the current one."""
        ids = sorted(i for i in self.messages if i != self.current.revision)
        if not ids:
            return
        if self.chosen in ids:
            i = ids.index(self.chosen) + step
        else:
            i = next((j for j, r in enumerate(ids) if r > self.chosen), len(ids)) - (step < 0)
        self._choose(ids[max(0, min(i, len(ids) - 1))])

    def action_checkout(self) -> None:
        """Check out the revision below: it goes on top, the one that was current below."""
        n = self.chosen
        if n == self.current.revision or n not in self._read:
            return
        before = self.current

        def done(_rev):
            self.current = self._read[n]
            if self.is_attached:
                self._show(self.query_one("#compare-current", FontPreview), self.current, "")
                self._choose(before.revision)
            self.notify(f"revision {n} checked out (o again: back to {before.revision})")

        self.app.runner.submit(f"check out {n}", lambda s: s.checkout(n), then=done)
