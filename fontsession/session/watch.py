"""Following the files the key characters came from, so that a save re-imports them (issue 21).

:class:`SourceWatcher` is told which files to follow (:meth:`~SourceWatcher.follow`,
from a session's :meth:`~fontsession.session.Session.sources`) and reports
each file whose content changed on disk (:meth:`~SourceWatcher.batches`).  It
reads no session itself: ``fontsession watch`` re-imports what it reports on
the thread that owns the session, and the app hands it to its session worker.

It uses ``watchfiles`` (inotify, FSEvents, ReadDirectoryChangesW), never
polling.  Each followed file's *folder* is watched, not recursively: editors
often save by writing a new file and renaming it over the old one, which a
watch on the file itself would lose.  Events on anything else in those
folders — the session file and its journals, its snapshots, other drawings
— are dropped by their path before anything is read.  Given the session
file, the watcher watches its folder too, and says when the session was
written (by this process or another), so that the caller reads again what to
follow only then.

A burst of events on one file (an editor's truncate-write-rename, several
saves in a row) becomes one report: watchfiles gathers events until none has
come for ``step_ms`` (at most ``debounce_ms``); the file must then hold still
(the same size and modification time) for ``settle`` seconds — and, when it
is gone, it is given a second to come back, as it does when an editor moves
the old file away before writing the new one; and it is reported only when
its SHA-256 differs both from what was last seen on disk and from what its
key characters were read from.  So a save that leaves the content as it was
(``touch``, an editor saving an unmodified drawing) is nothing, and after a
re-import — which records the SHA-256 it read — the rest of a burst is
nothing too.  Files the session writes itself are never given to follow
(:mod:`.sources`).
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

from ..errors import FontsessionError
from .sources import Source, file_digest

__all__ = ["Batch", "Saved", "SourceWatcher"]


@dataclass(frozen=True)
class Saved:
    """A followed file whose content changed on disk."""

    path: Path
    chars: tuple[str, ...]
    #: Its new SHA-256; None when the file is gone (or cannot be read).
    sha256: str | None

    @property
    def label(self) -> str:
        return f"{', '.join(self.chars)} ({self.path.name})"


@dataclass(frozen=True)
class Batch:
    """What :meth:`SourceWatcher.batches` found at once."""

    saved: list[Saved]
    #: The session file (or its journal) was written: what to follow may have changed.
    session_changed: bool = False


def _stat(path: Path) -> tuple[int, int] | None:
    try:
        st = os.stat(path)
    except OSError:
        return None
    return st.st_size, st.st_mtime_ns


class SourceWatcher:
    """Follow source files; :meth:`batches` yields what was saved.  ``stop`` ends it (any thread).

    ``session``: the session file, whose writes :meth:`batches` reports (never re-imported)."""

    def __init__(
        self,
        *,
        session: Path | str | None = None,
        stop: threading.Event | None = None,
        step_ms: int = 150,
        debounce_ms: int = 2000,
        settle: float = 0.2,
        tick_ms: int = 500,
    ):
        self.stop = stop if stop is not None else threading.Event()
        self.step_ms, self.debounce_ms, self.settle, self.tick_ms = step_ms, debounce_ms, settle, tick_ms
        me = Path(session).resolve() if session is not None else None
        self._session_folder = me.parent if me is not None else None
        self._session_files = {me, *(Path(f"{me}{x}") for x in ("-wal", "-journal"))} if me is not None else set()
        self._lock = threading.Lock()
        self._sources: dict[Path, list[Source]] = {}
        self._seen: dict[Path, str | None] = {}  # what each followed file held when last looked at
        self._pending: dict[Path, Saved] = {}  # found by follow(catch_up=True): reported next

    # -- what is followed (any thread) --------------------------------------------------------------

    def follow(self, sources: Iterable[Source], *, catch_up: bool = False) -> None:
        """From now on follow the files of ``sources`` that are followed (the set is replaced).

        A file newly followed is taken as it is on disk now; with ``catch_up``,
        one that already differs from what its key characters were read from
        (it was saved while nothing was watching) is reported at once."""
        by_path: dict[Path, list[Source]] = {}
        for src in sources:
            if src.followed and src.path is not None:
                by_path.setdefault(src.path, []).append(src)
        with self._lock:
            fresh = [p for p in by_path if p not in self._seen]
        digests = {p: file_digest(p) for p in fresh}  # outside the lock: it reads files
        with self._lock:
            for p in fresh:
                now = self._seen[p] = digests[p]
                if catch_up and now is not None and all(now != s.sha256 for s in by_path[p]):
                    self._pending[p] = Saved(p, tuple(s.char for s in by_path[p]), now)
            for p in [p for p in self._seen if p not in by_path]:
                del self._seen[p]
                self._pending.pop(p, None)
            self._sources = by_path

    @property
    def files(self) -> list[Path]:
        with self._lock:
            return sorted(self._sources)

    @property
    def folders(self) -> list[Path]:
        """The folders watched: each followed file's, and the session file's."""
        with self._lock:
            folders = {p.parent for p in self._sources}
        if self._session_folder is not None:
            folders.add(self._session_folder)
        return sorted(folders)

    # -- watching (one thread) ----------------------------------------------------------------------

    def batches(self) -> Iterator[Batch]:
        """Until ``stop`` is set: what was saved since the last batch (never an empty batch).

        It blocks in watchfiles between events; every ``tick_ms`` it looks only
        at whether ``stop`` was set and whether the folders to watch changed
        (:meth:`follow` from another thread, a folder made or removed)."""
        import watchfiles  # the app and the one-shot commands never pay for it

        while not self.stop.is_set():
            ready = self._take_pending()
            if ready:
                yield Batch(ready)
            folders = self._existing_folders()
            if not folders:  # every folder is gone (or nothing is followed): look again in a while
                self.stop.wait(self.tick_ms / 1000)
                continue
            restart, first = False, True
            try:
                for changes in watchfiles.watch(
                    *folders,
                    watch_filter=None,
                    step=self.step_ms,
                    debounce=self.debounce_ms,
                    stop_event=self.stop,
                    rust_timeout=self.tick_ms,
                    yield_on_timeout=True,
                    recursive=False,
                    raise_interrupt=True,  # a KeyboardInterrupt the signal handler raises is the caller's
                    ignore_permission_denied=True,
                ):
                    paths = {Path(p) for _, p in changes}
                    if first:  # the watch is on now: a save made before it started is caught here
                        paths |= set(self.files)
                        first = False
                    saved = self._take_pending() + self._saved(paths)
                    session_changed = not paths.isdisjoint(self._session_files)
                    if saved or session_changed:
                        yield Batch(saved, session_changed)
                    if self.stop.is_set():
                        return
                    if self._existing_folders() != folders:
                        restart = True  # other folders to watch: start again with them
                        break
            except FileNotFoundError:  # a folder went away as the watch started: look again in a while
                restart = not self.stop.wait(self.tick_ms / 1000)
            except (OSError, RuntimeError) as exc:  # the system's watches used up, a watcher error
                raise FontsessionError(f"cannot follow the key characters' files: {exc}") from None
            if not restart:  # stop was set
                return

    def _existing_folders(self) -> list[Path]:
        return [f for f in self.folders if f.is_dir()]

    def _take_pending(self) -> list[Saved]:
        with self._lock:
            ready, self._pending = list(self._pending.values()), {}
        return ready

    def _saved(self, paths: set[Path]) -> list[Saved]:
        with self._lock:
            mine = {p: list(self._sources[p]) for p in paths if p in self._sources}
        out = []
        for p, srcs in sorted(mine.items()):
            with self._lock:
                before = self._seen.get(p)
            if file_digest(p) == before:  # nothing new (a change after this read is a new event)
                continue
            sha = self._settled(p)
            if self.stop.is_set():
                return out
            with self._lock:
                if p not in self._seen:  # no longer followed
                    continue
                before, self._seen[p] = self._seen[p], sha
            if sha == before:  # the same content saved again (or a burst already reported)
                continue
            if sha is not None and all(sha == s.sha256 for s in srcs):  # what the session holds
                continue
            out.append(Saved(p, tuple(s.char for s in srcs), sha))
        return out

    def _settled(self, path: Path) -> str | None:
        """The file's SHA-256 once it has held still for ``settle`` seconds (at most 3 s); a file
        that is gone is given 1 s to come back (an editor that moves the old one away first)."""
        t0 = time.monotonic()
        last = _stat(path)
        while not self.stop.wait(self.settle):
            now = _stat(path)
            waited = time.monotonic() - t0
            if waited > 3.0 or (now == last and (now is not None or waited > 1.0)):
                break
            last = now
        return file_digest(path)
