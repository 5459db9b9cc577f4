"""Is a font's lowercase drawn as its capitals?  (All-caps and small-caps faces.)

Bebas Neue and Bungee map ``a`` to a component of ``A``; Permanent Marker
draws its lowercase as small capitals.  Such a font's ``a`` is an example of
its capital ``A`` (scaled to cap height), and a font generated from it should
be all caps as well.

The test is on letters whose lowercase differs from the capital in every
ordinary design (``a b d e g h n q r t``): each lowercase outline, scaled
about the baseline to its capital's height and aligned at the left, is
compared with the capital by the intersection over union of their ink on a
grid.  Over the bundled templates the median of these is at most 0.63 (heavy
condensed faces come closest); an all-caps or small-caps face scores ≥ 0.94.
"""

from __future__ import annotations

import weakref

import numpy as np

from fontsession.engine.glyphs.outline import Outline, points_inside, polygons

#: Letters whose lowercase and capital differ in ordinary designs.
DISTINCT = "abdeghnqrt"
#: Median similarity above which the lowercase is taken to be capitals.
THRESHOLD = 0.85
#: Fewest of :data:`DISTINCT` the font must have to be judged at all.
MIN_LETTERS = 5
_GRID = 32


def _ink(polys: list[np.ndarray], pts: np.ndarray) -> np.ndarray:
    return points_inside(pts, polys)


def similarity(lower: Outline, upper: Outline) -> float:
    """IoU of ``lower`` scaled to ``upper``'s height (both aligned at their left edge)."""
    bl, bu = lower.bounds(), upper.bounds()
    if bl is None or bu is None or bl[3] <= 0 or bu[3] <= 0:
        return 0.0
    s = bu[3] / bl[3]
    pl = [(p - (bl[0], 0.0)) * s for p in polygons(lower)]
    pu = [p - (bu[0], 0.0) for p in polygons(upper)]
    width = max((bl[2] - bl[0]) * s, bu[2] - bu[0])
    xs = np.linspace(0.0, width, _GRID)
    ys = np.linspace(min(bl[1] * s, bu[1]), max(bl[3] * s, bu[3]), _GRID)
    grid = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    a, b = _ink(pl, grid), _ink(pu, grid)
    union = int((a | b).sum())
    return float((a & b).sum()) / union if union else 0.0


_ANSWERS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def lowercase_is_capitals(font) -> bool:
    """Whether ``font`` (a :class:`.outline.FontSource`) draws its lowercase as capitals
    (all caps, small caps); asked once per font."""
    if font not in _ANSWERS:
        _ANSWERS[font] = _lowercase_is_capitals(font)
    return _ANSWERS[font]


def _lowercase_is_capitals(font) -> bool:
    from fontsession.errors import FontsessionError

    letters = [ch for ch in DISTINCT if font.has(ch) and font.has(ch.upper())]
    scores = []
    for ch in letters:
        try:
            scores.append(similarity(font.outline(ch), font.outline(ch.upper())))
        except FontsessionError:
            continue
        # Stop once half the letters the font has fall short: the median can
        # no longer reach the threshold (an ordinary font: after five).
        if sum(x < THRESHOLD for x in scores) > len(letters) // 2:
            return False
    return len(scores) >= MIN_LETTERS and float(np.median(scores)) >= THRESHOLD
