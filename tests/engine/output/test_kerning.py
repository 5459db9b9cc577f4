"""Kerning in the binary fonts: class pair adjustments built with fontTools' otlLib
(engine.output.kerning), reopened and read pair by pair.

Lora's own kerning (9006 pairs of 161 × 165 characters, real values with classes that
nearly agree) is put on a font of plain boxes, written as OTF and TTF and reopened: every
pair of the two glyph sets — the kerned ones and the ones that must stay unkerned — is
read from the GPOS as a shaper reads it (the first subtable whose coverage has the left
glyph decides) and, for a sample, shaped by HarfBuzz.
"""

from __future__ import annotations

import numpy as np
import pytest
from fontTools.ttLib import TTFont
from helpers import shaped_kerning

from fontsession.engine.conversion.templates import OUTPUT_CHARSET
from fontsession.engine.glyphs.catalog import templates_dir
from fontsession.engine.glyphs.font_facts import kerning_pairs, read_font_facts
from fontsession.engine.output.export import FontSpec, GlyphShape, glyph_name, write_fonts
from fontsession.engine.output.kerning import (
    KERN_CLASS_TOLERANCE,
    KernClasses,
    kern_classes,
    kern_feature,
    subtable_rows,
)

LORA = templates_dir() / "fonts" / "lora-latin-400-normal.woff2"


def box(width: float) -> np.ndarray:
    return np.array([[40, 0], [width - 40, 0], [width - 40, 600], [40, 600]], float)


@pytest.fixture(scope="module")
def lora_kerning():
    pairs = kerning_pairs(read_font_facts(LORA, OUTPUT_CHARSET, 1.0)["kerning"])
    return [(a, b, v) for a, b, v in pairs if a != " " and b != " "]


@pytest.fixture(scope="module")
def kerned(lora_kerning, tmp_path_factory):
    chars = sorted({c for a, b, _ in lora_kerning for c in (a, b)} | set("HOno"))
    glyphs = tuple(GlyphShape(c, (box(500),), 500) for c in chars)
    spec = FontSpec("Kern Test", glyphs=glyphs, kerning=tuple(lora_kerning))
    out = tmp_path_factory.mktemp("kern")
    otf, ttf = write_fonts(spec, [out / "k.otf", out / "k.ttf"])
    return spec, {".otf": otf, ".ttf": ttf}


def gpos_pairs(path) -> dict[tuple[str, str], int]:
    """Every (left, right) glyph pair the font's kern lookups move, with the left
    glyph's advance change, read as a shaper applies a pair positioning lookup: the
    first subtable whose coverage holds the left glyph decides (format 2: by the
    right glyph's class, class 0 for a glyph it does not list), a format 1
    subtable without the pair passes on to the next."""
    font = TTFont(path)
    table = font["GPOS"].table
    order = font.getGlyphOrder()
    kern = [fr.Feature for fr in table.FeatureList.FeatureRecord if fr.FeatureTag == "kern"]
    assert len(kern) == 1
    out: dict[tuple[str, str], int] = {}
    for index in kern[0].LookupListIndex:
        lookup = table.LookupList.Lookup[index]
        assert lookup.LookupType == 2
        for left in order:
            for right in order:
                if (left, right) in out:
                    continue
                for st in lookup.SubTable:
                    if left not in st.Coverage.glyphs:
                        continue
                    if st.Format == 1:
                        pvr = st.PairSet[st.Coverage.glyphs.index(left)].PairValueRecord
                        hit = [r for r in pvr if r.SecondGlyph == right]
                        if not hit:
                            continue
                        value = getattr(hit[0].Value1, "XAdvance", 0) if hit[0].Value1 else 0
                    else:
                        c1 = st.ClassDef1.classDefs.get(left, 0)
                        c2 = st.ClassDef2.classDefs.get(right, 0)
                        rec = st.Class1Record[c1].Class2Record[c2]
                        value = getattr(rec.Value1, "XAdvance", 0) if rec.Value1 else 0
                    if value:
                        out[(left, right)] = value
                    break
    return out


@pytest.mark.parametrize("ext", [".otf", ".ttf"])
def test_every_pair_kerns_as_the_spec_asks_within_the_class_tolerance(kerned, ext):
    spec, paths = kerned
    asked = {(glyph_name(a), glyph_name(b)): round(v) for a, b, v in spec.kerning if round(v)}
    got = gpos_pairs(paths[ext])
    assert len(asked) > 8000
    assert set(got) == set(asked)  # no pair lost, none made up
    assert max(abs(got[p] - v) for p, v in asked.items()) <= KERN_CLASS_TOLERANCE
    # and exactly what the classes (and a UFO's features.fea) say
    font = TTFont(paths[ext])
    assert got == kern_classes(asked, font.getGlyphOrder(), KERN_CLASS_TOLERANCE).pairs()


@pytest.mark.parametrize("ext", [".otf", ".ttf"])
def test_harfbuzz_applies_the_pairs_the_gpos_holds(kerned, ext):
    pytest.importorskip("uharfbuzz")
    spec, paths = kerned
    got = gpos_pairs(paths[ext])
    cmap = {glyph_name(g.char): g.char for g in spec.glyphs}
    rng = np.random.default_rng(7)
    kerned_pairs = sorted(got)
    sample = [kerned_pairs[i] for i in rng.choice(len(kerned_pairs), 150, replace=False)]
    for a, b in sample:
        assert shaped_kerning(paths[ext], cmap[a], cmap[b]) == got[(a, b)], (a, b)
    # pairs of kerned glyphs that are not kerned stay so, and so do unkerned glyphs
    lefts = sorted({a for a, _ in got})
    rights = sorted({b for _, b in got})
    unkerned = [(a, b) for a in lefts[:40] for b in rights[:40] if (a, b) not in got][:60]
    assert len(unkerned) >= 20
    for a, b in [*unkerned, ("H", "H"), ("o", "n")]:
        assert shaped_kerning(paths[ext], cmap[a], cmap[b]) == 0, (a, b)


def test_the_binary_fonts_kern_with_several_smaller_subtables(kerned):
    spec, paths = kerned
    table = TTFont(paths[".otf"])["GPOS"].table
    (lookup,) = table.LookupList.Lookup
    assert all(st.Format == 2 and st.ValueFormat1 == 4 and st.ValueFormat2 == 0 for st in lookup.SubTable)
    cells = sum(st.Class1Count * st.Class2Count for st in lookup.SubTable)
    classes = {g for st in lookup.SubTable for g in st.Coverage.glyphs}
    left_classes = sum(st.Class1Count for st in lookup.SubTable)
    right_classes = len({frozenset(v) for st in lookup.SubTable for v in _classes(st.ClassDef2)})
    assert len(lookup.SubTable) > 1
    assert cells < 0.6 * left_classes * (right_classes + 1)  # fewer cells than one matrix of all
    # every left glyph is in exactly one subtable
    assert sum(len(st.Coverage.glyphs) for st in lookup.SubTable) == len(classes)


def _classes(class_def) -> list[set[str]]:
    by: dict[int, set[str]] = {}
    for g, c in class_def.classDefs.items():
        by.setdefault(c, set()).add(g)
    return list(by.values())


def test_subtable_rows_partition_the_left_classes_and_merge_alike_rows():
    # two blocks: eight capitals kern only with eight capitals, eight lowercase with eight lowercase
    caps, lower = [[c] for c in "ABCDEFGH"], [[c] for c in "abcdefgh"]
    values = np.zeros((16, 16), np.int64)
    values[:8, :8] = -np.arange(1, 65).reshape(8, 8)
    values[8:, 8:] = -np.arange(1, 65).reshape(8, 8) - 100
    kc = KernClasses(caps + lower, caps + lower, values)
    rows = subtable_rows(kc)
    assert sorted(i for r in rows for i in r) == list(range(16))
    assert sorted(map(sorted, rows)) == [list(range(8)), list(range(8, 16))]
    # one dense row: a single subtable
    assert subtable_rows(KernClasses([["A"], ["B"]], [["V"], ["W"]], np.array([[-5, -6], [-7, -8]]))) == [[0, 1]]


def test_the_ufo_feature_text_names_the_same_classes_and_values(lora_kerning):
    chars = sorted({c for a, b, _ in lora_kerning for c in (a, b)})
    order = [glyph_name(c) for c in chars]
    pairs = {(glyph_name(a), glyph_name(b)): round(v) for a, b, v in lora_kerning if round(v)}
    kc = kern_classes(pairs, order, KERN_CLASS_TOLERANCE)
    text = kern_feature(pairs, order, KERN_CLASS_TOLERANCE)
    members = {
        name: value.strip("[];").split()
        for name, value in (line.split(" = ") for line in text.splitlines() if line.startswith("@k"))
    }
    from_text = {}
    for line in text.splitlines():
        if line.strip().startswith("pos "):
            _, left, right, v = line.split()
            for a in members[left]:
                for b in members[right]:
                    from_text[(a, b)] = int(v.rstrip(";"))
    assert from_text == kc.pairs()


def _xml(table, font) -> str:
    import io

    from fontTools.misc.xmlWriter import XMLWriter

    out = io.StringIO()
    table.toXML(XMLWriter(out), font)
    return out.getvalue()


@pytest.mark.parametrize("tolerance", [0, KERN_CLASS_TOLERANCE])
def test_the_gpos_bytes_are_the_table_fonttools_builds(kerned, tolerance):
    """``gpos_data`` serialises what ``otlLib`` builds from the same classes and pairs:
    both, decompiled by fontTools, give the same table — subtables, coverages, class
    numbering, every cell — and about the same size."""
    from fontTools.ttLib import newTable

    from fontsession.engine.output.kerning import build_gpos_fonttools, gpos_data

    spec, paths = kerned
    font = TTFont(paths[".otf"])
    asked = {(glyph_name(a), glyph_name(b)): round(v) for a, b, v in spec.kerning if round(v)}
    kc = kern_classes(asked, font.getGlyphOrder(), tolerance)
    glyph_map = font.getReverseGlyphMap()
    reference = build_gpos_fonttools(kc, glyph_map).compile(font)
    data = gpos_data(kc, glyph_map)
    assert data is not None
    ours, theirs = newTable("GPOS"), newTable("GPOS")
    ours.decompile(data, font)
    theirs.decompile(reference, font)
    assert len(ours.table.LookupList.Lookup[0].SubTable) == len(subtable_rows(kc)) > 1
    assert _xml(ours, font) == _xml(theirs, font)
    assert abs(len(data) - len(reference)) <= 0.01 * len(reference)


def test_a_gpos_beyond_16_bit_offsets_is_left_to_fonttools(monkeypatch):
    """A subtable whose cells pass 64 KB cannot be written with 16-bit offsets:
    ``gpos_data`` declines and ``build_gpos`` gives fontTools' table (which resolves
    the overflow), kerning the same pairs."""
    from fontTools.ttLib import newTable

    from fontsession.engine.output import kerning

    names = [".notdef"] + [f"g{i}" for i in range(400)]
    left = [[f"g{i}"] for i in range(0, 200)]
    right = [[f"g{i}"] for i in range(200, 400)]
    values = np.arange(1, 200 * 200 + 1, dtype=np.int64).reshape(200, 200) % 97 + 1
    kc = KernClasses(left, right, values)
    monkeypatch.setattr(kerning, "subtable_rows", lambda kc: [list(range(len(kc.left)))])  # one subtable of 80 KB
    glyph_map = {n: i for i, n in enumerate(names)}
    assert kerning.gpos_data(kc, glyph_map) is None
    table = kerning.build_gpos(kc, glyph_map)
    assert hasattr(table, "table")  # fontTools' own
    font = TTFont()
    font.setGlyphOrder(names)
    back = newTable("GPOS")
    back.decompile(table.compile(font), font)  # fontTools resolves the overflow
    lookups = back.table.LookupList.Lookup
    sub = [st.ExtSubTable if lk.LookupType == 9 else st for lk in lookups for st in lk.SubTable]
    assert sum(st.Class1Count for st in sub) == 200


def _subtable_rows_recomputed(kc: KernClasses) -> list[list[int]]:
    """subtable_rows as it was first written: every merge's savings recomputed whole."""
    from fontsession.engine.output.kerning import _SUBTABLE_BYTES

    used = kc.values != 0
    n = len(used)
    if n <= 1:
        return [list(range(n))]
    glyphs = np.array([len(g) for g in kc.right], dtype=np.int64)
    cols = used.astype(np.int64)
    ncols, nglyphs, nrows = cols.sum(axis=1), cols @ glyphs, np.ones(n, dtype=np.int64)
    inter, inter_g = cols @ cols.T, cols @ (cols * glyphs).T
    alive, groups = np.ones(n, dtype=bool), [[i] for i in range(n)]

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


def test_subtable_rows_update_the_savings_as_a_recomputation_finds_them(lora_kerning):
    """The savings matrix updated after each merge (only the merged group's row and column)
    gives the partition a full recomputation at every merge gives: Lora's classes and 300
    random ones, ties included."""
    asked = {(a, b): round(v) for a, b, v in lora_kerning if round(v)}
    order = sorted({g for pair in asked for g in pair})
    cases = [kern_classes(asked, order, t) for t in (0, KERN_CLASS_TOLERANCE)]
    rng = np.random.default_rng(11)
    for _ in range(300):
        n, m = int(rng.integers(1, 30)), int(rng.integers(1, 30))
        values = rng.integers(-3, 3, size=(n, m)) * (rng.random((n, m)) < rng.random())
        sizes = rng.integers(1, 4, size=n + m)
        cases.append(
            KernClasses(
                [[f"l{i}.{k}" for k in range(sizes[i])] for i in range(n)],
                [[f"r{j}.{k}" for k in range(sizes[n + j])] for j in range(m)],
                values,
            )
        )
    for kc in cases:
        assert subtable_rows(kc) == _subtable_rows_recomputed(kc)


def test_letters_kerned_as_their_base_join_its_classes_and_kern_as_it(tmp_path):
    """``FontSpec.kern_as``: Ł put into L's left class, ó into o's right class, in the binary
    fonts and the UFO's feature text alike, and HarfBuzz kerns ``ŁT`` as ``LT``, ``Tó`` as
    ``To`` — no pair of theirs written out."""
    chars = "LTo\u0141\u00f3\u013d"
    glyphs = tuple(GlyphShape(c, (box(500),), 500) for c in chars)
    spec = FontSpec(
        "Kern As",
        glyphs=glyphs,
        kerning=(("L", "T", -80.0), ("T", "o", -60.0), ("\u013d", "o", -5.0)),
        kern_as=(("\u0141", "L", True, False), ("\u00f3", "o", False, True), ("\u013d", "L", True, False)),
    )
    from fontsession.engine.output.fontbuild import build_font

    built = build_font(spec)
    kc = built.kern_classes()
    pairs = kc.pairs()
    assert pairs[("Lslash", "T")] == -80 and pairs[("T", "oacute")] == -60
    assert ("Lcaron", "T") not in pairs  # Ľ has a pair of its own as a left glyph: it keeps its row
    assert len(built.kerning) == 3
    text = built.kern_feature()
    assert "Lslash" in text and "oacute" in text
    for ext in (".otf", ".ttf"):
        (path,) = write_fonts(spec, [tmp_path / f"k{ext}"])
        assert shaped_kerning(path, "\u0141", "T") == shaped_kerning(path, "L", "T") == -80
        assert shaped_kerning(path, "T", "\u00f3") == -60
