"""The benchmark (DESIGN.md §6): quality, consistency and speed, plus a specimen sheet.

    fontsession bench quality      [--limit N] [--solver fast|paper|both] [--paper-time S] [--json]
    fontsession bench consistency  [--limit N] [--solver ...] [--json]
    fontsession bench speed        [--limit N] [--solver ...] [--paper-time S] [--json]
    fontsession bench sheet -o OUT.png
    fontsession bench session      [--json]   (bench/session.py)

All take ``--templates DIR`` and ``--cache FILE`` like the rest of the CLI and
use the same template cache (the first run on a fresh cache converts the
templates: about 40–60 s on 2 cores).

How shapes are compared is in :mod:`fontsession.bench.common`; each measure is a module
named for it, and :mod:`fontsession.bench.command` is ``fontsession bench``'s arguments and
dispatch.

* ``quality`` — leave one template out; give the program its "A" (and, as a
  second run, its "A", "K", "M", "g"), generate, and score every other letter
  A–Z a–z against the held-out font's own.  Baselines from the template
  fonts alone: *nearest* (the other template whose example letters best
  match the held-out one's, used as is for every letter) and *oracle* (the
  other template with the best mean over the scored letters, chosen with
  hindsight).
* ``consistency`` (paper §6.3) — for five held-out templates, generate from
  A, M, F and K alone; the mean pairwise IoU of the four fonts over all other
  letters (1.0 = the same font whichever letter was given).
* ``speed`` — per-stage seconds of both solvers side by side, their
  penalties (the fast solver must not end higher than the paper's search),
  and one end-to-end run.
* ``sheet`` — generated alphabets from "A" and from "AKMg" above the true
  font's alphabet, for four held-out templates.

Run times measured on the 2-core development machine, warm cache (while
other work shared the cores, load ≈ 2.5–3.5): ``quality`` (fast, 36
templates × 2 example sets = 72 generations, ≈ 1 s each, plus ≈ 15 s to
rasterise every template's real letters) ≈ 1 min 40 s; ``quality --solver
both`` adds ≈ 12.4 s per generation at the default 10 s paper limit (≈ 15 min
more; ``--paper-time 1`` ≈ 1.5 s each, ≈ 2 min more); ``consistency`` (fast,
5 templates × 4 letters) ≈ 25 s; ``speed`` (3 templates × 2 example sets ×
both solvers, default paper limit) ≈ 1 min 40 s; ``sheet`` ≈ 17 s.

``--json`` prints exactly one JSON object on stdout; progress goes to stderr.
"""
