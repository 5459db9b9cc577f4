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

import json
import os
import sqlite3
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

from sqlite_utils import Database, Migrations

from fontsession.errors import StoreError
from fontsession.store.sqlite import check_identity, migrate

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

MIGRATIONS = Migrations(APPLICATION)


@MIGRATIONS(name="m001_meta")
def _m001_meta(db: Database) -> None:
    db["meta"].create({"key": str, "value": str}, pk="key", not_null={"value"})
    db["meta"].insert({"key": "application", "value": APPLICATION})


@MIGRATIONS(name="m002_conversions")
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
        self._db: Database | None = None
        self._db = self._open()

    # -- opening -------------------------------------------------------------

    def _open(self) -> Database:
        if self.path is None:
            conn = sqlite3.connect(":memory:")
        else:
            try:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                conn = sqlite3.connect(str(self.path), timeout=BUSY_TIMEOUT)
            except (OSError, sqlite3.Error) as exc:
                raise StoreError(f"cannot open template cache: {exc}", where=self._where) from None
        try:
            db = Database(conn)
            # Decide whether the file is ours before anything writes to it, so
            # a file that is not is left exactly as it was.
            self._check_identity(db)
            if self.path is not None:
                db.enable_wal()  # outside any transaction
            self._migrate(db)
        except StoreError:
            conn.close()
            raise
        except sqlite3.DatabaseError as exc:
            conn.close()
            raise StoreError(_describe(exc), where=self._where) from None
        except BaseException:
            conn.close()
            raise
        return db

    def _check_identity(self, db: Database) -> None:
        check_identity(
            db,
            APPLICATION,
            MIGRATIONS,
            "fontsession template cache",
            self._where,
            "; delete it or set FONTSESSION_CACHE elsewhere",
        )

    def _migrate(self, db: Database) -> None:
        migrate(db, MIGRATIONS)

    # -- plumbing --------------------------------------------------------------

    @property
    def db(self) -> Database:
        if self._db is None:
            raise StoreError("template cache is closed", where=self._where)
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
            row = self.db.execute(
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
                cursor = self.db.execute(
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

    def stats(self) -> dict:
        """``rows``, payload ``bytes``, and ``converters`` (version → rows) present."""
        with self._errors():
            rows, size = self.db.execute(
                "SELECT count(*), coalesce(sum(length(payload)), 0) FROM conversions"
            ).fetchone()
            converters = dict(
                self.db.execute(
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
        if self._db is not None:
            self._db.close()
            self._db = None

    def __enter__(self) -> TemplateCache:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self._db is None else "open"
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
