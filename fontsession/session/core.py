"""The :class:`Session`: the one object the command line and the terminal app call.

It opens the session file, loads the templates, and composes the session's
parts: its revision graph (:mod:`.revisions`), its key characters
(:mod:`.keychars`), their edits (:mod:`.edits`) and its revisions' fonts
(:mod:`.snapshots`).  It makes every change one revision: :meth:`Session._commit`
estimates the font of the new key characters and appends the revision in
one transaction.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from .. import pipeline
from ..engine.conversion.convert import CONVERTER_VERSION
from ..engine.glyphs.outline import file_sha256
from ..errors import FontsessionError, GlyphError, SpecError, StoreError
from ..store import snapshot as snapshot_codec
from ..store.session_file import SessionFile
from .edits import Edits
from .keychars import OK, KeyChar, KeyChars, Version, read_specs
from .revisions import Revision, RevisionGraph
from .snapshots import Snapshots
from .sources import Source, sources_of

__all__ = ["Session"]

#: The longest sample text kept (the preview sets it on a few lines).
MAX_SAMPLE_TEXT = 500

#: How the app follows a saved source file: re-import at once, or when asked (a key).
WATCH_MODES = ("auto", "key")


class _Unchanged(Exception):
    """Inside a re-import's transaction: every file read is already what the session holds."""


class Session:
    """An open session file.  Use :meth:`create` or :meth:`open`."""

    def __init__(self, file: SessionFile, cache=None, progress=None):
        self.file = file
        self.path = file.path
        self._cache = cache
        self._progress = progress
        self._templates: pipeline.Templates | None = None
        self.warnings: list[str] = []
        self.solver = file.get("solver", "fast")
        tdir = file.get("templates_dir", "")
        self.templates_dir = Path(tdir) if tdir else None
        self._graph = RevisionGraph(file)
        self._keys = KeyChars(file, self._graph, lambda: self.templates)
        self._edits = Edits(self._keys, self._commit)
        self._snapshots = Snapshots(file, self._graph, self.warnings)
        self._origins: dict[int, dict] = {}  # revision id → glyph_origins (a revision's never change)
        self._fingerprint = self._template_fingerprint()
        self._check_templates()

    # -- opening ---------------------------------------------------------------------------------

    @classmethod
    def create(
        cls, path, templates=None, solver: str = "fast", snapshots=None, force: bool = False, cache=None, progress=None
    ) -> Session:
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
    def open(cls, path, cache=None, progress=None) -> Session:
        file = SessionFile(path)
        try:
            if file.get("solver") is None:
                raise StoreError("not a fontsession session (it was never finished being made)", where=str(path))
            return cls(file, cache, progress)
        except BaseException:
            file.close()
            raise

    def close(self) -> None:
        self._snapshots.flush()
        self.file.close()

    def __enter__(self) -> Session:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- templates ---------------------------------------------------------------------------------

    def _template_fingerprint(self) -> dict[str, tuple[str, str]]:
        from ..engine.glyphs.catalog import load_catalog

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
        parts = [
            p
            for p in (
                f"+{added}" if added else "",
                f"−{removed}" if removed else "",
                f"{changed} changed" if changed else "",
            )
            if p
        ]
        self.warnings.append(
            "the template database changed since this session was made: "
            f"{' '.join(parts)} templates (past revisions still export as they were)"
        )

    @property
    def templates(self) -> pipeline.Templates:
        """The template database, loaded on first use (from the template cache)."""
        if self._templates is None:
            from ..store.cache import TemplateCache

            progress = None
            if self._progress is not None:

                def progress(done, total):
                    self._progress(done, total, "converting templates")

            if self._cache is None or isinstance(self._cache, (str, Path)):
                with TemplateCache(self._cache) if self._cache else TemplateCache() as cache:
                    self._templates = pipeline.load_templates(self.templates_dir, cache, progress)
            else:
                self._templates = pipeline.load_templates(self.templates_dir, self._cache, progress)
        return self._templates

    def prepare(self) -> None:
        """Load the templates and derive the rows of the current key characters now.

        Opening reads only the file; the first change needs both, and the
        facts (kerning, marks, borrowed outlines) of the templates the
        current revision weights, which a change's snapshot blends: they are
        decoded here too (the template cache decodes each on first read; 32
        weighted templates took 0.15 s of the first change's snapshot).  The
        terminal app calls this in a worker right after opening, so that the
        first edit is as quick as every later one.
        """
        templates = self.templates
        for vid in self._key_versions().values():
            v = self._version(vid)
            if v.state == OK:
                self._keys.rows_of(v)
        if self.current is not None:
            from ..engine.output.typesetting import WEIGHTED

            for tid, w in self.revision().skin_weights.items():
                if w > WEIGHTED and tid in templates.facts:
                    _ = templates.facts[tid]

    # -- the snapshots folder ----------------------------------------------------------------------

    @property
    def snapshots(self) -> Path | None:
        """The folder every revision's font is written to (``rev-NNNN.otf``, ``latest.otf``), or None."""
        return self._snapshots.folder

    @snapshots.setter
    def snapshots(self, folder: Path | None) -> None:
        self._snapshots.folder = folder

    def set_snapshots(self, folder) -> None:
        self._snapshots.set_folder(folder)

    def write_snapshot(self) -> None:
        """Write the current revision's font to the snapshots folder now (``rev-NNNN.otf``,
        ``latest.otf``), as each new revision is: for a folder set after it was made."""
        if self.snapshots is None or self.current is None:
            return
        try:
            spec = self._snapshots.spec(self.current)
        except StoreError:  # a revision with no font
            return
        self._snapshots.committed(self.current, spec)

    # -- settings: how the session is looked at (no revision) ---------------------------------------

    @property
    def sample_text(self) -> str | None:
        """The words the app's preview sets (None: its default lines)."""
        return self.file.setting("sample_text")

    def set_sample_text(self, text: str | None) -> None:
        """Keep ``text`` as the preview's words ("" or None: back to the default lines).

        A setting, not a change of the font: no revision is made, undo does not see it."""
        text = None if text is None else str(text)
        if text is not None and ("\x00" in text or len(text) > MAX_SAMPLE_TEXT):
            raise SpecError(f"a sample text is one line of at most {MAX_SAMPLE_TEXT} characters")
        with self.file.write():
            self.file.set_setting("sample_text", text or None)

    @property
    def watch_mode(self) -> str:
        """How the app follows a key character's file when it is saved: ``"auto"`` (re-import
        it at once) or ``"key"`` (say so, and re-import on a key)."""
        mode = self.file.setting("watch")
        return mode if mode in WATCH_MODES else "auto"

    def set_watch_mode(self, mode: str) -> None:
        """A setting, not a change of the font: no revision."""
        if mode not in WATCH_MODES:
            raise SpecError(f"unknown watch mode {mode!r} (use {' or '.join(WATCH_MODES)})")
        with self.file.write():
            self.file.set_setting("watch", None if mode == "auto" else mode)

    # -- reading: the revision graph ---------------------------------------------------------------

    @property
    def current(self) -> int | None:
        return self._graph.current

    def revision(self, n: int | None = None) -> Revision:
        return self._graph.revision(n)

    def revisions(self) -> list[Revision]:
        return self._graph.revisions()

    @property
    def can_undo(self) -> bool:
        return self._graph.can_undo

    @property
    def can_redo(self) -> bool:
        return self._graph.can_redo

    def _key_versions(self, revision: int | None = None) -> dict[str, int]:
        return self._graph.key_versions(revision)

    # -- reading: the key characters ---------------------------------------------------------------

    def _version(self, vid: int) -> Version:
        return self._keys.version(vid)

    def key_chars(self, revision: int | None = None) -> list[KeyChar]:
        return self._keys.key_chars(revision)

    def key_char(self, char: str, revision: int | None = None) -> KeyChar:
        return self._keys.key_char(char, revision)

    # -- reading: the files the key characters came from ------------------------------------------

    def own_files(self) -> tuple[set[Path], list[Path]]:
        """What the session writes itself: (files — the session file, its journals, its
        exports; folders — the snapshots folder).  A change there is never re-imported."""
        me = self.path.resolve()
        files = {me, *(Path(f"{me}{x}") for x in ("-wal", "-shm", "-journal"))}
        files |= {Path(e["path"]) for e in self.file.exports()}
        return files, ([self.snapshots.resolve()] if self.snapshots else [])

    def sources(self, revision: int | None = None) -> list[Source]:
        """The file each key character of the revision (default: the current one) was read
        from, whether a save of it is followed, and why not (:mod:`.sources`)."""
        versions = [self._version(v) for v in self._key_versions(revision).values()]
        files, folders = self.own_files()
        return sources_of(versions, self.path, files, folders)

    def reimport(self, path, message: str | None = None) -> Revision | None:
        """Read the file ``path`` again for the current key characters that came from it: one
        revision (None when the file holds what the session already has).

        A file that cannot be read (an SVG with no outline, a truncated font) raises the
        usual :class:`FontsessionError` and changes nothing.  The new versions are read as
        ``add`` reads them (edits made in the session to the old drawing are not carried
        over; undo brings them back), with the old version as their parent."""
        t0 = time.perf_counter()
        path = Path(path).resolve()
        mine = [src for src in self.sources() if src.path == path]
        if not mine:
            raise SpecError(f"no key character of the current revision was read from {path}")
        if not any(src.followed for src in mine):
            raise SpecError(f"{path.name}: {mine[0].reason}")
        if mine[0].kind == "svg":
            specs = [src.spec for src in mine]
        else:
            specs = [f"{path}:{''.join(src.char for src in mine)}"]
        new = read_specs(specs)
        t_read = time.perf_counter()
        old = {src.char: src for src in mine}
        fresh = [(ch, kw) for ch, kw in new if kw["sha256"] != old[ch].sha256]
        if not fresh:
            return None
        converted = [self._keys.new_version(ch, parent=old[ch].version, **kw) for ch, kw in fresh]
        t_conv = time.perf_counter()
        chars = [v.char for v in converted]
        if message is None:
            message = f"re-import {', '.join(chars)} from {path.name} (saved)"

        def change(keys):
            stored = 0
            for v in converted:
                now = keys.get(v.char)
                # under the write lock: another process (the app, a second watch) may have
                # re-imported it already, or removed the key character
                if now is None or self._version(now).sha256 == v.sha256:
                    continue
                keys[v.char] = self._keys.store(v)
                stored += 1
            if not stored:
                raise _Unchanged
            return keys

        try:
            rev = self._commit(message, change, {"read": t_read - t0, "convert": t_conv - t_read})
        except _Unchanged:
            return None
        rev.seconds["total"] = time.perf_counter() - t0
        return rev

    # -- reading: the font -------------------------------------------------------------------------

    def _spec(self, revision: int | None = None):
        return self._snapshots.spec(revision)

    def glyphs(self, revision: int | None = None) -> dict[str, list[np.ndarray]]:
        """The revision's glyphs as closed polygons in the output font's units."""
        return self._snapshots.glyphs(revision)

    def font_metrics(self, revision: int | None = None) -> dict:
        return self._snapshots.font_metrics(revision)

    def glyph_origins(self, revision: int | None = None) -> dict:
        """char → :class:`~.origins.GlyphOrigin`: how each glyph of the revision's font was made
        (example, blended, composite, borrowed) and the templates that weigh most in it."""
        from .origins import glyph_origins

        rev = self.revision(revision)
        if rev.id in self._origins:
            return self._origins[rev.id]
        try:
            spec = self._snapshots.spec(rev.id)
        except StoreError:
            return {}
        examples = {k.char: k.source.split(" (sha256")[0] for k in self.key_chars(rev.id) if k.state == OK}
        self._origins[rev.id] = out = glyph_origins(spec, rev.skin_weights, examples, self.templates)
        return out

    # -- changing: the machinery ---------------------------------------------------------------------

    def _commit(self, message: str, change, seconds: dict | None = None) -> Revision:
        """One revision in one transaction: ``change(key_versions)`` → new {char: version}."""
        t0 = time.perf_counter()
        with self.file.write():
            t_lock = time.perf_counter()
            parent = self.file.current  # re-read under the lock: another process may have moved it
            keys = dict(self._key_versions(parent)) if parent is not None else {}
            keys = change(keys)
            row, spec = self._estimate(keys, parent)
            row["seconds"] = json.dumps({**(seconds or {}), "wait": t_lock - t0, **row["seconds"]})
            t_store = time.perf_counter()
            rid = self._graph.append(row, parent, message)
            if self.file.templates() != self._fingerprint:
                self.file.set_templates(self._fingerprint)
                self.warnings[:] = [w for w in self.warnings if "template database changed" not in w]
        if spec is not None:
            self._snapshots.committed(rid, spec)
        rev = self.revision(rid)
        rev.seconds["store"] = time.perf_counter() - t_store
        return rev

    def _estimate(self, keys: dict[str, int], parent: int | None):
        """The revision row (weights, penalty, snapshot) for key versions ``keys``."""
        t0 = time.perf_counter()
        versions = [self._version(v) for v in keys.values()]
        usable = [v for v in versions if v.state == OK]
        rows = [self._keys.rows_of(v) for v in usable]
        t1 = time.perf_counter()
        base = {"key_chars": json.dumps(keys), "used": json.dumps([v.char for v in usable]), "solver": self.solver}
        if not usable:
            return dict(
                base,
                skin_weights="{}",
                skeleton_weights="{}",
                top_templates="[]",
                penalty=None,
                skeleton_penalty=None,
                snapshot=None,
                seconds={"rows": t1 - t0},
            ), None
        ts = self.templates.set
        start = None
        if parent is not None:
            prev = self.revision(parent).skin_weights
            if prev:
                start = np.array([prev.get(t, 0.0) for t in ts.ids])
        gen = pipeline.assemble(
            [v.example() for v in usable], rows, self.templates, self.solver, start=start, seconds={"rows": t1 - t0}
        )
        t2 = time.perf_counter()
        blob = snapshot_codec.encode(pipeline.font_spec(gen))
        spec = snapshot_codec.decode(blob)  # what is stored is what every export writes
        seconds = dict(gen.seconds, snapshot=time.perf_counter() - t2)
        ids = ts.ids
        est = gen.estimate
        return dict(
            base,
            skin_weights=json.dumps({ids[i]: float(w) for i, w in enumerate(est.skin_weights) if w > 1e-9}),
            skeleton_weights=json.dumps({ids[i]: float(w) for i, w in enumerate(est.skeleton_weights) if w > 1e-9}),
            top_templates=json.dumps([t for t, _ in gen.top_templates(3)]),
            penalty=float(est.penalty),
            skeleton_penalty=float(est.skeleton_penalty),
            snapshot=blob,
            seconds=seconds,
        ), spec

    # -- changing: the operations --------------------------------------------------------------------

    def add(self, specs: list[str], message: str | None = None) -> Revision:
        """Key characters from ``FONTFILE:CHARS`` / ``CHAR=FILE.svg``; a char already there is replaced."""
        if isinstance(specs, str):
            specs = [specs]
        if not specs:
            raise SpecError("give at least one SPEC (FONTFILE:CHARS or CHAR=FILE.svg)")
        t0 = time.perf_counter()
        new = read_specs(specs)
        t_read = time.perf_counter()
        converted = [self._keys.new_version(ch, parent=None, **kw) for ch, kw in new]
        t_conv = time.perf_counter()
        chars = list(dict.fromkeys(v.char for v in converted))
        if message is None:
            sources = sorted({v.source for v in converted})
            message = f"add {', '.join(chars)} from {', '.join(sources)}"

        def change(keys):
            for v in converted:
                vid = self._keys.store(v)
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

    # -- changing: the edits (:mod:`.edits`) -------------------------------------------------------

    def move_vertex(self, char: str, name: str, dx: float, dy: float) -> Revision:
        return self._edits.move_vertex(char, name, dx, dy)

    def move_point(self, char: str, contour: int, index: int, dx: float, dy: float) -> Revision:
        return self._edits.move_point(char, contour, index, dx, dy)

    def assign(self, char: str, contour: int, start: int, end: int, element: str) -> Revision:
        return self._edits.assign(char, contour, start, end, element)

    def transform(self, char: str, scale=(1.0, 1.0), slant: float = 0.0, weight: float = 0.0) -> Revision:
        return self._edits.transform(char, scale, slant, weight)

    # -- moving the pointer ------------------------------------------------------------------------

    def undo(self) -> Revision:
        return self._graph.undo()

    def redo(self) -> Revision:
        return self._graph.redo()

    def checkout(self, n: int) -> Revision:
        return self._graph.checkout(n)

    # -- export ---------------------------------------------------------------------------------------

    def export(self, out, revision: int | None = None) -> Path:
        """The revision's font (from its snapshot) as .otf .ttf .ufo .png or .svg."""
        return self._snapshots.export(out, revision)

    def export_all(self, folder, fmt: str = "otf") -> list[Path]:
        return self._snapshots.export_all(folder, fmt)

    def family(self, revision: int | None = None):
        """The revision's family (:func:`fontsession.family.family_specs`): its Regular is the
        revision's stored font; the companions come from its estimate, made again from its key
        characters (the same weights: the estimate is deterministic), and refused when the
        template database changed since (they would not match the Regular)."""
        from .. import family

        rev = self.revision(revision)
        regular = self._snapshots.spec(rev.id)  # a revision without a font: one line, from here
        versions = [self._version(v) for v in self._key_versions(rev.id).values()]
        usable = [v for v in versions if v.state == OK]
        rows = [self._keys.rows_of(v) for v in usable]
        gen = pipeline.assemble([v.example() for v in usable], rows, self.templates, self.solver)
        ids = self.templates.set.ids
        now = {ids[i]: float(w) for i, w in enumerate(gen.estimate.skin_weights) if w > 1e-9}
        if set(now) != set(rev.skin_weights) or any(abs(now[t] - rev.skin_weights[t]) > 1e-4 for t in now):
            raise FontsessionError(
                f"revision {rev.id} was estimated from another template database: its companions "
                "would not match its font (add or edit a key character to make a revision of this one)"
            )
        if self._cache is None or isinstance(self._cache, (str, Path)):
            from ..store.cache import TemplateCache

            with TemplateCache(self._cache) if self._cache else TemplateCache() as cache:
                return family.family_specs(gen, self.templates_dir, cache, regular=regular, revision=rev.id)
        return family.family_specs(gen, self.templates_dir, self._cache, regular=regular, revision=rev.id)

    def export_family(
        self, folder, revision: int | None = None, formats=("otf", "ttf"), variable: bool = False, family=None
    ) -> list[Path]:
        """The revision's Regular, Bold, Italic and Bold Italic into ``folder``
        (``<Family>-<Style>.otf`` and ``.ttf``), with ``variable`` its variable font too
        (``<Family>-VF.ttf``), recorded as exports of the revision.  ``family``: the
        revision's :meth:`family`, if the caller has it already (it wants its ``variation``)."""
        from .. import family as family_

        family_.check_folder(folder)  # before any work
        rev = self.revision(revision)
        fam = self.family(rev.id) if family is None else family
        paths = family_.write_family(fam, folder, formats, variable=variable)
        with self.file.write():
            for path in paths:
                self.file.record_export(rev.id, path.suffix[1:], str(path.resolve()))
        return paths

    def flush(self) -> None:
        """Wait for snapshot fonts still being written."""
        self._snapshots.flush()
