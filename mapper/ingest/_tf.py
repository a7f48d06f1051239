"""A small /tf buffer: compose the chain of transforms between two frames at a stamp.

Each TransformStamped gives parent_from_child (header.frame_id <- child_frame_id). Static transforms (from
/tf_static) hold at every time; a dynamic edge uses its sample nearest in time, within a tolerance (no
interpolation: poses come from odometry or ground truth at the camera rate). The chain is found as a path in the
undirected frame graph, so edges may be walked against their direction (inverted).
"""
from __future__ import annotations

import bisect
import math
from collections import defaultdict, deque

import numpy as np

from mapstore import invert_pose


def normalise_frame(name: str) -> str:
    return name.strip().lstrip("/")


def transform_matrix(translation_xyz, rotation_xyzw) -> np.ndarray:
    """(4, 4) float64 from a ROS translation and (x, y, z, w) quaternion."""
    # Scalar arithmetic: this runs once per chain link per frame, where numpy's per-call overhead dominates.
    x, y, z, w = (float(v) for v in rotation_xyzw)
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if not n > 0 or not math.isfinite(n):
        raise ValueError(f"quaternion {(x, y, z, w)} cannot be normalised")
    x, y, z, w = x / n, y / n, z / n, w / n
    tx, ty, tz = (float(v) for v in translation_xyz)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y), tx],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x), ty],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y), tz],
        [0.0, 0.0, 0.0, 1.0],
    ])


class TfBuffer:
    """Transforms by edge (parent, child). Samples are kept as raw (t, q) and turned into matrices on demand,
    because a long log holds far more /tf samples than frames."""

    def __init__(self) -> None:
        self._static: dict[tuple[str, str], tuple] = {}
        self._samples: dict[tuple[str, str], list[tuple[int, tuple, tuple]]] = defaultdict(list)
        self._stamps: dict[tuple[str, str], list[int]] = {}
        self._adj: dict[str, set[str]] = defaultdict(set)
        self._paths: dict[tuple[str, str], list[str] | None] = {}
        self._sorted = True

    def add(self, parent: str, child: str, translation_xyz, rotation_xyzw, *, stamp_ns: int, static: bool) -> None:
        """One TransformStamped: parent_from_child from a translation and an (x, y, z, w) quaternion."""
        parent, child = normalise_frame(parent), normalise_frame(child)
        if not parent or not child or parent == child:
            return
        edge = (parent, child)
        if static:
            self._static[edge] = (tuple(translation_xyz), tuple(rotation_xyzw))
        else:
            self._samples[edge].append((int(stamp_ns), tuple(translation_xyz), tuple(rotation_xyzw)))
            self._sorted = False
        if child not in self._adj[parent]:
            self._adj[parent].add(child)
            self._adj[child].add(parent)
            self._paths.clear()

    def add_matrix(self, parent: str, child: str, parent_from_child: np.ndarray, *, stamp_ns: int,
                   static: bool) -> None:
        from mapstore import matrix_to_quat

        m = np.asarray(parent_from_child, dtype=np.float64)
        w, x, y, z = matrix_to_quat(m[:3, :3])
        self.add(parent, child, m[:3, 3], (x, y, z, w), stamp_ns=stamp_ns, static=static)

    @property
    def frames(self) -> set[str]:
        return set(self._adj)

    @property
    def empty(self) -> bool:
        return not self._adj

    def _sort(self) -> None:
        if self._sorted:
            return
        for edge, samples in self._samples.items():
            samples.sort(key=lambda s: s[0])
            self._stamps[edge] = [s[0] for s in samples]
        self._sorted = True

    def path(self, target: str, source: str) -> list[str] | None:
        """Frames from target to source (inclusive), or None when they are not connected."""
        key = (target, source)
        if key in self._paths:
            return self._paths[key]
        result = None
        if target in self._adj and source in self._adj:
            prev = {target: None}
            queue = deque([target])
            while queue:
                node = queue.popleft()
                if node == source:
                    break
                for nxt in sorted(self._adj[node]):
                    if nxt not in prev:
                        prev[nxt] = node
                        queue.append(nxt)
            if source in prev:
                result = []
                node = source
                while node is not None:
                    result.append(node)
                    node = prev[node]
                result.reverse()
        self._paths[key] = result
        return result

    def _has(self, parent: str, child: str) -> bool:
        return (parent, child) in self._static or (parent, child) in self._stamps

    def _edge(self, parent: str, child: str, stamp_ns: int, tol_ns: int) -> np.ndarray | None:
        """parent_from_child at stamp_ns, or None (no sample within tol_ns)."""
        edge = (parent, child)
        if edge in self._static:
            return transform_matrix(*self._static[edge])
        stamps = self._stamps.get(edge)
        if not stamps:
            return None
        i = bisect.bisect_left(stamps, stamp_ns)
        best = None
        for j in (i - 1, i):
            if 0 <= j < len(stamps):
                dt = abs(stamps[j] - stamp_ns)
                if dt <= tol_ns and (best is None or dt < best[0]):
                    best = (dt, j)
        if best is None:
            return None
        _, t, q = self._samples[edge][best[1]]
        return transform_matrix(t, q)

    def lookup(self, target: str, source: str, stamp_ns: int, *, tol_ns: int) -> np.ndarray | None:
        """target_from_source (4, 4) float64 at stamp_ns, or None when some link of the chain has no sample."""
        self._sort()
        target, source = normalise_frame(target), normalise_frame(source)
        chain = self.path(target, source)
        if chain is None:
            return None
        out = np.eye(4)
        for a, b in zip(chain[:-1], chain[1:]):
            if self._has(a, b):
                m = self._edge(a, b, stamp_ns, tol_ns)          # a is the parent of b
            else:
                m = self._edge(b, a, stamp_ns, tol_ns)          # b is the parent of a: walk it backwards
                m = None if m is None else invert_pose(m)
            if m is None:
                return None
            out = out @ m
        return out
