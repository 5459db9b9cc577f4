"""Standard skeleton models: one small stroke graph per (character, variant).

Every template glyph is converted into the skeleton model of its character
(DESIGN §2.1), so all templates of one variant share one topology.  The
models live in ``templates/skeletons.toml``, one ``[[model]]`` table each::

    [[model]]
    char = "A"
    variant = "default"        # "default" when the character has one model
    note = "..."               # optional: which fonts the variant is for
    holes = 1                  # counters: must equal E - V + C
    vertices = [
      { name = "foot_l", kind = "terminal", at = [0.06, 0.0] },
      { name = "apex",   kind = "corner",   at = [0.5, 0.97], toward = [0.0, 1.0] },
      ...
    ]
    edges = [["foot_l", "bar_l"], ...]

``at = [u, y]`` is the prior position of the vertex on the stroke centre
line: *u* across the glyph's ink box (0 left, 1 right), *y* in cap-height
units above the baseline.  Kinds must match degrees: ``terminal`` 1,
``corner`` 2 (with a ``toward`` direction: the fitter places it at the
point of its path most extreme in that direction), ``junction`` ≥ 3 and
``dot`` 0.  The priors must draw the graph in the plane with straight,
non-crossing edges, and no two edges may leave a vertex within
:data:`MIN_ANGLE_DEG` of each other, so that :func:`rotation` (the cyclic
order of edges around a vertex) is well defined.  A corner's prior must be
more extreme toward its direction than both its neighbours' priors, or the
fitter would find it at one of them.  ``tools/draw_skeleton_models.py``
draws every model for review.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from fontsession.errors import TemplateError

__all__ = [
    "KINDS",
    "MIN_ANGLE_DEG",
    "ModelVertex",
    "SkeletonModel",
    "default_path",
    "load_models",
    "parse_models",
    "rotation",
    "validate",
]

FILE_NAME = "skeletons.toml"
KINDS = ("terminal", "junction", "corner", "dot")
#: Two edges leaving one vertex must differ in direction by at least this.
MIN_ANGLE_DEG = 10.0
#: Two vertices closer than this (in u / cap units) are a data mistake.
MIN_SEPARATION = 0.02
#: A corner's prior must be this much more extreme in its ``toward``
#: direction than both its neighbours' priors (else it has no interior
#: extreme to be found at).
CORNER_MARGIN = 0.01

_NAME = re.compile(r"^[a-z][a-z0-9_]*$")
_EPS = 1e-9


@dataclass(frozen=True)
class ModelVertex:
    """One vertex of a skeleton model."""

    name: str
    kind: str  # "terminal" | "junction" | "corner" | "dot"
    prior: tuple[float, float]  # (u, y): u across the ink box, y in cap units
    toward: tuple[float, float] | None = None  # corners only: direction of the extreme


@dataclass(frozen=True)
class SkeletonModel:
    """The standard skeleton of one (character, variant)."""

    char: str
    variant: str
    vertices: tuple[ModelVertex, ...]
    edges: tuple[tuple[int, int], ...]  # vertex indices; edge id = position
    note: str = ""
    holes: int | None = None  # expected counters (None: not declared)
    _incident: tuple[tuple[int, ...], ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        inc: list[list[int]] = [[] for _ in self.vertices]
        for e, (a, b) in enumerate(self.edges):
            if 0 <= a < len(inc):
                inc[a].append(e)
            if 0 <= b < len(inc) and b != a:
                inc[b].append(e)
        object.__setattr__(self, "_incident", tuple(tuple(x) for x in inc))

    @property
    def key(self) -> str:
        return f"{self.char}/{self.variant}"

    def degree(self, v: int) -> int:
        """Number of edge ends at vertex *v* (a self-loop would count twice)."""
        return sum((a == v) + (b == v) for a, b in self.edges)

    def incident(self, v: int) -> tuple[int, ...]:
        """Ids of the edges at vertex *v*, in edge order."""
        return self._incident[v]

    def other(self, e: int, v: int) -> int:
        """The endpoint of edge *e* that is not *v*."""
        a, b = self.edges[e]
        return b if a == v else a

    def index(self, name: str) -> int:
        for i, vert in enumerate(self.vertices):
            if vert.name == name:
                return i
        raise KeyError(f"{self.key} has no vertex {name!r}")

    def components(self) -> tuple[tuple[int, ...], ...]:
        """Vertex index sets of the connected components, sorted by min index."""
        parent = list(range(len(self.vertices)))

        def find(x: int) -> int:
            while parent[x] != x:
                parent[x] = parent[parent[x]]
                x = parent[x]
            return x

        for a, b in self.edges:
            ra, rb = find(a), find(b)
            if ra != rb:
                parent[max(ra, rb)] = min(ra, rb)
        groups: dict[int, list[int]] = {}
        for v in range(len(self.vertices)):
            groups.setdefault(find(v), []).append(v)
        return tuple(sorted((tuple(g) for g in groups.values()), key=lambda g: g[0]))

    def cycle_count(self, component: int | None = None) -> int:
        """Independent cycles, E − V + C, of the whole model or of one component."""
        comps = self.components()
        if component is None:
            return len(self.edges) - len(self.vertices) + len(comps)
        members = set(comps[component])
        n_edges = sum(1 for a, b in self.edges if a in members)
        return n_edges - len(members) + 1


# -- embedding --------------------------------------------------------------------


def _direction(model: SkeletonModel, v: int, e: int) -> float:
    """Angle in [0, 2π) of edge *e* leaving vertex *v*, from the priors."""
    w = model.other(e, v)
    (x0, y0), (x1, y1) = model.vertices[v].prior, model.vertices[w].prior
    return math.atan2(y1 - y0, x1 - x0) % (2.0 * math.pi)


def rotation(model: SkeletonModel, v: int) -> tuple[int, ...]:
    """Edge ids at *v* counter-clockwise by direction, from the smallest angle in [0, 2π)."""
    return tuple(sorted(model.incident(v), key=lambda e: (_direction(model, v, e), e)))


# -- validation ---------------------------------------------------------------------


def _orient(p, q, r) -> float:
    return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])


def _segments_cross(p1, p2, q1, q2) -> bool:
    """Whether closed segments p1p2 and q1q2 share a point (collinear overlaps included)."""
    d1, d2 = _orient(q1, q2, p1), _orient(q1, q2, p2)
    d3, d4 = _orient(p1, p2, q1), _orient(p1, p2, q2)
    if ((d1 > _EPS and d2 < -_EPS) or (d1 < -_EPS and d2 > _EPS)) and (
        (d3 > _EPS and d4 < -_EPS) or (d3 < -_EPS and d4 > _EPS)
    ):
        return True
    return _on_segment(p1, q1, q2) or _on_segment(p2, q1, q2) or _on_segment(q1, p1, p2) or _on_segment(q2, p1, p2)


def _point_segment_distance(p, a, b) -> float:
    ax, ay = b[0] - a[0], b[1] - a[1]
    n2 = ax * ax + ay * ay
    t = 0.0 if n2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * ax + (p[1] - a[1]) * ay) / n2))
    return math.hypot(p[0] - a[0] - t * ax, p[1] - a[1] - t * ay)


def _on_segment(p, a, b, tol: float = 1e-6) -> bool:
    return _point_segment_distance(p, a, b) <= tol


def _angle_gap(a: float, b: float) -> float:
    d = abs(a - b) % (2.0 * math.pi)
    return min(d, 2.0 * math.pi - d)


def validate(model: SkeletonModel) -> list[str]:
    """Human-readable problems of *model*; ``[]`` when it is valid."""
    problems: list[str] = []
    V = len(model.vertices)
    names = [v.name for v in model.vertices]

    if len(model.char) != 1:
        problems.append(f"char {model.char!r} is not one character")
    if not _NAME.match(model.variant):
        problems.append(f"variant name {model.variant!r} is not lowercase [a-z0-9_]")
    if V == 0:
        problems.append("no vertices")
    seen: set[str] = set()
    for name in names:
        if not _NAME.match(name):
            problems.append(f"vertex name {name!r} is not lowercase [a-z0-9_]")
        if name in seen:
            problems.append(f"vertex name {name!r} is used twice")
        seen.add(name)

    # Edges: known endpoints, no self-loops, no multiple edges.
    pairs: set[tuple[int, int]] = set()
    edges_ok = True
    for e, (a, b) in enumerate(model.edges):
        if not (0 <= a < V and 0 <= b < V):
            problems.append(f"edge {e} refers to a vertex that does not exist")
            edges_ok = False
            continue
        if a == b:
            problems.append(f"edge {e} is a self-loop at {names[a]}")
            edges_ok = False
            continue
        key = (min(a, b), max(a, b))
        if key in pairs:
            problems.append(f"two edges join {names[a]} and {names[b]} (add a corner on one)")
            edges_ok = False
        pairs.add(key)
    if not edges_ok:
        return problems

    # Kinds, degrees, directions.
    for v, vert in enumerate(model.vertices):
        d = model.degree(v)
        if vert.kind not in KINDS:
            problems.append(f"{vert.name}: unknown kind {vert.kind!r}")
            continue
        want = {"terminal": "1", "corner": "2", "dot": "0", "junction": "≥ 3"}[vert.kind]
        ok = {"terminal": d == 1, "corner": d == 2, "dot": d == 0, "junction": d >= 3}[vert.kind]
        if not ok:
            problems.append(f"{vert.name}: a {vert.kind} has degree {want}, this one {d}")
        if vert.kind == "junction" and d > 4:
            problems.append(f"{vert.name}: junctions of degree {d} > 4 cannot be fitted")
        if len(vert.prior) != 2 or not all(math.isfinite(c) for c in vert.prior):
            problems.append(f"{vert.name}: prior must be two finite numbers")
        if vert.kind == "corner":
            t = vert.toward
            if t is None:
                problems.append(f"{vert.name}: a corner needs toward = [dx, dy]")
            elif len(t) != 2 or not all(math.isfinite(c) for c in t) or math.hypot(*t) < 1e-6:
                problems.append(f"{vert.name}: toward must be a non-zero [dx, dy]")
        elif vert.toward is not None:
            problems.append(f"{vert.name}: only corners take toward")
    if problems:
        return problems

    # Corners must be extremes in their direction, relative to their neighbours.
    for v, vert in enumerate(model.vertices):
        if vert.kind != "corner":
            continue
        tx, ty = vert.toward
        n = math.hypot(tx, ty)
        score = (tx * vert.prior[0] + ty * vert.prior[1]) / n
        for e in model.incident(v):
            w = model.vertices[model.other(e, v)]
            ws = (tx * w.prior[0] + ty * w.prior[1]) / n
            if score < ws + CORNER_MARGIN:
                problems.append(f"{vert.name}: not more extreme toward {list(vert.toward)} than its neighbour {w.name}")

    # Planar straight-line drawing.
    P = [v.prior for v in model.vertices]
    for i in range(V):
        for j in range(i + 1, V):
            if math.dist(P[i], P[j]) < MIN_SEPARATION:
                problems.append(f"{names[i]} and {names[j]} sit at the same place")
    E = len(model.edges)
    for e in range(E):
        a, b = model.edges[e]
        for w in range(V):
            if w not in (a, b) and _point_segment_distance(P[w], P[a], P[b]) < MIN_SEPARATION / 2:
                problems.append(f"{names[w]} lies on the edge {names[a]}–{names[b]}")
        for f in range(e + 1, E):
            c, d = model.edges[f]
            shared = {a, b} & {c, d}
            if shared:
                continue  # edges at one vertex: judged by their angle below
            if _segments_cross(P[a], P[b], P[c], P[d]):
                problems.append(f"edges {names[a]}–{names[b]} and {names[c]}–{names[d]} cross")
    for v in range(V):
        inc = model.incident(v)
        angs = [_direction(model, v, e) for e in inc]
        for i in range(len(inc)):
            for j in range(i + 1, len(inc)):
                if math.degrees(_angle_gap(angs[i], angs[j])) < MIN_ANGLE_DEG:
                    wi = names[model.other(inc[i], v)]
                    wj = names[model.other(inc[j], v)]
                    problems.append(f"{names[v]}: edges to {wi} and {wj} leave in nearly the same direction")

    # Components and counters.
    for _ci, comp in enumerate(model.components()):
        kinds = {model.vertices[v].kind for v in comp}
        if "dot" in kinds and len(comp) > 1:
            problems.append("a dot must be a component of its own")
    if model.holes is not None:
        cycles = model.cycle_count()
        if cycles != model.holes:
            problems.append(f"the graph has {cycles} independent cycles, holes = {model.holes}")
    return problems


# -- loading ----------------------------------------------------------------------------


def default_path() -> Path:
    """``skeletons.toml`` of the template directory, else the bundled one.

    A ``--templates`` directory of the user's own fonts has no models of its
    own; the standard skeletons are the same for every template set.
    """
    candidates: list[Path] = []
    try:
        from fontsession.engine.glyphs.catalog import templates_dir
    except ImportError:
        pass
    else:
        candidates.append(templates_dir() / FILE_NAME)
    candidates.append(Path(__file__).resolve().parents[3] / "templates" / FILE_NAME)
    try:
        from importlib import resources

        bundled = resources.files("fontsession.templates").joinpath(FILE_NAME)
        if isinstance(bundled, Path):
            candidates.append(bundled)
    except (ModuleNotFoundError, TypeError, ValueError):
        pass
    return next((c for c in candidates if c.is_file()), candidates[0])


def _pair(value, what: str, where: str) -> tuple[float, float]:
    if (
        not isinstance(value, list)
        or len(value) != 2
        or not all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in value)
    ):
        raise TemplateError(f"{what} must be two numbers, not {value!r}", where=where)
    return (float(value[0]), float(value[1]))


def _model(entry: object, where: str) -> SkeletonModel:
    if not isinstance(entry, dict):
        raise TemplateError("a [[model]] entry must be a table", where=where)
    for key in ("char", "variant", "vertices", "edges"):
        if key not in entry:
            raise TemplateError(f"missing key {key!r}", where=where)
    unknown = set(entry) - {"char", "variant", "note", "holes", "vertices", "edges"}
    if unknown:
        raise TemplateError(f"unknown key {sorted(unknown)[0]!r}", where=where)
    char, variant, note = entry["char"], entry["variant"], entry.get("note", "")
    if not isinstance(char, str) or not isinstance(variant, str) or not isinstance(note, str):
        raise TemplateError("char, variant and note must be strings", where=where)
    where = f"{where} ({char}/{variant})"
    holes = entry.get("holes")
    if holes is None or not isinstance(holes, int) or isinstance(holes, bool) or holes < 0:
        raise TemplateError("holes = N (a whole number ≥ 0) is required", where=where)
    raw_vertices, raw_edges = entry["vertices"], entry["edges"]
    if not isinstance(raw_vertices, list) or not isinstance(raw_edges, list):
        raise TemplateError("vertices and edges must be arrays", where=where)

    vertices = []
    for rv in raw_vertices:
        if not isinstance(rv, dict) or not {"name", "kind", "at"} <= set(rv):
            raise TemplateError(f"a vertex needs name, kind and at: {rv!r}", where=where)
        extra = set(rv) - {"name", "kind", "at", "toward"}
        if extra:
            raise TemplateError(f"vertex {rv.get('name')!r}: unknown key {sorted(extra)[0]!r}", where=where)
        name, kind = rv["name"], rv["kind"]
        if not isinstance(name, str) or not isinstance(kind, str):
            raise TemplateError(f"vertex name and kind must be strings: {rv!r}", where=where)
        if kind not in KINDS:
            raise TemplateError(f"vertex {name!r}: unknown kind {kind!r}", where=where)
        prior = _pair(rv["at"], f"vertex {name!r}: at", where)
        toward = _pair(rv["toward"], f"vertex {name!r}: toward", where) if "toward" in rv else None
        vertices.append(ModelVertex(name, kind, prior, toward))

    index: dict[str, int] = {}
    for i, v in enumerate(vertices):
        if v.name in index:
            raise TemplateError(f"vertex name {v.name!r} is used twice", where=where)
        index[v.name] = i
    edges = []
    for re_ in raw_edges:
        if not isinstance(re_, list) or len(re_) != 2 or not all(isinstance(n, str) for n in re_):
            raise TemplateError(f"an edge must be two vertex names: {re_!r}", where=where)
        for n in re_:
            if n not in index:
                raise TemplateError(f"edge {re_!r} names an unknown vertex {n!r}", where=where)
        edges.append((index[re_[0]], index[re_[1]]))

    model = SkeletonModel(char, variant, tuple(vertices), tuple(edges), note, holes)
    problems = validate(model)
    if problems:
        more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
        raise TemplateError(problems[0] + more, where=where)
    return model


def parse_models(text: str, where: str = FILE_NAME) -> dict[str, tuple[SkeletonModel, ...]]:
    """Read and validate the models in TOML *text*."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise TemplateError(f"not valid TOML: {str(error).splitlines()[0]}", where=where) from None
    entries = data.get("model")
    if not isinstance(entries, list) or not entries:
        raise TemplateError("no [[model]] tables", where=where)
    out: dict[str, list[SkeletonModel]] = {}
    for number, entry in enumerate(entries, start=1):
        m = _model(entry, f"{where}: model #{number}")
        variants = out.setdefault(m.char, [])
        if any(x.variant == m.variant for x in variants):
            raise TemplateError(f"{m.key} is defined twice", where=f"{where}: model #{number}")
        variants.append(m)
    for char, variants in out.items():
        names = [m.variant for m in variants]
        if len(variants) == 1 and names != ["default"]:
            raise TemplateError(f'the only model of {char!r} must be variant "default"', where=where)
        if len(variants) > 1 and "default" in names:
            raise TemplateError(f'{char!r} has several variants: name each, none "default"', where=where)
    return {c: tuple(v) for c, v in out.items()}


def load_models(path: Path | str | None = None) -> dict[str, tuple[SkeletonModel, ...]]:
    """Every character's variants (file order) from *path* (default: the templates')."""
    path = Path(path) if path is not None else default_path()
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise TemplateError(f"cannot read: {error.strerror or error}", where=str(path)) from None
    except UnicodeDecodeError:
        raise TemplateError("not UTF-8 text", where=str(path)) from None
    return parse_models(text, where=str(path))
