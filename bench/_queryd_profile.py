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
import threading
import time
from collections import defaultdict
from dataclasses import dataclass

import numpy as np

BUCKETS = ("embed query", "faiss search", "prune (sqlite keyframes_showing)", "read keyframes (rgb/depth/inst)",
           "segmenter.segment", "  of which embed (label match)", "vote (Gaussians in box)")


@dataclass
class Split:
    per_query_ms: dict[str, float]      # bucket -> mean ms per query
    stage_ms: dict[str, float]          # the engine's own timing_ms, mean per query
    total_ms: float                     # mean wall ms of localize()
    queries: int
    cprofile_top: str


def _wrap(obj, name: str, bucket: str, acc: dict, state: threading.local, *, inside_segment: str | None = None):
    inner = getattr(obj, name)

    def timed(*a, **k):
        b = bucket
        if inside_segment is not None and getattr(state, "in_segment", False):
            b = inside_segment
        is_seg = bucket == "segmenter.segment"
        if is_seg:
            state.in_segment = True
        t0 = time.perf_counter()
        try:
            return inner(*a, **k)
        finally:
            acc[b] += time.perf_counter() - t0
            if is_seg:
                state.in_segment = False

    setattr(obj, name, timed)


def split(engine, texts: list[str], *, repeats: int = 2, warm: bool = True, blas: int | None = None) -> Split:
    """Mean per-query time of each bucket over `repeats` passes of `texts` (after one warm pass when `warm`), with
    the BLAS pools capped at `blas` threads (None: as they are)."""
    with blas_limit(blas):
        return _split(engine, texts, repeats=repeats, warm=warm)


def _split(engine, texts: list[str], *, repeats: int, warm: bool) -> Split:
    if warm:
        for t in texts:
            engine.localize(t)
    acc: dict[str, float] = defaultdict(float)
    state = threading.local()
    _wrap(engine.embedder, "embed", "embed query", acc, state, inside_segment="  of which embed (label match)")
    _wrap(engine.map, "search_classes", "faiss search", acc, state)
    _wrap(engine.map, "keyframes_showing", "prune (sqlite keyframes_showing)", acc, state)
    for name in ("keyframe_rgb", "keyframe_depth", "keyframe_instances"):
        _wrap(engine.map, name, "read keyframes (rgb/depth/inst)", acc, state)
    _wrap(engine.segmenter, "segment", "segmenter.segment", acc, state)
    _wrap(engine, "_vote", "vote (Gaussians in box)", acc, state)
    stages: dict[str, float] = defaultdict(float)
    n = 0
    prof = cProfile.Profile()
    t0 = time.perf_counter()
    try:
        prof.enable()
        for _ in range(repeats):
            for t in texts:
                loc = engine.localize(t)
                for k, v in loc.timing_ms.items():
                    stages[k] += v
                n += 1
        prof.disable()
    finally:
        total = time.perf_counter() - t0
        for attr in ("embed",):
            engine.embedder.__dict__.pop(attr, None)
        for attr in ("search_classes", "keyframes_showing", "keyframe_rgb", "keyframe_depth", "keyframe_instances"):
            engine.map.__dict__.pop(attr, None)
        engine.segmenter.__dict__.pop("segment", None)
        engine.__dict__.pop("_vote", None)
    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(12)
    top = "\n".join(l for l in buf.getvalue().splitlines() if l.strip())
    return Split({b: acc[b] * 1e3 / n for b in BUCKETS}, {k: v / n for k, v in stages.items()}, total * 1e3 / n, n,
                 top)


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
