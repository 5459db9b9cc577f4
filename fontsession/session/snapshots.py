"""The fonts of a session's revisions: each revision's stored snapshot and the font files made from it.

Each revision stores a snapshot of its font (:mod:`fontsession.store.snapshot`),
decoded once and kept in memory: exports of past revisions, and the glyphs
and metrics the app shows, come from it.  When the session has a snapshots
folder, every revision is also written there as ``rev-NNNN.otf`` and
``latest.otf``, in a background thread.
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from ..engine.glyphs.outline import flatten_commands
from ..errors import FontsessionError, SpecError, StoreError
from ..store import snapshot as snapshot_codec
from ..store.session_file import SessionFile
from .revisions import RevisionGraph

__all__ = ["EXPORT_FORMATS", "Snapshots", "is_snapshot_file"]

EXPORT_FORMATS = (".otf", ".ttf", ".ufo", ".png", ".svg")

#: The names a snapshots folder gets from the session (and their temporary files, whose names start with a dot).
_SNAPSHOT_NAME = re.compile(r"(latest|rev-\d{4,})\.otf|\.(latest|rev-\d{4,})\.otf\..+")


def is_snapshot_file(name: str) -> bool:
    """Whether a file of this name in the snapshots folder is one the session writes itself."""
    return _SNAPSHOT_NAME.fullmatch(name) is not None


class Snapshots:
    """The revisions' fonts of one session file; a failure to write a snapshot font goes to ``warnings``."""

    def __init__(self, file: SessionFile, graph: RevisionGraph, warnings: list[str]):
        self.file = file
        self.graph = graph
        self.warnings = warnings
        value = file.get("snapshots", "")
        #: The folder every revision's font is written to, or None.
        self.folder: Path | None = Path(value) if value else None
        self._specs: dict[int, object] = {}
        self._writer: ThreadPoolExecutor | None = None

    def set_folder(self, folder) -> None:
        value = str(Path(folder).resolve()) if folder else ""
        with self.file.write():
            self.file.set("snapshots", value)
        self.folder = Path(value) if value else None

    # -- reading -----------------------------------------------------------------------------------

    def spec(self, revision: int | None = None):
        """The revision's font spec, decoded from its snapshot."""
        rev = self.graph.revision(revision)
        spec = self._specs.get(rev.id)
        if spec is None:
            blob = self.file.snapshot(rev.id)
            if blob is None:
                raise StoreError(
                    f"revision {rev.id} has no font (none of its key characters is usable)", where=str(self.file.path)
                )
            spec = self._specs[rev.id] = snapshot_codec.decode(blob)
        return spec

    def glyphs(self, revision: int | None = None) -> dict[str, list[np.ndarray]]:
        """The revision's glyphs as closed polygons in the output font's units."""
        try:
            spec = self.spec(revision)
        except StoreError:
            return {}
        by_char = {g.char: g for g in spec.glyphs}
        out: dict[str, list[np.ndarray]] = {}

        def contours(g, depth=0) -> list[np.ndarray]:
            if g.components and depth < 4:  # an accented letter: its base and mark, shifted
                return [
                    c + (dx, dy)
                    for ch, dx, dy in g.components
                    if ch in by_char
                    for c in contours(by_char[ch], depth + 1)
                ]
            if g.outline is not None:
                return flatten_commands(g.outline, tolerance=0.5)
            return [np.asarray(c) for c in g.contours]

        for g in spec.glyphs:
            got = contours(g)
            if got:  # a space has nothing to show
                out[g.char] = got
        return out

    def font_metrics(self, revision: int | None = None) -> dict:
        spec = self.spec(revision)
        return {
            "units_per_em": spec.units_per_em,
            "ascender": spec.ascender,
            "descender": spec.descender,
            "cap_height": spec.cap_height,
            "x_height": spec.x_height,
            "advances": {g.char: float(g.advance) for g in spec.glyphs},
        }

    # -- writing -----------------------------------------------------------------------------------

    def committed(self, rid: int, spec) -> None:
        """Revision ``rid`` was committed with font ``spec``: keep it, and write its snapshot files."""
        self._specs[rid] = spec
        self._write_files(rid, spec)

    def export(self, out, revision: int | None = None) -> Path:
        """The revision's font (from its snapshot) as .otf .ttf .ufo .png or .svg."""
        out = Path(out)
        ext = out.suffix.lower()
        if ext not in EXPORT_FORMATS:
            raise SpecError(f"{out}: unknown output format {ext or '(none)'} (use .otf, .ttf, .ufo, .png or .svg)")
        rev = self.graph.revision(revision)
        spec = self.spec(rev.id)
        write_atomically(spec, out)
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
        for rev in self.graph.revisions():
            if self.file.snapshot(rev.id) is None:
                continue
            written.append(self.export(folder / f"rev-{rev.id:04d}.{fmt}", rev.id))
        return written

    def _write_files(self, rid: int, spec) -> None:
        """rev-NNNN.otf and latest.otf in the snapshots folder, after the revision is committed.

        Runs in one background thread (in order), so the revision is never
        delayed; a failure becomes a warning, never an error.
        """
        if self.folder is None:
            return
        folder = self.folder

        def work():
            try:
                folder.mkdir(parents=True, exist_ok=True)
                rev = write_atomically(spec, folder / f"rev-{rid:04d}.otf")
                tmp = folder / f".latest.otf.{os.getpid()}"
                shutil.copyfile(rev, tmp)
                os.replace(tmp, folder / "latest.otf")  # a reader sees the old font or the new one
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


def write_atomically(spec, out: Path) -> Path:
    """Write a font or specimen to ``out`` through a temporary file in the same folder."""
    from ..engine.output.export import write_font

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
            from ..engine.output.specimen import render_specimen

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
