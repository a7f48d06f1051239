"""Real-sensor traits of `mapper simulate`: offset depth camera, exposure / white-balance drift, motion blur, depth
holes and flying pixels at discontinuities, Kinect v1 / RealSense D435 depth noise. Every trait is off by default
(`SensorTraits()`), and then the simulator's output is exactly what it was without this module.

Frames: the colour optical frame is the log's camera frame (its pose is the /tf ground truth); the depth camera's
optical frame is `color_from_depth` from it (`SensorRig`), with its own pinhole intrinsics and the same image size.
Depth images are optical-axis z in metres (0 = no return) in whichever frame they are written.

Light: the renderer's shaded value is taken as display-referred sRGB; exposure gain, white balance and the motion
blur's integration over the exposure happen in linear light, then the result is clipped (a saturated sensor) and
re-encoded with the sRGB curve.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from mapstore import Intrinsics, pose_from_quat_trans

from ._errors import SimulateOptionError

NOISE_MODELS = ("kinect", "realsense")
DEPTH_CAMERAS = ("registered", "unregistered")
DEPTH_FRAME = "camera_depth_optical_frame"


@dataclass(frozen=True, kw_only=True)
class SensorTraits:
    """Which real-sensor traits the simulator adds (all off by default: today's clean, registered frames).

    depth_camera: None (depth rendered from the colour camera, as before), 'registered' (depth from the offset
      depth camera forward-projected into colour with a z-buffer, as realsense-ros' aligned_depth_to_color or
      OpenNI's depth_registered do, with the occlusion holes that leaves) or 'unregistered' (depth written in its
      own optical frame with its CameraInfo and the /tf_static extrinsic; mapper's ingest registers it).
    noise_model: None, 'kinect' (Kinect v1, Nguyen et al. 2012) or 'realsense' (D435 stereo); also picks the
      rig geometry (depth-camera offset, projector / second imager) of the offset depth camera.
    exposure_drift: smooth exposure-gain and white-balance drift plus occasional auto-exposure steps.
    motion_blur_s: colour exposure time in seconds (0 = sharp); the colour image is the mean of sub-frame renders
      along the pose interpolation over the exposure.
    depth_edges: flying (mixed) pixels and missing returns at depth discontinuities, grazing angles and on dark
      materials.
    """

    depth_camera: str | None = None
    noise_model: str | None = None
    exposure_drift: bool = False
    motion_blur_s: float = 0.0
    depth_edges: bool = False

    def __post_init__(self) -> None:
        if self.depth_camera not in (None, *DEPTH_CAMERAS):
            raise SimulateOptionError("depth_camera", self.depth_camera, f"choose one of {', '.join(DEPTH_CAMERAS)}")
        if self.noise_model not in (None, *NOISE_MODELS):
            raise SimulateOptionError("noise_model", self.noise_model, f"choose one of {', '.join(NOISE_MODELS)}")
        b = self.motion_blur_s
        if isinstance(b, bool) or not isinstance(b, (int, float)) or not 0.0 <= b <= 1.0 / 30.0:
            raise SimulateOptionError("motion_blur_s", b, "need an exposure time in seconds in [0, 1/30]")

    @property
    def enabled(self) -> bool:
        return self != SensorTraits()

    @property
    def rig(self) -> "SensorRig":
        return RIGS[self.noise_model or "kinect"]

    @classmethod
    def realistic(cls, sensor: str, **overrides) -> "SensorTraits":
        """Every trait at the settings of `sensor` ('kinect': OpenNI registered depth, 1/50 s exposure;
        'realsense': realsense-ros without align_depth, 1/80 s), then `overrides` (keyword fields)."""
        if sensor not in NOISE_MODELS:
            raise SimulateOptionError("realistic", sensor, f"choose one of {', '.join(NOISE_MODELS)}")
        base = cls(depth_camera="registered" if sensor == "kinect" else "unregistered", noise_model=sensor,
                   exposure_drift=True, motion_blur_s=0.02 if sensor == "kinect" else 0.0125, depth_edges=True)
        return dataclasses.replace(base, **overrides)


@dataclass(frozen=True)
class SensorRig:
    """Geometry of one RGB-D sensor. color_from_depth: (4, 4) colour optical <- depth optical, metres;
    depth_hfov_deg: the depth camera's horizontal field of view; emitter_in_depth: (3,) metres, the IR projector
    (Kinect) or second imager (stereo) in the depth optical frame: a surface it cannot see has no depth."""

    name: str
    color_from_depth: np.ndarray
    depth_hfov_deg: float
    emitter_in_depth: tuple[float, float, float]

    def depth_intrinsics(self, color: Intrinsics) -> Intrinsics:
        """The depth camera's pinhole: same size as colour, its own FOV, principal point a little off-centre."""
        fx = (color.width / 2.0) / math.tan(math.radians(self.depth_hfov_deg) / 2.0)
        return Intrinsics(fx=fx, fy=fx, cx=color.cx + 0.01 * color.width, cy=color.cy - 0.008 * color.height,
                          width=color.width, height=color.height)


# Kinect v1 seen from behind (optical x to the right): IR camera 2.5 cm left of the RGB camera, the projector
# 7.5 cm right of the IR camera (so its shadows fall on the left of objects, as in real Kinect depth); IR FOV
# ~58.5 deg. D435: depth = left imager, the RGB camera 1.5 cm to its right, the right imager 5 cm away;
# depth FOV 87 deg at 848 px (here a little narrower, so the depth camera still sees what colour sees at our size).
RIGS = {
    "kinect": SensorRig("kinect", pose_from_quat_trans([math.cos(0.003), 0.0, math.sin(0.003), 0.0],
                                                       [-0.025, 0.0003, 0.0]), 58.5, (0.075, 0.0, 0.0)),
    "realsense": SensorRig("realsense", pose_from_quat_trans([math.cos(0.004), 0.0, math.sin(0.004), 0.0],
                                                             [-0.015, 0.0005, 0.0]), 74.0, (0.050, 0.0, 0.0)),
}


# -- colour: light curve, exposure / white balance, motion blur ---------------------------------------------------

def srgb_to_linear(v: np.ndarray) -> np.ndarray:
    """sRGB-encoded values (any shape, >= 0; above 1 for over-exposed shading) to linear light."""
    v = np.maximum(np.asarray(v, dtype=np.float64), 0.0)
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(lin: np.ndarray) -> np.ndarray:
    lin = np.clip(np.asarray(lin, dtype=np.float64), 0.0, 1.0)
    return np.where(lin <= 0.0031308, lin * 12.92, 1.055 * lin ** (1.0 / 2.4) - 0.055)


def encode_rgb(linear: np.ndarray) -> np.ndarray:
    """(..., 3) linear light -> uint8 sRGB, clipped at the sensor's full well (1.0)."""
    return np.round(linear_to_srgb(linear) * 255.0).astype(np.uint8)


def exposure_gains(frames: int, seed: int, fps: float = 30.0) -> np.ndarray:
    """(frames, 3) per-channel linear gains of a camera whose auto exposure / white balance drift.

    Exposure: log2 gain = two slow incommensurate sines (+-0.3 stops, periods 11 s and 4.3 s) plus auto-exposure
    steps (a Poisson process, one per ~4 s, +-0.3..0.6 stops) that the AE loop settles in ~0.15 s (first-order
    lag). White balance: red and blue gains drift +-5 % (periods 9 s and 13 s) and jump a little at each AE step.
    A function of the frame index and seed only, so frame k is the same however many frames are rendered.
    """
    rng = np.random.default_rng([int(seed) & 0xFFFFFFFF, 0xE7])
    t = np.arange(frames) / fps
    ph = rng.uniform(0, 2 * np.pi, 4)
    smooth = 0.2 * np.sin(2 * np.pi * t / 11.0 + ph[0]) + 0.1 * np.sin(2 * np.pi * t / 4.3 + ph[1])
    steps = np.zeros(frames)
    wb_steps = np.zeros((frames, 2))
    level, when = 0.0, 0.5
    span = frames / fps
    while True:
        # events drawn one after another (never all at once) so a longer log only appends to a shorter one's
        when += rng.exponential(4.0)
        size, sign, jump = rng.uniform(0.3, 0.6), rng.choice([-1.0, 1.0]), rng.uniform(-0.03, 0.03, 2)
        if when >= span:
            break
        # a step away from the current level, back towards 0 once it is far out, so long logs stay exposed
        s = -math.copysign(size, level) if abs(level) > 0.3 else sign * size
        level += s
        after = t >= when
        settle = 1.0 - np.exp(-(t[after] - when) / 0.15)
        steps[after] += s * settle
        wb_steps[after] += jump[None, :] * settle[:, None]
    gain = 2.0 ** (smooth + steps)
    r = 1.0 + 0.05 * np.sin(2 * np.pi * t / 9.0 + ph[2]) + wb_steps[:, 0]
    b = 1.0 + 0.05 * np.sin(2 * np.pi * t / 13.0 + ph[3]) + wb_steps[:, 1]
    return np.stack([gain * r, gain, gain * b], axis=1)


def interpolate_pose(a: np.ndarray, b: np.ndarray, s: float) -> np.ndarray:
    """(4, 4) pose a fraction s in [0, 1] of the way from a to b (rotation slerp, translation lerp)."""
    from scipy.spatial.transform import Rotation, Slerp

    rots = Rotation.from_matrix(np.stack([a[:3, :3], b[:3, :3]]))
    out = np.eye(4)
    out[:3, :3] = Slerp([0.0, 1.0], rots)([float(s)]).as_matrix()[0]
    out[:3, 3] = (1.0 - s) * a[:3, 3] + s * b[:3, 3]
    return out


def exposure_poses(poses: np.ndarray, k: int, exposure_s: float, intr: Intrinsics, *, fps: float = 30.0,
                   depth_hint_m: float = 2.0, px_per_sample: float = 1.0, max_samples: int = 9) -> list[np.ndarray]:
    """Poses sampled across the exposure of frame k, centred on its stamp: the pose interpolated towards frame
    k - 1 for the first half and k + 1 for the second (a trajectory given only at frame stamps). One sample when
    the camera is at rest (image motion < 0.02 px); else at least two, and enough that consecutive samples move
    the image by <= `px_per_sample` pixels
    (rotation times focal length plus translation at `depth_hint_m`)."""
    half = 0.5 * exposure_s * fps            # fraction of a frame period on each side
    n = len(poses)
    prev, nxt = poses[max(k - 1, 0)], poses[min(k + 1, n - 1)]
    cur = poses[k]

    def motion_px(a, b):
        r = a[:3, :3].T @ b[:3, :3]
        ang = math.acos(max(-1.0, min(1.0, (np.trace(r) - 1.0) / 2.0)))
        return ang * intr.fx + np.linalg.norm(a[:3, 3] - b[:3, 3]) * intr.fx / depth_hint_m

    extent = half * (motion_px(prev, cur) + motion_px(cur, nxt))
    # any visible motion gets >= 2 samples, so the blur grows continuously from zero with the speed
    m = 1 if extent < 0.02 else int(min(max_samples, max(2, math.ceil(extent / px_per_sample))))
    if exposure_s <= 0 or m == 1:
        return [cur]
    out = []
    for f in (np.arange(m) + 0.5) / m * 2.0 - 1.0:      # midpoints of m equal slices of [-1, 1]
        out.append(interpolate_pose(cur, prev, -f * half) if f < 0 else interpolate_pose(cur, nxt, f * half))
    return out


# -- depth: registration as a driver does it ------------------------------------------------------------------

def _backproject(depth_m, k: Intrinsics, du: float, dv: float):
    v, u = np.nonzero(depth_m > 0)
    z = depth_m[v, u].astype(np.float64)
    x = (u + du - k.cx) / k.fx * z
    y = (v + dv - k.cy) / k.fy * z
    return u, v, np.stack([x, y, z])


def forward_register(depth_m: np.ndarray, depth_k: Intrinsics, color_k: Intrinsics,
                     color_from_depth: np.ndarray) -> np.ndarray:
    """Depth (H_d, W_d) metres in the depth optical frame -> (H_c, W_c) float32 in the colour frame, the way
    librealsense's align (aligned_depth_to_color) does it: each depth pixel's footprint (its corners at +-0.5 px)
    is projected into colour and fills the colour pixels between the two projected corners, nearest surface wins
    (z-buffer). Colour pixels no depth pixel lands on -- the surface the depth camera cannot see behind an edge --
    stay 0. The written value is the point's z in the colour frame (librealsense keeps the depth-frame z; with
    near-parallel axes the two differ by well under a millimetre)."""
    r, t = color_from_depth[:3, :3], color_from_depth[:3, 3:4]
    corners = []
    for d in (-0.5, 0.5):
        _, _, p = _backproject(depth_m, depth_k, d, d)
        q = r @ p + t
        corners.append((q[0] / q[2] * color_k.fx + color_k.cx, q[1] / q[2] * color_k.fy + color_k.cy))
    _, _, pc = _backproject(depth_m, depth_k, 0.0, 0.0)
    zc = (r @ pc + t)[2]
    x0 = np.floor(corners[0][0] + 0.5).astype(np.int64)
    y0 = np.floor(corners[0][1] + 0.5).astype(np.int64)
    x1 = np.floor(corners[1][0] + 0.5).astype(np.int64)
    y1 = np.floor(corners[1][1] + 0.5).astype(np.int64)
    hc, wc = color_k.height, color_k.width
    inside = (x0 >= 0) & (y0 >= 0) & (x1 < wc) & (y1 < hc) & (zc > 0)
    x0, y0, x1, y1, zc = x0[inside], y0[inside], x1[inside], y1[inside], zc[inside]
    zbuf = np.full(hc * wc, np.inf)
    if len(zc):
        for j in range(int(np.max(y1 - y0, initial=0)) + 1):
            for i in range(int(np.max(x1 - x0, initial=0)) + 1):
                sel = (x0 + i <= x1) & (y0 + j <= y1)
                np.minimum.at(zbuf, (y0[sel] + j) * wc + x0[sel] + i, zc[sel])
    out = np.where(np.isfinite(zbuf), zbuf, 0.0).reshape(hc, wc)
    return out.astype(np.float32)


def forward_register_reference(depth_m: np.ndarray, depth_k: Intrinsics, color_k: Intrinsics,
                               color_from_depth: np.ndarray) -> np.ndarray:
    """Pixel-by-pixel twin of forward_register."""
    hc, wc = color_k.height, color_k.width
    out = np.zeros((hc, wc), np.float64)

    def proj(u, v, z):
        p = color_from_depth @ np.array([(u - depth_k.cx) / depth_k.fx * z, (v - depth_k.cy) / depth_k.fy * z, z, 1.0])
        return p[0] / p[2] * color_k.fx + color_k.cx, p[1] / p[2] * color_k.fy + color_k.cy, p[2]

    for v in range(depth_m.shape[0]):
        for u in range(depth_m.shape[1]):
            z = float(depth_m[v, u])
            if z <= 0:
                continue
            ax, ay, _ = proj(u - 0.5, v - 0.5, z)
            bx, by, _ = proj(u + 0.5, v + 0.5, z)
            zc = proj(u, v, z)[2]
            x0, y0, x1, y1 = (int(math.floor(c + 0.5)) for c in (ax, ay, bx, by))
            if x0 < 0 or y0 < 0 or x1 >= wc or y1 >= hc or zc <= 0:
                continue
            for yy in range(y0, y1 + 1):
                for xx in range(x0, x1 + 1):
                    if out[yy, xx] == 0 or zc < out[yy, xx]:
                        out[yy, xx] = zc
    return out.astype(np.float32)


# -- depth: edges, holes, noise ---------------------------------------------------------------------------------

EDGE_JUMP = 0.04          # relative depth range inside a pixel's footprint that makes it a mixed pixel
EDGE_SUB = 4              # sub-pixel rays per side over a candidate pixel's footprint
EDGE_DROP = 0.35          # share of mixed pixels that return nothing instead of a mixed depth


def edge_candidates(depth_m: np.ndarray, jump: float = 0.5 * EDGE_JUMP) -> np.ndarray:
    """(H, W) bool: pixels with an 8-neighbour whose depth differs by more than `jump` of the smaller."""
    z = depth_m.astype(np.float64)
    h, w = z.shape
    pad = np.pad(z, 1, mode="edge")
    out = np.zeros((h, w), bool)
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            n = pad[dy:dy + h, dx:dx + w]
            lo = np.minimum(n, z)
            out |= (np.abs(n - z) > jump * np.maximum(lo, 1e-6)) | ((n > 0) != (z > 0))
    return out


def mixed_pixels(cast_depth, depth_m: np.ndarray, intr: Intrinsics, world_from_depth: np.ndarray,
                 rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Flying pixels: a pixel whose footprint straddles a depth discontinuity returns the footprint's mean depth
    (between foreground and background), or nothing (EDGE_DROP of them). cast_depth(origins, dirs) -> depth.

    The footprint is sampled with EDGE_SUB x EDGE_SUB rays only where an 8-neighbour jumps (cheap); a pixel is
    mixed when its sub-rays' depths span more than EDGE_JUMP. Returns (new depth (H, W) float32, mixed mask)."""
    cand = edge_candidates(depth_m)
    v, u = np.nonzero(cand)
    out = depth_m.astype(np.float32).copy()
    mixed = np.zeros(depth_m.shape, bool)
    if len(u) == 0:
        return out, mixed
    offs = (np.arange(EDGE_SUB) + 0.5) / EDGE_SUB - 0.5
    ou, ov = np.meshgrid(offs, offs)
    uu = u[:, None] + ou.ravel()[None, :]
    vv = v[:, None] + ov.ravel()[None, :]
    d_cam = np.stack([(uu - intr.cx) / intr.fx, (vv - intr.cy) / intr.fy, np.ones_like(uu)], axis=-1)
    rot, origin = world_from_depth[:3, :3], world_from_depth[:3, 3]
    sub = cast_depth(np.broadcast_to(origin, d_cam.shape), d_cam @ rot.T).astype(np.float64)   # (n, S)
    lo = np.where(sub > 0, sub, np.inf).min(axis=1)
    hi = sub.max(axis=1)
    is_mixed = np.all(sub > 0, axis=1) & (hi - lo > EDGE_JUMP * lo)
    mean = sub.mean(axis=1)
    drop = rng.random(len(u)) < EDGE_DROP
    sel = is_mixed
    out[v[sel], u[sel]] = np.where(drop[sel], 0.0, mean[sel]).astype(np.float32)
    mixed[v[sel], u[sel]] = True
    return out, mixed


def weak_return_drop(depth_m: np.ndarray, view_cos: np.ndarray, albedo_lum: np.ndarray,
                     rng: np.random.Generator) -> np.ndarray:
    """(H, W) bool pixels with no return: grazing angles (|cos| below 0.25, certain below 0.1) and weak IR
    returns, signal = albedo * |cos| / (z / 2 m)^2 below 0.04 (certain below 0.015): dark surfaces far away."""
    c = np.abs(view_cos)
    p_graze = np.clip((0.25 - c) / 0.15, 0.0, 1.0)
    z = np.maximum(depth_m.astype(np.float64), 1e-3)
    signal = albedo_lum * c / (z / 2.0) ** 2
    p_weak = np.clip((0.04 - signal) / 0.025, 0.0, 1.0)
    p = 1.0 - (1.0 - p_graze) * (1.0 - p_weak)
    return (depth_m > 0) & (rng.random(depth_m.shape) < p)


def _grazing_angle(view_cos: np.ndarray) -> np.ndarray:
    return np.arccos(np.clip(np.abs(view_cos), 0.0, 1.0))


KINECT_F_PX, KINECT_BASELINE_M, KINECT_WIDTH_PX = 580.0, 0.075, 640
KINECT_RANGE_M = (0.5, 5.0)


def kinect_v1_noise(depth_m: np.ndarray, view_cos: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Kinect v1 depth from a clean (H, W) depth (metres; view_cos: ray . normal), after Nguyen, Izadi & Lovell
    (3DIMPVT 2012) and Khoshelham & Elberink (2012):

    - lateral noise: each pixel samples the scene sigma_L = 0.8 + 0.035 theta / (pi/2 - theta) native (640 px)
      pixels away (nearest sample, so edges jitter), converted to this image's pixels;
    - axial noise sigma_z = 1.2 mm + 1.9 mm (z - 0.4)^2 + 0.1 mm / sqrt(z) theta^2 / (pi/2 - theta)^2;
    - disparity quantisation to 1/8 px at f = 580 px, b = 7.5 cm: steps of z^2 / (8 f b) (~2.3 mm at 1 m,
      ~2 cm at 3 m);
    - no return outside 0.5 - 5 m.
    """
    h, w = depth_m.shape
    theta = np.minimum(_grazing_angle(view_cos), np.radians(89.0))
    sig_l = (0.8 + 0.035 * theta / (np.pi / 2 - theta)) * (w / KINECT_WIDTH_PX)
    v, u = np.mgrid[0:h, 0:w]
    us = np.clip(np.rint(u + rng.standard_normal((h, w)) * sig_l), 0, w - 1).astype(np.int64)
    vs = np.clip(np.rint(v + rng.standard_normal((h, w)) * sig_l), 0, h - 1).astype(np.int64)
    z = depth_m.astype(np.float64)[vs, us]
    th = theta[vs, us]
    valid = z > 0
    zs = np.maximum(z, 1e-3)
    sigma = 0.0012 + 0.0019 * (zs - 0.4) ** 2 + 0.0001 / np.sqrt(zs) * th ** 2 / (np.pi / 2 - th) ** 2
    zn = zs + rng.standard_normal((h, w)) * sigma
    bf = KINECT_F_PX * KINECT_BASELINE_M
    disp_q = np.round(bf / np.maximum(zn, 1e-3) * 8.0) / 8.0
    zq = np.where(disp_q > 0, bf / np.maximum(disp_q, 1e-9), 0.0)
    ok = valid & (zq >= KINECT_RANGE_M[0]) & (zq <= KINECT_RANGE_M[1])
    return np.where(ok, zq, 0.0).astype(np.float32)


D435_F_PX, D435_BASELINE_M, D435_SUBPIXEL = 430.0, 0.050, 0.08
D435_RANGE_M = (0.2, 6.0)


def realsense_d435_noise(depth_m: np.ndarray, view_cos: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """RealSense D435 depth from a clean (H, W) depth: stereo RMS error sigma_z = z^2 * subpixel / (f * b)
    (Intel's depth-quality white paper: subpixel 0.08, f = 430 px at 848 x 480, b = 5 cm; ~1.5 cm at 2 m),
    doubled towards grazing angles (a slanted surface smears the matching window), 1 mm depth units, no return
    outside 0.2 - 6 m."""
    z = depth_m.astype(np.float64)
    valid = z > 0
    theta = _grazing_angle(view_cos)
    sigma = z ** 2 * D435_SUBPIXEL / (D435_F_PX * D435_BASELINE_M) * (1.0 + (theta / (np.pi / 2)) ** 4)
    zn = np.round((z + rng.standard_normal(z.shape) * sigma) * 1000.0) / 1000.0
    ok = valid & (zn >= D435_RANGE_M[0]) & (zn <= D435_RANGE_M[1])
    return np.where(ok, zn, 0.0).astype(np.float32)


NOISE = {"kinect": kinect_v1_noise, "realsense": realsense_d435_noise}


def emitter_shadow(cast_depth, points_world: np.ndarray, depth_m: np.ndarray, world_from_depth: np.ndarray,
                   rig: SensorRig, intr: Intrinsics) -> np.ndarray:
    """(H, W) bool: valid pixels whose surface point the projector / second imager cannot see -- the shadow
    beside every foreground edge (Kinect) or the stereo occlusion band (D435), plus what lies outside its field of
    view (the D435's invalid band at the image's left edge). The emitter looks along the depth camera's axis with
    the depth camera's intrinsics."""
    e_world = world_from_depth[:3, :3] @ np.asarray(rig.emitter_in_depth) + world_from_depth[:3, 3]
    d = points_world - e_world                          # (H, W, 3), t = 1 at the point
    t = cast_depth(np.broadcast_to(e_world, d.shape), d)
    blocked = (t > 0) & (t < 1.0 - 0.01)
    # field of view of the emitter (same pinhole as the depth camera, shifted by the baseline)
    p_e = (points_world - e_world) @ world_from_depth[:3, :3]        # in the emitter's (= depth) axes
    ze = np.maximum(p_e[..., 2], 1e-6)
    ue = p_e[..., 0] / ze * intr.fx + intr.cx
    ve = p_e[..., 1] / ze * intr.fy + intr.cy
    outside = (ue < -0.5) | (ue > intr.width - 0.5) | (ve < -0.5) | (ve > intr.height - 0.5)
    return (depth_m > 0) & (blocked | outside)


# -- the per-frame pipeline ----------------------------------------------------------------------------------

def _view_cos(hits, origin: np.ndarray) -> np.ndarray:
    view = hits.points - origin
    view /= np.maximum(np.linalg.norm(view, axis=-1, keepdims=True), 1e-12)
    return -np.sum(view * hits.normals, axis=-1)


def sensor_frame(renderer, poses: np.ndarray, k: int, intr: Intrinsics, traits: SensorTraits, *, seed: int,
                 gains: np.ndarray | None, legacy_noise=None):
    """Frame k through the sensor: (rgb (H, W, 3) uint8, depth_m (H, W) float32, instances (H, W) uint16,
    depth intrinsics or None when the depth is in the colour frame).

    Colour: sub-frame renders over the exposure (motion blur) averaged in linear light, times the exposure /
    white-balance gains, clipped, re-encoded. Depth, in the depth camera's own frame: flying pixels and weak returns
    (depth_edges), then the noise model and the projector / second-imager shadow; then registered to colour or not.
    Instances stay the colour camera's sharp, clean ids at the frame's stamp (the annotation a user would draw).
    legacy_noise(depth, view_cos, rng): `--depth-noise` (the old Kinect-like model), used only without a noise model.
    """
    pose = poses[k]
    hits = renderer.cast(pose, intr)
    subs = exposure_poses(poses, k, traits.motion_blur_s, intr) if traits.motion_blur_s > 0 else [pose]
    if len(subs) == 1 and not traits.exposure_drift:
        rgb = renderer.shade(hits)
    else:
        lin = np.zeros(hits.depth_m.shape + (3,))
        for p in subs:
            lin += srgb_to_linear(renderer.shade_value(hits if p is pose else renderer.cast(p, intr)))
        lin /= len(subs)
        if traits.exposure_drift and gains is not None:
            lin *= gains[k]
        rgb = encode_rgb(lin)

    rig = traits.rig
    if traits.depth_camera is not None:
        dk = rig.depth_intrinsics(intr)
        world_from_depth = pose @ rig.color_from_depth
        dh = renderer.cast(world_from_depth, dk)
    else:
        dk, world_from_depth, dh = intr, pose, hits
    depth = dh.depth_m
    cos = _view_cos(dh, world_from_depth[:3, 3])
    rng = np.random.default_rng([int(seed) & 0xFFFFFFFF, k, 11])

    def cast_depth(o, d):
        return renderer.cast_rays(o, d).depth_m

    if traits.depth_edges:
        depth, _ = mixed_pixels(cast_depth, depth, dk, world_from_depth, rng)
        depth = np.where(weak_return_drop(depth, cos, renderer.albedo_luminance(dh), rng), 0.0, depth)
    if traits.noise_model is not None:
        shadow = emitter_shadow(cast_depth, dh.points, dh.depth_m, world_from_depth, rig, dk)
        depth = NOISE[traits.noise_model](depth, cos, rng)
        depth[shadow] = 0.0
    elif legacy_noise is not None:
        depth = legacy_noise(depth, cos, np.random.default_rng([int(seed) & 0xFFFFFFFF, k, 7]))
    depth = np.asarray(depth, dtype=np.float32)
    if traits.depth_camera == "registered":
        return rgb, forward_register(depth, dk, intr, rig.color_from_depth), hits.instances, None
    if traits.depth_camera == "unregistered":
        return rgb, depth, hits.instances, dk
    return rgb, depth, hits.instances, None
