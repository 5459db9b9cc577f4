"""The template database: every template glyph converted once, then cached.

This is where the engine's pure conversion (:mod:`fontsession.engine.conversion.templates`)
meets the SQLite cache.  Missing conversions are computed in worker processes
(one per core), written to the cache in one transaction, and never computed
again until the converter or that character's skeleton model changes.  Each
font's vertical metrics and facts (kerning, marks, borrowed outlines) are
cached the same way, read by a job of the same pool.
"""

from __future__ import annotations

import hashlib
import json
import os
import sqlite3
import sys
import threading
import time
import weakref
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..engine.conversion.convert import CONVERTER_VERSION, GlyphModel
from ..engine.conversion.templates import EXTENDED, convert_font, font_extras, model_version, modelled_chars, models
from ..engine.glyphs.catalog import TemplateFont, load_catalog
from ..engine.glyphs.font_facts import FACTS_VERSION
from ..engine.glyphs.outline import file_sha256
from ..errors import StoreError
from . import packed
from .cache import CacheKey, TemplateCache

Progress = Callable[[int, int], None]


@dataclass
class TemplateGlyphs:
    """All conversions of the database: (template id, char) -> one model per variant."""

    fonts: list[TemplateFont]
    glyphs: dict[tuple[str, str], list[GlyphModel]]
    computed: int  # conversions computed in this call (not from the cache)
    seconds: float
    metrics: dict[str, tuple[float, float, float, float]] = field(default_factory=dict)
    """template id -> (ascender, descender, x-height, cap height), in cap-height units."""
    facts: Mapping[str, dict] = field(default_factory=dict)
    """template id -> kerning, mark placement and style classes (engine.glyphs.font_facts)."""


def _workers() -> int:
    return max(1, min(os.cpu_count() or 1, 8))


def load_template_glyphs(
    templates: Path | None = None,
    cache: TemplateCache | None = None,
    chars: str | None = None,
    progress: Progress | None = None,
    jobs: int | None = None,
    *,
    fonts: list[TemplateFont] | None = None,
) -> TemplateGlyphs:
    """Load (converting what the cache lacks) every template × char × variant;
    ``chars`` defaults to every character of the output set with a skeleton
    model (letters, digits, punctuation, accents).

    Each template's metrics and facts are cached beside its glyphs; what the
    cache lacks of them is read by one more worker job per font
    (:func:`font_extras`), submitted to the same pool as the conversions.

    ``fonts``: these fonts instead of the catalog's templates (a family's
    companions, converted only when a family is asked for, into the same
    cache); such a load never prunes the cache, whose other rows (the
    templates' stack facts) belong to the whole database."""
    t0 = time.perf_counter()
    partial = fonts is not None
    fonts = load_catalog(templates) if fonts is None else list(fonts)
    table = models()
    if chars is None:
        chars = modelled_chars()
    shas = {f.id: file_sha256(f.path) for f in fonts}
    all_shas = _with_subsets(fonts, shas)
    versions = {(ch, m.variant): model_version(m) for ch in chars for m in table.get(ch, ())}
    keys: dict[tuple[str, str, str], CacheKey] = {}
    for f in fonts:
        for (ch, variant), version in versions.items():
            # a char a latin subset lacks comes from the font's other files: keyed by them all
            sha = all_shas[f.id] if ch in EXTENDED else shas[f.id]
            keys[(f.id, ch, variant)] = CacheKey(sha, ch, variant, version)
    own_cache = cache is None
    if own_cache:
        cache = TemplateCache()
    try:
        hits = cache.get_many(keys.values())
        glyphs: dict[tuple[str, str], list[GlyphModel]] = {}
        missing: dict[str, str] = {}
        for (fid, ch, _var), key in keys.items():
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
        metrics, facts, extra_keys = _cached_extras(fonts, shas, cache, all_shas)
        n_workers = jobs or _workers()
        jobs_list = _plan(fonts, {f.id for f in fonts if f.id not in metrics or f.id not in facts}, missing, n_workers)
        computed = 0
        if jobs_list:
            by_id = {f.id: f for f in fonts}
            results = []
            new_extras = []
            for (fid, chs), result in _run(jobs_list, by_id, n_workers, progress):
                if chs is None:
                    new_extras.append((fid, result))
                    continue
                results.append((fid, result))
            items = []
            for fid, per_char in results:
                for ch, gms in per_char:
                    glyphs[(fid, ch)] = gms
                    for gm in gms:
                        key = keys[(fid, ch, gm.variant)]
                        items.append((key, gm.to_bytes(), {"compatible": gm.compatible}))
                        computed += 1
            for fid, (m, fa) in new_extras:
                metrics_key, facts_key = extra_keys[fid]
                if fid not in metrics:
                    metrics[fid] = m
                    items.append((metrics_key, json.dumps(m).encode(), {}))
                if fid not in facts:
                    facts[fid] = fa
                    items.append((facts_key, json.dumps(fa).encode(), {}))
            cache.put_many(items)
        metrics = {f.id: metrics[f.id] for f in fonts}
        facts = LazyFacts({f.id: facts.undecoded(f.id) for f in fonts})
        if missing and not partial:
            # (stored stack facts go too: the stacks they were computed from have changed)
            cache.prune({k.converter for k in keys.values()} | {_METRICS_VERSION, FACTS_VERSION})
    finally:
        if own_cache:
            cache.close()
    return TemplateGlyphs(fonts, glyphs, computed, time.perf_counter() - t0, metrics, facts)


#: The fonts converted last are split into this many jobs each, so that no
#: worker waits long for the last font of another (see :func:`_plan`).
TAIL_SPLIT = 4


def _plan(fonts, need_extras: set[str], missing: Mapping[str, str], n_workers: int) -> list[tuple[str, str, bool]]:
    """The jobs of a load: ``(font id, chars, with the font's extras)``.

    One job per font, so that each font is decoded once (by one worker), not
    by every worker that gets a batch of its characters — except the last
    ``2 × n_workers`` fonts, whose characters are split into
    :data:`TAIL_SPLIT` jobs each: whole fonts (about a second each) go
    first, smaller jobs last, and every worker stays busy to the end."""
    todo = [f.id for f in fonts if f.id in need_extras or missing.get(f.id)]
    tail = set(todo[len(todo) - 2 * n_workers :]) if n_workers > 1 else set()
    head, rest = [], []
    for fid in todo:
        chs = missing.get(fid, "")
        if fid not in tail or len(chs) < 2 * TAIL_SPLIT:
            head.append((fid, chs, fid in need_extras))
            continue
        step = -(-len(chs) // TAIL_SPLIT)
        for k, i in enumerate(range(0, len(chs), step)):
            rest.append((fid, chs[i : i + step], k == 0 and fid in need_extras))
    return head + rest


def _font_job(path: str, chars: str, extras: bool, done=None, ext: tuple[str, ...] = ()):
    """One job (:func:`_plan`) in a worker: ``(extras or None, conversions)``; ``ext``: the
    font's other subsets, read with its extras (the facts of its Latin Extended-A letters)."""
    got = font_extras(path, ext) if extras else None
    return got, convert_font(path, chars, done, ext) if chars else []


_PROGRESS = None  # a worker's queue of (job, chars done), set by _init_worker


def _init_worker(queue) -> None:
    global _PROGRESS
    _PROGRESS = queue


def _pool_job(index: int, path: str, chars: str, extras: bool, ext: tuple[str, ...] = ()):
    queue = _PROGRESS
    return _font_job(path, chars, extras, None if queue is None else lambda k: queue.put((index, k)), ext)


def _run(jobs_list, by_id, n_workers: int, progress: Progress | None = None):
    """``((font id, chars), result)`` of every job of ``jobs_list`` (:func:`_plan`), as they
    finish: the chars converted by :func:`convert_font`, and (chars None) the font's
    :func:`font_extras` when the job reads them; in a pool of ``n_workers`` processes, or here
    when 1.  ``progress(done, total)`` counts chars, reported by the workers as they go."""
    total = sum(len(chs) for _, chs, _ in jobs_list)
    done_by_job = [0] * len(jobs_list)

    def report(index: int, k: int) -> None:
        if k > done_by_job[index]:
            done_by_job[index] = k
            if progress:
                progress(sum(done_by_job), total)

    def results(index, got):
        fid, chs, _ = jobs_list[index]
        extras, conversions = got
        if extras is not None:
            yield (fid, None), extras
        report(index, len(chs))
        if chs:
            yield (fid, chs), conversions

    if n_workers == 1:
        for index, (fid, chs, extras) in enumerate(jobs_list):
            got = _font_job(
                str(by_id[fid].path), chs, extras, lambda k, index=index: report(index, k), _ext(by_id[fid])
            )
            yield from results(index, got)
        return
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    # A SimpleQueue writes each message to its pipe before put() returns, so a job's messages
    # are all readable by the time its result is: drained first, none is ever late.
    q = multiprocessing.SimpleQueue()
    try:
        with ProcessPoolExecutor(n_workers, initializer=_init_worker, initargs=(q,)) as pool:
            futs = {
                pool.submit(_pool_job, index, str(by_id[fid].path), chs, extras, _ext(by_id[fid])): index
                for index, (fid, chs, extras) in enumerate(jobs_list)
            }
            pending = set(futs)
            while pending:
                finished, pending = wait(pending, timeout=0.1, return_when=FIRST_COMPLETED)
                while not q.empty():
                    report(*q.get())
                for fut in finished:
                    yield from results(futs[fut], fut.result())
    finally:
        q.close()


_METRICS_VERSION = f"metrics-{CONVERTER_VERSION}"


def _ext(font: TemplateFont) -> tuple[str, ...]:
    return tuple(str(p) for p in font.ext_paths)


def _with_subsets(fonts, shas) -> dict[str, str]:
    """template id → the hash of its file and its other subsets (``ext_paths``), or of its file
    alone when it has none: what its facts and its conversions from those subsets are keyed by."""
    out = {}
    for f in fonts:
        out[f.id] = shas[f.id]
        if f.ext_paths:
            h = hashlib.sha256(shas[f.id].encode())
            for p in f.ext_paths:
                h.update(file_sha256(p).encode())
            out[f.id] = h.hexdigest()
    return out


def _cached_extras(fonts, shas, cache, facts_shas=None):
    """``(metrics, facts, keys)``: what the cache holds of every template's
    vertical metrics (ascender, descender, x-height, cap height in cap
    units) and facts (:mod:`~fontsession.engine.glyphs.font_facts`), by
    template id, and the keys both are stored under.

    The facts are keyed by the font's file and its other subsets
    (``facts_shas``, :func:`_with_subsets`: their facts are read with it), the
    metrics by the file."""
    if facts_shas is None:
        facts_shas = _with_subsets(fonts, shas)
    keys = {
        f.id: (
            CacheKey(shas[f.id], "", "font-metrics", _METRICS_VERSION),
            CacheKey(facts_shas[f.id], "", "font-facts", FACTS_VERSION),
        )
        for f in fonts
    }
    hits = cache.get_many(k for pair in keys.values() for k in pair)
    metrics, facts = {}, {}
    for fid, (metrics_key, facts_key) in keys.items():
        if metrics_key in hits:
            metrics[fid] = tuple(json.loads(hits[metrics_key][0]))
        if facts_key in hits:
            facts[fid] = hits[facts_key][0]
    return metrics, LazyFacts(facts), keys


class LazyFacts(Mapping):
    """Template id -> facts, each decoded from its cached JSON when first read.

    A template's facts (kerning above all) are 130 KB of JSON; a font or a
    session snapshot reads those of its weighted templates only, so decoding
    all 41 on every load (a quarter of a second) would be wasted."""

    def __init__(self, raw: dict):
        self._raw = dict(raw)  # id -> bytes (not decoded yet) or the facts

    def __getitem__(self, key):
        value = self._raw[key]
        if isinstance(value, (bytes, bytearray, memoryview)):
            value = self._raw[key] = json.loads(value)
        return value

    def __iter__(self):
        return iter(self._raw)

    def __len__(self):
        return len(self._raw)

    def __contains__(self, key):
        return key in self._raw

    def __setitem__(self, key, value):
        self._raw[key] = value

    def undecoded(self, key):
        """The stored value as it is (bytes until first read)."""
        return self._raw[key]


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


def prime_stack_facts(ts, cache: TemplateCache) -> int:
    """Give every stack of ``ts`` its facts (:mod:`~fontsession.engine.blending.stack_facts`):
    from the cache where it holds them for exactly this stack, else computed here and stored.
    Returns how many stacks were computed.

    They are stored under the stack's content digest, so a changed database never reads
    another's; a load that converts anything prunes every stored fact with the old
    conversions (:meth:`TemplateCache.prune`), and they are computed again."""
    from ..engine.blending import stack_facts

    table = models()
    keys = {}
    for (ch, variant), stack in ts.stacks.items():
        model = next((m for m in table.get(ch, ()) if m.variant == variant), None)
        if model is not None:
            keys[(ch, variant)] = (CacheKey(stack_facts.digest(stack), ch, variant, stack_facts.VERSION), model)
    hits = cache.get_many(key for key, _ in keys.values())
    items = []
    for (ch, variant), (key, model) in keys.items():
        stack = ts.stacks[(ch, variant)]
        got = hits.get(key)
        if got is not None:
            try:
                stack_facts.prime(stack, stack_facts.decode(got[0]))
                continue
            except (ValueError, KeyError, TypeError):
                pass  # unreadable: computed again and replaced below
        items.append((key, stack_facts.encode(stack_facts.compute(stack, model)), {}))
    cache.put_many(items)
    return len(items)


# -- the template set, stored whole ---------------------------------------------------------

#: Bump when what a stored template set holds changes: sets of other formats are never read.
SET_FORMAT = "template-set-1"

_HEAD = "head"


@dataclass
class LoadedSet:
    """What :func:`load_template_set` gives: the database as arrays, and where it came from."""

    fonts: list[TemplateFont]
    set: object  # engine.blending.morph.TemplateSet
    facts: Mapping[str, dict]
    computed: int  # conversions computed (0 when the cache held everything)
    seconds: float
    stored: bool  # read as a stored set (else built from the conversions, then stored)


def set_digest(fonts: list[TemplateFont], shas: dict[str, str]) -> str:
    """SHA-256 of everything a template set is built from: the fonts (content — ``shas``, their
    files' and other subsets', :func:`_with_subsets` — tags, style), the
    skeleton models' file, the characters converted, and the versions and code of the converter,
    the facts and the stacking (:mod:`~fontsession.engine.blending.morph`,
    :mod:`~fontsession.engine.blending.stack_facts`).  Any change gives another digest, so a
    stored set is never read for a database it was not built from."""
    from ..engine.blending import morph, stack_facts
    from ..engine.conversion.skeleton_model import default_path
    from ..engine.conversion.templates import OUTPUT_CHARSET

    h = hashlib.sha256()
    parts = [SET_FORMAT, CONVERTER_VERSION, FACTS_VERSION, _METRICS_VERSION, stack_facts.VERSION, OUTPUT_CHARSET]
    parts += [[f.id, shas[f.id], list(f.tags), f.style] for f in fonts]
    h.update(json.dumps(parts).encode())
    for path in (default_path(), Path(morph.__file__), Path(stack_facts.__file__)):
        try:
            h.update(path.read_bytes())
        except OSError:
            h.update(str(path).encode())  # no source to read (a frozen build): its name stands in
    return h.hexdigest()


def _part(char: str, variant: str) -> str:
    return f"stack\x1f{char}\x1f{variant}"


def encode_set(ts) -> dict[str, bytes]:
    """The parts a template set is stored as: a head (ids, tags, metrics, distances, the stacks'
    names) and one part per stack (its arrays and facts)."""
    head_arrays = {"metrics": ts.metrics}
    if ts.distances is not None:
        head_arrays["distances"] = ts.distances
    if ts.italic is not None:
        head_arrays["italic"] = ts.italic
    meta = {"ids": ts.ids, "tags": [list(t) for t in ts.tags], "stacks": [list(k) for k in ts.stacks]}
    parts = {_HEAD: packed.pack(meta, head_arrays)}
    for (ch, variant), s in ts.stacks.items():
        arrays = {
            "members": s.members,
            "skins": s.skins,
            "skeletons": s.skeletons,
            "advances": s.advances,
            "substitute": s.substitutes(),
        }
        fmeta = {}
        for name, value in s.facts.items():
            if isinstance(value, np.ndarray):
                arrays["fact:" + name] = value
            elif isinstance(value, (int, float, np.floating)):
                fmeta[name] = float(value)
        parts[_part(ch, variant)] = packed.pack({"n": int(s.n_templates), "facts": fmeta}, arrays)
    return parts


def _decode_stack(char: str, variant: str, data: bytes):
    from ..engine.blending.morph import VariantStack

    meta, a = packed.unpack(data)
    facts = {name[5:]: arr for name, arr in a.items() if name.startswith("fact:")}
    facts.update(meta["facts"])
    return VariantStack(
        char,
        variant,
        a["members"],
        a["skins"],
        a["skeletons"],
        a["advances"],
        int(meta["n"]),
        a["substitute"],
        facts,
    )


class LazyStacks(Mapping):
    """(char, variant) -> VariantStack, each read and decoded from its stored part when first
    asked for (``fetch(part)`` gives the part's bytes).

    Decoding is a view of the bytes (no copy); what an estimate reads — the example's
    characters — is read at once, the rest of the alphabet when synthesis reaches it."""

    def __init__(
        self, keys: list[tuple[str, str]], fetch: Callable[[str], bytes], damaged: Callable[[], None] | None = None
    ):
        self._keys = [tuple(k) for k in keys]
        self._index = set(self._keys)
        self._fetch = fetch
        self._damaged = damaged
        self._done: dict[tuple[str, str], object] = {}
        self._lock = threading.Lock()

    def __getitem__(self, key):
        got = self._done.get(key)
        if got is None:
            if key not in self._index:
                raise KeyError(key)
            with self._lock:
                got = self._done.get(key)
                if got is None:
                    try:
                        got = _decode_stack(key[0], key[1], self._fetch(_part(*key)))
                    except (ValueError, KeyError, TypeError):
                        if self._damaged is not None:
                            self._damaged()  # so that the next load builds it again
                        raise StoreError(
                            f"the template cache's stored set is damaged ({key[0]!r}, {key[1]}): "
                            "it was dropped; run again to rebuild it"
                        ) from None
                    self._done[key] = got
        return got

    def __iter__(self) -> Iterator[tuple[str, str]]:
        return iter(self._keys)

    def __len__(self) -> int:
        return len(self._keys)

    def __contains__(self, key) -> bool:
        return key in self._index

    @property
    def read(self) -> int:
        """How many stacks have been read so far."""
        return len(self._done)


class _SetReader:
    """The stored parts of one template set, read on demand through a connection of its own.

    Its read transaction opens before the head is read and stays open while the set lives,
    so the parts read later are those of the snapshot the head came from, whatever another
    process writes meanwhile (a WAL reader sees one snapshot).  A process forked from this
    one reads through a connection of its own."""

    def __init__(self, path: Path, digest: str):
        self.path, self.digest = path, digest
        self._lock = threading.Lock()
        self._conn: sqlite3.Connection | None = None
        self._pid = 0

    def _connection(self) -> sqlite3.Connection:
        if self._conn is None or self._pid != os.getpid():
            self._conn = sqlite3.connect(str(self.path), timeout=30.0, isolation_level=None, check_same_thread=False)
            self._pid = os.getpid()
            self._conn.execute("BEGIN")
        return self._conn

    def parts(self) -> dict[str, int]:
        """part -> payload length, of every stored part of the set."""
        with self._lock:
            rows = self._connection().execute(
                "SELECT part, length(payload) FROM template_sets WHERE digest = ?", [self.digest]
            )
            return dict(rows.fetchall())

    def get(self, part: str) -> bytes:
        with self._lock:
            try:
                row = (
                    self._connection()
                    .execute("SELECT payload FROM template_sets WHERE digest = ? AND part = ?", [self.digest, part])
                    .fetchone()
                )
            except sqlite3.Error as exc:
                raise StoreError(f"template cache: {exc}", where=str(self.path)) from None
        if row is None:
            raise KeyError(part)
        return bytes(row[0])

    def close(self) -> None:
        with self._lock:
            if self._conn is not None and self._pid == os.getpid():
                self._conn.close()
            self._conn = None

    def drop(self) -> None:
        """Delete the set from the cache (it did not decode); a failure to is ignored (the set
        is then only read, and refused, again)."""
        self.close()
        try:
            with TemplateCache(self.path) as cache:
                cache.drop_sets(self.digest)
        except StoreError:
            pass


def _open_set(cache: TemplateCache, digest: str):
    """The stored set ``digest`` of ``cache`` with its stacks read on first use, or None when the
    cache holds no complete, readable one."""
    from ..engine.blending.morph import TemplateSet

    reader = None
    if cache.path is None:
        parts = cache.get_set(digest)
        names = {k: len(v) for k, v in parts.items()}
        fetch = parts.pop
    else:
        reader = _SetReader(cache.path, digest)
        try:
            names = reader.parts()
        except sqlite3.Error:
            reader.close()
            return None
        fetch = reader.get
    try:
        if _HEAD not in names:
            raise KeyError(_HEAD)
        meta, a = packed.unpack(fetch(_HEAD))
        keys = [tuple(k) for k in meta["stacks"]]
        if any(_part(*k) not in names for k in keys):
            raise KeyError("a stack is missing")
        ids = list(meta["ids"])
        if a["metrics"].shape != (len(ids), 4):
            raise ValueError("stored template set: metrics do not fit its templates")
        stacks = LazyStacks(keys, fetch, None if reader is None else reader.drop)
        tags = [tuple(t) for t in meta["tags"]]
        ts = TemplateSet(ids, stacks, a["metrics"], tags, a.get("distances"), a.get("italic"))
    except (ValueError, KeyError, TypeError):
        if reader is not None:
            reader.close()
        return None
    if reader is not None:
        weakref.finalize(stacks, reader.close)
    return ts


def load_template_set(
    templates: Path | None = None, cache: TemplateCache | None = None, progress: Progress | None = None
) -> LoadedSet:
    """The template database as a TemplateSet: the stored set when the cache holds one built
    from exactly these fonts, models and code (:func:`set_digest`), else built from the
    conversions (:func:`load_template_glyphs`, converting what the cache lacks) and stored.

    A stored set that does not decode is built again and replaced, never used."""
    t0 = time.perf_counter()
    own = cache is None
    cache = TemplateCache() if own else cache
    try:
        fonts = load_catalog(templates)
        shas = {f.id: file_sha256(f.path) for f in fonts}
        all_shas = _with_subsets(fonts, shas)
        digest = set_digest(fonts, all_shas)
        ts = _open_set(cache, digest)  # None: none stored, or unreadable (built again, replaced)
        if ts is not None and [f.id for f in fonts] == ts.ids:
            metrics, facts, _ = _cached_extras(fonts, shas, cache, all_shas)
            if all(f.id in facts for f in fonts):
                facts = LazyFacts({f.id: facts.undecoded(f.id) for f in fonts})
                return LoadedSet(fonts, ts, facts, 0, time.perf_counter() - t0, True)
        from ..engine.blending.morph import build_template_set

        db = load_template_glyphs(templates, cache, progress=progress)
        ts = build_template_set(
            [f.id for f in db.fonts],
            db.glyphs,
            db.metrics,
            {f.id: f.tags for f in db.fonts},
            {f.id: f.style.lower() == "italic" for f in db.fonts},
        )
        prime_stack_facts(ts, cache)
        cache.put_set(digest, encode_set(ts))
        return LoadedSet(db.fonts, ts, db.facts, db.computed, time.perf_counter() - t0, False)
    finally:
        if own:
            cache.close()
