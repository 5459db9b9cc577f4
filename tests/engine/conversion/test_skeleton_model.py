"""The standard skeleton models (templates/skeletons.toml) and their loader."""

from __future__ import annotations

import math
import string
from pathlib import Path

import pytest

from fontsession.engine.conversion.skeleton_model import (
    MIN_ANGLE_DEG,
    ModelVertex,
    SkeletonModel,
    load_models,
    parse_models,
    rotation,
    validate,
)
from fontsession.errors import TemplateError

CHARS = string.ascii_uppercase + string.ascii_lowercase + string.digits
#: Punctuation and spacing accents with models (the output set's strokes).
PUNCTUATION = ".,:;!\u00a1?'-\u2013\u2014_\u00af|/\\()[]+<>\u2039\u203a^\u02c6`\u00b4\u00a8\u02dc~\u02da\u00b8\u2018\u2019\u201a\u00b7\u2022"
#: Symbols of several strokes or pieces.
SYMBOLS = "={}#%\u00bf\u00a9"
#: Latin Extended-A's new letters and marks: ŋ ĸ ſ, ˇ ˘ ˛ ˝, the comma below, the turned comma,
#: the caron's vertical form.
LATIN_EXT = "\u014b\u0138\u017f\u02c7\u02d8\u02db\u02dd\u0326\u0312\u0315"

#: Counters of every (character, variant) as a reader of the glyph counts them.
HOLES = {
    **{c: 0 for c in CHARS + PUNCTUATION + SYMBOLS + LATIN_EXT},
    "#": 1,
    "%": 2,
    "\u00a9": 1,
    "\u02da": 1,  # the ring accent
    "A": 1,
    "B": 2,
    "D": 1,
    "O": 1,
    "P": 1,
    "Q": 1,
    "R": 1,
    "a": 1,
    "b": 1,
    "d": 1,
    "e": 1,
    "g": 1,
    "o": 1,
    "p": 1,
    "q": 1,
    "0": 1,
    "4": 1,
    "6": 1,
    "8": 2,
    "9": 1,
}
HOLES_BY_VARIANT = {
    "g/double": 2,
    "g/double_open": 1,
    "4/open": 0,
    "4/open_flush": 0,
    "P/open": 0,
    "6/open": 0,
    "9/open": 0,
    "0/slashed": 2,
    "Q/looped": 2,
    "k/looped": 1,
}


@pytest.fixture(scope="module")
def models() -> dict[str, tuple[SkeletonModel, ...]]:
    return load_models()


def all_models(models):
    return [m for variants in models.values() for m in variants]


# -- the data ---------------------------------------------------------------------


def test_default_path_is_the_templates_file(models):
    here = Path(__file__).resolve().parents[3] / "templates" / "skeletons.toml"
    assert load_models(here).keys() == models.keys()


def test_every_character_has_a_model(models):
    assert sorted(models) == sorted(CHARS + PUNCTUATION + SYMBOLS + LATIN_EXT)
    for c in CHARS + PUNCTUATION + LATIN_EXT:
        assert len(models[c]) >= 1
        assert all(m.char == c for m in models[c])


def test_single_and_double_storey_variants(models):
    assert len(models["a"]) >= 2
    assert len(models["g"]) >= 2
    assert {m.cycle_count() for m in models["g"]} == {1, 2}


def test_every_model_validates(models):
    bad = {m.key: validate(m) for m in all_models(models) if validate(m)}
    assert bad == {}


def test_cycles_equal_counters(models):
    for m in all_models(models):
        want = HOLES_BY_VARIANT.get(m.key, HOLES[m.char])
        assert m.holes == want, m.key
        assert m.cycle_count() == want, m.key
        assert sum(m.cycle_count(i) for i in range(len(m.components()))) == want


def test_i_and_j_are_two_pieces(models):
    for c in "ij":
        for m in models[c]:
            comps = m.components()
            assert len(comps) == 2, m.key
            dots = [comp for comp in comps if m.vertices[comp[0]].kind == "dot"]
            assert len(dots) == 1 and len(dots[0]) == 1
            dot = m.vertices[dots[0][0]]
            stem_top = max(m.vertices[v].prior[1] for v in comps[0] + comps[1] if v != dots[0][0])
            assert dot.prior[1] > stem_top


def test_other_characters_are_one_piece_except_a_detached_tail(models):
    for m in all_models(models):
        if m.char in "ij" or m.key == "Q/detached":
            continue
        # punctuation of several pieces: a dot under a stroke, two dots; two
        # bars; two rings and a slash; a ring around a C
        pieces = {
            ":": 2,
            ";": 2,
            "!": 2,
            "\u00a1": 2,
            "?": 2,
            "\u00bf": 2,
            "\u00a8": 2,
            "\u02dd": 2,  # the double acute
            "=": 2,
            "%": 3,
            "\u00a9": 2,
        }.get(m.char, 1)
        assert len(m.components()) == pieces, m.key


def test_kinds_and_degrees(models):
    want = {"terminal": {1}, "corner": {2}, "dot": {0}, "junction": {3, 4}}
    for m in all_models(models):
        for v, vert in enumerate(m.vertices):
            assert m.degree(v) in want[vert.kind], (m.key, vert.name)
            assert (vert.toward is not None) == (vert.kind == "corner"), (m.key, vert.name)


def test_crossings_are_degree_four(models):
    for key in (
        "X/default",
        "x/default",
        "K/default",
        "k/plain",
        "k/looped",
        "8/default",
        "t/default",
        "f/default",
        "4/closed",
        "4/open",
        "Q/crossing",
        "Q/looped",
        "W/crossed",
        "w/crossed",
        "R/leg_at_stem",
    ):
        char, variant = key.split("/")
        m = next(x for x in models[char] if x.variant == variant)
        assert 4 in [m.degree(v) for v in range(len(m.vertices))], key


def test_variant_names(models):
    for _char, variants in models.items():
        names = [m.variant for m in variants]
        assert len(set(names)) == len(names)
        if len(variants) == 1:
            assert names == ["default"]
        else:
            assert "default" not in names


def test_priors_lie_in_the_frame(models):
    for m in all_models(models):
        for vert in m.vertices:
            u, y = vert.prior
            assert -0.05 <= u <= 1.05, (m.key, vert.name)
            assert -0.3 <= y <= 1.1, (m.key, vert.name)


def test_rotation_is_counter_clockwise_from_east(models):
    m = next(x for x in models["X"])
    centre = m.index("cross")
    rot = rotation(m, centre)
    ends = [m.vertices[m.other(e, centre)].name for e in rot]
    assert ends == ["top_r", "top_l", "foot_l", "foot_r"]
    for mm in all_models(models):
        for v in range(len(mm.vertices)):
            r = rotation(mm, v)
            assert sorted(r) == sorted(mm.incident(v))


def test_rotations_are_unambiguous(models):
    for m in all_models(models):
        for v, vert in enumerate(m.vertices):
            angles = []
            for e in m.incident(v):
                (x0, y0), (x1, y1) = vert.prior, m.vertices[m.other(e, v)].prior
                angles.append(math.degrees(math.atan2(y1 - y0, x1 - x0)) % 360)
            angles.sort()
            gaps = [b - a for a, b in zip(angles, angles[1:])] + [360 - angles[-1] + angles[0]] if angles else []
            assert all(g >= MIN_ANGLE_DEG for g in gaps if len(angles) > 1), (m.key, vert.name)


def test_model_api(models):
    a = models["A"][0]
    assert a.key == "A/default"
    apex = a.index("apex")
    assert a.vertices[apex].kind == "corner" and a.vertices[apex].toward == (0.0, 1.0)
    assert a.degree(apex) == 2 and len(a.incident(apex)) == 2
    assert a.components() == (tuple(range(len(a.vertices))),)
    assert a.cycle_count(0) == a.cycle_count() == 1
    with pytest.raises(KeyError):
        a.index("nope")
    i = models["i"][0]
    comps = i.components()
    assert comps == tuple(sorted(comps, key=min))
    assert [i.cycle_count(k) for k in range(len(comps))] == [0, 0]


# -- validation of hand-built models ----------------------------------------------------


def _model(vertices, edges, holes=None) -> SkeletonModel:
    vs = tuple(ModelVertex(n, k, p, t) for n, k, p, t in vertices)
    return SkeletonModel("T", "default", vs, tuple(edges), "", holes)


def test_validate_reports_crossing_edges():
    m = _model(
        [
            ("a", "terminal", (0, 0), None),
            ("b", "terminal", (1, 1), None),
            ("c", "terminal", (0, 1), None),
            ("d", "terminal", (1, 0), None),
        ],
        [(0, 1), (2, 3)],
        holes=0,
    )
    assert any("cross" in p for p in validate(m))


def test_validate_reports_close_directions():
    m = _model(
        [
            ("a", "junction", (0, 0), None),
            ("b", "terminal", (1, 0), None),
            ("c", "terminal", (1, 0.1), None),
            ("d", "terminal", (-1, 0), None),
        ],
        [(0, 1), (0, 2), (0, 3)],
        holes=0,
    )
    assert any("same direction" in p for p in validate(m))


def test_validate_reports_a_corner_that_is_no_extreme():
    m = _model(
        [("a", "terminal", (0, 0), None), ("b", "corner", (0.5, 0.5), (0.0, -1.0)), ("c", "terminal", (1, 0), None)],
        [(0, 1), (1, 2)],
        holes=0,
    )
    assert any("extreme" in p for p in validate(m))
    ok = _model(
        [("a", "terminal", (0, 0), None), ("b", "corner", (0.5, 0.5), (0.0, 1.0)), ("c", "terminal", (1, 0), None)],
        [(0, 1), (1, 2)],
        holes=0,
    )
    assert validate(ok) == []


def test_validate_reports_wrong_holes_and_self_loops():
    tri = [
        ("a", "corner", (0, 1), (0.0, 1.0)),
        ("b", "corner", (-1, 0), (-1.0, 0.0)),
        ("c", "corner", (1, 0), (1.0, 0.0)),
    ]
    assert validate(_model(tri, [(0, 1), (1, 2), (2, 0)], holes=1)) == []
    assert any("cycles" in p for p in validate(_model(tri, [(0, 1), (1, 2), (2, 0)], holes=0)))
    assert any("self-loop" in p for p in validate(_model(tri, [(0, 0)], holes=0)))


# -- the loader rejects broken files ------------------------------------------------------------

GOOD = """
[[model]]
char = "L"
variant = "default"
holes = 0
vertices = [
  { name = "top",    kind = "terminal", at = [0.1, 0.98] },
  { name = "corner", kind = "corner",   at = [0.1, 0.04], toward = [-1.0, -1.0] },
  { name = "end",    kind = "terminal", at = [0.96, 0.04] },
]
edges = [["top", "corner"], ["corner", "end"]]
"""


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "skeletons.toml"
    path.write_text(text, encoding="utf-8")
    return path


def _rejects(tmp_path: Path, text: str, *words: str) -> str:
    with pytest.raises(TemplateError) as info:
        load_models(_write(tmp_path, text))
    message = str(info.value)
    assert "\n" not in message
    for w in words:
        assert w in message, message
    return message


def test_loader_reads_a_good_file(tmp_path):
    got = load_models(_write(tmp_path, GOOD))
    (m,) = got["L"]
    assert m.key == "L/default" and m.holes == 0
    assert [v.name for v in m.vertices] == ["top", "corner", "end"]
    assert m.edges == ((0, 1), (1, 2))
    assert m.vertices[1].toward == (-1.0, -1.0)


def test_loader_rejects_kind_that_does_not_match_degree(tmp_path):
    _rejects(
        tmp_path,
        GOOD.replace('"corner", kind = "corner"', '"corner", kind = "terminal"').replace(", toward = [-1.0, -1.0]", ""),
        "L/default",
        "corner",
        "degree",
    )


def test_loader_rejects_a_junction_of_degree_two(tmp_path):
    text = GOOD.replace(
        'kind = "corner",   at = [0.1, 0.04], toward = [-1.0, -1.0]', 'kind = "junction", at = [0.1, 0.04]'
    )
    _rejects(tmp_path, text, "L/default", "junction")


def test_loader_rejects_unknown_kind(tmp_path):
    _rejects(tmp_path, GOOD.replace('kind = "terminal", at = [0.1', 'kind = "stub", at = [0.1'), "L/default", "stub")


def test_loader_rejects_corner_without_toward(tmp_path):
    _rejects(tmp_path, GOOD.replace(", toward = [-1.0, -1.0]", ""), "L/default", "toward")


def test_loader_rejects_unknown_vertex_name(tmp_path):
    _rejects(tmp_path, GOOD.replace('["corner", "end"]', '["corner", "ned"]'), "L/default", "ned")


def test_loader_rejects_duplicate_edge(tmp_path):
    text = GOOD.replace(
        'edges = [["top", "corner"], ["corner", "end"]]',
        'edges = [["top", "corner"], ["corner", "end"], ["end", "corner"]]',
    )
    _rejects(tmp_path, text, "L/default", "two edges")


def test_loader_rejects_duplicate_vertex_name(tmp_path):
    _rejects(tmp_path, GOOD.replace('name = "end"', 'name = "top"'), "L/default", "twice")


def test_loader_rejects_crossing_drawing(tmp_path):
    text = """
[[model]]
char = "X"
variant = "default"
holes = 0
vertices = [
  { name = "a", kind = "terminal", at = [0.0, 0.0] },
  { name = "b", kind = "terminal", at = [1.0, 1.0] },
  { name = "c", kind = "terminal", at = [0.0, 1.0] },
  { name = "d", kind = "terminal", at = [1.0, 0.0] },
]
edges = [["a", "b"], ["c", "d"]]
"""
    _rejects(tmp_path, text, "X/default", "cross")


def test_loader_rejects_wrong_holes(tmp_path):
    _rejects(tmp_path, GOOD.replace("holes = 0", "holes = 1"), "L/default", "holes")
    _rejects(tmp_path, GOOD.replace("holes = 0\n", ""), "L/default", "holes")


def test_loader_rejects_self_loop(tmp_path):
    _rejects(tmp_path, GOOD.replace('["corner", "end"]', '["end", "end"]'), "L/default", "self-loop")


def test_loader_rejects_two_definitions_and_bad_variant_names(tmp_path):
    _rejects(tmp_path, GOOD + GOOD, "L/default", "twice")
    _rejects(tmp_path, GOOD.replace('variant = "default"', 'variant = "plain"'), "default")
    two = GOOD + GOOD.replace('variant = "default"', 'variant = "heavy"')
    _rejects(tmp_path, two, "several variants")


def test_loader_rejects_broken_toml_and_missing_file(tmp_path):
    _rejects(tmp_path, "[[model]\nchar = ", "TOML")
    _rejects(tmp_path, "", "no [[model]]")
    with pytest.raises(TemplateError, match="cannot read"):
        load_models(tmp_path / "missing.toml")


def test_parse_models_names_the_model_by_number(tmp_path):
    bad = GOOD + GOOD.replace('char = "L"', 'char = "V"').replace('["corner", "end"]', '["corner", "x"]')
    with pytest.raises(TemplateError, match=r"model #2 \(V/default\)"):
        parse_models(bad)


def test_rotation_starts_at_the_smallest_angle():
    # Edges to the east (0°), north (90°), west (180°) and just south of east (350°).
    m = _model(
        [
            ("c", "junction", (0.0, 0.0), None),
            ("s", "terminal", (1.0, -0.18), None),
            ("w", "terminal", (-1.0, 0.0), None),
            ("n", "terminal", (0.0, 1.0), None),
            ("e", "terminal", (1.0, 0.0), None),
        ],
        [(0, 1), (2, 0), (0, 3), (4, 0)],
        holes=0,
    )
    assert [m.vertices[m.other(e, 0)].name for e in rotation(m, 0)] == ["e", "n", "w", "s"]
    assert rotation(m, 1) == (0,)


def test_default_path_falls_back_to_the_bundled_models(tmp_path, monkeypatch):
    (tmp_path / "fonts").mkdir()
    monkeypatch.setenv("FONTSESSION_TEMPLATES", str(tmp_path))
    got = load_models()
    assert sorted(got) == sorted(CHARS + PUNCTUATION + SYMBOLS + LATIN_EXT)


def test_default_path_prefers_the_template_directory(tmp_path, monkeypatch):
    _write(tmp_path, GOOD)
    monkeypatch.setenv("FONTSESSION_TEMPLATES", str(tmp_path))
    assert list(load_models()) == ["L"]
