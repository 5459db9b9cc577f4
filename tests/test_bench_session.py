"""``fontsession bench session``'s report: every target line says truthfully whether the
figure meets it (issue 20: a 2.39 s ``fontsession add`` was printed with "(ok)" beside its
1.5 s target), and a baseline's figures are printed beside this code's."""

from __future__ import annotations

import pytest

from fontsession.bench import session as bench


def _report(add: float, cli: float, export: float, size: float = 3.7, ok: bool = True) -> dict:
    stage = {k: 0.01 for k in ("read", "convert", "rows", "style_match", "skeleton_match", "generate", "snapshot")}
    runs = [dict(stage, store=0.001, total=add + 0.01 * k, cpu=add) for k in range(bench.REPEATS)]
    return {
        "targets": bench.TARGETS,
        "size_mb": size,
        "open": {
            "cpu": 0.3,
            "file": 0.01,
            "templates": 0.3,
            "rows_and_current_revision": 0.05,
            "total": 0.36,
            "key_chars": 10,
            "glyphs": 207,
        },
        "add": [
            {
                "key_chars_before": n,
                "incremental": runs[0],
                "runs": runs,
                "total_min": add,
                "total_median": add + 0.01,
                "from_scratch": dict(stage, total=1.0, cpu=1.0),
                "estimate_incremental": 0.03,
                "estimate_from_scratch": 0.1,
                "same_weights": True,
            }
            for n in (1, 5, 10)
        ],
        "export": {
            ext: {"min": export, "median": export, "cpu_min": export, "cpu_median": export} for ext in ("otf", "ttf")
        },
        "cli_add": cli,
        "cli_add_min": cli,
        "cli_add_cpu": cli,
        "cli_add_ok": ok,
    }


def _targets(capsys, rep) -> list[str]:
    bench.print_report(rep)
    return [line for line in capsys.readouterr().out.splitlines() if "target" in line]


def test_a_missed_target_says_not_met_and_a_met_one_met(capsys):
    lines = _targets(capsys, _report(add=0.9, cli=2.39, export=0.25))
    cli = next(line for line in lines if line.startswith("fontsession add"))
    assert "2.39 s" in cli and "≤ 1.0 s" in cli and cli.endswith("NOT met") and "ok" not in cli
    adds = [line for line in lines if "add at" in line]
    assert len(adds) == 3 and all(line.endswith("NOT met") for line in adds)
    exports = [line for line in lines if line.startswith("export")]
    assert len(exports) == 2 and all(line.endswith(": met") for line in exports)
    lines = _targets(capsys, _report(add=0.2, cli=0.9, export=0.5))
    assert all(line.endswith(": met") for line in lines if "add at" in line or line.startswith("fontsession add"))
    assert all(line.endswith("NOT met") for line in lines if line.startswith("export"))


def test_a_failed_command_meets_no_target(capsys):
    lines = _targets(capsys, _report(add=0.2, cli=0.5, export=0.1, ok=False))
    cli = next(line for line in lines if line.startswith("fontsession add"))
    assert "FAILED" in cli and not cli.endswith(": met")


def test_the_baseline_is_printed_beside_this_code(capsys):
    rep = _report(add=0.25, cli=0.9, export=0.2)
    old = _report(add=1.15, cli=2.39, export=0.9)
    del old["export"], old["cli_add_min"]  # an older bench printed neither
    for a in old["add"]:
        del a["runs"], a["total_min"], a["total_median"]
    rep["baseline"] = dict(old, code="/somewhere/base")
    bench.print_report(rep)
    out = capsys.readouterr().out
    assert "/somewhere/base" in out
    assert "baseline 2.39 s" in out
    add10 = next(line for line in out.splitlines() if "add at 10" in line)
    assert "(baseline 1.150)" in add10 and add10.endswith(": met")


@pytest.mark.parametrize("value, verdict", [(0.3, "met"), (0.30001, "NOT met"), (None, "not measured")])
def test_verdict(value, verdict):
    assert bench.verdict(value, 0.3) == verdict
