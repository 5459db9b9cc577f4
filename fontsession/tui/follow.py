"""Following the key characters' files while the app is open (issue 21).

A :class:`~fontsession.session.watch.SourceWatcher` runs on a thread of its
own and posts a :class:`FileFollower.Saved` message to the app for each file
saved; the app then re-imports it through the session worker (automatically)
or says so and waits for ``r`` (the session's ``watch`` setting).  The
watcher reads no session: the main screen hands it the current revision's
sources each time it shows a new state.

A plain daemon thread rather than a Textual worker: it runs as long as the
app, and the app's tests wait for every worker but the session's to finish.
"""

from __future__ import annotations

import threading
import traceback
from dataclasses import dataclass

from textual.message import Message

from fontsession.session.watch import Saved, SourceWatcher


class FileFollower:
    """Owns the watcher thread of one app; :meth:`follow` (UI thread) says what to follow."""

    @dataclass
    class Saved(Message):
        saved: Saved

    @dataclass
    class Failed(Message):
        error: str

    def __init__(self, app):
        self.app = app
        self.watcher = SourceWatcher()
        self._thread: threading.Thread | None = None
        self._session: str | None = None

    def follow(self, session_path: str, sources) -> None:
        """Follow ``sources`` from now on.  For a session just opened, a file saved while the app
        was not looking (it differs from what its key character was read from) is reported too."""
        first = session_path != self._session
        self._session = session_path
        self.watcher.follow(sources, catch_up=first)
        if self._thread is None and not self.watcher.stop.is_set():
            self._thread = threading.Thread(target=self._run, name="fontsession-follow", daemon=True)
            self._thread.start()

    def stop(self) -> None:
        self.watcher.stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=2.0)

    def _run(self) -> None:
        try:
            for batch in self.watcher.batches():
                for saved in batch.saved:
                    self._post(self.Saved(saved))
        except Exception as exc:  # the app goes on without following; it says so once
            if self.watcher.stop.is_set():  # the app is closing: nobody to tell
                return
            self.app.log.error(traceback.format_exc())
            self._post(self.Failed(f"{type(exc).__name__}: {exc}"))

    def _post(self, message) -> None:
        try:
            self.app.post_message(message)
        except RuntimeError:  # the app's event loop closed under us (it is quitting): drop it
            self.watcher.stop.set()
