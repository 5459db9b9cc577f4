"""The recent sessions the start screen lists: a small JSON file of paths, most recent first.

It lives in ``$XDG_STATE_HOME/fontsession/recent.json`` (else
``~/.local/state/fontsession/recent.json``).  A broken or unreadable file
is treated as empty; it is remembered UI state, never session data.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

LIMIT = 20


def recent_file() -> Path:
    base = os.environ.get("XDG_STATE_HOME") or str(Path.home() / ".local" / "state")
    return Path(base) / "fontsession" / "recent.json"


def load() -> list[str]:
    """Recent session paths that still exist, most recent first."""
    try:
        data = json.loads(recent_file().read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    paths = data.get("sessions", []) if isinstance(data, dict) else []
    return [p for p in paths if isinstance(p, str) and Path(p).exists()][:LIMIT]


def remember(path: str | Path) -> None:
    """Put ``path`` first in the list (best effort: a read-only home is no error)."""
    p = str(Path(path).resolve())
    paths = [p] + [q for q in load() if q != p]
    f = recent_file()
    try:
        f.parent.mkdir(parents=True, exist_ok=True)
        tmp = f.with_suffix(".tmp")
        tmp.write_text(json.dumps({"sessions": paths[:LIMIT]}, indent=1), encoding="utf-8")
        tmp.replace(f)
    except OSError:
        pass
