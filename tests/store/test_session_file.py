"""The session file: what it is made of, and what it refuses (leaving the file as it was)."""

from __future__ import annotations

import hashlib
import os
import sqlite3

import pytest
from helpers import FONTS

from fontsession.errors import StoreError
from fontsession.store.cache import TemplateCache
from fontsession.store.session_file import APPLICATION, MIGRATIONS, SessionFile


def digest(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_a_new_file_is_a_wal_session_with_its_schema(tmp_path):
    path = tmp_path / "s.fontsession"
    f = SessionFile(path, create=True)
    assert f.db.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    assert f.db.execute("PRAGMA busy_timeout").fetchone()[0] >= 1000
    assert f.get("application") == APPLICATION
    assert {m.name for m in MIGRATIONS.applied(f.db)} == {m.name for m in MIGRATIONS._migrations}
    assert {"meta", "templates", "key_chars", "revisions", "moves", "exports"} <= set(f.db.table_names())
    f.close()
    again = SessionFile(path)
    assert again.current is None
    again.close()


def test_write_is_one_transaction(tmp_path):
    f = SessionFile(tmp_path / "s.fontsession", create=True)
    with pytest.raises(RuntimeError), f.write():
        f.set("solver", "fast")
        f.move(1, "new")
        raise RuntimeError("half way")
    assert f.get("solver") is None and f.current is None
    assert f.db.execute("SELECT count(*) FROM moves").fetchone()[0] == 0
    f.close()


def test_new_refuses_an_existing_file_unless_forced(tmp_path):
    path = tmp_path / "s.fontsession"
    SessionFile(path, create=True).close()
    before = digest(path)
    with pytest.raises(StoreError, match="already exists"):
        SessionFile(path, create=True)
    assert digest(path) == before
    f = SessionFile(path, create=True, force=True)
    assert f.current is None
    f.close()


def test_missing_session(tmp_path):
    with pytest.raises(StoreError, match="no such session"):
        SessionFile(tmp_path / "nothing.fontsession")
    assert not (tmp_path / "nothing.fontsession").exists()


def _random_bytes(tmp_path):
    p = tmp_path / "random.fontsession"
    p.write_bytes(os.urandom(8192))
    return p


def _a_font(tmp_path):
    p = tmp_path / "font.fontsession"
    p.write_bytes((FONTS / "lora-latin-400-normal.woff2").read_bytes())
    return p


def _template_cache(tmp_path):
    p = tmp_path / "cache.sqlite"
    TemplateCache(p).close()
    return p


def _other_sqlite(tmp_path):
    p = tmp_path / "other.db"
    conn = sqlite3.connect(p)
    conn.execute("CREATE TABLE t (x)")
    conn.commit()
    conn.close()
    return p


def _truncated(tmp_path):
    p = tmp_path / "cut.fontsession"
    f = SessionFile(p, create=True)
    with f.write():
        for i in range(200):
            f.db.execute(
                "INSERT INTO exports (revision, format, path, time) VALUES (?, ?, ?, ?)", [i, "otf", "x" * 500, "now"]
            )
    f.close()
    data = p.read_bytes()
    p.write_bytes(data[: len(data) // 2])
    return p


def _newer(tmp_path):
    p = tmp_path / "newer.fontsession"
    f = SessionFile(p, create=True)
    f.db.execute(
        "INSERT INTO _sqlite_migrations (migration_set, name, applied_at) VALUES (?, ?, ?)",
        [APPLICATION, "m999_from_the_future", "2030-01-01"],
    )
    f.close()
    return p


@pytest.mark.parametrize(
    "make, message",
    [
        (_random_bytes, "not an SQLite database"),
        (_a_font, "not an SQLite database"),
        (_template_cache, "it is a fontsession template cache"),
        (_other_sqlite, "another application"),
        (_truncated, "damaged|malformed"),
        (_newer, "newer fontsession"),
    ],
)
def test_bad_files_are_refused_and_left_unchanged(tmp_path, make, message):
    path = make(tmp_path)
    before = digest(path)
    with pytest.raises(StoreError, match=message) as err:
        SessionFile(path)
    assert "\n" not in str(err.value) and str(path) in str(err.value)
    assert digest(path) == before
    with pytest.raises(StoreError):
        SessionFile(path)  # and refused again: nothing was "repaired"
    assert digest(path) == before


def test_the_reflog_remembers_where_the_pointer_was(tmp_path):
    f = SessionFile(tmp_path / "s.fontsession", create=True)
    with f.write():
        for rid in (1, 2, 3):
            f.db.execute(
                "INSERT INTO revisions (id, parent, time, message, key_chars, used, skin_weights,"
                " skeleton_weights, top_templates, seconds) VALUES (?, ?, 't', 'm', '{}', '[]', '{}',"
                " '{}', '[]', '{}')",
                [rid, 1 if rid > 1 else None],
            )
        f.move(1, "new")
        f.move(2, "new")
        f.move(1, "undo")
        f.move(3, "new")
        f.move(1, "undo")
    assert f.children(1) == [2, 3]
    assert f.last_current([2, 3]) == 3
    with f.write():
        f.move(2, "checkout")
        f.move(1, "undo")
    assert f.last_current([2, 3]) == 2
    f.close()


def test_a_session_made_before_settings_gains_the_table_and_keeps_its_rows(tmp_path):
    # a file at m003 (what every session written before the sample text was): m004 adds
    # the settings table on opening, and the meta rows are untouched
    path = tmp_path / "old.fontsession"
    f = SessionFile(path, create=True)
    with f.write():
        f.set("solver", "paper")
        f.db.execute("DROP TABLE settings")
        f.db.execute("DELETE FROM _sqlite_migrations WHERE name = 'm004_settings'")
    f.close()
    again = SessionFile(path)
    assert "settings" in again.db.table_names()
    assert again.get("solver") == "paper" and again.setting("sample_text") is None
    with again.write():
        again.set_setting("sample_text", "Hamburgefonstiv")
    again.close()
    third = SessionFile(path)
    assert third.setting("sample_text") == "Hamburgefonstiv"
    with third.write():
        third.set_setting("sample_text", None)
    assert third.setting("sample_text", "default") == "default"
    third.close()
