"""The one thread that talks to the Session.

A Session is used from one thread at a time (SESSION_API.md), and every
call may take a while (conversion, estimation, export), so the app owns no
Session itself: a single long-lived Textual thread worker does, and takes
jobs from a queue in the order they were made.  A second edit made while
the first is still being estimated waits its turn — it is never lost — and
only the last job of a burst reads the session back for the screen (the
reads in between would be stale at once).

Results come back as messages (:class:`SessionRunner.Done`, ``Failed``,
``Cancelled``, ``Progress``, ``Busy``) posted to the app and handled on the UI
thread.  A failure is a message with one readable line, never a traceback.

**Cancelling** (issue 25; Escape or the palette): :meth:`SessionRunner.cancel`
raises :class:`JobCancelled` inside the worker thread, in the running job, at
its next Python step (``PyThreadState_SetAsyncExc``).  No step in C runs long
— the engine's limits (:mod:`fontsession.engine.glyphs.limits`) bound overlap
removal and conversion — so the job ends within a few seconds and the worker
takes the next one.  A job stopped before its revision was committed leaves
the session as it was: the session file writes each revision in one SQLite
transaction, rolled back on any exception, and the in-memory caches a
cancelled job may have left half filled are dropped with the Session object,
which is opened again from the file.  A job stopped after its commit
(the last moments of an add or an edit) is undone by checking out the revision
that was current before it, and the message says so.
"""

from __future__ import annotations

import asyncio
import contextlib
import ctypes
import queue
import threading
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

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
    sample_text: str | None = None  # the preview's words (None: the default lines)
    sources: list = field(default_factory=list)  # the key characters' files (Session.sources)
    watch_mode: str = "auto"  # a saved file: re-imported at once ("auto") or on r ("key")


def read_view(s) -> SessionView:
    cur = s.current
    return SessionView(
        path=str(s.path),
        current=cur,
        revision=s.revision() if cur is not None else None,
        revisions=list(s.revisions()),
        key_chars=list(s.key_chars()) if cur is not None else [],
        glyphs=s.glyphs() if cur is not None else {},
        metrics=s.font_metrics() if cur is not None else {},
        can_undo=bool(s.can_undo),
        can_redo=bool(s.can_redo),
        warnings=list(getattr(s, "warnings", []) or []),
        sample_text=getattr(s, "sample_text", None),
        sources=list(s.sources()) if cur is not None and hasattr(s, "sources") else [],
        watch_mode=getattr(s, "watch_mode", "auto"),
    )


def describe_error(exc: BaseException) -> str:
    """One line a person can act on."""
    if isinstance(exc, FontsessionError):
        return str(exc)
    return f"{type(exc).__name__}: {exc}"


class JobCancelled(BaseException):
    """Raised in the worker thread to stop the running job (a BaseException: ``except
    Exception`` in the engine does not swallow it; SQLite transactions roll back on it)."""


def _raise_in_thread(thread_id: int, exc_type: type[BaseException] | None) -> None:
    """Schedule ``exc_type`` in thread ``thread_id`` at its next Python step (None: unschedule)."""
    ctypes.pythonapi.PyThreadState_SetAsyncExc(
        ctypes.c_ulong(thread_id), ctypes.py_object(exc_type) if exc_type is not None else None
    )


@dataclass
class _Job:
    label: str
    fn: Callable[[Any], Any]
    view: bool | str
    then: Callable[[Any], None] | None
    cancellable: bool = True
    cancel_requested: bool = False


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
    class Cancelled(Message):
        label: str
        note: str = ""  # what became of the session, when it is not "as it was"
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
        self._lock = threading.Lock()
        self._running: _Job | None = None
        self._thread_id: int | None = None
        #: Opens the session again from its file (set by whoever opened it; used after a cancel).
        self.reopen: Callable[[], Any] | None = None

    # -- UI thread ----------------------------------------------------------------------

    def start(self) -> None:
        self._idle = asyncio.Event()
        self._idle.set()
        self._worker = self.app.run_worker(
            self._loop, name="session", group="session", thread=True, exclusive=True, exit_on_error=False
        )

    def submit(
        self,
        label: str,
        fn: Callable[[Any], Any],
        *,
        view: bool | str = True,
        then: Callable[[Any], None] | None = None,
        cancellable: bool = True,
    ) -> None:
        """Run ``fn(session)`` after every job already queued; ``then(result)`` on the UI thread.

        ``view``: read the session back for the screen once no other job waits
        (True), right after this job whatever waits (``"now"``), or not (False).
        ``cancellable``: whether :meth:`cancel` may stop it (not opening a session).
        """
        self.pending += 1
        if self._idle is not None:
            self._idle.clear()
        self._queue.put(_Job(label, fn, view, then, cancellable))

    def cancel(self) -> str | None:
        """Stop the running job (UI thread): its label, or None when nothing can be cancelled.

        The job ends at its next Python step with :class:`JobCancelled`; a
        ``Cancelled`` message follows (instead of ``Done`` or ``Failed``).
        Jobs still queued behind it run as usual.
        """
        with self._lock:
            job = self._running
            if job is None or not job.cancellable or job.cancel_requested or self._thread_id is None:
                return None
            job.cancel_requested = True
            _raise_in_thread(self._thread_id, JobCancelled)
            return job.label

    def _fresh_session(self) -> str:
        """After a cancel (worker thread): the Session object is dropped and the session opened again.

        The job may have been stopped halfway through filling one of the
        session's in-memory caches (the template set's solvers, a row
        stack): a later estimate would then fail on arrays of different
        sizes.  What is in the file is whole (SQLite), so a Session read
        from it afresh is too; its templates are loaded again at once.
        """
        if self.reopen is None or self.session is None:
            return ""
        with contextlib.suppress(Exception):
            self.session.close()
        self.session = None
        try:
            self.session = self.reopen()
            getattr(self.session, "templates", None)
        except Exception as exc:
            self.app.log.error(traceback.format_exc())
            return f"could not open the session again: {describe_error(exc)}"
        return ""

    @property
    def running(self) -> str | None:
        """The label of the job the worker is running, if any."""
        job = self._running
        return job.label if job is not None else None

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
        self._thread_id = threading.get_ident()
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
            before = _state(self.session) if job.cancellable else None
            cancelled = False
            try:
                with self._lock:
                    self._running = job
                try:
                    result = job.fn(self.session)
                except Exception as exc:  # every failure becomes a notification
                    self.app.log.error(traceback.format_exc())
                    error = describe_error(exc)
                with self._lock:
                    self._running = None
                    _raise_in_thread(self._thread_id, None)  # a cancel that came too late
            except JobCancelled:
                cancelled = True
                with self._lock:
                    self._running = None
                    _raise_in_thread(self._thread_id, None)
            if cancelled or job.cancel_requested:
                note = self._fresh_session()
                note = note or (_restore(self.session, before) if before is not None else "")
                try:
                    view = read_view(self.session) if self.session is not None else None
                except Exception:
                    self.app.log.error(traceback.format_exc())
                stale = False
                self.app.post_message(self.Cancelled(job.label, note, view))
                continue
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
            with contextlib.suppress(Exception):
                self.session.close()
            self.session = None


def _state(session) -> tuple[int | None, int] | None:
    """(current revision, number of revisions): what a cancelled job must leave as it was."""
    if session is None:
        return None
    try:
        return session.current, len(session.revisions())
    except Exception:
        return None


def _restore(session, before) -> str:
    """After a cancelled job: no transaction left open, and the revision current before it current
    again.  Returns a note when the session is not exactly as it was ("" when it is)."""
    if session is None or before is None:
        return ""
    conn = getattr(getattr(getattr(session, "file", None), "db", None), "conn", None)
    with contextlib.suppress(Exception):
        if conn is not None and conn.in_transaction:  # stopped between BEGIN and its try
            conn.rollback()
    after = _state(session)
    if after is None or after == before:
        return ""
    current, _ = before
    if current is None:
        return f"too late: revision {after[0]} was already made"
    try:
        session.checkout(current)
    except Exception as exc:
        return f"too late: revision {after[0]} was already made ({describe_error(exc)})"
    return f"too late to stop revision {after[0]}; revision {current} is current again"
