"""CPU ray casting of a Scene with open3d's RaycastingScene: colour, depth, instance ids per pixel.

One `cast_rays` call per frame covers every pixel. Ray directions are built in the camera optical frame as
`((u - cx) / fx, (v - cy) / fy, 1)` (pixel centres at integer (u, v)), rotated into the world, *not* normalised:
RaycastingScene measures `t_hit` in units of the direction's length, so `t_hit` is directly the optical-axis
depth z (the ray distance would be `t_hit * |d|`).
"""
from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass

import numpy as np
import open3d as o3d

from mapstore import Intrinsics

from ._scene import Scene, SceneMesh, build_mesh
from ._sensor import SensorTraits, _view_cos, exposure_gains, sensor_frame
from ._texture import albedo
from ._trajectory import stamps_ns
from ._walk import scene_trajectory

HFOV_DEG = 62.0
DEPTH_RANGE_M = (0.35, 5.0)     # Kinect-like valid range, applied only with depth noise


def intrinsics_for(*, width: int, height: int) -> Intrinsics:
    """Pinhole intrinsics with a 62 degree horizontal FOV, square pixels, principal point at the image centre
    ((W - 1) / 2, (H - 1) / 2 with pixel centres at integers)."""
    fx = (width / 2.0) / math.tan(math.radians(HFOV_DEG) / 2.0)
    return Intrinsics(fx=fx, fy=fx, cx=(width - 1) / 2.0, cy=(height - 1) / 2.0, width=int(width), height=int(height))


@dataclass(frozen=True)
class SimFrame:
    """One rendered frame.

    rgb: (H, W, 3) uint8; depth_m: (H, W) float32 optical-axis depth in metres, 0 = invalid;
    instances: (H, W) uint16 object ids, 0 = room shell / none; world_from_camera: (4, 4) float64, optical frame;
    labels: instance id -> label of every object in the scene. With an unregistered offset depth camera
    (SensorTraits), depth_m is in the depth optical frame, whose pinhole is depth_intrinsics.
    """

    index: int
    stamp_ns: int
    rgb: np.ndarray
    depth_m: np.ndarray
    instances: np.ndarray
    world_from_camera: np.ndarray
    labels: Mapping[int, str]
    depth_intrinsics: Intrinsics | None = None    # None: depth is in the colour optical frame; else its own frame


@dataclass(frozen=True)
class RayHits:
    """Per-pixel first hits: depth_m (H, W) float32 (0 = miss), instances (H, W) uint16, points (H, W, 3)
    float64 world, normals (H, W, 3) float64 world facing the camera, material (H, W) int32 (-1 = miss)."""

    depth_m: np.ndarray
    instances: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    material: np.ndarray


class Renderer:
    """Ray casts and shades one Scene; build once, render many poses."""

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self.mesh: SceneMesh = build_mesh(scene)
        self._rc = o3d.t.geometry.RaycastingScene()
        self._rc.add_triangles(o3d.core.Tensor(self.mesh.vertices), o3d.core.Tensor(self.mesh.triangles))
        self._colors = np.array([m.color for m in self.mesh.materials], dtype=np.float64)

    def cast(self, world_from_camera: np.ndarray, intrinsics: Intrinsics) -> RayHits:
        """First hits of every pixel's ray (one batched cast); depth is the optical-axis z."""
        h, w = intrinsics.height, intrinsics.width
        u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
        d_cam = np.stack([(u - intrinsics.cx) / intrinsics.fx, (v - intrinsics.cy) / intrinsics.fy,
                          np.ones_like(u)], axis=-1)
        rot = np.asarray(world_from_camera[:3, :3], dtype=np.float64)
        origin = np.asarray(world_from_camera[:3, 3], dtype=np.float64)
        return self.cast_rays(np.broadcast_to(origin, d_cam.shape), d_cam @ rot.T)

    def cast_rays(self, origins: np.ndarray, directions: np.ndarray) -> RayHits:
        """First hits of arbitrary rays: origins, directions (..., 3) world. `depth_m` is the hit parameter t in
        units of each direction's length (the optical z when directions have unit camera-z component)."""
        d_world = np.asarray(directions, dtype=np.float64)
        origins = np.broadcast_to(np.asarray(origins, dtype=np.float64), d_world.shape)
        rays = np.concatenate([origins, d_world], axis=-1).astype(np.float32)
        res = self._rc.cast_rays(o3d.core.Tensor(np.ascontiguousarray(rays)))
        t = res["t_hit"].numpy()
        prim = res["primitive_ids"].numpy()
        hit = np.isfinite(t)
        prim_safe = np.where(hit, prim, 0).astype(np.int64)
        depth = np.where(hit, t, 0.0).astype(np.float32)
        inst = np.where(hit, self.mesh.tri_instance[prim_safe], 0).astype(np.uint16)
        mat = np.where(hit, self.mesh.tri_material[prim_safe], -1).astype(np.int32)
        points = origins + d_world * np.where(hit, t, 0.0)[..., None]
        n = res["primitive_normals"].numpy().astype(np.float64)
        n /= np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-12)
        # Closed surfaces are only ever seen from outside, so turning the normal towards the viewer equals the
        # outward normal and keeps shading view-independent (and makes winding order irrelevant).
        flip = np.sum(n * d_world, axis=-1) > 0
        n[flip] *= -1
        return RayHits(depth, inst, points, n, mat)

    def shade(self, hits: RayHits) -> np.ndarray:
        """(..., 3) uint8 colour of the hits (..., ): textured albedo times (ambient + Lambert of each light)."""
        rgb = np.clip(self.shade_value(hits), 0.0, 1.0)
        return np.round(rgb * 255.0).astype(np.uint8)

    def shade_value(self, hits: RayHits) -> np.ndarray:
        """(..., 3) float64 shaded value before the 8-bit sensor (display-referred, may exceed 1; 0 on misses)."""
        scene = self.scene
        shape = hits.depth_m.shape
        h, w = int(np.prod(shape[:-1])) if len(shape) > 1 else 1, shape[-1]
        pts = hits.points.reshape(-1, 3)
        nrm = hits.normals.reshape(-1, 3)
        mat = hits.material.reshape(-1)
        alb = np.zeros((h * w, 3))
        for m in np.unique(mat[mat >= 0]):
            sel = np.nonzero(mat == m)[0]
            material = self.mesh.materials[int(m)]
            alb[sel] = albedo(material.texture, pts[sel], np.asarray(material.color), material.color2,
                              material.scale, scene.texture_seed * 1009 + _kind_salt(material.texture))
        light = np.full(h * w, scene.ambient)
        for lt in scene.lights:
            if lt.position is not None:
                to = np.asarray(lt.position) - pts
                dist = np.linalg.norm(to, axis=1)
                lam = np.sum(nrm * to, axis=1) / np.maximum(dist, 1e-9)
                light += lt.intensity * np.clip(lam, 0, None) / (1.0 + (dist / lt.falloff_m) ** 2)
            else:
                d = -np.asarray(lt.direction, dtype=np.float64)
                d /= np.linalg.norm(d)
                light += lt.intensity * np.clip(nrm @ d, 0, None)
        rgb = alb * light[:, None]
        rgb[mat < 0] = 0.0
        return rgb.reshape(shape + (3,))

    def albedo_luminance(self, hits: RayHits) -> np.ndarray:
        """(...) base-colour luminance of each hit's material (0 on misses): what an IR return scales with."""
        lum = self._colors @ np.array([0.2126, 0.7152, 0.0722])
        return np.where(hits.material >= 0, lum[np.maximum(hits.material, 0)], 0.0)


def _kind_salt(kind: str) -> int:
    # Stable across processes (str hash is salted per process).
    return sum((i + 1) * ord(ch) for i, ch in enumerate(kind))


def kinect_noise(depth_m: np.ndarray, view_cos: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Kinect-like corruption of a clean depth image (H, W) float32 metres; view_cos (H, W): cosine between
    each pixel's ray and the surface normal.

    Axial Gaussian noise sigma = 0.0012 + 0.0019 (z - 0.4)^2 m; disparity quantisation (1/8 px at a 0.075 m x
    fx=580 px baseline-focal product); dropouts at depth discontinuities (50 %), at grazing angles (cos < 0.15)
    and random holes (0.5 % of pixels, grown to 2x2 blobs); zero outside 0.35-5 m.
    """
    z = depth_m.astype(np.float64)
    valid = z > 0
    sigma = 0.0012 + 0.0019 * (z - 0.4) ** 2
    zn = z + rng.standard_normal(z.shape) * sigma
    bf = 0.075 * 580.0
    disp = np.where(valid, bf / np.maximum(zn, 1e-6), 0.0)
    disp_q = np.round(disp * 8.0) / 8.0
    zq = np.where(disp_q > 0, bf / np.maximum(disp_q, 1e-9), 0.0)
    # depth discontinuities: any 4-neighbour differs by more than 6 % of the depth
    pad = np.pad(z, 1, mode="edge")
    jump = np.zeros_like(z, dtype=bool)
    for dy, dx in ((0, 1), (2, 1), (1, 0), (1, 2)):
        jump |= np.abs(pad[dy:dy + z.shape[0], dx:dx + z.shape[1]] - z) > 0.06 * z
    drop = (jump & (rng.random(z.shape) < 0.5)) | (np.abs(view_cos) < 0.15)
    seeds = rng.random(z.shape) < 0.005
    holes = seeds.copy()
    holes[1:, :] |= seeds[:-1, :]
    holes[:, 1:] |= seeds[:, :-1]
    holes[1:, 1:] |= seeds[:-1, :-1]
    drop |= holes
    out = np.where(valid & ~drop & (zq >= DEPTH_RANGE_M[0]) & (zq <= DEPTH_RANGE_M[1]), zq, 0.0)
    return out.astype(np.float32)


def render_frames(scene: Scene, *, frames: int = 300, width: int = 160, height: int = 120, seed: int = 0,
                  depth_noise: bool = False, path: str | None = None,
                  traits: SensorTraits | None = None) -> Iterator[SimFrame]:
    """Render the scene along its camera path (`path`: "loop", "person", None = the scene's default; _walk)
    sampled at `frames` poses (30 Hz stamps).

    `seed` drives only the depth noise and the sensor traits (per-frame generators, so frame k is the same whether
    or not the earlier frames were rendered); the scene's own seed is fixed by make_scene. `traits`: a
    `SensorTraits` (None or all off: the clean frames, exactly as without it).
    """
    renderer = Renderer(scene)
    intr = intrinsics_for(width=width, height=height)
    poses = scene_trajectory(scene, frames, path)
    stamps = stamps_ns(frames)
    labels = dict(scene.labels)
    sensor = traits is not None and traits.enabled
    gains = exposure_gains(frames, seed) if sensor and traits.exposure_drift else None
    for k in range(frames):
        if sensor:
            rgb, depth, inst, dk = sensor_frame(renderer, poses, k, intr, traits, seed=seed, gains=gains,
                                                legacy_noise=kinect_noise if depth_noise else None)
            yield SimFrame(index=k, stamp_ns=int(stamps[k]), rgb=rgb, depth_m=depth, instances=inst,
                           world_from_camera=poses[k].copy(), labels=labels, depth_intrinsics=dk)
            continue
        pose = poses[k]
        hits = renderer.cast(pose, intr)
        rgb = renderer.shade(hits)
        depth = hits.depth_m
        if depth_noise:
            depth = kinect_noise(depth, _view_cos(hits, pose[:3, 3]),
                                 np.random.default_rng([int(seed) & 0xFFFFFFFF, k, 7]))
        yield SimFrame(index=k, stamp_ns=int(stamps[k]), rgb=rgb, depth_m=depth, instances=hits.instances,
                       world_from_camera=pose.copy(), labels=labels)
