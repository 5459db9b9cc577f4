"""The engine and the store never pull in the terminal app (STYLE.md: harlequin's test)."""

import subprocess
import sys

import pytest

CORE = [
    "fontsession.engine.glyphs.outline", "fontsession.engine.conversion.convert", "fontsession.engine.conversion.fitting",
    "fontsession.engine.conversion.correspondence", "fontsession.engine.blending.estimate", "fontsession.engine.blending.morph",
    "fontsession.engine.blending.synthesis", "fontsession.engine.blending.transfer", "fontsession.engine.conversion.templates",
    "fontsession.engine.output.drawing", "fontsession.engine.glyphs.svg_import", "fontsession.engine.output.specimen",
    "fontsession.store.cache", "fontsession.store.template_db", "fontsession.pipeline", "fontsession.cli",
    "fontsession.session", "fontsession.store.session_file",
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

    for path in Path(engine.__file__).parent.rglob("*.py"):
        text = path.read_text()
        for forbidden in ("import textual", "from textual", "fontsession.tui", "from ..tui", "from ..store", "from ...tui", "from ...store",
                          "fontsession.store"):
            assert forbidden not in text, f"{path.name} mentions {forbidden!r}"
