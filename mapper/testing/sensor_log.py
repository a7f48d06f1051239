"""Simulated logs with the real-sensor traits that made views degenerate (issue 17), for tests and benchmarks.

A minimal injector over `mapper.sim` (the simulator's own options for these traits are another branch's work):

- `flying_pixels(depth_m, rng)`: at a depth discontinuity a real ToF / structured-light sensor returns *mixed*
  pixels, depths between the foreground and the background edge; each pixel on the far side of a jump (4-neighbour
  differs by more than 6% of its depth) becomes a random blend of the two with probability `fraction`.
- near-camera passes (`swoops`): that many times per loop the camera moves forward until what it looks at is
  0.05 m away (closer than the sensor's 0.35 m minimum range) and back, as a hand-held camera passing furniture;
- exposure drift: colour gain 1 + `gain` * sin(2 pi k / period), as auto-exposure does;
- Kinect depth noise and edge holes (`mapper.sim.kinect_noise`).

`write_sensor_log(scene, out, ...)` writes a contract log (ground-truth /tf, instances) like `mapper simulate`.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

START_NS = 1_700_000_000 * 10**9
JUMP_REL = 0.06    # the same discontinuity test as the simulator's Kinect edge dropouts


def depth_edges(depth_m: np.ndarray, *, jump_rel: float = JUMP_REL) -> tuple[np.ndarray, np.ndarray]:
    """(far_side (H, W) bool, nearest neighbour depth (H, W)): pixels whose 4-neighbour is nearer by more than
    jump_rel of their depth, and that nearer depth (0 where none)."""
    z = np.asarray(depth_m, np.float64)
    h, w = z.shape
    pad = np.pad(z, 1, mode="edge")
    near = np.zeros_like(z)
    for dy, dx in ((0, 1), (2, 1), (1, 0), (1, 2)):
        nb = pad[dy:dy + h, dx:dx + w]
        closer = (nb > 0) & (z > 0) & (z - nb > jump_rel * z)
        near = np.where(closer & ((near == 0) | (nb < near)), nb, near)
    return near > 0, near


def flying_pixels(depth_m: np.ndarray, rng: np.random.Generator, *, fraction: float = 0.7) -> np.ndarray:
    """depth_m (H, W) float32 metres with mixed pixels at jumps: far-side edge pixels moved to a random point
    between the near and the far surface (uniform blend), each with probability `fraction`."""
    far_side, near = depth_edges(depth_m)
    z = np.asarray(depth_m, np.float64)
    t = rng.random(z.shape)
    pick = far_side & (rng.random(z.shape) < fraction)
    out = np.where(pick, near + t * (z - near), z)
    return out.astype(np.float32)


def swooping_trajectory(scene, frames: int, *, swoops: int = 0, closest_m: float = 0.05,
                        swoop_frac: float = 0.2) -> np.ndarray:
    """(frames, 4, 4) world_from_camera: the scene's loop, `swoops` times per loop moved forward along the view
    (a raised-cosine pulse lasting `swoop_frac` of the loop) until the nearest of what the camera looks at is
    `closest_m` away: near-camera passes past the furniture. The distance ahead is taken from ray casts of the
    base loop, smoothed over the neighbouring frames so the motion stays smooth."""
    from mapstore import Intrinsics
    from mapper.sim import Renderer, camera_trajectory

    base = camera_trajectory(scene, frames)
    if swoops <= 0 or frames == 0:
        return base
    renderer = Renderer(scene)
    probe = Intrinsics(fx=16.0, fy=16.0, cx=7.5, cy=5.5, width=16, height=12)   # the central ~50 degrees
    ahead = []
    for pose in base:
        d = renderer.cast(pose, probe).depth_m
        ahead.append(np.percentile(d[d > 0], 5) if (d > 0).any() else 0.0)
    ahead = np.asarray(ahead)
    win = max(1, int(swoop_frac * frames / 4))
    near = np.array([ahead[max(0, k - win):k + win + 1].min() for k in range(frames)])
    kernel = np.ones(2 * win + 1) / (2 * win + 1)
    near = np.convolve(np.pad(near, win, mode="edge"), kernel, mode="valid")
    phase = (np.arange(frames) / frames * swoops) % 1.0          # each swoop centred at phase 0.5
    pulse = np.where(np.abs(phase - 0.5) < swoop_frac * swoops / 2,
                     0.5 + 0.5 * np.cos(2 * np.pi * (phase - 0.5) / (swoop_frac * swoops)), 0.0)
    out = base.copy()
    out[:, :3, 3] += (pulse * np.maximum(near - closest_m, 0.0))[:, None] * base[:, :3, 2]
    return out


def write_sensor_log(scene_name: str, out, *, frames: int = 300, width: int = 160, height: int = 120,
                     seed: int = 0, depth_noise: bool = True, flying: float = 0.7, swoops: int = 0,
                     gain: float = 0.0, gain_period_frames: int = 150) -> Path:
    """Render `scene_name` along its loop with the traits above and write a contract log."""
    from mapper.ingest import LogWriter
    from mapper.sim import Renderer, ground_truth_objects, intrinsics_for, kinect_noise, make_scene

    scene = make_scene(scene_name, seed=seed)
    renderer = Renderer(scene)
    intr = intrinsics_for(width=width, height=height)
    poses = swooping_trajectory(scene, frames, swoops=swoops)
    stamps = START_NS + np.round(np.arange(frames) * 1e9 / 30.0).astype(np.int64)    # 30 Hz, as the simulator
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with LogWriter(out) as writer:
        writer.write_ground_truth(ground_truth_objects(scene), stamp_ns=int(stamps[0]))
        for k in range(frames):
            pose = poses[k]
            hits = renderer.cast(pose, intr)
            rgb = renderer.shade(hits)
            depth = hits.depth_m
            rng = np.random.default_rng([int(seed) & 0xFFFFFFFF, k, 17])
            if depth_noise:
                view = hits.points - pose[:3, 3]
                view /= np.maximum(np.linalg.norm(view, axis=-1, keepdims=True), 1e-12)
                depth = kinect_noise(depth, -np.sum(view * hits.normals, axis=-1), rng)
            if flying > 0:
                depth = flying_pixels(depth, rng, fraction=flying)
            if gain:
                g = 1.0 + gain * np.sin(2 * np.pi * k / gain_period_frames)
                rgb = np.clip(rgb.astype(np.float64) * g, 0, 255).astype(np.uint8)
            writer.write_camera_info(intr, stamp_ns=int(stamps[k]))
            writer.write_frame(stamp_ns=int(stamps[k]), rgb=rgb, depth_m=depth, world_from_camera=pose.copy(),
                               instances=hits.instances, labels=dict(scene.labels))
    return out
