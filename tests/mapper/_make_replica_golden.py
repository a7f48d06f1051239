"""Writes tests/mapper/data/replica_rooms_golden.npz: the loop (every 5th of 300 poses), the ground-truth boxes and 6 rendered
40x30 frames of each Replica-like room at seeds 0 (clean) and 2 (depth noise).

Run once from a checkout of main before the cluttered rooms and the person path existed (5c8370e^):
    PYTHONPATH=<that checkout> python tests/mapper/_make_replica_golden.py OUT.npz
Arrays, not hashes: the renders' last bits follow the CPU's SIMD paths (an AVX-512 machine hashes differently from
an AVX2 one), so the test compares them with tolerances that a moved object or a changed colour cannot pass.
"""
from __future__ import annotations

import sys

import numpy as np

from mapper.sim import camera_trajectory, make_scene, render_frames
from mapper.sim._scene import ground_truth_objects

ROOMS = ("office", "living", "bedroom")
SEEDS = (0, 2)


def golden_arrays() -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    for name in ROOMS:
        for seed in SEEDS:
            scene = make_scene(name, seed=seed)
            k = f"{name}_{seed}"
            out[f"{name}_trajectory"] = camera_trajectory(scene, 300)[::5]   # the loop does not depend on the seed
            gts = ground_truth_objects(scene)
            out[f"{k}_labels"] = np.array([g.label for g in gts])
            out[f"{k}_boxes"] = np.array([[g.min, g.max] for g in gts], dtype=np.float64)
            frames = list(render_frames(scene, frames=6, width=40, height=30, seed=seed, depth_noise=bool(seed)))
            out[f"{k}_rgb"] = np.stack([f.rgb for f in frames])
            out[f"{k}_depth_m"] = np.stack([f.depth_m for f in frames])
            out[f"{k}_instances"] = np.stack([f.instances for f in frames])
    return out


if __name__ == "__main__":
    np.savez_compressed(sys.argv[1], **golden_arrays())
