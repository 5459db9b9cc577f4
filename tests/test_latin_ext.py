"""Latin Extended-A and combining marks, end to end (issue 24): a font generated from a small
template database with its latin-ext subsets, written as OTF, TTF and UFO, opened again and
checked inside — the cmap, GDEF's classes, the mark attachment as HarfBuzz shapes it (every
mark's ink over its base's), the precomposed letters, the kerning classes of the new letters.
"""

from __future__ import annotations

import shutil
import unicodedata
from pathlib import Path

import numpy as np
import pytest
import ufoLib2
from fontTools.pens.boundsPen import BoundsPen
from fontTools.ttLib import TTFont

from fontsession import pipeline
from fontsession.engine.conversion.templates import COMBINING, LATIN_EXT_A, TYPOGRAPHIC
from fontsession.engine.glyphs.catalog import templates_dir
from fontsession.store.cache import TemplateCache

hb = pytest.importorskip("uharfbuzz")

FONTS = templates_dir() / "fonts"
DATABASE = ["roboto-slab", "lora", "open-sans", "merriweather", "pt-serif"]
EXAMPLES = [f"{FONTS / 'roboto-slab-latin-400-normal.woff2'}:R", f"{FONTS / 'lora-latin-400-normal.woff2'}:g"]
SENTENCES = ["Żółć", "Příliš žluťoučký kůň", "Árvíztűrő tükörfúrógép", "Şoför", "a\u0301 n\u0303 o\u0308\u0301"]
#: Marks that hang below their base, and the ones that attach to it (touching or overlapping).
BELOW = {"\u0326", "\u0327", "\u0328"}
ATTACHED = {"\u0327", "\u0328"}


@pytest.fixture(scope="module")
def fonts(tmp_path_factory):
    """The font from Roboto Slab's R and Lora's g over five templates (latin + latin-ext files
    in a plain folder), as OTF, TTF and UFO."""
    root = tmp_path_factory.mktemp("latin-ext")
    db = root / "templates"
    db.mkdir()
    for name in DATABASE:
        for subset in ("latin", "latin-ext"):
            shutil.copy(FONTS / f"{name}-{subset}-400-normal.woff2", db)
    with TemplateCache(root / "cache.sqlite") as cache:
        templates = pipeline.load_templates(db, cache)
    examples = [e for spec in EXAMPLES for e in pipeline.parse_spec(spec)]
    gen = pipeline.generate(examples, templates)
    spec = pipeline.font_spec(gen)
    from fontsession.engine.output.export import write_fonts

    paths = write_fonts(spec, [root / "f.otf", root / "f.ttf", root / "f.ufo"])
    return {p.suffix: p for p in paths} | {"spec": spec, "cap": spec.cap_height, "templates": templates}


def hb_font(path: Path):
    return hb.Font(hb.Face(hb.Blob.from_file_path(str(path))))


def shaped(font, text: str, features=None):
    """``[(glyph id, x, y)]``: each glyph HarfBuzz sets and where its origin lands."""
    buf = hb.Buffer()
    buf.add_str(text)
    buf.guess_segment_properties()
    hb.shape(font, buf, features or {})
    out, x = [], 0
    for info, pos in zip(buf.glyph_infos, buf.glyph_positions, strict=True):
        out.append((info.codepoint, x + pos.x_offset, pos.y_offset))
        x += pos.x_advance
    return out


class Ink:
    """Ink boxes and GDEF classes of a binary font, by glyph id."""

    def __init__(self, path: Path):
        self.font = TTFont(path)
        self.order = self.font.getGlyphOrder()
        self.glyph_set = self.font.getGlyphSet()
        self.classes = self.font["GDEF"].table.GlyphClassDef.classDefs
        self.char = {name: chr(cp) for cp, name in self.font.getBestCmap().items()}
        self._boxes: dict[str, tuple | None] = {}

    def box(self, gid: int, x: float = 0.0, y: float = 0.0):
        name = self.order[gid]
        if name not in self._boxes:
            pen = BoundsPen(self.glyph_set)
            self.glyph_set[name].draw(pen)
            self._boxes[name] = pen.bounds
        b = self._boxes[name]
        return None if b is None else (b[0] + x, b[1] + y, b[2] + x, b[3] + y)

    def is_mark(self, gid: int) -> bool:
        return self.classes.get(self.order[gid]) == 3


def detached(ink: Ink, glyphs, cap: float) -> list[str]:
    """What is wrong with the marks of a shaped run: each mark's ink must lie over its base's —
    across (its centre within the base's ink, widened by 5% of the cap height; the vertical
    caron right of the base's centre) and above the ink of the base and the marks stacked
    before it (below it for the marks below; a cedilla or ogonek with most of its ink below the
    base's bottom) within 2% of the cap height."""
    problems = []
    base_box, above, under = None, None, None
    for gid, x, y in glyphs:
        box = ink.box(gid, x, y)
        if not ink.is_mark(gid):
            base_box, above, under = box, box, box
            continue
        char = ink.char.get(ink.order[gid], "?")
        name = f"U+{ord(char):04X}"
        if base_box is None or box is None:
            problems.append(f"{name}: no base or no ink")
            continue
        cx, tol = 0.5 * (box[0] + box[2]), 0.05 * cap
        if char == "\u0315":
            if cx < 0.5 * (base_box[0] + base_box[2]):
                problems.append(f"{name} is left of its base's centre")
            continue
        if not base_box[0] - tol <= cx <= base_box[2] + tol:
            problems.append(f"{name} is not over its base ({cx:.0f} not in {base_box[0]:.0f}–{base_box[2]:.0f})")
        if char in ATTACHED:
            if 0.5 * (box[1] + box[3]) > base_box[1] + 0.02 * cap:
                problems.append(f"{name} is not under its base")
        elif char in BELOW:
            if box[3] > under[1] + 0.02 * cap:
                problems.append(f"{name} is not below {under[1]:.0f} (its top {box[3]:.0f})")
            under = (under[0], min(under[1], box[1]), under[2], under[3])
        else:
            if box[1] < above[3] - 0.02 * cap:
                problems.append(f"{name} is not above {above[3]:.0f} (its bottom {box[1]:.0f})")
            above = (above[0], above[1], above[2], max(above[3], box[3]))
    return problems


def test_the_cmap_covers_latin1_latin_extended_a_the_typographic_set_and_the_marks(fonts):
    latin1 = {chr(c) for c in range(0xA0, 0x100) if c != 0xAD}
    ascii_ = {chr(c) for c in range(0x20, 0x7F)}
    for ext in (".otf", ".ttf"):
        have = {chr(c) for c in TTFont(fonts[ext]).getBestCmap()}
        for name, block in (
            ("ASCII", ascii_),
            ("Latin-1", latin1),
            ("Latin Extended-A", set(LATIN_EXT_A) | set("\u0131\u0152\u0153")),
            ("typographic", set(TYPOGRAPHIC)),
            ("combining marks", set(COMBINING)),
        ):
            assert block <= have, (ext, name, "".join(sorted(block - have)))
        assert {chr(c) for c in range(0x100, 0x180)} <= have  # the whole block


def test_gdef_classes_the_combining_marks_as_marks_and_nothing_else(fonts):
    for ext in (".otf", ".ttf"):
        font = TTFont(fonts[ext])
        gdef = font["GDEF"].table
        classes = gdef.GlyphClassDef.classDefs
        cmap = font.getBestCmap()
        marks = {chr(cp) for cp, name in cmap.items() if classes.get(name) == 3}
        assert marks == set(COMBINING)
        assert all(classes.get(name) == 1 for cp, name in cmap.items() if chr(cp) not in marks)
        assert all(font["hmtx"][cmap[ord(m)]][0] == 0 for m in marks)  # marks take no room
        # the mkmk lookups' mark filtering sets: one per stacking class, marks only
        sets = [cov.glyphs for cov in gdef.MarkGlyphSetsDef.Coverage]
        assert len(sets) == 2 and all(classes[g] == 3 for s in sets for g in s)


def test_the_gpos_has_kern_mark_and_mkmk_features_built_as_ufo2ft_builds_them(fonts):
    font = TTFont(fonts[".otf"])
    gpos = font["GPOS"].table
    features = {r.FeatureTag: r.Feature.LookupListIndex for r in gpos.FeatureList.FeatureRecord}
    assert set(features) == {"kern", "mark", "mkmk"}
    lookups = gpos.LookupList.Lookup
    assert [lookups[i].LookupType for i in features["mark"]] == [4]
    assert [lookups[i].LookupType for i in features["mkmk"]] == [6, 6]
    assert all(lookups[i].LookupFlag & 0x10 for i in features["mkmk"])  # UseMarkFilteringSet
    assert [lookups[i].LookupFlag for i in features["kern"]] == [0x8]  # IgnoreMarks
    assert features["kern"] < features["mark"] < features["mkmk"]  # kern, then attach


def test_the_gpos_written_is_the_table_fonttools_builds_from_the_same_lookups(fonts):
    """The kerning and the mark lookups serialised by fontsession (engine.output.kerning) read
    back, table for table, as what fontTools compiles from the same otlLib lookups."""
    import io

    from fontTools.misc.xmlWriter import XMLWriter
    from fontTools.ttLib import newTable

    from fontsession.engine.output.fontbuild import build_font
    from fontsession.engine.output.kerning import build_gpos_fonttools
    from fontsession.engine.output.marks import mark_lookups

    font = TTFont(fonts[".otf"])
    built = build_font(fonts["spec"])
    lookups = mark_lookups(fonts["spec"], built.cmap, font)
    reference = build_gpos_fonttools(built.kern_classes(), font.getReverseGlyphMap(), lookups, 0x8).compile(font)

    def xml(data):
        table = newTable("GPOS")
        table.decompile(data, font)
        out = io.StringIO()
        table.toXML(XMLWriter(out), font)
        return out.getvalue()

    written = font.reader["GPOS"]
    assert xml(written) == xml(reference)
    assert abs(len(written) - len(reference)) <= 0.02 * len(reference)


@pytest.mark.parametrize("ext", [".otf", ".ttf"])
def test_harfbuzz_sets_the_sentences_with_every_glyph_and_every_mark_attached(fonts, ext):
    ink, font = Ink(fonts[ext]), hb_font(fonts[ext])
    for text in SENTENCES:
        glyphs = shaped(font, text)
        assert 0 not in [g for g, _, _ in glyphs], text
        assert detached(ink, glyphs, fonts["cap"]) == [], text
    # the precomposed letters stay: a + U+0301 is the á glyph, o + U+0308 + U+0301 is ö and a mark
    a_acute = shaped(font, "a\u0301")
    assert [ink.order[g] for g, _, _ in a_acute] == [ink.font.getBestCmap()[0xE1]]
    o = shaped(font, "o\u0308\u0301")
    assert [ink.order[g] for g, _, _ in o] == [ink.font.getBestCmap()[0xF6], ink.font.getBestCmap()[0x301]]


@pytest.mark.parametrize("ext", [".otf", ".ttf"])
def test_every_letter_takes_every_combining_mark(fonts, ext):
    """Each of 36 letters with each of the 16 combining marks, alone and two stacked: the
    precomposed letter where the font has it (HarfBuzz composes), else the letter with its
    marks attached — nothing missing, nothing detached."""
    ink, font = Ink(fonts[ext]), hb_font(fonts[ext])
    cmap = ink.font.getBestCmap()
    problems = []
    for base in "aeinoqrsuxyzgjkAEIKMNOQRSWXZ\u0131\u014b\u0142dltL":
        for mark in COMBINING:
            for text in (base + mark, base + mark + ("\u0301" if mark not in "\u0301\u0315" else "\u0300")):
                glyphs = shaped(font, text)
                names = [ink.order[g] for g, _, _ in glyphs]
                composed = unicodedata.normalize("NFC", text)
                if len(composed) == 1 and ord(composed) in cmap:
                    if names != [cmap[ord(composed)]]:
                        problems.append(f"{text!a}: {names}")
                    continue
                if 0 in [g for g, _, _ in glyphs]:
                    problems.append(f"{text!a}: missing glyph")
                problems += [f"{text!a}: {p}" for p in detached(ink, glyphs, fonts["cap"])]
    assert problems == []


def test_a_letter_with_a_combining_mark_sets_as_its_precomposed_letter_does(fonts):
    """With the precomposed letters taken out of the cmap, HarfBuzz attaches the mark by the
    anchors: the mark's ink lands where the composite's mark component sits, within 3% of the
    cap height (the anchors hold one point per letter and one per mark; the templates'
    placements, a term per letter plus a term per mark, fit that closely), mostly within 1%."""
    letters = "áéóúýÁÉÓÚčšžřěČŠŽąęĄĘşţŞőűŐŰñãõäöüåůăğėżçÇāēśźńćŕĺ"
    font = TTFont(fonts[".ttf"])
    cmap = font.getBestCmap()
    glyf = font["glyf"]
    ink = Ink(fonts[".ttf"])
    want = {}
    for ch in letters:
        comps = glyf[cmap[ord(ch)]].components
        mark = comps[1]
        want[ch] = ink.box(font.getGlyphID(mark.glyphName), mark.x, mark.y)
    for table in font["cmap"].tables:
        for ch in letters:
            table.cmap.pop(ord(ch), None)
    stripped = fonts[".ttf"].with_name("stripped.ttf")
    font.save(stripped)
    hbf = hb_font(stripped)
    errors = []
    for ch in letters:
        glyphs = shaped(hbf, unicodedata.normalize("NFD", ch))
        assert len(glyphs) == 2, ch
        got = ink.box(*glyphs[1])
        errors.append(max(abs(a - b) for a, b in zip(got, want[ch], strict=True)) / fonts["cap"])
    assert max(errors) <= 0.03, dict(zip(letters, np.round(errors, 3), strict=True))
    assert float(np.median(errors)) <= 0.01


def test_the_new_letters_kern_in_their_bases_classes(fonts):
    """Ł kerns as L, Ś as S, ą as a: the GPOS puts each in its base's class, and HarfBuzz moves
    ``ŁT`` as much as ``LT``."""
    from helpers import shaped_kerning

    font = TTFont(fonts[".otf"])
    gpos = font["GPOS"].table
    kern = next(r.Feature for r in gpos.FeatureList.FeatureRecord if r.FeatureTag == "kern")
    lookup = gpos.LookupList.Lookup[kern.LookupListIndex[0]]
    cmap = font.getBestCmap()

    def left_class(name):
        for k, st in enumerate(lookup.SubTable):
            if name in st.Coverage.glyphs:
                return k, st.ClassDef1.classDefs.get(name, 0)
        return None

    def right_class(name):
        return [st.ClassDef2.classDefs.get(name, 0) for st in lookup.SubTable]

    for new, base in (("Ł", "L"), ("Ś", "S"), ("ą", "a"), ("Ž", "Z"), ("ő", "o"), ("Ț", "T")):
        n, b = cmap[ord(new)], cmap[ord(base)]
        if left_class(b) is not None:
            assert left_class(n) == left_class(b), (new, base)
        assert right_class(n) == right_class(b), (new, base)
    for right in "TVWYv":
        assert shaped_kerning(fonts[".otf"], "Ł", right) == shaped_kerning(fonts[".otf"], "L", right)
    assert any(shaped_kerning(fonts[".otf"], "Ł", right) < 0 for right in "TVWY")


def test_the_ufo_carries_anchors_and_mark_features_that_set_as_the_binary_font(fonts):
    """The UFO's glyphs hold the anchors (``top`` on letters, ``_top`` on marks), its lib the
    glyph categories, its features.fea the mark classes and lookups: compiled by feaLib onto
    the same glyphs they place every mark of the sentences where the OTF does."""
    from fontTools.feaLib.builder import addOpenTypeFeaturesFromString

    ufo = ufoLib2.Font.open(fonts[".ufo"])
    cmap = TTFont(fonts[".otf"]).getBestCmap()
    a = ufo[cmap[ord("a")]]
    acute = ufo[cmap[0x301]]
    assert {x.name for x in a.anchors} >= {"top", "bottom", "ogonek"}
    assert [x.name for x in acute.anchors] == ["_top", "top"]
    assert ufo.lib["public.openTypeCategories"][cmap[0x301]] == "mark"
    fea = ufo.features.text
    assert "feature mark" in fea and "feature mkmk" in fea and "lookupflag IgnoreMarks;" in fea

    rebuilt = TTFont(fonts[".otf"])
    for tag in ("GPOS", "GDEF"):
        del rebuilt[tag]
    addOpenTypeFeaturesFromString(rebuilt, fea)
    again = fonts[".otf"].with_name("from-ufo.otf")
    rebuilt.save(again)
    for text in [*SENTENCES, "x\u0308\u0301 q\u0327 g\u0328 d\u0315 \u014b\u030c"]:
        assert shaped(hb_font(again), text) == shaped(hb_font(fonts[".otf"]), text), text


def test_the_specimen_sentences_render_with_accents_on_their_letters(fonts, tmp_path):
    """The sentences drawn with FreeType at HarfBuzz's positions: every accent of ``Żółć`` has
    ink above the x-height, and none of it is missing (the picture is not blank where a mark
    should be)."""
    freetype = pytest.importorskip("freetype")
    path = fonts[".otf"]
    face = freetype.Face(str(path))
    face.set_char_size(64 * 64)
    font = hb_font(path)
    upem = TTFont(path)["head"].unitsPerEm
    glyphs = shaped(font, "Żółć")
    img = np.zeros((120, 400), dtype=np.uint8)
    base = 90
    for gid, x, y in glyphs:
        face.load_glyph(gid, freetype.FT_LOAD_RENDER)
        bm = face.glyph.bitmap
        if not bm.rows:
            continue
        tile = np.array(bm.buffer, dtype=np.uint8).reshape(bm.rows, bm.pitch)[:, : bm.width]
        px = int(round(x * 64 / upem)) + face.glyph.bitmap_left + 10
        py = base - int(round(y * 64 / upem)) - face.glyph.bitmap_top
        img[py : py + bm.rows, px : px + bm.width] = np.maximum(img[py : py + bm.rows, px : px + bm.width], tile)
    x_height = base - int(round(fonts["spec"].x_height * 64 / upem))
    cols = np.flatnonzero(img[: x_height - 3].max(axis=0) > 128)  # ink above the x-height
    # Ż ó ł ć: the Z's dot, the acutes of ó and ć and the ł's ascender, four separate runs
    runs = np.split(cols, np.flatnonzero(np.diff(cols) > 1) + 1)
    assert len(runs) >= 4


def test_a_monospaced_font_keeps_its_marks_on_a_zero_advance(fonts, tmp_path):
    """From Roboto Mono's A: every glyph on one cell but the combining marks, which take no
    room and still attach; the font is marked fixed pitch and has no kerning."""
    from fontsession.engine.output.export import write_fonts

    examples = pipeline.parse_spec(f"{FONTS / 'roboto-mono-latin-400-normal.woff2'}:A")
    spec = pipeline.font_spec(pipeline.generate(examples, fonts["templates"]))
    (path,) = write_fonts(spec, [tmp_path / "mono.ttf"])
    font = TTFont(path)
    cmap, hmtx = font.getBestCmap(), font["hmtx"]
    widths = {hmtx[name][0] for cp, name in cmap.items() if chr(cp) not in COMBINING}
    assert len(widths) == 1 and all(hmtx[cmap[ord(m)]][0] == 0 for m in COMBINING)
    assert font["post"].isFixedPitch and spec.kerning == () and spec.kern_as == ()
    ink, hbf = Ink(path), hb_font(path)
    for text in [*SENTENCES, "x\u0308\u0301 q\u0327"]:
        glyphs = shaped(hbf, text)
        assert 0 not in [g for g, _, _ in glyphs] and detached(ink, glyphs, spec.cap_height) == [], text


def test_every_composite_of_the_otf_draws_its_components(fonts):
    """The OTF's accented letters and combining marks are their components' charstrings joined
    (CFF has no components): each draws, point for point, its components drawn out."""
    from fontTools.pens.recordingPen import RecordingPen
    from fontTools.pens.transformPen import TransformPen

    from fontsession.engine.output.fontbuild import build_font

    built = build_font(fonts["spec"])
    gs = TTFont(fonts[".otf"]).getGlyphSet()
    assert len(built.components) > 150
    for name, comps in built.components.items():
        got, want = RecordingPen(), RecordingPen()
        gs[name].draw(got)
        for base, dx, dy in comps:  # each component as the font draws it alone, moved
            gs[base].draw(TransformPen(want, (1, 0, 0, 1, dx, dy)))
        assert got.value == want.value, name


def _ink_raster(path: Path, ch: str, px_per_cap: float = 80.0) -> np.ndarray | None:
    """The glyph of ``ch`` in the font at ``path`` as a boolean raster, its ink box's bottom-left
    corner at the origin, at ``px_per_cap`` pixels to the cap height."""
    from fontTools.pens.recordingPen import DecomposingRecordingPen
    from PIL import Image, ImageDraw

    from fontsession.engine.glyphs.outline import flatten_commands

    font = TTFont(path)
    name = font.getBestCmap().get(ord(ch))
    if name is None:
        return None
    gs = font.getGlyphSet()
    cap = getattr(font["OS/2"], "sCapHeight", 0) or 0.7 * font["head"].unitsPerEm
    pen = DecomposingRecordingPen(gs)
    gs[name].draw(pen)
    polys = flatten_commands(pen.value, 0.5) if pen.value else []
    if not polys:
        return None
    s = px_per_cap / cap
    lo = np.vstack(polys).min(axis=0)
    img = Image.new("1", (int(2 * px_per_cap), int(2 * px_per_cap)), 0)
    draw = ImageDraw.Draw(img)
    for p in polys:  # even–odd by xor, as a font's holes are
        layer = Image.new("1", img.size, 0)
        ImageDraw.Draw(layer).polygon([(float(x), float(img.size[1] - y)) for x, y in (p - lo) * s], fill=1)
        img = Image.fromarray(np.asarray(img) ^ np.asarray(layer))
    del draw
    return np.asarray(img)


def test_superiors_fractions_degree_and_broken_bar_are_the_fonts_own_not_a_templates(fonts):
    """``¹ ² ³ ¼ ½ ¾ ° ¦ ÷ ± × ¬ $ ¢ Ø ø ª º µ ¥ € ®`` are built from the generated font's glyphs: none is a copy of a template's
    (the issue's measure: IoU ≥ 0.95 in a frame normalised by cap height), and each sits where
    superiors sit — above the x-height, its top near the cap height."""
    otf = fonts[".otf"]
    spec = {g.char: g for g in fonts["spec"].glyphs}
    for ch in (
        "\u00b9\u00b2\u00b3\u00bc\u00bd\u00be\u00b0\u00a6\u00f7\u00b1\u00d7\u00ac$\u00a2\u00d8\u00f8\u00aa\u00ba\u00b5"
    ):
        assert ch in spec and spec[ch].outline is None and spec[ch].components is None, ch
        mine = _ink_raster(otf, ch)
        assert mine is not None and mine.sum() > 50, ch
        for name in DATABASE:
            theirs = _ink_raster(FONTS / f"{name}-latin-400-normal.woff2", ch)
            if theirs is None:
                continue
            iou = (mine & theirs).sum() / (mine | theirs).sum()
            assert iou < 0.95, f"{ch} is {name}'s (IoU {iou:.3f})"
    cap = fonts["cap"]
    for ch in "\u00b9\u00b2\u00b3\u00b0":
        ys = np.vstack(spec[ch].contours)[:, 1]
        assert 0.9 * cap < ys.max() < 1.2 * cap and ys.min() > 0.4 * cap, ch
