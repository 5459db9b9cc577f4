"""What every fontsession SQLite file shares: identity, migrations, one writer.

Both the template cache and the session file are identified as ours by a
``meta`` row (``application`` = their name), built by numbered sqlite-utils
:class:`~sqlite_utils.Migrations` and written in ``BEGIN IMMEDIATE``
transactions, so that a file that is not ours — or is from a newer
fontsession — is refused before anything writes to it.
"""

from __future__ import annotations

import sqlite3
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING

from fontsession.errors import StoreError

if TYPE_CHECKING:  # sqlite-utils is imported by the callers that hand one in
    from sqlite_utils import Database, Migrations


def check_identity(
    db: Database, application: str, migrations: Migrations, what: str, where: str, newer_hint: str = ""
) -> bool:
    """Raise StoreError unless ``db`` is empty or an ``application`` file we can read.

    Returns True when the file already is ours, False when it is new (empty,
    or its first migration never got past sqlite-utils' bookkeeping table).
    Reads only: a file that is refused is left as it was found.
    """
    tables = set(db.table_names())  # raises DatabaseError if not SQLite
    if "meta" in tables:
        try:
            row = db.execute("SELECT value FROM meta WHERE key = 'application'").fetchone()
        except sqlite3.DatabaseError:
            row = None
        if row is not None and row[0] == application:
            applied = {m.name for m in migrations.applied(db)}
            unknown = applied - {m.name for m in migrations._migrations}
            if unknown:
                raise StoreError(
                    f"{what} was written by a newer fontsession (unknown migration {sorted(unknown)[0]}){newer_hint}",
                    where=where,
                )
            return True
        if row is not None:
            raise StoreError(f"not a {what} (it is a {_kind(row[0])})", where=where)
    bookkeeping = type(migrations).migrations_table
    if not tables:
        return False
    if tables == {bookkeeping} and db.execute(f"SELECT 1 FROM [{bookkeeping}] LIMIT 1").fetchone() is None:
        return False
    raise StoreError(f"not a {what} (an SQLite database of another application)", where=where)


def _kind(application: str) -> str:
    return {
        "fontsession-template-cache": "fontsession template cache",
        "fontsession-session": "fontsession session",
    }.get(application, f"file of {application!r}")


def migrate(db: Database, migrations: Migrations) -> None:
    """Apply pending migrations, each in its own BEGIN IMMEDIATE transaction.

    "Pending" is re-read under the write lock, so two processes opening a
    new file at once cannot both apply the same migration.  (Inside the open
    transaction, sqlite-utils' atomic() becomes a savepoint.)
    """
    if not migrations.pending(db):
        return
    while True:
        with immediate(db):
            pending = migrations.pending(db)
            if not pending:
                return
            migrations.apply(db, stop_before=[m.name for m in pending[1:]])


@contextmanager
def immediate(db: Database) -> Iterator[Database]:
    """One write transaction, taken with the write lock (``BEGIN IMMEDIATE``)."""
    db.execute("BEGIN IMMEDIATE")
    try:
        yield db
    except BaseException:
        db.rollback()
        raise
    else:
        try:
            db.execute("COMMIT")
        except BaseException:
            db.rollback()
            raise
