"""bench speed's side-by-side report: its target lines say truthfully whether they are met, and
today's code gets a cache it can open."""

import sqlite3

from fontsession.bench.speed import TARGETS, _targets, baseline_cache, print_side_by_side
from fontsession.store.cache import MIGRATION_NAMES, CacheKey, TemplateCache


def report(new_wall, new_write, new_load, today_wall=None, floor=0.2):
    def st(x):
        return {"min": x, "median": x, "n": 3}

    codes = {"new": {"root": "new", "wall": st(new_wall), "write": st(new_write), "load": st(new_load)}}
    if today_wall is not None:
        codes = {"today": {"root": "today", "wall": st(today_wall)}, **codes}
    return {"codes": codes, "floor": st(floor), "example": "x:A", "repeats": 3, "errors": {}}


def test_targets_met_and_not_met_by_the_numbers():
    ok = {t["target"]: t["met"] for t in _targets(report(1.0, 0.25, 0.1, today_wall=3.5))}
    assert all(ok.values()) and len(ok) == 5
    bad = {t["target"]: t for t in _targets(report(1.3, 0.31, 0.21, today_wall=3.8))}
    assert not any(t["met"] for t in bad.values())
    speed = next(t for k, t in bad.items() if "faster" in k)
    assert speed["value"] == round(3.8 / 1.3, 2)
    assert TARGETS["speedup"] == 3.0


def test_without_a_baseline_the_speedup_is_not_met_and_says_why(capsys):
    rep = report(0.5, 0.1, 0.05)
    lines = _targets(rep)
    speed = next(t for t in lines if "faster" in t["target"])
    assert speed["value"] is None and not speed["met"] and "no --baseline" in speed["how"]
    rep["targets"] = lines
    print_side_by_side(rep)
    out = capsys.readouterr().out
    assert "faster than today: — (no --baseline given: not measured) — NOT met" in out
    assert "loading ≤ 0.2 s: 0.05 (median of the load stage) — met" in out


def test_the_baseline_cache_keeps_the_conversions_and_drops_what_today_does_not_know(tmp_path):
    path = tmp_path / "c.sqlite"
    with TemplateCache(path) as c:
        c.put(CacheKey("f", "A", "default", "16"), b"xyz", {"compatible": True})
        c.put_set("d", {"head": b"h"})
    out_dir = tmp_path / "b"
    out_dir.mkdir()
    copy = baseline_cache(path, out_dir)
    with sqlite3.connect(copy) as conn:
        tables = {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        names = [r[0] for r in conn.execute("SELECT name FROM _sqlite_migrations ORDER BY rowid")]
        rows = conn.execute("SELECT payload FROM conversions").fetchall()
    assert "template_sets" not in tables and names == list(MIGRATION_NAMES[:2]) and rows == [(b"xyz",)]
    with TemplateCache(path) as c:  # ours is untouched
        assert c.get_set("d") == {"head": b"h"}
    with TemplateCache(copy) as c:  # and this code migrates the copy back
        assert c.get(CacheKey("f", "A", "default", "16")) == (b"xyz", {"compatible": True})


def test_side_by_side_runs_both_codes_on_a_small_database(small_templates, tmp_path):
    """One run of each code (here the baseline is this code itself, through its stripped cache):
    every stage is there for both, and the targets are judged."""
    import shutil

    from fontsession.bench.speed import _code_root, side_by_side

    folder, cache = small_templates
    mine = tmp_path / "templates.sqlite"
    shutil.copy(cache, mine)
    spec = f"{folder / 'roboto-latin-400-normal.woff2'}:A"
    rep = side_by_side(str(_code_root()), mine, repeats=1, spec=spec, templates=str(folder))
    assert rep["errors"] == {}
    for name in ("today", "new"):
        code = rep["codes"][name]
        for k in ("wall", "cpu", "imports", "examples", "load", "estimate", "synthesis", "write"):
            assert code[k]["n"] == 1 and code[k]["min"] >= 0.0, (name, k)
        assert code["wall"]["min"] > code["write"]["min"]
    assert len(rep["targets"]) == 5 and all(isinstance(t["met"], bool) for t in rep["targets"])


def _marked_checkout(root, marker):
    """A checkout whose ``fontsession`` only says ``marker`` on stderr and fails."""
    pkg = root / "fontsession" / "cli"
    pkg.mkdir(parents=True)
    (root / "fontsession" / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("")
    (pkg / "__main__.py").write_text(f"import sys\nsys.exit({marker!r})\n")
    return root


def test_the_baseline_runs_its_own_code_wherever_the_bench_is_started(small_templates, tmp_path, monkeypatch):
    """``python -m`` puts the working folder before PYTHONPATH: started in this checkout, the
    baseline ran this code (both columns alike). A baseline checkout that can only fail with a
    marker must fail with it, with the bench started from this checkout's folder."""
    import shutil

    from fontsession.bench.speed import _code_root, side_by_side

    folder, cache = small_templates
    mine = tmp_path / "templates.sqlite"
    shutil.copy(cache, mine)
    base = _marked_checkout(tmp_path / "base", "baseline code ran")
    monkeypatch.chdir(_code_root())
    spec = f"{folder / 'roboto-latin-400-normal.woff2'}:A"
    rep = side_by_side(str(base), mine, repeats=1, spec=spec, templates=str(folder))
    assert rep["errors"].get("today") == "baseline code ran"
    assert "new" not in rep["errors"]
