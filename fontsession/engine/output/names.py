"""The font's names (the ``name`` table, and the same names in a UFO's info):
family and style, style linking, PostScript name, version and unique
identifier, and the weight class a style name implies.

``Regular``, ``Bold``, ``Italic`` and ``Bold Italic`` are style-linked (name
IDs 1/2); any other style goes to the typographic names (16/17), its legacy
family being the family and the style together.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from fontsession.engine.output.spec import FontSpec
from fontsession.errors import FontsessionError

#: Registered-vendor placeholder for fonts of no registered vendor.
VENDOR_ID = "NONE"

#: usWeightClass by style name (lower case, no spaces or hyphens, without
#: "italic" / "oblique"); any other style is 400.
_WEIGHTS = {
    "thin": 100,
    "hairline": 100,
    "extralight": 200,
    "ultralight": 200,
    "light": 300,
    "regular": 400,
    "book": 400,
    "normal": 400,
    "medium": 500,
    "semibold": 600,
    "demibold": 600,
    "bold": 700,
    "extrabold": 800,
    "ultrabold": 800,
    "black": 900,
    "heavy": 900,
}


def _ps_part(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._]", "", text)


def _revision(version: str) -> float:
    m = re.fullmatch(r"\s*(?:[Vv]ersion\s+)?(\d+)(?:\.(\d{1,3}))?\s*", str(version))
    if not m:
        raise FontsessionError(f"version {version!r} is not like '1.000'")
    major, minor = int(m.group(1)), m.group(2) or "0"
    if major > 32767:
        raise FontsessionError(f"version {version!r}: major version above 32767")
    return round(major + int(minor.ljust(3, "0")) / 1000.0, 3)


@dataclass
class Names:
    """The names of one font and what its style name says (weight, bold, italic)."""

    family: str
    style: str
    ribbi: bool
    full: str
    ps: str
    unique: str
    version: str  # "Version 1.000"
    revision: float
    weight: int
    bold: bool
    italic: bool
    typographic: bool = False  # name IDs 16/17 for a style-linked style too

    @classmethod
    def of(cls, spec: FontSpec) -> Names:
        family = " ".join(str(spec.family).split())
        if spec.revision is not None and (not isinstance(spec.revision, int) or spec.revision < 0):
            raise FontsessionError(f"revision {spec.revision!r} is not a revision number")
        style = " ".join(str(spec.style).split()) or "Regular"
        if not family:
            raise FontsessionError("the family name is empty")
        key = style.lower().replace(" ", "").replace("-", "")
        italic = "italic" in key or "oblique" in key
        rest = key.replace("italic", "").replace("oblique", "")
        weight = _WEIGHTS.get(rest, 400) if rest else 400
        if spec.weight_class is not None:
            if not 1 <= int(spec.weight_class) <= 1000:
                raise FontsessionError(f"weight class {spec.weight_class!r} is not in 1–1000")
            weight = int(spec.weight_class)
        bold = rest == "bold"
        ribbi = style in ("Regular", "Bold", "Italic", "Bold Italic")
        revision = _revision(spec.version)
        ps = (_ps_part(family) or "Untitled") + "-" + (_ps_part(style) or "Regular")
        ps = ps[:63]
        session = "" if spec.revision is None else f"; fontsession revision {spec.revision}"
        return cls(
            family=family,
            style=style,
            ribbi=ribbi,
            full=f"{family} {style}",
            ps=ps,
            unique=f"{revision:.3f};{VENDOR_ID};{ps}" + ("" if spec.revision is None else f";r{spec.revision}"),
            version=f"Version {revision:.3f}{session}",
            revision=revision,
            weight=weight,
            bold=bold,
            italic=italic,
            typographic=bool(getattr(spec, "typographic", False)),
        )

    def name_strings(self) -> dict:
        """The name table as FontBuilder.setupNameTable takes it."""
        strings = {
            "familyName": self.family,
            "styleName": self.style,
            "uniqueFontIdentifier": self.unique,
            "fullName": self.full,
            "version": self.version,
            "psName": self.ps,
        }
        if not self.ribbi:
            strings["familyName"] = f"{self.family} {self.style}"
            strings["styleName"] = "Italic" if self.italic else "Regular"
        if not self.ribbi or self.typographic:
            strings["typographicFamily"] = self.family
            strings["typographicSubfamily"] = self.style
        return strings
