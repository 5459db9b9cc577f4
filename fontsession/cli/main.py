"""The command table and ``main``: ``fontsession COMMAND ...`` (DESIGN.md §5).

Every user mistake surfaces as a :class:`FontsessionError` and becomes one
line on stderr with exit status 1 — never a traceback.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import FontsessionError
from .common import Command, add_template_arguments
from .fonts import (
    cmd_generate,
    cmd_inspect,
    generate_arguments,
    inspect_arguments,
    templates_arguments,
)
from .session import COMMANDS as SESSION_COMMANDS


def _bench_arguments(p: argparse.ArgumentParser) -> None:
    from ..bench.command import add_arguments

    add_arguments(p)


def cmd_bench(args) -> int:
    from ..bench.command import run

    return run(args)


def commands() -> list[Command]:
    """The command table: ``fontsession COMMAND ...``."""
    return [
        Command("generate", "generate a whole font from example characters", generate_arguments, cmd_generate),
        *SESSION_COMMANDS,
        Command("templates", "the template font database", templates_arguments),
        Command(
            "inspect", "draw a glyph's skin, chordal axis, skeleton and correspondence", inspect_arguments, cmd_inspect
        ),
        Command(
            "bench", "measure quality, consistency, speed and sessions (DESIGN.md §6)", _bench_arguments, cmd_bench
        ),
        Command("tui", "the terminal app: import, see, correct and refine key characters", _tui_arguments, cmd_tui),
    ]


def _tui_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("session", nargs="?", metavar="SESSION", help="open this session (made if it does not exist)")
    add_template_arguments(p)


def cmd_tui(args) -> int:
    from ..tui.app import run  # textual is imported only here

    return run(args.session, templates=args.templates, cache=args.cache)


#: Commands that run long in one process (the terminal app; the benches, whose in-process
#: figures stand for the app's): they keep Python's usual garbage collection.
ONGOING = frozenset({"tui", "bench", "watch"})


def _collect_less() -> None:
    """A one-shot command collects garbage rarely: it allocates a few million small objects
    (templates, rows, outlines) and few cycles, and Python's default thresholds
    (a collection every 700 allocations, a full one every 70 000) spent 0.15–0.2 s of a
    1.5 s ``fontsession add`` traversing the loaded templates again and again, with the
    same peak memory.  A collection every 100 000 allocations keeps garbage bounded (mypy
    sets 200 000 for its runs, for the same reason)."""
    import gc

    gc.set_threshold(100_000, 50, 100)


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The parser of every command; with ``only`` (a command's name) only that command's
    arguments are declared, the others' names and help kept for ``--help``: declaring
    ``bench``'s imports the bench package, a tenth of a second of every ``add``."""
    parser = argparse.ArgumentParser(
        prog="fontsession",
        description="Generate a whole font from a few key characters.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for cmd in commands():
        p = sub.add_parser(cmd.name, help=cmd.help)
        if only is None or cmd.name == only:
            cmd.arguments(p)
        if cmd.run is not None:
            p.set_defaults(run=cmd.run)
        else:
            p.set_defaults(run=None, help_for=p)
    return parser


def main(argv: list[str] | None = None) -> int:
    import logging
    import os

    if not os.environ.get("FONTSESSION_DEBUG"):
        # fontTools logs what it repairs while reading a damaged font ("too much 'hmtx' table
        # data", ...) on stderr: the one line of our error says what matters
        logging.getLogger("fontTools").setLevel(logging.CRITICAL)
    argv = sys.argv[1:] if argv is None else list(argv)
    command = next((a for a in argv if not a.startswith("-")), None)
    names = {cmd.name for cmd in commands()}
    parser = build_parser(command if command in names else None)
    args = parser.parse_args(argv)
    if args.command not in ONGOING:
        _collect_less()
    run = getattr(args, "run", None)
    try:
        if run is None:
            (getattr(args, "help_for", None) or parser).print_help()
            return 2
        return run(args)
    except FontsessionError as exc:
        print(f"fontsession: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("fontsession: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `fontsession log | head`: the reader left; that is not an error
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except Exception as exc:  # a bug of ours, not the user's mistake: one line, and the way to see more
        import os
        import traceback

        if os.environ.get("FONTSESSION_DEBUG"):
            raise
        frame = traceback.extract_tb(exc.__traceback__)[-1]
        print(
            f"fontsession: internal error: {type(exc).__name__}: {exc} "
            f"(at {Path(frame.filename).name}:{frame.lineno}; FONTSESSION_DEBUG=1 shows the traceback; "
            f"please report it)",
            file=sys.stderr,
        )
        return 1


# -- templates ------------------------------------------------------------------------
