"""Tiny analytic RGB-D scene for SLAM tests and benchmarks (no simulator, no rasterizer in the loop).

A box room (z-up, metres) with a few axis-aligned boxes inside, every face carrying a smooth procedural texture;
frames are exact ray casts (depth = camera z of the first hit). `look_at` builds optical-frame camera poses.
"""
from __future__ import annotations

import numpy as np

from mapstore import Intrinsics
from mapstore import look_at

ROOM_MIN = np.array([-2.0, -1.5, 0.0])
ROOM_MAX = np.array([2.0, 1.5, 2.5])
BOXES = [  # (min, max, base colour)
    (np.array([0.6, 0.3, 0.0]), np.array([1.4, 1.1, 0.8]), np.array([0.8, 0.3, 0.2])),
    (np.array([-1.2, -1.2, 0.0]), np.array([-0.5, -0.6, 1.2]), np.array([0.2, 0.5, 0.8])),
    (np.array([1.2, -1.1, 0.0]), np.array([1.8, -0.5, 0.5]), np.array([0.3, 0.7, 0.3])),
]



def _texture(p: np.ndarray, base: np.ndarray) -> np.ndarray:
    """Smooth multi-frequency colour pattern on world points p (..., 3) -> (..., 3) in [0, 1]."""
    a = np.sin(p[..., 0] * 7.0 + np.sin(p[..., 1] * 3.0)) * np.cos(p[..., 2] * 5.0)
    b = np.sin(p[..., 1] * 9.0 + p[..., 2] * 4.0)
    c = np.cos((p[..., 0] + p[..., 2]) * 6.0) * np.sin(p[..., 1] * 2.5)
    tex = np.stack([a + 0.5 * b, b + 0.5 * c, c + 0.5 * a], axis=-1)
    return np.clip(base + 0.18 * tex, 0.0, 1.0)


def render_frame(world_from_camera: np.ndarray, intrinsics: Intrinsics) -> tuple[np.ndarray, np.ndarray]:
    """Ray-cast the scene: rgb (H, W, 3) uint8 and depth_m (H, W) float32 (camera z of the first hit)."""
    h, w = intrinsics.height, intrinsics.width
    u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    d_cam = np.stack([(u - intrinsics.cx) / intrinsics.fx, (v - intrinsics.cy) / intrinsics.fy, np.ones_like(u)], -1)
    d = d_cam @ world_from_camera[:3, :3].T          # world direction with camera-z component 1 => t = depth
    o = world_from_camera[:3, 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / d
        # Room interior: the ray leaves through the nearest far slab.
        t1 = (ROOM_MIN - o) * inv
        t2 = (ROOM_MAX - o) * inv
        t_hit = np.nanmin(np.where(np.isfinite(np.maximum(t1, t2)), np.maximum(t1, t2), np.inf), axis=-1)
        base = np.broadcast_to(np.array([0.55, 0.55, 0.5]), d.shape).copy()
        p = o + d * t_hit[..., None]
        floor = p[..., 2] < ROOM_MIN[2] + 1e-6
        base[floor] = np.array([0.45, 0.4, 0.35])
        for lo, hi, colour in BOXES:
            a1 = (lo - o) * inv
            a2 = (hi - o) * inv
            t_near = np.max(np.minimum(a1, a2), axis=-1)
            t_far = np.min(np.maximum(a1, a2), axis=-1)
            hit = (t_near <= t_far) & (t_near > 1e-6) & (t_near < t_hit)
            t_hit = np.where(hit, t_near, t_hit)
            base[hit] = colour
    p = o + d * t_hit[..., None]
    rgb = (_texture(p, base) * 255.0 + 0.5).astype(np.uint8)
    depth = np.where(np.isfinite(t_hit), t_hit, 0.0).astype(np.float32)
    return rgb, depth


def trajectory(n: int, *, step_m: float = 0.01) -> list[np.ndarray]:
    """n smooth camera poses: a slow arc inside the room looking across it, about step_m metres per frame."""
    poses = []
    for i in range(n):
        s = i * step_m
        eye = np.array([-1.2 + 0.6 * np.sin(s), 0.8 - s * 0.8, 1.3 + 0.1 * np.sin(2 * s)])
        target = np.array([1.6 - 0.8 * s, -0.2 + 0.9 * np.sin(0.7 * s), 0.6])
        poses.append(look_at(eye, target))
    return poses


def default_intrinsics(width: int = 64, height: int = 48) -> Intrinsics:
    f = 0.8 * width
    return Intrinsics(fx=f, fy=f, cx=(width - 1) / 2, cy=(height - 1) / 2, width=width, height=height)
