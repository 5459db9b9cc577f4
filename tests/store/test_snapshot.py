"""Revision snapshots as bytes (fontsession.store.snapshot): exact round trips of the
second-difference varint format — glyphs, components, kerning and style classes —, files
written in the two earlier formats still read, and damage reported as a StoreError instead
of a wrong font."""

from __future__ import annotations

import json
import zlib

import numpy as np
import pytest

from fontsession.engine.output.export import FontSpec, GlyphShape
from fontsession.errors import StoreError
from fontsession.store import snapshot


def _spec() -> FontSpec:
    t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    ring = np.stack([300 + 250 * np.cos(t), 350 + 340 * np.sin(t)], axis=1)  # a dense 'O'
    hole = ring[::-1] * 0.6 + 120
    bar = np.array([[0.0, 0.0], [80.03125, 0.0], [80.03125, 700.0], [0.0, 700.0]])
    far = np.array([[-90000.0, -5.0], [90000.0, 3.0], [0.0, 120000.0]])  # long jumps
    key = (("moveTo", ((0.0, 0.0),)), ("lineTo", ((10.0, 700.0),)), ("closePath", ()))
    return FontSpec(
        family="T",
        style="Regular",
        units_per_em=1000,
        ascender=900,
        descender=-250,
        cap_height=700,
        x_height=500,
        version="1.000",
        tolerance=1.0,
        glyphs=(
            GlyphShape("O", (ring, hole), 600.0),
            GlyphShape("I", (bar,), 120.0),
            GlyphShape("x", (far,), 500.0),
            GlyphShape("l", (), 100.0, outline=key),
            GlyphShape("\u00cd", (), 120.0, components=(("I", 0.0, 0.0), ("\u00b4", 12.5, 640.0))),
            GlyphShape("\u00b4", (bar * 0.1 + 20,), 150.0, corners=(np.array([True, False, True, False]),)),
        ),
        kerning=(("O", "I", -12.4), ("I", "O", 30.6), ("x", "l", 0.2)),
        weight_class=350,
        width_class=4,
        italic_angle=-7.25,
    )


def _same(a: FontSpec, b: FontSpec, tol: float) -> None:
    assert [g.char for g in a.glyphs] == [g.char for g in b.glyphs]
    for ga, gb in zip(a.glyphs, b.glyphs):
        assert ga.advance == gb.advance and ga.outline == gb.outline
        assert len(ga.contours) == len(gb.contours)
        for ca, cb in zip(ga.contours, gb.contours):
            assert np.abs(np.asarray(ca) - cb).max() <= tol


def _same_font(a: FontSpec, b: FontSpec) -> None:
    """Everything besides the glyphs' shapes that the font is written from."""
    for ga, gb in zip(a.glyphs, b.glyphs):
        assert ga.components == gb.components
        assert (ga.corners is None) == (gb.corners is None)
        if ga.corners is not None:
            assert all(np.array_equal(ma, mb) for ma, mb in zip(ga.corners, gb.corners))
    # kerning in whole font units, as the font is written
    assert b.kerning == tuple((l, r, round(v)) for l, r, v in a.kerning)
    assert (b.weight_class, b.width_class, b.italic_angle) == (a.weight_class, a.width_class, a.italic_angle)


def test_round_trip_to_a_sixteenth_of_a_unit():
    spec = _spec()
    data = snapshot.encode(spec)
    assert data[:4] == b"FSS3"
    again = snapshot.decode(data)
    _same(spec, again, 1 / 32 + 1e-12)
    _same_font(spec, again)
    # and a decoded snapshot encodes to the same bytes (the coordinates are already on the grid)
    assert snapshot.encode(again) == data


def test_varints_round_trip_at_every_length():
    edges = [0, 1, -1, 63, -64, 64, -65, 8191, -8192, 8192, 2**20, -(2**27), 2**31 - 1, -(2**31)]
    x = np.array(edges + list(np.random.default_rng(0).integers(-(2**31), 2**31, 1000)), dtype=np.int64)
    assert np.array_equal(snapshot._unvarints(snapshot._varints(x)), x)
    assert len(snapshot._varints(np.array([63, -64], dtype=np.int64))) == 2  # one byte each
    assert len(snapshot._varints(np.array([2**31 - 1], dtype=np.int64))) == 5


def _encode_v1(spec: FontSpec) -> bytes:
    """The first format, as sessions written before FSS2 hold it: first differences, int32
    byte planes, zlib."""
    glyphs, coords = [], []
    for g in spec.glyphs:
        sizes = []
        if g.outline is None:
            for c in g.contours:
                q = np.rint(np.asarray(c) * 16).astype(np.int64)
                coords.append(np.diff(q, axis=0, prepend=np.zeros((1, 2), np.int64)).ravel())
                sizes.append(len(q))
        glyphs.append(
            {
                "char": g.char,
                "advance": g.advance,
                "sizes": sizes,
                "outline": None if g.outline is None else [[op, [list(p) for p in pts]] for op, pts in g.outline],
            }
        )
    head = {
        "family": spec.family,
        "style": spec.style,
        "units_per_em": spec.units_per_em,
        "ascender": spec.ascender,
        "descender": spec.descender,
        "cap_height": spec.cap_height,
        "x_height": spec.x_height,
        "version": spec.version,
        "tolerance": spec.tolerance,
        "glyphs": glyphs,
    }
    head_z = zlib.compress(json.dumps(head).encode())
    planes = np.concatenate(coords).astype("<i4").view(np.uint8).reshape(-1, 4).T.tobytes()
    return b"FSS1" + len(head_z).to_bytes(4, "little") + head_z + zlib.compress(planes)


def _encode_v2(spec: FontSpec) -> bytes:
    """The second format, as sessions written before FSS3 hold it: FSS3 without
    components, corners, kerning or style classes."""
    data = snapshot.encode(spec)
    n = int.from_bytes(data[4:8], "little")
    head = json.loads(zlib.decompress(data[8 : 8 + n]))
    kern = len(head["kern_left"])
    for key in ("weight_class", "width_class", "italic_angle", "kern_left", "kern_right"):
        del head[key]
    for g in head["glyphs"]:
        del g["components"], g["corners"]
    flat = snapshot._unvarints(zlib.decompress(data[8 + n :]))
    head_z = zlib.compress(json.dumps(head).encode())
    body = zlib.compress(snapshot._varints(flat[: len(flat) - kern]))
    return b"FSS2" + len(head_z).to_bytes(4, "little") + head_z + body


def test_a_snapshot_of_the_second_format_still_reads():
    spec = _spec()
    old = snapshot.decode(_encode_v2(spec))
    _same(spec, old, 1 / 32 + 1e-12)
    assert old.kerning == () and all(g.components is None for g in old.glyphs)
    _same(old, snapshot.decode(snapshot.encode(old)), 0.0)


def test_a_snapshot_of_the_first_format_still_reads():
    spec = _spec()
    old = snapshot.decode(_encode_v1(spec))
    _same(spec, old, 1 / 32 + 1e-12)
    _same(old, snapshot.decode(snapshot.encode(old)), 0.0)  # re-encoded, nothing moves


def test_the_new_format_is_smaller_on_dense_outlines():
    spec = _spec()
    assert len(snapshot.encode(spec)) < 0.8 * len(_encode_v1(spec))


@pytest.mark.parametrize("damage", ["magic", "truncated", "extra", "garbled"])
def test_damage_is_a_store_error(damage):
    data = bytearray(snapshot.encode(_spec()))
    n = int.from_bytes(data[4:8], "little")
    head, body = bytes(data[8 : 8 + n]), zlib.decompress(bytes(data[8 + n :]))
    if damage == "magic":
        bad = b"FSS9" + bytes(data[4:])
    elif damage == "truncated":  # the coordinates stop inside a number
        bad = b"FSS3" + bytes(data[4:8]) + head + zlib.compress(body[:-1] + b"\x80")
    elif damage == "extra":  # more coordinates than the glyphs have points
        bad = b"FSS3" + bytes(data[4:8]) + head + zlib.compress(body + b"\x02\x02")
    else:
        bad = bytes(data[: 8 + n]) + b"not zlib at all"
    with pytest.raises(StoreError):
        snapshot.decode(bad)


def test_the_mark_attachment_round_trips_and_older_snapshots_have_none():
    """A snapshot keeps the spec's anchors (engine.output.marks) and the letters kerned as their
    bases, so a past revision exports with its mark features and kerning classes; one written
    before them decodes with none."""
    from dataclasses import replace

    spec = replace(
        _spec(),
        marks=(("\u0301", "top", 75.5, 560.0),),
        bases=(("O", "top", 300.0, 760.25), ("O", "bottom", 300.0, -20.0)),
        mark_bases=(("\u0301", "top", 75.5, 760.0),),
        kern_as=(("\u00cd", "I", True, False),),
    )
    again = snapshot.decode(snapshot.encode(spec))
    # in whole font units, as the font is written (its anchors are rounded)
    assert again.marks == (("\u0301", "top", 76.0, 560.0),)
    assert again.bases == (("O", "top", 300.0, 760.0), ("O", "bottom", 300.0, -20.0))
    assert again.mark_bases == (("\u0301", "top", 76.0, 760.0),)
    assert again.kern_as == spec.kern_as
    assert snapshot.encode(again) == snapshot.encode(spec)
    plain = snapshot.decode(snapshot.encode(_spec()))
    assert plain.marks == plain.bases == plain.mark_bases == plain.kern_as == ()


def test_damaged_anchors_are_a_store_error():
    data = snapshot.encode(_spec())
    n = int.from_bytes(data[4:8], "little")
    head = json.loads(zlib.decompress(data[8 : 8 + n]))
    for bad in (
        [["\u0301", "top", "nowhere"]],
        {"chars": "\u0301", "classes": "tt"},
        {"chars": "\u0301", "classes": "?"},
    ):
        head["marks"] = bad
        head_z = zlib.compress(json.dumps(head).encode())
        with pytest.raises(StoreError):
            snapshot.decode(data[:4] + len(head_z).to_bytes(4, "little") + head_z + data[8 + n :])
    with pytest.raises(StoreError):  # and a spec whose anchor is not one
        from dataclasses import replace

        snapshot.encode(replace(_spec(), marks=(("\u0301", "sideways", 0.0, 0.0),)))
