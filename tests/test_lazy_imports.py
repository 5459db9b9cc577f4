"""Nothing heavy is imported before it is needed (issue 20): the pipeline and the command line
load no scipy and no sqlite-utils until an estimate, a synthesis or a cache write asks for them."""

import subprocess
import sys

import pytest

HEAVY = ("scipy", "sqlite_utils", "textual")


@pytest.mark.parametrize("module", ["fontsession.pipeline", "fontsession.cli.main", "fontsession.store.template_db"])
def test_importing_loads_nothing_heavy(module):
    code = f"import sys, {module}\nprint(sorted({{m.split('.')[0] for m in sys.modules}} & {set(HEAVY)!r}))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]", f"{module} imports {out.stdout.strip()}"


def test_the_check_sees_a_heavy_import():
    code = "import sys, scipy.special\nprint('scipy' in {m.split('.')[0] for m in sys.modules})"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.strip() == "True"
