"""Frames of the simulator's office rendered the way a real RGB-D camera on a robot sees them (test fixtures).

A realsense-like rig: colour camera with plumb_bob lens distortion (images rendered through the distorted rays, so
the distortion is real, not painted on), depth either aligned to colour (rendered through the same rays) or from
its own optical frame 1.5 cm to the side with its own, wider pinhole intrinsics. The robot's odometry is sampled at
30 Hz, 11 ms out of phase with the images, from the same smooth loop, so the camera pose at an image stamp is only
known by interpolating /tf.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mapper.ingest import CameraModel, distort_normalised
from mapper.sim import Renderer, camera_trajectory, intrinsics_for, make_scene
from mapstore import pose_from_quat_trans

LOOP_FRAMES = 300                        # the simulator's loop at 30 Hz (10 s); images are its first frames
DENSE = 3                                # poses per image period: images at 3k, odometry at 3k + 1
T0_NS = 1_000_000_000
IMAGE_PERIOD_NS = 33_333_333
DENSE_PERIOD_NS = 11_111_111
PLUMB_BOB = (-0.11, 0.035, 0.0008, -0.0006, 0.0)
# base_link -> camera_link -> camera_color_frame -> camera_color_optical_frame (REP 103: z forward, x right)
BASE_FROM_CAMERA_LINK = pose_from_quat_trans([np.cos(0.05), 0.0, np.sin(0.05), 0.0], [0.12, 0.0, 0.25])
LINK_FROM_COLOR_FRAME = pose_from_quat_trans([1.0, 0.0, 0.0, 0.0], [0.0, 0.015, 0.0])
COLOR_FRAME_FROM_OPTICAL = pose_from_quat_trans([0.5, -0.5, 0.5, -0.5], [0.0, 0.0, 0.0])
# the depth optical frame seen from the colour optical frame: 1.5 cm to the left, a slight toe-in
COLOR_FROM_DEPTH = pose_from_quat_trans([np.cos(0.004), 0.0, np.sin(0.004), 0.0], [-0.015, 0.0005, 0.0])


@dataclass(frozen=True)
class RigFrames:
    stamps_ns: np.ndarray                 # (N,) image stamps
    world_from_color: np.ndarray          # (N, 4, 4) true colour optical poses (sim world = odom)
    pinhole_rgb: list                     # contract-log frames: undistorted pinhole colour and depth
    pinhole_depth: list
    distorted_rgb: list                   # what the driver publishes: distorted colour, aligned (distorted) depth
    distorted_depth: list
    depth_own: list                       # depth in its own optical frame (pinhole, depth intrinsics)
    odom_stamps_ns: np.ndarray            # (M,) /tf odom -> base_link stamps
    odom_from_base: np.ndarray            # (M, 4, 4)
    color_camera: CameraModel             # with PLUMB_BOB
    pinhole_camera: CameraModel           # the same K, no distortion
    depth_camera: CameraModel


def base_from_optical() -> np.ndarray:
    return BASE_FROM_CAMERA_LINK @ LINK_FROM_COLOR_FRAME @ COLOR_FRAME_FROM_OPTICAL


def _undistort_points(xd: np.ndarray, yd: np.ndarray, d) -> tuple[np.ndarray, np.ndarray]:
    """Normalised undistorted coordinates whose plumb_bob distortion is (xd, yd): fixed-point iteration."""
    x, y = xd.copy(), yd.copy()
    for _ in range(40):
        ex, ey = distort_normalised(x, y, "plumb_bob", d)
        x, y = x - (ex - xd), y - (ey - yd)
    return x, y


def _render(renderer: Renderer, pose: np.ndarray, k: np.ndarray, w: int, h: int, d=None):
    u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    x = (u - k[0, 2]) / k[0, 0]
    y = (v - k[1, 2]) / k[1, 1]
    if d is not None:
        x, y = _undistort_points(x, y, d)
    rays = np.stack([x, y, np.ones_like(x)], -1)            # unit optical z: t_hit is the depth
    hits = renderer.cast_rays(np.broadcast_to(pose[:3, 3], rays.shape), rays @ pose[:3, :3].T)
    return renderer.shade(hits), hits.depth_m


def render_rig(frames: int = 36, *, width: int = 160, height: int = 120, scene: str = "office") -> RigFrames:
    sc = make_scene(scene, seed=0)
    renderer = Renderer(sc)
    intr = intrinsics_for(width=width, height=height)
    k = np.array([[intr.fx, 0, intr.cx], [0, intr.fy, intr.cy], [0, 0, 1.0]])
    kd = np.array([[0.97 * intr.fx, 0, intr.cx + 1.5], [0, 0.97 * intr.fy, intr.cy - 1.0], [0, 0, 1.0]])
    dense = camera_trajectory(sc, LOOP_FRAMES * DENSE)
    poses = dense[: frames * DENSE: DENSE]
    out = {name: [] for name in ("prgb", "pdep", "drgb", "ddep", "own")}
    for pose in poses:
        rgb, dep = _render(renderer, pose, k, width, height)
        out["prgb"].append(rgb)
        out["pdep"].append(dep)
        rgb, dep = _render(renderer, pose, k, width, height, PLUMB_BOB)
        out["drgb"].append(rgb)
        out["ddep"].append(dep)
        _, dep = _render(renderer, pose @ COLOR_FROM_DEPTH, kd, width, height)
        out["own"].append(dep)
    # odometry at dense indices 3k - 2 (starts before the first image, wraps around the periodic loop)
    js = np.arange(-2, frames * DENSE + 2, DENSE)
    b_inv = np.linalg.inv(base_from_optical())
    odom = np.stack([dense[j % len(dense)] @ b_inv for j in js])
    stamps = T0_NS + np.arange(frames, dtype=np.int64) * IMAGE_PERIOD_NS
    odom_stamps = T0_NS + js.astype(np.int64) * DENSE_PERIOD_NS
    return RigFrames(stamps_ns=stamps, world_from_color=np.asarray(poses), pinhole_rgb=out["prgb"],
                     pinhole_depth=out["pdep"], distorted_rgb=out["drgb"], distorted_depth=out["ddep"],
                     depth_own=out["own"], odom_stamps_ns=odom_stamps, odom_from_base=odom,
                     color_camera=CameraModel(k, width, height, "plumb_bob", PLUMB_BOB),
                     pinhole_camera=CameraModel(k, width, height, "plumb_bob", (0.0,) * 5),
                     depth_camera=CameraModel(kd, width, height, "plumb_bob", (0.0,) * 5))


def write_driver_log(path, rig: RigFrames, *, aligned: bool = True, distorted: bool = True,
                     depth_transport: str = "compressedDepth png", depth_encoding: str = "16UC1") -> None:
    """The rig's frames as realsense-ros 4.x + a robot's odometry write them (see module doc)."""
    from mapper.ingest import DriverLogWriter

    with DriverLogWriter(path, aligned=aligned, depth_transport=depth_transport,
                         depth_encoding=depth_encoding) as w:
        w.add_static("base_link", "camera_link", BASE_FROM_CAMERA_LINK)
        w.add_static("camera_link", "camera_color_frame", LINK_FROM_COLOR_FRAME)
        w.add_static("camera_color_frame", "camera_color_optical_frame", COLOR_FRAME_FROM_OPTICAL)
        if not aligned:
            w.add_static("camera_color_optical_frame", "camera_depth_optical_frame", COLOR_FROM_DEPTH)
        events = [(int(s), 0, i) for i, s in enumerate(rig.odom_stamps_ns)]
        events += [(int(s), 1, i) for i, s in enumerate(rig.stamps_ns)]
        for stamp, kind, i in sorted(events):
            if kind == 0:
                w.write_tf("odom", "base_link", rig.odom_from_base[i], stamp_ns=stamp)
            elif aligned:
                rgb = rig.distorted_rgb[i] if distorted else rig.pinhole_rgb[i]
                dep = rig.distorted_depth[i] if distorted else rig.pinhole_depth[i]
                w.write_frame(stamp_ns=stamp, rgb=rgb, depth_m=dep,
                              color_camera=rig.color_camera if distorted else rig.pinhole_camera)
            else:
                w.write_frame(stamp_ns=stamp, rgb=rig.distorted_rgb[i] if distorted else rig.pinhole_rgb[i],
                              depth_m=rig.depth_own[i],
                              color_camera=rig.color_camera if distorted else rig.pinhole_camera,
                              depth_camera=rig.depth_camera)


def write_contract_log(path, rig: RigFrames) -> None:
    from mapper.ingest import LogWriter
    from mapstore import Intrinsics

    k = rig.pinhole_camera.k
    intr = Intrinsics(fx=k[0, 0], fy=k[1, 1], cx=k[0, 2], cy=k[1, 2], width=rig.pinhole_camera.width,
                      height=rig.pinhole_camera.height)
    with LogWriter(path) as w:
        w.write_camera_info(intr, stamp_ns=int(rig.stamps_ns[0]))
        for i, s in enumerate(rig.stamps_ns):
            w.write_frame(stamp_ns=int(s), rgb=rig.pinhole_rgb[i], depth_m=rig.pinhole_depth[i],
                          world_from_camera=rig.world_from_color[i])
