"""The template database: every template glyph converted once, then cached.

This is where the engine's pure conversion (:mod:`fontsession.engine.conversion.templates`)
meets the SQLite cache.  Missing conversions are computed in worker processes
(one per core), written to the cache in one transaction, and never computed
again until the converter or that character's skeleton model changes.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
import json
from dataclasses import dataclass, field
from pathlib import Path

from ..engine.glyphs.catalog import TemplateFont, load_catalog
from ..engine.conversion.convert import GlyphModel
from ..engine.conversion.convert import CONVERTER_VERSION
from ..engine.glyphs.outline import file_sha256, open_font
from ..engine.conversion.templates import OUTPUT_CHARSET, convert_font, model_version, modelled_chars, models
from ..engine.glyphs.font_facts import FACTS_VERSION, borrowed_chars, borrowed_outlines, read_font_facts
from .cache import CacheKey, TemplateCache

Progress = Callable[[int, int], None]


@dataclass
class TemplateGlyphs:
    """All conversions of the database: (template id, char) -> one model per variant."""

    fonts: list[TemplateFont]
    glyphs: dict[tuple[str, str], list[GlyphModel]]
    computed: int          # conversions computed in this call (not from the cache)
    seconds: float
    metrics: dict[str, tuple[float, float, float, float]] = field(default_factory=dict)
    """template id -> (ascender, descender, x-height, cap height), in cap-height units."""
    facts: dict[str, dict] = field(default_factory=dict)
    """template id -> kerning, mark placement and style classes (engine.glyphs.font_facts)."""


def _workers() -> int:
    return max(1, min(os.cpu_count() or 1, 8))


def load_template_glyphs(
    templates: Path | None = None,
    cache: TemplateCache | None = None,
    chars: str | None = None,
    progress: Progress | None = None,
    jobs: int | None = None,
) -> TemplateGlyphs:
    """Load (converting what the cache lacks) every template × char × variant;
    ``chars`` defaults to every character of the output set with a skeleton
    model (letters, digits, punctuation, accents)."""
    t0 = time.perf_counter()
    fonts = load_catalog(templates)
    table = models()
    if chars is None:
        chars = modelled_chars()
    shas = {f.id: file_sha256(f.path) for f in fonts}
    versions = {(ch, m.variant): model_version(m) for ch in chars for m in table.get(ch, ())}
    keys: dict[tuple[str, str, str], CacheKey] = {}
    for f in fonts:
        for (ch, variant), version in versions.items():
            keys[(f.id, ch, variant)] = CacheKey(shas[f.id], ch, variant, version)
    own_cache = cache is None
    if own_cache:
        cache = TemplateCache()
    try:
        hits = cache.get_many(keys.values())
        glyphs: dict[tuple[str, str], list[GlyphModel]] = {}
        missing: dict[str, str] = {}
        for (fid, ch, var), key in keys.items():
            got = hits.get(key)
            if got is None:
                if ch not in missing.get(fid, ""):
                    missing[fid] = missing.get(fid, "") + ch
                continue
            glyphs.setdefault((fid, ch), []).append(GlyphModel.from_bytes(got[0]))
        # Redo every variant of a char with any variant missing: simple, and rare.
        for fid, chs in missing.items():
            for ch in chs:
                glyphs.pop((fid, ch), None)
        computed = 0
        if missing:
            by_id = {f.id: f for f in fonts}
            # Chunks of a few chars keep both cores busy to the end.
            jobs_list = []
            for fid, chs in missing.items():
                for i in range(0, len(chs), 8):
                    jobs_list.append((fid, chs[i:i + 8]))
            total = sum(len(c) for _, c in jobs_list)
            done = 0
            n_workers = jobs or _workers()
            results = []
            if n_workers == 1:
                for fid, chs in jobs_list:
                    results.append((fid, convert_font(str(by_id[fid].path), chs)))
                    done += len(chs)
                    if progress:
                        progress(done, total)
            else:
                with ProcessPoolExecutor(n_workers) as pool:
                    futs = {pool.submit(convert_font, str(by_id[fid].path), chs): (fid, chs)
                            for fid, chs in jobs_list}
                    for fut in as_completed(futs):
                        fid, chs = futs[fut]
                        results.append((fid, fut.result()))
                        done += len(chs)
                        if progress:
                            progress(done, total)
            items = []
            for fid, per_char in results:
                for ch, gms in per_char:
                    glyphs[(fid, ch)] = gms
                    for gm in gms:
                        key = keys[(fid, ch, gm.variant)]
                        items.append((key, gm.to_bytes(), {"compatible": gm.compatible}))
                        computed += 1
            cache.put_many(items)
        metrics = _font_metrics(fonts, shas, cache)
        facts = _font_facts(fonts, shas, cache)
        if missing:
            cache.prune({k.converter for k in keys.values()} | {_METRICS_VERSION, FACTS_VERSION})
    finally:
        if own_cache:
            cache.close()
    return TemplateGlyphs(fonts, glyphs, computed, time.perf_counter() - t0, metrics, facts)


_METRICS_VERSION = f"metrics-{CONVERTER_VERSION}"


def _font_metrics(fonts, shas, cache) -> dict[str, tuple[float, float, float, float]]:
    """Vertical metrics of every template in cap units, cached beside the glyphs."""
    keys = {f.id: CacheKey(shas[f.id], "", "font-metrics", _METRICS_VERSION) for f in fonts}
    hits = cache.get_many(keys.values())
    out, new = {}, []
    for f in fonts:
        got = hits.get(keys[f.id])
        if got is not None:
            out[f.id] = tuple(json.loads(got[0]))
            continue
        src = open_font(f.path)
        cap = src.cap_height
        m = (src.ascender / cap, src.descender / cap, src.x_height / cap, 1.0)
        out[f.id] = m
        new.append((keys[f.id], json.dumps(m).encode(), {}))
    if new:
        cache.put_many(new)
    return out


def _font_facts(fonts, shas, cache) -> dict[str, dict]:
    """Kerning, mark placement and style classes of every template, read
    once (about 0.1 s a font) and cached beside the glyphs."""
    keys = {f.id: CacheKey(shas[f.id], "", "font-facts", FACTS_VERSION) for f in fonts}
    hits = cache.get_many(keys.values())
    out, new = {}, []
    for f in fonts:
        got = hits.get(keys[f.id])
        if got is not None:
            out[f.id] = json.loads(got[0])
            continue
        try:
            src = open_font(f.path)
            facts = read_font_facts(f.path, OUTPUT_CHARSET, src.cap_height)
            facts["outlines"] = borrowed_outlines(src, borrowed_chars(OUTPUT_CHARSET, models()))
        except Exception:  # a template without readable extras still blends its glyphs
            facts = {}
        out[f.id] = facts
        new.append((keys[f.id], json.dumps(facts).encode(), {}))
    if new:
        cache.put_many(new)
    return out


def stderr_progress(label: str = "converting templates") -> Progress:
    """A one-line progress display on stderr (only when it is a terminal)."""
    tty = sys.stderr.isatty()
    last = [0.0]

    def report(done: int, total: int) -> None:
        now = time.perf_counter()
        if done < total and now - last[0] < 0.2:
            return
        last[0] = now
        if tty:
            sys.stderr.write(f"\r{label}: {done}/{total} glyphs")
            if done >= total:
                sys.stderr.write("\n")
            sys.stderr.flush()
        elif done >= total or done == 0:
            sys.stderr.write(f"{label}: {done}/{total} glyphs\n")

    return report
