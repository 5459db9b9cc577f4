"""The edits of a key character: move a skeleton vertex, move an outline point, assign a
stretch of outline to a skeleton element, transform the outline.

Each edit makes a new version of the key character from the current one
(:mod:`fontsession.session.keychars`), appends its entry to the version's
edit log, and commits it as one revision.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

from ..engine.conversion.corrections import Corrections, element_names
from ..engine.glyphs import edit
from ..errors import GlyphError, SpecError
from .keychars import KeyChars, Version, prior_position, variant_models
from .revisions import Revision

__all__ = ["Edits"]

#: ``commit(message, change, seconds)``: one revision from ``change(key_versions)``.
Commit = Callable[[str, Callable[[dict], dict], dict], Revision]


class Edits:
    """The four edits, each one revision made by ``commit``."""

    def __init__(self, keys: KeyChars, commit: Commit):
        self.keys = keys
        self.commit = commit

    def _edit(self, char: str, message: str, make) -> Revision:
        """A new version of ``char`` from ``make(old version)`` → (outline, corrections, edit)."""
        current = self.keys.graph.key_versions()
        old = self.keys.version(current[char]) if char in current else None
        if old is None:
            self.keys.key_char(char)  # raises the readable error
        t0 = time.perf_counter()
        outline, corrections, entry = make(old)
        v = self.keys.new_version(
            char,
            source=old.source,
            sha256=old.sha256,
            given=old.given,
            outline=outline,
            frame=old.frame,
            corrections=corrections,
            edits=old.edits + [entry],
            parent=old.id,
            path=old.path,
            kind=old.kind,
        )

        def change(keys):
            keys[char] = self.keys.store(v)
            return keys

        rev = self.commit(message, change, {"convert": time.perf_counter() - t0})
        rev.seconds["total"] = time.perf_counter() - t0
        return rev

    def move_vertex(self, char: str, name: str, dx: float, dy: float) -> Revision:
        dx, dy = _finite(dx, "DX"), _finite(dy, "DY")
        kc = self.keys.key_char(char)

        def make(old: Version):
            names = _vertex_names(char, old.variant)
            if name not in names:
                raise GlyphError(f"{char!r} has no skeleton vertex {name!r} (its vertices: {', '.join(names)})")
            if name in kc.vertices:
                x, y = kc.vertices[name]
            else:
                x, y = prior_position(char, old, name)
            cap = old.cap_height
            corr = old.corrections.pin(name, (x + dx) / cap, (y + dy) / cap)
            return old.outline, corr, ["move-vertex", name, dx, dy]

        return self._edit(char, f"edit {char}: move vertex {name} by ({dx:g}, {dy:g})", make)

    def move_point(self, char: str, contour: int, index: int, dx: float, dy: float) -> Revision:
        dx, dy = _finite(dx, "DX"), _finite(dy, "DY")
        self.keys.key_char(char)

        def make(old: Version):
            outline = edit.move_point(old.outline, int(contour), int(index), dx, dy)
            return outline, old.corrections, ["move-point", int(contour), int(index), dx, dy]

        return self._edit(char, f"edit {char}: move point {contour}/{index} by ({dx:g}, {dy:g})", make)

    def assign(self, char: str, contour: int, start: int, end: int, element: str) -> Revision:
        kc = self.keys.key_char(char)
        element = (element or "").strip().replace("–", "-")
        contour, start, end = int(contour), int(start), int(end)

        def make(old: Version):
            if not element:
                raise GlyphError("an empty assignment: name the skeleton vertex or edge the stretch belongs to")
            if not 0 <= contour < len(kc.contours):
                raise GlyphError(f"there is no contour {contour} (the outline has {len(kc.contours)})")
            n = len(kc.contours[contour])
            for what, i in (("START", start), ("END", end)):
                if not 0 <= i < n:
                    raise GlyphError(f"{what} {i} is out of range: contour {contour} has points 0–{n - 1}")
            names = _element_names(char, old.variant)
            if element not in names:
                raise GlyphError(
                    f"{char!r} has no skeleton vertex or edge {element!r} (its elements: {', '.join(names)})"
                )
            rest = tuple(a for a in old.corrections.assignments if tuple(a[:3]) != (contour, start, end))
            corr = Corrections(vertices=old.corrections.vertices, assignments=rest + ((contour, start, end, element),))
            return old.outline, corr, ["assign", contour, start, end, element]

        return self._edit(char, f"edit {char}: assign {contour}/{start}–{end} to {element}", make)

    def transform(self, char: str, scale=(1.0, 1.0), slant: float = 0.0, weight: float = 0.0) -> Revision:
        if isinstance(scale, (int, float)):
            scale = (float(scale), float(scale))
        sx, sy = (float(scale[0]), float(scale[1]))
        if (sx, sy) == (1.0, 1.0) and not slant and not weight:
            raise SpecError("the transform changes nothing (give --scale, --slant or --weight)")
        self.keys.key_char(char)

        def make(old: Version):
            outline = edit.transform(old.outline, (sx, sy), slant, weight)
            t = math.tan(math.radians(slant))
            pins = tuple((n, sx * x + t * sy * y, sy * y) for n, x, y in old.corrections.vertices)
            # an offset rewrites the outline's points: stretch assignments no longer apply
            assignments = () if weight else old.corrections.assignments
            return (
                outline,
                Corrections(vertices=pins, assignments=assignments),
                ["transform", [sx, sy], float(slant), float(weight)],
            )

        parts = [
            f"scale {sx:g},{sy:g}" if (sx, sy) != (1.0, 1.0) else "",
            f"slant {slant:g}°" if slant else "",
            f"weight {weight:+g}" if weight else "",
        ]
        return self._edit(char, f"edit {char}: transform ({', '.join(p for p in parts if p)})", make)


def _finite(x, what: str) -> float:
    try:
        value = float(x)
    except (TypeError, ValueError):
        raise SpecError(f"{what} {x!r} is not a number") from None
    if not math.isfinite(value):
        raise SpecError(f"{what} {x!r} is not a finite number")
    return value


def _vertex_names(char: str, variant: str | None) -> list[str]:
    return list(dict.fromkeys(v.name for m in variant_models(char, variant) for v in m.vertices))


def _element_names(char: str, variant: str | None) -> list[str]:
    return list(dict.fromkeys(n for m in variant_models(char, variant) for n in element_names(m)))
