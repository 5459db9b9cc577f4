"""The template conversion cache: fontsession/store/cache.py."""

from __future__ import annotations

import os
import sqlite3
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from fontsession.errors import StoreError
from fontsession.store.cache import (
    APPLICATION,
    MIGRATIONS,
    CacheKey,
    TemplateCache,
    default_cache_path,
)

ROOT = Path(__file__).resolve().parents[2]
FONT_A = "a" * 64
FONT_B = "b" * 64


def key(char: str = "A", *, font: str = FONT_A, variant: str = "std", converter: str = "7") -> CacheKey:
    return CacheKey(font, char, variant, converter)


@pytest.fixture
def cache_path(tmp_path: Path) -> Path:
    return tmp_path / "templates.sqlite"


@pytest.fixture
def cache(cache_path: Path):
    with TemplateCache(cache_path) as opened:
        yield opened


def sidecars(path: Path) -> list[Path]:
    return [p for p in (Path(f"{path}-wal"), Path(f"{path}-shm"), Path(f"{path}-journal")) if p.exists()]


# --- storing and fetching -------------------------------------------------------


def test_round_trip_is_exact(cache: TemplateCache):
    payload = bytes(range(256)) * 3 + b"\x00\x00"
    meta = {"compatible": True, "reason": "", "score": 0.125, "none": None, "nested": {"é": [1, 2, "三"]}}
    cache.put(key("A"), payload, meta)
    cache.put(key("B"), b"", {})

    got = cache.get(key("A"))
    assert got is not None
    assert type(got[0]) is bytes
    assert got == (payload, meta)
    assert cache.get(key("B")) == (b"", {})


def test_put_replaces(cache: TemplateCache):
    cache.put(key("A"), b"old", {"compatible": False, "reason": "loops"})
    cache.put(key("A"), b"new", {"compatible": True, "reason": ""})
    assert cache.get(key("A")) == (b"new", {"compatible": True, "reason": ""})
    assert cache.stats()["rows"] == 1


def test_missing_key_is_none(cache: TemplateCache):
    assert cache.get(key("A")) is None
    cache.put(key("A"), b"x", {})
    assert cache.get(key("B")) is None
    assert cache.get(key("A", font=FONT_B)) is None
    assert cache.get(key("A", variant="bold")) is None


def test_get_many_returns_exactly_the_stored_subset(cache: TemplateCache):
    stored = {key(c): (c.encode() * 3, {"reason": c}) for c in "ACEG"}
    cache.put_many((k, p, m) for k, (p, m) in stored.items())
    asked = [key(c) for c in "ABCDEFGH"] + [key("A", font=FONT_B), key("A")]  # includes a duplicate

    assert cache.get_many(asked) == stored
    assert cache.get_many([]) == {}
    assert cache.get_many([key("Z")]) == {}


def test_other_converter_misses_and_prune_deletes_exactly_other_versions(cache: TemplateCache):
    cache.put_many((key(c, converter="5"), b"v5", {}) for c in "ABC")  # 3 rows
    cache.put_many((key(c, converter="6"), b"v6", {}) for c in "ABCDE")  # 5 rows
    cache.put_many((key(c, converter="7"), b"v7", {}) for c in "ABCD")  # 4 rows

    assert cache.get(key("E", converter="7")) is None  # only converter 6 has E
    assert cache.get(key("A", converter="8")) is None
    assert cache.get(key("A", converter="6")) == (b"v6", {})
    assert cache.stats()["converters"] == {"5": 3, "6": 5, "7": 4}

    assert cache.prune("7") == 8
    assert cache.stats() == {"path": str(cache.path), "rows": 4, "bytes": 8, "converters": {"7": 4}}
    assert set(cache.get_many(key(c, converter=v) for c in "ABCDE" for v in "5678")) == {
        key(c, converter="7") for c in "ABCD"
    }
    assert cache.prune("7") == 0


def test_stats_of_empty_cache(cache: TemplateCache):
    assert cache.stats() == {"path": str(cache.path), "rows": 0, "bytes": 0, "converters": {}}


def test_put_many_is_one_transaction(cache: TemplateCache):
    cache.put(key("A"), b"keep", {})
    items = [(key("B"), b"b", {}), (key("C"), b"c", {"bad": object()})]
    with pytest.raises(TypeError):
        cache.put_many(items)
    with pytest.raises(TypeError):
        cache.put_many([(key("D"), "not bytes", {})])
    assert cache.stats()["rows"] == 1
    assert cache.get(key("B")) is None


def test_put_many_2000_then_get_many(cache: TemplateCache):
    keys = [key(chr(0x4E00 + i), font=(FONT_A, FONT_B)[i % 2]) for i in range(2000)]
    cache.put_many((k, k.char.encode() + bytes([i % 256]) * 50, {"i": i}) for i, k in enumerate(keys))

    got = cache.get_many(keys + [key("missing")])
    assert len(got) == 2000
    assert got[keys[1234]] == (keys[1234].char.encode() + bytes([1234 % 256]) * 50, {"i": 1234})
    assert all(got[k][1] == {"i": i} for i, k in enumerate(keys))


# --- the file -------------------------------------------------------------------


def test_reopening_returns_what_was_stored(cache_path: Path):
    with TemplateCache(cache_path) as first:
        first.put_many([(key("A"), b"\x01\x02", {"compatible": True}), (key("B"), b"\x03", {"reason": "x"})])
    with TemplateCache(str(cache_path)) as second:
        assert second.path == cache_path
        assert second.get(key("A")) == (b"\x01\x02", {"compatible": True})
        assert second.get_many([key("A"), key("B"), key("C")]) == {
            key("A"): (b"\x01\x02", {"compatible": True}),
            key("B"): (b"\x03", {"reason": "x"}),
        }


def test_schema_marker_wal_and_busy_timeout(cache: TemplateCache):
    db = cache.db
    assert db.journal_mode == "wal"
    assert db.execute("PRAGMA busy_timeout").fetchone()[0] >= 1000
    assert db.execute("SELECT value FROM meta WHERE key = 'application'").fetchone() == (APPLICATION,)
    assert db["conversions"].pks == ["font_sha256", "char", "variant", "converter"]
    columns = {c.name: c.type for c in db["conversions"].columns}
    assert columns == {
        "font_sha256": "TEXT",
        "char": "TEXT",
        "variant": "TEXT",
        "converter": "TEXT",
        "payload": "BLOB",
        "meta": "TEXT",
        "created": "TEXT",
    }


def test_migrations_are_recorded_and_not_reapplied(cache_path: Path):
    names = [m.name for m in MIGRATIONS._migrations]
    assert names == sorted(names) and len(names) >= 2

    with TemplateCache(cache_path) as first:
        applied = [(m.name, m.applied_at) for m in MIGRATIONS.applied(first.db)]
        assert [name for name, _ in applied] == names
        assert MIGRATIONS.pending(first.db) == []
        first.put(key("A"), b"x", {})

    with TemplateCache(cache_path) as second:
        assert [(m.name, m.applied_at) for m in MIGRATIONS.applied(second.db)] == applied
        rows = second.db.execute("SELECT count(*) FROM _sqlite_migrations").fetchone()[0]
        assert rows == len(names)
        assert second.get(key("A")) == (b"x", {})


def test_memory_cache(tmp_path: Path):
    with TemplateCache(":memory:") as cache:
        assert cache.path is None
        cache.put(key("A"), b"m", {"a": 1})
        assert cache.get(key("A")) == (b"m", {"a": 1})
    assert list(tmp_path.iterdir()) == []


def test_closed_cache_raises_store_error(cache_path: Path):
    cache = TemplateCache(cache_path)
    cache.close()
    cache.close()
    with pytest.raises(StoreError, match="closed"):
        cache.get(key("A"))


# --- files that are not ours ------------------------------------------------------


def assert_refused(path: Path, original: bytes) -> None:
    with pytest.raises(StoreError) as raised:
        TemplateCache(path)
    message = str(raised.value)
    assert str(path) in message
    assert "\n" not in message
    assert path.read_bytes() == original
    assert sidecars(path) == []


@pytest.mark.parametrize(
    "name,original",
    [
        ("garbage.sqlite", bytes((i * 7919 + 13) % 256 for i in range(8192))),
        ("notes.txt", b"these are my notes, not a database\n" * 20),
    ],
    ids=["garbage", "text"],
)
def test_non_database_file_is_refused_and_untouched(tmp_path: Path, name: str, original: bytes):
    path = tmp_path / name
    path.write_bytes(original)
    assert_refused(path, original)


@pytest.mark.parametrize(
    "name,statements",
    [
        (
            "other.db",
            [
                "CREATE TABLE invoices (id INTEGER PRIMARY KEY, total REAL)",
                "INSERT INTO invoices (total) VALUES (12.5)",
            ],
        ),
        (
            "session.sqlite",
            [
                "CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT)",
                "INSERT INTO meta VALUES ('application', 'fontsession-session')",
            ],
        ),
    ],
    ids=["foreign-db", "foreign-db-with-a-meta-table"],
)
def test_foreign_sqlite_db_is_refused_and_untouched(tmp_path: Path, name: str, statements: list[str]):
    path = tmp_path / name
    conn = sqlite3.connect(path)
    for sql in statements:
        conn.execute(sql)
    conn.commit()
    conn.close()
    original = path.read_bytes()
    assert_refused(path, original)


def test_cache_from_a_newer_version_is_refused(cache_path: Path):
    with TemplateCache(cache_path) as cache:
        cache.db["_sqlite_migrations"].insert(
            {"migration_set": APPLICATION, "name": "m999_future", "applied_at": "2099-01-01"}
        )
    with pytest.raises(StoreError, match="newer"):
        TemplateCache(cache_path)


def test_empty_file_becomes_a_cache(tmp_path: Path):
    path = tmp_path / "empty.sqlite"
    path.write_bytes(b"")
    with TemplateCache(path) as cache:
        cache.put(key("A"), b"x", {})
    with TemplateCache(path) as cache:
        assert cache.get(key("A")) == (b"x", {})


# --- where it lives ----------------------------------------------------------------


def test_default_path_honours_fontsession_cache(monkeypatch, tmp_path: Path):
    target = tmp_path / "elsewhere" / "my-cache.sqlite"
    monkeypatch.setenv("FONTSESSION_CACHE", str(target))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert default_cache_path() == target
    assert not target.parent.exists()  # nothing created until opened

    with TemplateCache() as cache:
        assert cache.path == target
        cache.put(key("A"), b"x", {})
    assert target.is_file()


def test_default_path_honours_xdg_cache_home(monkeypatch, tmp_path: Path):
    monkeypatch.delenv("FONTSESSION_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert default_cache_path() == tmp_path / "xdg" / "fontsession" / "templates.sqlite"
    assert not (tmp_path / "xdg").exists()

    with TemplateCache() as cache:
        assert cache.path == tmp_path / "xdg" / "fontsession" / "templates.sqlite"
    assert (tmp_path / "xdg" / "fontsession" / "templates.sqlite").is_file()


def test_default_path_falls_back_to_home_cache(monkeypatch, tmp_path: Path):
    monkeypatch.delenv("FONTSESSION_CACHE", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    expected = tmp_path / ".cache" / "fontsession" / "templates.sqlite"
    assert default_cache_path() == expected
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/dir")  # the XDG spec says: ignore
    assert default_cache_path() == expected
    monkeypatch.setenv("FONTSESSION_CACHE", "")
    assert default_cache_path() == expected


def subprocess_env() -> dict[str, str]:
    """The environment for a child Python that must import this checkout's fontsession."""
    env = os.environ.copy()
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    return env


# --- more than one writer ----------------------------------------------------------


WRITER = textwrap.dedent(
    """
    import sys
    from fontsession.store.cache import CacheKey, TemplateCache

    path, font = sys.argv[1], sys.argv[2]
    with TemplateCache(path) as cache:
        for batch in range(20):
            cache.put_many(
                (CacheKey(font, chr(0x4E00 + batch * 10 + i), "std", "7"), bytes([i]) * 100, {"b": batch})
                for i in range(10)
            )
    """
)


def test_two_processes_write_concurrently(cache_path: Path):
    with TemplateCache(cache_path) as reader:  # an open reader in a third process
        reader.put(key("A"), b"parent", {})
        writers = [
            subprocess.Popen(
                [sys.executable, "-c", WRITER, str(cache_path), font], stderr=subprocess.PIPE, env=subprocess_env()
            )
            for font in (FONT_A, FONT_B)
        ]
        for writer in writers:
            _, err = writer.communicate(timeout=120)
            assert writer.returncode == 0, err.decode()
        assert reader.stats()["rows"] == 401
        assert reader.get(CacheKey(FONT_B, chr(0x4E00 + 199), "std", "7")) == (bytes([9]) * 100, {"b": 19})


def test_store_does_not_import_the_tui():
    code = (
        "import sys, fontsession.store.cache; "
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in {'textual', 'rich'}); "
        "print(bad); sys.exit(1 if bad else 0)"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=subprocess_env())
    assert result.returncode == 0, result.stdout + result.stderr
