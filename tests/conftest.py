"""Make ``tests/helpers.py`` importable as ``helpers`` from every test folder.

With no ``__init__.py`` pytest only puts each test file's own folder on
``sys.path``; the shared helpers live one level up for ``tests/engine`` and
``tests/store``, so this folder is added here, however pytest is started.
"""

import sys
from pathlib import Path

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:
    sys.path.insert(0, _HERE)


import pytest  # noqa: E402


@pytest.fixture(scope="session")
def small_templates(tmp_path_factory):
    """(template folder, warm template cache) shared by the session tests: converted once."""
    from helpers import small_template_dir, warm_cache

    from fontsession import pipeline
    from fontsession.store.cache import TemplateCache

    root = tmp_path_factory.mktemp("session-templates")
    folder = small_template_dir(root / "templates")
    cache = warm_cache(root / "templates.sqlite")
    with TemplateCache(cache) as c:
        pipeline.load_templates(folder, c)
    return folder, cache
