"""Dense RGB-D alignment of a frame to a reference frame: point-to-plane ICP plus a photometric term, Gauss-Newton.

Tracking's first stage (docs/ARCHITECTURE.md, "Tracking"). The splat-loss gradient descent alone left 1.2-2.9 cm of
drift on 300-frame loops: Adam at a fixed step size jitters by about a millimetre per frame, and the loss of a young
map is biased. Aligning the raw depth of the frame to the raw depth of a reference frame is a least-squares problem
in 6 unknowns that Gauss-Newton solves to a tenth of a millimetre in a few steps (KinectFusion's projective ICP,
with the photometric term of dense RGB-D odometry so that a view of one flat wall, where point-to-plane leaves three
directions free, is still pinned by its texture).

    src = RgbdPyramid.build(depth_m, gray, intrinsics)     # once per frame; it is the next frame's reference too
    res = align(src, ref, ref_from_src_guess, cfg=AlignConfig())
    res.ref_from_source   # (4, 4) float64; res.ok says whether to trust it

Conventions: camera optical frames; depth (H, W) metres, 0 = invalid; gray (H, W) intensity in [0, 1]. The unknown
is ref_from_source (a point X in the source camera is T @ X in the reference camera), updated on the left,
T <- exp(xi) T with xi = (omega, upsilon): rotation vector (rad) and translation (m).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from mapstore import invert_pose

from ._pose import orthonormalized, rotation_angle_deg


@dataclass(frozen=True)
class AlignConfig:
    levels: tuple[int, ...] = (4, 2, 1)           # pyramid strides, coarse to fine
    iterations: tuple[int, ...] = (10, 6, 4)      # Gauss-Newton steps per level at most
    color_weight: float = 0.01                   # photometric residual weight relative to point-to-plane (m^2/1)
    huber_depth_m: float = 0.01                  # Huber threshold of the point-to-plane residual
    huber_color: float = 0.05                    # ... of the intensity residual
    max_pair_distance_m: float = 0.1             # projective correspondences further apart than this are outliers
    min_inlier_fraction: float = 0.25            # of the source's valid pixels, at the finest level, else not ok
    max_correction_m: float = 0.1                # a fit this far from the guess is refused (a wrong basin: the
    max_correction_deg: float = 10.0             # ... constant-velocity guess is within a few cm and degrees)
    step_tolerance: float = 1e-5                 # stop a level when |xi| falls below this (rad / m)


def pyramid_strides(width: int, height: int, *, max_points: int = 19_200, levels: int = 3) -> tuple[int, ...]:
    """Strides coarse to fine whose finest level holds at most about max_points pixels: (4, 2, 1) at 160x120,
    (16, 8, 4) at 640x480. The Gauss-Newton cost is linear in points, and a 160x120 grid already aligns to a
    fraction of a millimetre on the simulated scenes."""
    base = max(1, int(np.ceil(np.sqrt(width * height / max_points) - 1e-9)))
    return tuple(base * 2 ** k for k in reversed(range(levels)))


@dataclass(frozen=True)
class AlignResult:
    ref_from_source: np.ndarray   # (4, 4) float64
    ok: bool                      # converged with enough inliers and a well-posed system, near the guess
    converged: bool               # the same wherever it ended, however far from the guess
    inlier_fraction: float        # geometric inliers at the finest level / valid source pixels
    rms_depth_m: float            # RMS point-to-plane residual of the inliers at the finest level
    iterations: int


def gray_from_rgb(rgb: np.ndarray) -> np.ndarray:
    """(H, W, 3) uint8 or float in [0, 1] -> (H, W) float64 luma (Rec. 601)."""
    x = np.asarray(rgb, dtype=np.float64)
    if np.asarray(rgb).dtype == np.uint8:
        x = x / 255.0
    return x[..., 0] * 0.299 + x[..., 1] * 0.587 + x[..., 2] * 0.114


def rotation_from_vector(omega: np.ndarray) -> np.ndarray:
    """(3,) rotation vector (rad) -> (3, 3) rotation (Rodrigues)."""
    th = float(np.linalg.norm(omega))
    k = np.array([[0.0, -omega[2], omega[1]], [omega[2], 0.0, -omega[0]], [-omega[1], omega[0], 0.0]])
    if th < 1e-12:
        return np.eye(3) + k
    return np.eye(3) + np.sin(th) / th * k + (1.0 - np.cos(th)) / th ** 2 * (k @ k)


@dataclass(frozen=True)
class _Level:
    stride: int
    fx: float
    fy: float
    cx: float
    cy: float
    depth: np.ndarray        # (h, w) metres
    vertices: np.ndarray     # (h, w, 3) camera frame
    normals: np.ndarray      # (h, w, 3) unit, facing the camera
    normal_ok: np.ndarray    # (h, w) bool
    points: np.ndarray       # (M, 3) valid vertices (the source side)
    point_gray: np.ndarray   # (M,)
    gray_grads: np.ndarray   # (h * w, 3) per pixel: gray, d gray / d u, d gray / d v (interpolated together)


def _vertices(depth: np.ndarray, fx: float, fy: float, cx: float, cy: float) -> np.ndarray:
    h, w = depth.shape
    v, u = np.mgrid[0:h, 0:w].astype(np.float64)
    return np.stack([(u - cx) / fx * depth, (v - cy) / fy * depth, depth], -1)


def _normals(depth: np.ndarray, vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Central-difference normals; invalid at holes, image borders and depth jumps over 10 % of the depth."""
    h, w = depth.shape
    normals = np.zeros((h, w, 3))
    ok = np.zeros((h, w), bool)
    if h < 3 or w < 3:
        return normals, ok
    du = vertices[1:-1, 2:] - vertices[1:-1, :-2]
    dv = vertices[2:, 1:-1] - vertices[:-2, 1:-1]
    n = np.cross(du, dv)
    length = np.linalg.norm(n, axis=-1)
    d = depth
    c = d[1:-1, 1:-1]
    good = (c > 0) & (d[1:-1, 2:] > 0) & (d[1:-1, :-2] > 0) & (d[2:, 1:-1] > 0) & (d[:-2, 1:-1] > 0)
    jump = np.maximum(np.abs(d[1:-1, 2:] - d[1:-1, :-2]), np.abs(d[2:, 1:-1] - d[:-2, 1:-1]))
    good &= (jump < 0.1 * c) & (length > 0)
    n = n / np.maximum(length, 1e-12)[..., None]
    n[(n * vertices[1:-1, 1:-1]).sum(-1) > 0] *= -1
    normals[1:-1, 1:-1] = n
    ok[1:-1, 1:-1] = good
    return normals, ok


def smooth_depth(depth_m: np.ndarray, *, radius_px: int = 2, sigma_px: float = 1.5, max_step_rel: float = 0.03
                 ) -> np.ndarray:
    """Edge-preserving smoothing of a depth image (H, W) metres, 0 invalid: a Gaussian-weighted mean over the
    (2r+1)^2 window of the valid neighbours within max_step_rel of the centre's depth (a truncated bilateral
    filter). Invalid pixels stay invalid."""
    d = np.asarray(depth_m, dtype=np.float64)
    h, w = d.shape
    pad = np.pad(d, radius_px)
    acc = np.zeros_like(d)
    wsum = np.zeros_like(d)
    for dv in range(-radius_px, radius_px + 1):
        for du in range(-radius_px, radius_px + 1):
            n = pad[radius_px + dv:radius_px + dv + h, radius_px + du:radius_px + du + w]
            wt = np.exp(-(du * du + dv * dv) / (2 * sigma_px ** 2)) * ((n > 0) & (np.abs(n - d) < max_step_rel * d))
            acc += wt * n
            wsum += wt
    return np.where(d > 0, acc / np.maximum(wsum, 1e-12), 0.0)


@dataclass(frozen=True)
class RgbdPyramid:
    levels: dict   # stride -> _Level

    @classmethod
    def build(cls, depth_m: np.ndarray, gray: np.ndarray, intrinsics, strides: tuple[int, ...] = (4, 2, 1),
              *, smooth_radius_px: int = 0) -> "RgbdPyramid":
        """depth_m (H, W) metres (0 invalid), gray (H, W) in [0, 1], at the intrinsics' size.

        smooth_radius_px > 0: edge-preserving smoothing of the depth first (`smooth_depth`), as KinectFusion
        bilateral-filters before taking normals."""
        depth_m = np.asarray(depth_m, dtype=np.float64)
        if smooth_radius_px > 0:
            depth_m = smooth_depth(depth_m, radius_px=smooth_radius_px)
        gray = np.asarray(gray, dtype=np.float64)
        out = {}
        for s in strides:
            # Stride sampling keeps depth unmixed across edges; pixel s*i of the full image is pixel i here, so
            # the principal point and focal length simply divide by s.
            d = depth_m[::s, ::s]
            g = gray[::s, ::s]
            fx, fy, cx, cy = intrinsics.fx / s, intrinsics.fy / s, intrinsics.cx / s, intrinsics.cy / s
            verts = _vertices(d, fx, fy, cx, cy)
            normals, nok = _normals(d, verts)
            gv, gu = np.gradient(g)
            sel = d > 0
            out[s] = _Level(s, fx, fy, cx, cy, d, verts, normals, nok, verts[sel], g[sel],
                            np.stack([g, gu, gv], -1).reshape(-1, 3))
        return cls(out)


def _huber_weights(r: np.ndarray, delta: float) -> np.ndarray:
    a = np.abs(r)
    return np.where(a <= delta, 1.0, delta / np.maximum(a, 1e-12))


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise a x b for (N, 3) arrays (np.cross's generality costs 3x here)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def residuals(src: _Level, ref: _Level, ref_from_source: np.ndarray, cfg: AlignConfig):
    """Residuals and Jacobians (d r / d xi, left perturbation) at one level.

    Returns (r_geo (G,), J_geo (G, 6), w_geo (G,), r_col (C,), J_col (C, 6), w_col (C,)); the weights already hold
    the Huber factors and color_weight.
    """
    rot, t = ref_from_source[:3, :3], ref_from_source[:3, 3]
    y = src.points @ rot.T + t                       # (M, 3) source points in the reference camera
    h, w = ref.depth.shape
    front = y[:, 2] > 1e-3
    y, src_gray = y[front], src.point_gray[front]
    inv_z = 1.0 / y[:, 2]
    u = ref.fx * y[:, 0] * inv_z + ref.cx
    v = ref.fy * y[:, 1] * inv_z + ref.cy
    # Point-to-plane against the reference vertex at the projected pixel (projective association).
    ui = np.rint(u).astype(np.int64)
    vi = np.rint(v).astype(np.int64)
    gi = np.nonzero((ui >= 0) & (ui < w) & (vi >= 0) & (vi < h))[0]
    flat = vi[gi] * w + ui[gi]
    good = ref.normal_ok.reshape(-1)[flat]
    gi, flat = gi[good], flat[good]
    vq = ref.vertices.reshape(-1, 3)[flat]
    nq = ref.normals.reshape(-1, 3)[flat]
    yq = y[gi]
    diff = yq - vq
    keep = np.einsum("ij,ij->i", diff, diff) < cfg.max_pair_distance_m ** 2
    yq, nq, diff = yq[keep], nq[keep], diff[keep]
    r_geo = np.einsum("ij,ij->i", diff, nq)
    j_geo = np.concatenate([_cross(yq, nq), nq], 1)    # n . (omega x y + upsilon)
    w_geo = _huber_weights(r_geo, cfg.huber_depth_m)
    # Photometric: reference intensity (bilinear) at the projection minus the source pixel's intensity.
    if cfg.color_weight > 0:
        ci = np.nonzero((u >= 0) & (u <= w - 1) & (v >= 0) & (v <= h - 1))[0]
        uc, vc = u[ci], v[ci]
        u0 = np.minimum(uc.astype(np.int64), w - 2)
        v0 = np.minimum(vc.astype(np.int64), h - 2)
        f00 = v0 * w + u0
        dflat = ref.depth.reshape(-1)
        ok = (dflat[f00] > 0) & (dflat[f00 + 1] > 0) & (dflat[f00 + w] > 0) & (dflat[f00 + w + 1] > 0)
        ci, uc, vc, f00 = ci[ok], uc[ok], vc[ok], f00[ok]
        a = (uc - (f00 % w))[:, None]
        b = (vc - (f00 // w))[:, None]
        img = ref.gray_grads        # (h*w, 3): intensity, d/du, d/dv, interpolated together
        s = (img[f00] * (1 - a) * (1 - b) + img[f00 + 1] * a * (1 - b) + img[f00 + w] * (1 - a) * b
             + img[f00 + w + 1] * a * b)
        r_col = s[:, 0] - src_gray[ci]
        gu, gv = s[:, 1], s[:, 2]
        yc = y[ci]
        izc = inv_z[ci]
        d_dy = np.stack([gu * ref.fx * izc, gv * ref.fy * izc,
                         -(gu * ref.fx * yc[:, 0] + gv * ref.fy * yc[:, 1]) * izc * izc], 1)   # d I / d y
        j_col = np.concatenate([_cross(yc, d_dy), d_dy], 1)
        w_col = _huber_weights(r_col, cfg.huber_color) * cfg.color_weight
    else:
        r_col, j_col, w_col = np.zeros(0), np.zeros((0, 6)), np.zeros(0)
    return r_geo, j_geo, w_geo, r_col, j_col, w_col


def align(source: RgbdPyramid, reference: RgbdPyramid, ref_from_source_guess: np.ndarray, *,
          cfg: AlignConfig = AlignConfig()) -> AlignResult:
    """Gauss-Newton on point-to-plane + photometric residuals, coarse to fine, from a guess of ref_from_source."""
    pose = orthonormalized(ref_from_source_guess)
    steps = 0
    well_posed = True
    r_geo = np.zeros(0)
    for s, n_iter in zip(cfg.levels, cfg.iterations):
        src, ref = source.levels[s], reference.levels[s]
        for _ in range(n_iter):
            r_geo, j_geo, w_geo, r_col, j_col, w_col = residuals(src, ref, pose, cfg)
            a = (j_geo * w_geo[:, None]).T @ j_geo + (j_col * w_col[:, None]).T @ j_col
            g = (j_geo * w_geo[:, None]).T @ r_geo + (j_col * w_col[:, None]).T @ r_col
            eig = np.linalg.eigvalsh(a)
            if eig[0] <= 1e-9 * max(eig[-1], 1e-30):
                well_posed = False
                break
            xi = -np.linalg.solve(a, g)
            step = np.eye(4)
            step[:3, :3] = rotation_from_vector(xi[:3])
            step[:3, 3] = xi[3:]
            pose = orthonormalized(step @ pose)
            steps += 1
            if float(np.linalg.norm(xi)) < cfg.step_tolerance:
                break
        if not well_posed:
            break
    finest = source.levels[cfg.levels[-1]]
    if well_posed:   # score the final pose
        r_geo, *_ = residuals(finest, reference.levels[cfg.levels[-1]], pose, cfg)
    n_valid = max(len(finest.points), 1)
    inliers = np.abs(r_geo) <= 3 * cfg.huber_depth_m
    frac = float(inliers.sum()) / n_valid
    rms = float(np.sqrt(np.mean(r_geo[inliers] ** 2))) if inliers.any() else float("nan")
    correction = invert_pose(orthonormalized(ref_from_source_guess)) @ pose
    moved_m = float(np.linalg.norm(correction[:3, 3]))
    turned_deg = rotation_angle_deg(np.eye(3), correction[:3, :3])
    converged = well_posed and frac >= cfg.min_inlier_fraction and bool(np.all(np.isfinite(pose)))
    ok = converged and moved_m <= cfg.max_correction_m and turned_deg <= cfg.max_correction_deg
    return AlignResult(ref_from_source=pose, ok=ok, converged=converged, inlier_fraction=frac, rms_depth_m=rms,
                       iterations=steps)


def photometric_error(source: RgbdPyramid, reference: RgbdPyramid, ref_from_source: np.ndarray, *,
                      cfg: AlignConfig = AlignConfig()) -> float:
    """Median |reference intensity - source intensity| (gray in [0, 1]) over the source pixels that land on valid
    reference depth at the finest level, at this pose; inf when none do. Geometry alone cannot tell poses slid
    along a flat wall apart, texture can."""
    s = cfg.levels[-1]
    # residuals() skips the colour term at weight 0; the residual it returns is unweighted either way.
    *_, r_col, _, _ = residuals(source.levels[s], reference.levels[s], ref_from_source,
                                dataclasses.replace(cfg, color_weight=max(cfg.color_weight, 1e-6)))
    return float(np.median(np.abs(r_col))) if len(r_col) else float("inf")
