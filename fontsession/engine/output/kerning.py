"""Kerning: the spec's character pairs as glyph pairs, grouped into classes
(:func:`kern_classes`) and written as class pair adjustments: a GPOS in OTF
and TTF (:func:`build_gpos`: serialised directly, :func:`gpos_data`, the table
fontTools' ``otlLib`` builders make, :func:`build_gpos_fonttools`, read back
the same), a feaLib ``kern`` feature in a UFO's ``features.fea``
(:func:`kern_feature`).  All come from the same classes, so every format kerns
every pair alike."""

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


def kerning_bases(kern_as, cmap: dict[int, str]) -> tuple[tuple[str, str, bool, bool], ...]:
    """The spec's ``kern_as`` (``(char, base char, as left, as right)``) by glyph name, for the
    characters ``cmap`` maps; a malformed entry is a :class:`FontsessionError`."""
    out = []
    for entry in kern_as:
        try:
            char, base, as_left, as_right = entry
        except (TypeError, ValueError):
            raise FontsessionError(f"kern_as entry {entry!r} is not (char, base, as left, as right)") from None
        names = [cmap.get(ord(c)) if isinstance(c, str) and len(c) == 1 else None for c in (char, base)]
        if None not in names:
            out.append((names[0], names[1], bool(as_left), bool(as_right)))
    return tuple(out)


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


def kern_classes(kerning: dict[tuple[str, str], int], order: list[str], tolerance: int = 0, kern_as=()) -> KernClasses:
    """Class kerning for glyph-pair values.

    ``kern_as``: ``(glyph, base glyph, as left, as right)``, glyphs put into their base's
    left (right) class where they have no pair of their own on that side (``FontSpec.kern_as``).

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
    left = [[lefts[k] for k in g] for g in row_groups]
    right = [[rights[k] for k in g] for g in col_groups]
    # the glyphs that kern as another (``kern_as``: Ł as L) join its classes, on the sides where
    # they have no pair of their own
    left_of = {name: i for i, g in enumerate(left) for name in g}
    right_of = {name: j for j, g in enumerate(right) for name in g}
    for name, base, as_left, as_right in kern_as:
        if as_left and name not in left_of and base in left_of:
            left[left_of[base]].append(name)
            left_of[name] = left_of[base]
        if as_right and name not in right_of and base in right_of:
            right[right_of[base]].append(name)
            right_of[name] = right_of[base]
    return KernClasses(left, right, values)


def kern_feature(
    kerning: dict[tuple[str, str], int], order: list[str], tolerance: int = 0, ignore_marks: bool = False, kern_as=()
) -> str:
    """A feaLib ``kern`` feature for glyph-pair values: the classes of
    :func:`kern_classes`, every non-zero class pair one ``pos @L @R v;``
    (what a UFO carries in its ``features.fea``); ``ignore_marks``: the lookup
    skips marks (``lookupflag IgnoreMarks``, as the binary fonts' in a font
    with marks)."""
    kc = kern_classes(kerning, order, tolerance, kern_as)
    lines = [f"@kR{j} = [{' '.join(members)}];" for j, members in enumerate(kc.right)]
    body = []
    for i, members in enumerate(kc.left):
        lines.append(f"@kL{i} = [{' '.join(members)}];")
        body.extend(f"    pos @kL{i} @kR{j} {int(kc.values[i, j])};" for j in np.flatnonzero(kc.values[i]))
    flag = ["    lookupflag IgnoreMarks;"] if ignore_marks else []
    return "\n".join(lines + ["feature kern {", *flag] + body + ["} kern;", ""])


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

    least = np.iinfo(np.int64).min
    # saving[i, j]: the bytes merging groups i and j saves; after a merge only the merged
    # group's row and column change (the others' counts and intersections stay), so the
    # matrix is updated there, not recomputed: the same integers, the same merges
    own = cost(nrows, ncols, nglyphs)
    saving = (
        own[:, None]
        + own[None, :]
        - cost(
            nrows[:, None] + nrows[None, :],
            ncols[:, None] + ncols[None, :] - inter,
            nglyphs[:, None] + nglyphs[None, :] - inter_g,
        )
    )
    np.fill_diagonal(saving, least)
    while alive.sum() > 1:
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
        own[a], own[b] = cost(nrows[a], ncols[a], nglyphs[a]), cost(0, 0, 0)
        row = own[a] + own - cost(nrows[a] + nrows, ncols[a] + ncols - inter[a], nglyphs[a] + nglyphs - inter_g[a])
        row[~alive] = least
        row[a] = least
        saving[a], saving[:, a] = row, row
        saving[b], saving[:, b] = least, least
    return [sorted(g) for g in groups if g]


def build_gpos(kc: KernClasses, glyph_map: dict[str, int], extra=(), font=None, kern_flag: int = 0):
    """A ``GPOS`` table kerning the classes ``kc``: one ``kern`` feature under
    the default script and language (as feaLib makes of a feature file without
    ``languagesystem``), one lookup of class pair adjustments (``PairPos``
    format 2, the left glyph's advance: ``ValueFormat1`` XAdvance; lookup flag
    ``kern_flag``: ``IgnoreMarks`` in a font with marks, so that a mark between
    two letters does not break their pair), its subtables
    (:func:`subtable_rows`); after it the lookups ``extra`` (``(feature tag,
    otTables.Lookup)``: the ``mark`` and ``mkmk`` lookups, :mod:`.marks`), in
    order, one feature per tag.

    The table is serialised by :func:`gpos_data` (a fontTools ``DefaultTable``
    holding the bytes; ``extra`` compiled one by one against the TTFont
    ``font``, :func:`lookup_data`) — the table fontTools would build and
    compile, read back the same (tests/engine/output/test_kerning.py), in a
    fiftieth of the time — and by fontTools (:func:`build_gpos_fonttools`)
    when it does not fit there (an offset beyond 16 bits, glyph ids beyond
    65 535)."""
    data = None
    if font is not None or not extra:
        compiled = [(tag, lookup_data(lookup, font)) for tag, lookup in extra]
        if all(d is not None for _, d in compiled):
            data = gpos_data(kc, glyph_map, compiled, kern_flag)
    if data is None:
        return build_gpos_fonttools(kc, glyph_map, extra, kern_flag)
    from fontTools.ttLib.tables.DefaultTable import DefaultTable

    table = DefaultTable("GPOS")
    table.data = data
    return table


def lookup_data(lookup, font) -> bytes | None:
    """An ``otTables.Lookup`` compiled on its own for the TTFont ``font``: its bytes, offsets
    from its own start (what a ``LookupList`` points at), or None when they overflow.

    A mark-to-base or mark-to-mark lookup (what :mod:`.marks` builds) is serialised here
    (:func:`_mark_lookup_data`: a fifth of fontTools' time, the same table read back); any
    other by fontTools."""
    from fontTools.ttLib.tables.otBase import OTLOffsetOverflowError, OTTableWriter

    data = _mark_lookup_data(lookup, font.getReverseGlyphMap())
    if data is not None:
        return data

    writer = OTTableWriter(tableTag="GPOS")
    try:
        lookup.compile(writer, font)
        return writer.getAllData()
    except OTLOffsetOverflowError:
        return None


def _anchor_table(anchor) -> bytes | None:
    import struct

    if anchor is None or getattr(anchor, "Format", None) != 1:
        return None
    return struct.pack(">Hhh", 1, anchor.XCoordinate, anchor.YCoordinate)


def _mark_subtable_data(st, glyph_map: dict[str, int]) -> bytes | None:
    """A ``MarkBasePos`` or ``MarkMarkPos`` subtable (format 1, anchors of format 1) as bytes:
    header, mark coverage, base coverage, mark array, base array, then the anchors, each
    distinct anchor of an array once (fontTools shares them alike); None for anything else
    or for offsets past 16 bits."""
    import struct

    mark_base = hasattr(st, "MarkCoverage")
    if getattr(st, "Format", None) != 1:
        return None
    if mark_base:
        mcov, bcov, marray = st.MarkCoverage, st.BaseCoverage, st.MarkArray
        brecords = [r.BaseAnchor for r in st.BaseArray.BaseRecord]
    else:
        mcov, bcov, marray = st.Mark1Coverage, st.Mark2Coverage, st.Mark1Array
        brecords = [r.Mark2Anchor for r in st.Mark2Array.Mark2Record]
    try:
        mids = [glyph_map[g] for g in mcov.glyphs]
        bids = [glyph_map[g] for g in bcov.glyphs]
    except KeyError:
        return None
    if mids != sorted(mids) or bids != sorted(bids) or max(mids + bids, default=0) > 0xFFFF:
        return None
    n_class = st.ClassCount

    def anchors_block(entries):
        """(anchor bytes in order of first use, offset of each entry from the block's start)."""
        seen: dict[bytes, int] = {}
        blobs, where, size = [], [], 0
        for data in entries:
            if data is None:
                where.append(None)
                continue
            if data not in seen:
                seen[data] = size
                blobs.append(data)
                size += len(data)
            where.append(seen[data])
        return b"".join(blobs), where

    marks = []
    for rec in marray.MarkRecord:
        data = _anchor_table(rec.MarkAnchor)
        if data is None:
            return None
        marks.append((rec.Class, data))
    m_anchors, m_at = anchors_block(d for _c, d in marks)
    m_head = 2 + 4 * len(marks)
    mark_array = struct.pack(">H", len(marks)) + b"".join(
        struct.pack(">HH", c, m_head + at) for (c, _d), at in zip(marks, m_at, strict=True)
    )
    mark_array += m_anchors
    cells = []
    for rec in brecords:
        if len(rec) != n_class:
            return None
        for a in rec:
            data = _anchor_table(a) if a is not None else None
            if a is not None and data is None:
                return None
            cells.append(data)
    b_anchors, b_at = anchors_block(cells)
    b_head = 2 + 2 * len(cells)
    offsets = [0 if at is None else b_head + at for at in b_at]
    if max(offsets, default=0) > 0xFFFF or m_head + len(m_anchors) > 0xFFFF:
        return None
    base_array = struct.pack(f">H{len(offsets)}H", len(brecords), *offsets) + b_anchors
    mcov_data, bcov_data = _coverage_data(mids), _coverage_data(bids)
    at_mcov = 12
    at_bcov = at_mcov + len(mcov_data)
    at_marray = at_bcov + len(bcov_data)
    at_barray = at_marray + len(mark_array)
    if at_barray > 0xFFFF:
        return None
    head = struct.pack(">6H", 1, at_mcov, at_bcov, n_class, at_marray, at_barray)
    return head + mcov_data + bcov_data + mark_array + base_array


def _mark_lookup_data(lookup, glyph_map: dict[str, int]) -> bytes | None:
    """A lookup of type 4 (mark to base) or 6 (mark to mark) as bytes (:func:`_mark_subtable_data`
    per subtable, the mark filtering set after the offsets when the flag asks for one), or None
    when it is another lookup or does not fit."""

    if lookup.LookupType not in (4, 6):
        return None
    subtables = [_mark_subtable_data(st, glyph_map) for st in lookup.SubTable]
    if not subtables or any(d is None for d in subtables):
        return None
    filtering = lookup.MarkFilteringSet if lookup.LookupFlag & 0x0010 else None
    return _lookup_data(lookup.LookupType, lookup.LookupFlag, subtables, filtering)


def _lookup_data(kind: int, flag: int, subtables: list[bytes], filtering: int | None = None) -> bytes | None:
    """A lookup table as bytes: its header, the offsets of ``subtables`` (already compiled), the
    mark filtering set where there is one, the subtables; None when an offset does not fit."""
    import struct

    head = 6 + 2 * len(subtables) + (2 if filtering is not None else 0)
    offsets, at = [], head
    for data in subtables:
        offsets.append(at)
        at += len(data)
    if offsets[-1] > 0xFFFF:
        return None
    out = struct.pack(f">3H{len(offsets)}H", kind, flag, len(subtables), *offsets)
    if filtering is not None:
        out += struct.pack(">H", filtering)
    return out + b"".join(subtables)


def _class_order(classes: list[list[str]], members) -> list[int]:
    """``members`` (indices into ``classes``) in the order fontTools' ``ClassDefBuilder``
    numbers them: more glyphs first, then by the glyph names."""
    return sorted(members, key=lambda i: (-len(classes[i]), tuple(classes[i])))


def _coverage_data(ids: list[int]) -> bytes:
    """A Coverage table of the sorted glyph ``ids``, in the format fontTools chooses
    (ranges when fewer than a third as many ranges as glyphs)."""
    import struct

    runs = []
    for gid in ids:
        if runs and gid == runs[-1][1] + 1:
            runs[-1][1] = gid
        else:
            runs.append([gid, gid])
    if len(runs) * 3 < len(ids):
        out, index = [struct.pack(">HH", 2, len(runs))], 0
        for a, b in runs:
            out.append(struct.pack(">HHH", a, b, index))
            index += b - a + 1
        return b"".join(out)
    return struct.pack(f">HH{len(ids)}H", 1, len(ids), *ids)


def _class_def_data(classes: dict[int, int]) -> bytes:
    """A ClassDef table of glyph id → class (class 0 left out), in the format fontTools
    chooses (ranges when smaller than the array)."""
    import struct

    items = sorted((g, c) for g, c in classes.items() if c)
    runs: list[list[int]] = []  # [class, first, last]
    for gid, cls in items:
        if runs and gid == runs[-1][2] + 1 and cls == runs[-1][0]:
            runs[-1][2] = gid
        else:
            runs.append([cls, gid, gid])
    if not runs:
        return struct.pack(">HH", 2, 0)
    first, last = runs[0][1], runs[-1][2]
    count = last - first + 1
    if 4 + 6 * len(runs) < 6 + 2 * count:
        return struct.pack(">HH", 2, len(runs)) + b"".join(struct.pack(">HHH", a, b, c) for c, a, b in runs)
    values = [0] * count
    for cls, a, b in runs:
        values[a - first : b - first + 1] = [cls] * (b - a + 1)
    return struct.pack(f">HHH{count}H", 1, first, count, *values)


def _pair_pos_data(kc: KernClasses, rows: list[int], glyph_map: dict[str, int]) -> bytes | None:
    """One ``PairPos`` format 2 subtable of the left classes ``rows`` (those with a
    kerned pair), as fontTools' ``buildPairPosClassesSubtable`` builds it from the
    same pairs: its coverage, its class numbering (the left class of most glyphs is
    class 0, the right classes start at 1), a cell for every (left class, right
    class) pair, 0 where not kerned.  None if an offset does not fit in 16 bits."""
    import struct

    rows = [i for i in rows if kc.values[i].any()]
    if not rows:
        return b""
    cols = [int(j) for j in np.flatnonzero(kc.values[rows].any(axis=0))]
    order1 = _class_order(kc.left, rows)
    order2 = _class_order(kc.right, cols)
    cells = np.zeros((len(order1), len(order2) + 1), dtype=">i2")
    cells[:, 1:] = kc.values[np.ix_(order1, order2)]
    coverage = _coverage_data(sorted(glyph_map[g] for i in rows for g in kc.left[i]))
    cd1 = _class_def_data({glyph_map[g]: c for c, i in enumerate(order1) for g in kc.left[i]})
    cd2 = _class_def_data({glyph_map[g]: c + 1 for c, j in enumerate(order2) for g in kc.right[j]})
    cov_at = 16 + cells.nbytes
    cd1_at = cov_at + len(coverage)
    cd2_at = cd1_at + len(cd1)
    if cd2_at > 0xFFFF:
        return None
    head = struct.pack(">8H", 2, cov_at, 4, 0, cd1_at, cd2_at, len(order1), len(order2) + 1)
    return head + cells.tobytes() + coverage + cd1 + cd2


def _features(tags: list[str]) -> list[tuple[str, list[int]]]:
    """``(feature tag, lookup indices)`` of lookups tagged ``tags``, one feature per tag, the
    features sorted by tag (as a FeatureList must be), each listing its lookups in order."""
    return [(t, [k for k, u in enumerate(tags) if u == t]) for t in sorted(set(tags))]


def gpos_data(
    kc: KernClasses, glyph_map: dict[str, int], extra: list[tuple[str, bytes]] = (), kern_flag: int = 0
) -> bytes | None:
    """The bytes of the ``GPOS`` table :func:`build_gpos_fonttools` builds (version 1.0;
    ``DFLT`` script, default language, one feature per tag (:func:`_features`): first the
    ``kern`` feature's lookup of type 2, flag ``kern_flag``, whose subtables are those of
    :func:`subtable_rows`, then the compiled lookups ``extra`` (``(feature tag, bytes)``), or
    None when it does not fit in 16-bit offsets and glyph ids (fontTools then builds it, with
    extension lookups if it must), or when there is nothing to put in it.  Each subtable is
    followed by its coverage and class definitions; nothing is shared between subtables (no
    two have the same)."""
    import struct

    if glyph_map and max(glyph_map.values()) > 0xFFFF:
        return None
    subtables = []
    for rows in subtable_rows(kc):
        data = _pair_pos_data(kc, rows, glyph_map)
        if data is None:
            return None
        if data:
            subtables.append(data)
    lookups = []
    if subtables:
        kern = _lookup_data(2, kern_flag, subtables)
        if kern is None:
            return None
        lookups.append(("kern", kern))
    lookups += list(extra)
    if not lookups:
        return None
    features = _features([tag for tag, _ in lookups])
    nf = len(features)
    script_list = (
        struct.pack(">H4sH", 1, b"DFLT", 8)
        + struct.pack(">HH", 4, 0)
        + struct.pack(f">HHH{nf}H", 0, 0xFFFF, nf, *range(nf))
    )
    records, tables = [], []
    at = 2 + 6 * nf
    for tag, indices in features:
        records.append(struct.pack(">4sH", tag.encode("ascii"), at))
        tables.append(struct.pack(f">HH{len(indices)}H", 0, len(indices), *indices))
        at += 4 + 2 * len(indices)
    feature_list = struct.pack(">H", nf) + b"".join(records) + b"".join(tables)
    n = len(lookups)
    at, offsets = 2 + 2 * n, []
    for _, data in lookups:
        offsets.append(at)
        at += len(data)
    if offsets[-1] > 0xFFFF:
        return None
    lookup_list = struct.pack(f">H{n}H", n, *offsets) + b"".join(data for _, data in lookups)
    sl = 10
    fl = sl + len(script_list)
    ll = fl + len(feature_list)
    if ll > 0xFFFF:
        return None
    return struct.pack(">HHHHH", 1, 0, sl, fl, ll) + script_list + feature_list + lookup_list


def build_gpos_fonttools(kc: KernClasses, glyph_map: dict[str, int], extra=(), kern_flag: int = 0):
    """The ``GPOS`` table of :func:`build_gpos` (fontTools ``table_G_P_O_S_``) built
    with ``fontTools.otlLib.builder`` and compiled by fontTools on save: what
    :func:`gpos_data` serialises, and the way when it cannot."""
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
    lookups = []
    if subtables:
        lookups.append(("kern", buildLookup(subtables, flags=kern_flag, table="GPOS")))
    lookups += [(tag, lookup) for tag, lookup in extra]
    features = _features([tag for tag, _ in lookups])

    gpos = ot.GPOS()
    gpos.Version = 0x00010000
    gpos.LookupList = ot.LookupList()
    gpos.LookupList.Lookup = [lookup for _, lookup in lookups]
    gpos.LookupList.LookupCount = len(lookups)
    records = []
    for tag, indices in features:
        feature = ot.Feature()
        feature.FeatureParams = None
        feature.LookupListIndex = indices
        feature.LookupCount = len(indices)
        record = ot.FeatureRecord()
        record.FeatureTag = tag
        record.Feature = feature
        records.append(record)
    gpos.FeatureList = ot.FeatureList()
    gpos.FeatureList.FeatureRecord = records
    gpos.FeatureList.FeatureCount = len(records)
    langsys = ot.LangSys()
    langsys.LookupOrder = None
    langsys.ReqFeatureIndex = 0xFFFF
    langsys.FeatureIndex = list(range(len(records)))
    langsys.FeatureCount = len(records)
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
