"""``fontsession bench session``: how fast a session is, as the terminal app uses it (issue 7).

In-process with a warm template cache (the first run converts the templates):

* **open** a session of 10 key characters and 50 revisions: the file, the
  template database from the cache, and the rows of the current key
  characters (:meth:`Session.prepare`) — everything the first change needs;
* **add** one key character to sessions holding 1, 5 and 10 key characters,
  every stage printed, beside the same add estimated **from scratch**
  (every key character converted again, every row rebuilt, as
  ``fontsession generate`` does);
* the command line end to end: ``fontsession add`` in a new process;
* the **file size** after 50 revisions.

The sessions are built in a temporary folder from bundled fonts.  Wall
seconds are printed with the CPU seconds beside them: on a shared machine
the second says what the code costs, the first what the user waited.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: Ten key characters, from two fonts, so that the blend is a real one.
KEY_CHARS = [
    ("pt-serif-latin-400-normal", "R"),
    ("bitter-latin-400-normal", "g"),
    ("pt-serif-latin-400-normal", "a"),
    ("bitter-latin-400-normal", "K"),
    ("pt-serif-latin-400-normal", "e"),
    ("bitter-latin-400-normal", "M"),
    ("pt-serif-latin-400-normal", "n"),
    ("bitter-latin-400-normal", "o"),
    ("pt-serif-latin-400-normal", "S"),
    ("bitter-latin-400-normal", "t"),
]
ADDED = ("pt-serif-latin-400-normal", "h")
REVISIONS = 50
TARGETS = {"open": 0.5, "add_total": 0.3, "add_estimate": 0.05, "cli_add": 1.5, "size_mb": 5.0}


def _spec(font_id: str, char: str) -> str:
    from ..engine.glyphs.catalog import templates_dir

    return f"{templates_dir() / 'fonts' / (font_id + '.woff2')}:{char}"


def log_line(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def build(path: Path, cache=None) -> None:
    """A session of 10 key characters (one revision each) and 50 revisions in all."""
    from ..session import Session

    with Session.create(path, cache=cache, force=True) as s:
        for fid, ch in KEY_CHARS:
            s.add([_spec(fid, ch)])
        k = 0
        while len(s.revisions()) < REVISIONS:
            ch = KEY_CHARS[k % len(KEY_CHARS)][1]
            s.transform(ch, slant=1.0 if k % 2 == 0 else -1.0)
            k += 1


def _stages(seconds: dict) -> dict:
    keys = ("read", "convert", "rows", "style_match", "skeleton_match", "generate", "snapshot", "store", "total")
    return {k: round(float(seconds.get(k, 0.0)), 4) for k in keys}


def run(cache=None) -> dict:
    from .. import pipeline
    from ..session import Session

    report: dict = {"targets": TARGETS}
    with tempfile.TemporaryDirectory(prefix="fontsession-bench-") as tmp:
        tmp = Path(tmp)
        base = tmp / "ten.fontsession"
        t0 = time.perf_counter()
        build(base, cache)
        log_line(
            f"built a {len(KEY_CHARS)}-key-character, {REVISIONS}-revision session in {time.perf_counter() - t0:.1f} s"
        )
        report["size_mb"] = round(base.stat().st_size / 1e6, 3)

        # -- open (warm cache) --
        Session.open(base, cache=cache).close()  # warm the OS file cache as a user's second open would
        t0, c0 = time.perf_counter(), time.process_time()
        s = Session.open(base, cache=cache)
        t1 = time.perf_counter()
        _ = s.templates
        t2 = time.perf_counter()
        s.prepare()
        kcs = s.key_chars()
        glyphs = s.glyphs()
        t3, c3 = time.perf_counter(), time.process_time()
        s.close()
        report["open"] = {
            "cpu": round(c3 - c0, 4),
            "file": round(t1 - t0, 4),
            "templates": round(t2 - t1, 4),
            "rows_and_current_revision": round(t3 - t2, 4),
            "total": round(t3 - t0, 4),
            "key_chars": len(kcs),
            "glyphs": len(glyphs),
        }

        # -- add one key char to sessions of 1, 5, 10 --
        adds = []
        for n in (1, 5, 10):
            copy = tmp / f"n{n}.fontsession"
            shutil.copyfile(base, copy)
            with Session.open(copy, cache=cache) as s:
                with s.file.write():
                    s.file.move(n, "checkout")  # revision n holds the first n key characters
                s.prepare()
                c0 = time.process_time()
                rev = s.add([_spec(*ADDED)])
                incremental = dict(_stages(rev.seconds), cpu=round(time.process_time() - c0, 4))
                # the same add from scratch: every key character converted, every row rebuilt
                specs = [_spec(*kc) for kc in KEY_CHARS[:n]] + [_spec(*ADDED)]
                t0, c0 = time.perf_counter(), time.process_time()
                examples = [ex for sp in specs for ex in pipeline.parse_spec(sp)]
                t1 = time.perf_counter()
                gen = pipeline.generate(examples, s.templates, s.solver)
                t2 = time.perf_counter()
                from ..store import snapshot

                snapshot.encode(pipeline.font_spec(gen))
                t3, c3 = time.perf_counter(), time.process_time()
                scratch = {
                    "cpu": c3 - c0,
                    "read": t1 - t0,
                    "convert": gen.seconds["convert"],
                    "style_match": gen.seconds["style_match"],
                    "skeleton_match": gen.seconds["skeleton_match"],
                    "generate": gen.seconds["generate"],
                    "snapshot": t3 - t2,
                    "total": t3 - t0,
                }
                same = all(
                    abs(rev.skin_weights.get(t, 0.0) - float(w)) < 1e-6
                    for t, w in zip(s.templates.set.ids, gen.estimate.skin_weights)
                )
                adds.append(
                    {
                        "key_chars_before": n,
                        "incremental": incremental,
                        "from_scratch": {k: round(v, 4) for k, v in scratch.items()},
                        "estimate_incremental": round(
                            incremental["rows"] + incremental["style_match"] + incremental["skeleton_match"], 4
                        ),
                        "estimate_from_scratch": round(
                            scratch["convert"] + scratch["style_match"] + scratch["skeleton_match"], 4
                        ),
                        "same_weights": same,
                    }
                )
        report["add"] = adds

        # -- the CLI, a new process --
        copy = tmp / "cli.fontsession"
        shutil.copyfile(base, copy)
        env = dict(os.environ)
        if cache is not None:
            env["FONTSESSION_CACHE"] = str(cache)
        cmd = [sys.executable, "-m", "fontsession.cli", "add", str(copy), _spec("bitter-latin-400-normal", "h")]
        subprocess.run(cmd, capture_output=True, env=env)  # once to warm the OS caches
        t0 = time.perf_counter()
        r0 = os.times()
        out = subprocess.run(cmd, capture_output=True, text=True, env=env)
        r1 = os.times()
        report["cli_add"] = round(time.perf_counter() - t0, 3)
        report["cli_add_cpu"] = round(
            (r1.children_user - r0.children_user) + (r1.children_system - r0.children_system), 3
        )
        report["cli_add_ok"] = out.returncode == 0
    return report


def print_report(rep: dict) -> None:
    o = rep["open"]
    print(
        f"open a {o['key_chars']}-key-character, {REVISIONS}-revision session: {o['total']:.3f} s "
        f"(cpu {o['cpu']:.3f}) "
        f"(file {o['file']:.3f}, templates {o['templates']:.3f}, rows + current revision "
        f"{o['rows_and_current_revision']:.3f}); target ≤ {TARGETS['open']} s"
    )
    stages = ("read", "convert", "rows", "style_match", "skeleton_match", "generate", "snapshot", "store")
    print("add one key character (s):  " + "  ".join(f"{k:>8}" for k in (*stages, "total", "cpu")))
    for a in rep["add"]:
        for how in ("incremental", "from_scratch"):
            row = a[how]
            print(
                f"  {a['key_chars_before']:>2} → {a['key_chars_before'] + 1:<2} {how:<12}  "
                + "  ".join(f"{row.get(k, 0.0):8.3f}" if k in row else f"{'':>8}" for k in (*stages, "total", "cpu"))
            )
        print(
            f"          re-estimation {a['estimate_incremental']:.3f} s incremental vs "
            f"{a['estimate_from_scratch']:.3f} s from scratch; same weights: {a['same_weights']}"
        )
    print(f"  targets: add total ≤ {TARGETS['add_total']} s, re-estimation ≤ {TARGETS['add_estimate']} s")
    print(
        f"fontsession add (new process, end to end): {rep['cli_add']:.2f} s (cpu {rep['cli_add_cpu']:.2f}) "
        f"({'ok' if rep['cli_add_ok'] else 'FAILED'}); target ≤ {TARGETS['cli_add']} s"
    )
    print(f"session file after {REVISIONS} revisions: {rep['size_mb']:.2f} MB; target ≤ {TARGETS['size_mb']} MB")
