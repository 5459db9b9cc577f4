"""bench copies (issue 24): its summary on rows whose answers are known, and one font measured
for real — a borrowed glyph is a copy of its lender, a built superior is not."""

from __future__ import annotations

from pathlib import Path

from fontsession.bench.copies import COPY_IOU, HALF, summarise


def _row(font, max_weight, copies, checked=100):
    return {
        "font": font,
        "category": "sans",
        "sets": {"A": {"max_weight": max_weight, "checked": checked, "copies": copies}},
    }


def _copy(ch, kind):
    return {"char": ch, "template": "t", "iou": 0.97, "kind": kind}


def test_the_summary_counts_copies_only_on_fonts_mixed_below_half_and_says_why():
    rows = [
        _row("mixed", 0.30, [_copy("@", "borrowed"), _copy("&", "borrowed"), _copy("I", "alike")]),
        _row("mostly-one", 0.80, [_copy("$", "borrowed"), _copy("E", "generated")]),  # not counted
        _row("clean", HALF, []),
        {"font": "broken", "category": "sans", "sets": {"A": {"error": "no outline"}}},
    ]
    s = summarise(rows, ["A"])["A"]
    assert (s["fonts"], s["failed"], s["mixed_fonts"]) == (3, 1, 2)
    assert (s["copies"], s["checked"], s["fonts_with_copies"], s["all_fonts_copies"]) == (3, 200, 1, 5)
    assert s["by_kind"] == {"borrowed": 2, "alike": 1}
    assert (s["borrowed_chars"], s["alike_chars"], s["generated_chars"]) == ("&@", "I", "")


def test_one_font_for_real_borrowed_glyphs_are_copies_and_built_ones_are_not(tmp_path):
    from helpers import warm_cache

    from fontsession.bench.common import Bench
    from fontsession.bench.copies import run_copies
    from fontsession.bench.corpus import load_corpus

    corpus = [f for f in load_corpus(Path(__file__).parent / "corpus") if f.id.startswith("inter-")]
    bench = Bench(None, str(warm_cache(tmp_path / "templates.sqlite")))
    rep = run_copies(bench, corpus, jobs=1, sets=("A",))
    (row,) = rep["rows"]
    cell = row["sets"]["A"]
    copied = {c["char"]: c for c in cell["copies"]}
    assert cell["checked"] > 150
    assert "&" in copied and copied["&"]["kind"] == "borrowed" and copied["&"]["iou"] >= COPY_IOU
    for built in "\u00b9\u00b2\u00b3\u00bc\u00bd\u00be$\u00f7":  # made from the font's own glyphs
        assert built not in copied
    assert rep["summary"]["A"]["fonts"] == 1
