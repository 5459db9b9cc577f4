"""The benchmark's shape measure: rasters (nonzero rule, bbox-centred) and IoU."""

from __future__ import annotations

import numpy as np
import pytest

from fontsession.bench.common import PX_PER_CAP, iou, iou_masks, raster


def rect(x0, y0, x1, y1, ccw=True):
    pts = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)
    return pts if ccw else pts[::-1].copy()


def test_raster_shape_and_area():
    r = raster([rect(0, 0, 0.5, 1.0)])
    assert r.dtype == bool
    assert r.shape == (128, 142)  # 2.0 × 2.2 cap at 64 px/cap, rounded up to even
    assert r.sum() == pytest.approx(0.5 * PX_PER_CAP * PX_PER_CAP, rel=0.02)


def test_raster_is_centred_on_the_bbox():
    r = raster([rect(0, 0, 0.5, 1.0)])
    rows, cols = np.nonzero(r)
    h, w = r.shape
    assert (rows.min() + rows.max() + 1) / 2 == pytest.approx(h / 2, abs=1)
    assert (cols.min() + cols.max() + 1) / 2 == pytest.approx(w / 2, abs=1)


def test_raster_row_zero_is_the_top():
    # an L: a tall stem with a foot at the bottom right
    shape = [np.array([[0, 0], [0.6, 0], [0.6, 0.2], [0.2, 0.2], [0.2, 1.0], [0, 1.0]], dtype=float)]
    r = raster(shape)
    rows, cols = np.nonzero(r)
    top, bottom = rows.min(), rows.max()
    assert r[bottom, cols.max()]  # the foot reaches right at the bottom
    assert not r[top, cols.max()]  # but not at the top


def test_empty():
    assert not raster([]).any()
    assert iou([], []) == 1.0
    assert iou([rect(0, 0, 1, 1)], []) == 0.0


def test_iou_with_itself_is_one():
    ring = [rect(0, 0, 1, 1), rect(0.3, 0.3, 0.7, 0.7, ccw=False)]
    assert iou(ring, ring) == 1.0


def test_centring_ignores_position():
    a = [rect(0, 0, 0.5, 1.0)]
    b = [rect(3.0, -0.7, 3.5, 0.3)]
    assert iou(a, b) == 1.0


def test_direction_of_a_single_contour_does_not_matter():
    assert iou([rect(0, 0, 0.6, 0.9)], [rect(0, 0, 0.6, 0.9, ccw=False)]) == 1.0


def test_half_width_square():
    assert iou([rect(0, 0, 1, 1)], [rect(0, 0, 0.5, 1)]) == pytest.approx(0.5, abs=0.02)


def test_ring_hole_is_empty():
    ring = raster([rect(0, 0, 1, 1), rect(0.25, 0.25, 0.75, 0.75, ccw=False)])
    h, w = ring.shape
    assert not ring[h // 2, w // 2]
    assert ring.sum() == pytest.approx(0.75 * PX_PER_CAP**2, rel=0.03)
    assert iou([rect(0, 0, 1, 1), rect(0.25, 0.25, 0.75, 0.75, ccw=False)], [rect(0, 0, 1, 1)]) == pytest.approx(
        0.75, abs=0.02
    )


def test_overlapping_same_direction_squares_fill_as_union():
    two = [rect(0, 0, 1, 1), rect(0.5, 0, 1.5, 1)]  # overlap has winding 2: filled (nonzero)
    union = [rect(0, 0, 1.5, 1)]
    assert iou(two, union) == 1.0


def test_iou_masks_symmetry_and_bounds():
    rng = np.random.default_rng(0)
    a = rng.random((20, 30)) > 0.5
    b = rng.random((20, 30)) > 0.5
    v = iou_masks(a, b)
    assert 0.0 <= v <= 1.0
    assert v == iou_masks(b, a)
    assert iou_masks(a, a) == 1.0


def test_leaving_a_family_out_takes_every_weight_of_it():
    """bench quality --hold-out family: Roboto Thin and Black go with Roboto Regular."""
    from types import SimpleNamespace

    from fontsession.bench.common import Bench

    fonts = [
        SimpleNamespace(id=i, family=f)
        for i, f in [
            ("roboto-400-normal", "Roboto"),
            ("roboto-100-normal", "Roboto"),
            ("lora-400-normal", "Lora"),
            ("roboto-slab-400-normal", "Roboto Slab"),
            ("roboto-900-normal", "Roboto"),
        ]
    ]
    bench = Bench.__new__(Bench)
    bench.templates = SimpleNamespace(fonts=fonts)
    bench.fonts = {f.id: f for f in fonts}
    assert bench.left_out("roboto-400-normal") == ["roboto-400-normal"]
    assert bench.left_out("roboto-400-normal", family=True) == [
        "roboto-400-normal",
        "roboto-100-normal",
        "roboto-900-normal",
    ]
    assert bench.left_out("lora-400-normal", family=True) == ["lora-400-normal"]
    assert bench.left_out("roboto-slab-400-normal", family=True) == ["roboto-slab-400-normal"]


def test_quality_and_speed_benches_run_on_a_small_database(small_templates):
    """bench quality (one template, then its family, held out) and bench speed end to end on
    the small template set: every figure is there and within its range."""
    from fontsession.bench.common import Bench
    from fontsession.bench.quality import run_quality
    from fontsession.bench.speed import run_speed

    folder, cache = small_templates
    bench = Bench(str(folder), str(cache))
    for family in (False, True):
        rep = run_quality(bench, limit=1, example_sets=("A",), family=family)
        assert rep["held_out"] == ("family" if family else "template")
        e = rep["summary"]["A"]
        assert e["templates"] == 1 and e["failed"] == 0
        assert 0.0 < e["fast"] <= 1.0 and 0.0 < e["oracle"] <= 1.0
        b = e["fast_excess_turning"]
        assert b["runs"] == 1 and 0.0 <= b["mean_share_ok"] <= 1.0
    rep = run_speed(bench, limit=1, solvers=("fast",), example_sets=("A",))
    (row,) = rep["rows"]
    assert row["fast"]["total"] > 0
