"""The fuzzer of issue 25 on a small fixed set of inputs: one of every kind, each through the real
command line in a process of its own (``fontsession bench fuzz --n N`` runs as many as asked)."""

from __future__ import annotations

import os

import pytest

from fontsession.bench import fuzz


def test_every_kind_of_input_is_made_and_distinct(tmp_path):
    base = fuzz._base_ttf()
    specs = {}
    for i in range(len(fuzz.KINDS)):
        kind, spec = fuzz.make_input(0, i, tmp_path / str(i), base)
        specs[kind] = spec
    assert set(specs) == set(fuzz.KINDS)
    again = fuzz.make_input(0, 3, tmp_path / "again", base)
    first = (tmp_path / "3").iterdir().__next__().read_bytes()
    assert (tmp_path / "again").iterdir().__next__().read_bytes() == first and again[0] == fuzz.make_input(
        0, 3, tmp_path / "x", base
    )[0]  # seeded: the same index gives the same input


@pytest.mark.slow
def test_fuzzed_fonts_and_drawings_end_in_time_with_one_line(tmp_path):
    seed = int(os.environ.get("FONTSESSION_FUZZ_SEED", "0"))
    # 60 s, not bench fuzz's 20: the suite may run beside other work on two cores; the slowest
    # run is still asserted to be a fraction of it, and bench fuzz reports the strict figures
    rep = fuzz.run(len(fuzz.KINDS), seed=seed, jobs=2, work=tmp_path, time_limit=60)
    assert set(rep["kinds"]) == set(fuzz.KINDS)
    assert rep["counts"] == {
        "traceback": 0,
        "past 20 s": 0,
        "bad status": 0,
        "unclear error": 0,
        "session changed": 0,
    }, rep["bad"]
    assert rep["max_seconds"] < 60
    for d in rep["drawings"]:  # the three: one line, status 1, loosely in time
        assert d["status"] == 1 and d["lines"] == 1 and d["seconds"] < 20, d


def test_the_verdicts_count_what_they_should():
    assert fuzz._verdicts(1, "fontsession: x.svg: no filled path\n", 1.0) == []
    assert fuzz._verdicts(1, "Traceback (most recent call last):\n a\n b\n c\n", 1.0) == ["traceback", "unclear error"]
    assert fuzz._verdicts(None, "", 20.0) == ["past 20 s"]
    assert fuzz._verdicts(2, "usage: ...\n", 1.0) == ["bad status"]
    assert fuzz._verdicts(1, "", 1.0) == ["unclear error"]
