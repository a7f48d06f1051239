"""The hand-held camera path: one smooth closed loop per log, whatever the frame count.

The camera circles an ellipse around the room centre at ~1.35 m with sinusoidal bobbing and small hand shake,
and looks outwards at the walls (where the furniture stands), turned towards the direction of travel by a lead
angle that swings once per loop, pitched down ~17 degrees with a slow nod and a little roll.
At 300 frames consecutive poses differ by <= ~3 cm and ~2 degrees.
"""
from __future__ import annotations

import numpy as np

from ._scene import Scene
from mapstore import look_at

FPS = 30.0
START_NS = 1_700_000_000 * 10**9


def stamps_ns(frames: int) -> np.ndarray:
    """(frames,) int64 stamps at 30 Hz."""
    return START_NS + np.round(np.arange(frames) * (1e9 / FPS)).astype(np.int64)



def camera_positions_targets(scene: Scene, frames: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Camera positions (F, 3), look-at targets (F, 3) and roll angles (F,) for the loop sampled at F frames."""
    path = scene.path
    s = np.arange(frames) / max(frames, 1)
    th = 2 * np.pi * s
    cx, cy = path.center
    ax, ay = path.radii
    # Hand shake: a few incommensurate low-amplitude harmonics of the loop (smooth, so bounded per-frame motion).
    shake = lambda k, a, ph: a * np.sin(k * th + ph)
    pos = np.stack([
        cx + ax * np.cos(th) + shake(7, 0.02, 0.3) + shake(13, 0.006, 1.1),
        cy + ay * np.sin(th) + shake(9, 0.02, 2.0) + shake(11, 0.006, 0.4),
        path.height_m + shake(4, 0.08, 0.0) + shake(10, 0.01, 0.7),
    ], axis=1)
    yaw = th + path.lead_rad + path.swing_rad * np.sin(th + path.swing_phase_rad)
    pitch = path.pitch_rad + 0.1 * np.sin(3 * th + 1.0)
    view = np.stack([np.cos(yaw) * np.cos(pitch), np.sin(yaw) * np.cos(pitch), np.sin(pitch)], axis=1)
    tgt = pos + view
    roll = 0.04 * np.sin(5 * th + 0.2)
    return pos, tgt, roll


def camera_trajectory(scene: Scene, frames: int) -> np.ndarray:
    """(frames, 4, 4) float64 world_from_camera (optical frame) poses of the loop."""
    pos, tgt, roll = camera_positions_targets(scene, frames)
    return np.stack([look_at(p, t, roll_rad=r) for p, t, r in zip(pos, tgt, roll)]) if frames else np.zeros((0, 4, 4))
