"""Kerning: the spec's character pairs as glyph pairs, grouped into classes
(:func:`kern_classes`) and written as class pair adjustments: a GPOS built
with fontTools' ``otlLib`` builders in OTF and TTF (:func:`build_gpos`), a
feaLib ``kern`` feature in a UFO's ``features.fea`` (:func:`kern_feature`).
Both come from the same classes, so every format kerns every pair alike."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from fontTools.misc.roundTools import otRound

from fontsession.errors import FontsessionError

#: Kerning values within this many font units per 1000 of the em count as
#: equal when glyphs are grouped into kerning classes (:func:`kern_classes`):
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


@dataclass(frozen=True)
class KernClasses:
    """Glyph-pair kerning factorised into classes: ``left[i]`` and
    ``right[j]`` are lists of glyph names (a partition of the kerned glyphs
    of each side), ``values[i, j]`` the value of every pair of their
    members (0: not kerned)."""

    left: list[list[str]]
    right: list[list[str]]
    values: np.ndarray

    def pairs(self) -> dict[tuple[str, str], int]:
        """Every glyph pair the classes kern, with its value."""
        out = {}
        for i, j in zip(*np.nonzero(self.values), strict=True):
            v = int(self.values[i, j])
            for a in self.left[i]:
                for b in self.right[j]:
                    out[(a, b)] = v
        return out


def kern_classes(kerning: dict[tuple[str, str], int], order: list[str], tolerance: int = 0) -> KernClasses:
    """Class kerning for glyph-pair values.

    Left glyphs whose rows agree (within ``tolerance`` font units against
    every right glyph: ``A`` and its accented forms, usually) share a left
    class, right glyphs whose columns agree a right class; a class pair's
    value is its first members' pair's.  With ``tolerance`` 0 the
    factorisation is exact; above it no pair moves by more than
    ``tolerance`` — a blend of many templates gives values that differ by a
    unit everywhere, and exact classes would then be nearly one per glyph,
    the class matrix (and the font) several times larger.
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
    values = reduced[:, [g[0] for g in col_groups]] if col_groups else np.zeros((len(row_groups), 0), np.int64)
    return KernClasses(
        [[lefts[k] for k in g] for g in row_groups],
        [[rights[k] for k in g] for g in col_groups],
        values,
    )


def kern_feature(kerning: dict[tuple[str, str], int], order: list[str], tolerance: int = 0) -> str:
    """A feaLib ``kern`` feature for glyph-pair values: the classes of
    :func:`kern_classes`, every non-zero class pair one ``pos @L @R v;``
    (what a UFO carries in its ``features.fea``)."""
    kc = kern_classes(kerning, order, tolerance)
    lines = [f"@kR{j} = [{' '.join(members)}];" for j, members in enumerate(kc.right)]
    body = []
    for i, members in enumerate(kc.left):
        lines.append(f"@kL{i} = [{' '.join(members)}];")
        body.extend(f"    pos @kL{i} @kR{j} {int(kc.values[i, j])};" for j in np.flatnonzero(kc.values[i]))
    return "\n".join(lines + ["feature kern {"] + body + ["} kern;", ""])


#: A subtable's fixed cost in :func:`subtable_rows`, in bytes: its header
#: (16), its offset in the lookup (2), its coverage's and class definitions'
#: headers (about 12).
_SUBTABLE_BYTES = 30


def subtable_rows(kc: KernClasses) -> list[list[int]]:
    """The left classes of ``kc`` partitioned among ``PairPos`` subtables.

    A format 2 subtable holds a value for every (left class, right class)
    cell, zeros included: one subtable of all the classes of a blend is a
    matrix of 150 × 150 cells of which three quarters are zero, and
    compiling the cells is most of the cost of writing the GPOS.  Each
    subtable needs only the right classes its left classes kern with (the
    other right glyphs fall into its class 0, value 0), so the left classes
    are merged agglomeratively — the pair of groups whose merging saves
    most bytes first — while merging saves any: a subtable costs
    :data:`_SUBTABLE_BYTES`, two bytes a cell and about two a right glyph in
    its class definition.  This is what fontTools' GPOS compaction
    (``otlLib.optimize.gpos``) does, in a few milliseconds instead of
    seconds.  A left glyph stays in one subtable, so every pair keeps its
    value.
    """
    used = kc.values != 0  # left class × right class
    n = len(used)
    if n <= 1:
        return [list(range(n))]
    glyphs = np.array([len(g) for g in kc.right], dtype=np.int64)
    cols = used.astype(np.int64)
    ncols = cols.sum(axis=1)  # right classes used per group
    nglyphs = cols @ glyphs  # right glyphs used per group
    nrows = np.ones(n, dtype=np.int64)  # left classes per group
    inter = cols @ cols.T  # right classes both groups use
    inter_g = cols @ (cols * glyphs).T  # right glyphs both groups use
    alive = np.ones(n, dtype=bool)
    groups = [[i] for i in range(n)]

    def cost(r, c, g):
        return _SUBTABLE_BYTES + 2 * r * (c + 1) + 2 * g

    while alive.sum() > 1:
        r = nrows[:, None] + nrows[None, :]
        c = ncols[:, None] + ncols[None, :] - inter
        g = nglyphs[:, None] + nglyphs[None, :] - inter_g
        saving = cost(nrows, ncols, nglyphs)[:, None] + cost(nrows, ncols, nglyphs)[None, :] - cost(r, c, g)
        saving[~alive, :] = saving[:, ~alive] = np.iinfo(np.int64).min
        np.fill_diagonal(saving, np.iinfo(np.int64).min)
        a, b = np.unravel_index(int(np.argmax(saving)), saving.shape)
        if saving[a, b] <= 0:
            break
        a, b = min(a, b), max(a, b)
        groups[a] += groups[b]
        groups[b] = []
        alive[b] = False
        cols[a] |= cols[b]
        cols[b] = 0
        nrows[a] += nrows[b]
        ncols[a], nglyphs[a] = cols[a].sum(), cols[a] @ glyphs
        nrows[b] = ncols[b] = nglyphs[b] = 0
        inter[a] = inter[:, a] = cols @ cols[a]
        inter_g[a] = inter_g[:, a] = cols @ (cols[a] * glyphs)
        inter[b] = inter[:, b] = inter_g[b] = inter_g[:, b] = 0
    return [sorted(g) for g in groups if g]


def build_gpos(kc: KernClasses, glyph_map: dict[str, int]):
    """A ``GPOS`` table (fontTools ``table_G_P_O_S_``) kerning the classes
    ``kc``: one ``kern`` feature under the default script and language (as
    feaLib makes of a feature file without ``languagesystem``), one lookup of
    class pair adjustments (``PairPos`` format 2, the left glyph's advance:
    ``ValueFormat1`` XAdvance), its subtables (:func:`subtable_rows`) built
    with ``fontTools.otlLib.builder``."""
    from fontTools.otlLib.builder import buildLookup, buildPairPosClassesSubtable, buildValue
    from fontTools.ttLib import newTable
    from fontTools.ttLib.tables import otTables as ot

    subtables = []
    for rows in subtable_rows(kc):
        pairs = {}
        for i in rows:
            for j in np.flatnonzero(kc.values[i]):
                pairs[(tuple(kc.left[i]), tuple(kc.right[j]))] = (buildValue({"XAdvance": int(kc.values[i, j])}), None)
        if pairs:
            subtables.append(buildPairPosClassesSubtable(pairs, glyph_map, valueFormat1=4, valueFormat2=0))
    lookup = buildLookup(subtables, table="GPOS")

    gpos = ot.GPOS()
    gpos.Version = 0x00010000
    gpos.LookupList = ot.LookupList()
    gpos.LookupList.Lookup = [lookup]
    gpos.LookupList.LookupCount = 1
    feature = ot.Feature()
    feature.FeatureParams = None
    feature.LookupListIndex = [0]
    feature.LookupCount = 1
    record = ot.FeatureRecord()
    record.FeatureTag = "kern"
    record.Feature = feature
    gpos.FeatureList = ot.FeatureList()
    gpos.FeatureList.FeatureRecord = [record]
    gpos.FeatureList.FeatureCount = 1
    langsys = ot.LangSys()
    langsys.LookupOrder = None
    langsys.ReqFeatureIndex = 0xFFFF
    langsys.FeatureIndex = [0]
    langsys.FeatureCount = 1
    script = ot.Script()
    script.DefaultLangSys = langsys
    script.LangSysRecord = []
    script.LangSysCount = 0
    script_record = ot.ScriptRecord()
    script_record.ScriptTag = "DFLT"
    script_record.Script = script
    gpos.ScriptList = ot.ScriptList()
    gpos.ScriptList.ScriptRecord = [script_record]
    gpos.ScriptList.ScriptCount = 1
    table = newTable("GPOS")
    table.table = gpos
    return table


def kern_tolerance(upm: int) -> int:
    """:data:`KERN_CLASS_TOLERANCE` in the units of an em of ``upm``."""
    return int(round(KERN_CLASS_TOLERANCE * upm / 1000))
