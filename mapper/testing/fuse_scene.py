"""Synthetic RGB-D scenes for testing and benchmarking fusion without the simulator: boxes and spheres in a room.

A numpy ray caster renders depth (metres, z along the optical axis) and instance ids (0 = room) from camera poses;
detections come from the instance image like the annotations backend, optionally with segmentation bleed and depth
noise (Gaussian noise and 'flying pixels' at depth discontinuities) so the robustness paths are exercised.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from mapstore import Intrinsics

from ..segment import Detection
from mapstore import look_at


# The real types: fusion is tested with what the segmenter and the map store hand it.
SynthDetection = Detection
SynthIntrinsics = Intrinsics


@dataclass(frozen=True)
class Shape:
    """A box (lo, hi corners) or a sphere (centre lo, radius hi[0]) of one instance."""

    instance_id: int
    label: str
    kind: str
    lo: tuple
    hi: tuple


@dataclass
class Scene:
    shapes: list[Shape]
    room_min: tuple = (-3.0, -3.0, 0.0)
    room_max: tuple = (3.0, 3.0, 2.6)
    labels: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.labels = {s.instance_id: s.label for s in self.shapes}

    def gt_boxes(self) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        """instance id -> (min, max) of the union of its shapes."""
        out: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        for s in self.shapes:
            if s.kind == "box":
                lo, hi = np.array(s.lo, float), np.array(s.hi, float)
            else:
                c, r = np.array(s.lo, float), float(s.hi[0])
                lo, hi = c - r, c + r
            if s.instance_id in out:
                a, b = out[s.instance_id]
                lo, hi = np.minimum(a, lo), np.maximum(b, hi)
            out[s.instance_id] = (lo, hi)
        return out


def box(instance_id: int, label: str, lo, hi) -> Shape:
    return Shape(instance_id, label, "box", tuple(map(float, lo)), tuple(map(float, hi)))


def sphere(instance_id: int, label: str, center, radius: float) -> Shape:
    return Shape(instance_id, label, "sphere", tuple(map(float, center)), (float(radius), 0.0, 0.0))



def orbit_poses(n: int, *, center=(0.0, 0.0, 0.5), radius: float = 2.5, height: float = 1.4,
                start_deg: float = 0.0, span_deg: float = 360.0) -> list[np.ndarray]:
    out = []
    for i in range(n):
        a = np.deg2rad(start_deg + span_deg * i / (n if span_deg >= 360 else max(n - 1, 1)))
        eye = (center[0] + radius * np.cos(a), center[1] + radius * np.sin(a), height)
        out.append(look_at(eye, center))
    return out


def _ray_box(o, d, lo, hi):
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / np.where(d == 0, 1e-12, d)
        t1 = (np.asarray(lo) - o) * inv
        t2 = (np.asarray(hi) - o) * inv
    tnear = np.minimum(t1, t2).max(axis=1)
    tfar = np.maximum(t1, t2).min(axis=1)
    return tnear, tfar


def render(scene: Scene, intrinsics, world_from_camera: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ray-cast depth (H, W) float32 metres along the optical axis and instances (H, W) uint16."""
    h, w = intrinsics.height, intrinsics.width
    u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    dc = np.stack([(u - intrinsics.cx) / intrinsics.fx, (v - intrinsics.cy) / intrinsics.fy, np.ones_like(u)], -1).reshape(-1, 3)
    d = dc @ world_from_camera[:3, :3].T   # world direction scaled so that t is the optical depth
    o = world_from_camera[:3, 3]
    # The room: the camera is inside, so the visible wall / floor / ceiling is where the ray leaves the box.
    _, tfar = _ray_box(o, d, scene.room_min, scene.room_max)
    depth = tfar.copy()
    inst = np.zeros(len(d), np.uint16)
    for s in scene.shapes:
        if s.kind == "box":
            tn, tf = _ray_box(o, d, s.lo, s.hi)
            hit = (tn <= tf) & (tn > 1e-6)
            t = tn
        else:
            c, r = np.asarray(s.lo), s.hi[0]
            oc = o - c
            a = (d * d).sum(1)
            b = 2 * (d @ oc)
            cc = oc @ oc - r * r
            disc = b * b - 4 * a * cc
            hit = disc >= 0
            t = (-b - np.sqrt(np.where(hit, disc, 0))) / (2 * a)
            hit &= t > 1e-6
        closer = hit & (t < depth)
        depth[closer] = t[closer]
        inst[closer] = s.instance_id
    return depth.reshape(h, w).astype(np.float32), inst.reshape(h, w)


def add_depth_noise(depth: np.ndarray, rng: np.random.Generator, *, std_at_1m: float = 0.003,
                    flying_fraction: float = 0.5) -> np.ndarray:
    """Depth-proportional Gaussian noise (std grows with depth^2) and flying pixels on discontinuities."""
    d = depth.astype(np.float64)
    out = d + rng.normal(size=d.shape) * std_at_1m * d * d
    if flying_fraction > 0:
        jump = np.zeros(d.shape, bool)
        jump[:, 1:] |= np.abs(np.diff(d, axis=1)) > 0.15
        jump[1:, :] |= np.abs(np.diff(d, axis=0)) > 0.15
        fly = jump & (rng.random(d.shape) < flying_fraction)
        # A flying pixel lies somewhere between the two surfaces it straddles.
        blur = ndimage.uniform_filter(d, size=3)
        mix = rng.random(d.shape)
        out[fly] = (mix * d + (1 - mix) * blur)[fly]
    return np.clip(out, 0, None).astype(np.float32)


def detections_from_instances(instances: np.ndarray, labels: dict, *, min_pixels: int = 30, bleed_px: int = 0,
                              score: float = 1.0) -> list[SynthDetection]:
    """One detection per instance id with >= min_pixels pixels (the annotations-backend behaviour), ids ascending."""
    out = []
    ids, counts = np.unique(instances, return_counts=True)
    for i, c in zip(ids.tolist(), counts.tolist()):
        if i == 0 or c < min_pixels or i not in labels:
            continue
        m = instances == i
        if bleed_px:
            m = ndimage.binary_dilation(m, iterations=bleed_px)
        vs, us = np.nonzero(m)
        b = np.array([us.min(), vs.min(), us.max() + 1, vs.max() + 1], np.float32)
        out.append(SynthDetection(labels[i], score, b, m, i))
    return out


def surface_points(depth: np.ndarray, instances: np.ndarray, intrinsics, world_from_camera: np.ndarray,
                   stride: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Back-projected (n, 3) world points of a depth image and their (n,) instance ids (a Gaussian-map stand-in)."""
    v, u = np.mgrid[0:depth.shape[0]:stride, 0:depth.shape[1]:stride]
    v, u = v.ravel(), u.ravel()
    z = depth[v, u].astype(np.float64)
    ok = z > 0
    v, u, z = v[ok], u[ok], z[ok]
    cam = np.stack([(u - intrinsics.cx) * z / intrinsics.fx, (v - intrinsics.cy) * z / intrinsics.fy, z], 1)
    return cam @ world_from_camera[:3, :3].T + world_from_camera[:3, 3], instances[v, u].astype(np.int64)


def voxel_downsample(points: np.ndarray, ids: np.ndarray, cell_m: float) -> tuple[np.ndarray, np.ndarray]:
    """One point per cell (the first), like a Gaussian map's densification limit."""
    keys = np.floor(points / cell_m).astype(np.int64)
    _, first = np.unique(keys, axis=0, return_index=True)
    first.sort()
    return points[first].astype(np.float32), ids[first]


def make_scene(name: str, seed: int = 0) -> Scene:
    """Procedural office / living / bedroom scenes; same-label objects side by side are the point."""
    rng = np.random.default_rng(seed)
    j = lambda s=0.05: float(rng.uniform(-s, s))  # noqa: E731 - small placement jitter
    if name == "office":
        shapes = [box(1, "desk", (-0.8 + j(), 0.6, 0.0), (0.8, 1.3, 0.75)),
                  box(2, "monitor", (-0.3, 1.0, 0.75), (0.3, 1.1, 1.15)),
                  box(3, "office chair", (-0.75 + j(), -0.1, 0.0), (-0.25, 0.4, 0.5)),
                  box(3, "office chair", (-0.75, -0.1, 0.5), (-0.25, -0.02, 1.0)),
                  box(4, "office chair", (0.25 + j(), -0.1, 0.0), (0.75, 0.4, 0.5)),
                  box(4, "office chair", (0.25, -0.1, 0.5), (0.75, -0.02, 1.0)),
                  box(5, "cabinet", (1.6, -1.4, 0.0), (2.2, -0.9, 1.1)),
                  sphere(6, "trash can", (-1.5 + j(), -1.2, 0.2), 0.2),
                  box(7, "plant", (1.5, 1.2, 0.0), (1.9, 1.6, 0.9)),
                  box(8, "mug", (0.45, 0.75, 0.75), (0.55, 0.85, 0.87))]
    elif name == "living":
        shapes = [box(1, "sofa", (-1.2, 1.0 + j(), 0.0), (1.2, 1.9, 0.8)),
                  box(2, "coffee table", (-0.5, 0.0, 0.0), (0.5, 0.6, 0.45)),
                  box(3, "armchair", (-2.0, -0.6 + j(), 0.0), (-1.3, 0.2, 0.85)),
                  box(4, "armchair", (1.3, -0.6, 0.0), (2.0, 0.2 + j(), 0.85)),
                  box(5, "tv stand", (-0.8, -2.2, 0.0), (0.8, -1.8, 0.5)),
                  box(6, "tv", (-0.6, -2.05, 0.5), (0.6, -1.95, 1.2)),
                  sphere(7, "ball", (0.9 + j(), -0.8, 0.15), 0.15),
                  box(8, "lamp", (2.2, 1.8, 0.0), (2.5, 2.1, 1.5))]
    elif name == "bedroom":
        shapes = [box(1, "bed", (-1.0, 0.3, 0.0), (1.0, 2.3, 0.55)),
                  box(2, "nightstand", (-1.6, 1.8, 0.0), (-1.1, 2.3, 0.55)),
                  box(3, "nightstand", (1.1, 1.8, 0.0), (1.6, 2.3, 0.55)),
                  box(4, "wardrobe", (1.8, -2.0, 0.0), (2.6, -0.8, 2.0)),
                  box(5, "desk", (-2.4, -1.8, 0.0), (-1.4, -1.0, 0.75)),
                  box(6, "chair", (-2.1, -0.8, 0.0), (-1.7, -0.4, 0.9)),
                  sphere(7, "pillow", (0.0, 2.0, 0.65), 0.12),
                  box(8, "rug", (-0.8, -1.2, 0.0), (0.8, -0.2, 0.02))]
    else:
        raise ValueError(f"unknown synthetic scene {name!r}; known: office, living, bedroom")
    return Scene(shapes)


@dataclass(frozen=True)
class SceneKeyframe:
    """A rendered keyframe in the shape `mapper._semantic.semantic_pass` reads from SLAM keyframes."""

    slot: int
    rgb: np.ndarray            # (H, W, 3) uint8, grey shaded by depth (the annotations backend never reads it)
    depth_m: np.ndarray        # (H, W) float32 metres, sensed (noisy when asked)
    instances: np.ndarray      # (H, W) uint16
    labels: dict
    world_from_camera: np.ndarray


def yaw(deg: float) -> np.ndarray:
    """(4, 4) rotation about world z by deg degrees: a room whose walls are not along the map's axes."""
    c, s = np.cos(np.deg2rad(deg)), np.sin(np.deg2rad(deg))
    out = np.eye(4)
    out[:2, :2] = [[c, -s], [s, c]]
    return out


def render_keyframes(scene: Scene, intrinsics, poses, *, noise: bool = True, seed: int = 0,
                     world_from_scene: np.ndarray | None = None, pose_error: tuple[float, float] = (0.0, 0.0)
                     ) -> list[SceneKeyframe]:
    """poses: scene_from_camera (the ray caster's axis-aligned frame); the keyframes carry world_from_scene @ pose,
    perturbed by pose_error = (translation std m, rotation std deg) per keyframe like a SLAM estimate."""
    rng = np.random.default_rng(seed)
    prng = np.random.default_rng(seed + 1)
    w_s = np.eye(4) if world_from_scene is None else np.asarray(world_from_scene, np.float64)
    out = []
    for k, pose in enumerate(poses):
        depth, inst = render(scene, intrinsics, pose)
        sensed = add_depth_noise(depth, rng) if noise else depth
        grey = np.clip(255 - 40 * depth, 0, 255).astype(np.uint8)
        err = np.eye(4)
        if pose_error[0] > 0 or pose_error[1] > 0:
            from scipy.spatial.transform import Rotation

            err[:3, :3] = Rotation.from_rotvec(np.deg2rad(pose_error[1]) * prng.normal(size=3)).as_matrix()
            err[:3, 3] = pose_error[0] * prng.normal(size=3)
        out.append(SceneKeyframe(k, np.repeat(grey[..., None], 3, axis=2), sensed, inst, dict(scene.labels),
                                 w_s @ pose @ err))
    return out


def world_gt_boxes(scene: Scene, world_from_scene: np.ndarray | None = None) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Instance id -> world AABB (min, max) of its shapes' corners carried by world_from_scene."""
    w_s = np.eye(4) if world_from_scene is None else np.asarray(world_from_scene, np.float64)
    out = {}
    for i, (lo, hi) in scene.gt_boxes().items():
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        c = corners @ w_s[:3, :3].T + w_s[:3, 3]
        out[i] = (c.min(axis=0), c.max(axis=0))
    return out


def build_fused_map(out, scene: Scene, intrinsics, poses, *, embedder, cell_m: float = 0.03, noise: bool = True,
                    fuse_config=None, seed: int = 0, world_from_scene: np.ndarray | None = None,
                    pose_error: tuple[float, float] = (0.0, 0.0), keyframes: list[SceneKeyframe] | None = None,
                    amodal_config=None):
    """A map of a synthetic scene through the build's semantic half (annotations masks -> `semantic_pass`: fusion,
    amodal boxes, classes), with back-projected keyframe pixels (one per cell_m cell) standing in for the SLAM
    Gaussians. keyframes: `render_keyframes` output to use (edited: holes in depth, ...) instead of rendering poses.
    Returns (map path, SemanticResult, keyframes). Test and benchmark scaffolding."""
    from pathlib import Path

    from mapstore import MapWriter, Splats

    from .._semantic import semantic_pass
    from ..segment import make_segmenter

    kfs = keyframes if keyframes is not None else render_keyframes(
        scene, intrinsics, poses, noise=noise, seed=seed, world_from_scene=world_from_scene, pose_error=pose_error)
    pts, ids = zip(*[surface_points(k.depth_m, k.instances, intrinsics, k.world_from_camera) for k in kfs])
    means, _ = voxel_downsample(np.concatenate(pts), np.concatenate(ids), cell_m)
    seg = make_segmenter("annotations", {}, embedder=embedder)
    sem = semantic_pass(kfs, keyframe_ids=list(range(len(kfs))), splat_means=means, intrinsics=intrinsics,
                        segmenter=seg, embedder=embedder, segmenter_name="annotations", fuse_config=fuse_config,
                        amodal_config=amodal_config)
    n = len(means)
    splats = Splats(means=means, log_scales=np.full((n, 1), np.log(cell_m / 2), np.float32),
                    rotations=np.tile(np.array([1, 0, 0, 0], np.float32), (n, 1)),
                    colors=np.full((n, 3), 0.5, np.float32), opacities=np.full(n, 0.9, np.float32),
                    object_ids=sem.splat_object_ids)
    with MapWriter.create(Path(out), intrinsics=intrinsics, source_log=None) as w:
        for k in kfs:
            w.add_keyframe(frame_index=k.slot, stamp_ns=k.slot * 100_000_000, world_from_camera=k.world_from_camera,
                           rgb=k.rgb, depth_m=k.depth_m, instances=k.instances)
        w.set_frame_poses(np.array([k.slot * 100_000_000 for k in kfs]), np.stack([k.world_from_camera for k in kfs]))
        w.set_splats(splats)
        sem.write_to(w)
        w.set_config(sem.config)
    return Path(out), sem, kfs
