"""Where a session's key characters came from on disk, and reading them again (issue 21).

Every key-character version stored since migration ``m005`` keeps its file's
absolute path and how it was read (an SVG drawing or a font).  A version
stored before that keeps only the file's name: a file of that name beside the
session file is taken for it (the one place the session can know of); when
there is none, the key character is kept and not followed, and says why.

A source is *followed* (``fontsession watch``, the app) unless the session
writes that file itself — a snapshot font (``latest.otf``, ``rev-NNNN.otf`` in
its snapshots folder), an export, the session file — which would make every
revision re-import itself.  Other files in the snapshots folder are followed
as any other.  A source is *stale* when the file on disk is no longer what
the key character was read from.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

from .snapshots import is_snapshot_file

__all__ = ["Source", "file_digest", "sources_of"]


def file_digest(path: Path) -> str | None:
    """The file's SHA-256, or None when it cannot be read (gone, a folder, no permission)."""
    h = hashlib.sha256()
    try:
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
    except OSError:
        return None
    return h.hexdigest()


@dataclass(frozen=True)
class Source:
    """The file one key character (of one revision) was read from."""

    char: str
    version: int
    #: The file's name, as the session has always recorded it.
    name: str
    #: Where it is (absolute), or None when the session does not know.
    path: Path | None
    #: ``"svg"`` (``CHAR=FILE.svg``) or ``"font"`` (``FONTFILE:CHARS``).
    kind: str
    #: The SHA-256 of the file as it was read.
    sha256: str
    #: Whether a save of it is followed; when not, ``reason`` says why.
    followed: bool
    reason: str = ""

    @property
    def spec(self) -> str:
        """The SPEC that reads it again."""
        return f"{self.char}={self.path}" if self.kind == "svg" else f"{self.path}:{self.char}"

    def stale(self) -> bool | None:
        """Whether the file on disk is no longer what the key character was read from
        (None: the file is not known or cannot be read)."""
        if self.path is None:
            return None
        now = file_digest(self.path)
        return None if now is None else now != self.sha256

    def to_json(self) -> dict:
        return {
            "file": self.name,
            "path": None if self.path is None else str(self.path),
            "kind": self.kind,
            "sha256": self.sha256,
            "followed": self.followed,
            "stale": self.stale(),
            "reason": self.reason,
        }


def sources_of(versions, session_path: Path, own_files: set[Path], own_folders: list[Path]) -> list[Source]:
    """The :class:`Source` of each key-character version read from a file (not ``drawn``).

    ``own_files`` and ``own_folders``: what the session writes itself (the
    session file, its exports; the snapshot fonts in its snapshots folder) —
    never followed."""
    out = []
    for v in versions:
        if v.sha256 == "drawn":
            continue
        kind = v.kind or ("svg" if v.source.lower().endswith(".svg") else "font")
        path, reason = (Path(v.path), "") if v.path else _beside(v, session_path)
        followed = path is not None
        if path is not None and (path in own_files or _a_snapshot(path, own_folders)):
            followed, reason = False, "the session writes this file itself"
        out.append(Source(v.char, v.id, v.source, path, kind, v.sha256, followed, reason))
    return out


def _a_snapshot(path: Path, folders: list[Path]) -> bool:
    return path.parent in folders and is_snapshot_file(path.name)


def _beside(v, session_path: Path) -> tuple[Path | None, str]:
    """A version stored before paths were kept: the file of its name beside the session, if there is one."""
    candidate = session_path.resolve().parent / v.source
    if candidate.is_file():
        return candidate, ""
    return None, "where its file is was not recorded (a session made before watch), and none of its name is beside it"
