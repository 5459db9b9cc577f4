"""The layers of the package hold (pyproject.toml's import-linter contracts), no module imports
itself in a circle, and the engine and the store never pull in the terminal app at run time."""

import pkgutil
import shutil
import subprocess
import sys
from pathlib import Path

import grimp
import pytest

import fontsession

ROOT = Path(__file__).resolve().parent.parent


def _lint_imports() -> list[str]:
    exe = Path(sys.executable).with_name("lint-imports")
    return [str(exe)] if exe.exists() else [shutil.which("lint-imports") or "lint-imports"]


def test_the_layers_contract_is_kept():
    out = subprocess.run(
        [*_lint_imports(), "--config", str(ROOT / "pyproject.toml"), "--no-cache"],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
    assert "0 broken" in out.stdout


def _cycles(graph) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan, iteratively)."""
    index, low, stack, on, found, counter = {}, {}, [], set(), [], [0]
    for root in sorted(graph.modules):
        if root in index:
            continue
        work = [(root, iter(sorted(graph.find_modules_directly_imported_by(root))))]
        index[root] = low[root] = counter[0]
        counter[0] += 1
        stack.append(root)
        on.add(root)
        while work:
            v, children = work[-1]
            for w in children:
                if w not in index:
                    index[w] = low[w] = counter[0]
                    counter[0] += 1
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(graph.find_modules_directly_imported_by(w)))))
                    break
                if w in on:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on.discard(w)
                        comp.append(w)
                        if w == v:
                            break
                    if len(comp) > 1:
                        found.append(sorted(comp))
    return found


def test_no_module_imports_itself_in_a_circle():
    assert _cycles(grimp.build_graph("fontsession")) == []


def test_the_cycle_finder_finds_a_cycle(tmp_path, monkeypatch):
    pkg = tmp_path / "circular_pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from . import b\n")
    (pkg / "b.py").write_text("def f():\n    from . import a\n")
    (pkg / "c.py").write_text("from . import a\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert _cycles(grimp.build_graph("circular_pkg", cache_dir=None)) == [["circular_pkg.a", "circular_pkg.b"]]


def _modules(*packages: str) -> list[str]:
    out = []
    for name in packages:
        mod = __import__(name, fromlist=["_"])
        out.append(name)
        if hasattr(mod, "__path__"):
            out += [m.name for m in pkgutil.walk_packages(mod.__path__, name + ".") if not m.name.endswith(".__main__")]
    return out


CORE = _modules(
    "fontsession.engine",
    "fontsession.store",
    "fontsession.pipeline",
    "fontsession.session",
    "fontsession.cli",
    "fontsession.bench.quality",
    "fontsession.bench.corpus",
)


def test_every_module_below_the_app_is_found():
    assert len(CORE) >= 50 and "fontsession.engine.glyphs.outline" in CORE and "fontsession.store.cache" in CORE
    assert not any(m.startswith("fontsession.tui") for m in CORE)


@pytest.mark.parametrize("package", ["fontsession.engine", "fontsession.store", "fontsession.cli"])
def test_importing_the_core_loads_no_textual(package):
    names = [m for m in CORE if m == package or m.startswith(package + ".")]
    code = (
        "import sys, importlib\n"
        f"for m in {names!r}: importlib.import_module(m)\n"
        "bad = [m for m in sys.modules if m == 'textual' or m.startswith('textual.') "
        "or m.startswith('fontsession.tui')]\n"
        "print(','.join(sorted(bad)))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "", f"{package} imported {out.stdout.strip()}"


def test_engine_sources_never_mention_the_tui_or_store():
    for path in Path(fontsession.__file__).parent.joinpath("engine").rglob("*.py"):
        text = path.read_text()
        for forbidden in (
            "import textual",
            "from textual",
            "fontsession.tui",
            "fontsession.store",
            "from ..tui",
            "from ..store",
            "from ...tui",
            "from ...store",
        ):
            assert forbidden not in text, f"{path.name} mentions {forbidden!r}"
