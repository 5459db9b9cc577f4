"""The commands that make and inspect fonts without a session: ``generate``, ``inspect``,
``templates check`` and ``templates list``."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from ..errors import FontsessionError, SpecError
from .common import add_template_arguments, open_cache


def templates_arguments(p: argparse.ArgumentParser) -> None:
    tsub = p.add_subparsers(dest="templates_command", metavar="SUBCOMMAND")
    check = tsub.add_parser("check", help="convert every template glyph and report compatibility")
    add_template_arguments(check)
    check.add_argument("--json", action="store_true", help="print one JSON object")
    check.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    check.set_defaults(run=cmd_templates_check)
    lst = tsub.add_parser("list", help="print the catalog")
    add_template_arguments(lst)
    lst.add_argument("--json", action="store_true", help="print one JSON object")
    lst.set_defaults(run=cmd_templates_list)


def generate_arguments(gen: argparse.ArgumentParser) -> None:
    gen.add_argument("-o", "--output", metavar="OUT", help="OUT.otf, .ttf, .ufo, .png or .svg")
    gen.add_argument(
        "--family",
        metavar="DIR",
        help="also (or only) the family: Regular, Bold, Italic, Bold Italic into DIR as <Family>-<Style>.otf and .ttf",
    )
    gen.add_argument(
        "--variable",
        action="store_true",
        help="with --family: also <Family>-VF.ttf, a variable font from the Regular to the Bold (wght 400-700)",
    )
    gen.add_argument(
        "--example",
        "-e",
        action="append",
        required=True,
        metavar="SPEC",
        help="FONTFILE:CHARS or CHAR=FILE.svg (repeatable)",
    )
    add_template_arguments(gen)
    gen.add_argument("--solver", choices=("fast", "paper"), default="fast", help="weight estimation (default: fast)")
    gen.add_argument("--json", action="store_true", help="print one JSON object")


def inspect_arguments(ins: argparse.ArgumentParser) -> None:
    ins.add_argument("spec", metavar="SPEC", help="FONTFILE:CHARS")
    ins.add_argument("-o", "--output", required=True, metavar="OUT", help="OUT.png or OUT.svg")
    ins.add_argument("--variant", help="draw this variant only (default: the best one)")
    ins.add_argument("--all-variants", action="store_true", help="draw every variant of each char")


def cmd_templates_list(args) -> int:
    from ..engine.glyphs.catalog import load_catalog

    fonts = load_catalog(Path(args.templates) if args.templates else None)
    if args.json:
        print(
            json.dumps(
                {
                    "templates": [
                        {
                            "id": f.id,
                            "family": f.family,
                            "weight": f.weight,
                            "style": f.style,
                            "tags": list(f.tags),
                            "file": str(f.path),
                            "package": f.package,
                            "version": f.version,
                            "license": f.license,
                        }
                        for f in fonts
                    ]
                }
            )
        )
        return 0
    width = max(len(f.id) for f in fonts) if fonts else 2
    for f in fonts:
        print(
            f"{f.id:<{width}}  {f.family} {f.weight} {f.style}  [{', '.join(f.tags)}]  "
            f"{f.package or ''} {f.version or ''}  {f.license or ''}".rstrip()
        )
    print(f"{len(fonts)} templates")
    return 0


def cmd_templates_check(args) -> int:
    from ..engine.conversion.convert import best
    from ..store.template_db import load_template_glyphs, stderr_progress

    t0 = time.perf_counter()
    with open_cache(args) as cache:
        db = load_template_glyphs(
            Path(args.templates) if args.templates else None,
            cache,
            progress=stderr_progress(),
            jobs=args.jobs,
        )
    failures = []
    compatible = 0
    letters_ok = letters = 0
    per_template: dict[str, int] = {}
    from ..engine.conversion.templates import CHARSET

    for (fid, ch), gms in sorted(db.glyphs.items()):
        if ch not in CHARSET:  # the check reports on letters and digits, as it always has
            continue
        g = best(gms)
        if ch.isalpha():
            letters += 1
        if g.compatible:
            compatible += 1
            per_template[fid] = per_template.get(fid, 0) + 1
            if ch.isalpha():
                letters_ok += 1
        else:
            reasons = "; ".join(f"{m.variant}: {m.reason}" for m in gms) if len(gms) > 1 else g.reason
            failures.append({"template": fid, "char": ch, "reason": reasons})
    total = sum(1 for (_, ch) in db.glyphs if ch in CHARSET)
    seconds = time.perf_counter() - t0
    report = {
        "templates": len(db.fonts),
        "glyphs": total,
        "compatible": compatible,
        "rate": compatible / total if total else 0.0,
        "letters": letters,
        "letters_compatible": letters_ok,
        "letters_rate": letters_ok / letters if letters else 0.0,
        "computed": db.computed,
        "failures": failures,
        "seconds": round(seconds, 3),
    }
    if args.json:
        print(json.dumps(report))
    else:
        for f in failures:
            print(f"FAIL {f['template']} {f['char']}: {f['reason']}")
        print(
            f"{len(db.fonts)} templates, {total} glyphs: {compatible} compatible ({100 * report['rate']:.1f}%), "
            f"letters {letters_ok}/{letters} ({100 * report['letters_rate']:.1f}%); "
            f"{db.computed} converted, {seconds:.1f} s"
        )
    return 0


# -- generate ------------------------------------------------------------------------------


def _check_output(out: Path) -> None:
    """Fail before any work when ``-o`` cannot be written: a folder, or in a missing folder."""
    if out.is_dir():
        raise SpecError(f"{out}: is a folder; give a file name for -o")
    if out.parent.exists() and not out.parent.is_dir():
        raise SpecError(f"{out}: {out.parent} is not a folder; choose another -o")
    if not out.parent.is_dir():
        raise SpecError(f"{out}: the folder {out.parent} does not exist; create it or choose another -o")


def cmd_generate(args) -> int:
    from .. import pipeline
    from ..store.template_db import stderr_progress

    t0 = time.perf_counter()
    if args.variable and not args.family:
        raise SpecError("--variable writes a family's variable font: give --family DIR too")
    if not args.output and not args.family:
        raise SpecError("give -o OUT, --family DIR, or both")
    out = Path(args.output) if args.output else None
    if out is not None:
        if out.suffix.lower() not in (".otf", ".ttf", ".ufo", ".png", ".svg"):
            raise SpecError(f"{out}: unknown output format (use .otf, .ttf, .ufo, .png or .svg)")
        _check_output(out)
    if args.family:
        from ..family import check_folder

        check_folder(args.family)
    examples = [ex for spec in args.example for ex in pipeline.parse_spec(spec)]
    t_examples = time.perf_counter()
    tdir = Path(args.templates) if args.templates else None
    written = []
    with open_cache(args) as cache:
        templates = pipeline.load_templates(tdir, cache, progress=stderr_progress())
        t1 = time.perf_counter()
        gen = pipeline.generate(examples, templates, args.solver)
        t2 = time.perf_counter()
        spec = pipeline.font_spec(gen)
        if out is not None:
            pipeline.write_output(gen, out, spec=spec)
        t3 = time.perf_counter()
        if args.family:
            from .. import family

            fam = family.family_specs(gen, tdir, cache, regular=spec, progress=stderr_progress("converting companions"))
            written = family.write_family(fam, args.family, variable=args.variable)
    t4 = time.perf_counter()
    ids = templates.set.ids
    seconds = {"examples": round(t_examples - t0, 4), "load": round(t1 - t_examples, 4)}
    seconds.update({k: round(v, 4) for k, v in gen.seconds.items()})
    seconds["write"] = round(t3 - t2, 4)
    if args.family:
        seconds["family"] = round(t4 - t3, 4)
    seconds["total"] = round(t4 - t0, 4)
    report = {
        "output": None if out is None else str(out),
        "solver": args.solver,
        "examples": [ex.source for ex in gen.examples],
        "skin_weights": {ids[i]: round(float(w), 6) for i, w in enumerate(gen.estimate.skin_weights) if w > 1e-6},
        "skeleton_weights": {
            ids[i]: round(float(w), 6) for i, w in enumerate(gen.estimate.skeleton_weights) if w > 1e-6
        },
        "top_templates": [t for t, _ in gen.top_templates(3)],
        "penalty": gen.estimate.penalty,
        # J at the solver's optimum: a consensus or a posterior mean moves the weights off it on
        # purpose, so this, not ``penalty``, is what compares the solvers
        "optimum_penalty": gen.estimate.optimum_penalty,
        "skeleton_penalty": gen.estimate.skeleton_penalty,
        "seconds": seconds,
        "characters": len({g.char for g in spec.glyphs} | {" ", "\u00a0"}),  # the writer adds both spaces
        "generated": "".join(sorted(gen.glyphs, key=_charset_order)),
        "failed": "".join(gen.failed),
    }
    if args.family:
        report["family"] = {"name": fam.name, "files": [str(p) for p in written], "members": fam.members}
        if fam.variation is not None:
            report["family"]["variable"] = {"file": str(fam.variable_file), **fam.variation.as_json()}
    if args.json:
        print(json.dumps(report))
    else:
        top = ", ".join(f"{t} {w:.2f}" for t, w in gen.top_templates(3))
        if out is not None:
            print(
                f"{out}: {report['characters']} characters ({len(gen.glyphs)} blended) "
                f"from {', '.join(report['examples'])}"
            )
        if args.family:
            print(f"{args.family}: {fam.name} — {', '.join(fam.specs)} ({len(written)} files)")
            if fam.variation is not None:
                print(f"  {variable_line(fam)}")
        print(f"  style: {top}; penalty J = {gen.estimate.penalty:.3f} ({args.solver})")
        if gen.failed:
            print(f"  not generated: {report['failed']}")
        print("  seconds: " + ", ".join(f"{k} {v:.2f}" for k, v in seconds.items()))
    return 0


def variable_line(fam) -> str:
    """What a family's variable font varies, one line: never a silent glyph without variation."""
    v = fam.variation
    line = f"variable: {fam.variable_file.name}, wght 400-700; {v.compatible} of {v.outlines} outlines vary"
    if v.fixed:
        line += f", {len(v.fixed)} keep the Regular in both masters ({''.join(v.fixed)})"
    return line


def _charset_order(c: str) -> int:
    from ..engine.conversion.templates import CHARSET

    return CHARSET.find(c) if c in CHARSET else len(CHARSET) + ord(c)


# -- inspect ------------------------------------------------------------------------------


def parse_font_spec(spec: str) -> tuple[Path, str]:
    """``FONTFILE:CHARS`` → (path, chars); the last colon separates them."""
    if ":" not in spec:
        raise SpecError(f"{spec!r} is not FONTFILE:CHARS")
    path, chars = spec.rsplit(":", 1)
    if not path or not chars:
        raise SpecError(f"{spec!r} is not FONTFILE:CHARS")
    return Path(path), chars


def cmd_inspect(args) -> int:
    from ..engine.conversion.convert import best
    from ..engine.conversion.templates import convert_char, models
    from ..engine.glyphs.outline import open_font
    from ..engine.output.drawing import contact_sheet

    out = Path(args.output)
    if out.suffix.lower() not in (".png", ".svg"):
        raise SpecError(f"{out}: the output must end in .png or .svg")
    _check_output(out)
    path, chars = parse_font_spec(args.spec)
    font = open_font(path)
    table = models()
    convs = []
    for ch in chars:
        if not font.has(ch):
            raise FontsessionError(
                f"{path.name}: the font has no character {ch!r} (U+{ord(ch):04X}); choose one it has"
            )
        variants = table.get(ch)
        if not variants:
            raise SpecError(f"{path.name}: there is no skeleton model for {ch!r}; inspect draws A–Z, a–z and 0–9")
        if args.variant and args.variant not in {m.variant for m in variants}:
            continue
        cs = convert_char(font, ch, variants)
        if args.all_variants:
            convs.extend(cs)
        elif args.variant:
            convs.extend(c for c in cs if c.model.variant == args.variant)
        else:
            pick = best([c.model for c in cs])
            convs.append(next(c for c in cs if c.model is pick))
    if not convs:  # only --variant can leave nothing to draw
        known = sorted({m.variant for ch in chars for m in table[ch]})
        raise SpecError(
            f"{path.name}: no character of {chars!r} has a variant {args.variant!r} (theirs: {', '.join(known)})"
        )
    try:
        contact_sheet(convs, out, title=f"{path.name}")
    except OSError as exc:
        raise FontsessionError(f"cannot write: {exc.strerror or exc}", where=str(out)) from None
    ok = sum(c.model.compatible for c in convs)
    print(f"{out}: {len(convs)} glyphs, {ok} compatible")
    return 0
