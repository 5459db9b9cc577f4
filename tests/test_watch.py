"""Following a key character's file (issue 21): ``fontsession watch`` re-imports each save.

The watch runs as the installed command in a process of its own, with the
real watcher (watchfiles); each test waits for the lines it expects with a
deadline, reads the session from this process, and ends the watch with
SIGINT (Ctrl-C), which must exit 0 with no traceback.  "Nothing else
happened" is shown with a sentinel: a last, real save must be the very next
revision.
"""

from __future__ import annotations

import hashlib
import json
import os
import queue
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from helpers import FONTS, NS

from fontsession.session import Session
from fontsession.session.sources import sources_of
from fontsession.session.watch import SourceWatcher

RING = '<path fill-rule="evenodd" d="M10 10 H90 V90 H10 Z M28 28 V72 H72 V28 Z"/>'


def ring(inner: int) -> str:
    """A square O whose counter starts ``inner`` units in: each value a different drawing."""
    a, b = inner, 100 - inner
    return f'<path fill-rule="evenodd" d="M10 10 H90 V90 H10 Z M{a} {a} V{b} H{b} V{a} Z"/>'


def drawing(body: str) -> bytes:
    return f'<?xml version="1.0"?>\n<svg {NS} viewBox="0 0 100 100">{body}</svg>\n'.encode()


def save(path: Path, data: bytes) -> None:
    """As an editor saving in place does: truncate, then write in two pieces."""
    with open(path, "wb") as f:
        f.flush()
        f.write(data[: len(data) // 2])
        f.flush()
        f.write(data[len(data) // 2 :])


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _command() -> list[str]:
    installed = Path(sys.executable).with_name("fontsession")
    return [str(installed)] if installed.exists() else [sys.executable, "-m", "fontsession.cli"]


class Watch:
    """``fontsession watch`` in a process of its own; its lines read as they come."""

    def __init__(self, session: Path, cache: Path, *args: str):
        self.proc = subprocess.Popen(
            [*_command(), "watch", str(session), "--cache", str(cache), *args],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=dict(os.environ, FONTSESSION_CACHE=str(cache)),
        )
        self.out: list[str] = []
        self.err: list[str] = []
        self._lines: queue.Queue = queue.Queue()
        self._readers = [
            threading.Thread(target=self._read, args=(stream, name), daemon=True)
            for stream, name in ((self.proc.stdout, "out"), (self.proc.stderr, "err"))
        ]
        for t in self._readers:
            t.start()

    def _read(self, stream, name):
        for line in stream:
            self._lines.put((name, line.rstrip("\n")))

    def wait_for(self, name: str, text: str, seconds: float = 20.0) -> str:
        """The first new line on stdout (``out``) or stderr (``err``) holding ``text``."""
        deadline = time.monotonic() + seconds
        while True:
            left = deadline - time.monotonic()
            assert left > 0 and self.proc.poll() is None, f"no {name} line with {text!r}: {self.out} {self.err}"
            try:
                which, line = self._lines.get(timeout=min(left, 0.5))
            except queue.Empty:
                continue
            (self.out if which == "out" else self.err).append(line)
            if which == name and text in line:
                return line

    def stop(self) -> int:
        """Ctrl-C: its exit status (the rest of its lines are read)."""
        self.proc.send_signal(signal.SIGINT)
        rc = self.proc.wait(timeout=20)
        self._drain()
        return rc

    def _drain(self) -> None:
        """After the process ended: the readers reach the end of the pipes; their lines are kept."""
        for t in self._readers:
            t.join(timeout=10)
            assert not t.is_alive()
        while not self._lines.empty():
            which, line = self._lines.get()
            (self.out if which == "out" else self.err).append(line)
        self.proc.stdout.close()
        self.proc.stderr.close()

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(timeout=10)
        if not self.proc.stdout.closed:
            self._drain()


@pytest.fixture
def watch(small_templates):
    started: list[Watch] = []

    def start(session, *args) -> Watch:
        w = Watch(session, small_templates[1], *args)
        started.append(w)
        w.wait_for("err", "watching")
        return w

    yield start
    for w in started:
        w.kill()


@pytest.fixture
def session_with_o(tmp_path, small_templates):
    """A session whose key character O was drawn in ``o.svg`` (both in ``work/``)."""
    folder, cache = small_templates
    work = tmp_path / "work"
    work.mkdir()
    o = work / "o.svg"
    o.write_bytes(drawing(RING))

    def make(*more_specs, snapshots=None):
        path = work / "s.fontsession"
        with Session.create(path, templates=folder, cache=cache, snapshots=snapshots) as s:
            s.add([f"O={o}", *more_specs])
        return path, o

    return make


def log(session: Path, cache: Path) -> dict:
    """``fontsession log --json`` of the session, read by a process of its own."""
    out = subprocess.run(
        [*_command(), "log", str(session), "--json", "--cache", str(cache)],
        capture_output=True,
        text=True,
        timeout=60,
        env=dict(os.environ, FONTSESSION_CACHE=str(cache)),
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def outline(font: Path, char: str) -> list:
    """The drawing of ``char`` in a font file, as pen calls."""
    from fontTools.pens.recordingPen import RecordingPen
    from fontTools.ttLib import TTFont

    with TTFont(font) as f:
        pen = RecordingPen()
        f.getGlyphSet()[f.getBestCmap()[ord(char)]].draw(pen)
    assert pen.value  # a real outline
    return pen.value


def key_sha(session: Path, cache: Path, char: str = "O") -> str:
    with Session.open(session, cache=cache) as s:
        return next(src.sha256 for src in s.sources() if src.char == char)


# -- (1) a save becomes a revision --------------------------------------------------------------


def test_a_saved_drawing_becomes_a_revision_and_its_snapshot(session_with_o, small_templates, watch, tmp_path):
    cache = small_templates[1]
    session, o = session_with_o()
    snaps = tmp_path / "snaps"
    w = watch(session, "--snapshots", str(snaps))
    assert "O (o.svg)" in w.err[-1]  # it says what it follows
    save(o, drawing(ring(36)))
    line = w.wait_for("out", "revision 2")
    assert line.startswith("revision 2: re-import O from o.svg (saved)")
    got = log(session, cache)
    assert got["current"] == 2 and [r["message"] for r in got["revisions"]][-1] == "re-import O from o.svg (saved)"
    assert got["revisions"][1]["key_chars"]["O"] != got["revisions"][0]["key_chars"]["O"]
    assert key_sha(session, cache) == digest(o)
    # --snapshots: the font of the revision the watch found, then of each one it made — while it
    # runs, so that an application showing the installed latest.otf follows the save
    rev2 = snaps / "rev-0002.otf"
    deadline = time.monotonic() + 20
    while not (rev2.exists() and (snaps / "latest.otf").read_bytes() == rev2.read_bytes()):
        assert time.monotonic() < deadline, sorted(p.name for p in snaps.iterdir())
        time.sleep(0.1)
    assert w.stop() == 0
    assert w.out == [line] and not any("Traceback" in e for e in w.err) and "stopped watching" in w.err[-1]
    assert sorted(p.name for p in snaps.iterdir()) == ["latest.otf", "rev-0001.otf", "rev-0002.otf"]
    # the key character is in the font as the designer drew it: the new drawing, not the old one
    before, after = outline(snaps / "rev-0001.otf", "O"), outline(rev2, "O")
    assert before != after
    assert after == outline(snaps / "latest.otf", "O")
    # the run's folder is not the session's: the session keeps its own setting
    with Session.open(session, cache=cache) as s:
        assert s.snapshots is None


# -- (3) a broken save changes nothing ----------------------------------------------------------


def test_broken_saves_change_nothing_and_say_one_line_each(session_with_o, small_templates, watch, tmp_path):
    cache = small_templates[1]
    font = tmp_path / "work" / "mine.woff2"
    shutil.copy(FONTS / "roboto-latin-400-normal.woff2", font)
    good_font = font.read_bytes()
    session, o = session_with_o(f"{font}:H")
    before = log(session, cache)
    w = watch(session)
    assert "O (o.svg)" in w.err[-1] and "H (mine.woff2)" in w.err[-1]
    # an SVG with no outline (a stroke, no fill)
    save(o, drawing('<rect x="10" y="10" width="80" height="80" fill="none" stroke="black"/>'))
    svg_error = w.wait_for("err", "o.svg")
    assert "no filled path" in svg_error and "the session is unchanged; still watching" in svg_error
    # a truncated font
    font.write_bytes(good_font[: len(good_font) // 3])
    font_error = w.wait_for("err", "mine.woff2")
    assert "the session is unchanged" in font_error
    assert log(session, cache) == before  # same revisions, same current revision
    # it kept watching: the next good save is the next revision
    save(o, drawing(ring(36)))
    assert w.wait_for("out", "revision").startswith("revision 2: re-import O")
    assert w.stop() == 0
    assert len(w.out) == 1
    errors = [e for e in w.err if "unchanged" in e]
    assert errors == [svg_error, font_error] and not any("Traceback" in e for e in w.err)


# -- (4) a burst is one re-import -----------------------------------------------------------------


def test_a_burst_of_writes_is_one_re_import(session_with_o, small_templates, watch):
    cache = small_templates[1]
    session, o = session_with_o()
    w = watch(session)
    for inner in (30, 32, 34, 36, 38):  # five saves in a row, as an editor's autosave might
        save(o, drawing(ring(inner)))
        time.sleep(0.02)
    burst_sha = digest(o)
    assert w.wait_for("out", "revision").startswith("revision 2: re-import O")
    save(o, drawing(ring(24)))  # the sentinel: a later save is the very next revision
    assert w.wait_for("out", "revision").startswith("revision 3: re-import O")
    assert w.stop() == 0 and len(w.out) == 2
    revs = log(session, cache)["revisions"]
    assert len(revs) == 3
    with Session.open(session, cache=cache) as s:
        assert s.sources(2)[0].sha256 == burst_sha  # revision 2 read the burst's last save
        assert s.sources(3)[0].sha256 == digest(o)


# -- (5) the session's own writes and unchanged saves ---------------------------------------------


def test_own_writes_and_unchanged_saves_do_not_re_import(session_with_o, small_templates, watch, fs_cli):
    cache = small_templates[1]
    session, o = session_with_o(snapshots=None)
    work = o.parent
    # the session's snapshots go into the drawing's own folder: every revision writes there
    with Session.open(session, cache=cache) as s:
        s.set_snapshots(work)
    w = watch(session)
    o.touch()  # a save that changes nothing but the time
    o.write_bytes(o.read_bytes())  # the same drawing saved again
    # the session written by another process: a revision, its snapshot fonts beside o.svg
    assert fs_cli("edit", session, "O", "transform", "--slant", "4") == 0
    assert (work / "latest.otf").exists()
    save(o, drawing(ring(36)))  # the sentinel
    assert w.wait_for("out", "revision").startswith("revision 3: re-import O")
    assert w.stop() == 0 and len(w.out) == 1
    assert [r["message"] for r in log(session, cache)["revisions"]] == [
        "add O from o.svg",
        "edit O: transform (slant 4°)",
        "re-import O from o.svg (saved)",
    ]


@pytest.fixture
def fs_cli(small_templates, capsys):
    """``fontsession ARGS`` in this process (another writer than the watch): its exit status."""
    from fontsession import cli

    def run(*args):
        args = [str(a) for a in args]
        rc = cli.main([args[0], "--cache", str(small_templates[1]), *args[1:]])
        capsys.readouterr()
        return rc

    return run


def test_a_file_the_session_writes_is_not_followed(tmp_path):
    class V:  # a stored key-character version, as sources_of reads it
        def __init__(self, char, path, source=None, sha="0" * 64):
            self.char, self.id, self.path, self.kind, self.sha256 = char, 1, path, "font", sha
            self.source = source or Path(path).name

    snaps = tmp_path / "snaps"
    got = sources_of(
        [
            V("A", str(snaps / "latest.otf")),
            V("B", str(tmp_path / "b.otf")),
            V("C", str(tmp_path / "x.otf")),
            V("D", str(snaps / "rev-0003.otf")),
            V("E", str(snaps / "mine.otf")),  # the designer's own font, kept in the snapshots folder
            V("F", str(snaps / "deeper" / "latest.otf")),
        ],
        tmp_path / "s.fontsession",
        {tmp_path / "x.otf"},
        [snaps],
    )
    assert [(s.char, s.followed) for s in got] == [
        ("A", False),
        ("B", True),
        ("C", False),
        ("D", False),
        ("E", True),
        ("F", True),
    ]
    assert got[0].reason == "the session writes this file itself"
    assert got[1].spec == f"{tmp_path / 'b.otf'}:B"


# -- (6) a file gone, a key character added elsewhere, not a session ---------------------------------


def test_a_file_gone_is_one_line_and_followed_when_it_comes_back(session_with_o, small_templates, watch, tmp_path):
    cache = small_templates[1]
    session, o = session_with_o()
    before = log(session, cache)
    w = watch(session)
    kept = o.read_bytes()
    o.unlink()
    gone = w.wait_for("err", "gone")
    assert (
        gone
        == f"fontsession: {o.resolve()}: the file is gone (moved or deleted); the session keeps O (o.svg); still watching"
    )
    assert log(session, cache) == before
    o.write_bytes(drawing(ring(36)))  # saved again where it was
    assert w.wait_for("out", "revision").startswith("revision 2: re-import O from o.svg")
    assert w.stop() == 0 and len(w.out) == 1 and not any("Traceback" in e for e in w.err)
    # a watch started while the file is missing says so, and follows it
    o.unlink()
    w = watch(session)
    assert "O (o.svg, missing now)" in w.err[-1]
    o.write_bytes(kept)
    assert w.wait_for("out", "revision").startswith("revision 3: re-import O from o.svg")
    assert w.stop() == 0


def test_a_key_character_added_by_another_process_is_followed(session_with_o, small_templates, watch, fs_cli):
    cache = small_templates[1]
    session, o = session_with_o()
    w = watch(session)
    elsewhere = o.parent.parent / "elsewhere"
    elsewhere.mkdir()
    zero = elsewhere / "zero.svg"  # in a folder the watch did not follow yet
    zero.write_bytes(drawing(ring(30)))
    assert fs_cli("add", session, f"0={zero}") == 0  # revision 2, written by another process
    assert "0 (zero.svg)" in w.wait_for("err", "watching")  # said again: what it follows now
    save(zero, drawing(ring(36)))
    assert w.wait_for("out", "revision").startswith("revision 3: re-import 0 from zero.svg (saved)")
    assert w.stop() == 0 and len(w.out) == 1
    assert key_sha(session, cache, "0") == digest(zero)


def test_watch_of_what_is_not_a_session_is_one_line(tmp_path, small_templates):
    cache = small_templates[1]
    text = tmp_path / "notes.txt"
    text.write_text("not a session\n")
    for target in (text, tmp_path / "missing.fontsession", tmp_path):
        out = subprocess.run(
            [*_command(), "watch", str(target), "--cache", str(cache)],
            capture_output=True,
            text=True,
            timeout=60,
            env=dict(os.environ, FONTSESSION_CACHE=str(cache)),
        )
        assert out.returncode == 1 and out.stdout == ""
        assert out.stderr.count("\n") == 1 and out.stderr.startswith("fontsession: "), out.stderr


def test_show_json_gives_each_key_characters_file(session_with_o, small_templates, tmp_path):
    cache = small_templates[1]
    font = tmp_path / "work" / "mine.woff2"
    shutil.copy(FONTS / "roboto-latin-400-normal.woff2", font)
    session, o = session_with_o(f"{font}:H")
    out = subprocess.run(
        [*_command(), "show", str(session), "--json", "--cache", str(cache)],
        capture_output=True,
        text=True,
        timeout=60,
        env=dict(os.environ, FONTSESSION_CACHE=str(cache)),
    )
    assert out.returncode == 0, out.stderr
    files = {k["char"]: k["file"] for k in json.loads(out.stdout)["key_chars"]}
    assert files["O"] == {
        "file": "o.svg",
        "path": str(o.resolve()),
        "kind": "svg",
        "sha256": digest(o),
        "followed": True,
        "stale": False,
        "reason": "",
    }
    assert files["H"]["path"] == str(font.resolve()) and files["H"]["kind"] == "font"
    o.write_bytes(drawing(ring(36)))  # saved while nothing watched: stale
    out = subprocess.run(
        [*_command(), "show", str(session), "--json", "--cache", str(cache)],
        capture_output=True,
        text=True,
        timeout=60,
        env=dict(os.environ, FONTSESSION_CACHE=str(cache)),
    )
    assert {k["char"]: k["file"]["stale"] for k in json.loads(out.stdout)["key_chars"]} == {"O": True, "H": False}
    text = subprocess.run(
        [*_command(), "show", str(session), "--cache", str(cache)],
        capture_output=True,
        text=True,
        timeout=60,
        env=dict(os.environ, FONTSESSION_CACHE=str(cache)),
    ).stdout.splitlines()
    assert f"      {o.resolve()} (changed on disk since it was read: fontsession watch re-imports it)" in text
    assert f"      {font.resolve()}" in text


# -- an older session -------------------------------------------------------------------------------


def test_a_session_made_before_paths_were_kept_opens_and_follows_a_file_beside_it(session_with_o, small_templates):
    folder, cache = small_templates
    session, o = session_with_o()
    elsewhere = session.parent.parent / "elsewhere"
    elsewhere.mkdir()
    far = elsewhere / "far.svg"
    far.write_bytes(drawing(RING))
    with Session.open(session, cache=cache) as s:
        s.add([f"0={far}"])
    # what a session written before m005 is: no source_path, no source_kind, m005 not applied
    with Session.open(session, cache=cache) as s:
        db = s.file.db
        db.execute("ALTER TABLE key_chars DROP COLUMN source_path")
        db.execute("ALTER TABLE key_chars DROP COLUMN source_kind")
        db.execute("DELETE FROM _sqlite_migrations WHERE name = 'm005_source_path'")
    with Session.open(session, cache=cache) as s:
        assert {"source_path", "source_kind"} <= set(s.file.db["key_chars"].columns_dict)
        src, zero = s.sources()
        # its file is found beside the session, and taken because its SHA-256 is the one recorded
        assert src.followed and src.path == o.resolve() and src.kind == "svg" and src.stale() is False
        # a file elsewhere cannot be found: kept, not followed, and said why
        assert zero.char == "0" and not zero.followed and zero.path is None and "not recorded" in zero.reason
        o.write_bytes(drawing(ring(36)))
        rev = s.reimport(o)
        assert rev.id == 3 and s.sources()[0].sha256 == digest(o)
        assert s.reimport(o) is None  # nothing new: no revision
        assert len(s.revisions()) == 3 and set(s.revision().key_chars) == {"O", "0"}


def test_a_watcher_folds_a_burst_and_ignores_unchanged_saves(session_with_o, small_templates):
    """The watcher alone, in this process: what it reports for each kind of event."""
    cache = small_templates[1]
    session, o = session_with_o()
    with Session.open(session, cache=cache) as s:
        sources = s.sources()
    w = SourceWatcher()
    w.follow(sources)
    got: queue.Queue = queue.Queue()

    def run():
        for batch in w.batches():
            if not batch.saved:  # never, with no session given (found by got.empty() below)
                got.put(batch)
            for saved in batch.saved:
                got.put(saved)

    t = threading.Thread(target=run, daemon=True)
    t.start()
    try:
        # (a save made before the watch is on is caught when it starts: the same report)
        o.touch()
        o.write_bytes(o.read_bytes())
        for inner in (30, 32, 34):
            save(o, drawing(ring(inner)))
        first = got.get(timeout=10)
        assert first.path == o.resolve() and first.chars == ("O",) and first.sha256 == digest(o)
        os.replace(_write(o.with_name(".o.svg.tmp"), drawing(ring(40))), o)  # save by rename
        second = got.get(timeout=10)
        assert second.sha256 == digest(o)
        o.unlink()
        gone = got.get(timeout=10)
        assert gone.sha256 is None
        o.write_bytes(drawing(ring(44)))  # back again
        back = got.get(timeout=10)
        assert back.sha256 == digest(o)
        # an editor that moves the old file away, then writes the new one: one report, not "gone"
        os.replace(o, o.with_name("o.svg~"))
        time.sleep(0.3)
        save(o, drawing(ring(20)))
        moved = got.get(timeout=10)
        assert moved.sha256 == digest(o)
        save(o, drawing(ring(22)))  # the sentinel: nothing else came in between
        assert got.get(timeout=10).sha256 == digest(o)
        assert got.empty()
    finally:
        w.stop.set()
        t.join(timeout=5)
    assert not t.is_alive()


def _write(path: Path, data: bytes) -> Path:
    path.write_bytes(data)
    return path
