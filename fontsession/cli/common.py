"""What the commands share: the command record and the template options."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass


def add_template_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--templates", metavar="DIR", help="template font directory (default: the bundled one)")
    p.add_argument(
        "--cache",
        metavar="FILE",
        help="template cache file (default: $FONTSESSION_CACHE or ~/.cache/fontsession/templates.sqlite)",
    )


@dataclass(frozen=True)
class Command:
    """One command: its name, help, how to declare its arguments, what it runs."""

    name: str
    help: str
    arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int] | None = None


def open_cache(args):
    from ..store.cache import TemplateCache

    return TemplateCache(args.cache) if getattr(args, "cache", None) else TemplateCache()
