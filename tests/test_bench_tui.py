"""``fontsession bench tui``'s report: every line gives its target and says truthfully whether
the median meets it (the figures themselves are the benchmark's; nothing here times anything)."""

from __future__ import annotations

from fontsession.bench import tui as bench


def _report(overview: float, sixel: float) -> dict:
    figures = {
        "edit_key_to_preview": ([0.8, 0.9, 2.5], bench.TARGETS["edit"]),
        "edit_release_to_preview": ([2.3, 2.4, 0.1], bench.TARGETS["edit"]),
        "overview_open": ([overview] * 3, bench.TARGETS["overview"]),
        "sample_text_key_braille": ([0.04, 0.05, 0.3], bench.TARGETS["sample_text"]),
        "sample_text_preset_braille": ([0.05], bench.TARGETS["sample_text"]),
        "sample_text_key_sixel": ([sixel] * 15, bench.TARGETS["sample_text"]),
        "sample_text_preset_sixel": ([sixel], bench.TARGETS["sample_text"]),
        "open_to_first_screen": ([0.4], bench.TARGETS["open"]),
    }
    rep = {"size": "120x40"}
    for name, (times, target) in figures.items():
        rep[name] = bench._figure(times, target, key_chars=5, **({"glyphs": 207} if name == "overview_open" else {}))
    return rep


def _lines(capsys, rep) -> dict[str, str]:
    bench.print_bench(rep)
    out = capsys.readouterr().out.splitlines()
    return {title: next(line for line in out if line.startswith(title)) for _name, title in bench.LINES}


def test_every_line_says_met_or_not_met_by_its_median(capsys):
    rep = _report(overview=0.61, sixel=0.08)
    lines = _lines(capsys, rep)
    assert len(lines) == len(bench.LINES)
    overview = lines["g → glyph overview drawn"]
    assert "median 0.610 s" in overview and "207 glyphs" in overview and overview.endswith("≤ 0.5 s: NOT met")
    assert lines["sample text: a key → preview (Sixel)"].endswith("≤ 0.1 s: met")
    assert "over 15 keys" in lines["sample text: a key → preview (Sixel)"]
    # the median decides, the maximum is shown beside it
    edit = lines["key press → preview (nudge)"]
    assert "median 0.900 s, max 2.500 s" in edit and edit.endswith("≤ 2.2 s: met")
    assert lines["mouse release → preview (drag)"].endswith("≤ 2.2 s: NOT met")
    assert rep["overview_open"]["met"] is False and rep["sample_text_key_sixel"]["met"] is True
    assert rep["edit_release_to_preview"]["met"] is False


def test_a_figure_is_judged_as_it_is_printed(capsys):
    """To the millisecond: the text and the JSON never disagree."""
    rep = _report(overview=bench.TARGETS["overview"], sixel=0.1004)
    lines = _lines(capsys, rep)
    assert lines["g → glyph overview drawn"].endswith(": met") and rep["overview_open"]["met"] is True
    sixel = lines["sample text: ↓ preset → preview (Sixel)"]
    assert "median 0.100 s" in sixel and sixel.endswith(": met") and rep["sample_text_preset_sixel"]["met"]
    rep = _report(overview=0.5006, sixel=0.1)
    lines = _lines(capsys, rep)
    assert lines["g → glyph overview drawn"].endswith(
        "0.501 s, max 0.501 s over 3 runs (5 key chars, 207 glyphs); target ≤ 0.5 s: NOT met"
    )
    assert rep["overview_open"]["met"] is False
