"""The session file: key characters, revisions and exports in one SQLite file.

Persistence only — what a session *means* lives in :mod:`fontsession.session`.
The file (suffix ``.fontsession``) is identified by a ``meta`` row
(``application`` = ``fontsession-session``) and built by numbered
sqlite-utils :class:`~sqlite_utils.Migrations`; it is in WAL mode with a busy
timeout, and every user-visible change is one ``BEGIN IMMEDIATE``
transaction (:meth:`SessionFile.write`).

Tables (everything is append-only except the ``current`` pointer):

``meta``
    ``application``, ``solver``, ``templates_dir``, ``snapshots`` and
    ``current`` (the current revision, as git's ``HEAD``).
``templates``
    the template database the session was last computed with: each
    template's id, content hash and the converter version.
``key_chars``
    one row per *version* of a key character: the outline exactly as given
    (font units, with its font's units per em, cap height and metrics, the
    source file name and SHA-256, or ``drawn``; where that file is on disk,
    ``source_path``, and what it is, ``source_kind`` ``svg`` or ``font``:
    NULL in rows written before migration ``m005``), the edited outline, the
    corrections and the edit log, and its stored conversion
    (``GlyphModel.to_bytes()``), variant, state and correspondence owners.
``revisions``
    parent, time, message, the key-character versions used, both weight
    vectors, the penalty and seconds, and a compressed snapshot of the
    generated font (enough to export it after the templates change).
``moves``
    every move of the ``current`` pointer (the reflog: ``redo`` follows the
    child that was current most recently).
``exports``
    revision, format, path and time of every export.
``settings``
    how the session is looked at, not what it makes (no revision records a
    change of them): ``sample_text``, the words the app's preview sets.
"""

from __future__ import annotations

import json
import sqlite3
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from datetime import UTC, datetime
from pathlib import Path

from sqlite_utils import Database, Migrations

from fontsession.errors import StoreError
from fontsession.store.sqlite import check_identity, immediate, migrate

__all__ = ["APPLICATION", "SUFFIX", "SessionBusy", "SessionFile", "pack", "unpack"]

APPLICATION = "fontsession-session"
SUFFIX = ".fontsession"

#: How long a writer waits for another process's write lock (seconds).
BUSY_TIMEOUT = 15.0


class SessionBusy(StoreError):
    """Another process held the session's write lock for longer than the busy timeout."""


def now() -> str:
    return datetime.now(UTC).isoformat(timespec="milliseconds")


def pack(obj) -> bytes:
    """JSON, compressed: how outlines and other structured blobs are stored."""
    return zlib.compress(json.dumps(obj, separators=(",", ":"), allow_nan=False).encode(), 6)


def unpack(blob: bytes):
    return json.loads(zlib.decompress(blob))


# --- schema ------------------------------------------------------------------

MIGRATIONS = Migrations(APPLICATION)


@MIGRATIONS(name="m001_meta")
def _m001_meta(db: Database) -> None:
    db["meta"].create({"key": str, "value": str}, pk="key", not_null={"value"})
    db["meta"].insert({"key": "application", "value": APPLICATION})


@MIGRATIONS(name="m002_session")
def _m002_session(db: Database) -> None:
    db["templates"].create({"id": str, "sha256": str, "converter": str}, pk="id", not_null={"sha256", "converter"})
    db["key_chars"].create(
        {
            "id": int,
            "char": str,
            "parent": int,
            "created": str,
            "source": str,
            "sha256": str,
            "given": bytes,
            "outline": bytes,
            "units_per_em": float,
            "cap_height": float,
            "ascender": float,
            "descender": float,
            "family": str,
            "italic": int,
            "corrections": str,
            "edits": str,
            "state": str,
            "reason": str,
            "variant": str,
            "conversion": bytes,
            "owners": bytes,
            "converter": str,
        },
        pk="id",
        not_null={
            "char",
            "created",
            "source",
            "given",
            "outline",
            "units_per_em",
            "cap_height",
            "state",
            "corrections",
            "edits",
        },
    )
    db["revisions"].create(
        {
            "id": int,
            "parent": int,
            "time": str,
            "message": str,
            "key_chars": str,
            "used": str,
            "solver": str,
            "skin_weights": str,
            "skeleton_weights": str,
            "top_templates": str,
            "penalty": float,
            "skeleton_penalty": float,
            "seconds": str,
            "snapshot": bytes,
        },
        pk="id",
        not_null={
            "time",
            "message",
            "key_chars",
            "used",
            "skin_weights",
            "skeleton_weights",
            "top_templates",
            "seconds",
        },
    )
    db["moves"].create(
        {"id": int, "revision": int, "time": str, "op": str}, pk="id", not_null={"revision", "time", "op"}
    )
    db["moves"].create_index(["revision"])
    db["exports"].create(
        {"id": int, "revision": int, "format": str, "path": str, "time": str},
        pk="id",
        not_null={"revision", "format", "path", "time"},
    )


@MIGRATIONS(name="m003_font_kind")
def _m003_font_kind(db: Database) -> None:
    # What a key char's font is: its lowercase drawn as capitals (the key
    # char then converts as its capital), its letters on one advance.
    db["key_chars"].add_column("capital_form", int, not_null_default=0)
    db["key_chars"].add_column("monospaced", int, not_null_default=0)


@MIGRATIONS(name="m004_settings")
def _m004_settings(db: Database) -> None:
    # Settings (the app's sample text) are not the font: a table of their own, so that
    # the meta rows stay what identifies and points into the session.
    db["settings"].create({"key": str, "value": str}, pk="key", not_null={"value"})


@MIGRATIONS(name="m005_source_path")
def _m005_source_path(db: Database) -> None:
    # Where a key character's file is on disk (absolute) and how it was read (an SVG
    # drawing or a font), so that a save of it can be followed and read again (issue 21:
    # `fontsession watch`, the app).  Rows written before keep only the file's name: NULL.
    db["key_chars"].add_column("source_path", str)
    db["key_chars"].add_column("source_kind", str)


# --- the file -----------------------------------------------------------------


class SessionFile:
    """One open session file.  ``create=True`` makes a new one (``force``: replace)."""

    def __init__(self, path: str | Path, *, create: bool = False, force: bool = False):
        self.path = Path(path)
        self.where = str(self.path)
        if create:
            if self.path.exists() and not force:
                raise StoreError("already exists (use --force to replace it)", where=self.where)
            if self.path.is_dir():
                raise StoreError("is a directory", where=self.where)
            if force:
                for suffix in ("", "-wal", "-shm"):
                    Path(str(self.path) + suffix).unlink(missing_ok=True)
        elif not self.path.exists():
            raise StoreError("no such session (make one with 'fontsession new')", where=self.where)
        elif self.path.is_dir():
            raise StoreError("is a directory, not a session file", where=self.where)
        self._db: Database | None = self._open(create)

    def _open(self, create: bool) -> Database:
        try:
            if create:
                self.path.parent.mkdir(parents=True, exist_ok=True)
            conn = sqlite3.connect(str(self.path), timeout=BUSY_TIMEOUT, isolation_level=None)
        except (OSError, sqlite3.Error) as exc:
            raise StoreError(f"cannot open the session: {exc}", where=self.where) from None
        try:
            db = Database(conn)
            ours = check_identity(db, APPLICATION, MIGRATIONS, "fontsession session", self.where)
            if not ours and not create:
                raise StoreError("not a fontsession session (an empty SQLite database)", where=self.where)
            if ours:
                # A truncated or damaged file must be refused, not half read.
                row = db.execute("PRAGMA quick_check").fetchone()
                if row is None or row[0] != "ok":
                    raise StoreError("the session file is damaged (SQLite integrity check failed)", where=self.where)
                self._check_tables(db)
            db.enable_wal()  # outside any transaction
            db.execute("PRAGMA synchronous = NORMAL")  # WAL: durable against a killed process
            migrate(db, MIGRATIONS)
        except StoreError:
            conn.close()
            raise
        except sqlite3.OperationalError as exc:
            conn.close()
            if "locked" in str(exc) or "busy" in str(exc):
                raise SessionBusy(
                    "the session is busy (another fontsession is writing to it)", where=self.where
                ) from None
            raise StoreError(_describe(exc), where=self.where) from None
        except sqlite3.DatabaseError as exc:
            conn.close()
            raise StoreError(_describe(exc), where=self.where) from None
        except BaseException:
            conn.close()
            raise
        return db

    def _check_tables(self, db: Database) -> None:
        applied = {m.name for m in MIGRATIONS.applied(db)}
        if "m002_session" in applied:
            missing = {"templates", "key_chars", "revisions", "moves", "exports"} - set(db.table_names())
            if missing:
                raise StoreError(f"the session file is damaged (no {sorted(missing)[0]} table)", where=self.where)

    # -- plumbing ------------------------------------------------------------------

    @property
    def db(self) -> Database:
        if self._db is None:
            raise StoreError("the session is closed", where=self.where)
        return self._db

    @contextmanager
    def _errors(self) -> Iterator[None]:
        try:
            yield
        except sqlite3.OperationalError as exc:
            if "locked" in str(exc) or "busy" in str(exc):
                raise SessionBusy(
                    "the session is busy (another fontsession is writing to it)", where=self.where
                ) from None
            raise StoreError(_describe(exc), where=self.where) from None
        except sqlite3.Error as exc:
            raise StoreError(_describe(exc), where=self.where) from None

    @contextmanager
    def write(self) -> Iterator[SessionFile]:
        """One user-visible change: a BEGIN IMMEDIATE transaction (waits for other writers)."""
        with self._errors(), immediate(self.db):
            yield self

    def close(self) -> None:
        if self._db is not None:
            self._db.close()
            self._db = None

    # -- meta ------------------------------------------------------------------------

    def get(self, key: str, default: str | None = None) -> str | None:
        with self._errors():
            row = self.db.execute("SELECT value FROM meta WHERE key = ?", [key]).fetchone()
        return default if row is None else row[0]

    def set(self, key: str, value: str | None) -> None:
        with self._errors():
            if value is None:
                self.db.execute("DELETE FROM meta WHERE key = ?", [key])
            else:
                self.db.execute("INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)", [key, value])

    # -- settings ----------------------------------------------------------------------

    def setting(self, key: str, default: str | None = None) -> str | None:
        with self._errors():
            row = self.db.execute("SELECT value FROM settings WHERE key = ?", [key]).fetchone()
        return default if row is None else row[0]

    def set_setting(self, key: str, value: str | None) -> None:
        """Set (None: forget) one setting (inside :meth:`write`)."""
        with self._errors():
            if value is None:
                self.db.execute("DELETE FROM settings WHERE key = ?", [key])
            else:
                self.db.execute("INSERT OR REPLACE INTO settings (key, value) VALUES (?, ?)", [key, value])

    @property
    def current(self) -> int | None:
        value = self.get("current")
        return None if value is None else int(value)

    def move(self, revision: int, op: str) -> None:
        """Point ``current`` at ``revision`` and remember the move (inside :meth:`write`)."""
        self.set("current", str(int(revision)))
        with self._errors():
            self.db.execute("INSERT INTO moves (revision, time, op) VALUES (?, ?, ?)", [int(revision), now(), op])

    def last_current(self, revisions: list[int]) -> int | None:
        """Of ``revisions``, the one the pointer was at most recently (None: never)."""
        if not revisions:
            return None
        marks = ",".join("?" * len(revisions))
        with self._errors():
            row = self.db.execute(
                f"SELECT revision FROM moves WHERE revision IN ({marks}) ORDER BY id DESC LIMIT 1", revisions
            ).fetchone()
        return None if row is None else int(row[0])

    # -- templates ---------------------------------------------------------------------

    def templates(self) -> dict[str, tuple[str, str]]:
        """Template id → (sha256, converter version) recorded with the session."""
        with self._errors():
            return {r[0]: (r[1], r[2]) for r in self.db.execute("SELECT id, sha256, converter FROM templates")}

    def set_templates(self, fingerprint: dict[str, tuple[str, str]]) -> None:
        with self._errors():
            self.db.execute("DELETE FROM templates")
            self.db.conn.executemany(
                "INSERT INTO templates (id, sha256, converter) VALUES (?, ?, ?)",
                [(k, *v) for k, v in sorted(fingerprint.items())],
            )

    # -- key characters ----------------------------------------------------------------

    def insert_key_char(self, row: dict) -> int:
        row = dict(row, created=now())
        with self._errors():
            return int(self.db["key_chars"].insert(row).last_pk)

    def key_char(self, version: int) -> dict:
        with self._errors():
            cur = self.db.execute("SELECT * FROM key_chars WHERE id = ?", [int(version)])
            row = cur.fetchone()
            if row is None:
                raise StoreError(f"no key character version {version}", where=self.where)
            return dict(zip([d[0] for d in cur.description], row))

    # -- revisions ---------------------------------------------------------------------

    _REV_COLUMNS = (
        "id",
        "parent",
        "time",
        "message",
        "key_chars",
        "used",
        "solver",
        "skin_weights",
        "skeleton_weights",
        "top_templates",
        "penalty",
        "skeleton_penalty",
        "seconds",
    )

    def insert_revision(self, row: dict) -> int:
        row = dict(row, time=now())
        with self._errors():
            return int(self.db["revisions"].insert(row).last_pk)

    def revisions(self) -> list[dict]:
        """Every revision (without snapshots), by id."""
        cols = ", ".join(self._REV_COLUMNS)
        with self._errors():
            rows = self.db.execute(f"SELECT {cols} FROM revisions ORDER BY id").fetchall()
        return [dict(zip(self._REV_COLUMNS, r)) for r in rows]

    def revision(self, rid: int) -> dict | None:
        cols = ", ".join(self._REV_COLUMNS)
        with self._errors():
            r = self.db.execute(f"SELECT {cols} FROM revisions WHERE id = ?", [int(rid)]).fetchone()
        return None if r is None else dict(zip(self._REV_COLUMNS, r))

    def children(self, rid: int) -> list[int]:
        with self._errors():
            return [r[0] for r in self.db.execute("SELECT id FROM revisions WHERE parent = ? ORDER BY id", [int(rid)])]

    def snapshot(self, rid: int) -> bytes | None:
        with self._errors():
            row = self.db.execute("SELECT snapshot FROM revisions WHERE id = ?", [int(rid)]).fetchone()
        return None if row is None or row[0] is None else bytes(row[0])

    # -- exports -----------------------------------------------------------------------

    def record_export(self, revision: int, fmt: str, path: str) -> None:
        with self._errors():
            self.db.execute(
                "INSERT INTO exports (revision, format, path, time) VALUES (?, ?, ?, ?)",
                [int(revision), fmt, path, now()],
            )

    def exports(self) -> list[dict]:
        with self._errors():
            cur = self.db.execute("SELECT revision, format, path, time FROM exports ORDER BY id")
            return [dict(zip(("revision", "format", "path", "time"), r)) for r in cur]


def _describe(exc: sqlite3.Error) -> str:
    text = str(exc) or type(exc).__name__
    if text == "file is not a database":
        return "not a fontsession session (not an SQLite database)"
    if "malformed" in text:
        return "the session file is damaged (the database disk image is malformed)"
    return f"session file: {text}"
