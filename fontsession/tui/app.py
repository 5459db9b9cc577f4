"""``fontsession tui [SESSION]``: the app shell — screens, the session worker, notifications.

With a path the session opens (or is created); without, the start screen
lists recent sessions.  Everything the app shows comes from the session
(through :class:`SessionRunner`); everything it changes, it changes through
the Session API — so quitting at any moment loses nothing.
"""

from __future__ import annotations

import contextlib
import inspect
import traceback
from pathlib import Path

from textual.app import App
from textual.binding import Binding

from fontsession.tui import recent
from fontsession.tui.commands import FontsessionCommands
from fontsession.tui.dialogs.help import HelpScreen
from fontsession.tui.follow import FileFollower
from fontsession.tui.runner import SessionRunner, describe_error
from fontsession.tui.screens.main import MainScreen
from fontsession.tui.screens.start import StartScreen


class FontsessionApp(App):
    CSS_PATH = "app.tcss"
    TITLE = "fontsession"
    COMMANDS = App.COMMANDS | {FontsessionCommands}
    BINDINGS = [
        Binding("question_mark", "help", "Help", id="app.help"),
        Binding("q", "quit", "Quit", id="app.quit"),
    ]

    def __init__(
        self, path: str | Path | None = None, *, templates: str | Path | None = None, cache: str | Path | None = None
    ):
        super().__init__()
        self.path = Path(path) if path is not None else None
        self.templates = templates
        self.cache = cache
        self.runner = SessionRunner(self)
        self.follower = FileFollower(self)
        self.main: MainScreen | None = None

    def on_mount(self) -> None:
        self.runner.start()
        if self.path is not None:
            self.open_session(self.path, first=True)
        else:
            self.push_screen(StartScreen())

    # -- opening ------------------------------------------------------------------------

    def open_session(self, path: Path, first: bool = False) -> None:
        path = Path(path)
        self.path = path
        # the main screen at once (it says "opening…"); the session's state follows
        self.main = MainScreen(opening=str(path))
        if first:
            self.push_screen(self.main)
        else:
            self.switch_screen(self.main)
        runner, templates, cache = self.runner, self.templates, self.cache

        def opener(_s):
            from fontsession.session import Session

            if runner.session is not None:
                runner.session.close()
                runner.session = None
            if path.exists():
                runner.session = Session.open(path, cache=cache, progress=runner.progress)
            else:
                runner.session = Session.create(path, templates=templates, cache=cache, progress=runner.progress)
            runner.reopen = lambda: Session.open(path, cache=cache, progress=runner.progress)
            return str(path)

        def load_templates(_s):
            # right after the first screen, not before it: reading a session needs no
            # templates, an edit does; the first run builds the cache (a progress bar)
            getattr(runner.session, "templates", None)

        def opened(_result):
            recent.remember(path)

        self.runner.submit(f"open {path.name}", opener, view="now", then=opened, cancellable=False)
        self.runner.submit("load the template database", load_templates, view=False, cancellable=False)

    def on_start_screen_chosen(self, message: StartScreen.Chosen) -> None:
        self.open_session(message.path)

    # -- the worker's messages ------------------------------------------------------------

    def on_session_runner_busy(self, message: SessionRunner.Busy) -> None:
        if self.main is not None and self.screen is self.main:
            self.main.busy(message.label)

    def on_session_runner_progress(self, message: SessionRunner.Progress) -> None:
        if isinstance(self.screen, MainScreen):
            self.screen.progress(message.done, message.total, message.message)

    async def on_session_runner_done(self, message: SessionRunner.Done) -> None:
        try:
            # the screen shows the new state first; then the job's own follow-up runs
            # (which may be what brings the main screen up: then the state follows it)
            applied = self._apply(message.view)
            if message.then is not None:
                out = message.then(message.result)
                if inspect.isawaitable(out):
                    await out
            if not applied:
                self._apply(message.view)
        except Exception as exc:  # a drawing problem is a notification, not a crash
            self.log.error(traceback.format_exc())
            self.notify(describe_error(exc), title=f"could not show {message.label}", severity="error")
        finally:
            self.runner.finished()
            self._show_idle()

    def _show_idle(self) -> None:
        """The title stops saying "working" once no job is left: a job that shows nothing (the
        template database loaded in the background) would otherwise leave its label there."""
        if not self.runner.busy and self.main is not None and self.main.is_attached:
            self.main.busy(None)

    def _apply(self, view) -> bool:
        if view is not None and self.main is not None and self.main.is_attached:
            self.main.apply(view)
            return True
        return False

    def on_session_runner_failed(self, message: SessionRunner.Failed) -> None:
        try:
            self.notify(message.error, title=f"could not {message.label}", severity="error", timeout=10)
            if self.main is not None and self.main.view is None and message.label.startswith("open "):
                self.main = None  # the session did not open: back to the start screen
                self.switch_screen(StartScreen())
            elif message.view is not None and self.main is not None and self.main.is_attached:
                self.main.apply(message.view)
            elif self.main is not None and self.main.is_attached:
                self.main.busy(None)
        finally:
            self.runner.finished()
            self._show_idle()

    def on_session_runner_cancelled(self, message: SessionRunner.Cancelled) -> None:
        try:
            if message.note:
                self.notify(f"{message.label}: {message.note}", title="cancelled", severity="warning", timeout=10)
            else:
                self.notify(f"{message.label} — the session is as it was", title="cancelled")
            if message.view is not None and self.main is not None and self.main.is_attached:
                self.main.apply(message.view)
            elif self.main is not None and self.main.is_attached:
                self.main.busy(None)
        finally:
            self.runner.finished()
            self._show_idle()

    # -- the key characters' files, saved by another application ------------------------------

    def on_file_follower_saved(self, message: FileFollower.Saved) -> None:
        if self.main is not None and self.main.is_attached:
            self.main.source_saved(message.saved)

    def on_file_follower_failed(self, message: FileFollower.Failed) -> None:
        self.notify(message.error, title="saved files are not followed", severity="error", timeout=10)

    def on_unmount(self) -> None:
        self.follower.stop()

    # -- app actions --------------------------------------------------------------------

    def action_help(self) -> None:
        if not isinstance(self.screen, HelpScreen):
            self.push_screen(HelpScreen())

    async def action_quit(self) -> None:
        """Let the queued Session calls finish (each is one saved revision), close, exit."""
        if self.runner.busy:
            self.notify("finishing the running change before quitting…")
        self.follower.stop()
        self.runner.stop()
        worker = self.runner.worker
        if worker is not None:
            with contextlib.suppress(Exception):  # a failed worker has nothing left to finish
                await worker.wait()
        self.exit()


def run(path: str | None = None, templates: str | None = None, cache: str | None = None) -> int:
    FontsessionApp(path, templates=templates, cache=cache).run()
    return 0
