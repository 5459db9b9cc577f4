"""Stand-in for ``engine/conversion/corrections.py`` until it lands on main.

Same signatures as the lead's module (see SESSION_API.md); corrections are
recorded but a conversion cannot honour them yet.  Delete this file when the
real module is merged (``fontsession/session.py`` imports it only then).
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from fontsession.engine.conversion.correspondence import _owner_name
from fontsession.engine.conversion.templates import convert_outline
from fontsession.engine.glyphs.edit import contour_points


@dataclass(frozen=True)
class Corrections:
    vertices: tuple = ()       # ((name, x, y), ...) cap-height units
    assignments: tuple = ()    # ((contour, start, end, element), ...)

    def to_json(self) -> str:
        return json.dumps({"vertices": [list(v) for v in self.vertices],
                           "assignments": [list(a) for a in self.assignments]})

    @classmethod
    def from_json(cls, text: str) -> "Corrections":
        d = json.loads(text) if text else {}
        return cls(tuple(tuple(v) for v in d.get("vertices", ())),
                   tuple(tuple(a) for a in d.get("assignments", ())))


def outline_points(outline):
    return contour_points(outline)


def convert_corrected(outline, char, variants, corrections, lsb=0.0):
    return convert_outline(outline, char, variants, lsb)


def point_owners(conversion, outline) -> list[list[str]]:
    """The element owning the outline segment nearest each point ("" if unknown)."""
    tri, seg = conversion.tri, conversion.segment_labels
    pts = outline_points(outline)
    if tri is None or seg is None:
        return [[""] * len(p) for p, _ in pts]
    model = conversion.skeleton_model
    out = []
    for p, _ in pts:
        if len(p) == 0:
            out.append([])
            continue
        d = ((p[:, None, :] - tri.points[None, :, :]) ** 2).sum(axis=2)
        near = np.argmin(d, axis=1)
        out.append([_owner_name(model, int(seg[i])) for i in near])
    return out
