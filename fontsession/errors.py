"""One error type a person can read.

Every mistake a user can make (a file that is not a font, a character the font
lacks, a session file that is not a session) raises a :class:`FontsessionError`
subclass.  The command line turns it into one line on stderr and a non-zero
exit status; it never shows a traceback for the user's own mistake.
"""

from __future__ import annotations


class FontsessionError(Exception):
    """Base class: ``str(error)`` is the one line shown to the user."""

    def __init__(self, message: str, *, where: str | None = None):
        self.message = message
        self.where = where
        super().__init__(f"{where}: {message}" if where else message)


class FontFileError(FontsessionError):
    """A font file that cannot be read (missing, not a font, broken)."""


class GlyphError(FontsessionError):
    """A character that is missing from a font, or whose outline is unusable."""


class SpecError(FontsessionError):
    """A SPEC on the command line that cannot be understood."""


class TemplateError(FontsessionError):
    """The template database (catalog, skeleton models) is broken."""


class StoreError(FontsessionError):
    """A cache or session file that cannot be opened or is not ours."""
