"""Simulated logs with the real-sensor traits that made views degenerate (issue 17), for tests and benchmarks.

A minimal injector over `mapper.sim` (the simulator's own options for these traits are another branch's work):

- `flying_pixels(depth_m, rng)`: at a depth discontinuity a real ToF / structured-light sensor returns *mixed*
  pixels, depths between the foreground and the background edge; each pixel on the far side of a jump (4-neighbour
  differs by more than 6% of its depth) becomes a random blend of the two with probability `fraction`.
- a near-camera path: the scene's loop widened by `widen` so the camera passes close to the furniture and walls;
- exposure drift: colour gain 1 + `gain` * sin(2 pi k / period), as auto-exposure does;
- Kinect depth noise and edge holes (`mapper.sim.kinect_noise`).

`write_sensor_log(scene, out, ...)` writes a contract log (ground-truth /tf, instances) like `mapper simulate`.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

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


def write_sensor_log(scene_name: str, out, *, frames: int = 300, width: int = 160, height: int = 120,
                     seed: int = 0, depth_noise: bool = True, flying: float = 0.7, widen: float = 1.0,
                     gain: float = 0.0, gain_period_frames: int = 150) -> Path:
    """Render `scene_name` along its loop (half-axes x `widen`) with the traits above and write a contract log."""
    from mapper.ingest import LogWriter
    from mapper.sim import Renderer, camera_trajectory, ground_truth_objects, intrinsics_for, kinect_noise, make_scene
    from mapper.sim._trajectory import stamps_ns

    scene = make_scene(scene_name, seed=seed)
    if widen != 1.0:
        path = scene.path
        scene = dataclasses.replace(scene, path=dataclasses.replace(
            path, radii=(path.radii[0] * widen, path.radii[1] * widen)))
    renderer = Renderer(scene)
    intr = intrinsics_for(width=width, height=height)
    poses = camera_trajectory(scene, frames)
    stamps = stamps_ns(frames)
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
