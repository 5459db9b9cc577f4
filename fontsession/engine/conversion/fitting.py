"""Model-guided skeleton fitting (paper §5.1 step 4; DESIGN §4.4).

Given the chordal axis of a glyph and a standard skeleton model, find where
every model vertex sits and which run of triangles every model edge follows:

1. per connected component of ink, prune the axis until it has as many
   stroke ends as the model component has terminals;
2. merge junction pairs into the degree-4 junctions the model asks for;
3. match axis nodes (terminals, junctions) to model vertices by topology and
   prior position;
4. place the corners (degree-2 vertices) along the chains between them, at
   the point most extreme in each corner's ``toward`` direction, in order;
5. give every vertex a region (a run of triangles around it, bounded by
   chords) and every edge the triangles between its two vertices' regions.

The result is a :class:`Fit`; :mod:`.correspondence` turns its regions into
skin labels and checks them against the model's faces.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from fontsession.engine.conversion.chordal_axis import AxisGraph, Chain, ChordalAxis, max_distance, merge_junctions
from fontsession.engine.conversion.skeleton_model import SkeletonModel

#: A terminal's cap extends inward while the ink beyond a chord stays inside
#: the chord's circle scaled by this factor (Teddy's pruning criterion).
TEDDY_SLACK = 1.35
#: A terminal is retracted to a former junction (where a serif or a corner
#: spur was pruned) when what lies beyond that junction reaches out of its
#: disc by less than this many radii.
RETRACT_SIGNIFICANCE = 5.0
#: Each level of retraction of a terminal (past one more former junction,
#: serif halves hanging on its cap) is preferred unless the model's prior
#: says otherwise by this much (squared normalised distance).
RETRACT_BONUS = 0.06
#: Region radius of junctions and corners, in local half stroke widths.
REGION_RADIUS = 1.0


class FitError(Exception):
    """The glyph does not fit the model; ``str()`` is the reason.

    ``missing``: the model's stroke ends the glyph lacks, when that is why
    (vertex indices), with ``frame`` the glyph's :class:`Frame`."""

    def __init__(self, reason: str, missing: tuple[int, ...] = (), frame=None):
        super().__init__(reason)
        self.missing = missing
        self.frame = frame


@dataclass
class EdgeRun:
    """The triangles a model edge follows, from its first to its second vertex."""

    triangles: list[int]
    k_start: int = 0  # chords owned by the start vertex's region
    k_end: int = 0  # chords owned by the end vertex's region
    short: bool = False  # shorter than its ends' regions (lenient fits only)


@dataclass
class Fit:
    model: SkeletonModel
    positions: np.ndarray  # (V, 2) model vertex positions
    vertex_triangles: list[list[int]]  # region seeds of every vertex
    runs: dict[int, EdgeRun]  # model edge id -> run
    cost: float
    components: list[int] = field(default_factory=list)  # model component -> axis component
    axis_graphs: list[AxisGraph] = field(default_factory=list)
    axis: ChordalAxis | None = None


# -- model side ---------------------------------------------------------------


@dataclass
class SuperEdge:
    """A path of the model through corners between two non-corner vertices."""

    vertices: list[int]  # a, c1, ..., ck, b  (a == b for loops; pure loops: corners only, closed)
    edges: list[int]  # len(vertices) - 1 edges


def super_edges(model: SkeletonModel, comp: tuple[int, ...]) -> list[SuperEdge]:
    kinds = [v.kind for v in model.vertices]
    out: list[SuperEdge] = []
    seen: set[tuple[int, int]] = set()

    def other(e: int, v: int) -> int:
        a, b = model.edges[e]
        return b if a == v else a

    for a in comp:
        if kinds[a] not in ("terminal", "junction"):
            continue
        for e in model.incident(a):
            if (a, e) in seen:
                continue
            verts, edges = [a], [e]
            cur = other(e, a)
            while kinds[cur] == "corner":
                verts.append(cur)
                e2 = next(x for x in model.incident(cur) if x != edges[-1])
                edges.append(e2)
                cur = other(e2, cur)
            verts.append(cur)
            seen.add((a, e))
            seen.add((cur, edges[-1]))
            out.append(SuperEdge(verts, edges))
    corners = [v for v in comp if kinds[v] == "corner"]
    covered = {v for s in out for v in s.vertices}
    rest = [v for v in corners if v not in covered]
    if rest:
        start = rest[0]
        verts, edges = [start], []
        prev_e = None
        cur = start
        while True:
            e = next(x for x in model.incident(cur) if x != prev_e)
            edges.append(e)
            cur = other(e, cur)
            prev_e = e
            verts.append(cur)
            if cur == start:
                break
        out.append(SuperEdge(verts, edges))
    return out


# -- geometry helpers ---------------------------------------------------------


class Frame:
    """Normalised coordinates: u across the ink box (0..1), y in cap units."""

    def __init__(self, points: np.ndarray):
        self.xmin = float(points[:, 0].min())
        self.width = max(float(points[:, 0].max()) - self.xmin, 1e-6)

    def norm(self, p: np.ndarray) -> np.ndarray:
        p = np.asarray(p, dtype=np.float64)
        if p.shape == (2,):
            # One point (the common case): the same arithmetic on floats.
            x, y = p.tolist()
            return np.array([(x - self.xmin) / self.width, y])
        return np.stack([(p[..., 0] - self.xmin) / self.width, p[..., 1]], axis=-1)


def _place_corners(scores: np.ndarray, lo: int, hi: int) -> tuple[float, list[int]]:
    """Pick increasing indices in [lo, hi] maximising the sum of per-corner scores.

    ``scores`` is (k, n): score of corner j at chain index i.  Corners keep
    at least two triangles apart so that the edge between them is not empty.
    """
    k, n = scores.shape
    gap = 2
    if k == 0:
        return 0.0, []
    if hi - lo < gap * (k - 1):
        raise FitError("a stroke is too short for its corners")
    neg = -np.inf
    best = np.full((k, n), neg)
    arg = np.zeros((k, n), dtype=np.int64)
    best[0, lo : hi + 1] = scores[0, lo : hi + 1]
    for j in range(1, k):
        # best[j, i] = max(best[j-1, lo .. i-gap]) + scores[j, i], arg the
        # first index of that maximum (running max over a strict ">").
        prev = best[j - 1, lo : hi + 1 - gap]
        if not len(prev):
            continue
        run_val, run_arg = _running_max(prev)
        ok = run_arg >= 0
        i = np.arange(lo + gap, hi + 1)[ok]
        best[j, i] = run_val[ok] + scores[j, i]
        arg[j, i] = run_arg[ok] + lo
    i = int(np.argmax(best[k - 1]))
    total = float(best[k - 1, i])
    if not np.isfinite(total):
        raise FitError("a stroke is too short for its corners")
    idx = [i]
    for j in range(k - 1, 0, -1):
        i = int(arg[j, i])
        idx.append(i)
    return total, idx[::-1]


def _running_max(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Running maximum of ``values`` and the index where it was first reached.

    Element ``i`` of the result is ``max(values[:i + 1])`` and the smallest
    index holding it, as a scan that takes a value only when it is strictly
    greater than every one before it (and greater than −∞) would find them;
    where no value so far beats −∞ the maximum is −∞ and the index −1.
    """
    n = len(values)
    run_val = np.maximum.accumulate(values)
    before = np.concatenate([[-np.inf], run_val[:-1]])
    new = values > before
    run_arg = np.maximum.accumulate(np.where(new, np.arange(n), -1))
    return run_val, run_arg


# -- terminal caps -------------------------------------------------------------


def _cap_options(axis: ChordalAxis, run: list[int], former: dict[int, float]) -> list[tuple[int, int]]:
    """Where the cap of a terminal could end, for a run starting at its tip.

    Returns ``(i0, k)`` pairs: the terminal sits at ``run[i0]`` — the tip, or a
    former junction where a serif half or a corner spur was pruned and what
    lies beyond reaches out of its disc by less than RETRACT_SIGNIFICANCE
    radii — and its cap owns chords ``0 .. i0 + k - 1``, ``k`` from a Teddy
    walk inward from there.
    """
    n = len(run) - 1
    starts = [0]
    for i in range(1, max(n // 2 - 1, 0) + 1):
        t = run[i]
        if t in former:
            # All ink hanging on the run from its tip up to t.
            extent = max_distance(axis.hanging_points(run[: i + 1]), axis.centroids[t])
            if (extent - axis.radius(t)) / axis.stroke_radius < RETRACT_SIGNIFICANCE:
                starts.append(i)
    return [(i0, _teddy_depth(axis, run, i0)) for i0 in starts]


def _teddy_depth(axis: ChordalAxis, run: list[int], i0: int) -> int:
    """Chords past ``run[i0]`` whose circle (scaled by TEDDY_SLACK) holds all ink beyond."""
    n = len(run) - 1
    hang = axis.hang
    corners = axis.tri.triangles
    points = axis.tri.points
    # The triangles hanging on run[: j + 1]; their corners are the ink beyond chord j.
    ids = [h for t in run[: i0 + 1] for h in hang[t]]
    k = 0
    for j in range(i0, min(n - 1, i0 + max(n // 2, 1))):
        mid = axis.chord_midpoint(run[j], run[j + 1])
        half = 0.5 * axis.chord_length(run[j], run[j + 1])
        if max_distance(points[corners[ids].ravel()], mid) <= TEDDY_SLACK * half:
            k = j - i0 + 1
            ids.extend(hang[run[j + 1]])
        else:
            break
    return max(k, 1)


def _region_depth(axis: ChordalAxis, run: list[int], centre: np.ndarray, radius: float) -> int:
    """Chords of ``run`` (from its start) whose midpoints lie within ``radius``."""
    k = 0
    for j in range(len(run) - 1):
        d = axis.chord_midpoint(run[j], run[j + 1]) - centre
        if math.sqrt(d.dot(d)) < radius:  # np.linalg.norm(d), without its overhead
            k = j + 1
        else:
            break
    return max(k, 1)


# -- the fit ---------------------------------------------------------------------


def _component_targets(model: SkeletonModel, comp: tuple[int, ...]) -> tuple[int, list[int]]:
    kinds = [model.vertices[v].kind for v in comp]
    n_term = kinds.count("terminal")
    degs = sorted(model.degree(v) for v in comp if model.vertices[v].kind == "junction")
    return n_term, degs


def _match_components(model, comps, axis, frame) -> list[int]:
    """Assign axis components to model components (by holes and priors)."""
    n_axis = axis.n_components
    if n_axis != len(comps):
        raise FitError(f"the glyph has {n_axis} separate pieces, the model {len(comps)}")
    if n_axis == 1:
        return [0]
    cent, holes = [], []
    for c in range(n_axis):
        members = np.flatnonzero(axis.component == c)
        cent.append(frame.norm(axis.centroids[members].mean(axis=0)))
        holes.append(axis.counters(c))
    model_holes = [model.cycle_count(mi) for mi in range(len(comps))]
    best = None
    for perm in itertools.permutations(range(n_axis)):
        # Pieces with the model's counters first (the ring and the C of a ©
        # share a centre), then the nearest to the priors.
        cost = float(sum(holes[perm[mi]] != model_holes[mi] for mi in range(len(comps))))
        for mi, comp in enumerate(comps):
            prior = np.mean([model.vertices[v].prior for v in comp], axis=0)
            cost += 1e-3 * float(np.sum((cent[perm[mi]] - prior) ** 2))
        if best is None or cost < best[0]:
            best = (cost, perm)
    return list(best[1])


#: Branches reaching further than this many junction radii out of their
#: junction's disc look like strokes; shorter ones look like serifs and spurs.
STROKE_SIGNIFICANCE = 1.6
STRUCTURE_WEIGHT = 0.2


def structure_cost(pruned: list[float], kept: list[float]) -> float:
    """What choosing a variant costs: strokes pruned away, serifs kept as strokes.

    Lora's ``l`` fits both the plain stem and the stem-with-foot-bar model;
    its foot serifs are short, so keeping them as bars costs more than
    pruning them.  Courier's long foot bar costs more to prune.
    """
    over = sum(max(0.0, s - STROKE_SIGNIFICANCE) for s in pruned)
    under = sum(max(0.0, STROKE_SIGNIFICANCE - s) for s in kept)
    return STRUCTURE_WEIGHT * (over + under)


#: A fit whose vertices sit this far from their priors (summed squared
#: normalised distance) is tried again with guided pruning.
GUIDED_RETRY_COST = 0.1
#: Guided pruning: a branch whose tip lies near a model terminal's prior
#: counts this much more significant (Gaussian of width GUIDE_WIDTH).
GUIDE_BONUS = 3.0
GUIDE_WIDTH = 0.15


def fit(model: SkeletonModel, axis: ChordalAxis, frame: Frame, guided: bool = False, lenient: bool = False) -> Fit:
    """Fit ``model`` to a (fresh or snapshot) chordal axis; raises FitError.

    Pruning follows significance alone unless ``guided``: then branches whose
    tips lie near the model's terminal priors are kept longer — a serif
    font's ``f`` has a foot serif more significant than the left arm of its
    crossbar, and plain pruning keeps the serif as the arm.

    ``lenient`` is the last resort for a glyph that fits no variant: the
    corners of square stroke ends are pruned before lone stubs, and a stroke
    from a terminal may be as short as one chord (the stem of an ``n`` that
    runs straight into its arch has a stroke end but next to no spur).
    """
    comps = model.components()
    comp_map = _match_components(model, comps, axis, frame)
    V = len(model.vertices)
    positions = np.zeros((V, 2))
    vertex_tris: list[list[int]] = [[] for _ in range(V)]
    runs: dict[int, EdgeRun] = {}
    cost = 0.0
    graphs = []
    for mi, comp in enumerate(comps):
        ac = comp_map[mi]
        if len(comp) == 1 and model.vertices[comp[0]].kind == "dot":
            v = comp[0]
            members = np.flatnonzero(axis.component == ac)
            positions[v] = axis.centroids[members].mean(axis=0)
            vertex_tris[v] = [int(t) for t in members]
            cost += float(np.sum((frame.norm(positions[v]) - model.vertices[v].prior) ** 2))
            continue
        n_term, jdegs = _component_targets(model, comp)
        holes = model.cycle_count(mi)
        axis_holes = axis.counters(ac)
        if axis_holes != holes:
            raise FitError(f"the glyph has {axis_holes} counters, the model {holes}")
        keep = _guide(model, comp, axis, frame) if guided else None
        if not axis.prune_to(ac, n_term, keep, forks_first=lenient):
            have = len(axis.terminals(ac))
            raise _lacks(model, comp, axis, ac, frame, have, n_term)
        if lenient:
            forks = axis.fork_branches(axis.branches(ac))
            extra = len(forks) - len({b.end for b in forks})
            if extra:
                # Ends left as the two corners of one square end: the glyph
                # has fewer strokes than the model (an f with no left bar).
                have = n_term - extra
                raise _lacks(model, comp, axis, ac, frame, have, n_term)
        g = axis.graph(ac)
        n4 = sum(1 for d in jdegs if d == 4)
        if any(d > 4 for d in jdegs):
            raise FitError("junctions of degree > 4 are not supported")
        if n4 and not merge_junctions(axis, g, n4):
            raise FitError("no pair of junctions to merge into a crossing")
        gdegs = sorted(n.degree for n in g.nodes if n.kind == "junction")
        if gdegs != jdegs:
            raise FitError(
                f"the glyph's strokes meet in junctions of degree {gdegs or 'none'}, the model's in {jdegs or 'none'}"
            )
        graphs.append(g)
        cost += _fit_component(model, comp, axis, g, frame, positions, vertex_tris, runs, lenient)
        kept = [b.significance for b in axis.branches(ac) if np.isfinite(b.significance)]
        cost += structure_cost(g.pruned, kept)
    short = [e for e, run in runs.items() if run.short]
    if short and cost > SHORT_STROKE_COST:
        # A short stroke is believable in a fit close to the model's priors
        # (a serif 5's upright); far from them it is a misplaced vertex.
        a, b = model.edges[short[0]]
        raise FitError(f"the stroke {model.vertices[a].name}–{model.vertices[b].name} is too short")
    return Fit(model, positions, vertex_tris, runs, cost, comp_map, graphs, axis)


#: Highest fit cost at which a lenient fit may keep a stroke shorter than its
#: ends' regions: the 97th percentile of the bundled templates' own fit
#: costs (0.60 when this was set; a t without its left bar, taken for one
#: with a stub, costs 0.78).
SHORT_STROKE_COST = 0.6


def _guide(model: SkeletonModel, comp, axis: ChordalAxis, frame: Frame):
    priors = np.array([model.vertices[v].prior for v in comp if model.vertices[v].kind == "terminal"])
    if len(priors) == 0:
        return None

    def keep(branch) -> float:
        tip = frame.norm(axis.centroids[branch.tip])
        d2 = np.sum((priors - tip) ** 2, axis=1).min()
        return GUIDE_BONUS * float(np.exp(-d2 / (2 * GUIDE_WIDTH**2)))

    return keep


def _node_position(axis: ChordalAxis, node) -> np.ndarray:
    tris = node.triangles
    return axis.centroids[tris[len(tris) // 2]]


def _fit_component(
    model, comp, axis, g: AxisGraph, frame, positions, vertex_tris, runs, lenient: bool = False
) -> float:
    sedges = super_edges(model, comp)
    mnodes = [v for v in comp if model.vertices[v].kind in ("terminal", "junction")]
    former = axis.former

    if not mnodes:
        # A pure loop: one closed chain and one closed super-edge of corners.
        if len(g.chains) != 1 or g.chains[0].a != -1:
            raise FitError("the glyph's stroke is not a single loop")
        return _fit_pure_loop(model, sedges[0], axis, g.chains[0], frame, positions, vertex_tris, runs)

    # Where each node could sit: junctions at their centre; terminals at the
    # end of their cap, possibly retracted to a former junction (which one,
    # the model's prior decides).
    options: list[list[tuple[tuple[int, int], np.ndarray]]] = []
    for ni, node in enumerate(g.nodes):
        if node.kind == "terminal":
            ch = next(c for c in g.chains if c.a == ni or c.b == ni)
            run = ch.triangles if ch.a == ni else ch.triangles[::-1]
            options.append(
                [
                    ((i0, k), axis.chord_midpoint(run[i0 + k - 1], run[i0 + k]))
                    for i0, k in _cap_options(axis, run, former)
                ]
            )
        else:
            options.append([((0, 0), _node_position(axis, node))])

    memo: dict[tuple[int, int], tuple[float, int]] = {}

    def node_cost(v: int, ni: int) -> tuple[float, int]:
        got = memo.get((v, ni))
        if got is not None:
            return got
        pv = np.asarray(model.vertices[v].prior)
        # Options run from the tip inward; each level of retraction earns a
        # bonus, so serif halves hang on the cap unless the prior objects.
        costs = [
            float(np.sum((frame.norm(p) - pv) ** 2)) - RETRACT_BONUS * level for level, (_, p) in enumerate(options[ni])
        ]
        j = int(np.argmin(costs))
        got = memo[v, ni] = (costs[j], j)
        return got

    caps: dict[int, tuple[int, int]] = {}  # terminal node -> (i0, k) along its chain
    npos = np.zeros((len(g.nodes), 2))

    # Match model nodes to axis nodes: degree classes, edge multiplicities, priors.
    def mult(pairs):
        m = {}
        for a, b in pairs:
            key = (min(a, b), max(a, b))
            m[key] = m.get(key, 0) + 1
        return m

    model_pairs = [(s.vertices[0], s.vertices[-1]) for s in sedges]
    model_mult = mult(model_pairs)
    axis_mult = mult([(c.a, c.b) for c in g.chains])
    gdeg = [n.degree for n in g.nodes]
    cand = {}
    for v in mnodes:
        d = model.degree(v)
        cs = [ni for ni in range(len(g.nodes)) if gdeg[ni] == d]
        cs.sort(key=lambda ni: node_cost(v, ni)[0])
        cand[v] = cs
    order = sorted(mnodes, key=lambda v: len(cand[v]))
    best: list = [np.inf, None]
    count = [0]

    def consistent(assign):
        inv = assign
        for (a, b), m in model_mult.items():
            if a in inv and b in inv:
                ia, ib = inv[a], inv[b]
                if axis_mult.get((min(ia, ib), max(ia, ib)), 0) != m:
                    return False
        return True

    def search(i, assign, used, c):
        count[0] += 1
        if c >= best[0] or count[0] > 20000:
            return
        if i == len(order):
            best[0], best[1] = c, dict(assign)
            return
        v = order[i]
        for ni in cand[v]:
            if ni in used:
                continue
            assign[v] = ni
            if consistent(assign):
                used.add(ni)
                search(i + 1, assign, used, c + node_cost(v, ni)[0])
                used.discard(ni)
            del assign[v]

    search(0, {}, set(), 0.0)
    if best[1] is None:
        raise FitError("the glyph's strokes connect differently from the model")
    assign: dict[int, int] = best[1]
    cost = best[0]

    # Vertex positions and seeds of nodes.
    for v, ni in assign.items():
        (i0, k), npos[ni] = options[ni][node_cost(v, ni)[1]]
        if g.nodes[ni].kind == "terminal":
            caps[ni] = (i0, k)
        positions[v] = npos[ni]
        node = g.nodes[ni]
        if node.kind == "terminal":
            ch = next(c for c in g.chains if c.a == ni or c.b == ni)
            run = ch.triangles if ch.a == ni else ch.triangles[::-1]
            vertex_tris[v] = [run[0]]  # the tip: the cap grows from it up to its chord
        else:
            vertex_tris[v] = list(node.triangles)

    # Assign chains to super-edges.
    free = list(range(len(g.chains)))
    groups: dict[tuple[int, int], list[SuperEdge]] = {}
    for s in sedges:
        a, b = s.vertices[0], s.vertices[-1]
        groups.setdefault((min(a, b), max(a, b)), []).append(s)
    for (a, b), ses in groups.items():
        ia, ib = assign[a], assign[b]
        chs = [ci for ci in free if {g.chains[ci].a, g.chains[ci].b} == {ia, ib}]
        best_total, best_plan = -np.inf, None
        for perm in itertools.permutations(chs, len(ses)):
            total, plan = 0.0, []
            ok = True
            for s, ci in zip(ses, perm):
                ch = g.chains[ci]
                options = []
                if ch.a == assign[s.vertices[0]] and ch.b == assign[s.vertices[-1]]:
                    options.append(ch.triangles)
                if ch.b == assign[s.vertices[0]] and ch.a == assign[s.vertices[-1]]:
                    options.append(ch.triangles[::-1])
                got = None
                for tris in options:
                    try:
                        lo = _end_depth(axis, tris, ch, caps, g, forward=True)
                        hi = len(tris) - 1 - _end_depth(axis, tris, ch, caps, g, forward=False)
                        sc, idx = _corner_plan(model, s, axis, tris, frame, lo, hi, lenient)
                    except FitError:
                        continue
                    if got is None or sc > got[0]:
                        got = (sc, tris, idx)
                if got is None:
                    ok = False
                    break
                total += got[0]
                plan.append((s, ci, got[1], got[2]))
            if ok and total > best_total:
                best_total, best_plan = total, plan
        if best_plan is None:
            raise FitError("a stroke is too short for its corners")
        for s, ci, tris, idx in best_plan:
            free.remove(ci)
            _realise(model, s, axis, tris, idx, positions, vertex_tris, runs)
    # Region depths along every run of this component (``runs`` also holds
    # those of the model's other components, fitted before: the two bars of
    # an "=").
    members = set(comp)
    mine = {e: run for e, run in runs.items() if model.edges[e][0] in members}
    for e, run in mine.items():
        _set_depths(model, e, run, axis, positions, assign, caps, lenient)
    if lenient:
        # Two stubs into one junction are the corners of one square stroke
        # end, not two strokes (an r's flat foot is no foot bar).
        stubs: dict[int, list[int]] = {}
        for e, run in mine.items():
            a, b = model.edges[e]
            if run.k_start == run.k_end == 0 and _has_terminal(model, a, b):
                j = b if model.vertices[a].kind == "terminal" else a
                stubs.setdefault(j, []).append(e)
        for j, es in stubs.items():
            if len(es) > 1:
                names = " and ".join(model.vertices[model.other(e, j)].name for e in es)
                raise FitError(f"{names} would be the two corners of one square stroke end")
    return cost


#: Weight of the prior position against the ``toward`` extreme when placing a
#: corner: it breaks ties along flat sides (the top of a square O).
CORNER_PRIOR_WEIGHT = 0.5


def _corner_score(vertex, pos: np.ndarray) -> np.ndarray:
    toward = np.asarray(vertex.toward, dtype=float)
    toward = toward / max(float(np.linalg.norm(toward)), 1e-9)
    return pos @ toward - CORNER_PRIOR_WEIGHT * np.sum((pos - np.asarray(vertex.prior)) ** 2, axis=1)


def _end_depth(axis, tris, ch: Chain, caps, g: AxisGraph, forward: bool) -> int:
    """Triangles at one end of a chain that its node's region will claim."""
    seq = tris if forward else tris[::-1]
    start_tri = seq[0]
    node = ch.a if ch.triangles[0] == start_tri else ch.b
    if g.nodes[node].kind == "terminal":
        i0, k = caps[node]
        return i0 + k
    centre = _node_position(axis, g.nodes[node])
    return _region_depth(axis, seq, centre, REGION_RADIUS * axis.radius(seq[0]))


def _corner_plan(model, s: SuperEdge, axis, tris, frame, lo: int = 2, hi: int | None = None, lenient: bool = False):
    corners = s.vertices[1:-1]
    n = len(tris)
    if not corners:
        stub = lenient and _has_terminal(model, s.vertices[0], s.vertices[-1])
        if n < (2 if stub else 3):
            raise FitError("a stroke is too short")
        return 0.0, []
    pos = frame.norm(axis.centroids[tris])
    scores = np.array([_corner_score(model.vertices[c], pos) for c in corners])
    hi = n - 3 if hi is None else hi
    lo, hi = max(lo + 1, 2), min(hi - 1, n - 3)
    if hi - lo < 2 * (len(corners) - 1):
        # Too little room between the end regions: fall back to the whole run.
        lo, hi = 2, n - 3
    return _place_corners(scores, lo, hi)


def _realise(model, s: SuperEdge, axis, tris, idx, positions, vertex_tris, runs):
    cuts = [0] + list(idx) + [len(tris) - 1]
    for j, c in enumerate(s.vertices[1:-1]):
        t = tris[idx[j]]
        positions[c] = axis.centroids[t]
        vertex_tris[c] = [t]
    for j, e in enumerate(s.edges):
        part = tris[cuts[j] : cuts[j + 1] + 1]
        a = s.vertices[j]
        if model.edges[e][0] != a:
            part = part[::-1]
        runs[e] = EdgeRun(list(part))


def _fit_pure_loop(model, s: SuperEdge, axis, chain: Chain, frame, positions, vertex_tris, runs) -> float:
    loop = chain.triangles[:-1]
    corners = s.vertices[:-1]
    pos = frame.norm(axis.centroids[loop])
    scores = np.array([_corner_score(model.vertices[c], pos) for c in corners])
    n = len(loop)
    start = int(np.argmax(scores[0]))
    best = None
    for direction in (1, -1):
        order = [(start + direction * i) % n for i in range(n)]
        sub = scores[1:, order]
        try:
            total, idx = _place_corners(sub, 2, n - 3)
        except FitError:
            continue
        total += scores[0, start]
        if best is None or total > best[0]:
            best = (total, [order[i] for i in idx], order)
    if best is None:
        raise FitError("the loop is too short for its corners")
    _, idx, order = best
    full = [loop[i] for i in order] + [loop[start]]
    cut_idx = [0] + [order.index(i) for i in idx] + [n]
    for j, c in enumerate(corners):
        t = full[cut_idx[j]]
        positions[c] = axis.centroids[t]
        vertex_tris[c] = [t]
    for j, e in enumerate(s.edges):
        part = full[cut_idx[j] : cut_idx[j + 1] + 1]
        if model.edges[e][0] != s.vertices[j]:
            part = part[::-1]
        runs[e] = EdgeRun(list(part))
    for e, run in runs.items():
        if e in s.edges:
            _set_depths(model, e, run, axis, positions, {}, {})
    return 0.0


def _has_terminal(model, a: int, b: int) -> bool:
    return "terminal" in (model.vertices[a].kind, model.vertices[b].kind)


def _lacks(model, comp, axis: ChordalAxis, ac: int, frame: Frame, have: int, want: int) -> FitError:
    """The error for a glyph with fewer stroke ends than the model: which it
    lacks are those farthest from every tip."""
    text = f"the glyph has {have} stroke ends, the model {want}"
    terms = [v for v in comp if model.vertices[v].kind == "terminal"]
    tips = np.array([frame.norm(axis.centroids[t]) for t in axis.terminals(ac)]).reshape(-1, 2)
    if have >= want or not len(tips):
        return FitError(text)
    far = sorted(terms, key=lambda v: -float(np.min(np.sum((tips - model.vertices[v].prior) ** 2, axis=1))))
    missing = tuple(far[: want - have])
    names = ", ".join(model.vertices[v].name for v in missing)
    return FitError(f"{text}: no stroke toward {names}", missing, frame)


def _set_depths(model, e, run: EdgeRun, axis, positions, assign, caps, lenient: bool = False):
    """How many chords of an edge's run belong to each of its two vertices.

    ``lenient``: a stroke from a terminal may keep as little as nothing of
    its own (its end regions shrink to the terminal's tip triangle and the
    junction's own triangles).
    """
    a, b = model.edges[e]
    tris = run.triangles
    n = len(tris) - 1  # chords
    if lenient and _has_terminal(model, a, b) and n < 4:
        run.k_start = run.k_end = 0
        return

    def depth(v, seq):
        if model.vertices[v].kind == "terminal":
            i0, k = caps[assign[v]]  # the run starts at the terminal's tip triangle
            return i0 + k
        return _region_depth(axis, seq, positions[v], REGION_RADIUS * axis.radius(seq[0]))

    ka = depth(a, tris)
    kb = depth(b, tris[::-1])
    if ka + kb > n - 2:
        name = f"{model.vertices[a].name}–{model.vertices[b].name}"
        if n < 3:
            if lenient:
                # A stroke shorter than its two ends' regions (the short
                # upright of a serif 5): the ends keep their own
                # triangles, the stroke the chords between.
                run.k_start = run.k_end = 0
                run.short = True
                return
            raise FitError(f"the stroke {name} is too short")
        ka_new = max(1, int(np.floor(ka * (n - 2) / (ka + kb))))
        kb_new = max(1, n - 2 - ka_new)
        if ka_new + kb_new > n - 2:
            raise FitError(f"the stroke {name} is too short")
        ka, kb = ka_new, kb_new

    # Both sides of the edge need some outline: the two bounding chords must
    # not share an endpoint (a fan of chords around one outline point).
    def ends(j):
        return set(axis.chord(tris[j], tris[j + 1]))

    while ends(ka) & ends(n - kb - 1) and (ka > 1 or kb > 1):
        if ka >= kb:
            ka -= 1
        else:
            kb -= 1
    run.k_start, run.k_end = ka, kb
