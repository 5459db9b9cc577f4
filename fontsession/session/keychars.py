"""The key characters of a session and their versions.

Every change of a key character (its import, each edit) is a new *version*:
a row of the session file holding the outline exactly as given, the edited
outline, the corrections, the edit log and the stored conversion, so opening
never re-converts.  A revision names the version of each key character it
used.  A key character that does not convert is kept, ``needs correction``
with the reason, and left out of the estimate.  Each version's least-squares
rows are derived from its conversion once and kept in memory.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fontTools.pens.recordingPen import RecordingPen
from fontTools.pens.transformPen import TransformPen

from .. import pipeline
from ..engine.conversion.convert import CONVERTER_VERSION, GlyphModel
from ..engine.conversion.corrections import Corrections, convert_corrected, point_owners
from ..engine.conversion.templates import models
from ..engine.glyphs.outline import Outline, file_sha256
from ..engine.glyphs.points import outline_points
from ..errors import GlyphError, SpecError
from ..store.session_file import SessionFile, pack, unpack
from .revisions import RevisionGraph

__all__ = ["KeyChar", "KeyChars", "Version", "OK", "NEEDS_CORRECTION", "read_specs", "prior_position", "variant_models"]

OK, NEEDS_CORRECTION = "ok", "needs correction"


@dataclass(frozen=True)
class KeyChar:
    """One version of a key character, in its own font units."""

    char: str
    version: int
    source: str
    state: str
    reason: str
    variant: str | None
    units_per_em: float
    cap_height: float
    contours: list[np.ndarray]
    on_curve: list[np.ndarray]
    vertices: dict[str, tuple[float, float]]
    edges: list[tuple[str, str, str]]
    owners: list[list[str]]
    outline: Outline = field(repr=False, compare=False, default=None)
    #: The capital whose model it was converted with, when its font draws
    #: the lowercase as capitals (``a`` of Bebas Neue: ``"A"``); else None.
    drawn_as: str | None = None

    def draw(self, pen) -> None:
        """The (edited) outline, font units."""
        self.outline.draw(pen)

    def to_json(self) -> dict:
        return {
            "char": self.char,
            "version": self.version,
            "source": self.source,
            "state": self.state,
            "reason": self.reason,
            "variant": self.variant,
            "drawn_as": self.drawn_as,
            "units_per_em": self.units_per_em,
            "cap_height": self.cap_height,
            "vertices": {k: [round(v[0], 3), round(v[1], 3)] for k, v in self.vertices.items()},
            "edges": [list(e) for e in self.edges],
            "contours": [[[round(float(x), 3), round(float(y), 3)] for x, y in c] for c in self.contours],
            "on_curve": [[bool(b) for b in m] for m in self.on_curve],
        }


# -- one key-character version, decoded ---------------------------------------------------------


@dataclass
class Version:
    id: int
    char: str
    parent: int | None
    source: str
    sha256: str
    given: Outline  # font units, exactly as given
    outline: Outline  # font units, edited
    units_per_em: float
    cap_height: float
    ascender: float | None
    descender: float | None
    family: str | None
    italic: bool | None
    corrections: Corrections
    edits: list
    state: str
    reason: str
    variant: str | None
    model: GlyphModel | None  # the stored conversion (cap units)
    owners: list
    capital_form: bool = False  # its font draws the lowercase as capitals
    monospaced: bool = False  # its font sets every letter on one advance
    #: Where the source file is on disk (absolute), and how it is read: ``"svg"`` (a
    #: drawing) or ``"font"``.  None in versions stored before the session file kept it.
    path: str | None = None
    kind: str | None = None

    @property
    def label(self) -> str:
        return f"{self.source}:{self.char}" if self.sha256 != "drawn" else f"drawn {self.char}"

    @property
    def frame(self) -> dict:
        """Its font's units, metrics and style: what a new version of it keeps."""
        return {
            "units_per_em": self.units_per_em,
            "cap_height": self.cap_height,
            "ascender": self.ascender,
            "descender": self.descender,
            "family": self.family,
            "italic": self.italic,
            "capital_form": self.capital_form,
            "monospaced": self.monospaced,
        }

    def example(self) -> pipeline.ExampleGlyph:
        ex = pipeline.ExampleGlyph(
            self.char,
            _scaled(self.outline, 1.0 / self.cap_height),
            self.label,
            self.units_per_em,
            self.cap_height,
            self.ascender,
            self.descender,
            self.family,
            self.italic,
            capital_form=self.capital_form,
            monospaced=self.monospaced,
        )
        ex.model = self.model
        return ex


def _outline_json(outline: Outline) -> dict:
    return {
        "advance": outline.advance,
        "commands": [[op, [None if p is None else [p[0], p[1]] for p in pts]] for op, pts in outline.commands],
    }


def _outline_from(obj: dict) -> Outline:
    return Outline(
        tuple((op, tuple(None if p is None else (p[0], p[1]) for p in pts)) for op, pts in obj["commands"]),
        obj["advance"],
    )


def _scaled(outline: Outline, s: float) -> Outline:
    rec = RecordingPen()
    outline.draw(TransformPen(rec, (s, 0, 0, s, 0, 0)))
    return Outline(tuple(rec.value), outline.advance * s)


# -- the key characters of a session ---------------------------------------------------------------


class KeyChars:
    """The key-character versions of one session file, decoded on first use and kept with their rows.

    ``templates`` gives the template database (loaded by the session on
    first use); converting a version and deriving its rows need it.
    """

    def __init__(self, file: SessionFile, graph: RevisionGraph, templates: Callable[[], pipeline.Templates]):
        self.file = file
        self.graph = graph
        self._templates = templates
        self.versions: dict[int, Version] = {}
        self.rows: dict[int, object] = {}

    # -- reading -----------------------------------------------------------------------------------

    def version(self, vid: int) -> Version:
        v = self.versions.get(vid)
        if v is None:
            r = self.file.key_char(vid)
            v = Version(
                r["id"],
                r["char"],
                r["parent"],
                r["source"],
                r["sha256"],
                _outline_from(unpack(r["given"])),
                _outline_from(unpack(r["outline"])),
                r["units_per_em"],
                r["cap_height"],
                r["ascender"],
                r["descender"],
                r["family"],
                None if r["italic"] is None else bool(r["italic"]),
                Corrections.from_json(r["corrections"]),
                json.loads(r["edits"]),
                r["state"],
                r["reason"] or "",
                r["variant"],
                GlyphModel.from_bytes(bytes(r["conversion"])) if r["conversion"] is not None else None,
                unpack(r["owners"]) if r["owners"] is not None else [],
                bool(r.get("capital_form")),
                bool(r.get("monospaced")),
                r.get("source_path"),
                r.get("source_kind"),
            )
            self.versions[vid] = v
        return v

    def key_chars(self, revision: int | None = None) -> list[KeyChar]:
        return [self.key_char_of(self.version(v)) for v in self.graph.key_versions(revision).values()]

    def key_char(self, char: str, revision: int | None = None) -> KeyChar:
        versions = self.graph.key_versions(revision)
        if char not in versions:
            have = "".join(versions) or "none"
            raise GlyphError(f"{char!r} is not a key character of this revision (key characters: {have})")
        return self.key_char_of(self.version(versions[char]))

    def key_char_of(self, v: Version) -> KeyChar:
        """What the command line and the app are shown of a version."""
        pts = outline_points(v.outline)
        # A capital form was converted with its capital's model, scaled.
        model_char = (
            v.model.char
            if v.model is not None
            else (v.char.upper() if v.capital_form and len(v.char.upper()) == 1 else v.char)
        )
        unit = v.cap_height / (v.model.scale if v.model is not None else 1.0)
        variants = models().get(model_char, ())
        model = next((m for m in variants if m.variant == v.variant), variants[0] if variants else None)
        vertices: dict[str, tuple[float, float]] = {}
        edges: list[tuple[str, str, str]] = []
        if model is not None:
            names = [mv.name for mv in model.vertices]
            edges = [(f"{names[a]}-{names[b]}", names[a], names[b]) for a, b in model.edges]
            if v.model is not None and v.model.skeleton is not None:
                for name, p in zip(names, v.model.skeleton, strict=False):
                    vertices[name] = (float(p[0]) * unit, float(p[1]) * unit)
            for name, x, y in v.corrections.vertices:
                vertices[name] = (float(x) * v.cap_height, float(y) * v.cap_height)
            if v.model is None or v.model.skeleton is None:
                # Not fitted: the model's priors in the glyph's box, so that
                # the user has a skeleton to drag into place (each drag pins).
                for name in names:
                    vertices.setdefault(name, prior_position(model_char, v, name))
        owners = v.owners if v.owners else [[""] * len(p) for p, _ in pts]
        return KeyChar(
            v.char,
            v.id,
            _source_text(v),
            v.state,
            v.reason,
            v.variant,
            v.units_per_em,
            v.cap_height,
            [p for p, _ in pts],
            [m for _, m in pts],
            vertices,
            edges,
            owners,
            v.outline,
            model_char if model_char != v.char else None,
        )

    def rows_of(self, v: Version):
        rows = self.rows.get(v.id)
        if rows is None:
            rows = self.rows[v.id] = pipeline.rows_of(v.example(), self._templates().set)
        return rows

    # -- new versions ------------------------------------------------------------------------------

    def new_version(
        self,
        char: str,
        *,
        source: str,
        sha256: str,
        given: Outline,
        outline: Outline,
        frame: dict,
        corrections: Corrections,
        edits: list,
        parent: int | None,
        path: str | None = None,
        kind: str | None = None,
    ) -> Version:
        """A key-character version (not yet stored), converted."""
        v = Version(
            0,
            char,
            parent,
            source,
            sha256,
            given,
            outline,
            frame["units_per_em"],
            frame["cap_height"],
            frame.get("ascender"),
            frame.get("descender"),
            frame.get("family"),
            frame.get("italic"),
            corrections,
            edits,
            NEEDS_CORRECTION,
            "",
            None,
            None,
            [],
            bool(frame.get("capital_form")),
            bool(frame.get("monospaced")),
            path,
            kind,
        )
        ex = v.example()
        outline_in, model_char, scale = pipeline.conversion_input(ex)
        variants = pipeline.variants_of(model_char, f"{source}:{char}" if sha256 != "drawn" else "drawn")
        convs = convert_corrected(outline_in, model_char, variants, corrections.scaled(scale), lsb=0.0)
        try:
            conv = pipeline.pick_conversion(ex, self._templates().set, convs, scale)
        except GlyphError as exc:
            v.reason = str(exc).removeprefix(f"{ex.source}: ")
            # Where the failed conversion got as far as owners, show them:
            # they are what the user corrects.
            labelled = [c for c in convs if c.segment_labels is not None]
            if labelled:
                v.variant = labelled[0].model.variant
                try:
                    v.owners = point_owners(labelled[0], outline_in)
                except Exception:
                    v.owners = []
            return v
        v.state, v.variant, v.model = OK, conv.model.variant, conv.model
        try:
            v.owners = point_owners(conv, outline_in)
        except Exception:  # owners are for display; a failure there must not lose the char
            v.owners = []
        return v

    def store(self, v: Version) -> int:
        """Insert ``v`` (inside the caller's ``file.write()``); its id."""
        vid = self.file.insert_key_char(
            {
                "char": v.char,
                "parent": v.parent,
                "source": v.source,
                "sha256": v.sha256,
                "given": pack(_outline_json(v.given)),
                "outline": pack(_outline_json(v.outline)),
                "units_per_em": v.units_per_em,
                "cap_height": v.cap_height,
                "ascender": v.ascender,
                "descender": v.descender,
                "family": v.family,
                "italic": None if v.italic is None else int(v.italic),
                "corrections": v.corrections.to_json(),
                "edits": json.dumps(v.edits),
                "state": v.state,
                "reason": v.reason,
                "variant": v.variant,
                "conversion": v.model.to_bytes() if v.model is not None else None,
                "owners": pack(v.owners) if v.owners else None,
                "converter": CONVERTER_VERSION,
                "capital_form": int(v.capital_form),
                "monospaced": int(v.monospaced),
                "source_path": v.path,
                "source_kind": v.kind,
            }
        )
        v.id = vid
        self.versions[vid] = v
        return vid


def read_specs(specs: list[str]) -> list[tuple[str, dict]]:
    """The characters of ``FONTFILE:CHARS`` / ``CHAR=FILE.svg`` specs, as :meth:`KeyChars.new_version` arguments."""
    new: list[tuple[str, dict]] = []
    for spec in specs:
        path = _spec_path(spec)
        kind = "svg" if _is_svg_spec(spec) else "font"
        examples = pipeline.parse_spec(spec)
        sha = file_sha256(path)
        for ex in examples:
            pipeline.variants_of(ex.char, ex.source)  # refuse a char with no model up front
            fu = _scaled(ex.outline, ex.cap_height)
            frame = {
                "units_per_em": ex.units_per_em,
                "cap_height": ex.cap_height,
                "ascender": ex.ascender,
                "descender": ex.descender,
                "family": ex.family,
                "italic": ex.italic,
                "capital_form": ex.capital_form,
                "monospaced": ex.monospaced,
            }
            new.append(
                (
                    ex.char,
                    dict(
                        source=path.name,
                        sha256=sha,
                        given=fu,
                        outline=fu,
                        frame=frame,
                        corrections=Corrections(),
                        edits=[],
                        path=str(path.resolve()),
                        kind=kind,
                    ),
                )
            )
    return new


# -- helpers ----------------------------------------------------------------------------------------


def _source_text(v: Version) -> str:
    return "drawn" if v.sha256 == "drawn" else f"{v.source} (sha256 {v.sha256[:12]})"


def _is_svg_spec(spec: str) -> bool:
    return "=" in spec and len(spec.split("=", 1)[0]) == 1


def _spec_path(spec: str) -> Path:
    if _is_svg_spec(spec):
        return Path(spec.split("=", 1)[1])
    if ":" in spec:
        return Path(spec.rsplit(":", 1)[0])
    raise SpecError(f"{spec!r} is neither FONTFILE:CHARS nor CHAR=FILE.svg")


def variant_models(char: str, variant: str | None):
    """The skeleton models of ``char`` in ``variant`` (all of its models when none is that variant)."""
    variants = models().get(char, ())
    chosen = [m for m in variants if m.variant == variant]
    return chosen or list(variants)


def prior_position(char: str, v: Version, name: str) -> tuple[float, float]:
    """A vertex's prior position in the outline's font units (the conversion did not place it)."""
    from fontTools.pens.boundsPen import BoundsPen

    m = next(m for m in variant_models(char, v.variant) if any(x.name == name for x in m.vertices))
    u, y = next(x.prior for x in m.vertices if x.name == name)
    pen = BoundsPen(None)
    v.outline.draw(pen)
    x0, _, x1, y1 = pen.bounds or (0, 0, v.cap_height, v.cap_height)
    # a capital form stands as high as it is drawn, not at cap height
    return (x0 + u * (x1 - x0), y * (y1 if v.capital_form else v.cap_height))
