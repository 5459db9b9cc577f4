"""The revision graph of a session: append-only revisions and the ``current`` pointer.

Every change appends one revision whose parent is the revision that was
current; the pointer then moves between them (``undo``: to the parent;
``redo``: to the child that was current most recently; ``checkout``: to any
revision).  A change after an undo branches.  Every move is recorded in the
session file's reflog (:mod:`fontsession.store.session_file`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass

from ..errors import StoreError
from ..store.session_file import SessionFile

__all__ = ["Revision", "RevisionGraph"]


@dataclass(frozen=True)
class Revision:
    """One revision of the font (a row of the session's history)."""

    id: int
    parent: int | None
    time: str
    message: str
    key_chars: dict[str, int]  # char -> key-char version used
    skin_weights: dict[str, float]
    skeleton_weights: dict[str, float]
    top_templates: list[str]
    penalty: float | None
    seconds: dict[str, float]

    def to_json(self) -> dict:
        return {
            "id": self.id,
            "parent": self.parent,
            "time": self.time,
            "message": self.message,
            "key_chars": self.key_chars,
            "skin_weights": self.skin_weights,
            "skeleton_weights": self.skeleton_weights,
            "top_templates": self.top_templates,
            "penalty": self.penalty,
        }


def _row_revision(row: dict) -> Revision:
    return Revision(
        row["id"],
        row["parent"],
        row["time"],
        row["message"],
        json.loads(row["key_chars"]),
        json.loads(row["skin_weights"]),
        json.loads(row["skeleton_weights"]),
        json.loads(row["top_templates"]),
        row["penalty"],
        json.loads(row["seconds"]),
    )


class RevisionGraph:
    """The revisions of one session file and its ``current`` pointer."""

    def __init__(self, file: SessionFile):
        self.file = file

    @property
    def current(self) -> int | None:
        return self.file.current

    def revision(self, n: int | None = None) -> Revision:
        if n is None:
            n = self.current
            if n is None:
                raise StoreError("the session has no revision yet (add a key character)", where=str(self.file.path))
        row = self.file.revision(int(n))
        if row is None:
            raise StoreError(f"there is no revision {n}", where=str(self.file.path))
        return _row_revision(row)

    def revisions(self) -> list[Revision]:
        return [_row_revision(r) for r in self.file.revisions()]

    def key_versions(self, revision: int | None = None) -> dict[str, int]:
        """The key-character versions a revision (default: the current one) was made from."""
        if revision is None:
            if self.current is None:
                return {}
            revision = self.current
        return self.revision(revision).key_chars

    def append(self, row: dict, parent: int | None, message: str) -> int:
        """A new revision, child of ``parent``, made current; inside the caller's ``file.write()``."""
        rid = self.file.insert_revision(dict(row, parent=parent, message=message))
        self.file.move(rid, "new")
        return rid

    # -- moving the pointer ------------------------------------------------------------------------

    @property
    def can_undo(self) -> bool:
        cur = self.current
        return cur is not None and self.revision(cur).parent is not None

    @property
    def can_redo(self) -> bool:
        cur = self.current
        return cur is not None and bool(self.file.children(cur))

    def _move(self, target: int, op: str) -> Revision:
        with self.file.write():
            if self.file.revision(target) is None:
                raise StoreError(f"there is no revision {target}", where=str(self.file.path))
            self.file.move(target, op)
        return self.revision(target)

    def undo(self) -> Revision:
        cur = self.current
        if cur is None or self.revision(cur).parent is None:
            raise StoreError(
                "nothing to undo" + (f" (revision {cur} is the first)" if cur else ""), where=str(self.file.path)
            )
        return self._move(self.revision(cur).parent, "undo")

    def redo(self) -> Revision:
        cur = self.current
        children = self.file.children(cur) if cur is not None else []
        if not children:
            raise StoreError("nothing to redo", where=str(self.file.path))
        return self._move(self.file.last_current(children) or children[-1], "redo")

    def checkout(self, n: int) -> Revision:
        return self._move(int(n), "checkout")
