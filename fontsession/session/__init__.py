"""The Session API: the one thing the command line and the terminal app call.

A session is a file (:mod:`fontsession.store.session_file`) holding key
characters and every revision of the font that followed from them.  This
package is the pipeline (:mod:`fontsession.pipeline`) plus that file:

* every change (``add``, ``remove``, the four edits) is **one** revision made
  in **one** transaction, and returns it; on a :class:`FontsessionError`
  the session is unchanged (:mod:`.core`, the :class:`Session` itself);
* revisions are append-only and a ``current`` pointer moves between them
  (``undo``: to the parent; ``redo``: to the child that was current most
  recently; a change after an undo branches) (:mod:`.revisions`);
* each key-character version's conversion is stored, so opening never
  re-converts; its least-squares rows are derived from it once and kept in
  memory, so a change re-estimates from the cached rows of the others and
  the rows of the one that changed, warm-started from the current weights
  (:mod:`.keychars`);
* a key character that does not convert is kept, ``needs correction`` with
  the reason, and left out of the estimate;
* the edits of a key character (move a vertex or a point, assign a stretch,
  transform) each make a new version of it (:mod:`.edits`);
* each revision stores a snapshot of its font (:mod:`fontsession.store.snapshot`):
  exports of past revisions come from it (:mod:`.snapshots`).

The contract is written down in ``SESSION_API.md``.
"""

from ..store.session_file import SessionBusy
from .core import Session
from .keychars import KeyChar
from .revisions import Revision
from .snapshots import EXPORT_FORMATS

__all__ = ["Session", "KeyChar", "Revision", "SessionBusy", "EXPORT_FORMATS"]
