"""The template set stored whole in the template cache (issue 20, loading): exact, migrated into
an older cache, rebuilt when it does not decode, and one readable line when the cache is not one."""

from __future__ import annotations

import os
import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fontsession import pipeline
from fontsession.engine.blending.morph import build_template_set
from fontsession.errors import StoreError
from fontsession.store import packed
from fontsession.store.cache import MIGRATION_NAMES, TemplateCache
from fontsession.store.template_db import load_template_glyphs, load_template_set


@pytest.fixture
def cache_copy(small_templates, tmp_path):
    """(template folder, a private copy of the warm cache)."""
    folder, cache = small_templates
    mine = tmp_path / "templates.sqlite"
    shutil.copy(cache, mine)
    return folder, mine


def set_rows(path: Path) -> int:
    with sqlite3.connect(path) as conn:
        return conn.execute("SELECT count(*) FROM template_sets").fetchone()[0]


def assert_same_set(a, b) -> None:
    """Two template sets hold exactly the same arrays (values, dtypes, shapes)."""
    assert a.ids == b.ids and a.tags == b.tags
    for x, y in ((a.metrics, b.metrics), (a.distances, b.distances), (a.italic, b.italic)):
        assert x.dtype == y.dtype and np.array_equal(x, y)
    assert list(a.stacks) == list(b.stacks)
    for key in a.stacks:
        s, t = a.stacks[key], b.stacks[key]
        assert (s.char, s.variant, s.n_templates) == (t.char, t.variant, t.n_templates)
        for name in ("members", "skins", "skeletons", "advances"):
            x, y = getattr(s, name), getattr(t, name)
            assert x.dtype == y.dtype and x.shape == y.shape and np.array_equal(x, y), (key, name)
        assert np.array_equal(s.substitutes(), t.substitutes())
        assert set(s.facts) == set(t.facts) == {"turns", "glyph_turning", "noise"}
        for name in ("turns", "glyph_turning"):
            assert np.array_equal(s.facts[name], t.facts[name])
        assert s.facts["noise"] == t.facts["noise"]


# --- the blob format -------------------------------------------------------------------------


def test_packed_round_trip_is_exact():
    rng = np.random.default_rng(3)
    arrays = {
        "f": rng.normal(size=(7, 5, 2)),
        "i": rng.integers(-(2**40), 2**40, size=11),
        "b": rng.random(9) > 0.5,
        "empty": np.zeros((0, 2)),
        "scalar": np.array(np.pi),
        "tiny": np.array([np.nextafter(0.0, 1.0), -0.0, np.inf]),
    }
    meta, back = packed.unpack(packed.pack({"x": [1, "é"]}, arrays))
    assert meta == {"x": [1, "é"]}
    assert list(back) == list(arrays)
    for name, a in arrays.items():
        assert back[name].dtype == a.dtype and back[name].shape == a.shape
        assert back[name].tobytes() == a.tobytes()  # bit for bit (−0.0 and the denormal too)
    assert not back["f"].flags.writeable  # a view of the stored bytes, never written through


@pytest.mark.parametrize("cut", [0, 3, 10, -1, -8])
def test_packed_refuses_a_cut_blob(cut):
    blob = packed.pack({}, {"a": np.arange(6.0)})
    with pytest.raises(ValueError):
        packed.unpack(blob[:cut])


def test_packed_refuses_a_foreign_dtype():
    with pytest.raises(TypeError):
        packed.pack({}, {"a": np.arange(3, dtype=np.float32)})
    blob = packed.pack({}, {"a": np.arange(3.0)}).replace(b"<f8", b"<f4")
    with pytest.raises(ValueError):
        packed.unpack(blob)


# --- the stored set ----------------------------------------------------------------------------


def test_the_stored_set_is_exactly_the_set_built_from_the_conversions(cache_copy):
    folder, path = cache_copy
    with TemplateCache(path) as c:
        c.drop_sets()
        built = load_template_set(folder, c)
        assert not built.stored and set_rows(path) == len(built.set.stacks) + 1
        stored = load_template_set(folder, c)
        assert stored.stored and stored.computed == 0
        assert stored.set.stacks.read == 0  # nothing read before it is asked for
        assert_same_set(built.set, stored.set)
        # and every member is exactly its GlyphModel in the conversions, bit for bit
        db = load_template_glyphs(folder, c)
    fresh = build_template_set([f.id for f in db.fonts], db.glyphs, db.metrics, {f.id: f.tags for f in db.fonts})
    for key, s in fresh.stacks.items():
        t = stored.set.stacks[key]
        assert np.array_equal(s.members, t.members) and np.array_equal(s.skins, t.skins)
        assert np.array_equal(s.skeletons, t.skeletons) and np.array_equal(s.advances, t.advances)


def test_generation_from_the_stored_set_is_identical(cache_copy):
    folder, path = cache_copy
    spec = pipeline.parse_spec(f"{folder / 'roboto-latin-400-normal.woff2'}:Ag")
    with TemplateCache(path) as c:
        c.drop_sets()
        a = pipeline.generate(spec, pipeline.load_templates(folder, c))
        b = pipeline.generate(spec, pipeline.load_templates(folder, c))
    assert np.array_equal(a.estimate.skin_weights, b.estimate.skin_weights)
    assert a.glyphs.keys() == b.glyphs.keys()
    for ch in a.glyphs:
        assert len(a.glyphs[ch].contours) == len(b.glyphs[ch].contours)
        for x, y in zip(a.glyphs[ch].contours, b.glyphs[ch].contours, strict=True):
            assert np.array_equal(x, y)


def test_another_database_never_reads_the_stored_set(cache_copy, tmp_path):
    folder, path = cache_copy
    fewer = tmp_path / "fewer"
    fewer.mkdir()
    fonts = sorted(folder.glob("*.woff2"))
    for f in fonts[:-1]:
        shutil.copy(f, fewer / f.name)
    with TemplateCache(path) as c:
        assert load_template_set(folder, c).stored
        other = load_template_set(fewer, c)
        assert not other.stored and len(other.set.ids) == len(fonts) - 1
        assert load_template_set(fewer, c).stored
        assert not load_template_set(folder, c).stored  # one set is kept: the last built


def test_an_older_cache_is_migrated_and_keeps_its_conversions(cache_copy):
    folder, path = cache_copy
    with sqlite3.connect(path) as conn:  # the cache as the release before wrote it
        conn.execute("DROP TABLE template_sets")
        conn.execute("DELETE FROM _sqlite_migrations WHERE name = 'm003_template_sets'")
        rows = conn.execute("SELECT count(*) FROM conversions").fetchone()[0]
    with TemplateCache(path) as c:
        names = [r[0] for r in c.conn.execute("SELECT name FROM _sqlite_migrations ORDER BY rowid")]
        assert names == list(MIGRATION_NAMES)
        got = load_template_set(folder, c)
        assert not got.stored and got.computed == 0  # built from the conversions, none redone
        assert c.conn.execute("SELECT count(*) FROM conversions").fetchone()[0] == rows
        assert load_template_set(folder, c).stored


def test_a_stored_head_that_does_not_decode_is_rebuilt(cache_copy):
    folder, path = cache_copy
    with TemplateCache(path) as c:
        before = load_template_set(folder, c)
        assert before.stored
        c.db.execute("UPDATE template_sets SET payload = x'00ff00' WHERE part = 'head'")
        c.db.conn.commit()
        again = load_template_set(folder, c)
        assert not again.stored
        assert_same_set(before.set, again.set)
        assert load_template_set(folder, c).stored


def test_a_missing_stack_part_is_rebuilt(cache_copy):
    folder, path = cache_copy
    with TemplateCache(path) as c:
        assert load_template_set(folder, c).stored
        c.db.execute(
            "DELETE FROM template_sets WHERE part LIKE 'stack%' AND rowid = (SELECT max(rowid) FROM template_sets)"
        )
        c.db.conn.commit()
        assert not load_template_set(folder, c).stored


def test_a_stack_that_does_not_decode_is_one_clear_error_and_dropped(cache_copy):
    folder, path = cache_copy
    with TemplateCache(path) as c:
        assert load_template_set(folder, c).stored
        part = c.conn.execute("SELECT part FROM template_sets WHERE part LIKE 'stack%A%' LIMIT 1").fetchone()[0]
        c.db.execute("UPDATE template_sets SET payload = substr(payload, 1, 40) WHERE part = ?", [part])
        c.db.conn.commit()
        got = load_template_set(folder, c)  # the parts are there: decoded only when read
        assert got.stored
        key = tuple(part.split("\x1f")[1:])
        with pytest.raises(StoreError, match="damaged") as err:
            got.set.stacks[key]
        assert "\n" not in str(err.value)
        # the next load builds the set again
        assert not load_template_set(folder, c).stored


def test_stacks_are_read_in_the_snapshot_of_the_load(cache_copy):
    """Another process that replaces the stored set after this one loaded it changes nothing here."""
    folder, path = cache_copy
    with TemplateCache(path) as c:
        got = load_template_set(folder, c)
        assert got.stored
        key = next(iter(got.set.stacks))
        c.drop_sets()
    with TemplateCache(path) as c:
        assert c.get_set("x") == {} and set_rows(path) == 0
    assert got.set.stacks[key].skins.shape[0] >= 1  # still readable, as loaded


def test_an_in_memory_cache_stores_and_reads_the_set(small_templates):
    folder, _ = small_templates
    with TemplateCache(":memory:") as c:
        first = load_template_set(folder, c)
        second = load_template_set(folder, c)
    assert not first.stored and second.stored
    assert_same_set(first.set, second.set)


def test_a_warm_open_does_not_import_sqlite_utils(cache_copy):
    folder, path = cache_copy
    code = (
        "import sys; from pathlib import Path\n"
        "from fontsession import pipeline\n"
        "from fontsession.store.cache import TemplateCache\n"
        f"c = TemplateCache(Path({str(path)!r}))\n"
        f"t = pipeline.load_templates(Path({str(folder)!r}), c)\n"
        "assert len(t.set.stacks) > 50\n"
        "print('sqlite_utils' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"


def test_a_cache_that_is_not_sqlite_is_one_line_from_generate(tmp_path, small_templates):
    folder, _ = small_templates
    bad = tmp_path / "cache.sqlite"
    bad.write_bytes(b"SQLite format 3\x00" + os.urandom(3000))
    env = dict(os.environ, FONTSESSION_CACHE=str(bad))
    args = ["generate", "-o", str(tmp_path / "x.otf"), "-e", f"{folder / 'roboto-latin-400-normal.woff2'}:A"]
    out = subprocess.run(
        [sys.executable, "-m", "fontsession.cli", *args, "--templates", str(folder)],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert out.returncode == 1
    lines = [ln for ln in out.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("fontsession: ") and "Traceback" not in out.stderr, out.stderr
    assert "template cache" in lines[0]
