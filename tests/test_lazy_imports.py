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


def _imported(code: str) -> set[str]:
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return set(out.stdout.split())


def test_a_command_line_declares_only_its_own_arguments():
    """Parsing ``fontsession add …`` imports no bench module (declaring ``bench``'s
    arguments imports the bench package: a tenth of a second of every command)."""
    code = (
        "import sys, fontsession.cli.main\nm = sys.modules['fontsession.cli.main']\n"
        "m.build_parser('add').parse_args(['add', 'x.fontsession', 'f.otf:A'])\n"
        "print(' '.join(n for n in sys.modules if n.startswith('fontsession.bench')) or 'none')"
    )
    assert _imported(code) == {"none"}


def test_the_snapshot_codec_needs_no_font_writer():
    """A session's snapshot is encoded without the font writer (fontbuild, curves, kerning):
    ``fontsession add`` writes no font."""
    code = (
        "import sys, fontsession.store.snapshot\n"
        "print(' '.join(n for n in sys.modules if n.startswith('fontsession.engine.output.')))"
    )
    assert _imported(code) == {"fontsession.engine.output.spec"}
