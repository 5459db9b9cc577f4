"""The preview's sample text: the presets, and how a text is broken into lines.

The session keeps the text as a setting (``Session.sample_text``; None: the
default lines of :data:`~fontsession.tui.raster.PREVIEW_LINES`).  A text is
one line as typed; the preview breaks it at spaces (a long word anywhere)
into as many lines as set it largest in the room it has.
"""

from __future__ import annotations

import math
import textwrap

from fontsession.tui.raster import PREVIEW_LINES

#: (name, text) — None is the default lines (the alphabet, the figures and a pangram)
PRESETS: tuple[tuple[str, str | None], ...] = (
    ("default", None),
    ("alphabet", "ABCDEFGHIJKLMNOPQRSTUVWXYZ abcdefghijklmnopqrstuvwxyz"),
    ("pangram", "The quick brown fox jumps over the lazy dog"),
    ("Hamburgefonstiv", "Hamburgefonstiv"),
    ("spacing", "minimum HAVANA Typography"),
    ("figures and punctuation", "0123456789 .,:;!? \"'()[]{} &@#%*/+-=$€£ ¿¡«»"),
    # the sentence the completeness tests shape (tests/test_generate.py)
    ("Latin-1", "Hello, world! Ça va? Ñandú — 42% «déjà»"),
)

#: the most lines a text is broken into
MAX_LINES = 6
#: a word longer than this may be broken across lines
LONG_WORD = 30


def preset_index(text: str | None) -> int | None:
    """Which preset ``text`` is (None: none of them)."""
    for i, (_name, t) in enumerate(PRESETS):
        if (t or None) == (text or None):
            return i
    return None


def describe(text: str | None) -> str:
    """What the preview title calls the text."""
    i = preset_index(text)
    return PRESETS[i][0] if i is not None else "your text"


def line_choices(text: str | None) -> tuple[tuple[str, ...], ...]:
    """The arrangements of ``text`` the preview tries (one to :data:`MAX_LINES` lines)."""
    if not text or not text.strip():
        return PREVIEW_LINES
    text = " ".join(text.split())
    # words stay whole unless one is too long for any line of a narrow preview
    longest = max(len(w) for w in text.split())
    split = longest > LONG_WORD
    lo = max(math.ceil(len(text) / MAX_LINES), 1 if split else longest)
    step = max((len(text) - lo) // 60, 1)  # some sixty line lengths at most
    out: list[tuple[str, ...]] = []
    for width in range(len(text), lo - 1, -step):
        lines = tuple(textwrap.wrap(text, width=width, break_long_words=split, break_on_hyphens=False))
        if lines and len(lines) <= MAX_LINES and lines not in out:
            out.append(lines)
    return tuple(out) or ((text,),)
