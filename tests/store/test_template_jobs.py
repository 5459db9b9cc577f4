"""How the template database schedules a cold conversion (store.template_db._plan, _run)."""

from helpers import small_template_dir

from fontsession.store import template_db
from fontsession.store.cache import TemplateCache
from fontsession.store.template_db import TAIL_SPLIT, _plan, load_template_glyphs


class _Font:
    def __init__(self, fid):
        self.id = fid


def test_one_job_per_font_and_the_last_fonts_split():
    fonts = [_Font(f"f{i}") for i in range(10)]
    chars = "ABCDEFGHIJKLMNOPQRSTUVWXYZ"
    missing = {f.id: chars for f in fonts}
    jobs = _plan(fonts, {f.id for f in fonts}, missing, 2)
    whole = [j for j in jobs if j[1] == chars]
    assert [j[0] for j in whole] == [f"f{i}" for i in range(6)]  # whole fonts first, in order
    assert all(extras for _, _, extras in whole)
    tail = jobs[len(whole) :]
    assert len(tail) == 4 * TAIL_SPLIT  # the last 2 × workers fonts, each in TAIL_SPLIT jobs
    for i in range(6, 10):
        parts = [j for j in tail if j[0] == f"f{i}"]
        assert "".join(p[1] for p in parts) == chars  # every char once, in order
        assert [p[2] for p in parts] == [True] + [False] * (TAIL_SPLIT - 1)  # the facts read once
    # one worker: nothing is split; a font with nothing missing has no job
    assert _plan(fonts, set(), {"f3": "AB"}, 1) == [("f3", "AB", False)]
    assert _plan(fonts, {"f1"}, {}, 2) == [("f1", "", True)]


def test_a_cold_load_in_two_workers_reports_every_glyph_and_equals_one_worker(tmp_path):
    folder = small_template_dir(tmp_path / "t", ids=("roboto-latin-400-normal", "lora-latin-400-normal"))
    seen = []
    with TemplateCache(tmp_path / "two.sqlite") as cache:
        two = load_template_glyphs(folder, cache, chars="AHgo", progress=lambda d, t: seen.append((d, t)), jobs=2)
    with TemplateCache(tmp_path / "one.sqlite") as cache:
        one = load_template_glyphs(folder, cache, chars="AHgo", jobs=1)
    # 2 fonts × 4 chars: every char reported as the workers go (not per finished job), never backwards
    assert seen == [(d, 8) for d in range(1, 9)]
    assert two.computed == one.computed > 0
    assert two.glyphs.keys() == one.glyphs.keys()
    for key, models in one.glyphs.items():
        assert [m.to_bytes() for m in two.glyphs[key]] == [m.to_bytes() for m in models]
    assert two.metrics == one.metrics and dict(two.facts) == dict(one.facts)


def _no_queue(queue):
    pass


def test_the_progress_of_a_job_that_failed_to_report_still_reaches_the_total(monkeypatch, tmp_path):
    # a worker whose queue messages are lost (none reach the parent) still counts when its job ends
    monkeypatch.setattr(template_db, "_init_worker", _no_queue)
    folder = small_template_dir(tmp_path / "t", ids=("roboto-latin-400-normal",))
    seen = []
    with TemplateCache(tmp_path / "c.sqlite") as cache:
        load_template_glyphs(folder, cache, chars="AH", progress=lambda d, t: seen.append((d, t)), jobs=2)
    assert seen[-1] == (2, 2)
