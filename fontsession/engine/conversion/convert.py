"""Outline → morphable glyph model (paper §5.1), for every variant of a character.

``convert_polygons`` runs the whole pipeline on cleaned, oriented polygons in
cap-height units: resample, triangulate, chordal axis, then per variant of the
character's skeleton model: prune, fit, label, validate, resample into the
fixed layout.  Every variant yields a :class:`GlyphModel` that says whether it
is compatible and, if not, why; nothing in here raises for a glyph whose
topology does not fit.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from fontsession.engine.conversion.chordal_axis import ChordalAxis
from fontsession.engine.conversion.correspondence import label_triangles, match_faces, resample_skin, segment_labels
from fontsession.engine.conversion.fitting import GUIDED_RETRY_COST, Fit, FitError, Frame, fit
from fontsession.engine.conversion.repair import Repaired, repair
from fontsession.engine.conversion.skeleton_model import SkeletonModel
from fontsession.engine.conversion.triangulation import Triangulation, triangulate
from fontsession.engine.glyphs.outline import resample
from fontsession.errors import GlyphError

#: Bump when a change to conversion changes its results: cached conversions
#: of other versions are ignored (and pruned).
CONVERTER_VERSION = "17"

#: What a repaired conversion (see :func:`_rescue`) costs on top of its fit,
#: per repair: a glyph that fits as drawn is always preferred.
REPAIR_COST = 0.05


@dataclass(frozen=True)
class GlyphModel:
    """A glyph as skin + skeleton in the fixed layout of its (char, variant).

    Coordinates are cap-height units, baseline y = 0, as drawn in the font
    (not recentred).  ``skin`` follows :func:`correspondence.layout`;
    ``skeleton`` holds the model's vertex positions in model order.

    ``char`` is the character whose model was fitted: a lowercase letter
    drawn as a capital (an all-caps or small-caps face) is converted with
    its capital's model, after scaling its outline by ``scale`` about the
    baseline origin so that it stands at cap height.
    """

    char: str
    variant: str
    compatible: bool
    reason: str = ""
    skin: np.ndarray | None = None
    skeleton: np.ndarray | None = None
    cost: float = float("inf")
    advance: float = 0.0
    lsb: float = 0.0
    scale: float = 1.0

    def to_bytes(self) -> bytes:
        """A compact encoding: a JSON header line, then the float64 arrays."""
        meta = dict(
            char=self.char,
            variant=self.variant,
            compatible=self.compatible,
            reason=self.reason,
            cost=self.cost,
            advance=self.advance,
            lsb=self.lsb,
            scale=self.scale,
        )
        arrays = []
        if self.skin is not None:
            arrays = [np.ascontiguousarray(self.skin, dtype="<f8"), np.ascontiguousarray(self.skeleton, dtype="<f8")]
            meta["shapes"] = [list(a.shape) for a in arrays]
        head = json.dumps(meta).encode()
        return b"".join([len(head).to_bytes(4, "little"), head, *(a.tobytes() for a in arrays)])

    @classmethod
    def from_bytes(cls, data: bytes) -> GlyphModel:
        n = int.from_bytes(data[:4], "little")
        meta = json.loads(data[4 : 4 + n])
        shapes = meta.pop("shapes", None)
        skin = skel = None
        if shapes:
            off = 4 + n
            out = []
            for shape in shapes:
                count = int(np.prod(shape))
                out.append(np.frombuffer(data, dtype="<f8", count=count, offset=off).reshape(shape))
                off += 8 * count
            skin, skel = out
        return cls(skin=skin, skeleton=skel, **meta)


@dataclass
class Conversion:
    """Everything a conversion computed, for drawing and debugging."""

    model: GlyphModel
    skeleton_model: SkeletonModel
    tri: Triangulation | None = None
    axis: ChordalAxis | None = None
    fit: Fit | None = None
    triangle_labels: np.ndarray | None = None
    segment_labels: np.ndarray | None = None
    #: How the glyph was made to fit when it fitted no variant as drawn
    #: (empty: as drawn), what was set aside as decoration and the bridges
    #: that joined pieces; ``tri`` is then of the repaired outline.
    repairs: list[str] | None = None
    set_aside: list[np.ndarray] | None = None
    bridges: list[np.ndarray] | None = None
    #: When the fit failed for want of stroke ends: (vertex name, its prior
    #: in glyph coordinates) of each end the glyph lacks.
    lacking: list[tuple[str, np.ndarray]] | None = None


def sample_spacing(polys: list[np.ndarray]) -> float:
    """Boundary spacing: a fraction of the typical stroke width (2·area / perimeter)."""
    area = abs(sum(_signed_area(p) for p in polys))
    perim = sum(float(np.linalg.norm(np.diff(np.vstack([p, p[:1]]), axis=0), axis=1).sum()) for p in polys)
    width = 2.0 * area / max(perim, 1e-9)
    return float(np.clip(0.35 * width, 0.006, 0.03))


def _signed_area(p: np.ndarray) -> float:
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def prepare(polys: list[np.ndarray]) -> Triangulation:
    spacing = sample_spacing(polys)
    dense = [resample(p, spacing) for p in polys]
    return triangulate(dense)


def convert_polygons(
    polys: list[np.ndarray],
    char: str,
    variants: tuple[SkeletonModel, ...],
    *,
    advance: float = 0.0,
    lsb: float = 0.0,
    guides: Guides | None = None,
) -> list[Conversion]:
    """Convert one glyph into every variant's model; never raises for misfits.

    ``guides`` carries a user's corrections (pinned vertices, painted
    stretches of outline); see :mod:`.corrections`.
    """
    try:
        tri = prepare(polys)
    except GlyphError as exc:
        return [Conversion(GlyphModel(char, m.variant, False, str(exc)), m) for m in variants]
    base = ChordalAxis(tri)
    frame = Frame(tri.points)
    out = []
    for m in variants:
        g = guides.for_model(m) if guides else None
        conv = _convert_variant(tri, base, frame, m, char, advance, lsb, guided=False, guides=g)
        if g or (conv.model.compatible and (conv.model.cost > GUIDED_RETRY_COST or _far_terminal(conv, frame))):
            # A fit far from the priors, or one with a stroke end far from its
            # own (or one the user guided): try again with pruning guided by
            # the priors.
            again = _convert_variant(tri, base, frame, m, char, advance, lsb, guided=True, guides=g)
            if again.model.compatible and (not conv.model.compatible or again.model.cost < conv.model.cost):
                conv = again
        out.append(conv)
    if not any(c.model.compatible for c in out):
        # Nothing fits: guided pruning may still rescue the glyph (a closed 4
        # whose sharp apex spur outranks its short right bar).  Only then, so
        # that it never adds a variant to a glyph that already has one.
        for i, m in enumerate(variants):
            g = guides.for_model(m) if guides else None
            again = _convert_variant(tri, base, frame, m, char, advance, lsb, guided=True, guides=g)
            if again.model.compatible:
                out[i] = again
    if not any(c.model.compatible for c in out):
        out = _rescue(polys, tri, base, frame, char, variants, out, advance, lsb, guides)
    return out


#: A stroke end this far from its prior (squared distance in the fit's frame:
#: x across the ink box, y in cap heights) makes the fit try guided pruning
#: too, however low its cost: Roboto Slab's ``4`` pruned the short right end
#: of its bar and took the right end of its foot slab for it (0.13 from the
#: prior; cost 0.015, its bonuses outweighing it), and every blend that
#: weighed it drew a broken ``4``; guided, the bar keeps its end (cost −0.014).
FAR_TERMINAL = 0.05


def _far_terminal(conv: Conversion, frame) -> bool:
    """Whether a terminal of the fit lies :data:`FAR_TERMINAL` or more from its prior."""
    sk = conv.model.skeleton
    if sk is None:
        return False
    for v, vert in enumerate(conv.skeleton_model.vertices):
        if vert.kind == "terminal":
            d = frame.norm(sk[v]) - np.asarray(vert.prior)
            if float(d @ d) >= FAR_TERMINAL:
                return True
    return False


@dataclass(frozen=True)
class Guides:
    """A user's corrections as geometry in cap-height units, for one variant.

    ``pins``: vertex index → where the user put it; the fit takes it as the
    vertex's prior and the vertex stays there.  ``painted``: (polyline,
    owner label) — outline segments along the polyline belong to that owner
    (the paper's correspondence painting).
    """

    pins: tuple[tuple[int, float, float], ...] = ()
    painted: tuple[tuple[np.ndarray, int], ...] = ()
    by_variant: dict | None = None  # variant -> Guides (set on the top-level object)

    def for_model(self, m: SkeletonModel) -> Guides | None:
        if self.by_variant is None:
            return self
        return self.by_variant.get(m.variant)

    def __bool__(self) -> bool:
        return bool(self.pins or self.painted or self.by_variant)


def _pinned_model(m: SkeletonModel, frame: Frame, pins) -> SkeletonModel:
    from dataclasses import replace

    verts = list(m.vertices)
    for v, x, y in pins:
        u, yy = frame.norm(np.array([x, y]))
        verts[v] = replace(verts[v], prior=(float(u), float(yy)))
    return replace(m, vertices=tuple(verts))


def _paint(tri: Triangulation, seg: np.ndarray, painted) -> np.ndarray:
    """Give the outline segments along each painted polyline its owner.

    The stretch runs, on the triangulated contour nearest to it, from the
    sample nearest its first point to the sample nearest its last, in the
    direction that follows the polyline (contours may have been reversed).
    """
    seg = seg.copy()
    starts = tri.contour_start
    pts = tri.points
    for poly, lab in painted:
        poly = np.asarray(poly, dtype=np.float64)
        d0 = np.linalg.norm(pts - poly[0], axis=1)
        d1 = np.linalg.norm(pts - poly[-1], axis=1)
        c = int(np.searchsorted(starts, int(np.argmin(d0 + d1)), side="right") - 1)
        lo, hi = int(starts[c]), int(starts[c + 1])
        n = hi - lo
        i0 = int(np.argmin(d0[lo:hi]))
        i1 = int(np.argmin(d1[lo:hi]))
        if i0 == i1 and len(poly) > 2 and np.linalg.norm(poly[0] - poly[-1]) < 1e-9:
            seg[lo:hi] = lab  # the whole contour
            continue
        fwd = [(i0 + k) % n for k in range((i1 - i0) % n)]  # segments i -> i+1
        bwd = [(i1 + k) % n for k in range((i0 - i1) % n)]
        mid = 0.5 * (pts[lo:hi] + np.roll(pts[lo:hi], -1, axis=0))

        def off(run, mid=mid, poly=poly):
            return float(_near_polyline(mid[run], poly).mean()) if run else float("inf")

        run = fwd if off(fwd) <= off(bwd) else bwd
        seg[lo + np.asarray(run, dtype=np.int64)] = lab
    return seg


def _near_polyline(p: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance of every point of ``p`` to the open polyline ``poly``."""
    if len(poly) == 1:
        return np.linalg.norm(p - poly[0], axis=1)
    a, b = poly[:-1], poly[1:]
    ab = b - a
    L2 = np.maximum((ab**2).sum(axis=1), 1e-18)
    t = np.clip(((p[:, None, :] - a[None]) * ab[None]).sum(axis=2) / L2[None], 0.0, 1.0)
    proj = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(p[:, None, :] - proj, axis=2).min(axis=1)


def _rescue(polys, tri, base, frame, char, variants, out, advance, lsb, guides=None) -> list[Conversion]:
    """The last resort for a glyph that fits no variant as drawn.

    Every variant is tried on the glyph repaired to its model's number of
    pieces and counters (marks in counters set aside, nearly touching pieces
    bridged, small loops filled, counters left open by a narrow slot closed:
    :mod:`.repair`) and with lenient fitting (square stroke ends pruned to
    one corner before lone stubs, stubs from terminals allowed, short strokes
    kept near the priors); a variant that then lacks just one stroke end is
    tried once more with a stub for it (:func:`_with_stub`).  The outline an
    example writes is never the repaired one.  A variant that still fails
    reports why it fails this last way.
    """
    prepared: dict[tuple[int, int], tuple[Repaired, object, object, object] | str] = {}
    result = list(out)
    for i, m in enumerate(variants):
        want = (len(m.components()), m.cycle_count())
        if want not in prepared:
            rep = repair(polys, *want)
            if isinstance(rep, str):
                prepared[want] = rep
            elif rep.notes:
                try:
                    t = prepare(rep.polys)
                    prepared[want] = (rep, t, ChordalAxis(t), Frame(t.points))
                except GlyphError as exc:
                    prepared[want] = f"{'; '.join(rep.notes)}, but then {exc}"
            else:
                prepared[want] = (rep, tri, base, frame)
        got = prepared[want]
        if isinstance(got, str):
            result[i] = Conversion(GlyphModel(char, m.variant, False, got, advance=advance, lsb=lsb), m, tri=tri)
            continue
        rep, t, ax, fr = got
        # Unguided, then guided (whose reason is kept when both fail: it
        # knows where the model expects every stroke end).
        best_conv = None
        for guided in (False, True):
            conv = _convert_variant(
                t,
                ax,
                fr,
                m,
                char,
                advance,
                lsb,
                guided=guided,
                lenient=True,
                guides=guides.for_model(m) if guides else None,
            )
            if (
                best_conv is None
                or not best_conv.model.compatible
                or (conv.model.compatible and conv.model.cost < best_conv.model.cost)
            ):
                best_conv = conv
        conv = best_conv
        notes = list(rep.notes)
        if not conv.model.compatible and conv.lacking and len(conv.lacking) == 1:
            got_stub = _with_stub(rep.polys, conv.lacking[0], m, char, advance, lsb, guides)
            if got_stub is not None:
                conv, note, hull = got_stub
                notes.append(note)
                rep = Repaired(rep.polys, rep.notes, rep.set_aside, rep.bridges + [hull])
        if conv.model.compatible:
            if not notes:
                notes.append("fitted leniently (serif and corner pairs pruned first, stub strokes allowed)")
            gm = conv.model
            conv.model = GlyphModel(
                gm.char,
                gm.variant,
                True,
                "",
                gm.skin,
                gm.skeleton,
                gm.cost + REPAIR_COST * len(notes),
                gm.advance,
                gm.lsb,
            )
        elif rep.notes:
            gm = conv.model
            conv.model = GlyphModel(
                gm.char, gm.variant, False, f"{'; '.join(rep.notes)}, but then {gm.reason}", advance=advance, lsb=lsb
            )
        conv.repairs, conv.set_aside, conv.bridges = notes, rep.set_aside, rep.bridges
        result[i] = conv
    return result


def _with_stub(polys, lacking, m: SkeletonModel, char: str, advance: float, lsb: float, guides):
    """A lenient conversion with a stub standing in for the one stroke end the
    glyph lacks (:func:`.repair.stub`): ``(conversion, note, stub)``, or None."""
    from fontsession.engine.conversion.repair import stroke_width, stub

    name, at = lacking
    got = stub(polys, at, stroke_width(polys))
    if got is None:
        return None
    new_polys, hull = got
    try:
        t = prepare(new_polys)
    except GlyphError:
        return None
    ax, fr = ChordalAxis(t), Frame(t.points)
    best_conv = None
    for guided in (False, True):
        c = _convert_variant(
            t,
            ax,
            fr,
            m,
            char,
            advance,
            lsb,
            guided=guided,
            lenient=True,
            guides=guides.for_model(m) if guides else None,
        )
        if c.model.compatible and (best_conv is None or c.model.cost < best_conv.model.cost):
            best_conv = c
    if best_conv is None:
        return None
    return best_conv, f"a stub stands in for the stroke toward {name}, which the glyph lacks", hull


def _convert_variant(
    tri,
    base: ChordalAxis,
    frame: Frame,
    m: SkeletonModel,
    char: str,
    advance: float,
    lsb: float,
    guided: bool,
    guides: Guides | None = None,
    lenient: bool = False,
) -> Conversion:
    conv = Conversion(GlyphModel(char, m.variant, False, ""), m, tri=tri)
    axis = base.snapshot()
    conv.axis = axis
    try:
        # The fit sees pinned vertices as priors; correspondence and layout
        # keep the model's own embedding, which the templates share.
        m_fit = _pinned_model(m, frame, guides.pins) if guides and guides.pins else m
        f = fit(m_fit, axis, frame, guided=guided, lenient=lenient)
        if guides:
            for v, x, y in guides.pins:
                f.positions[v] = (x, y)
        conv.fit = f
        labels = label_triangles(tri, axis.full_adj, f)
        conv.triangle_labels = labels
        seg = segment_labels(tri, labels)
        if guides and guides.painted:
            seg = _paint(tri, seg, guides.painted)
        conv.segment_labels = seg
        stretches = match_faces(tri, seg, m, lenient=lenient)
        skin = resample_skin(tri, m, stretches)
        conv.model = GlyphModel(char, m.variant, True, "", skin, f.positions.copy(), float(f.cost), advance, lsb)
    except FitError as exc:
        conv.model = GlyphModel(char, m.variant, False, str(exc), advance=advance, lsb=lsb)
        if exc.missing and exc.frame is not None:
            fr = exc.frame
            conv.lacking = [
                (m.vertices[v].name, np.array([fr.xmin + m.vertices[v].prior[0] * fr.width, m.vertices[v].prior[1]]))
                for v in exc.missing
            ]
    return conv


def best(models: list[GlyphModel]) -> GlyphModel:
    """The compatible variant of lowest cost, else the first failure."""
    ok = [m for m in models if m.compatible]
    if ok:
        return min(ok, key=lambda m: m.cost)
    return models[0]
