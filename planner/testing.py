"""Synthetic point-cloud scenes (dense points on walls, floors, pillars) for the planner's tests and benchmark.

Every scene is plain arrays: means (N, 3) float32 metres, world (z-up), opacities (N,), camera positions (C, 3),
bounds, and named object boxes. Walls are solid slabs sampled on a lattice finer than the planner's voxels, so every
voxel a wall covers holds centres (like a dense splat map).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True, eq=False)
class Scene:
    name: str
    means: np.ndarray            # (N, 3) float32 metres, world
    opacities: np.ndarray        # (N,) float32
    cameras_xyz: np.ndarray      # (C, 3) float64 metres, world
    bounds_min: np.ndarray       # (3,)
    bounds_max: np.ndarray       # (3,)
    solids: list = field(default_factory=list)     # [(lo (3,), hi (3,))] ground-truth solid boxes
    objects: dict = field(default_factory=dict)    # name -> (lo (3,), hi (3,))

    def distance_to_solids(self, xyz: np.ndarray, *, skip_floor: bool = False) -> np.ndarray:
        """(M, 3) points -> (M,) Euclidean distance (metres) to the nearest ground-truth solid box (0 inside).

        skip_floor: ignore the floor slab (solids[0]), for robots standing on it."""
        p = np.asarray(xyz, np.float64).reshape(-1, 3)
        best = np.full(len(p), np.inf)
        for lo, hi in self.solids[1 if skip_floor else 0:]:
            d = np.linalg.norm(np.maximum(np.maximum(lo - p, p - hi), 0.0), axis=1)
            best = np.minimum(best, d)
        return best


def box_points(lo, hi, spacing_m: float, *, rng: np.random.Generator, jitter_m: float = 0.0) -> np.ndarray:
    """Lattice points filling the solid box [lo, hi] (3,) every spacing_m (at least one layer per axis)."""
    axes = [np.arange(a + 0.5 * spacing_m, max(b, a + spacing_m) , spacing_m) for a, b in zip(lo, hi)]
    axes = [ax if len(ax) else np.array([0.5 * (a + b)]) for ax, a, b in zip(axes, lo, hi)]
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    if jitter_m:
        pts = pts + rng.normal(0.0, jitter_m, pts.shape)
    return pts


def _room(name: str, size_xyz, solids_extra, cameras, objects, *, spacing_m: float, seed: int,
          ceiling: bool = True, wall_m: float = 0.1) -> Scene:
    rng = np.random.default_rng(seed)
    sx, sy, sz = size_xyz
    t = wall_m
    solids = [
        (np.array([0.0, 0.0, -t]), np.array([sx, sy, 0.0])),          # floor slab, top at z = 0
        (np.array([-t, 0.0, -t]), np.array([0.0, sy, sz])),           # walls
        (np.array([sx, 0.0, -t]), np.array([sx + t, sy, sz])),
        (np.array([-t, -t, -t]), np.array([sx + t, 0.0, sz])),
        (np.array([-t, sy, -t]), np.array([sx + t, sy + t, sz])),
    ]
    if ceiling:
        solids.append((np.array([-t, -t, sz]), np.array([sx + t, sy + t, sz + t])))
    solids += [(np.asarray(a, np.float64), np.asarray(b, np.float64)) for a, b in solids_extra]
    # The floor is a thin dense sheet at its top surface (as a splat map sees it), the rest are solid.
    parts = [box_points(np.array([0.0, 0.0, -0.01]), np.array([sx, sy, 0.0]), spacing_m, rng=rng)]
    parts += [box_points(lo, hi, spacing_m, rng=rng) for lo, hi in solids[1:]]
    means = np.concatenate(parts).astype(np.float32)
    opac = np.full(len(means), 0.9, np.float32)
    pad = 0.3
    return Scene(name=name, means=means, opacities=opac, cameras_xyz=np.asarray(cameras, np.float64),
                 bounds_min=np.array([-t - pad, -t - pad, -t - pad]),
                 bounds_max=np.array([sx + t + pad, sy + t + pad, sz + t + pad]),
                 solids=solids, objects={k: (np.asarray(a, np.float64), np.asarray(b, np.float64)) for k, (a, b) in objects.items()})


def door_room(*, spacing_m: float = 0.05, seed: int = 0, door_y=(1.5, 2.5)) -> Scene:
    """6 x 4 x 2.5 m room split by a wall at x = 3 with a 1 m wide, 2 m high door at y in door_y; a box 'crate' in
    the far half at (5, 1)."""
    y0, y1 = door_y
    wall = [((2.95, 0.0, 0.0), (3.05, y0, 2.5)), ((2.95, y1, 0.0), (3.05, 4.0, 2.5)), ((2.95, y0, 2.0), (3.05, y1, 2.5))]
    crate = ((4.8, 0.8, 0.0), (5.2, 1.2, 0.6))
    cams = [(1.0, 1.0, 1.2), (1.5, 3.0, 1.2), (2.5, 2.0, 1.2), (3.5, 2.0, 1.2), (4.5, 3.0, 1.2), (5.0, 2.0, 1.2)]
    return _room("door_room", (6.0, 4.0, 2.5), wall + [crate], cams, {"crate": crate}, spacing_m=spacing_m, seed=seed)


def pillar_room(*, spacing_m: float = 0.05, seed: int = 0) -> Scene:
    """5 x 4 x 2.5 m room with a 0.6 m square pillar in the middle and a low box 'stool' behind it."""
    pillar = ((2.2, 1.7, 0.0), (2.8, 2.3, 2.5))
    stool = ((4.0, 1.8, 0.0), (4.4, 2.2, 0.45))
    cams = [(0.8, 2.0, 1.2), (2.5, 0.7, 1.2), (2.5, 3.3, 1.2), (4.2, 3.0, 1.2), (4.2, 1.0, 1.2)]
    return _room("pillar_room", (5.0, 4.0, 2.5), [pillar, stool], cams, {"stool": stool, "pillar": pillar},
                 spacing_m=spacing_m, seed=seed)


def sealed_room(*, spacing_m: float = 0.05, seed: int = 0) -> Scene:
    """6 x 4 x 2.5 m room with a closed closet (walls and roof) at x in [4, 5.6], y in [1, 3]; a 'safe' inside it."""
    t = 0.1
    closet = [((4.0, 1.0, 0.0), (4.0 + t, 3.0, 2.2)), ((5.6 - t, 1.0, 0.0), (5.6, 3.0, 2.2)),
              ((4.0, 1.0, 0.0), (5.6, 1.0 + t, 2.2)), ((4.0, 3.0 - t, 0.0), (5.6, 3.0, 2.2)),
              ((4.0, 1.0, 2.2 - t), (5.6, 3.0, 2.2))]
    safe = ((4.6, 1.8, 0.0), (5.0, 2.2, 0.5))
    cams = [(1.0, 1.0, 1.2), (1.0, 3.0, 1.2), (3.0, 2.0, 1.2), (5.0, 0.5, 1.2), (5.0, 3.5, 1.2)]
    return _room("sealed_room", (6.0, 4.0, 2.5), closet + [safe], cams, {"safe": safe}, spacing_m=spacing_m, seed=seed)


SCENES = {"door_room": door_room, "pillar_room": pillar_room, "sealed_room": sealed_room}
