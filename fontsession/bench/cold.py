"""``fontsession bench cold``: the first run's cost — ``fontsession templates check`` with an
empty template cache, which converts the whole bundled database — for this code and, with
``--baseline DIR``, for the code of another checkout, run alternately in the same bench.

Each run is a new process (as a new user's first command is) with a cache file of its own
that is deleted afterwards.  Wall seconds and CPU seconds (the process and its pool workers)
are measured; on a machine other work shares, wall time says more about the others than about
the code, so the bench also prints CPU seconds / cores — what the run would take on that many
idle cores if they were kept busy from the first glyph to the last — and judges the target on
wall time only when the machine was idle (load average below :data:`IDLE_LOAD`) throughout.
"""

from __future__ import annotations

import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: Issue 20's target: the bundled templates convert in at most this many seconds on two idle cores.
TARGET_SECONDS = 10.0
#: The cores the target speaks of.
CORES = 2
#: A one-minute load average below this, before and after a run, counts as an idle machine.
IDLE_LOAD = 0.5
DEFAULT_REPEATS = 3


def one_run(code: str | None, jobs: int | None = None) -> dict:
    """One ``templates check`` with an empty cache, in a new process; ``code``: a checkout whose
    ``fontsession`` package is imported instead of this one (``PYTHONPATH``)."""
    tmp = Path(tempfile.mkdtemp(prefix="fontsession-cold-"))
    env = dict(os.environ, FONTSESSION_CACHE=str(tmp / "templates.sqlite"))
    if code:
        env["PYTHONPATH"] = os.pathsep.join([str(Path(code).resolve()), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    cmd = [sys.executable, "-m", "fontsession.cli", "templates", "check", "--json"]
    if jobs:
        cmd += ["--jobs", str(jobs)]
    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    try:
        # in the code's own folder: ``python -m`` puts the working folder before PYTHONPATH
        root = Path(code).resolve() if code else Path(__file__).resolve().parents[2]
        proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=str(root))
        # wait4 gives the child's resource use, its pool workers included (it waits for them)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        out, err = proc.stdout.read(), proc.stderr.read()
        proc.stdout.close()
        proc.stderr.close()
        proc.returncode = os.waitstatus_to_exitcode(status)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    rep = {
        "wall": round(wall, 2),
        "cpu": round(usage.ru_utime + usage.ru_stime, 2),
        "load": [round(load0, 2), round(os.getloadavg()[0], 2)],
        "returncode": proc.returncode,
    }
    if proc.returncode:
        rep["stderr"] = err.decode(errors="replace").strip()[-500:]
    else:
        import json

        got = json.loads(out)
        rep["converted"] = got.get("computed")
    return rep


def _summary(runs: list[dict]) -> dict:
    walls = [r["wall"] for r in runs]
    cpus = [r["cpu"] for r in runs]
    idle = [r["wall"] for r in runs if max(r["load"]) < IDLE_LOAD]
    return {
        "wall_min": min(walls),
        "wall_median": round(statistics.median(walls), 2),
        "cpu_min": min(cpus),
        "cpu_median": round(statistics.median(cpus), 2),
        "idle_cores_estimate": round(min(cpus) / CORES, 2),
        "idle_wall_min": min(idle) if idle else None,
        "converted": runs[0].get("converted"),
        "failed": [r for r in runs if r["returncode"]],
    }


def run_cold(baseline: str | None = None, repeats: int = DEFAULT_REPEATS, jobs: int | None = None) -> dict:
    """``repeats`` cold conversions of each code, alternately (baseline first)."""
    codes = {"today": baseline, "new": None} if baseline else {"new": None}
    runs: dict[str, list[dict]] = {name: [] for name in codes}
    for _ in range(repeats):
        for name, code in codes.items():
            runs[name].append(one_run(code, jobs))
    rep = {"repeats": repeats, "cores": CORES, "target_seconds": TARGET_SECONDS, "runs": runs}
    rep["summary"] = {name: _summary(rs) for name, rs in runs.items()}
    new = rep["summary"]["new"]
    # Idle throughout a run: its wall time is the measure; else CPU / cores estimates it.
    seconds = new["idle_wall_min"] if new["idle_wall_min"] is not None else new["idle_cores_estimate"]
    rep["target"] = {
        "seconds": seconds,
        "how": "wall (idle machine)" if new["idle_wall_min"] is not None else f"CPU seconds / {CORES} (machine loaded)",
        "met": bool(not new["failed"] and seconds <= TARGET_SECONDS),
    }
    return rep


def print_cold(rep: dict) -> None:
    print(f"cold conversion (fontsession templates check, empty cache), {rep['repeats']} runs per code, alternately")
    print(f"{'':8} {'wall min':>9} {'median':>8} {'CPU min':>9} {'median':>8} {f'CPU/{CORES}':>7}  conversions")
    for name, s in rep["summary"].items():
        print(
            f"{name:8} {s['wall_min']:9.1f} {s['wall_median']:8.1f} {s['cpu_min']:9.1f} {s['cpu_median']:8.1f} "
            f"{s['idle_cores_estimate']:7.1f}  {s['converted']}"
        )
        for r in s["failed"]:
            print(f"  FAILED (exit {r['returncode']}): {r.get('stderr', '')}")
    loads = [x for rs in rep["runs"].values() for r in rs for x in r["load"]]
    print(f"load average during the runs: {min(loads):.1f}–{max(loads):.1f} (1 min)")
    t = rep["target"]
    verdict = "met" if t["met"] else "NOT met"
    print(
        f"target: cold conversion ≤ {rep['target_seconds']:g} s on {CORES} idle cores: {t['seconds']:.1f} s ({t['how']}) — {verdict}"
    )


def run(args) -> int:
    from ..errors import SpecError

    repeats = DEFAULT_REPEATS if args.repeats is None else args.repeats
    if repeats < 1:
        raise SpecError("--repeats must be at least 1")
    if args.baseline and not (Path(args.baseline) / "fontsession").is_dir():
        raise SpecError(f"--baseline {args.baseline}: no fontsession package there")
    rep = run_cold(args.baseline, repeats, getattr(args, "jobs", None))
    if args.json:
        import json

        print(json.dumps(rep))
    else:
        print_cold(rep)
    return 0 if all(not s["failed"] for s in rep["summary"].values()) else 1
