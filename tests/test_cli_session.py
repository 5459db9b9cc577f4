"""The session commands: one line each, JSON as DESIGN §5 lists it, and what they survive.

Most commands run in-process (``cli.main``, the same code path as the
console script); two writers and the kill test use real processes.
"""

from __future__ import annotations

import hashlib
import json
import os
import random
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from fontTools.pens.boundsPen import BoundsPen
from fontTools.ttLib import TTFont
from helpers import FONTS

from fontsession import cli
from fontsession.cli.session import COMMANDS as SESSION_COMMANDS
from fontsession.session import Session
from fontsession.store.cache import TemplateCache

PT = FONTS / "pt-serif-latin-400-normal.woff2"
BITTER = FONTS / "bitter-latin-400-normal.woff2"
MONT = FONTS / "montserrat-latin-400-normal.woff2"


@pytest.fixture
def fs(small_templates, capsys):
    """Run ``fontsession ARGS`` in-process: (exit status, stdout lines, stderr lines)."""
    folder, cache = small_templates

    def run(*args):
        args = [str(a) for a in args]
        if args[0] == "new" and "--templates" not in args:
            args += ["--templates", str(folder)]
        if args[0] in {c.name for c in SESSION_COMMANDS}:
            args[1:1] = ["--cache", str(cache)]
        rc = cli.main(args)
        out, err = capsys.readouterr()
        return rc, out.splitlines(), [ln for ln in err.splitlines() if ln.strip()]

    return run


def one_error(result) -> str:
    rc, out, err = result
    assert rc == 1 and out == [] and len(err) == 1, err
    assert err[0].startswith("fontsession: ") and "Traceback" not in err[0]
    return err[0]


def digest(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


# -- every command, one line ---------------------------------------------------------------------


def test_a_session_from_the_command_line(fs, tmp_path):
    s = tmp_path / "s.fontsession"
    rc, out, _ = fs("new", s)
    assert rc == 0 and len(out) == 1 and "new session, 3 templates" in out[0]
    rc, out, _ = fs("add", s, f"{PT}:R")
    assert rc == 0 and len(out) == 1 and out[0].startswith("revision 1: add R from pt-serif")
    rc, out, _ = fs("add", s, f"{BITTER}:g", "-m", "a bitter g")
    assert rc == 0 and out[0].startswith("revision 2: a bitter g — 2 key characters, penalty J = ")
    rc, out, _ = fs("edit", s, "R", "transform", "--scale", "1.1,1", "--slant", "6")
    assert rc == 0 and len(out) == 1 and "revision 3: edit R: transform (scale 1.1,1, slant 6°)" in out[0]
    rc, out, _ = fs("edit", s, "R", "move-point", 0, 1, -5, 2.5)
    assert rc == 0 and "move point 0/1 by (-5, 2.5)" in out[0]
    rc, out, _ = fs("undo", s)
    assert rc == 0 and out == ["current revision: 3 (was 4): edit R: transform (scale 1.1,1, slant 6°)"]
    rc, out, _ = fs("redo", s)
    assert rc == 0 and out[0].startswith("current revision: 4 (was 3)")
    rc, out, _ = fs("checkout", s, 2)
    assert rc == 0 and out[0].startswith("current revision: 2 (was 4)")
    rc, out, _ = fs("remove", s, "g")
    assert rc == 0 and out[0].startswith("revision 5: remove g — 1 key character")

    rc, out, _ = fs("log", s, "--json")
    log = json.loads(out[0])
    assert rc == 0 and len(out) == 1 and log["current"] == 5
    assert [(r["id"], r["parent"]) for r in log["revisions"]] == [(1, None), (2, 1), (3, 2), (4, 3), (5, 2)]
    for r in log["revisions"]:
        assert set(r) >= {
            "id",
            "parent",
            "time",
            "message",
            "key_chars",
            "skin_weights",
            "skeleton_weights",
            "top_templates",
            "penalty",
        }
    rc, out, _ = fs("log", s)
    assert len(out) == 5 and out[4].startswith("*   5")

    rc, out, _ = fs("show", s, "--revision", 2, "--json")
    show = json.loads(out[0])
    assert set(show) >= {
        "revision",
        "templates",
        "solver",
        "penalty",
        "skin_weights",
        "skeleton_weights",
        "top_templates",
        "key_chars",
    }
    assert show["revision"] == 2 and [k["char"] for k in show["key_chars"]] == ["R", "g"]
    for k in show["key_chars"]:
        assert set(k) >= {"char", "source", "state", "reason", "variant", "vertices", "contours"}
        assert k["state"] == "ok" and all(len(p) == 2 for c in k["contours"] for p in c)

    rc, out, _ = fs("export", s, "-o", tmp_path / "two.otf", "--revision", 2)
    assert rc == 0 and len(out) == 1 and out[0].startswith(f"{tmp_path / 'two.otf'}: revision 2")
    assert ord("g") in TTFont(tmp_path / "two.otf").getBestCmap()
    rc, out, _ = fs("export", s, "--all", tmp_path / "all", "--format", "ttf")
    assert rc == 0 and out == [f"{tmp_path / 'all'}: 5 revisions as ttf (rev-0001.ttf … rev-0005.ttf)"]
    assert sorted(p.name for p in (tmp_path / "all").iterdir()) == [f"rev-000{i}.ttf" for i in range(1, 6)]


def test_show_says_why_a_key_char_is_not_used(fs, tmp_path):
    s = tmp_path / "s.fontsession"
    disc = tmp_path / "disc.svg"
    disc.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100"><circle cx="50" cy="50" r="40"/></svg>'
    )
    fs("new", s)
    rc, out, _ = fs("add", s, f"O={disc}")
    assert rc == 0 and "none usable: no font" in out[0] and "O needs correction" in out[0]
    fs("add", s, f"{PT}:R")
    rc, out, _ = fs("show", s)
    assert any(line.strip().startswith("O ") and "not used: needs correction" in line for line in out)
    assert any(line.strip().startswith("R ") and "used as" in line for line in out)


def test_show_gives_the_sample_text_the_app_set(fs, tmp_path):
    s = tmp_path / "s.fontsession"
    fs("new", s)
    fs("add", s, f"{PT}:R")
    rc, out, _ = fs("show", s, "--json")
    assert rc == 0 and json.loads(out[0])["sample_text"] is None  # the default lines
    with Session.open(s) as session:
        session.set_sample_text("minimum HAVANA Typography")
        assert session.current == 1  # a setting, not a revision
    rc, out, _ = fs("show", s, "--json")
    assert json.loads(out[0])["sample_text"] == "minimum HAVANA Typography"
    rc, out, _ = fs("show", s)
    assert "  sample text: minimum HAVANA Typography" in out
    rc, out, _ = fs("log", s)
    assert len(out) == 1  # still one revision


# -- mistakes: one line, exit 1, nothing changed --------------------------------------------------


def test_new_refuses_an_existing_session_unless_forced(fs, tmp_path):
    s = tmp_path / "s.fontsession"
    fs("new", s)
    fs("add", s, f"{PT}:R")
    before = digest(s)
    assert "already exists" in one_error(fs("new", s))
    assert digest(s) == before
    rc, out, _ = fs("new", s, "--force")
    assert rc == 0
    rc, out, _ = fs("log", s, "--json")
    assert json.loads(out[0])["revisions"] == []


@pytest.mark.parametrize(
    "args",
    [
        ["add", "{s}", f"{PT}:A"],
        ["remove", "{s}", "A"],
        ["edit", "{s}", "A", "move-vertex", "apex", "1", "1"],
        ["undo", "{s}"],
        ["redo", "{s}"],
        ["checkout", "{s}", "1"],
        ["log", "{s}"],
        ["show", "{s}"],
        ["export", "{s}", "-o", "x.otf"],
    ],
)
def test_a_missing_session_is_one_line(fs, tmp_path, args):
    s = tmp_path / "nowhere.fontsession"
    line = one_error(fs(*[a.format(s=s) for a in args]))
    assert "no such session" in line and str(s) in line
    assert not s.exists()


def _bad(tmp_path, kind):
    p = tmp_path / f"{kind}.fontsession"
    if kind == "random":
        p.write_bytes(random.Random(1).randbytes(5000))
    elif kind == "font":
        p.write_bytes(PT.read_bytes())
    elif kind == "cache":
        TemplateCache(p).close()
    return p


@pytest.mark.parametrize("kind", ["random", "font", "cache"])
@pytest.mark.parametrize("command", [["add", f"{PT}:R"], ["log"], ["undo"], ["export", "-o", "x.otf"]])
def test_bad_files_are_one_line_and_unchanged(fs, tmp_path, kind, command):
    p = _bad(tmp_path, kind)
    before = digest(p)
    line = one_error(fs(command[0], p, *command[1:]))
    assert "not a fontsession session" in line
    assert digest(p) == before


def test_bad_edits_are_one_line_and_change_nothing(fs, tmp_path):
    s = tmp_path / "s.fontsession"
    fs("new", s)
    fs("add", s, f"{PT}:R")
    _, before, _ = fs("log", s, "--json")
    assert "no skeleton vertex 'nope'" in one_error(fs("edit", s, "R", "move-vertex", "nope", 1, 1))
    assert "has no point 999" in one_error(fs("edit", s, "R", "move-point", 0, 999, 1, 1))
    assert "empty assignment" in one_error(fs("edit", s, "R", "assign", 0, 1, 3, " "))
    assert "collapses" in one_error(fs("edit", s, "R", "transform", "--scale", "0"))
    assert "nothing of the outline" in one_error(fs("edit", s, "R", "transform", "--weight", "-500"))
    assert "is not a key character" in one_error(fs("edit", s, "Z", "transform", "--slant", "5"))
    assert "cannot write" in one_error(fs("export", s, "-o", tmp_path / "missing" / "x.otf"))
    _, after, _ = fs("log", s, "--json")
    assert after == before


# -- processes --------------------------------------------------------------------------------------


def _env(cache):
    return dict(os.environ, FONTSESSION_CACHE=str(cache))


def test_two_writers_both_commit(small_templates, tmp_path):
    folder, cache = small_templates
    s = tmp_path / "s.fontsession"
    Session.create(s, templates=folder, cache=cache).close()
    procs = [
        subprocess.Popen(
            [sys.executable, "-m", "fontsession.cli", "add", str(s), spec],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=_env(cache),
        )
        for spec in (f"{PT}:R", f"{BITTER}:g")
    ]
    results = [(p.wait(timeout=120), p.stdout.read(), p.stderr.read()) for p in procs]
    for p in procs:
        p.stdout.close()
        p.stderr.close()
    with Session.open(s, cache=cache) as session:
        revs = session.revisions()
        assert session.file.db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        for rc, _out, err in results:
            assert rc == 0 or (rc == 1 and "busy" in err and len(err.splitlines()) == 1), err
        committed = [out for rc, out, _ in results if rc == 0]
        assert len(revs) == len(committed) >= 1
        if len(revs) == 2:
            # the second waited for the first and built on it: nothing was lost
            assert revs[1].parent == revs[0].id
            assert set(session.revision().key_chars) == {"R", "g"}


def _work(path, cache, out, report, fonts):
    """What the killed process does, over and over: add, edit, undo, export."""
    s = Session.open(path, cache=cache)
    s.prepare()  # templates and rows loaded: the work starts now
    os.write(report, b"ready\n")
    step = s.current or 0
    while True:
        step += 1
        k = step % 5
        if k == 1 or s.current is None:
            rev = s.add([f"{fonts[step % len(fonts)]}:{'RgaK'[step % 4]}"])
        elif k == 2:
            rev = s.transform(next(iter(s.revision().key_chars)), slant=2.0)
        elif k == 3 and s.can_undo:
            rev = s.undo()
        elif k == 4:
            os.write(report, b"exporting\n")
            s.export(out)
            os.write(report, f"exported {s.current}\n".encode())
            continue
        else:
            rev = s.add([f"{fonts[(step + 1) % len(fonts)]}:g"])
        os.write(report, f"committed {rev.id}\n".encode())


def _read_until_ready(fd: int, timeout: float) -> str:
    """What the child wrote up to and including its "ready" line."""
    import select

    got = b""
    deadline = time.monotonic() + timeout
    while b"ready\n" not in got:
        left = deadline - time.monotonic()
        assert left > 0, "the child never got ready"
        if select.select([fd], [], [], left)[0]:
            chunk = os.read(fd, 4096)
            assert chunk, "the child died before it was ready"
            got += chunk
    return got.decode()


@pytest.mark.parametrize("seed", [7, 8])
def test_kill_at_random_loses_nothing(small_templates, tmp_path, seed):
    """SIGKILL a process doing add/edit/undo/export at random moments, 25 times per seed
    (50 in all: two tests, so that two test workers share them).

    The process is forked from this one (already imported: no start-up to
    wait for), works on the session, reports each revision it committed on a
    pipe, and is killed at a random moment.
    """
    folder, cache = small_templates
    path = tmp_path / "s.fontsession"
    out = tmp_path / "out.otf"
    Session.create(path, templates=folder, cache=cache).close()
    # How long one change takes on this machine now (shared machines are slow
    # at times): the kills fall within a few changes of the work starting.
    with Session.create(tmp_path / "calibrate.fontsession", templates=folder, cache=cache) as s:
        s.prepare()
        t0 = time.perf_counter()
        s.add([f"{PT}:R"])
        op = max(time.perf_counter() - t0, 0.05)
    rng = random.Random(seed)
    committed: set[int] = set()
    fonts = [str(PT), str(BITTER), str(MONT)]
    exported = 0
    for kill in range(25):
        read, write = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child: work until killed
            os.close(read)
            try:
                _work(path, cache, out, write, fonts)
            finally:
                os._exit(3)
        os.close(write)
        head = _read_until_ready(read, timeout=120)
        time.sleep(rng.uniform(0.0, 6.0) * op)
        os.kill(pid, signal.SIGKILL)
        _, status = os.waitpid(pid, 0)
        assert os.WIFSIGNALED(status) and os.WTERMSIG(status) == signal.SIGKILL, "the work stopped by itself"
        with os.fdopen(read) as f:
            lines = (head + f.read()).splitlines()
        new = {int(ln.split()[1]) for ln in lines if ln.startswith("committed")}
        exported += sum(ln == "exporting" for ln in lines)
        committed |= new
        with Session.open(path, cache=cache) as s:
            assert s.file.db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
            ids = {r.id for r in s.revisions()}
            assert committed <= ids
            if out.exists():  # an export is whole or absent, never half written
                assert len(TTFont(out).getBestCmap()) > 60
            # exporting a revision reproduces its snapshot (the newest this round, else any)
            rid = max(new) if new else rng.choice(sorted(ids)) if ids else None
            if rid is not None and s.file.snapshot(rid) is not None:
                _assert_export_matches_snapshot(s, rid, tmp_path / f"check-{kill}.otf")
    assert len(committed) >= 10 and exported >= 2, "the kills came too early to test anything"


def _assert_export_matches_snapshot(s: Session, rid: int, out):
    s.export(out, rid)
    font = TTFont(out)
    cmap = font.getBestCmap()
    glyphs = s.glyphs(rid)
    gs = font.getGlyphSet()
    assert set(glyphs) <= {chr(c) for c in cmap}
    for ch, contours in glyphs.items():
        pen = BoundsPen(gs)
        gs[cmap[ord(ch)]].draw(pen)
        pts = np.concatenate(contours)
        want = (*pts.min(axis=0), *pts.max(axis=0))
        assert pen.bounds == pytest.approx(want, abs=3.0), ch  # curve fitting stays within a unit or two
    out.unlink()
