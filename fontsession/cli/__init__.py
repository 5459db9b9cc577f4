"""The headless command line (DESIGN.md §5): :mod:`.main` is the command table, :mod:`.fonts`
the commands that need no session, :mod:`.session` the session commands.

Every user mistake surfaces as a :class:`~fontsession.errors.FontsessionError` and becomes one
line on stderr with exit status 1 — never a traceback.
"""

from .main import main

__all__ = ["main"]
