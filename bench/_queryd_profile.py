"""Where a query's time goes: QueryEngine.localize in this process, with timers around its collaborators.

The engine is unchanged; we wrap (on this one engine instance only) the embedder, the faiss class search, the
keyframe reads, the segmenter and the Gaussian vote, and attribute each call's wall time to a bucket. Embedder calls
made from inside the segmenter (the annotations backend embeds labels to match the prompt) are counted apart from
the query-text embedding.
"""
from __future__ import annotations

import cProfile
import io
import pstats
import time
from collections import defaultdict
from dataclasses import dataclass

import numpy as np

BUCKETS = ("embed (embedder.embed, cache hits included)", "  of which model forward (cache misses)",
           "faiss search", "prune (sqlite keyframes_showing)", "keyframe data (engine cache, decode on miss)",
           "  of which PNG reads (rgb/depth/inst)", "segmenter.segment", "vote (Gaussians in box)")


@dataclass
class Split:
    per_query_ms: dict[str, float]      # bucket -> mean ms per query
    calls_per_query: dict[str, float]   # bucket -> mean calls per query
    stage_ms: dict[str, float]          # the engine's own timing_ms, mean per query
    total_ms: float                     # mean wall ms of localize()
    queries: int


class _Timers:
    """Wall time and call counts per bucket; a nested bucket ("  of which ...") is also inside its parent."""

    def __init__(self) -> None:
        self.secs: dict[str, float] = defaultdict(float)
        self.calls: dict[str, int] = defaultdict(int)
        self._undo: list = []

    def wrap(self, obj, name: str, bucket: str) -> None:
        """Time obj.name (an instance attribute shadows the method on this object only); no-op when absent."""
        inner = getattr(obj, name, None)
        if inner is None or not callable(inner):
            return

        def timed(*a, **k):
            t0 = time.perf_counter()
            try:
                return inner(*a, **k)
            finally:
                self.secs[bucket] += time.perf_counter() - t0
                self.calls[bucket] += 1

        had = name in getattr(obj, "__dict__", {})
        old = obj.__dict__.get(name) if had else None
        setattr(obj, name, timed)
        self._undo.append((obj, name, had, old))

    def undo(self) -> None:
        for obj, name, had, old in reversed(self._undo):
            if had:
                setattr(obj, name, old)
            else:
                obj.__dict__.pop(name, None)
        self._undo.clear()


def split(engine, texts: list[str], *, repeats: int = 2, warm: bool = True, blas: int | None = None) -> Split:
    """Mean per-query time of each bucket over `repeats` passes of `texts` (after one untimed pass when `warm`),
    with the BLAS pools capped at `blas` threads (None: as they are). No profiler runs meanwhile (cProfile would
    inflate the Python-heavy parts); see `cprofile_top` for that."""
    with blas_limit(blas):
        if warm:
            for t in texts:
                engine.localize(t)
        tm = _Timers()
        emb = engine.embedder
        tm.wrap(emb, "embed", BUCKETS[0])
        if hasattr(emb, "inner"):   # queryd's CachedEmbedder: time the model itself too
            tm.wrap(emb.inner, "embed", BUCKETS[1])
        tm.wrap(engine.map, "search_classes", BUCKETS[2])
        tm.wrap(engine.map, "keyframes_showing", BUCKETS[3])
        tm.wrap(engine, "_keyframe", BUCKETS[4])
        for name in ("keyframe_rgb", "keyframe_depth", "keyframe_instances"):
            tm.wrap(engine.map, name, BUCKETS[5])
        tm.wrap(engine.segmenter, "segment", BUCKETS[6])
        tm.wrap(engine, "_vote", BUCKETS[7])
        stages: dict[str, float] = defaultdict(float)
        n = 0
        t0 = time.perf_counter()
        try:
            for _ in range(repeats):
                for t in texts:
                    loc = engine.localize(t)
                    for k, v in loc.timing_ms.items():
                        stages[k] += v
                    n += 1
        finally:
            total = time.perf_counter() - t0
            tm.undo()
    return Split({b: tm.secs[b] * 1e3 / n for b in BUCKETS}, {b: tm.calls[b] / n for b in BUCKETS},
                 {k: v / n for k, v in stages.items()}, total * 1e3 / n, n)


def cprofile_top(engine, texts: list[str], *, repeats: int = 2, lines: int = 15) -> str:
    """cProfile of `repeats` passes of localize() over `texts`, top functions by own time."""
    prof = cProfile.Profile()
    prof.enable()
    for _ in range(repeats):
        for t in texts:
            engine.localize(t)
    prof.disable()
    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(lines)
    return "\n".join(l for l in buf.getvalue().splitlines() if l.strip())


def blas_limit(n: int | None):
    """A context that caps the BLAS (OpenBLAS / MKL) thread pools of this process at n (None: leave them)."""
    import contextlib

    if n is None:
        return contextlib.nullcontext()
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=n, user_api="blas")


def blas_threads() -> int | None:
    try:
        from threadpoolctl import threadpool_info
    except ImportError:
        return None
    counts = [i["num_threads"] for i in threadpool_info() if i.get("user_api") == "blas"]
    return max(counts) if counts else None


def embed_threads(embedder, texts: list[str], *, repeats: int = 3) -> dict[str, tuple[float, float]]:
    """Query-text embedding p50/p95 ms with the BLAS pool's default thread count and with one thread, side by side
    (the numpy MiniLM is a chain of tiny GEMMs; a multi-threaded OpenBLAS spins on a busy machine). The embedder keeps
    no cache, so every call is a real forward pass."""
    try:
        import threadpoolctl  # noqa: F401
    except ImportError:
        return {}
    default = blas_threads()
    out = {}
    for label, n in ((f"BLAS {default} threads (default)", None), ("BLAS 1 thread", 1)):
        ts = []
        with blas_limit(n):
            for _ in range(repeats):
                for t in texts:
                    t0 = time.perf_counter()
                    embedder.embed([t])
                    ts.append((time.perf_counter() - t0) * 1e3)
        out[label] = (float(np.percentile(ts, 50)), float(np.percentile(ts, 95)))
    return out
