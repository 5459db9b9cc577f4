"""Vertical metrics, the ``OS/2`` values and the caret slope (DESIGN.md §7).

Vertical metrics: one ascender and descender everywhere (``hhea``,
``sTypo*``, ``usWin*``, as FontBakery asks): the spec's, widened to every
glyph's bounds so that nothing clips on Windows; the typo and hhea line gap
make the line 1.2 em where the glyphs allow, and ``USE_TYPO_METRICS`` is
set, so every platform spaces lines alike.
"""

from __future__ import annotations

import math

from fontTools.misc.roundTools import otRound

from fontsession.engine.output.names import VENDOR_ID, Names
from fontsession.engine.output.spec import FontSpec
from fontsession.errors import FontsessionError


def font_metrics(spec: FontSpec, bounds: dict[str, tuple | None], fixed_pitch: bool) -> dict[str, int]:
    """The font's metrics: the spec's, the vertical ones widened to the glyphs'
    ``bounds`` (glyph name -> box or None); ``fixed_pitch`` for a monospaced font."""
    upm = int(spec.units_per_em)
    boxes = [b for b in bounds.values() if b is not None]
    y_max = max([b[3] for b in boxes], default=spec.ascender)
    y_min = min([b[1] for b in boxes], default=spec.descender)
    asc = max(int(spec.ascender), math.ceil(y_max), 0)
    desc = min(int(spec.descender), math.floor(y_min), 0)
    typo_gap = max(0, otRound(1.2 * upm) - (asc - desc))
    win_ascent, win_descent = asc, -desc
    hhea_gap = typo_gap
    metrics = dict(
        ascender=asc,
        descender=desc,
        typo_gap=typo_gap,
        win_ascent=win_ascent,
        win_descent=win_descent,
        hhea_gap=hhea_gap,
        cap_height=int(spec.cap_height),
        x_height=int(spec.x_height),
        upm=upm,
        width_class=int(spec.width_class),
        italic_angle=float(spec.italic_angle),
        fixed_pitch=int(fixed_pitch),
    )
    if not 1 <= metrics["width_class"] <= 9:
        raise FontsessionError(f"width class {spec.width_class!r} is not in 1–9")
    if not (math.isfinite(metrics["italic_angle"]) and -60 < metrics["italic_angle"] < 60):
        raise FontsessionError(f"italic angle {spec.italic_angle!r} is not in −60–60 degrees")
    return metrics


def os2_values(names: Names, metrics: dict[str, int]) -> dict:
    """FontBuilder.setupOS2 arguments for these names and metrics."""
    m, n = metrics, names
    upm = m["upm"]
    fs_selection = 0x80  # USE_TYPO_METRICS
    if n.italic:
        fs_selection |= 0x01
    if n.bold:
        fs_selection |= 0x20
    if not (n.italic or n.bold):
        fs_selection |= 0x40  # REGULAR
    script_x, script_y = otRound(0.65 * upm), otRound(0.6 * upm)
    stroke = otRound(0.05 * upm)
    return dict(
        version=4,
        usWeightClass=n.weight,
        usWidthClass=m["width_class"],
        fsType=0,
        fsSelection=fs_selection,
        achVendID=VENDOR_ID,
        sTypoAscender=m["ascender"],
        sTypoDescender=m["descender"],
        sTypoLineGap=m["typo_gap"],
        usWinAscent=m["win_ascent"],
        usWinDescent=m["win_descent"],
        sxHeight=m["x_height"],
        sCapHeight=m["cap_height"],
        ySubscriptXSize=script_x,
        ySubscriptYSize=script_y,
        ySubscriptYOffset=otRound(0.075 * upm),
        ySuperscriptXSize=script_x,
        ySuperscriptYSize=script_y,
        ySuperscriptYOffset=otRound(0.35 * upm),
        yStrikeoutSize=stroke,
        yStrikeoutPosition=otRound(0.5 * m["x_height"] + 0.5 * stroke),
        usDefaultChar=0,
        usBreakChar=0x20,
        usMaxContext=0,
    )


def caret_slope(angle: float, upm: int) -> tuple[int, int]:
    """hhea caretSlopeRise and caretSlopeRun for an italic angle in degrees."""
    if not angle:
        return 1, 0
    return upm, otRound(-upm * math.tan(math.radians(angle)))
