"""The hand-held camera paths (`mapper simulate --path`): `loop` (the default) is one smooth closed loop per log,
whatever the frame count; `laps`, `figure8` and `outback` are long paths that come back to the same places after a
long gap (loop closure has something to close), at a pace that does not depend on the frame count.

`loop`: the camera circles an ellipse around the room centre at ~1.35 m with sinusoidal bobbing and small hand shake,
and looks outwards at the walls (where the furniture stands), turned towards the direction of travel by a lead
angle that swings once per loop, pitched down ~17 degrees with a slow nod and a little roll.
At 300 frames consecutive poses differ by <= ~3 cm and ~2 degrees.

`laps`: that loop driven round once per 300 frames, its size (100 -> 75 -> 100 %), height (+-12 cm) and heading
lead (+-0.25 rad) drifting slowly over the whole log, so every lap sees the same furniture from a slightly different
place. `figure8`: a figure-eight through the room centre (one per 540 frames), looking along the direction of travel
with a swing, so the crossing is revisited from the same two headings. `outback`: up and down the room's long axis
on a narrow ellipse (one round trip per 480 frames), looking ahead, turning round at each end: the way out and the way
back see opposite walls, each seen again on the next trip.
"""
from __future__ import annotations

import numpy as np

from ._errors import SimulateOptionError
from ._scene import Scene
from mapstore import look_at

FPS = 30.0
START_NS = 1_700_000_000 * 10**9


def stamps_ns(frames: int) -> np.ndarray:
    """(frames,) int64 stamps at 30 Hz."""
    return START_NS + np.round(np.arange(frames) * (1e9 / FPS)).astype(np.int64)



LOOP_PATHS = ("loop", "laps", "figure8", "outback")   # the hand-held paths here (_walk adds "person")
FRAMES_PER_LAP = 300        # laps
FRAMES_PER_EIGHT = 540      # figure8
FRAMES_PER_TRIP = 480       # outback


def camera_positions_targets(scene: Scene, frames: int, path: str = "loop") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Camera positions (F, 3), look-at targets (F, 3) and roll angles (F,) of `path` (LOOP_PATHS) sampled at F frames."""
    if path == "laps":
        return _laps(scene, frames)
    if path == "figure8":
        return _along_travel(scene, frames, eight=True)
    if path == "outback":
        return _along_travel(scene, frames, eight=False)
    if path != "loop":
        raise SimulateOptionError("path", path, f"choose one of {', '.join(LOOP_PATHS)}")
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
    return pos, _targets(pos, yaw, pitch), 0.04 * np.sin(5 * th + 0.2)


def _shaken(th: np.ndarray, pos: np.ndarray) -> np.ndarray:
    """pos (F, 3) plus the loop's hand shake, th (F,) the path angle (radians, one turn per lap)."""
    shake = lambda k, a, ph: a * np.sin(k * th + ph)  # noqa: E731
    return pos + np.stack([shake(7, 0.02, 0.3) + shake(13, 0.006, 1.1), shake(9, 0.02, 2.0) + shake(11, 0.006, 0.4),
                           shake(4, 0.08, 0.0) + shake(10, 0.01, 0.7)], axis=1)


def _targets(pos: np.ndarray, yaw: np.ndarray, pitch: np.ndarray) -> np.ndarray:
    return pos + np.stack([np.cos(yaw) * np.cos(pitch), np.sin(yaw) * np.cos(pitch), np.sin(pitch)], axis=1)


def _laps(scene: Scene, frames: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    path = scene.path
    k = np.arange(frames, dtype=np.float64)
    th = 2 * np.pi * k / FRAMES_PER_LAP
    s = k / max(frames - 1, 1)                      # 0 -> 1 over the whole log: the slow drift between laps
    size = 1.0 - 0.25 * np.sin(np.pi * s) ** 2
    cx, cy = path.center
    ax, ay = path.radii
    pos = _shaken(th, np.stack([cx + size * ax * np.cos(th), cy + size * ay * np.sin(th),
                                np.full(frames, path.height_m) + 0.12 * np.sin(2 * np.pi * s)], axis=1))
    yaw = th + path.lead_rad + 0.25 * np.sin(3 * np.pi * s) + path.swing_rad * np.sin(th + path.swing_phase_rad)
    pitch = path.pitch_rad + 0.1 * np.sin(3 * th + 1.0)
    return pos, _targets(pos, yaw, pitch), 0.04 * np.sin(5 * th + 0.2)


def _along_travel(scene: Scene, frames: int, *, eight: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """figure8 (eight=True) or outback: the heading follows the direction of travel (a swing on top)."""
    path = scene.path
    k = np.arange(frames, dtype=np.float64)
    th = 2 * np.pi * k / (FRAMES_PER_EIGHT if eight else FRAMES_PER_TRIP)
    cx, cy = path.center
    ax, ay = path.radii
    if eight:       # lemniscate of Gerono: crosses the centre twice per turn, heading (ax, +-ay) there
        a, b = 1.1 * ax, 1.6 * ay
        x, y = a * np.sin(th), 0.5 * b * np.sin(2 * th)
        dx, dy = a * np.cos(th), b * np.cos(2 * th)
    else:           # a narrow ellipse along the long axis, start at its west end
        a, b = 1.25 * ax, 0.75 * ay
        x, y = -a * np.cos(th), -b * np.sin(th)
        dx, dy = a * np.sin(th), -b * np.cos(th)
    travel = np.unwrap(np.arctan2(dy, dx))
    pos = _shaken(th, np.stack([cx + x, cy + y, np.full(frames, path.height_m)], axis=1))
    yaw = travel + 0.3 * np.sin(2 * th + path.swing_phase_rad)
    pitch = path.pitch_rad + 0.1 * np.sin(3 * th + 1.0)
    return pos, _targets(pos, yaw, pitch), 0.04 * np.sin(5 * th + 0.2)


def camera_trajectory(scene: Scene, frames: int, path: str = "loop") -> np.ndarray:
    """(frames, 4, 4) float64 world_from_camera (optical frame) poses of `path` (LOOP_PATHS; default the one loop)."""
    pos, tgt, roll = camera_positions_targets(scene, frames, path)
    return np.stack([look_at(p, t, roll_rad=r) for p, t, r in zip(pos, tgt, roll)]) if frames else np.zeros((0, 4, 4))
