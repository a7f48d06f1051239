"""A person's camera path: walking through the room from stop to stop, pausing to look around and down.

The camera is held at eye height (`WalkPath.eye_height_m`, 1.2-1.7 m), bobbing ~1 cm with each step. Between two
stops it walks a straight line with a smooth speed profile (still at both ends, cruising in the middle), turning
its gaze from the last stop's point of interest to the next one while glancing towards where it is going; at a
stop it looks at the stop's point (down at a counter, across at a shelf) and glances either side of it. The
whole walk is spread over the frames asked for, whatever their number; `person_trajectory` gives the poses.

Frames: stops and poses are in the world frame; poses are world_from_camera in the optical frame (look_at).
"""
from __future__ import annotations

import numpy as np

from mapstore import look_at

from ._errors import SimulateOptionError
from ._scene import Scene, WalkPath
from ._trajectory import LOOP_PATHS, camera_trajectory

PATHS: tuple[str, ...] = (*LOOP_PATHS, "person")
RAMP = 0.25           # fraction of a walk spent speeding up (and the same slowing down)
STEP_M = 0.65         # one step: one bob of the camera
BOB_M = 0.012
LEAD = 0.2           # share of the angle to the travel direction the gaze turns towards mid-walk


def _speed_profile(n: int) -> np.ndarray:
    """(n + 1,) progress in [0, 1] of one walk at n + 1 evenly spaced times: raised-cosine speed ramps of RAMP
    at both ends, constant speed between (peak speed 1 / (1 - RAMP) of the mean)."""
    u = np.linspace(0.0, 1.0, 4096)
    v = np.ones_like(u)
    up = u < RAMP
    down = u > 1.0 - RAMP
    v[up] = 0.5 - 0.5 * np.cos(np.pi * u[up] / RAMP)
    v[down] = 0.5 - 0.5 * np.cos(np.pi * (1.0 - u[down]) / RAMP)
    s = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]))])
    s /= s[-1]
    return np.interp(np.linspace(0.0, 1.0, n + 1), u, s)


def _wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def _gaze(eye: np.ndarray, look) -> tuple[float, float]:
    """Yaw and pitch (radians) of the ray from `eye` (3,) to `look` (3,)."""
    d = np.asarray(look, dtype=np.float64) - eye
    return float(np.arctan2(d[1], d[0])), float(np.arctan2(d[2], np.hypot(d[0], d[1])))


def walk_timeline(walk: WalkPath, frames: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per frame: floor position (F, 2), yaw (F,), pitch (F,) and distance walked so far (F,) in metres.

    The walk's own duration (dwell times plus walking at `speed_m_s`) is stretched over `frames` frames.
    """
    stops = walk.stops
    eye_z = walk.eye_height_m
    # segments: ("dwell", i) and ("walk", i) (stop i -> i + 1), each with its duration in seconds
    gazes = [_gaze(np.array([*st.at, eye_z]), st.look) for st in stops]
    segments: list[tuple[str, int, float]] = []
    for i, st in enumerate(stops):
        if st.dwell_s > 0:
            # glancing either side and back (a sine of amplitude glance_rad): no faster than turn_rad_s either
            segments.append(("dwell", i, max(float(st.dwell_s), 2 * np.pi * st.glance_rad / walk.turn_rad_s)))
        if i + 1 < len(stops):
            dist = float(np.hypot(*(np.subtract(stops[i + 1].at, st.at))))
            turn = abs(float(_wrap(gazes[i + 1][0] - gazes[i][0])))
            travel = float(np.arctan2(*np.subtract(stops[i + 1].at, st.at)[::-1]))
            turn += 2 * LEAD * min(abs(float(_wrap(travel - gazes[i][0]))) + turn, np.pi / 2)   # glance ahead, back
            # a long turn slows the walk down: no faster than turn_rad_s (what keeps frames trackable)
            segments.append(("walk", i, max(dist / walk.speed_m_s, turn / walk.turn_rad_s)))
    total = sum(d for _, _, d in segments)
    t = np.linspace(0.0, total, frames) if frames > 1 else np.zeros(frames)
    bounds = np.concatenate([[0.0], np.cumsum([d for _, _, d in segments])])
    pos = np.zeros((frames, 2))
    yaw = np.zeros(frames)
    pitch = np.zeros(frames)
    walked = np.zeros(frames)
    walked_before = np.concatenate([[0.0], np.cumsum([np.hypot(*np.subtract(stops[i + 1].at, stops[i].at))
                                                      for i in range(len(stops) - 1)])])
    profile = _speed_profile(4096)
    seg = np.clip(np.searchsorted(bounds, t, side="right") - 1, 0, len(segments) - 1)
    for k in range(frames):
        kind, i, dur = segments[seg[k]]
        u = (t[k] - bounds[seg[k]]) / dur if dur > 0 else 1.0
        y0, p0 = gazes[i]
        if kind == "dwell":
            g = stops[i].glance_rad
            pos[k] = stops[i].at
            yaw[k] = y0 + g * np.sin(2 * np.pi * u)
            pitch[k] = p0 + 0.25 * g * np.sin(4 * np.pi * u)
            walked[k] = walked_before[i]
        else:
            s = float(np.interp(u, np.linspace(0, 1, len(profile)), profile))
            a, b = np.asarray(stops[i].at), np.asarray(stops[i + 1].at)
            pos[k] = a + s * (b - a)
            y1, p1 = gazes[i + 1]
            turn = float(_wrap(y1 - y0))
            blend = y0 + s * turn
            # the travel direction relative to the gaze, unwrapped along the walk (continuous in s)
            ahead = float(_wrap(float(np.arctan2(*(b - a)[::-1])) - y0)) - s * turn
            lead = LEAD * np.sin(np.pi * s) * float(np.clip(ahead, -np.pi / 2, np.pi / 2))
            yaw[k] = blend + lead
            pitch[k] = p0 + s * (p1 - p0) + 0.15 * np.sin(np.pi * s)   # eyes up a little while walking
            walked[k] = walked_before[i] + s * float(np.linalg.norm(b - a))
    return pos, yaw, pitch, walked


def person_positions_targets(scene: Scene, frames: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Camera positions (F, 3), look-at targets (F, 3) and roll angles (F,) of the scene's walk at F frames."""
    walk = scene.walk
    if walk is None:
        raise SimulateOptionError("path", "person", f"scene {scene.name!r} has no person walk; use --path loop")
    xy, yaw, pitch, walked = walk_timeline(walk, frames)
    tau = np.linspace(0.0, 2 * np.pi, frames) if frames > 1 else np.zeros(frames)
    # hand shake: small incommensurate harmonics of the whole walk (smooth: bounded per-frame motion)
    shake = lambda k, a, ph: a * np.sin(k * tau + ph)
    z = walk.eye_height_m + BOB_M * np.sin(2 * np.pi * walked / STEP_M) + shake(3, 0.015, 0.4) + shake(7, 0.004, 1.3)
    pos = np.stack([xy[:, 0] + shake(5, 0.006, 0.2), xy[:, 1] + shake(6, 0.006, 2.1), z], axis=1)
    yaw = yaw + shake(9, 0.01, 0.5)
    view = np.stack([np.cos(yaw) * np.cos(pitch), np.sin(yaw) * np.cos(pitch), np.sin(pitch)], axis=1)
    roll = 0.03 * np.sin(4 * tau + 0.7)
    return pos, pos + view, roll


def person_trajectory(scene: Scene, frames: int) -> np.ndarray:
    """(frames, 4, 4) float64 world_from_camera (optical frame) poses of the scene's person walk."""
    if not frames:
        return np.zeros((0, 4, 4))
    pos, tgt, roll = person_positions_targets(scene, frames)
    return np.stack([look_at(p, t, roll_rad=r) for p, t, r in zip(pos, tgt, roll)])


def scene_trajectory(scene: Scene, frames: int, path: str | None = None) -> np.ndarray:
    """(frames, 4, 4) poses of the named path (PATHS: "loop", the long revisiting "laps" / "figure8" / "outback",
    "person"; None = the scene's default path)."""
    name = scene.default_path if path is None else path
    if name in LOOP_PATHS:
        return camera_trajectory(scene, frames, name)
    if name == "person":
        return person_trajectory(scene, frames)
    raise SimulateOptionError("path", name, f"choose one of {', '.join(PATHS)}")
