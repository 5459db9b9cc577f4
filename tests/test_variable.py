"""The family's variable font (issue 23, ``--variable``): ``<Family>-VF.ttf``, ``wght`` 400–700
from the Regular to the Bold, opened again with fontTools and looked inside: its axes and
instances, interpolation compatibility, OTS, its instances against the static Regular and Bold
on rasters, and a few letters along the axis."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pytest
from fontTools.pens.freetypePen import FreeTypePen
from fontTools.ttLib import TTFont
from fontTools.varLib.instancer import instantiateVariableFont

from fontsession.cli.main import main

CORPUS = Path(__file__).resolve().parent / "corpus" / "fonts"
EXAMPLE = f"{CORPUS / 'alegreya-latin-400-normal.woff2'}:A"

pytestmark = pytest.mark.xdist_group("family")


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """``(folder, the --json report's variable part)`` of one ``generate --family --variable``."""
    out = tmp_path_factory.mktemp("variable") / "fam"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["generate", "--family", str(out), "--variable", "--json", "--example", EXAMPLE]) == 0
    report = json.loads(buf.getvalue())
    return out, report["family"]["variable"]


def _vf(folder: Path) -> Path:
    found = sorted(folder.glob("*-VF.ttf"))
    assert len(found) == 1, found
    return found[0]


def _static(folder: Path, style: str) -> TTFont:
    return TTFont(next(p for p in folder.glob(f"*-{style}.ttf")))


def test_the_file_axes_instances_and_stat(made):
    folder, report = made
    vf = _vf(folder)
    assert report["file"] == str(vf)
    assert vf.stem.split("-")[0] == next(folder.glob("*-Regular.ttf")).stem.split("-")[0]
    font = TTFont(vf)
    assert "glyf" in font and "gvar" in font and "HVAR" in font
    (axis,) = font["fvar"].axes
    assert (axis.axisTag, axis.minValue, axis.defaultValue, axis.maxValue) == ("wght", 400, 400, 700)
    name = font["name"]
    instances = {name.getDebugName(i.subfamilyNameID): i.coordinates["wght"] for i in font["fvar"].instances}
    assert instances == {"Regular": 400, "Bold": 700}
    stat = font["STAT"].table
    assert [a.AxisTag for a in stat.DesignAxisRecord.Axis] == ["wght"]
    values = {name.getDebugName(v.ValueNameID): v.Value for v in stat.AxisValueArray.AxisValue}
    assert values == {"Regular": 400, "Bold": 700}
    assert font["OS/2"].usWeightClass == 400
    assert "GPOS" in font  # the Regular's kerning and marks


def test_what_varies_is_what_is_reported(made):
    """Every glyph the report counts as compatible has deltas; the ones it names as not varied
    have none: no silent fallback."""
    from fontTools.agl import UV2AGL

    folder, report = made
    font = TTFont(_vf(folder))
    gvar, glyf = font["gvar"].variations, font["glyf"]
    simple = [n for n in font.getGlyphOrder() if not glyf[n].isComposite() and glyf[n].numberOfContours > 0]
    moving = {n for n in simple if any(any(c != (0, 0) for c in v.coordinates if c) for v in gvar.get(n, []))}
    fixed = {UV2AGL.get(ord(c), f"uni{ord(c):04X}") for c in report["not_varied"]}
    assert report["compatible"] == len(moving)
    assert report["compatible"] >= 0.9 * report["outlines"]  # nearly every outline varies
    assert not (moving & fixed)
    assert set(simple) - moving <= fixed | {".notdef"}
    assert report["composites"] > 100  # the accented letters' components move with the weight
    for letters in ("HOaegS", "nopqrstuvw"):
        assert not set(letters) & set(report["not_varied"])


def test_interpolatable_and_ots_find_nothing(made, tmp_path):
    import ots
    from fontTools.varLib import interpolatable

    vf = _vf(made[0])
    out = tmp_path / "problems.json"
    problems = interpolatable.main([str(vf), "--json", "--output", str(out)])
    assert not problems, json.dumps(problems)[:500]
    res = ots.sanitize(str(vf), str(tmp_path / "sane.ttf"), capture_output=True)
    assert res.returncode == 0, res.stderr


def _raster(font: TTFont, glyph: str) -> np.ndarray:
    """The glyph's ink, nonzero winding (overlaps united), at 0.5 px a unit."""
    gs = font.getGlyphSet()
    pen = FreeTypePen(gs)
    gs[glyph].draw(pen)
    return pen.array(width=700, height=700, transform=(0.5, 0, 0, 0.5, 100, 200)) > 0.5


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    union = (a | b).sum()
    return 1.0 if union == 0 else float((a & b).sum() / union)


def _outline_points(font: TTFont, glyph: str) -> np.ndarray:
    """Points every quarter unit along the glyph's outline (components drawn out)."""
    from fontTools.pens.recordingPen import DecomposingRecordingPen

    from fontsession.engine.output.variable import _FlattenPen

    gs = font.getGlyphSet()
    rec = DecomposingRecordingPen(gs)
    gs[glyph].draw(rec)
    flat = _FlattenPen()
    for op, pts in rec.value:
        getattr(flat, op)(*pts)
    flat._close()
    out = []
    for p in flat.polys:
        q = np.vstack((p, p[:1]))
        for a, b in zip(q[:-1], q[1:], strict=True):
            k = max(1, int(np.hypot(*(b - a)) / 0.25))
            out.append(a + (b - a) * np.linspace(0, 1, k, endpoint=False)[:, None])
    return np.vstack(out) if out else np.zeros((0, 2))


def _distance(a: np.ndarray, b: np.ndarray) -> float:
    """The furthest any point of either outline lies from the other (Hausdorff), font units."""
    from scipy.spatial import cKDTree

    if not len(a) or not len(b):
        return 0.0 if len(a) == len(b) else float("inf")
    return float(max(cKDTree(b).query(a)[0].max(), cKDTree(a).query(b)[0].max()))


@pytest.mark.parametrize(("wght", "style"), [(400, "Regular"), (700, "Bold")])
def test_instances_match_the_static_fonts(made, wght, style):
    """The instance at 400 is the static Regular, at 700 the static Bold (but for the glyphs the
    report names as not varied): each glyph's raster overlaps the static's (IoU at 0.5 px a unit)
    and its outline lies within a few units of the static's.  Both are fitted from the same
    polygons but apart, each to its own tolerance and rounding, so they differ by a unit or so
    along the whole outline — as much as the static TTF and OTF of one style differ. So the
    worst glyph is held to 0.97 and 8 units, or to how far that glyph's own TTF and OTF are
    apart where they are further (a small round stroke end: the two masters' fit together
    keeps fewer of its points than either alone)."""
    folder, report = made
    vf = TTFont(_vf(folder))
    instance = instantiateVariableFont(vf, {"wght": wght})
    static = _static(folder, style)
    otf = TTFont(next(p for p in folder.glob(f"*-{style}.otf")))
    fixed = {ord(c) for c in report["not_varied"]}
    theirs, cff = static.getBestCmap(), otf.getBestCmap()
    ious, far, bound_iou, bound_far = {}, {}, {}, {}
    for cp, name in instance.getBestCmap().items():
        if wght == 700 and cp in fixed:
            continue  # the Regular in both masters: reported
        ch, ttf = chr(cp), _raster(static, theirs[cp])
        ious[ch] = _iou(_raster(instance, name), ttf)
        far[ch] = _distance(_outline_points(instance, name), _outline_points(static, theirs[cp]))
        bound_iou[ch], bound_far[ch] = 0.97, 8.0
        if ious[ch] < 0.97 or far[ch] > 8.0:  # past the plain bound: the TTF-vs-OTF gap, if wider
            bound_iou[ch] = min(0.97, _iou(ttf, _raster(otf, cff[cp])))
            bound_far[ch] = max(8.0, _distance(_outline_points(static, theirs[cp]), _outline_points(otf, cff[cp])))
    assert len(ious) > 300
    worse = [(c, round(v, 3), round(bound_iou[c], 3)) for c, v in ious.items() if v < bound_iou[c]]
    assert not worse, worse
    assert float(np.median(list(ious.values()))) >= 0.985
    further = [(c, round(v, 1), round(bound_far[c], 1)) for c, v in far.items() if v > bound_far[c]]
    assert not further, further
    assert sum(1 for v in ious.values() if v < 0.97) <= 3, sorted(ious.items(), key=lambda kv: kv[1])[:5]
    assert float(np.median(list(far.values()))) <= 2.0
    for letter in "HOaegS":
        assert instance["hmtx"][instance.getBestCmap()[ord(letter)]][0] == static["hmtx"][theirs[ord(letter)]][0]


def _contours(font: TTFont, glyph: str) -> list[list]:
    from fontTools.pens.recordingPen import DecomposingRecordingPen

    gs = font.getGlyphSet()
    pen = DecomposingRecordingPen(gs)
    gs[glyph].draw(pen)
    out, cur = [], []
    for op, pts in pen.value:
        cur.append((op, pts))
        if op in ("closePath", "endPath"):
            out.append(cur)
            cur = []
    return out


def _loops(contour: list) -> bool:
    """The contour crosses itself: its area under the nonzero rule differs from its own area."""
    import pathops
    from fontTools.pens.areaPen import AreaPen

    from fontsession.engine.output.curves import draw_contours

    area = AreaPen()
    draw_contours(contour, area)
    path = pathops.Path()
    draw_contours(contour, path.getPen())
    path.simplify(fix_winding=True)
    return abs(path.area - abs(area.value)) > max(4.0, 1e-3 * abs(area.value))


def test_no_kink_along_the_axis(made):
    """Ten instances of a few letters: ink grows with the weight, and no contour of any of them
    loops over itself."""
    vf = TTFont(_vf(made[0]))
    weights = np.linspace(400, 700, 10)
    instances = [instantiateVariableFont(vf, {"wght": float(w)}) for w in weights]
    cmap = vf.getBestCmap()
    for letter in "HOaegS":
        name = cmap[ord(letter)]
        ink = [int(_raster(f, name).sum()) for f in instances]
        assert all(b >= a for a, b in zip(ink, ink[1:], strict=False)), (letter, ink)
        assert ink[-1] > 1.2 * ink[0], (letter, ink)
        for w, f in zip(weights, instances, strict=True):
            for k, contour in enumerate(_contours(f, name)):
                assert not _loops(contour), (letter, w, k)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["generate", "-o", "{tmp}/x.otf", "--variable", "--example", EXAMPLE], "--variable writes a family's"),
        (["generate", "--variable", "--example", EXAMPLE], "give --family DIR too"),
    ],
)
def test_variable_without_a_family_is_one_line(tmp_path, capsys, args, message):
    args = [a.format(tmp=tmp_path) for a in args]
    assert main(args) == 1
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err
    assert not list(tmp_path.iterdir())


def test_a_session_exports_its_variable_font(tmp_path, capsys):
    session = tmp_path / "s.fsn"
    assert main(["new", str(session)]) == 0
    assert main(["add", str(session), EXAMPLE]) == 0
    capsys.readouterr()
    assert main(["export", str(session), "-o", str(tmp_path / "x.otf"), "--variable"]) == 1
    err = capsys.readouterr().err
    assert "give --family DIR" in err and err.count("\n") == 1
    out = tmp_path / "fam"
    assert main(["export", str(session), "--family", str(out), "--variable"]) == 0
    printed = capsys.readouterr().out
    assert "(9 files)" in printed and "-VF.ttf, wght 400-700;" in printed and "outlines vary" in printed
    font = TTFont(_vf(out))
    assert font["fvar"].axes[0].axisTag == "wght"
    regular = _static(out, "Regular")
    for name_id in (1, 2, 5):  # the Regular's names: the default instance is the Regular
        assert font["name"].getDebugName(name_id) == regular["name"].getDebugName(name_id)
