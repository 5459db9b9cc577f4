"""Completion of the file part of a SPEC (``FONTFILE:CHARS`` or ``CHAR=FILE.svg``)."""

from __future__ import annotations

import os
from pathlib import Path

from textual.suggester import Suggester

FONT_SUFFIXES = (".ttf", ".otf", ".woff", ".woff2", ".ufo")
DRAWING_SUFFIXES = (".svg",)


def split_spec(value: str) -> tuple[str, str, str]:
    """(before, path, after) of a SPEC being typed: the path is what completion works on."""
    if len(value) >= 2 and value[1] == "=":
        return value[:2], value[2:], ""
    path, sep, chars = value.rpartition(":")
    if sep and not (len(path) == 1 and path.isalpha() and os.name == "nt"):
        return "", path, sep + chars
    return "", value, ""


def complete_path(partial: str) -> str | None:
    """The first existing path that starts with ``partial`` (folders end with /)."""
    if not partial:
        return None
    p = Path(os.path.expanduser(partial))
    parent, stem = (p, "") if partial.endswith(os.sep) else (p.parent, p.name)
    try:
        names = sorted(n for n in os.listdir(parent) if n.startswith(stem) and not n.startswith("."))
    except OSError:
        return None
    for name in names:
        full = parent / name
        if full.is_dir() and full.suffix.lower() != ".ufo":
            cand = str(full) + os.sep
        elif full.suffix.lower() in FONT_SUFFIXES + DRAWING_SUFFIXES:
            cand = str(full)
        else:
            continue
        if partial.startswith("~"):
            cand = "~" + cand[len(os.path.expanduser("~")) :]
        elif not os.path.isabs(partial) and str(parent) == ".":
            cand = cand[2:] if cand.startswith("./") else cand
        return cand
    return None


class SpecSuggester(Suggester):
    """Suggests the rest of the file name while the path part of a SPEC is typed."""

    def __init__(self) -> None:
        super().__init__(use_cache=False, case_sensitive=True)

    async def get_suggestion(self, value: str) -> str | None:
        before, path, after = split_spec(value)
        if after:  # already typing the characters
            return None
        done = complete_path(path)
        return before + done if done and done != path else None
