"""Shared set-up for the terminal app's tests (coroutines run by pytest-asyncio, auto mode)."""

import sys
from pathlib import Path

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:
    sys.path.insert(0, _HERE)
