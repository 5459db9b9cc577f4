"""``fontsession bench fuzz``: fonts and drawings a person can make by accident, and what becomes of them.
"""

from __future__ import annotations

from pathlib import Path


def measure_fonts(paths) -> dict[str, tuple[float, str]]:
    """The largest of every :mod:`~fontsession.engine.glyphs.limits` measure over every character
    of the fonts at ``paths``: ``{measure: (value, "font:char")}`` (what :data:`limits.MEASURED` holds)."""
    from fontTools.pens.recordingPen import DecomposingRecordingPen

    from ..engine.glyphs import limits
    from ..engine.glyphs.outline import _remove_overlaps, _scaled, open_font

    best: dict[str, tuple[float, str]] = {}
    for path in paths:
        src = open_font(path)
        backend = src._backend()
        for code, name in sorted(backend.cmap.items()):
            rec = DecomposingRecordingPen(backend.glyph_set, skipMissingComponents=True, reverseFlipped=True)
            try:
                backend.glyph_set[name].draw(rec)
            except Exception:
                continue
            if not any(op in ("lineTo", "curveTo", "qCurveTo") for op, _ in rec.value):
                continue
            size = limits.measure(rec.value)
            merged = _remove_overlaps(rec.value)
            after = limits.measure(merged, with_crossings=False)
            label = f"{Path(path).name}:{chr(code)}"
            for key, v in (("points", max(size.points, after.points)),
                           ("segments", max(size.segments, after.segments)),
                           ("contours", max(size.contours, after.contours)), ("crossings", size.crossings),
                           ("length", limits.length(_scaled(merged, src.scale))),
                           ("widths", limits.widths(merged))):
                if v > best.get(key, (-1, ""))[0]:
                    best[key] = (v, label)
    return best


def default_fonts() -> list[Path]:
    """The bundled templates and the held-out corpus (when the checkout has it)."""
    root = Path(__file__).resolve().parents[2]
    dirs = [root / "templates" / "fonts", root / "tests" / "corpus" / "fonts"]
    return sorted(f for d in dirs if d.is_dir() for f in d.iterdir()
                  if f.suffix.lower() in (".woff2", ".woff", ".ttf", ".otf"))
