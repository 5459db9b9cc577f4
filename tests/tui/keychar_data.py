"""KeyChar-shaped plain data from a real template conversion (for the widget tests).

The widgets take anything with the KeyChar fields (SESSION_API.md); this
builds them from ``convert_char`` on a bundled font: the triangulated
outline's samples as the contours, each sample's correspondence label as
its owner, the fitted skeleton as vertices and edges — in font units.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from helpers import template_font

from fontsession.engine.conversion.convert import best
from fontsession.engine.conversion.templates import convert_char, models


@dataclass(frozen=True)
class PlainKeyChar:
    char: str
    contours: list
    on_curve: list
    owners: list
    vertices: dict
    edges: list
    units_per_em: float = 1000.0
    cap_height: float = 700.0
    state: str = "ok"
    reason: str = ""
    variant: str | None = None
    version: int = 1
    source: str = "test"
    drawn_as: str | None = None


def key_char_from_template(tid: str, ch: str, cap: float = 700.0) -> PlainKeyChar:
    convs = convert_char(template_font(tid), ch, models()[ch])
    gm = best([c.model for c in convs])
    conv = next(c for c in convs if c.model is gm)
    m = conv.skeleton_model
    tri = conv.tri
    V = len(m.vertices)
    names = [v.name for v in m.vertices]
    edge_names = [f"{names[a]}-{names[b]}" for a, b in m.edges]
    cs = tri.contour_start
    contours, owners, on = [], [], []
    for c in range(len(cs) - 1):
        pts = tri.points[cs[c] : cs[c + 1]] * cap
        labels = conv.segment_labels[cs[c] : cs[c + 1]]
        contours.append(pts)
        on.append(np.ones(len(pts), bool))
        owners.append([names[int(lab)] if lab < V else edge_names[int(lab) - V] if lab >= 0 else "" for lab in labels])
    vertices = {names[i]: tuple(map(float, conv.fit.positions[i] * cap)) for i in range(V)}
    edges = [(edge_names[e], names[a], names[b]) for e, (a, b) in enumerate(m.edges)]
    return PlainKeyChar(ch, contours, on, owners, vertices, edges, 1000.0, cap, variant=gm.variant)
