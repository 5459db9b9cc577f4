"""The one thread that talks to the Session.

A Session is used from one thread at a time (SESSION_API.md), and every
call may take a while (conversion, estimation, export), so the app owns no
Session itself: a single long-lived Textual thread worker does, and takes
jobs from a queue in the order they were made.  A second edit made while
the first is still being estimated waits its turn — it is never lost — and
only the last job of a burst reads the session back for the screen (the
reads in between would be stale at once).

Results come back as messages (:class:`SessionRunner.Done`, ``Failed``,
``Progress``, ``Busy``) posted to the app and handled on the UI thread.  A
failure is a message with one readable line, never a traceback.
"""

from __future__ import annotations

import asyncio
import queue
import time
import traceback
from dataclasses import dataclass, field
from typing import Any, Callable

from textual.message import Message

from fontsession.errors import FontsessionError


@dataclass(frozen=True)
class SessionView:
    """Everything the main screen shows, read from the session in one go."""

    path: str
    current: int | None
    revision: Any  # Revision | None
    revisions: list
    key_chars: list
    glyphs: dict
    metrics: dict
    can_undo: bool
    can_redo: bool
    warnings: list = field(default_factory=list)


def read_view(s) -> SessionView:
    cur = s.current
    return SessionView(
        path=str(s.path), current=cur,
        revision=s.revision() if cur is not None else None,
        revisions=list(s.revisions()),
        key_chars=list(s.key_chars()) if cur is not None else [],
        glyphs=s.glyphs() if cur is not None else {},
        metrics=s.font_metrics() if cur is not None else {},
        can_undo=bool(s.can_undo), can_redo=bool(s.can_redo),
        warnings=list(getattr(s, "warnings", []) or []),
    )


def describe_error(exc: BaseException) -> str:
    """One line a person can act on."""
    if isinstance(exc, FontsessionError):
        return str(exc)
    return f"{type(exc).__name__}: {exc}"


@dataclass
class _Job:
    label: str
    fn: Callable[[Any], Any]
    view: bool | str
    then: Callable[[Any], None] | None


class SessionRunner:
    """Queue Session calls onto one worker thread; post the results back to ``app``."""

    @dataclass
    class Busy(Message):
        label: str

    @dataclass
    class Done(Message):
        label: str
        result: Any
        view: SessionView | None
        then: Callable[[Any], None] | None = None
        seconds: float = 0.0

    @dataclass
    class Failed(Message):
        label: str
        error: str
        view: SessionView | None = None

    @dataclass
    class Progress(Message):
        done: int
        total: int
        message: str

    def __init__(self, app):
        self.app = app
        self.session = None
        self._queue: queue.Queue[_Job | None] = queue.Queue()
        self.pending = 0
        self._idle: asyncio.Event | None = None
        self._worker = None
        self._last_progress = 0.0

    # -- UI thread ----------------------------------------------------------------------

    def start(self) -> None:
        self._idle = asyncio.Event()
        self._idle.set()
        self._worker = self.app.run_worker(self._loop, name="session", group="session", thread=True,
                                           exclusive=True, exit_on_error=False)

    def submit(self, label: str, fn: Callable[[Any], Any], *, view: bool | str = True,
               then: Callable[[Any], None] | None = None) -> None:
        """Run ``fn(session)`` after every job already queued; ``then(result)`` on the UI thread.

        ``view``: read the session back for the screen once no other job waits
        (True), right after this job whatever waits (``"now"``), or not (False).
        """
        self.pending += 1
        if self._idle is not None:
            self._idle.clear()
        self._queue.put(_Job(label, fn, view, then))

    def finished(self) -> None:
        """A Done or Failed message was handled (UI thread)."""
        self.pending = max(self.pending - 1, 0)
        if self.pending == 0 and self._idle is not None:
            self._idle.set()

    async def wait_idle(self) -> None:
        """Until every submitted job has run and its message has been handled."""
        if self._idle is not None:
            await self._idle.wait()

    def stop(self) -> None:
        self._queue.put(None)

    @property
    def worker(self):
        return self._worker

    @property
    def busy(self) -> bool:
        return self.pending > 0

    # -- worker thread ------------------------------------------------------------------

    def progress(self, done: int, total: int, message: str = "") -> None:
        """A progress callback for Session.create/open: at most ~20 messages a second."""
        now = time.monotonic()
        if done >= total or now - self._last_progress > 0.05:
            self._last_progress = now
            self.app.post_message(self.Progress(int(done), int(total), str(message)))

    def _loop(self) -> None:
        from textual.worker import get_current_worker

        worker = get_current_worker()
        stale = False  # a job changed the session and nobody has read it back yet
        while True:
            try:
                job = self._queue.get(timeout=0.1)
            except queue.Empty:
                if worker.is_cancelled:  # the app is shutting down
                    break
                continue
            if job is None:
                break
            self.app.post_message(self.Busy(job.label))
            t0 = time.perf_counter()
            result, error, view = None, None, None
            try:
                result = job.fn(self.session)
            except Exception as exc:  # every failure becomes a notification
                self.app.log.error(traceback.format_exc())
                error = describe_error(exc)
            stale = stale or bool(job.view)
            if stale and (self._queue.empty() or job.view == "now") and self.session is not None:
                try:
                    view, stale = read_view(self.session), False
                except Exception as exc:
                    self.app.log.error(traceback.format_exc())
                    error = error or describe_error(exc)
            if error is not None:
                self.app.post_message(self.Failed(job.label, error, view))
            else:
                self.app.post_message(self.Done(job.label, result, view, job.then, time.perf_counter() - t0))
        if self.session is not None:
            try:
                self.session.close()
            except Exception:
                pass
            self.session = None
