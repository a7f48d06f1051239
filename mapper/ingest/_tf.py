"""A small /tf buffer: compose the chain of transforms between two frames at a stamp.

Each TransformStamped gives parent_from_child (header.frame_id <- child_frame_id). Static transforms (from
/tf_static) hold at every time. A dynamic edge is interpolated at the stamp between the two samples around it
(slerp of the rotation, lerp of the translation), as tf2 does, unless they are more than `max_gap_ns` apart: a
longer gap is not bridged. Before the first / after the last sample the end sample holds for `tol_ns` (no
extrapolation). The chain is found as a path in the undirected frame graph, so edges may be walked against their
direction (inverted).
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

    def _edge(self, parent: str, child: str, stamp_ns: int, tol_ns: int,
              max_gap_ns: int | None) -> tuple[np.ndarray | None, str]:
        """(parent_from_child at stamp_ns, "") or (None, why): "gap" (samples around it too far apart) or "range"."""
        edge = (parent, child)
        if edge in self._static:
            return transform_matrix(*self._static[edge]), ""
        stamps = self._stamps.get(edge)
        if not stamps:
            return None, "range"
        samples = self._samples[edge]
        i = bisect.bisect_left(stamps, stamp_ns)
        if i < len(stamps) and stamps[i] == stamp_ns:
            _, t, q = samples[i]
            return transform_matrix(t, q), ""
        if i == 0 or i == len(stamps):
            j = 0 if i == 0 else len(stamps) - 1
            if abs(stamps[j] - stamp_ns) <= tol_ns:
                _, t, q = samples[j]
                return transform_matrix(t, q), ""
            return None, "range"
        t0, tr0, q0 = samples[i - 1]
        t1, tr1, q1 = samples[i]
        if max_gap_ns is None:
            # nearest sample within tol_ns (the old behaviour, kept for callers that ask for it)
            j = i - 1 if stamp_ns - t0 <= t1 - stamp_ns else i
            if abs(stamps[j] - stamp_ns) > tol_ns:
                return None, "gap"
            _, t, q = samples[j]
            return transform_matrix(t, q), ""
        if t1 - t0 > max_gap_ns:
            return None, "gap"
        a = (stamp_ns - t0) / (t1 - t0)
        tr = tuple(x0 + a * (x1 - x0) for x0, x1 in zip(tr0, tr1))
        return transform_matrix(tr, slerp(q0, q1, a)), ""

    def lookup(self, target: str, source: str, stamp_ns: int, *, tol_ns: int,
               max_gap_ns: int | None = None) -> np.ndarray | None:
        """target_from_source (4, 4) float64 at stamp_ns, or None when some link of the chain has no sample."""
        return self.resolve(target, source, stamp_ns, tol_ns=tol_ns, max_gap_ns=max_gap_ns)[0]

    def resolve(self, target: str, source: str, stamp_ns: int, *, tol_ns: int,
                max_gap_ns: int | None = None) -> tuple[np.ndarray | None, str]:
        """(target_from_source (4, 4) float64, "") at stamp_ns, or (None, why): "unconnected", "gap" (some link's
        samples around the stamp are more than max_gap_ns apart) or "range" (the stamp is outside some link's
        samples by more than tol_ns). max_gap_ns None: nearest sample within tol_ns, no interpolation."""
        self._sort()
        target, source = normalise_frame(target), normalise_frame(source)
        chain = self.path(target, source)
        if chain is None:
            return None, "unconnected"
        out = np.eye(4)
        for a, b in zip(chain[:-1], chain[1:]):
            if self._has(a, b):
                m, why = self._edge(a, b, stamp_ns, tol_ns, max_gap_ns)          # a is the parent of b
            else:
                m, why = self._edge(b, a, stamp_ns, tol_ns, max_gap_ns)          # b is the parent of a: inverted
                m = None if m is None else invert_pose(m)
            if m is None:
                return None, why
            out = out @ m
        return out, ""

    def lookup_reference(self, target: str, source: str, stamp_ns: int, *, max_gap_ns: int) -> np.ndarray | None:
        """Slow twin of lookup for the tests: every link interpolated from its full, freshly sorted sample list
        with quaternions turned into matrices by scipy, edges found by brute force."""
        from scipy.spatial.transform import Rotation, Slerp

        chain = self.path(normalise_frame(target), normalise_frame(source))
        if chain is None:
            return None
        out = np.eye(4)
        for a, b in zip(chain[:-1], chain[1:]):
            inv = (a, b) not in self._static and (a, b) not in self._samples
            edge = (b, a) if inv else (a, b)
            m = np.eye(4)
            if edge in self._static:
                t, q = self._static[edge]
                m[:3, :3] = Rotation.from_quat(q).as_matrix()
                m[:3, 3] = t
            else:
                s = sorted(self._samples[edge], key=lambda x: x[0])
                before = [x for x in s if x[0] <= stamp_ns]
                after = [x for x in s if x[0] >= stamp_ns]
                if not before or not after:
                    return None
                lo, hi = before[-1], after[0]
                if hi[0] - lo[0] > max_gap_ns:
                    return None
                if hi[0] == lo[0]:
                    m[:3, :3] = Rotation.from_quat(lo[2]).as_matrix()
                    m[:3, 3] = lo[1]
                else:
                    a_ = (stamp_ns - lo[0]) / (hi[0] - lo[0])
                    rot = Slerp([0.0, 1.0], Rotation.from_quat([lo[2], hi[2]]))([a_])[0]
                    m[:3, :3] = rot.as_matrix()
                    m[:3, 3] = (1 - a_) * np.asarray(lo[1]) + a_ * np.asarray(hi[1])
            out = out @ (np.linalg.inv(m) if inv else m)
        return out

    def parent_of(self, frame: str) -> str | None:
        """The parent of `frame` in the tree (the header.frame_id of a transform whose child it is), or None."""
        frame = normalise_frame(frame)
        for (p, c) in list(self._static) + list(self._samples):
            if c == frame:
                return p
        return None

    def root_of(self, frame: str) -> str:
        """The root of the tree that holds `frame`: parents followed up until a frame has none (cycles stop)."""
        node = normalise_frame(frame)
        seen = {node}
        while True:
            p = self.parent_of(node)
            if p is None or p in seen:
                return node
            seen.add(p)
            node = p

    def stamps_of(self, parent: str, child: str) -> list[int]:
        return [x[0] for x in self._samples.get((normalise_frame(parent), normalise_frame(child)), ())]

    def edges(self) -> list[tuple[str, str, bool, int]]:
        """(parent, child, static, sample count) of every edge, sorted."""
        out = [(p, c, True, 1) for (p, c) in self._static]
        out += [(p, c, False, len(s)) for (p, c), s in self._samples.items() if (p, c) not in self._static]
        return sorted(out)


def slerp(q0, q1, a: float) -> tuple[float, float, float, float]:
    """Spherical interpolation of (x, y, z, w) quaternions at a in [0, 1], the short way round."""
    x0, y0, z0, w0 = (float(v) for v in q0)
    x1, y1, z1, w1 = (float(v) for v in q1)
    n0 = math.sqrt(x0 * x0 + y0 * y0 + z0 * z0 + w0 * w0)
    n1 = math.sqrt(x1 * x1 + y1 * y1 + z1 * z1 + w1 * w1)
    x0, y0, z0, w0 = x0 / n0, y0 / n0, z0 / n0, w0 / n0
    x1, y1, z1, w1 = x1 / n1, y1 / n1, z1 / n1, w1 / n1
    dot = x0 * x1 + y0 * y1 + z0 * z1 + w0 * w1
    if dot < 0:   # q and -q are one rotation: take the shorter arc
        x1, y1, z1, w1, dot = -x1, -y1, -z1, -w1, -dot
    if dot > 1.0 - 1e-12:   # equal to float precision: sin(theta) ~ 0, a normalised lerp is exact
        s0, s1 = 1 - a, a
    else:
        theta = math.acos(min(1.0, dot))
        st = math.sin(theta)
        s0, s1 = math.sin((1 - a) * theta) / st, math.sin(a * theta) / st
    x, y, z, w = s0 * x0 + s1 * x1, s0 * y0 + s1 * y1, s0 * z0 + s1 * z1, s0 * w0 + s1 * w1
    n = math.sqrt(x * x + y * y + z * z + w * w)
    return x / n, y / n, z / n, w / n
