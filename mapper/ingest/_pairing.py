"""Pair two streams of stamps one-to-one: nearest in time within a tolerance.

Greedy on |dt| (smallest first), each sample used at most once, like TUM's associate.py: a dropped depth image
leaves its colour image unpaired instead of borrowing its neighbour's depth.
"""
from __future__ import annotations

import numpy as np


def pair_nearest(a_ns, b_ns, tol_ns: int) -> np.ndarray:
    """For each stamp of `a`, the index into `b` of its partner, or -1. a_ns: (n,), b_ns: (m,) int64 ns."""
    a = np.asarray(a_ns, dtype=np.int64)
    b = np.asarray(b_ns, dtype=np.int64)
    out = np.full(len(a), -1, dtype=np.int64)
    if len(a) == 0 or len(b) == 0:
        return out
    order = np.argsort(b, kind="stable")
    bs = b[order]
    lo = np.searchsorted(bs, a - tol_ns, side="left")
    hi = np.searchsorted(bs, a + tol_ns, side="right")
    counts = hi - lo
    total = int(counts.sum())
    if total == 0:
        return out
    ai = np.repeat(np.arange(len(a)), counts)
    offs = np.arange(total) - np.repeat(np.cumsum(counts) - counts, counts)
    bj = order[np.repeat(lo, counts) + offs]
    dt = np.abs(a[ai] - b[bj])
    # Ties: earlier a first, then earlier b, so the result does not depend on input order quirks.
    cand = np.lexsort((bj, ai, dt))
    used_b = np.zeros(len(b), dtype=bool)
    for k in cand:
        i, j = ai[k], bj[k]
        if out[i] < 0 and not used_b[j]:
            out[i] = j
            used_b[j] = True
    return out


def pair_nearest_reference(a_ns, b_ns, tol_ns: int) -> np.ndarray:
    """Obviously correct O(n*m) twin of pair_nearest (used by the tests)."""
    a = [int(v) for v in a_ns]
    b = [int(v) for v in b_ns]
    cands = sorted((abs(x - y), i, j) for i, x in enumerate(a) for j, y in enumerate(b) if abs(x - y) <= tol_ns)
    out = [-1] * len(a)
    used = set()
    for _, i, j in cands:
        if out[i] < 0 and j not in used:
            out[i] = j
            used.add(j)
    return np.array(out, dtype=np.int64)
