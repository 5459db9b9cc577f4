"""``fontsession bench fuzz``: fonts and drawings a person can make by accident, and what becomes of them."""

from __future__ import annotations

from pathlib import Path


def measure_fonts(paths) -> dict[str, tuple[float, str]]:
    """The largest of every :mod:`~fontsession.engine.glyphs.limits` measure over every character
    of the fonts at ``paths``: ``{measure: (value, "font:char")}`` (what :data:`limits.MEASURED` holds)."""
    from fontTools.pens.recordingPen import DecomposingRecordingPen

    from ..engine.glyphs import limits
    from ..engine.glyphs.outline import _remove_overlaps, _scaled, open_font

    best: dict[str, tuple[float, str]] = {}
    for path in paths:
        src = open_font(path)
        backend = src._backend()
        for code, name in sorted(backend.cmap.items()):
            rec = DecomposingRecordingPen(backend.glyph_set, skipMissingComponents=True, reverseFlipped=True)
            try:
                backend.glyph_set[name].draw(rec)
            except Exception:
                continue
            if not any(op in ("lineTo", "curveTo", "qCurveTo") for op, _ in rec.value):
                continue
            size = limits.measure(rec.value)
            merged = _remove_overlaps(rec.value)
            after = limits.measure(merged, with_crossings=False)
            label = f"{Path(path).name}:{chr(code)}"
            for key, v in (
                ("points", max(size.points, after.points)),
                ("segments", max(size.segments, after.segments)),
                ("contours", max(size.contours, after.contours)),
                ("crossings", size.crossings),
                ("length", limits.length(_scaled(merged, src.scale))),
                ("widths", limits.widths(merged)),
            ):
                if v > best.get(key, (-1, ""))[0]:
                    best[key] = (v, label)
    return best


def default_fonts(corpus: Path | None = None) -> list[Path]:
    """The bundled templates and a corpus of fonts (default: the checkout's held-out corpus, when
    there is one)."""
    from ..engine.glyphs.catalog import templates_dir
    from .examples import DEFAULT_CORPUS

    dirs = [templates_dir() / "fonts", Path(corpus or DEFAULT_CORPUS) / "fonts"]
    return sorted(
        f for d in dirs if d.is_dir() for f in d.iterdir() if f.suffix.lower() in (".woff2", ".woff", ".ttf", ".otf")
    )


# -- the inputs ---------------------------------------------------------------------------------
#
# Every input is made from (seed, index) alone: ``make_input(seed, i, folder)`` writes one file
# (or UFO folder) and returns (kind, SPEC).  The kinds are those of issue 25: drawings a person
# can make by accident (a scribble, a stippled letter, thousands of pieces, a comb), broken SVG
# (flipped bytes, truncation, NaN and huge numbers, bow ties, deep nesting, entity expansion)
# and broken fonts (flipped bytes, truncation, dropped or swapped tables, huge or NaN
# coordinates, a bow tie, a 10,000-point glyph and a glyph of thousands of pieces inside a real
# font).

_BASE_FONT = "roboto-latin-400-normal.woff2"
_G = (
    '<path d="M350,150 C480,150 560,240 560,370 C560,500 480,590 350,590 C220,590 140,500 140,370 '
    "C140,240 220,150 350,150 Z M350,230 C270,230 230,290 230,370 C230,450 270,510 350,510 "
    'C430,510 470,450 470,370 C470,290 430,230 350,230 Z"/>'
    '<path d="M470,160 L560,160 L560,780 C560,900 470,960 350,960 C250,960 170,920 140,850 '
    'L220,820 C240,860 290,885 350,885 C430,885 470,840 470,770 Z"/>'
)


def _svg(body: str, extra: str = "") -> str:
    return f'<?xml version="1.0"?>{extra}<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 700 1000">{body}</svg>'


def _path(pts, close=True) -> str:
    return '<path d="M' + " L".join(f"{x:.2f},{y:.2f}" for x, y in pts) + (' Z"/>' if close else '"/>')


def _svg_scribble(r):
    n = r.choice([300, 1500, 5000, r.randint(100, 8000)])
    return _svg(_path([(r.uniform(100, 600), r.uniform(100, 900)) for _ in range(n)]))


def _svg_dots(r):
    n = r.choice([120, 3000, r.randint(50, 5000)])
    return _svg(
        "".join(
            f'<rect x="{r.uniform(100, 600):.1f}" y="{r.uniform(100, 900):.1f}" width="6" height="6"/>'
            for _ in range(n)
        )
    )


def _svg_pieces(r):  # thousands of pieces in one path
    n = r.choice([200, 2000, r.randint(50, 6000)])
    d = " ".join(
        f"M{x:.1f},{y:.1f} h4 v4 h-4 Z" for x, y in ((r.uniform(100, 600), r.uniform(100, 900)) for _ in range(n))
    )
    return _svg(f'<path d="{d}"/>')


def _svg_comb(r):
    n, pts = r.randint(3, 400), []
    for i in range(n):
        x0 = 100 + i * 500 / n
        pts += [(x0, 100), (x0, 900), (x0 + 250 / n, 900), (x0 + 250 / n, 100)]
    return _svg(_path(pts + [(600, 100), (600, 50), (100, 50)]))


def _svg_bowtie(r):
    k = r.randint(1, 30)
    pts = [(100 + 500 * (i % 2), 100 + 800 * i / k) for i in range(k + 1)] + [(600, 900), (100, 100)]
    return _svg(_path(pts) + (_G if r.random() < 0.5 else ""))


def _svg_numbers(r):
    bad = r.choice(["nan", "inf", "-inf", "1e308", "1e30", "-1e39", "1e-320", "9" * 400, "0x10", "1e", "--1"])
    body = _G.replace("560", bad, r.randint(1, 3))
    if r.random() < 0.3:
        body = f'<g transform="scale({bad})">{_G}</g>'
    return _svg(body)


def _svg_nesting(r):
    depth = r.choice([50, 1000, 100_000])
    return _svg("<g>" * depth + _G + "</g>" * depth)


def _svg_entities(r):
    levels = r.randint(3, 10)
    ents = '<!ENTITY e0 "M350,150 h10 v10 h-10 Z ">' + "".join(
        f'<!ENTITY e{i} "{f"&e{i - 1};" * 10}">' for i in range(1, levels)
    )
    return _svg(f'<path d="&e{levels - 1};"/>', extra=f"<!DOCTYPE svg [{ents}]>")


def _svg_flipped(r):
    data = bytearray(_svg(_G).encode())
    for _ in range(r.randint(1, 20)):
        data[r.randrange(len(data))] = r.randrange(256)
    return bytes(data)


def _svg_truncated(r):
    data = _svg(_G).encode()
    return data[: r.randrange(len(data))]


_SVG_KINDS = {
    "svg-scribble": _svg_scribble,
    "svg-dots": _svg_dots,
    "svg-pieces": _svg_pieces,
    "svg-comb": _svg_comb,
    "svg-bowtie": _svg_bowtie,
    "svg-numbers": _svg_numbers,
    "svg-nesting": _svg_nesting,
    "svg-entities": _svg_entities,
    "svg-flipped": _svg_flipped,
    "svg-truncated": _svg_truncated,
}


def _base_ttf() -> bytes:
    import io

    from fontTools.ttLib import TTFont

    from ..engine.glyphs.catalog import templates_dir

    path = templates_dir() / "fonts" / _BASE_FONT
    font = TTFont(path)
    font.flavor = None
    out = io.BytesIO()
    font.save(out)
    return out.getvalue()


def _with_glyph(data: bytes, char: str, contours) -> bytes:
    """The font ``data`` with the glyph of ``char`` drawn as ``contours`` (lists of integer points)."""
    import io

    from fontTools.pens.ttGlyphPen import TTGlyphPen
    from fontTools.ttLib import TTFont

    font = TTFont(io.BytesIO(data))
    name = font.getBestCmap()[ord(char)]
    pen = TTGlyphPen(None)
    for c in contours:
        pen.moveTo(c[0])
        for p in c[1:]:
            pen.lineTo(p)
        pen.closePath()
    font["glyf"][name] = pen.glyph()
    out = io.BytesIO()
    font.save(out)
    return out.getvalue()


def _font_flipped(r, base):
    data = bytearray(base)
    for _ in range(r.choice([1, 5, 50, 500])):
        data[r.randrange(len(data))] = r.randrange(256)
    return bytes(data)


def _font_truncated(r, base):
    return base[: r.randrange(len(base))]


def _tables(base):
    import struct

    n = struct.unpack(">H", base[4:6])[0]
    return [(base[12 + 16 * i : 16 + 16 * i], 12 + 16 * i) for i in range(n)]


def _font_dropped(r, base):
    import io

    from fontTools.ttLib import TTFont

    font = TTFont(io.BytesIO(base))
    tags = sorted(font.keys())
    for tag in r.sample([t for t in tags if t != "GlyphOrder"], r.randint(1, 3)):
        del font[tag]
    out = io.BytesIO()
    try:
        font.save(out)
    except Exception:  # a table the others need to be written: drop its directory entry instead
        data = bytearray(base)
        _, at = r.choice(_tables(base))
        data[at : at + 4] = b"zzzz"
        return bytes(data)
    return out.getvalue()


def _font_swapped(r, base):
    """Two table directory entries exchange their offsets and lengths."""
    data = bytearray(base)
    (_, a), (_, b) = r.sample(_tables(base), 2)
    ea, eb = bytes(data[a + 8 : a + 16]), bytes(data[b + 8 : b + 16])
    data[a + 8 : a + 16], data[b + 8 : b + 16] = eb, ea
    return bytes(data)


def _font_huge(r, base):
    big = r.choice([16000, 5000])  # a delta between points is a 16-bit number
    pts = [(r.randint(-big, big), r.randint(-big, big)) for _ in range(r.randint(3, 40))]
    return _with_glyph(base, "g", [pts])


def _font_bowtie(r, base):
    return _with_glyph(base, "g", [[(0, 0), (1000, 1400), (1000, 0), (0, 1400)]] * r.randint(1, 40))


def _font_points(r, base):  # a 10,000-point glyph
    import math

    n = r.choice([3000, 10_000, 20_000])
    k = r.choice([1, 7, 50])  # a wavy ring
    pts = [
        (
            round(600 + (400 + 30 * math.sin(k * 2 * math.pi * i / n)) * math.cos(2 * math.pi * i / n)),
            round(500 + (400 + 30 * math.sin(k * 2 * math.pi * i / n)) * math.sin(2 * math.pi * i / n)),
        )
        for i in range(n)
    ]
    return _with_glyph(base, "g", [pts])


def _font_pieces(r, base):  # thousands of pieces
    n = r.choice([150, 3000])
    cs = []
    for _ in range(n):
        x, y = r.randint(0, 1100), r.randint(-400, 1100)
        cs.append([(x, y), (x + 8, y), (x + 8, y + 8), (x, y + 8)])
    return _with_glyph(base, "g", cs)


_FONT_KINDS = {
    "font-flipped": _font_flipped,
    "font-truncated": _font_truncated,
    "font-dropped": _font_dropped,
    "font-swapped": _font_swapped,
    "font-huge": _font_huge,
    "font-bowtie": _font_bowtie,
    "font-points": _font_points,
    "font-pieces": _font_pieces,
}


def _ufo_numbers(r, folder: Path) -> Path:
    """A UFO whose g has NaN, infinite or huge coordinates (a UFO's .glif is text)."""
    bad = r.choice(["nan", "inf", "-inf", "1e308", "1e30", "-1e300"])
    ufo = folder / "numbers.ufo"
    (ufo / "glyphs").mkdir(parents=True)
    (ufo / "metainfo.plist").write_text(
        '<?xml version="1.0"?><plist version="1.0"><dict><key>creator</key><string>fuzz</string>'
        "<key>formatVersion</key><integer>3</integer></dict></plist>"
    )
    (ufo / "fontinfo.plist").write_text(
        '<?xml version="1.0"?><plist version="1.0"><dict><key>unitsPerEm</key><integer>1000</integer>'
        "<key>capHeight</key><integer>700</integer><key>familyName</key><string>Fuzz</string></dict></plist>"
    )
    (ufo / "glyphs" / "contents.plist").write_text(
        '<?xml version="1.0"?><plist version="1.0"><dict><key>g</key><string>g.glif</string></dict></plist>'
    )
    xs = ["100", "500", bad, "100"]
    r.shuffle(xs)
    pts = "".join(f'<point x="{x}" y="{y}" type="line"/>' for x, y in zip(xs, ["0", "0", "500", "500"], strict=True))
    (ufo / "glyphs" / "g.glif").write_text(
        f'<?xml version="1.0"?><glyph name="g" format="2"><advance width="600"/><unicode hex="0067"/>'
        f"<outline><contour>{pts}</contour></outline></glyph>"
    )
    return ufo


KINDS = tuple(_SVG_KINDS) + tuple(_FONT_KINDS) + ("ufo-numbers",)


def make_input(seed: int, index: int, folder: Path, base: bytes) -> tuple[str, str]:
    """Input ``index`` of run ``seed`` written into ``folder``: ``(kind, SPEC)``."""
    import random

    r = random.Random(seed * 1_000_003 + index)
    kind = KINDS[(index + seed) % len(KINDS)]
    folder.mkdir(parents=True, exist_ok=True)
    if kind in _SVG_KINDS:
        body = _SVG_KINDS[kind](r)
        f = folder / f"{kind}.svg"
        f.write_bytes(body if isinstance(body, bytes) else body.encode())
        return kind, f"g={f}"
    if kind in _FONT_KINDS:
        f = folder / f"{kind}.ttf"
        f.write_bytes(_FONT_KINDS[kind](r, base))
        return kind, f"{f}:{r.choice(['g', 'Rg', 'a'])}"
    return kind, f"{_ufo_numbers(r, folder)}:g"


def _issue_drawings():
    import random

    r = random.Random(25)

    def scribble(n):
        return _svg(_path([(r.uniform(100, 600), r.uniform(100, 900)) for _ in range(n)]))

    dots = _svg(
        "".join(
            f'<rect x="{r.uniform(100, 600):.1f}" y="{r.uniform(100, 900):.1f}" width="6" height="6"/>'
            for _ in range(3000)
        )
    )
    return (("scribble-5000.svg", scribble(5000)), ("scribble-1500.svg", scribble(1500)), ("dots-3000.svg", dots))


#: The three drawings of issue 25: a g of 5,000 and of 1,500 crossing segments, and one of 3,000 squares.
ISSUE_DRAWINGS = _issue_drawings()


# -- running them ------------------------------------------------------------------------------

TIME_LIMIT = 20.0  # seconds: a run past it counts (and is stopped)


#: Seconds the base session may take to make (a cold template cache converts the templates first).
BASE_TIME_LIMIT = 600.0


def _cli(args: list[str], timeout: float = TIME_LIMIT) -> tuple[int | None, str, float]:
    """``fontsession ARGS`` in a process of its own: (status or None past ``timeout``, stderr, seconds)."""
    import os
    import subprocess
    import sys
    import time

    env = dict(os.environ)
    env.pop("FONTSESSION_DEBUG", None)
    t0 = time.perf_counter()
    try:
        p = subprocess.run(
            [sys.executable, "-m", "fontsession.cli", *args],
            capture_output=True,
            text=True,
            timeout=timeout,
            env=env,
            stdin=subprocess.DEVNULL,
        )
    except subprocess.TimeoutExpired as exc:
        err = exc.stderr.decode(errors="replace") if isinstance(exc.stderr, bytes) else (exc.stderr or "")
        return None, err, time.perf_counter() - t0
    return p.returncode, p.stderr, time.perf_counter() - t0


def _dump(path: Path) -> str:
    """A session file's content, table by table (what a failed command must leave alone)."""
    import sqlite3

    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        return "\n".join(db.iterdump())
    finally:
        db.close()


def _verdicts(status, err: str, seconds: float) -> list[str]:
    out = []
    if "Traceback" in err or "internal error" in err:
        out.append("traceback")
    if status is None:
        out.append("past 20 s")  # (or the time limit the run was given)
    elif status not in (0, 1):
        out.append("bad status")
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    if status == 1 and (len(lines) > 3 or not lines):
        out.append("unclear error")
    return out


def run(
    n: int,
    seed: int = 0,
    jobs: int = 2,
    cache=None,
    work: Path | None = None,
    progress=None,
    time_limit: float = TIME_LIMIT,
) -> dict:
    """Make ``n`` inputs and run each through ``generate`` or ``add`` (every other one) in a process of
    its own; count what should never happen.  Returns the report (see :func:`print_report`).
    ``time_limit``: a run past it is stopped and counted (20 s; a test on a loaded machine may allow more)."""
    import shutil
    import tempfile
    import time
    from concurrent.futures import ThreadPoolExecutor

    t0 = time.perf_counter()
    own = work is None
    work = Path(tempfile.mkdtemp(prefix="fontsession-fuzz-")) if own else Path(work)
    extra = ["--cache", str(cache)] if cache else []
    try:
        base = _base_ttf()
        base_font = work / "base.ttf"
        base_font.write_bytes(base)
        base_session = work / "base.fontsession"
        # the base session is not measured: on a cold template cache its first add converts the
        # templates (20-60 s on two cores), which is no runaway
        status, err, _ = _cli(["new", str(base_session), *extra], timeout=BASE_TIME_LIMIT)
        if status == 0:
            status, err, _ = _cli(["add", str(base_session), f"{base_font}:R", *extra], timeout=BASE_TIME_LIMIT)
        if status != 0:
            from ..errors import FontsessionError

            last = (err.strip().splitlines() or ["timed out"])[-1]
            raise FontsessionError(f"bench fuzz: cannot make the base session: {last[:200]}")

        def one(i: int) -> dict:
            folder = work / f"{i:05d}"
            kind, spec = make_input(seed, i, folder, base)
            if i % 2:
                session = folder / "s.fontsession"
                shutil.copy(base_session, session)
                before = _dump(session)
                status, err, sec = _cli(["add", str(session), spec], time_limit)
                changed = status != 0 and _dump(session) != before
                command = "add"
            else:
                status, err, sec = _cli(
                    ["generate", "-o", str(folder / "out.otf"), "--example", spec, *extra], time_limit
                )
                changed, command = False, "generate"
            bad = _verdicts(status, err, sec) + (["session changed"] if changed else [])
            shutil.rmtree(folder, ignore_errors=True)
            rec = {
                "index": i,
                "kind": kind,
                "command": command,
                "status": status,
                "seconds": round(sec, 2),
                "bad": bad,
                "error": err.strip().splitlines()[-1][:300] if err.strip() else "",
            }
            if progress is not None:
                progress(rec)
            return rec

        drawings = []
        for name, body in ISSUE_DRAWINGS:
            f = work / name
            f.write_text(body)
            status, err, sec = _cli(["generate", "-o", str(work / "out.otf"), "--example", f"g={f}", *extra])
            drawings.append(
                {
                    "drawing": name,
                    "status": status,
                    "seconds": round(sec, 2),
                    "lines": len(err.strip().splitlines()),
                    "error": err.strip()[:300],
                }
            )
        with ThreadPoolExecutor(max(1, jobs)) as pool:
            runs = list(pool.map(one, range(n)))
    finally:
        if own:
            shutil.rmtree(work, ignore_errors=True)
    counts = {
        k: sum(k in r["bad"] for r in runs)
        for k in ("traceback", "past 20 s", "bad status", "unclear error", "session changed")
    }
    by_kind: dict[str, dict] = {}
    for r in runs:
        k = by_kind.setdefault(r["kind"], {"runs": 0, "ok": 0, "max_seconds": 0.0})
        k["runs"] += 1
        k["ok"] += r["status"] == 0
        k["max_seconds"] = max(k["max_seconds"], r["seconds"])
    return {
        "n": n,
        "seed": seed,
        "counts": counts,
        "statuses": {str(s): sum(r["status"] == s for r in runs) for s in sorted({r["status"] for r in runs}, key=str)},
        "max_seconds": max((r["seconds"] for r in runs), default=0.0),
        "kinds": by_kind,
        "bad": [r for r in runs if r["bad"]],
        "drawings": drawings,
        "seconds": round(time.perf_counter() - t0, 1),
    }


def print_report(rep: dict) -> None:
    c = rep["counts"]
    print(
        f"fuzz: {rep['n']} inputs (seed {rep['seed']}) in {rep['seconds']:.0f} s; "
        f"{c['traceback']} tracebacks, {c['past 20 s']} runs past 20 s, {c['bad status']} other exit statuses, "
        f"{c['unclear error']} unclear errors, {c['session changed']} sessions changed by a failed add; "
        f"slowest {rep['max_seconds']:.1f} s"
    )
    for d in rep["drawings"]:
        print(f"  issue drawing {d['drawing']}: {d['seconds']:.1f} s, status {d['status']}: {d['error']}")
    for kind, k in sorted(rep["kinds"].items()):
        print(
            f"  {kind:16s} {k['runs']:5d} runs, {k['ok']:4d} made a font or revision, slowest {k['max_seconds']:.1f} s"
        )
    for r in rep["bad"][:20]:
        print(f"  BAD #{r['index']} {r['kind']} ({r['command']}): {', '.join(r['bad'])}: {r['error']}")
