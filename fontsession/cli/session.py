"""The session commands of the command line (DESIGN.md §5): thin shells over :class:`Session`.

Each command opens the session, makes at most one change, prints one line
saying what it did (``log`` and ``show`` print what they show; ``--json``
one object), and prints any warning of the session on stderr.
"""

from __future__ import annotations

import argparse
import json
import sys
from contextlib import contextmanager
from pathlib import Path

from ..errors import SpecError
from .common import Command


@contextmanager
def _session(args, create: bool = False):
    from ..session import Session
    from ..store.template_db import stderr_progress

    def progress(done, total, message):
        stderr_progress(message)(done, total)

    cache = getattr(args, "cache", None)
    if create:
        s = Session.create(
            args.session,
            templates=args.templates,
            solver=args.solver,
            snapshots=args.snapshots,
            force=args.force,
            cache=cache,
            progress=progress,
        )
    else:
        s = Session.open(args.session, cache=cache, progress=progress)
    shown = 0
    try:
        yield s
        s.flush()
    finally:
        for w in s.warnings[shown:]:
            print(f"fontsession: warning: {w}", file=sys.stderr)
        s.close()


def _session_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("session", metavar="SESSION", help="the session file (.fontsession)")
    p.add_argument("--cache", metavar="FILE", help=argparse.SUPPRESS)


def _summary(s, rev) -> str:
    """One line: what a revision is."""
    kcs = s.key_chars(rev.id)
    line = f"revision {rev.id}: {rev.message} — {len(kcs)} key character{'s' if len(kcs) != 1 else ''}"
    if rev.penalty is None:
        line += ", none usable: no font"
    else:
        top = ", ".join(f"{t} {rev.skin_weights.get(t, 0):.2f}" for t in rev.top_templates)
        line += f", penalty J = {rev.penalty:.3f}; style: {top}"
    bad = [k for k in kcs if k.state != "ok"]
    if bad:
        line += "; " + "; ".join(f"{k.char} needs correction ({k.reason})" for k in bad)
    return line


# -- the commands ----------------------------------------------------------------------------------


def _new_arguments(p):
    _session_argument(p)
    p.add_argument("--templates", metavar="DIR", help="template font directory (default: the bundled one)")
    p.add_argument("--solver", choices=("fast", "paper"), default="fast", help="weight estimation (default: fast)")
    p.add_argument("--snapshots", metavar="DIR", help="write every new revision's font here (rev-NNNN.otf, latest.otf)")
    p.add_argument("--force", action="store_true", help="replace an existing session file")


def cmd_new(args) -> int:
    with _session(args, create=True) as s:
        n = len(s._fingerprint)
        where = f"; snapshots in {s.snapshots}" if s.snapshots else ""
        print(f"{s.path}: new session, {n} templates ({s.templates_dir or 'bundled'}), solver {s.solver}{where}")
    return 0


def _add_arguments(p):
    _session_argument(p)
    p.add_argument("specs", nargs="+", metavar="SPEC", help="FONTFILE:CHARS or CHAR=FILE.svg")
    p.add_argument("-m", "--message", help="what the revision is (default: what was added)")


def cmd_add(args) -> int:
    with _session(args) as s:
        print(_summary(s, s.add(args.specs, message=args.message)))
    return 0


def _remove_arguments(p):
    _session_argument(p)
    p.add_argument("chars", nargs="+", metavar="CHAR")


def cmd_remove(args) -> int:
    chars = [c for group in args.chars for c in group]
    with _session(args) as s:
        print(_summary(s, s.remove(chars)))
    return 0


def _edit_arguments(p):
    _session_argument(p)
    p.add_argument("char", metavar="CHAR", help="the key character to edit")
    sub = p.add_subparsers(dest="edit", metavar="EDIT", required=True)
    mv = sub.add_parser("move-vertex", help="move a skeleton vertex (font units)")
    mv.add_argument("name", metavar="NAME")
    mv.add_argument("dx", type=float, metavar="DX")
    mv.add_argument("dy", type=float, metavar="DY")
    mp = sub.add_parser("move-point", help="move an outline point (font units)")
    mp.add_argument("contour", type=int, metavar="CONTOUR")
    mp.add_argument("index", type=int, metavar="INDEX")
    mp.add_argument("dx", type=float, metavar="DX")
    mp.add_argument("dy", type=float, metavar="DY")
    a = sub.add_parser("assign", help="give a stretch of outline to a skeleton vertex or edge")
    a.add_argument("contour", type=int, metavar="CONTOUR")
    a.add_argument("start", type=int, metavar="START")
    a.add_argument("end", type=int, metavar="END")
    a.add_argument("element", metavar="ELEMENT")
    t = sub.add_parser("transform", help="scale, slant or change the stroke weight of the whole character")
    t.add_argument("--scale", metavar="SX[,SY]", default="1")
    t.add_argument("--slant", type=float, default=0.0, metavar="DEG")
    t.add_argument("--weight", type=float, default=0.0, metavar="D")


def _scale(text: str) -> tuple[float, float]:
    try:
        parts = [float(x) for x in text.split(",")]
    except ValueError:
        raise SpecError(f"--scale {text!r} is not SX or SX,SY") from None
    if len(parts) == 1:
        return parts[0], parts[0]
    if len(parts) == 2:
        return parts[0], parts[1]
    raise SpecError(f"--scale {text!r} is not SX or SX,SY")


def cmd_edit(args) -> int:
    with _session(args) as s:
        if args.edit == "move-vertex":
            rev = s.move_vertex(args.char, args.name, args.dx, args.dy)
        elif args.edit == "move-point":
            rev = s.move_point(args.char, args.contour, args.index, args.dx, args.dy)
        elif args.edit == "assign":
            rev = s.assign(args.char, args.contour, args.start, args.end, args.element)
        else:
            rev = s.transform(args.char, _scale(args.scale), args.slant, args.weight)
        print(_summary(s, rev))
    return 0


def _pointer(op: str):
    def run(args) -> int:
        with _session(args) as s:
            before = s.current
            rev = s.undo() if op == "undo" else s.redo() if op == "redo" else s.checkout(args.n)
            print(f"current revision: {rev.id} (was {before}): {rev.message}")
        return 0

    return run


def _checkout_arguments(p):
    _session_argument(p)
    p.add_argument("n", type=int, metavar="N", help="the revision to make current")


def _log_arguments(p):
    _session_argument(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")


def cmd_log(args) -> int:
    with _session(args) as s:
        revs = s.revisions()
        if args.json:
            print(json.dumps({"current": s.current, "revisions": [r.to_json() for r in revs]}))
            return 0
        for r in revs:
            mark = "*" if r.id == s.current else " "
            parent = f"← {r.parent}" if r.parent is not None else "root"
            j = f"J = {r.penalty:.3f}" if r.penalty is not None else "no font"
            print(
                f"{mark} {r.id:>3}  {parent:<6} {r.time[:19].replace('T', ' ')}  {''.join(r.key_chars) or '-':<10} "
                f"{j:<12} {r.message}"
            )
        if not revs:
            print(f"{s.path}: no revisions yet")
    return 0


def _show_arguments(p):
    _session_argument(p)
    p.add_argument("--revision", type=int, metavar="N", help="the revision to show (default: the current one)")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def cmd_show(args) -> int:
    with _session(args) as s:
        rev = s.revision(args.revision)
        kcs = s.key_chars(rev.id)
        files = {src.char: src for src in s.sources(rev.id)}
        if args.json:
            print(
                json.dumps(
                    {
                        "revision": rev.id,
                        "parent": rev.parent,
                        "message": rev.message,
                        "templates": {
                            "dir": str(s.templates_dir) if s.templates_dir else "bundled",
                            "count": len(s._fingerprint),
                        },
                        "solver": s.solver,
                        "penalty": rev.penalty,
                        "skin_weights": rev.skin_weights,
                        "skeleton_weights": rev.skeleton_weights,
                        "top_templates": rev.top_templates,
                        "key_chars": [
                            dict(k.to_json(), file=files[k.char].to_json() if k.char in files else None) for k in kcs
                        ],
                        "sample_text": s.sample_text,
                    }
                )
            )
            return 0
        print(_summary(s, rev))
        if s.sample_text:
            print(f"  sample text: {s.sample_text}")
        for k in kcs:
            kind = f"{k.drawn_as} ({k.variant}), a capital form" if k.drawn_as else k.variant
            how = f"used as {kind}" if k.state == "ok" else f"not used: needs correction — {k.reason}"
            print(f"  {k.char}  v{k.version}  {k.source}: {how}")
            if k.char in files and files[k.char].path is not None:
                print(f"      {_file_line(files[k.char])}")
    return 0


def _file_line(src) -> str:
    """Where a key character's file is, and whether a save of it is followed."""
    line = str(src.path)
    if not src.followed:
        return f"{line} (not followed: {src.reason})"
    stale = src.stale()
    if stale is None:
        return f"{line} (missing now)"
    return f"{line} (changed on disk since it was read: fontsession watch re-imports it)" if stale else line


def _watch_arguments(p):
    _session_argument(p)
    p.add_argument(
        "--snapshots",
        metavar="DIR",
        help="while watching, write every new revision's font here (rev-NNNN.otf, latest.otf)",
    )


def cmd_watch(args) -> int:
    """Re-import each key character whose file is saved, until Ctrl-C: one line per revision."""
    import signal
    import threading

    from ..errors import FontsessionError
    from ..session.watch import SourceWatcher

    stop = threading.Event()

    def on_signal(signum, frame):
        if stop.is_set():  # a second Ctrl-C: stop now, even in the middle of a re-import
            raise KeyboardInterrupt
        stop.set()  # the first: finish the re-import under way, then stop

    previous = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        with _session(args) as s:
            if args.snapshots:
                s.snapshots = Path(args.snapshots).resolve()  # for this run; the session keeps its own
                s.write_snapshot()
            s.prepare()  # the templates now: the first re-import is then as quick as every later one
            watcher = SourceWatcher(session=s.path, stop=stop)
            sources = s.sources()
            watcher.follow(sources, catch_up=True)
            said = _say_followed(s, sources)
            _say_warnings(s)
            for batch in watcher.batches():
                for saved in batch.saved:
                    _reimport_saved(s, saved)
                _say_warnings(s)
                if not stop.is_set():  # what the session holds now (another process may add or remove)
                    try:
                        sources = s.sources()
                    except FontsessionError as exc:  # the file busy, say: the next write tells again
                        _err(f"could not read what to follow: {exc}; still watching")
                        continue
                    watcher.follow(sources)
                    if _followed(sources) != said:
                        said = _say_followed(s, sources)
            _err(f"stopped watching {s.path}")
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return 0


def _reimport_saved(s, saved) -> None:
    """Re-import one saved file: the new revision's line on stdout, or one line on stderr."""
    from ..errors import FontsessionError

    if saved.sha256 is None:
        _err(f"{saved.path}: the file is gone (moved or deleted); the session keeps {saved.label}; still watching")
        return
    try:
        rev = s.reimport(saved.path)
    except FontsessionError as exc:
        _err(f"{exc} — the session is unchanged; still watching")
        return
    except Exception as exc:  # a bug of ours: one line, and keep following
        _err(f"internal error re-importing {saved.label}: {type(exc).__name__}: {exc}; still watching")
        return
    if rev is not None:
        print(_summary(s, rev), flush=True)


def _err(line: str) -> None:
    print(f"fontsession: {line}", file=sys.stderr, flush=True)


def _say_warnings(s) -> None:
    """The session's warnings so far, once each (the rest are said when it closes)."""
    said = list(s.warnings)
    for w in said:
        _err(f"warning: {w}")
    del s.warnings[: len(said)]


def _followed(sources) -> set:
    return {(src.char, src.path, src.followed) for src in sources}


def _say_followed(s, sources) -> set:
    """One line on stderr: what is followed (and what is not, and why)."""
    on = [f"{src.char} ({src.name}{'' if src.path.is_file() else ', missing now'})" for src in sources if src.followed]
    off = [f"{src.char} ({src.reason})" for src in sources if not src.followed]
    line = f"watching {s.path}: " + (", ".join(on) if on else "no key character's file yet")
    if off:
        line += "; not followed: " + ", ".join(off)
    _err(line + " — Ctrl-C stops")
    return _followed(sources)


def _export_arguments(p):
    _session_argument(p)
    out = p.add_mutually_exclusive_group(required=True)
    out.add_argument("-o", "--output", metavar="OUT", help="OUT.otf, .ttf, .ufo, .png or .svg")
    out.add_argument("--all", metavar="DIR", help="every revision into DIR as rev-0001.otf, ...")
    out.add_argument(
        "--family",
        metavar="DIR",
        help="the revision's Regular, Bold, Italic and Bold Italic into DIR (<Family>-<Style>.otf and .ttf)",
    )
    p.add_argument(
        "--variable",
        action="store_true",
        help="with --family: also <Family>-VF.ttf, a variable font from the Regular to the Bold (wght 400-700)",
    )
    p.add_argument("--revision", type=int, metavar="N", help="the revision to export (default: the current one)")
    p.add_argument(
        "--format",
        choices=("otf", "ttf", "ufo", "png", "svg"),
        default="otf",
        help="with --all: the format (default: otf)",
    )


def cmd_export(args) -> int:
    if args.variable and not args.family:
        raise SpecError("--variable writes a family's variable font: give --family DIR instead of -o or --all")
    with _session(args) as s:
        if args.family:
            rev = s.revision(args.revision)
            if args.variable:
                from ..family import check_folder

                check_folder(args.family)  # before any work
            fam = s.family(rev.id) if args.variable else None
            paths = s.export_family(Path(args.family), rev.id, variable=args.variable, family=fam)
            styles = sorted(
                {p.stem.rsplit("-", 1)[-1] for p in paths}, key=[p.stem.rsplit("-", 1)[-1] for p in paths].index
            )
            print(f"{args.family}: revision {rev.id} ({rev.message}) as {', '.join(styles)} ({len(paths)} files)")
            if fam is not None:
                from .fonts import variable_line

                print(f"  {variable_line(fam)}")
        elif args.all:
            if args.revision is not None:
                raise SpecError("--all exports every revision; leave out --revision")
            paths = s.export_all(Path(args.all), args.format)
            names = f" ({paths[0].name} … {paths[-1].name})" if paths else ""
            print(f"{args.all}: {len(paths)} revision{'s' if len(paths) != 1 else ''} as {args.format}{names}")
        else:
            rev = s.revision(args.revision)
            out = s.export(Path(args.output), rev.id)
            print(f"{out}: revision {rev.id} ({rev.message}), {len(s.font_metrics(rev.id)['advances'])} glyphs")
    return 0


COMMANDS = [
    Command("new", "make a new session file", _new_arguments, cmd_new),
    Command("add", "add (or replace) key characters: one revision", _add_arguments, cmd_add),
    Command("remove", "remove key characters: one revision", _remove_arguments, cmd_remove),
    Command("edit", "edit a key character: one revision", _edit_arguments, cmd_edit),
    Command("undo", "make the current revision's parent current", _session_argument, _pointer("undo")),
    Command("redo", "go forward again to the revision undone last", _session_argument, _pointer("redo")),
    Command("checkout", "make any revision current", _checkout_arguments, _pointer("checkout")),
    Command("log", "every revision ever made, branches included", _log_arguments, cmd_log),
    Command("show", "a revision: weights, key characters and their states", _show_arguments, cmd_show),
    Command("export", "write a revision (or every revision) as a font or specimen", _export_arguments, cmd_export),
    Command("watch", "re-import each key character whose file is saved, until Ctrl-C", _watch_arguments, cmd_watch),
]
