"""A few template conversions are what the code of commit 8ac9b3a made of them.

Speeding up conversion (or scheduling it differently) must not change a
converted model unless ``CONVERTER_VERSION`` is bumped: the cached
conversions of every user would silently stop matching what the code
computes.  The reference (``data/conversions_8ac9b3a.json``) holds, per
variant, the topology (compatible or the reason not, the skin's layout
size, the skeleton's vertices) and the geometry (the skeleton's
coordinates, the skin's bytes as SHA-256, cost, advance, side bearing,
scale) of glyphs taken through different paths: plain letters, variants
that fail, a glyph no variant fits (Kalam's ``Q``), a rescued one
(Source Code Pro's dotted ``0``, its mark set aside), an italic, symbols.
"""

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from fontsession.engine.conversion import templates
from fontsession.engine.conversion.convert import CONVERTER_VERSION

FONTS = Path(__file__).parents[3] / "templates" / "fonts"
REFERENCE = json.loads((Path(__file__).parent / "data" / "conversions_8ac9b3a.json").read_text())
#: CONVERTER_VERSION when the reference was made; a deliberate change of the
#: models bumps the version and makes a new reference (see the module docstring).
#: 17 (guided pruning also tried for a fit with a stroke end far from its prior) changed six
#: template conversions, none of these: the reference stands, as the tests below check.
REFERENCE_VERSION = "17"

_by_glyph: dict[tuple[str, str], list[dict]] = {}
for _g in REFERENCE["glyphs"]:
    _by_glyph.setdefault((_g["font"], _g["char"]), []).append(_g)


def test_the_reference_is_of_this_converter_version():
    assert CONVERTER_VERSION == REFERENCE_VERSION


@pytest.mark.parametrize("font, char", sorted(_by_glyph), ids=lambda x: x if len(x) > 1 else f"U+{ord(x):04X}")
def test_conversion_unchanged(font, char):
    [(ch, models)] = templates.convert_font(str(FONTS / f"{font}.woff2"), char)
    want = _by_glyph[(font, char)]
    assert ch == char
    assert [m.variant for m in models] == [w["variant"] for w in want]
    for m, w in zip(models, want, strict=True):
        assert (m.compatible, m.reason) == (w["compatible"], w["reason"]), m.variant
        if w["skeleton"] is None:
            assert m.skin is None and m.skeleton is None
            continue
        assert list(m.skin.shape) == w["skin_shape"]
        assert m.skeleton.shape == np.array(w["skeleton"]).shape  # the skeleton's topology
        np.testing.assert_array_equal(m.skeleton, np.array(w["skeleton"]))
        assert hashlib.sha256(m.skin.astype("<f8").tobytes()).hexdigest() == w["skin_sha256"]
        assert (m.cost, m.advance, m.lsb, m.scale) == (w["cost"], w["advance"], w["lsb"], w["scale"])
