"""Kerning: the spec's character pairs as glyph pairs, grouped into classes and
written as a feaLib ``kern`` feature (GPOS in OTF and TTF, features.fea in a UFO)."""

from __future__ import annotations

import numpy as np
from fontTools.misc.roundTools import otRound

from fontsession.errors import FontsessionError

#: Kerning values within this many font units per 1000 of the em count as
#: equal when glyphs are grouped into kerning classes (:func:`kern_feature`):
#: half a percent of the em, the grid designers kern on.  Exact classes made
#: the GPOS of a blend of ten templates 54 KB where this gives 26 KB.
KERN_CLASS_TOLERANCE = 5


def kerning_pairs(pairs, cmap: dict[int, str]) -> dict[tuple[str, str], int]:
    """(left glyph, right glyph) -> value in font units for the spec's
    ``(left char, right char, value)`` pairs; pairs of zero value or with a
    character the ``cmap`` lacks are left out."""
    kerning: dict[tuple[str, str], int] = {}
    for pair in pairs:
        try:
            left, right, value = pair
            value = otRound(float(value))
        except (TypeError, ValueError):
            raise FontsessionError(f"kerning pair {pair!r} is not (left, right, value)") from None
        pair_names = [cmap.get(ord(c)) if isinstance(c, str) and len(c) == 1 else None for c in (left, right)]
        if value and None not in pair_names:
            kerning[(pair_names[0], pair_names[1])] = value
    return kerning


def kern_feature(kerning: dict[tuple[str, str], int], order: list[str], tolerance: int = 0) -> str:
    """A feaLib ``kern`` feature for glyph-pair values, as class kerning.

    Left glyphs whose rows agree (within ``tolerance`` font units against
    every right glyph: ``A`` and its accented forms, usually) share a left
    class, right glyphs whose columns agree a right class; every non-zero
    class pair is one ``pos @L @R v;``, its value the class's first member's.
    With ``tolerance`` 0 the factorisation is exact; above it no pair moves
    by more than ``tolerance`` — a blend of many templates gives values that
    differ by a unit everywhere, and exact classes would then be nearly one
    per glyph, the class matrix (and the font) several times larger.
    """
    rank = {name: i for i, name in enumerate(order)}
    lefts = sorted({a for (a, _) in kerning}, key=rank.get)
    rights = sorted({b for (_, b) in kerning}, key=rank.get)
    li = {a: i for i, a in enumerate(lefts)}
    ri = {b: j for j, b in enumerate(rights)}
    m = np.zeros((len(lefts), len(rights)), dtype=np.int64)
    for (a, b), v in kerning.items():
        m[li[a], ri[b]] = v

    def classes(rows: np.ndarray) -> list[list[int]]:
        """Greedy grouping: each row joins the first class whose first row it is within tolerance of."""
        reps: list[int] = []
        groups: list[list[int]] = []
        for i in range(len(rows)):
            if reps:
                ok = np.flatnonzero(np.abs(rows[reps] - rows[i]).max(axis=1) <= tolerance)
                if len(ok):
                    groups[ok[0]].append(i)
                    continue
            reps.append(i)
            groups.append([i])
        return groups

    row_groups = classes(m)
    reduced = m[[g[0] for g in row_groups]]
    col_groups = classes(reduced.T)
    lines = []
    for j, members in enumerate(col_groups):
        lines.append(f"@kR{j} = [{' '.join(rights[k] for k in members)}];")
    body = []
    for i, members in enumerate(row_groups):
        lines.append(f"@kL{i} = [{' '.join(lefts[k] for k in members)}];")
        for j, cols in enumerate(col_groups):
            v = int(reduced[i, cols[0]])
            if v:
                body.append(f"    pos @kL{i} @kR{j} {v};")
    return "\n".join(lines + ["feature kern {"] + body + ["} kern;", ""])


def kern_tolerance(upm: int) -> int:
    """:data:`KERN_CLASS_TOLERANCE` in the units of an em of ``upm``."""
    return int(round(KERN_CLASS_TOLERANCE * upm / 1000))
