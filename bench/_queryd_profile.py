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


def split(engine, texts: list[str], *, repeats: int = 2, warm: bool = True) -> Split:
    """Mean per-query time of each bucket over `repeats` passes of `texts` (after one warm pass when `warm`)."""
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


def embed_threads(embedder, texts: list[str], *, repeats: int = 3) -> dict[str, tuple[float, float]]:
    """Query-text embedding p50/p95 ms with torch's default intra-op threads and with one thread (side by side).
    Each text is new to the model's input (no cache exists in the embedder, so repeats are real forwards)."""
    try:
        import torch
    except ImportError:
        return {}
    default = torch.get_num_threads()
    out = {}
    for label, n in ((f"torch {default} threads (default)", default), ("torch 1 thread", 1)):
        torch.set_num_threads(n)
        ts = []
        for _ in range(repeats):
            for t in texts:
                t0 = time.perf_counter()
                embedder.embed([t])
                ts.append((time.perf_counter() - t0) * 1e3)
        out[label] = (float(np.percentile(ts, 50)), float(np.percentile(ts, 95)))
    torch.set_num_threads(default)
    return out
