"""The Session API: the one thing the command line and the terminal app call.

A session is a file (:mod:`fontsession.store.session_file`) holding key
characters and every revision of the font that followed from them.  This
module is the pipeline (:mod:`fontsession.pipeline`) plus that file:

* every change (``add``, ``remove``, the four edits) is **one** revision made
  in **one** transaction, and returns it; on a :class:`FontsessionError`
  the session is unchanged;
* revisions are append-only and a ``current`` pointer moves between them
  (``undo``: to the parent; ``redo``: to the child that was current most
  recently; a change after an undo branches);
* each key-character version's conversion is stored, so opening never
  re-converts; its least-squares rows are derived from it once and kept in
  memory, so a change re-estimates from the cached rows of the others and
  the rows of the one that changed, warm-started from the current weights;
* a key character that does not convert is kept, ``needs correction`` with
  the reason, and left out of the estimate;
* each revision stores a snapshot of its font (:mod:`fontsession.store.snapshot`):
  exports of past revisions come from it.

The contract is written down in ``SESSION_API.md``.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fontTools.pens.recordingPen import RecordingPen
from fontTools.pens.transformPen import TransformPen

from . import pipeline
from .engine.conversion.convert import CONVERTER_VERSION, GlyphModel
from .engine.conversion.templates import CHARSET, models
from .engine.glyphs import edit
from .engine.glyphs.outline import Outline, file_sha256, flatten_commands
from .errors import FontsessionError, GlyphError, SpecError, StoreError
from .store import snapshot as snapshots
from .store.session_file import SessionBusy, SessionFile, pack, unpack

from .engine.conversion.corrections import Corrections, convert_corrected, element_names, point_owners
from .engine.glyphs.points import outline_points

__all__ = ["Session", "KeyChar", "Revision", "SessionBusy", "EXPORT_FORMATS"]

EXPORT_FORMATS = (".otf", ".ttf", ".ufo", ".png", ".svg")
OK, NEEDS_CORRECTION = "ok", "needs correction"


@dataclass(frozen=True)
class Revision:
    """One revision of the font (a row of the session's history)."""

    id: int
    parent: int | None
    time: str
    message: str
    key_chars: dict[str, int]           # char -> key-char version used
    skin_weights: dict[str, float]
    skeleton_weights: dict[str, float]
    top_templates: list[str]
    penalty: float | None
    seconds: dict[str, float]

    def to_json(self) -> dict:
        return {"id": self.id, "parent": self.parent, "time": self.time, "message": self.message,
                "key_chars": self.key_chars, "skin_weights": self.skin_weights,
                "skeleton_weights": self.skeleton_weights, "top_templates": self.top_templates,
                "penalty": self.penalty}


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
        return {"char": self.char, "version": self.version, "source": self.source, "state": self.state,
                "reason": self.reason, "variant": self.variant, "drawn_as": self.drawn_as,
                "units_per_em": self.units_per_em, "cap_height": self.cap_height,
                "vertices": {k: [round(v[0], 3), round(v[1], 3)] for k, v in self.vertices.items()},
                "edges": [list(e) for e in self.edges],
                "contours": [[[round(float(x), 3), round(float(y), 3)] for x, y in c] for c in self.contours],
                "on_curve": [[bool(b) for b in m] for m in self.on_curve]}


# -- one key-character version, decoded ---------------------------------------------------------


@dataclass
class _Version:
    id: int
    char: str
    parent: int | None
    source: str
    sha256: str
    given: Outline           # font units, exactly as given
    outline: Outline         # font units, edited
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
    monospaced: bool = False    # its font sets every letter on one advance

    @property
    def label(self) -> str:
        return f"{self.source}:{self.char}" if self.sha256 != "drawn" else f"drawn {self.char}"

    def example(self) -> pipeline.ExampleGlyph:
        ex = pipeline.ExampleGlyph(
            self.char, _scaled(self.outline, 1.0 / self.cap_height), self.label, self.units_per_em,
            self.cap_height, self.ascender, self.descender, self.family, self.italic,
            capital_form=self.capital_form, monospaced=self.monospaced)
        ex.model = self.model
        return ex


def _outline_json(outline: Outline) -> dict:
    return {"advance": outline.advance,
            "commands": [[op, [None if p is None else [p[0], p[1]] for p in pts]] for op, pts in outline.commands]}


def _outline_from(obj: dict) -> Outline:
    return Outline(tuple((op, tuple(None if p is None else (p[0], p[1]) for p in pts))
                         for op, pts in obj["commands"]), obj["advance"])


def _scaled(outline: Outline, s: float) -> Outline:
    rec = RecordingPen()
    outline.draw(TransformPen(rec, (s, 0, 0, s, 0, 0)))
    return Outline(tuple(rec.value), outline.advance * s)


# -- the session ----------------------------------------------------------------------------------


class Session:
    """An open session file.  Use :meth:`create` or :meth:`open`."""

    def __init__(self, file: SessionFile, cache=None, progress=None):
        self.file = file
        self.path = file.path
        self._cache = cache
        self._progress = progress
        self._templates: pipeline.Templates | None = None
        self._versions: dict[int, _Version] = {}
        self._rows: dict[int, object] = {}
        self._specs: dict[int, object] = {}
        self._writer: ThreadPoolExecutor | None = None
        self.warnings: list[str] = []
        self.solver = file.get("solver", "fast")
        tdir = file.get("templates_dir", "")
        self.templates_dir = Path(tdir) if tdir else None
        snaps = file.get("snapshots", "")
        self.snapshots = Path(snaps) if snaps else None
        self._fingerprint = self._template_fingerprint()
        self._check_templates()

    # -- opening ---------------------------------------------------------------------------------

    @classmethod
    def create(cls, path, templates=None, solver: str = "fast", snapshots=None, force: bool = False,
               cache=None, progress=None) -> "Session":
        if solver not in ("fast", "paper"):
            raise SpecError(f"unknown solver {solver!r} (use 'fast' or 'paper')")
        tdir = Path(templates).resolve() if templates else None
        if tdir is not None and not tdir.is_dir():
            raise StoreError("no such template folder", where=str(templates))
        file = SessionFile(path, create=True, force=force)
        try:
            with file.write():
                file.set("solver", solver)
                file.set("templates_dir", str(tdir) if tdir else "")
                file.set("snapshots", str(Path(snapshots).resolve()) if snapshots else "")
            s = cls(file, cache, progress)
            with file.write():
                file.set_templates(s._fingerprint)
            return s
        except BaseException:
            file.close()
            raise

    @classmethod
    def open(cls, path, cache=None, progress=None) -> "Session":
        file = SessionFile(path)
        try:
            if file.get("solver") is None:
                raise StoreError("not a fontsession session (it was never finished being made)",
                                 where=str(path))
            return cls(file, cache, progress)
        except BaseException:
            file.close()
            raise

    def close(self) -> None:
        if self._writer is not None:
            self._writer.shutdown(wait=True)
            self._writer = None
        self.file.close()

    def __enter__(self) -> "Session":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- templates ---------------------------------------------------------------------------------

    def _template_fingerprint(self) -> dict[str, tuple[str, str]]:
        from .engine.glyphs.catalog import load_catalog

        try:
            fonts = load_catalog(self.templates_dir)
        except FontsessionError as exc:
            self.warnings.append(f"the template database cannot be read: {exc}")
            return {}
        return {f.id: (file_sha256(f.path), CONVERTER_VERSION) for f in fonts}

    def _check_templates(self) -> None:
        recorded = self.file.templates()
        now = self._fingerprint
        if not recorded or recorded == now:
            return
        added = len(set(now) - set(recorded))
        removed = len(set(recorded) - set(now))
        changed = sum(1 for k in set(now) & set(recorded) if now[k] != recorded[k])
        parts = [p for p in (f"+{added}" if added else "", f"−{removed}" if removed else "",
                             f"{changed} changed" if changed else "") if p]
        self.warnings.append("the template database changed since this session was made: "
                             f"{' '.join(parts)} templates (past revisions still export as they were)")

    @property
    def templates(self) -> pipeline.Templates:
        """The template database, loaded on first use (from the template cache)."""
        if self._templates is None:
            from .store.cache import TemplateCache

            progress = None
            if self._progress is not None:
                def progress(done, total):
                    self._progress(done, total, "converting templates")
            if self._cache is None or isinstance(self._cache, (str, Path)):
                with (TemplateCache(self._cache) if self._cache else TemplateCache()) as cache:
                    self._templates = pipeline.load_templates(self.templates_dir, cache, progress)
            else:
                self._templates = pipeline.load_templates(self.templates_dir, self._cache, progress)
        return self._templates

    def prepare(self) -> None:
        """Load the templates and derive the rows of the current key characters now.

        Opening reads only the file; the first change needs both.  The
        terminal app calls this in a worker right after opening, so that the
        first edit is as quick as every later one.
        """
        _ = self.templates
        for vid in self._key_versions().values():
            v = self._version(vid)
            if v.state == OK:
                self._rows_of(v)

    def set_snapshots(self, folder) -> None:
        value = str(Path(folder).resolve()) if folder else ""
        with self.file.write():
            self.file.set("snapshots", value)
        self.snapshots = Path(value) if value else None

    # -- reading -----------------------------------------------------------------------------------

    @property
    def current(self) -> int | None:
        return self.file.current

    def _row_revision(self, row: dict) -> Revision:
        return Revision(row["id"], row["parent"], row["time"], row["message"], json.loads(row["key_chars"]),
                        json.loads(row["skin_weights"]), json.loads(row["skeleton_weights"]),
                        json.loads(row["top_templates"]), row["penalty"], json.loads(row["seconds"]))

    def revision(self, n: int | None = None) -> Revision:
        if n is None:
            n = self.current
            if n is None:
                raise StoreError("the session has no revision yet (add a key character)", where=str(self.path))
        row = self.file.revision(int(n))
        if row is None:
            raise StoreError(f"there is no revision {n}", where=str(self.path))
        return self._row_revision(row)

    def revisions(self) -> list[Revision]:
        return [self._row_revision(r) for r in self.file.revisions()]

    @property
    def can_undo(self) -> bool:
        cur = self.current
        return cur is not None and self.revision(cur).parent is not None

    @property
    def can_redo(self) -> bool:
        cur = self.current
        return cur is not None and bool(self.file.children(cur))

    def _version(self, vid: int) -> _Version:
        v = self._versions.get(vid)
        if v is None:
            r = self.file.key_char(vid)
            v = _Version(
                r["id"], r["char"], r["parent"], r["source"], r["sha256"],
                _outline_from(unpack(r["given"])), _outline_from(unpack(r["outline"])),
                r["units_per_em"], r["cap_height"], r["ascender"], r["descender"], r["family"],
                None if r["italic"] is None else bool(r["italic"]),
                Corrections.from_json(r["corrections"]), json.loads(r["edits"]),
                r["state"], r["reason"] or "", r["variant"],
                GlyphModel.from_bytes(bytes(r["conversion"])) if r["conversion"] is not None else None,
                unpack(r["owners"]) if r["owners"] is not None else [],
                bool(r.get("capital_form")), bool(r.get("monospaced")),
            )
            self._versions[vid] = v
        return v

    def _key_versions(self, revision: int | None = None) -> dict[str, int]:
        if revision is None:
            if self.current is None:
                return {}
            revision = self.current
        return self.revision(revision).key_chars

    def key_chars(self, revision: int | None = None) -> list[KeyChar]:
        return [self._key_char(self._version(v)) for v in self._key_versions(revision).values()]

    def key_char(self, char: str, revision: int | None = None) -> KeyChar:
        versions = self._key_versions(revision)
        if char not in versions:
            have = "".join(versions) or "none"
            raise GlyphError(f"{char!r} is not a key character of this revision (key characters: {have})")
        return self._key_char(self._version(versions[char]))

    def _key_char(self, v: _Version) -> KeyChar:
        pts = outline_points(v.outline)
        # A capital form was converted with its capital's model, scaled.
        model_char = v.model.char if v.model is not None else (
            v.char.upper() if v.capital_form and len(v.char.upper()) == 1 else v.char)
        unit = v.cap_height / (v.model.scale if v.model is not None else 1.0)
        variants = models().get(model_char, ())
        model = next((m for m in variants if m.variant == v.variant), variants[0] if variants else None)
        vertices: dict[str, tuple[float, float]] = {}
        edges: list[tuple[str, str, str]] = []
        if model is not None:
            names = [mv.name for mv in model.vertices]
            edges = [(f"{names[a]}-{names[b]}", names[a], names[b]) for a, b in model.edges]
            if v.model is not None and v.model.skeleton is not None:
                for name, p in zip(names, v.model.skeleton):
                    vertices[name] = (float(p[0]) * unit, float(p[1]) * unit)
            for name, x, y in v.corrections.vertices:
                vertices[name] = (float(x) * v.cap_height, float(y) * v.cap_height)
            if v.model is None or v.model.skeleton is None:
                # Not fitted: the model's priors in the glyph's box, so that
                # the user has a skeleton to drag into place (each drag pins).
                for name in names:
                    vertices.setdefault(name, _prior_position(model_char, v, name))
        owners = v.owners if v.owners else [[""] * len(p) for p, _ in pts]
        return KeyChar(v.char, v.id, self._source_text(v), v.state, v.reason, v.variant,
                       v.units_per_em, v.cap_height, [p for p, _ in pts], [m for _, m in pts],
                       vertices, edges, owners, v.outline,
                       model_char if model_char != v.char else None)

    @staticmethod
    def _source_text(v: _Version) -> str:
        return "drawn" if v.sha256 == "drawn" else f"{v.source} (sha256 {v.sha256[:12]})"

    def _spec(self, revision: int | None = None):
        rev = self.revision(revision)
        spec = self._specs.get(rev.id)
        if spec is None:
            blob = self.file.snapshot(rev.id)
            if blob is None:
                raise StoreError(f"revision {rev.id} has no font (none of its key characters is usable)",
                                 where=str(self.path))
            spec = self._specs[rev.id] = snapshots.decode(blob)
        return spec

    def glyphs(self, revision: int | None = None) -> dict[str, list[np.ndarray]]:
        """The revision's glyphs as closed polygons in the output font's units."""
        try:
            spec = self._spec(revision)
        except StoreError:
            return {}
        by_char = {g.char: g for g in spec.glyphs}
        out: dict[str, list[np.ndarray]] = {}

        def contours(g, depth=0) -> list[np.ndarray]:
            if g.components and depth < 4:      # an accented letter: its base and mark, shifted
                return [c + (dx, dy) for ch, dx, dy in g.components if ch in by_char
                        for c in contours(by_char[ch], depth + 1)]
            if g.outline is not None:
                return flatten_commands(g.outline, tolerance=0.5)
            return [np.asarray(c) for c in g.contours]

        for g in spec.glyphs:
            got = contours(g)
            if got:                             # a space has nothing to show
                out[g.char] = got
        return out

    def font_metrics(self, revision: int | None = None) -> dict:
        spec = self._spec(revision)
        return {"units_per_em": spec.units_per_em, "ascender": spec.ascender, "descender": spec.descender,
                "cap_height": spec.cap_height, "x_height": spec.x_height,
                "advances": {g.char: float(g.advance) for g in spec.glyphs}}

    # -- changing: the machinery ---------------------------------------------------------------------

    def _new_version(self, char: str, *, source: str, sha256: str, given: Outline, outline: Outline,
                     frame: dict, corrections: Corrections, edits: list, parent: int | None) -> _Version:
        """A key-character version (not yet stored), converted."""
        v = _Version(0, char, parent, source, sha256, given, outline, frame["units_per_em"],
                     frame["cap_height"], frame.get("ascender"), frame.get("descender"),
                     frame.get("family"), frame.get("italic"), corrections, edits,
                     NEEDS_CORRECTION, "", None, None, [], bool(frame.get("capital_form")),
                     bool(frame.get("monospaced")))
        ex = v.example()
        outline_in, model_char, scale = pipeline.conversion_input(ex)
        variants = pipeline.variants_of(model_char, f"{source}:{char}" if sha256 != "drawn" else "drawn")
        convs = convert_corrected(outline_in, model_char, variants, corrections.scaled(scale), lsb=0.0)
        try:
            conv = pipeline.pick_conversion(ex, self.templates.set, convs, scale)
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

    def _store_version(self, v: _Version) -> int:
        vid = self.file.insert_key_char({
            "char": v.char, "parent": v.parent, "source": v.source, "sha256": v.sha256,
            "given": pack(_outline_json(v.given)), "outline": pack(_outline_json(v.outline)),
            "units_per_em": v.units_per_em, "cap_height": v.cap_height,
            "ascender": v.ascender, "descender": v.descender, "family": v.family,
            "italic": None if v.italic is None else int(v.italic),
            "corrections": v.corrections.to_json(), "edits": json.dumps(v.edits),
            "state": v.state, "reason": v.reason, "variant": v.variant,
            "conversion": v.model.to_bytes() if v.model is not None else None,
            "owners": pack(v.owners) if v.owners else None, "converter": CONVERTER_VERSION,
            "capital_form": int(v.capital_form), "monospaced": int(v.monospaced),
        })
        v.id = vid
        self._versions[vid] = v
        return vid

    def _rows_of(self, v: _Version):
        rows = self._rows.get(v.id)
        if rows is None:
            rows = self._rows[v.id] = pipeline.rows_of(v.example(), self.templates.set)
        return rows

    def _commit(self, message: str, change, seconds: dict | None = None) -> Revision:
        """One revision in one transaction: ``change(key_versions)`` → new {char: version}."""
        t0 = time.perf_counter()
        with self.file.write():
            t_lock = time.perf_counter()
            parent = self.file.current   # re-read under the lock: another process may have moved it
            keys = dict(self._key_versions(parent)) if parent is not None else {}
            keys = change(keys)
            row, spec = self._estimate(keys, parent)
            row["seconds"] = json.dumps({**(seconds or {}), "wait": t_lock - t0, **row["seconds"]})
            t_store = time.perf_counter()
            rid = self.file.insert_revision(dict(row, parent=parent, message=message))
            self.file.move(rid, "new")
            if self.file.templates() != self._fingerprint:
                self.file.set_templates(self._fingerprint)
                self.warnings[:] = [w for w in self.warnings if "template database changed" not in w]
        if spec is not None:
            self._specs[rid] = spec
            self._write_snapshot_files(rid, spec)
        rev = self.revision(rid)
        rev.seconds["store"] = time.perf_counter() - t_store
        return rev

    def _estimate(self, keys: dict[str, int], parent: int | None):
        """The revision row (weights, penalty, snapshot) for key versions ``keys``."""
        t0 = time.perf_counter()
        versions = [self._version(v) for v in keys.values()]
        usable = [v for v in versions if v.state == OK]
        rows = [self._rows_of(v) for v in usable]
        t1 = time.perf_counter()
        base = {"key_chars": json.dumps(keys), "used": json.dumps([v.char for v in usable]),
                "solver": self.solver}
        if not usable:
            return dict(base, skin_weights="{}", skeleton_weights="{}", top_templates="[]",
                        penalty=None, skeleton_penalty=None, snapshot=None,
                        seconds={"rows": t1 - t0}), None
        ts = self.templates.set
        start = None
        if parent is not None:
            prev = self.revision(parent).skin_weights
            if prev:
                start = np.array([prev.get(t, 0.0) for t in ts.ids])
        gen = pipeline.assemble([v.example() for v in usable], rows, self.templates, self.solver,
                                start=start, seconds={"rows": t1 - t0})
        t2 = time.perf_counter()
        blob = snapshots.encode(pipeline.font_spec(gen))
        spec = snapshots.decode(blob)     # what is stored is what every export writes
        seconds = dict(gen.seconds, snapshot=time.perf_counter() - t2)
        ids = ts.ids
        est = gen.estimate
        return dict(
            base,
            skin_weights=json.dumps({ids[i]: float(w) for i, w in enumerate(est.skin_weights) if w > 1e-9}),
            skeleton_weights=json.dumps({ids[i]: float(w) for i, w in enumerate(est.skeleton_weights) if w > 1e-9}),
            top_templates=json.dumps([t for t, _ in gen.top_templates(3)]),
            penalty=float(est.penalty), skeleton_penalty=float(est.skeleton_penalty),
            snapshot=blob, seconds=seconds,
        ), spec

    # -- changing: the operations --------------------------------------------------------------------

    def add(self, specs: list[str], message: str | None = None) -> Revision:
        """Key characters from ``FONTFILE:CHARS`` / ``CHAR=FILE.svg``; a char already there is replaced."""
        if isinstance(specs, str):
            specs = [specs]
        if not specs:
            raise SpecError("give at least one SPEC (FONTFILE:CHARS or CHAR=FILE.svg)")
        t0 = time.perf_counter()
        new: list[tuple[str, dict]] = []
        for spec in specs:
            path = _spec_path(spec)
            examples = pipeline.parse_spec(spec)
            sha = file_sha256(path)
            for ex in examples:
                pipeline.variants_of(ex.char, ex.source)   # refuse a char with no model up front
                fu = _scaled(ex.outline, ex.cap_height)
                frame = {"units_per_em": ex.units_per_em, "cap_height": ex.cap_height,
                         "ascender": ex.ascender, "descender": ex.descender, "family": ex.family,
                         "italic": ex.italic, "capital_form": ex.capital_form,
                         "monospaced": ex.monospaced}
                new.append((ex.char, dict(source=path.name, sha256=sha, given=fu, outline=fu, frame=frame,
                                          corrections=Corrections(), edits=[])))
        t_read = time.perf_counter()
        converted = [self._new_version(ch, parent=None, **kw) for ch, kw in new]
        t_conv = time.perf_counter()
        chars = list(dict.fromkeys(v.char for v in converted))
        if message is None:
            sources = sorted({v.source for v in converted})
            message = f"add {', '.join(chars)} from {', '.join(sources)}"

        def change(keys):
            for v in converted:
                vid = self._store_version(v)
                keys[v.char] = vid
            return keys

        rev = self._commit(message, change, {"read": t_read - t0, "convert": t_conv - t_read})
        rev.seconds["total"] = time.perf_counter() - t0
        return rev

    def remove(self, chars) -> Revision:
        chars = list(chars) if not isinstance(chars, str) else list(chars)
        if not chars:
            raise SpecError("give at least one character to remove")
        keys = self._key_versions()
        missing = [c for c in chars if c not in keys]
        if missing:
            raise GlyphError(f"{missing[0]!r} is not a key character (key characters: {''.join(keys) or 'none'})")

        def change(keys):
            for c in chars:
                keys.pop(c, None)
            return keys

        return self._commit(f"remove {', '.join(chars)}", change)

    def _edit(self, char: str, message: str, make) -> Revision:
        """A new version of ``char`` from ``make(old version)`` → (outline, corrections, edit)."""
        old = self._version(self._key_versions()[char]) if char in self._key_versions() else None
        if old is None:
            self.key_char(char)   # raises the readable error
        t0 = time.perf_counter()
        outline, corrections, entry = make(old)
        v = self._new_version(char, source=old.source, sha256=old.sha256, given=old.given, outline=outline,
                              frame={"units_per_em": old.units_per_em, "cap_height": old.cap_height,
                                     "ascender": old.ascender, "descender": old.descender,
                                     "family": old.family, "italic": old.italic,
                                     "capital_form": old.capital_form, "monospaced": old.monospaced},
                              corrections=corrections, edits=old.edits + [entry], parent=old.id)

        def change(keys):
            keys[char] = self._store_version(v)
            return keys

        rev = self._commit(message, change, {"convert": time.perf_counter() - t0})
        rev.seconds["total"] = time.perf_counter() - t0
        return rev

    def move_vertex(self, char: str, name: str, dx: float, dy: float) -> Revision:
        dx, dy = _finite(dx, "DX"), _finite(dy, "DY")
        kc = self.key_char(char)

        def make(old: _Version):
            names = _vertex_names(char, old.variant)
            if name not in names:
                raise GlyphError(f"{char!r} has no skeleton vertex {name!r} (its vertices: {', '.join(names)})")
            if name in kc.vertices:
                x, y = kc.vertices[name]
            else:
                x, y = _prior_position(char, old, name)
            cap = old.cap_height
            corr = old.corrections.pin(name, (x + dx) / cap, (y + dy) / cap)
            return old.outline, corr, ["move-vertex", name, dx, dy]

        return self._edit(char, f"edit {char}: move vertex {name} by ({dx:g}, {dy:g})", make)

    def move_point(self, char: str, contour: int, index: int, dx: float, dy: float) -> Revision:
        dx, dy = _finite(dx, "DX"), _finite(dy, "DY")
        self.key_char(char)

        def make(old: _Version):
            outline = edit.move_point(old.outline, int(contour), int(index), dx, dy)
            return outline, old.corrections, ["move-point", int(contour), int(index), dx, dy]

        return self._edit(char, f"edit {char}: move point {contour}/{index} by ({dx:g}, {dy:g})", make)

    def assign(self, char: str, contour: int, start: int, end: int, element: str) -> Revision:
        kc = self.key_char(char)
        element = (element or "").strip().replace("–", "-")
        contour, start, end = int(contour), int(start), int(end)

        def make(old: _Version):
            if not element:
                raise GlyphError("an empty assignment: name the skeleton vertex or edge the stretch belongs to")
            if not 0 <= contour < len(kc.contours):
                raise GlyphError(f"there is no contour {contour} (the outline has {len(kc.contours)})")
            n = len(kc.contours[contour])
            for what, i in (("START", start), ("END", end)):
                if not 0 <= i < n:
                    raise GlyphError(f"{what} {i} is out of range: contour {contour} has points 0–{n - 1}")
            names = _element_names(char, old.variant)
            if element not in names:
                raise GlyphError(f"{char!r} has no skeleton vertex or edge {element!r} "
                                 f"(its elements: {', '.join(names)})")
            rest = tuple(a for a in old.corrections.assignments if tuple(a[:3]) != (contour, start, end))
            corr = Corrections(vertices=old.corrections.vertices,
                               assignments=rest + ((contour, start, end, element),))
            return old.outline, corr, ["assign", contour, start, end, element]

        return self._edit(char, f"edit {char}: assign {contour}/{start}–{end} to {element}", make)

    def transform(self, char: str, scale=(1.0, 1.0), slant: float = 0.0, weight: float = 0.0) -> Revision:
        if isinstance(scale, (int, float)):
            scale = (float(scale), float(scale))
        sx, sy = (float(scale[0]), float(scale[1]))
        if (sx, sy) == (1.0, 1.0) and not slant and not weight:
            raise SpecError("the transform changes nothing (give --scale, --slant or --weight)")
        self.key_char(char)

        def make(old: _Version):
            outline = edit.transform(old.outline, (sx, sy), slant, weight)
            t = math.tan(math.radians(slant))
            pins = tuple((n, sx * x + t * sy * y, sy * y) for n, x, y in old.corrections.vertices)
            # an offset rewrites the outline's points: stretch assignments no longer apply
            assignments = () if weight else old.corrections.assignments
            return outline, Corrections(vertices=pins, assignments=assignments), \
                ["transform", [sx, sy], float(slant), float(weight)]

        parts = [f"scale {sx:g},{sy:g}" if (sx, sy) != (1.0, 1.0) else "",
                 f"slant {slant:g}°" if slant else "", f"weight {weight:+g}" if weight else ""]
        return self._edit(char, f"edit {char}: transform ({', '.join(p for p in parts if p)})", make)

    # -- moving the pointer ------------------------------------------------------------------------

    def _move(self, target: int, op: str) -> Revision:
        with self.file.write():
            if self.file.revision(target) is None:
                raise StoreError(f"there is no revision {target}", where=str(self.path))
            self.file.move(target, op)
        return self.revision(target)

    def undo(self) -> Revision:
        cur = self.current
        if cur is None or self.revision(cur).parent is None:
            raise StoreError("nothing to undo" + (f" (revision {cur} is the first)" if cur else ""),
                             where=str(self.path))
        return self._move(self.revision(cur).parent, "undo")

    def redo(self) -> Revision:
        cur = self.current
        children = self.file.children(cur) if cur is not None else []
        if not children:
            raise StoreError("nothing to redo", where=str(self.path))
        return self._move(self.file.last_current(children) or children[-1], "redo")

    def checkout(self, n: int) -> Revision:
        return self._move(int(n), "checkout")

    # -- export ---------------------------------------------------------------------------------------

    def export(self, out, revision: int | None = None) -> Path:
        """The revision's font (from its snapshot) as .otf .ttf .ufo .png or .svg."""
        out = Path(out)
        ext = out.suffix.lower()
        if ext not in EXPORT_FORMATS:
            raise SpecError(f"{out}: unknown output format {ext or '(none)'} (use .otf, .ttf, .ufo, .png or .svg)")
        rev = self.revision(revision)
        spec = self._spec(rev.id)
        _write_atomically(spec, out)
        with self.file.write():
            self.file.record_export(rev.id, ext[1:], str(out.resolve()))
        return out

    def export_all(self, folder, fmt: str = "otf") -> list[Path]:
        fmt = fmt.lower().lstrip(".")
        if f".{fmt}" not in EXPORT_FORMATS:
            raise SpecError(f"unknown format {fmt!r} (use otf, ttf, ufo, png or svg)")
        folder = Path(folder)
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise FontsessionError(f"cannot make the folder: {exc.strerror or exc}", where=str(folder)) from None
        written = []
        for rev in self.revisions():
            if self.file.snapshot(rev.id) is None:
                continue
            written.append(self.export(folder / f"rev-{rev.id:04d}.{fmt}", rev.id))
        return written

    def _write_snapshot_files(self, rid: int, spec) -> None:
        """rev-NNNN.otf and latest.otf in the snapshots folder, after the revision is committed.

        Runs in one background thread (in order), so the revision is never
        delayed; a failure becomes a warning, never an error.
        """
        if self.snapshots is None:
            return
        folder = self.snapshots

        def work():
            try:
                folder.mkdir(parents=True, exist_ok=True)
                rev = _write_atomically(spec, folder / f"rev-{rid:04d}.otf")
                tmp = folder / f".latest.otf.{os.getpid()}"
                shutil.copyfile(rev, tmp)
                os.replace(tmp, folder / "latest.otf")   # a reader sees the old font or the new one
            except (FontsessionError, OSError) as exc:
                self.warnings.append(f"could not write the snapshot font of revision {rid}: {exc}")

        if self._writer is None:
            self._writer = ThreadPoolExecutor(max_workers=1, thread_name_prefix="fontsession-snapshots")
        self._writer.submit(work)

    def flush(self) -> None:
        """Wait for snapshot fonts still being written."""
        if self._writer is not None:
            self._writer.shutdown(wait=True)
            self._writer = None


# -- helpers ----------------------------------------------------------------------------------------


def _spec_path(spec: str) -> Path:
    if "=" in spec and len(spec.split("=", 1)[0]) == 1:
        return Path(spec.split("=", 1)[1])
    if ":" in spec:
        return Path(spec.rsplit(":", 1)[0])
    raise SpecError(f"{spec!r} is neither FONTFILE:CHARS nor CHAR=FILE.svg")


def _finite(x, what: str) -> float:
    try:
        value = float(x)
    except (TypeError, ValueError):
        raise SpecError(f"{what} {x!r} is not a number") from None
    if not math.isfinite(value):
        raise SpecError(f"{what} {x!r} is not a finite number")
    return value


def _variant_models(char: str, variant: str | None):
    variants = models().get(char, ())
    chosen = [m for m in variants if m.variant == variant]
    return chosen or list(variants)


def _vertex_names(char: str, variant: str | None) -> list[str]:
    return list(dict.fromkeys(v.name for m in _variant_models(char, variant) for v in m.vertices))


def _element_names(char: str, variant: str | None) -> list[str]:
    return list(dict.fromkeys(n for m in _variant_models(char, variant) for n in element_names(m)))


def _prior_position(char: str, v: _Version, name: str) -> tuple[float, float]:
    """A vertex's prior position in the outline's font units (the conversion did not place it)."""
    from fontTools.pens.boundsPen import BoundsPen

    m = next(m for m in _variant_models(char, v.variant) if any(x.name == name for x in m.vertices))
    u, y = next(x.prior for x in m.vertices if x.name == name)
    pen = BoundsPen(None)
    v.outline.draw(pen)
    x0, _, x1, y1 = pen.bounds or (0, 0, v.cap_height, v.cap_height)
    # a capital form stands as high as it is drawn, not at cap height
    return (x0 + u * (x1 - x0), y * (y1 if v.capital_form else v.cap_height))


def _write_atomically(spec, out: Path) -> Path:
    """Write a font or specimen to ``out`` through a temporary file in the same folder."""
    from .engine.output.export import write_font

    ext = out.suffix.lower()
    folder = out.parent if str(out.parent) else Path(".")
    if not folder.is_dir():
        raise FontsessionError("cannot write: the folder does not exist", where=str(out))
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=folder))
    except OSError as exc:
        raise FontsessionError(f"cannot write: {exc.strerror or exc}", where=str(out)) from None
    try:
        part = tmp / f"font{ext}"
        if ext in (".otf", ".ttf", ".ufo"):
            write_font(spec, part)
        else:
            from .engine.output.specimen import render_specimen

            font = write_font(spec, tmp / "specimen.otf")
            render_specimen(font, part, title=spec.family)
        if ext == ".ufo" and out.is_dir():
            shutil.rmtree(out)
        os.replace(part, out)
    except OSError as exc:
        raise FontsessionError(f"cannot write: {exc.strerror or exc}", where=str(out)) from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return out

