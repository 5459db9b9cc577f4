"""The template font database.

fontsession builds a new font by fitting the user's example characters to
*template* fonts.  The bundled templates live in the top-level ``templates/``
directory of the checkout, which an installed copy ships as the package
``fontsession.templates``.  ``templates/catalog.toml`` lists them::

    [[font]]
    id = "lora-400-italic"
    family = "Lora"
    weight = 400
    style = "italic"
    tags = ["serif"]
    file = "fonts/lora-latin-400-italic.woff2"
    package = "@fontsource/lora"
    version = "5.3.0"
    license = "OFL-1.1"
    license_file = "licenses/lora.LICENSE"
    ext_file = "fonts/lora-latin-ext-400-italic.woff2"

``ext_file`` (optional) is another subset of the same font — the latin-ext
subset of the same package — whose facts (the placement and outlines of the
Latin Extended-A letters' marks) are read beside the main file's; only the
main file is converted.

A directory without ``catalog.toml`` is read as a plain folder of fonts, so a
user can point ``--templates DIR`` at fonts of their own; a Fontsource
``<family>-latin-ext-<weight>-<style>`` file beside its
``<family>-latin-<weight>-<style>`` is read as that font's ``ext_file``.

An entry with ``companion = true`` is a *family member* of the templates: the
bold or italic style of a template's family (``lora-700-normal`` beside
``lora-400-normal``).  Companions never enter the estimate — :func:`load_catalog`
leaves them out unless asked (``companions=True``) — they serve the family a
session exports (``fontsession.family``), converted only when one is asked for.
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from fontsession.errors import TemplateError

__all__ = [
    "CATALOG_NAME",
    "ENV_VAR",
    "FONT_SUFFIXES",
    "STYLES",
    "TAGS",
    "TemplateFont",
    "load_catalog",
    "templates_dir",
]

CATALOG_NAME = "catalog.toml"
ENV_VAR = "FONTSESSION_TEMPLATES"
FONT_SUFFIXES = (".ttf", ".otf", ".woff", ".woff2")
TAGS = frozenset({"serif", "sans", "slab", "mono", "hand", "display"})
STYLES = frozenset({"normal", "italic"})

_REQUIRED = ("id", "family", "weight", "style", "file")


@dataclass(frozen=True)
class TemplateFont:
    """One template font: where it is, what it is, and under which licence."""

    id: str
    family: str
    weight: int
    style: str
    tags: tuple[str, ...]
    path: Path
    package: str
    version: str
    license: str
    license_path: Path | None
    category: str = ""  # one of TAGS; set by the held-out corpus (tests/corpus/corpus.toml)
    #: a family member that serves the companions only (bold, italic), never the estimate
    companion: bool = False
    #: Other subsets of the same font (the latin-ext subset), read for facts only.
    ext_paths: tuple[Path, ...] = ()


def templates_dir(override: str | Path | None = None) -> Path:
    """The template directory to use.

    In order: *override*, the ``FONTSESSION_TEMPLATES`` environment variable,
    the installed package ``fontsession.templates``, and the checkout's
    top-level ``templates/``.
    """
    if override is not None and str(override) != "":
        return Path(override).expanduser().resolve()
    env = os.environ.get(ENV_VAR)
    if env:
        return Path(env).expanduser().resolve()
    try:
        # fontsession.templates has no __init__.py, so this may be a namespace
        # package (a MultiplexedPath); joinpath() still yields a real Path.
        catalog = resources.files("fontsession.templates").joinpath(CATALOG_NAME)
    except (ModuleNotFoundError, TypeError, ValueError):
        catalog = None
    if isinstance(catalog, Path) and catalog.is_file():
        return catalog.parent.resolve()
    return (Path(__file__).resolve().parents[3] / "templates").resolve()


def load_catalog(
    templates: str | Path | None = None, name: str = CATALOG_NAME, *, companions: bool = False
) -> list[TemplateFont]:
    """Read the template fonts of *templates* (default: :func:`templates_dir`).

    *name* is the catalog's file name in that directory (the held-out corpus
    uses the same format in ``corpus.toml``).  The entries marked
    ``companion = true`` are left out unless *companions* (then they follow
    the templates, in catalog order): the estimate's templates are the same
    with or without them.

    Raises :class:`TemplateError` when the directory is missing, when its
    ``catalog.toml`` is broken, or when it holds neither a catalog nor fonts.
    """
    root = templates_dir(templates)
    if root.is_file():
        raise TemplateError("is a file; --templates takes a folder of fonts (or with a catalog.toml)", where=str(root))
    if not root.is_dir():
        raise TemplateError("template directory not found", where=str(root))
    catalog = root / name
    if catalog.is_file():
        fonts = _read_catalog(root, catalog)
        templates_only = [f for f in fonts if not f.companion]
        return templates_only + [f for f in fonts if f.companion] if companions else templates_only
    fonts = _scan_fonts(root)
    if not fonts:
        raise TemplateError(
            f"no {CATALOG_NAME} and no font files ({', '.join(FONT_SUFFIXES)}) in the template directory",
            where=str(root),
        )
    return fonts


def _read_catalog(root: Path, catalog: Path) -> list[TemplateFont]:
    where = str(catalog)
    try:
        with catalog.open("rb") as handle:
            data = tomllib.load(handle)
    except tomllib.TOMLDecodeError as error:
        raise TemplateError(f"not valid TOML: {_one_line(error)}", where=where) from None
    except OSError as error:
        raise TemplateError(f"cannot read: {error.strerror or error}", where=where) from None

    entries = data.get("font")
    if not isinstance(entries, list) or not entries:
        raise TemplateError("no [[font]] tables", where=where)

    fonts: list[TemplateFont] = []
    seen: set[str] = set()
    for number, entry in enumerate(entries, start=1):
        fonts.append(_entry(root, entry, f"{where}: font #{number}"))
        if fonts[-1].id in seen:
            raise TemplateError(f"duplicate id {fonts[-1].id!r}", where=f"{where}: font #{number}")
        seen.add(fonts[-1].id)
    return fonts


def _entry(root: Path, entry: object, where: str) -> TemplateFont:
    if not isinstance(entry, dict):
        raise TemplateError("is not a table", where=where)
    missing = [key for key in _REQUIRED if key not in entry]
    if missing:
        raise TemplateError(f"missing key(s): {', '.join(missing)}", where=where)

    def text(key: str) -> str:
        value = entry.get(key)
        if not isinstance(value, str) or not value:
            raise TemplateError(f"{key} must be a non-empty string", where=where)
        return value

    def optional(key: str) -> str:
        value = entry.get(key, "")
        if not isinstance(value, str):
            raise TemplateError(f"{key} must be a string", where=where)
        return value

    font_id = text("id")
    where = f"{where} ({font_id})"
    weight = entry["weight"]
    if isinstance(weight, bool) or not isinstance(weight, int) or not 1 <= weight <= 1000:
        raise TemplateError("weight must be an integer from 1 to 1000", where=where)
    style = text("style")
    if style not in STYLES:
        raise TemplateError(f"style must be one of {sorted(STYLES)}, not {style!r}", where=where)
    tags = entry.get("tags", [])
    if not isinstance(tags, list) or not all(isinstance(tag, str) for tag in tags):
        raise TemplateError("tags must be a list of strings", where=where)
    unknown = sorted(set(tags) - TAGS)
    if unknown:
        raise TemplateError(f"unknown tag(s): {', '.join(unknown)}", where=where)
    category = optional("category")
    if category and category not in TAGS:
        raise TemplateError(f"category must be one of {sorted(TAGS)}, not {category!r}", where=where)

    companion = entry.get("companion", False)
    if not isinstance(companion, bool):
        raise TemplateError("companion must be true or false", where=where)

    path = (root / text("file")).resolve()
    if not path.is_file():
        raise TemplateError(f"font file not found: {path}", where=where)
    license_path: Path | None = None
    if "license_file" in entry:
        license_path = (root / text("license_file")).resolve()
        if not license_path.is_file():
            raise TemplateError(f"license file not found: {license_path}", where=where)

    ext_paths: tuple[Path, ...] = ()
    if "ext_file" in entry:
        ext = (root / text("ext_file")).resolve()
        if not ext.is_file():
            raise TemplateError(f"font file not found: {ext}", where=where)
        ext_paths = (ext,)

    return TemplateFont(
        id=font_id,
        family=text("family"),
        weight=weight,
        style=style,
        tags=tuple(tags),
        path=path,
        package=optional("package"),
        version=optional("version"),
        license=optional("license"),
        license_path=license_path,
        category=category,
        companion=companion,
        ext_paths=ext_paths,
    )


def _scan_fonts(root: Path) -> list[TemplateFont]:
    """Every font file directly in *root* (or its ``fonts/``), catalog-less."""
    files = [
        p
        for folder in (root, root / "fonts")
        if folder.is_dir()
        for p in sorted(folder.iterdir())
        if p.is_file() and p.suffix.lower() in FONT_SUFFIXES
    ]
    # a Fontsource latin-ext subset beside its latin file is that font's other subset, not a
    # template of its own (it has no basic Latin to convert)
    stems = {p.stem: p for p in files}
    ext_of: dict[str, Path] = {}
    for path in files:
        if _EXT in path.stem and path.stem.replace(_EXT, _LATIN, 1) in stems:
            ext_of.setdefault(path.stem.replace(_EXT, _LATIN, 1), path)
    subsets = {p.stem for p in ext_of.values()}
    fonts: list[TemplateFont] = []
    seen: set[str] = set()
    for path in files:
        if path.stem in seen or path.stem in subsets:
            continue
        seen.add(path.stem)
        family, weight, style = _describe(path)
        fonts.append(
            TemplateFont(
                id=path.stem,
                family=family,
                weight=weight,
                style=style,
                tags=(),
                path=path.resolve(),
                package="",
                version="",
                license="",
                license_path=None,
                ext_paths=(ext_of[path.stem].resolve(),) if path.stem in ext_of else (),
            )
        )
    return fonts


#: How Fontsource names a latin-ext subset and its latin file: ``<family>-latin-ext-<weight>-<style>``
#: beside ``<family>-latin-<weight>-<style>``.
_EXT, _LATIN = "-latin-ext-", "-latin-"


def _describe(path: Path) -> tuple[str, int, str]:
    """(family, weight, style) read from a font file's name and OS/2 tables."""
    from fontTools.ttLib import TTFont, TTLibError  # imported late: it is slow

    try:
        with TTFont(path, lazy=True) as font:
            name = font.get("name", None)
            family = None
            if name is not None:
                family = name.getDebugName(16) or name.getDebugName(1)
            os2 = font.get("OS/2", None)
            weight = int(os2.usWeightClass) if os2 is not None else 400
            italic = bool(os2.fsSelection & 1) if os2 is not None else False
            if not italic and "head" in font:
                italic = bool(font["head"].macStyle & 2)
    except (TTLibError, OSError, KeyError, AssertionError, ValueError) as error:
        raise TemplateError(f"not a readable font: {_one_line(error)}", where=str(path)) from None
    weight = min(max(weight, 1), 1000)
    return (family or path.stem), weight, ("italic" if italic else "normal")


def _one_line(error: BaseException) -> str:
    text = " ".join(str(error).split())
    return text or type(error).__name__
