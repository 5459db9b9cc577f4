"""The template conversion cache.

Converting one template glyph (font × character × skeleton-model variant) into
a model costs about 50 ms, so each result is kept in a SQLite file and converted
again only when the converter changes.  The cache does not know what a result
is: it stores an opaque ``bytes`` payload and a small JSON-able ``dict`` of
metadata under a :class:`CacheKey`.

The file is identified as ours by a ``meta`` row (``application`` =
``fontsession-template-cache``); its schema is built by numbered
sqlite-utils :class:`~sqlite_utils.Migrations`, each applied in its own
transaction together with its bookkeeping row.  Anything else — a file that is
not SQLite, another application's database, a cache written by a newer
fontsession — raises :class:`~fontsession.errors.StoreError` and is left as it
was found.
"""

from __future__ import annotations

import functools
import json
import os
import sqlite3
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING

from fontsession.errors import StoreError
from fontsession.store.sqlite import check_identity, migrate

if TYPE_CHECKING:
    from sqlite_utils import Database, Migrations

__all__ = ["APPLICATION", "CacheKey", "TemplateCache", "default_cache_path"]

#: Value of the ``application`` row in the ``meta`` table of every cache file.
APPLICATION = "fontsession-template-cache"

#: How long a connection waits for another process's write lock (seconds).
BUSY_TIMEOUT = 30.0

# Keys per get_many query: 4 parameters each stays under SQLite's historical
# limit of 999 bound parameters.
_CHUNK = 200

_KEY_COLUMNS = ("font_sha256", "char", "variant", "converter")


@dataclass(frozen=True)
class CacheKey:
    """What one conversion result is stored under."""

    font_sha256: str
    """SHA-256 (hex) of the template font file's bytes."""
    char: str
    """The character converted."""
    variant: str
    """Which skeleton-model variant it was converted against."""
    converter: str
    """Converter version, e.g. ``"7"``; changing it invalidates exactly its rows."""

    def astuple(self) -> tuple[str, str, str, str]:
        return (self.font_sha256, self.char, self.variant, self.converter)


def default_cache_path() -> Path:
    """Where the cache lives unless told otherwise.

    ``$FONTSESSION_CACHE`` (a file path) if set, else
    ``$XDG_CACHE_HOME/fontsession/templates.sqlite`` (an absolute
    ``XDG_CACHE_HOME`` only, as the XDG spec asks), else
    ``~/.cache/fontsession/templates.sqlite``.  Nothing is created here; the
    parent directory is made when the cache is opened.
    """
    explicit = os.environ.get("FONTSESSION_CACHE")
    if explicit:
        return Path(explicit).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    if xdg and Path(xdg).is_absolute():
        base = Path(xdg)
    else:
        base = Path.home() / ".cache"
    return base / "fontsession" / "templates.sqlite"


# --- schema -----------------------------------------------------------------

#: The schema's migrations, in the order they apply.  A file that has exactly these opens with
#: :mod:`sqlite3` alone; sqlite-utils (a fifth of a second to import) is imported only to
#: migrate a file, to check one that is not plainly ours, or to write.
MIGRATION_NAMES = ("m001_meta", "m002_conversions", "m003_template_sets")


@functools.cache
def migrations() -> Migrations:
    """The sqlite-utils :class:`~sqlite_utils.Migrations` of the schema (built on first use)."""
    from sqlite_utils import Migrations

    out = Migrations(APPLICATION)
    for name, fn in zip(MIGRATION_NAMES, (_m001_meta, _m002_conversions, _m003_template_sets), strict=True):
        out(name=name)(fn)
    return out


def __getattr__(name: str):
    if name == "MIGRATIONS":  # the module's attribute of old, built when first read
        return migrations()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _m001_meta(db: Database) -> None:
    db["meta"].create({"key": str, "value": str}, pk="key", not_null={"value"})
    db["meta"].insert({"key": "application", "value": APPLICATION})


def _m002_conversions(db: Database) -> None:
    db["conversions"].create(
        {
            "font_sha256": str,
            "char": str,
            "variant": str,
            "converter": str,
            "payload": bytes,
            "meta": str,
            "created": str,
        },
        pk=_KEY_COLUMNS,
        not_null={"payload", "meta", "created"},
    )


def _m003_template_sets(db: Database) -> None:
    # The template database built from the conversions (stacked, with its stand-ins and
    # facts), one row per part, under the digest of everything it was built from: a
    # cache of the cache, read in milliseconds where building it takes a second.
    db["template_sets"].create(
        {"digest": str, "part": str, "payload": bytes, "created": str},
        pk=("digest", "part"),
        not_null={"payload", "created"},
    )


# --- the cache ----------------------------------------------------------------


class TemplateCache:
    """Conversion results in one SQLite file (or ``":memory:"``).

    Only one process is expected to write (the converter's parent), but the
    connection waits up to :data:`BUSY_TIMEOUT` seconds for a lock held by
    another one, and the file is in WAL mode so readers never block it.
    """

    path: Path | None
    """The cache file, or ``None`` for an in-memory cache."""

    def __init__(self, path: str | Path | None = None):
        if path is None:
            path = default_cache_path()
        if str(path) == ":memory:":
            self.path = None
            self._where = ":memory:"
        else:
            self.path = Path(path).expanduser()
            self._where = str(self.path)
        self._conn: sqlite3.Connection | None = None
        self._db: Database | None = None
        self._open()

    # -- opening -------------------------------------------------------------

    def _open(self) -> None:
        if self.path is None:
            conn = sqlite3.connect(":memory:")
        else:
            try:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                conn = sqlite3.connect(str(self.path), timeout=BUSY_TIMEOUT)
            except (OSError, sqlite3.Error) as exc:
                raise StoreError(f"cannot open template cache: {exc}", where=self._where) from None
        try:
            if not self._current(conn):
                from sqlite_utils import Database

                db = Database(conn)
                # Decide whether the file is ours before anything writes to it, so
                # a file that is not is left exactly as it was.
                self._check_identity(db)
                if self.path is not None:
                    db.enable_wal()  # outside any transaction
                self._migrate(db)
                self._db = db
        except StoreError:
            conn.close()
            raise
        except sqlite3.DatabaseError as exc:
            conn.close()
            raise StoreError(_describe(exc), where=self._where) from None
        except BaseException:
            conn.close()
            raise
        self._conn = conn

    def _current(self, conn: sqlite3.Connection) -> bool:
        """Whether the file already is a cache of exactly this schema (in WAL mode, for a file):
        read with sqlite3 alone.  Anything else — new, older, newer, not ours, not SQLite — is
        for the full check and the migrations to say."""
        try:
            tables = {row[0] for row in conn.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
            if not {"meta", "_sqlite_migrations"} <= tables:
                return False
            row = conn.execute("SELECT value FROM meta WHERE key = 'application'").fetchone()
            if row is None or row[0] != APPLICATION:
                return False
            names = [
                row[0]
                for row in conn.execute("SELECT name FROM _sqlite_migrations WHERE migration_set = ?", [APPLICATION])
            ]
            if sorted(names) != sorted(MIGRATION_NAMES):
                return False
            return self.path is None or conn.execute("PRAGMA journal_mode").fetchone()[0].lower() == "wal"
        except sqlite3.DatabaseError:
            return False

    def _check_identity(self, db: Database) -> None:
        check_identity(
            db,
            APPLICATION,
            migrations(),
            "fontsession template cache",
            self._where,
            "; delete it or set FONTSESSION_CACHE elsewhere",
        )

    def _migrate(self, db: Database) -> None:
        migrate(db, migrations())

    # -- plumbing --------------------------------------------------------------

    @property
    def conn(self) -> sqlite3.Connection:
        """The open connection (StoreError once closed)."""
        if self._conn is None:
            raise StoreError("template cache is closed", where=self._where)
        return self._conn

    @property
    def db(self) -> Database:
        """The connection as a sqlite-utils Database (imported on first use)."""
        conn = self.conn
        if self._db is None:
            from sqlite_utils import Database

            self._db = Database(conn)
        return self._db

    @contextmanager
    def _errors(self) -> Iterator[None]:
        """Turn SQLite failures (locked too long, disk full, …) into one readable line."""
        try:
            yield
        except sqlite3.Error as exc:
            raise StoreError(_describe(exc), where=self._where) from None

    # -- reading ---------------------------------------------------------------

    def get(self, key: CacheKey) -> tuple[bytes, dict] | None:
        """The stored ``(payload, meta)`` for ``key``, or ``None``."""
        with self._errors():
            row = self.conn.execute(
                "SELECT payload, meta FROM conversions "
                "WHERE font_sha256 = ? AND char = ? AND variant = ? AND converter = ?",
                key.astuple(),
            ).fetchone()
        if row is None:
            return None
        return bytes(row[0]), json.loads(row[1])

    def get_many(self, keys: Iterable[CacheKey]) -> dict[CacheKey, tuple[bytes, dict]]:
        """The stored subset of ``keys``, in one indexed query per 200 keys."""
        wanted = list(dict.fromkeys(keys))
        found: dict[CacheKey, tuple[bytes, dict]] = {}
        with self._errors():
            for start in range(0, len(wanted), _CHUNK):
                chunk = wanted[start : start + _CHUNK]
                values = ",".join(["(?,?,?,?)"] * len(chunk))
                params = [part for key in chunk for part in key.astuple()]
                # A join against a VALUES list searches the primary key once
                # per key; a row-value IN (VALUES ...) would scan the table.
                cursor = self.conn.execute(
                    f"WITH k(font_sha256, char, variant, converter) AS (VALUES {values}) "
                    "SELECT c.font_sha256, c.char, c.variant, c.converter, c.payload, c.meta "
                    "FROM k CROSS JOIN conversions AS c "
                    "ON c.font_sha256 = k.font_sha256 AND c.char = k.char "
                    "AND c.variant = k.variant AND c.converter = k.converter",
                    params,
                )
                for font_sha256, char, variant, converter, payload, meta in cursor:
                    found[CacheKey(font_sha256, char, variant, converter)] = (
                        bytes(payload),
                        json.loads(meta),
                    )
        return found

    def get_set(self, digest: str, parts: Iterable[str] | None = None) -> dict[str, bytes]:
        """The stored parts of the template set ``digest`` (all of them when ``parts`` is None)."""
        with self._errors():
            if parts is None:
                cursor = self.conn.execute("SELECT part, payload FROM template_sets WHERE digest = ?", [digest])
                return {part: bytes(payload) for part, payload in cursor}
            found: dict[str, bytes] = {}
            wanted = list(dict.fromkeys(parts))
            for start in range(0, len(wanted), _CHUNK):
                chunk = wanted[start : start + _CHUNK]
                marks = ",".join("?" * len(chunk))
                cursor = self.conn.execute(
                    f"SELECT part, payload FROM template_sets WHERE digest = ? AND part IN ({marks})", [digest, *chunk]
                )
                found.update((part, bytes(payload)) for part, payload in cursor)
            return found

    def put_set(self, digest: str, parts: Mapping[str, bytes]) -> None:
        """Store the template set ``digest`` in one transaction, replacing every other one
        (a set is as big as the conversions it was built from)."""
        created = datetime.now(UTC).isoformat(timespec="seconds")
        rows = [(digest, part, _payload(payload), created) for part, payload in parts.items()]
        with self._errors(), self.db.atomic():
            self.conn.execute("DELETE FROM template_sets")
            self.db.conn.executemany(
                "INSERT INTO template_sets (digest, part, payload, created) VALUES (?, ?, ?, ?)", rows
            )

    def drop_sets(self, digest: str | None = None) -> int:
        """Delete the stored template set ``digest`` (default: every one); return how many rows went."""
        with self._errors(), self.db.atomic():
            if digest is None:
                return self.conn.execute("DELETE FROM template_sets").rowcount
            return self.conn.execute("DELETE FROM template_sets WHERE digest = ?", [digest]).rowcount

    def stats(self) -> dict:
        """``rows``, payload ``bytes``, and ``converters`` (version → rows) present."""
        with self._errors():
            rows, size = self.conn.execute(
                "SELECT count(*), coalesce(sum(length(payload)), 0) FROM conversions"
            ).fetchone()
            converters = dict(
                self.conn.execute(
                    "SELECT converter, count(*) FROM conversions GROUP BY converter ORDER BY converter"
                ).fetchall()
            )
        return {"path": self._where, "rows": rows, "bytes": size, "converters": converters}

    # -- writing ---------------------------------------------------------------

    def put(self, key: CacheKey, payload: bytes, meta: dict) -> None:
        """Store (or replace) one result."""
        self.put_many([(key, payload, meta)])

    def put_many(self, items: Iterable[tuple[CacheKey, bytes, dict]]) -> None:
        """Store (or replace) many results in one transaction."""
        created = datetime.now(UTC).isoformat(timespec="seconds")
        # Encode everything first: a bad item must not leave half a batch.
        rows = [(*key.astuple(), _payload(payload), _meta(meta), created) for key, payload, meta in items]
        if not rows:
            return
        with self._errors(), self.db.atomic():
            self.db.conn.executemany(
                "INSERT OR REPLACE INTO conversions "
                "(font_sha256, char, variant, converter, payload, meta, created) "
                "VALUES (?, ?, ?, ?, ?, ?, ?)",
                rows,
            )

    def prune(self, converter: str | Iterable[str]) -> int:
        """Delete the rows of every converter version not in ``converter``; return how many.

        ``converter`` is one version string or a collection of them (the
        converter version of each skeleton model in use).
        """
        keep = [converter] if isinstance(converter, str) else sorted(set(converter))
        marks = ", ".join("?" for _ in keep) or "NULL"
        with self._errors(), self.db.atomic():
            cursor = self.db.execute(f"DELETE FROM conversions WHERE converter NOT IN ({marks})", keep)
            return cursor.rowcount

    # -- lifetime --------------------------------------------------------------

    def close(self) -> None:
        """Close the file; closing twice is harmless."""
        if self._conn is not None:
            self._conn.close()
            self._conn = self._db = None

    def __enter__(self) -> TemplateCache:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self._conn is None else "open"
        return f"<TemplateCache {self._where} ({state})>"


def _payload(payload: bytes) -> bytes:
    if not isinstance(payload, (bytes, bytearray, memoryview)):
        raise TypeError(f"cache payload must be bytes, not {type(payload).__name__}")
    return bytes(payload)


def _meta(meta: dict) -> str:
    if not isinstance(meta, dict):
        raise TypeError(f"cache meta must be a dict, not {type(meta).__name__}")
    return json.dumps(meta, sort_keys=True, separators=(",", ":"), allow_nan=False)


def _describe(exc: sqlite3.Error) -> str:
    text = str(exc) or type(exc).__name__
    if text == "file is not a database":
        return "not a fontsession template cache (not an SQLite database)"
    return f"template cache: {text}"
