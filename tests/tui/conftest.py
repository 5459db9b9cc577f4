"""Shared set-up for the terminal app's tests (coroutines run by pytest-asyncio, auto mode).

``tui_env``: a small template database (four bundled fonts copied into a
temporary folder) and its own template cache, built once for the run, so
the app's tests stay fast and never touch the user's cache.  The recent
sessions list goes to a temporary ``XDG_STATE_HOME``.
"""

import shutil
import sys
from pathlib import Path

import pytest

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:
    sys.path.insert(0, _HERE)

from helpers import FONTS, warm_cache  # noqa: E402

TEMPLATE_IDS = (
    "roboto-latin-400-normal",
    "lora-latin-400-normal",
    "roboto-latin-900-normal",
    "abril-fatface-latin-400-normal",
)


@pytest.fixture(scope="session")
def tui_env(tmp_path_factory):
    root = tmp_path_factory.mktemp("tui-templates")
    tdir = root / "fonts"
    tdir.mkdir()
    for tid in TEMPLATE_IDS:
        shutil.copy(FONTS / f"{tid}.woff2", tdir)
    cache = warm_cache(root / "templates.sqlite")
    # build the cache once (the first Session that loads templates converts them)
    from fontsession.session import Session

    with Session.create(root / "warm.fontsession", templates=tdir, cache=cache) as s:
        assert s.templates.set.n > 0  # loaded (and cached) once for every test
    return {"templates": tdir, "cache": cache}


@pytest.fixture(autouse=True)
def _state_home(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))


@pytest.fixture
def session_path(tmp_path):
    return tmp_path / "work.fontsession"
