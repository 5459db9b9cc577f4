"""bench fidelity's summary and its targets (issue 19), on rows whose answers are known."""

from __future__ import annotations

import pytest

from fontsession.bench.fidelity import FIDELITY_SETS, high_contrast, parse_sets, summarise, targets
from fontsession.bench.typometry import PARAMETERS
from fontsession.errors import SpecError


def _set(err: float, near_err: float, iou: float, near_iou: float, contrast: float | None = None) -> dict:
    errors = dict.fromkeys(PARAMETERS, err)
    near = dict.fromkeys(PARAMETERS, near_err)
    if contrast is not None:
        errors["contrast"] = contrast
    return {
        "errors": errors,
        "nearest": {"template": "t", "errors": near},
        "best": dict.fromkeys(PARAMETERS, 0.0),
        "iou": iou,
        "nearest_iou": near_iou,
        "regret": iou - near_iou,
    }


def _row(font: str, category: str, sets: dict, truth_contrast: float = 0.8) -> dict:
    return {"font": font, "category": category, "sets": sets, "truth": {"contrast": {"contrast:o": truth_contrast}}}


def _by_name(ts: list[dict]) -> dict[str, dict]:
    return {t["target"]: t for t in ts}


def test_targets_say_met_only_where_the_figures_meet_them():
    rows = [
        _row("good-sans", "sans", {c: _set(0.02, 0.10, 0.80, 0.70) for c in FIDELITY_SETS}),
        _row("fair-serif", "serif", {c: _set(0.04, 0.10, 0.75, 0.70) for c in FIDELITY_SETS}),
        # a high-contrast serif whose contrast is far off, and whose IoU from H loses
        _row(
            "didone",
            "serif",
            {
                **{c: _set(0.03, 0.10, 0.70, 0.68, contrast=0.25) for c in FIDELITY_SETS},
                "H": _set(0.03, 0.10, 0.60, 0.70),
            },
            truth_contrast=0.3,
        ),
    ]
    sm = summarise(rows, FIDELITY_SETS)
    ts = _by_name(targets(sm, rows))
    assert ts["stem ends from A ≤ ½ nearest"]["met"]  # median 0.03 ≤ 0.05
    assert ts["contrast from A ≤ 0.03"]["met"] is False  # median of 0.02, 0.04, 0.25 is 0.04
    hc = ts["contrast from A ≤ 0.10 on every display and high-contrast serif (1)"]
    assert hc["met"] is False and "didone" in hc["figure"]
    assert ts["regret from A: no font below −0.02"]["met"]
    # the didone from H is 0.10 below its nearest template: 2 of 3 fonts beat theirs
    from_h = ts["from H alone: beats the nearest template on ≥ 90% of fonts"]
    assert from_h["met"] is False and from_h["figure"].startswith("2/3")
    assert ts["from A alone: beats the nearest template on ≥ 90% of fonts"]["met"]
    assert ts["every category beats the nearest template from A"]["met"]
    # eight letters gave the same IoU as four: not more
    assert ts["IoU from eight > from four"]["met"] is False
    assert sm["AKMg"]["iou"]["mean"] == pytest.approx((0.80 + 0.75 + 0.70) / 3, abs=1e-4)


def test_a_set_not_run_leaves_its_targets_out():
    rows = [_row("x", "sans", {"A": _set(0.02, 0.1, 0.8, 0.7)})]
    names = [t["target"] for t in targets(summarise(rows, ("A",)), rows)]
    assert names and all("AKMg" not in n and "eight" not in n and "from H" not in n for n in names)


def test_high_contrast_is_display_or_a_serif_with_thin_strokes_under_half():
    assert high_contrast(_row("d", "display", {}, truth_contrast=0.9))
    assert high_contrast(_row("s", "serif", {}, truth_contrast=0.4))
    assert not high_contrast(_row("s", "serif", {}, truth_contrast=0.6))
    assert not high_contrast(_row("g", "sans", {}, truth_contrast=0.3))


def test_sets_are_letters_each_once():
    assert parse_sets(None) == FIDELITY_SETS
    assert parse_sets("A, AKMg,g") == ("A", "AKMg", "g")
    for bad in ("A,1", "AA", "A,A", " , "):
        with pytest.raises(SpecError):
            parse_sets(bad)
