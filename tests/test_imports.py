"""The engine and the store never pull in the terminal app (STYLE.md: harlequin's test)."""

import subprocess
import sys

import pytest

CORE = [
    "fontsession.engine.outline", "fontsession.engine.convert", "fontsession.engine.fitting",
    "fontsession.engine.correspondence", "fontsession.engine.estimate", "fontsession.engine.morph",
    "fontsession.engine.synthesis", "fontsession.engine.transfer", "fontsession.engine.templates",
    "fontsession.engine.drawing", "fontsession.engine.svg_import", "fontsession.engine.specimen",
    "fontsession.store.cache", "fontsession.store.template_db", "fontsession.pipeline", "fontsession.cli",
]


@pytest.mark.parametrize("module", CORE)
def test_core_imports_without_textual(module):
    code = (
        "import sys, importlib; importlib.import_module(%r); "
        "bad = [m for m in sys.modules if m == 'textual' or m.startswith('textual.') "
        "or m == 'fontsession.tui' or m.startswith('fontsession.tui.')]; print(','.join(bad))"
    ) % module
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "", f"{module} imported {out.stdout.strip()}"


def test_engine_sources_never_mention_the_tui_or_store():
    from pathlib import Path

    import fontsession.engine as engine

    for path in Path(engine.__file__).parent.glob("*.py"):
        text = path.read_text()
        for forbidden in ("import textual", "from textual", "fontsession.tui", "from ..tui", "from ..store",
                          "fontsession.store"):
            assert forbidden not in text, f"{path.name} mentions {forbidden!r}"
