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
