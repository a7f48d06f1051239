"""Grid A*: the optimal-on-the-grid reference the PRM is measured against (bench) and checked against (tests).

26-connected in 3D, 8-connected in 2D, Euclidean step costs, on the same inflated occupancy the planner uses.
Pure Python + heapq over flat indices of a grid padded with one blocked layer (so no bounds checks per step).
"""
from __future__ import annotations

import heapq
import itertools
import math
from array import array

import numpy as np

from ._errors import PlannerInputError


def _octile(d: list[float]) -> float:
    """Exact free-space cost of the 26/8-connected grid between voxels `d` apart (admissible and consistent)."""
    d = sorted((abs(v) for v in d), reverse=True)
    if len(d) == 2:
        return (d[0] - d[1]) + math.sqrt(2.0) * d[1]
    return (d[0] - d[1]) + math.sqrt(2.0) * (d[1] - d[2]) + math.sqrt(3.0) * d[2]


def astar(grid: np.ndarray, start: tuple[int, ...], goal: tuple[int, ...], *, return_path: bool = False,
          face_only: bool = False):
    """Shortest 26-connected (3D) / 8-connected (2D) path length between two voxels of a free-space grid.

    grid: (nx, ny[, nz]) bool, True = the robot may be here (already inflated). start, goal: voxel index tuples.
    face_only: 6-connected (3D) / 4-connected (2D) moves only; every step then stays inside its two voxels, so the
    path passes any exact segment check on the same grid (the planner's fallback uses this, then shortcuts).
    Returns the length in voxel units (multiply by the resolution for metres), math.inf when unreachable;
    with return_path=True, (length, path) where path is a (K, D) int64 array of voxel indices (empty if none).
    """
    free = np.asarray(grid, bool)
    if free.ndim not in (2, 3):
        raise PlannerInputError("astar grid", f"must be 2D or 3D, got shape {free.shape}")
    start = tuple(int(v) for v in start)
    goal = tuple(int(v) for v in goal)
    for name, p in (("start", start), ("goal", goal)):
        if len(p) != free.ndim:
            raise PlannerInputError(f"astar {name}", f"must have {free.ndim} indices, got {p}")
    empty = (math.inf, np.zeros((0, free.ndim), np.int64)) if return_path else math.inf
    for p in (start, goal):
        if not all(0 <= v < n for v, n in zip(p, free.shape)) or not free[p]:
            return empty
    padded = np.pad(free, 1, constant_values=False)
    shape = padded.shape
    strides = [int(np.prod(shape[i + 1:], dtype=np.int64)) for i in range(free.ndim)]
    ok = bytearray(padded.reshape(-1).astype(np.uint8).tobytes())
    moves = [m for m in itertools.product((-1, 0, 1), repeat=free.ndim)
             if any(m) and (not face_only or sum(map(abs, m)) == 1)]
    heuristic = (lambda d: float(sum(abs(v) for v in d))) if face_only else _octile
    offsets = [(sum(mi * s for mi, s in zip(m, strides)), math.sqrt(sum(mi * mi for mi in m))) for m in moves]

    def flat(p):
        return sum((v + 1) * s for v, s in zip(p, strides))

    def unflat(f):
        out = []
        for s in strides:
            out.append(f // s - 1)
            f %= s
        return out

    s_f, g_f = flat(start), flat(goal)
    goal_l = list(goal)
    n = len(ok)
    g = array("d", [math.inf]) * n
    parent = array("q", [-1]) * n if return_path else None
    closed = bytearray(n)
    g[s_f] = 0.0
    heap = [(heuristic([a - b for a, b in zip(start, goal_l)]), 0.0, s_f)]
    while heap:
        _, gc, cur = heapq.heappop(heap)
        if closed[cur]:
            continue
        if cur == g_f:
            break
        closed[cur] = 1
        for off, cost in offsets:
            nb = cur + off
            if not ok[nb] or closed[nb]:
                continue
            ng = gc + cost
            if ng < g[nb]:
                g[nb] = ng
                if parent is not None:
                    parent[nb] = cur
                p = unflat(nb)
                heapq.heappush(heap, (ng + heuristic([a - b for a, b in zip(p, goal_l)]), ng, nb))
    length = g[g_f]
    if not return_path:
        return length
    if math.isinf(length):
        return empty
    path = [g_f]
    while path[-1] != s_f:
        path.append(parent[path[-1]])
    return length, np.asarray([unflat(f) for f in reversed(path)], np.int64)
