"""The Session API: revisions, incremental estimation, corrections kept, resume, exports.

Every session here uses a three-font template folder (``small_templates``
in conftest.py) so that the template cache is built once, in seconds.
"""

from __future__ import annotations

import hashlib
import json
import shutil

import numpy as np
import pytest
from fontTools.pens.areaPen import AreaPen
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.recordingPen import RecordingPen
from fontTools.ttLib import TTFont
from helpers import FONTS, svg

from fontsession import pipeline
from fontsession.errors import FontFileError, FontsessionError, GlyphError, SpecError, StoreError
from fontsession.session import Session
from fontsession.store import snapshot

PT = FONTS / "pt-serif-latin-400-normal.woff2"
BITTER = FONTS / "bitter-latin-400-normal.woff2"
MONT = FONTS / "montserrat-latin-400-normal.woff2"


@pytest.fixture
def make(tmp_path, small_templates):
    folder, cache = small_templates
    opened = []

    def make(name="s.fontsession", **kw):
        s = Session.create(tmp_path / name, templates=folder, cache=cache, **kw)
        opened.append(s)
        return s

    yield make
    for s in opened:
        s.close()


def reopen(s: Session) -> Session:
    path, cache = s.path, s._cache
    s.close()
    return Session.open(path, cache=cache)


def state(s: Session):
    """Everything a failed change must leave as it was."""
    return (
        s.current,
        [(r.id, r.parent, r.message) for r in s.revisions()],
        s.file.db.execute("SELECT count(*) FROM key_chars").fetchone()[0],
    )


def disc_svg(tmp_path):
    """A filled disc: an 'O' without a counter, which its skeleton model cannot fit."""
    return svg(tmp_path, '<circle cx="50" cy="50" r="40"/>', name="disc.svg")


# -- revisions ------------------------------------------------------------------------------


def test_each_change_is_one_revision_and_undo_redo_move_the_pointer(make):
    s = make()
    assert s.current is None and not s.can_undo
    r1 = s.add([f"{PT}:R"])
    r2 = s.add([f"{BITTER}:g"])
    assert (r1.id, r1.parent, r2.id, r2.parent) == (1, None, 2, 1)
    assert r2.key_chars == {"R": r1.key_chars["R"], "g": r2.key_chars["g"]}
    assert abs(sum(r2.skin_weights.values()) - 1) < 1e-6 and r2.penalty > 0
    assert s.undo().id == 1 and s.current == 1
    assert [k.char for k in s.key_chars()] == ["R"]
    assert s.redo().id == 2
    with pytest.raises(StoreError, match="nothing to redo"):
        s.redo()
    # a change after an undo branches; nothing is deleted; redo follows the latest branch
    s.undo()
    r3 = s.add([f"{MONT}:a"])
    assert r3.parent == 1
    assert [(r.id, r.parent) for r in s.revisions()] == [(1, None), (2, 1), (3, 1)]
    s.checkout(2)
    s.checkout(1)
    assert s.redo().id == 2  # 2 was current after 3
    s.checkout(1)
    s.checkout(3)
    s.undo()
    assert s.redo().id == 3
    s.undo()
    with pytest.raises(StoreError, match="nothing to undo"):
        s.undo()
    with pytest.raises(StoreError, match="no revision 9"):
        s.checkout(9)


def test_adding_a_char_again_replaces_it_and_keeps_the_old_version(make):
    s = make()
    first = s.add([f"{PT}:R"]).key_chars["R"]
    second = s.add([f"{BITTER}:R"]).key_chars["R"]
    assert second != first
    assert s.key_char("R").source.startswith("bitter-latin-400-normal.woff2")
    assert s.key_char("R", revision=1).version == first  # the old version stays in history
    assert s.key_char("R", revision=1).source.startswith("pt-serif")


def test_remove(make):
    s = make()
    s.add([f"{PT}:Rg"])
    rev = s.remove("g")
    assert list(rev.key_chars) == ["R"] and rev.parent == 1
    with pytest.raises(GlyphError, match="'x' is not a key character"):
        s.remove("x")


# -- key characters as given ------------------------------------------------------------------


def test_key_char_is_stored_as_given_in_its_own_units(make):
    s = make()
    s.add([f"{PT}:R"])
    kc = s.key_char("R")
    font = TTFont(PT)
    rec = RecordingPen()
    font.getGlyphSet()[font.getBestCmap()[ord("R")]].draw(rec)
    ours = RecordingPen()
    kc.draw(ours)
    # the same outline in the font's own units (after overlap removal: compare area and bounds)
    a, b = AreaPen(), AreaPen()
    rec.replay(a)
    ours.replay(b)
    assert abs(abs(a.value) - abs(b.value)) < 1e-3 * abs(a.value)
    bp, bo = BoundsPen(None), BoundsPen(None)
    rec.replay(bp)
    ours.replay(bo)
    assert np.allclose(bp.bounds, bo.bounds, atol=0.01)
    assert kc.units_per_em == font["head"].unitsPerEm
    assert kc.state == "ok" and kc.variant
    sha = hashlib.sha256(PT.read_bytes()).hexdigest()
    assert sha[:12] in kc.source
    # vertices in font units: inside the glyph's box
    x0, y0, x1, y1 = bo.bounds
    for x, y in kc.vertices.values():
        assert x0 - 5 <= x <= x1 + 5 and y0 - 5 <= y <= y1 + 5
    assert len(kc.owners) == len(kc.contours) == len(kc.on_curve)
    assert all(len(o) == len(c) for o, c in zip(kc.owners, kc.contours))
    names = set(kc.vertices) | {e[0] for e in kc.edges}
    assert sum(1 for o in kc.owners for e in o if e in names) > 0.8 * sum(len(o) for o in kc.owners)


def test_a_char_that_does_not_convert_is_kept_and_left_out(make, tmp_path):
    s = make()
    rev = s.add([f"O={disc_svg(tmp_path)}"])
    kc = s.key_char("O")
    assert kc.state == "needs correction" and "O" in kc.reason and kc.variant is None
    assert rev.penalty is None and rev.skin_weights == {}  # no usable key char: no font
    assert s.glyphs() == {}
    rev = s.add([f"{PT}:R"])
    assert rev.penalty is not None and set(rev.key_chars) == {"O", "R"}
    assert s.key_char("O").state == "needs correction"
    # the font is R's alone: the same weights as R on its own
    alone = make("alone.fontsession").add([f"{PT}:R"])
    assert rev.skin_weights.keys() == alone.skin_weights.keys()
    for k, w in alone.skin_weights.items():
        assert rev.skin_weights[k] == pytest.approx(w, abs=1e-9)


def test_a_char_that_needs_correction_has_a_skeleton_to_drag_and_its_owners(make):
    # Old Standard's E fits the skeleton but visits its parts out of order
    s = make()
    s.add([f"{FONTS / 'old-standard-tt-latin-400-normal.woff2'}:E"])
    kc = s.key_char("E")
    assert kc.state == "needs correction" and "not in the order" in kc.reason
    xs = np.concatenate([c[:, 0] for c in kc.contours])
    ys = np.concatenate([c[:, 1] for c in kc.contours])
    # every model vertex is placed (at its prior), inside the glyph's box
    assert set(kc.vertices) == {"top_l", "top_end", "mid", "mid_end", "bot_l", "bot_end"}
    for x, y in kc.vertices.values():
        assert xs.min() - 1 <= x <= xs.max() + 1 and ys.min() - 60 <= y <= ys.max() + 60
    assert kc.vertices["top_l"][1] > kc.vertices["mid"][1] > kc.vertices["bot_l"][1]
    # the failed conversion's owners show where it goes wrong
    assert {o for c in kc.owners for o in c} >= {"top_end", "mid_end", "bot_end"}
    # dragging a vertex of it pins the vertex where it was dropped
    x, y = kc.vertices["mid_end"]
    s.move_vertex("E", "mid_end", -30, 5)
    assert s.key_char("E").vertices["mid_end"] == pytest.approx((x - 30, y + 5))


def test_refused_chars_leave_the_session_unchanged(make, tmp_path):
    s = make()
    s.add([f"{PT}:R"])
    before = state(s)
    with pytest.raises(GlyphError, match="no skeleton model"):
        s.add([f"{PT}:&"])
    bad = tmp_path / "bad.woff2"
    bad.write_bytes(b"\0" * 64)
    with pytest.raises(FontFileError, match="bad.woff2"):
        s.add([f"{bad}:A"])
    with pytest.raises(SpecError):
        s.add(["nonsense"])
    assert state(s) == before


# -- incremental estimation ---------------------------------------------------------------------


def test_incremental_equals_from_scratch(make, small_templates):
    folder, cache = small_templates
    s = make()
    specs = [f"{PT}:R", f"{BITTER}:g", f"{MONT}:a", f"{BITTER}:K"]
    for spec in specs:
        rev = s.add([spec])
    from fontsession.store.cache import TemplateCache

    with TemplateCache(cache) as c:
        templates = pipeline.load_templates(folder, c)
    examples = [ex for spec in specs for ex in pipeline.parse_spec(spec)]
    gen = pipeline.generate(examples, templates)
    ids = templates.set.ids
    for i, t in enumerate(ids):
        assert rev.skin_weights.get(t, 0.0) == pytest.approx(gen.estimate.skin_weights[i], abs=1e-6)
        assert rev.skeleton_weights.get(t, 0.0) == pytest.approx(gen.estimate.skeleton_weights[i], abs=1e-6)
    assert rev.penalty == pytest.approx(gen.estimate.penalty, rel=1e-9)


def test_a_change_recomputes_only_the_changed_chars_rows(make, monkeypatch):
    s = make()
    s.add([f"{PT}:R"])
    s.add([f"{BITTER}:g"])
    calls = []
    real = pipeline.rows_of

    def counting(ex, ts):
        calls.append(ex.char)
        return real(ex, ts)

    monkeypatch.setattr(pipeline, "rows_of", counting)
    s.add([f"{MONT}:a"])
    assert calls == ["a"]
    s.transform("R", slant=5)
    assert calls == ["a", "R"]


def test_warm_start_gives_the_same_least_squares_answer(small_templates):
    from fontsession.engine.blending.estimate import Problem, simplex_lsq
    from fontsession.store.cache import TemplateCache

    folder, cache = small_templates
    with TemplateCache(cache) as c:
        templates = pipeline.load_templates(folder, c)
    rows = []
    for spec in (f"{PT}:R", f"{BITTER}:g"):
        for ex in pipeline.parse_spec(spec):
            ex.model = pipeline.convert_example(ex, templates.set)
            rows.append(pipeline.rows_of(ex, templates.set))
    p = Problem.from_rows(rows)
    cold = simplex_lsq(p.skin_A, p.skin_b)
    for start in (cold, np.ones(p.n) / p.n, np.eye(p.n)[0]):
        assert np.allclose(simplex_lsq(p.skin_A, p.skin_b, start=start), cold, atol=1e-9)


# -- edits ----------------------------------------------------------------------------------------


def test_edits_make_new_versions_and_keep_corrections(make):
    s = make()
    s.add([f"{PT}:R"])
    kc = s.key_char("R")
    name = next(iter(kc.vertices))
    x, y = kc.vertices[name]
    rev = s.move_vertex("R", name, 12.0, -7.0)
    moved = s.key_char("R")
    assert moved.version != kc.version and rev.key_chars["R"] == moved.version
    assert moved.vertices[name] == pytest.approx((x + 12.0, y - 7.0), abs=1e-6)
    # a later point move keeps the pinned vertex where the user put it
    s.move_point("R", 0, 2, 4.0, 3.0)
    again = s.key_char("R")
    assert again.vertices[name] == pytest.approx((x + 12.0, y - 7.0), abs=1e-6)
    assert again.contours[0][2] == pytest.approx(kc.contours[0][2] + [4.0, 3.0])
    assert np.allclose(np.delete(again.contours[0], 2, axis=0), np.delete(kc.contours[0], 2, axis=0))
    # resume: everything comes back, the corrections too
    s2 = reopen(s)
    back = s2.key_char("R")
    assert back.vertices[name] == pytest.approx((x + 12.0, y - 7.0), abs=1e-6)
    assert back.contours[0][2] == pytest.approx(again.contours[0][2])
    s2.close()


def test_assign_and_transform(make):
    s = make()
    s.add([f"{PT}:R"])
    kc = s.key_char("R")
    element = kc.edges[0][0]
    rev = s.assign("R", 0, 1, 4, element)
    assert "assign 0/1–4" in rev.message
    row = s.file.key_char(rev.key_chars["R"])
    assert [0, 1, 4, element] in json.loads(row["corrections"])["assignments"]
    before = AreaPen()
    kc.draw(before)
    s.transform("R", scale=(1.2, 1.0))
    scaled = AreaPen()
    s.key_char("R").draw(scaled)
    assert abs(scaled.value) == pytest.approx(1.2 * abs(before.value), rel=1e-6)
    s.transform("R", weight=20)
    heavier = AreaPen()
    s.key_char("R").draw(heavier)
    assert abs(heavier.value) > abs(scaled.value) * 1.05


@pytest.mark.parametrize(
    "bad, message",
    [
        (lambda s: s.move_vertex("R", "no_such_vertex", 1, 1), "no skeleton vertex 'no_such_vertex'"),
        (lambda s: s.move_point("R", 0, 10_000, 1, 1), "contour 0 has no point 10000"),
        (lambda s: s.move_point("R", 7, 0, 1, 1), "there is no contour 7"),
        (lambda s: s.assign("R", 0, 1, 4, ""), "empty assignment"),
        (lambda s: s.assign("R", 0, 1, 9999, "top_l"), "END 9999 is out of range"),
        (lambda s: s.assign("R", 0, 1, 4, "nowhere"), "no skeleton vertex or edge 'nowhere'"),
        (lambda s: s.transform("R", scale=(0.0, 1.0)), "collapses"),
        (lambda s: s.transform("R", weight=-400), "nothing of the outline|no area"),
        (lambda s: s.move_vertex("Q", "top", 1, 1), "'Q' is not a key character"),
    ],
)
def test_bad_edits_name_what_is_wrong_and_change_nothing(make, bad, message):
    s = make()
    s.add([f"{PT}:R"])
    before = state(s)
    with pytest.raises(FontsessionError, match=message):
        bad(s)
    assert state(s) == before


# -- resume, templates, snapshots, exports ----------------------------------------------------------


def test_opening_restores_everything_without_converting(make, monkeypatch):
    s = make()
    s.add([f"{PT}:R"])
    s.add([f"{BITTER}:g"])
    s.undo()
    expected = (s.current, s.revisions(), [k.to_json() for k in s.key_chars(2)], s.glyphs(2))
    import fontsession.session.keychars as session_module

    def boom(*a, **k):
        raise AssertionError("opening converted a key character")

    monkeypatch.setattr(session_module, "convert_corrected", boom)
    monkeypatch.setattr(pipeline, "convert_outline", boom)
    s2 = reopen(s)
    assert (s2.current, s2.revisions(), [k.to_json() for k in s2.key_chars(2)]) == expected[:3]
    glyphs = s2.glyphs(2)
    assert glyphs.keys() == expected[3].keys()
    assert all(np.array_equal(a, b) for ch in glyphs for a, b in zip(glyphs[ch], expected[3][ch]))
    s2.close()


def test_changed_template_database_warns_and_past_revisions_export_as_they_were(tmp_path, small_templates):
    folder, cache = small_templates
    mine = tmp_path / "templates"
    shutil.copytree(folder, mine)
    s = Session.create(tmp_path / "s.fontsession", templates=mine, cache=cache)
    s.add([f"{PT}:R"])
    s.export(tmp_path / "before.otf")
    s.close()
    (mine / "roboto-latin-400-normal.woff2").unlink()
    s = Session.open(tmp_path / "s.fontsession", cache=cache)
    assert len(s.warnings) == 1 and "template database changed" in s.warnings[0] and "−1" in s.warnings[0]
    s.export(tmp_path / "after.otf", 1)
    a, b = TTFont(tmp_path / "before.otf"), TTFont(tmp_path / "after.otf")
    for name in a.getGlyphOrder():
        ra, rb = RecordingPen(), RecordingPen()
        a.getGlyphSet()[name].draw(ra)
        b.getGlyphSet()[name].draw(rb)
        assert ra.value == rb.value, name
    s.add([f"{BITTER}:g"])  # goes on with what is there
    assert set(s.revision().skin_weights) <= {"lora-latin-400-normal", "roboto-slab-latin-400-normal"}
    s.close()
    s = Session.open(tmp_path / "s.fontsession", cache=cache)
    assert s.warnings == []  # the session now records the database it was computed with
    s.close()


def test_export_reopens_with_every_char_and_records_it(make, tmp_path):
    s = make()
    rev = s.add([f"{PT}:R", f"{BITTER}:g"])
    for ext in ("otf", "ttf", "ufo", "png"):
        out = s.export(tmp_path / f"out.{ext}")
        assert out.exists()
    font = TTFont(tmp_path / "out.otf")
    cmap = font.getBestCmap()
    assert set("ABCabc0123R g") <= {chr(c) for c in cmap}
    metrics = s.font_metrics()
    assert font["head"].unitsPerEm == metrics["units_per_em"]
    assert font["hmtx"][cmap[ord("g")]][0] == round(metrics["advances"]["g"])
    exports = s.file.exports()
    assert [e["format"] for e in exports] == ["otf", "ttf", "ufo", "png"]
    assert all(e["revision"] == rev.id for e in exports)
    # export --all: one file per revision
    s.remove("g")
    paths = s.export_all(tmp_path / "all")
    assert [p.name for p in paths] == ["rev-0001.otf", "rev-0002.otf"]
    assert ord("g") in TTFont(paths[0]).getBestCmap()


def test_unwritable_export_path_changes_nothing(make, tmp_path):
    s = make()
    s.add([f"{PT}:R"])
    before = (state(s), s.file.exports())
    with pytest.raises(FontsessionError, match="cannot write"):
        s.export(tmp_path / "no" / "such" / "folder" / "x.otf")
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        import os

        if os.access(locked, os.W_OK):  # running as root: a read-only folder is still writable
            target = tmp_path / "a-file"
            target.write_text("x")
            bad = target / "x.otf"
        else:
            bad = locked / "x.otf"
        with pytest.raises(FontsessionError, match="cannot write"):
            s.export(bad)
    finally:
        locked.chmod(0o700)
    with pytest.raises(SpecError, match="unknown output format"):
        s.export(tmp_path / "x.doc")
    assert (state(s), s.file.exports()) == before


def test_snapshots_folder_gets_every_revision_and_latest(make, tmp_path):
    snaps = tmp_path / "snaps"
    s = make(snapshots=snaps)
    s.add([f"{PT}:R"])
    s.add([f"{BITTER}:g"])
    s.flush()
    assert sorted(p.name for p in snaps.iterdir()) == ["latest.otf", "rev-0001.otf", "rev-0002.otf"]
    assert (snaps / "latest.otf").read_bytes() == (snaps / "rev-0002.otf").read_bytes()
    assert ord("g") in TTFont(snaps / "latest.otf").getBestCmap()


def test_a_failing_snapshot_folder_warns_and_keeps_the_revision(make, tmp_path):
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("in the way")
    s = make(snapshots=blocker / "snaps")
    rev = s.add([f"{PT}:R"])
    s.flush()
    assert s.current == rev.id and s.revision(rev.id).penalty is not None
    assert len(s.warnings) == 1 and "snapshot font of revision 1" in s.warnings[0]


def test_snapshot_roundtrip(make):
    s = make()
    s.add([f"{PT}:R"])
    spec = s._spec()
    again = snapshot.decode(snapshot.encode(spec))
    assert [g.char for g in again.glyphs] == [g.char for g in spec.glyphs]
    for a, b in zip(spec.glyphs, again.glyphs):
        assert a.outline == b.outline and a.advance == b.advance
        for ca, cb in zip(a.contours, b.contours):
            assert np.abs(np.asarray(ca) - cb).max() <= 1 / 32 + 1e-12


def test_an_exported_revision_kerns_and_accents_as_the_font_generated_directly(make, tmp_path):
    """The snapshot holds the kerning, the accented letters' components and the style
    classes: a revision exports the font ``generate`` writes from the same key characters
    (the snapshots of sessions before FSS3 held none of them: no GPOS, empty Á)."""
    from fontTools.pens.boundsPen import BoundsPen as Bounds

    s = make()
    s.add([f"{PT}:R"])
    out = s.export(tmp_path / "rev.otf")
    gen = pipeline.generate(pipeline.parse_spec(f"{PT}:R"), s.templates, s.solver)
    spec = pipeline.font_spec(gen)
    assert spec.kerning and any(g.components for g in spec.glyphs)
    direct = pipeline.write_output(gen, tmp_path / "direct.otf", spec=spec)
    fonts = [TTFont(out), TTFont(direct)]
    pairs = []
    for font in fonts:
        sub = font["GPOS"].table.LookupList.Lookup[0].SubTable
        got = {}
        for st in sub:
            for left in st.Coverage.glyphs:
                c1 = st.ClassDef1.classDefs.get(left, 0)
                for right, c2 in st.ClassDef2.classDefs.items():
                    v = st.Class1Record[c1].Class2Record[c2].Value1
                    if v is not None and getattr(v, "XAdvance", 0):
                        got[(left, right)] = v.XAdvance
        pairs.append(got)
    assert len(pairs[0]) > 100 and pairs[0] == pairs[1]
    for font in fonts:
        gs = font.getGlyphSet()
        pen = Bounds(gs)
        gs["Aacute"].draw(pen)
        assert pen.bounds is not None and pen.bounds[3] > font["OS/2"].sCapHeight  # the base and the accent above it
    assert fonts[0]["OS/2"].usWeightClass == fonts[1]["OS/2"].usWeightClass
    assert fonts[0]["post"].italicAngle == fonts[1]["post"].italicAngle
