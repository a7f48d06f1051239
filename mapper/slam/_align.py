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

Two implementations of the per-pixel work, same math: the C++/OpenMP kernels `_align_native_ext` (native/align.cpp:
pyramid levels, depth smoothing, one Gauss-Newton iteration's normal equations) and the numpy reference twins
(`smooth_depth_reference`, `build_level_reference`, `normal_equations_reference`, `align_reference`), compared in
tests/mapper/test_slam_align_native.py. Native is used when it imports; env `GOSLAM_ALIGN=numpy` forces numpy
(`align_backend()` says which runs).

Conventions: camera optical frames; depth (H, W) metres, 0 = invalid; gray (H, W) intensity in [0, 1]. The unknown
is ref_from_source (a point X in the source camera is T @ X in the reference camera), updated on the left,
T <- exp(xi) T with xi = (omega, upsilon): rotation vector (rad) and translation (m).
"""
from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass

import numpy as np

from mapstore import invert_pose

from .._errors import InputError
from ._pose import orthonormalized, rotation_angle_deg

try:
    from . import _align_native_ext as _ext
except ImportError as exc:   # not built (optional extension, no compiler): the numpy reference runs
    _ext = None
    _NATIVE_IMPORT_ERROR = f"{type(exc).__name__}: {exc}"
else:
    _NATIVE_IMPORT_ERROR = ""

ALIGN_BACKENDS = ("native", "numpy")
ENV_VAR = "GOSLAM_ALIGN"


class AlignBackendError(InputError):
    def __init__(self, requested: str, *, unavailable: bool = False) -> None:
        if unavailable:
            msg = (f"{ENV_VAR}={requested}: mapper.slam._align_native_ext does not import ({_NATIVE_IMPORT_ERROR}); "
                   f"build it with `python setup.py build_ext --inplace` or set {ENV_VAR}=numpy")
        else:
            msg = f"{ENV_VAR}={requested!r}: expected one of {', '.join(ALIGN_BACKENDS)}"
        super().__init__(msg)


def native_align_available() -> bool:
    """True when the compiled alignment kernels imported."""
    return _ext is not None


def align_backend() -> str:
    """The implementation the alignment runs: env GOSLAM_ALIGN=native|numpy, else native when it imports."""
    requested = os.environ.get(ENV_VAR, "").strip().lower()
    if requested and requested not in ALIGN_BACKENDS:
        raise AlignBackendError(requested)
    if requested == "native" and _ext is None:
        raise AlignBackendError(requested, unavailable=True)
    if requested == "numpy":
        return "numpy"
    return "native" if _ext is not None else "numpy"


def _use_native(backend: str | None) -> bool:
    return (backend or align_backend()) == "native"


# The native kernels run on the caller's one thread, with no OpenMP team: on a shared 2-core machine a team of two
# waited at its barrier for whichever thread the scheduler parked (the finest level took 5.6 ms with 2 threads,
# 3.6 ms with 1, at load 7), and its idle workers spun against torch's intra-op threads; the build runs mapping
# concurrently on the other core instead (mapper/slam/_pipeline.py).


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
    step_tolerance: float = 1e-5                 # stop the finest level when |xi| falls below this (rad / m)
    coarse_step_tolerance: float = 1e-4          # ... a coarser one (the next level refines it anyway)
    affine_brightness: bool = False              # compare a * source + b with the reference intensity, (a, b) fitted
                                                 # per level at the current pose (`brightness_affine`): auto exposure
                                                 # and white balance change a scene's gray between two views


def inlier_threshold_m(cfg: AlignConfig) -> float:
    """A point-to-plane residual within this (metres) is a geometric inlier: 3 Huber thresholds, past which the
    Huber weight has fallen to a third. The one rule for the native kernels and the numpy reference."""
    return 3 * cfg.huber_depth_m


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


def smooth_depth(depth_m: np.ndarray, *, radius_px: int = 2, sigma_px: float = 1.5, max_step_rel: float = 0.03,
                 backend: str | None = None) -> np.ndarray:
    """Edge-preserving smoothing of a depth image (H, W) metres, 0 invalid: a Gaussian-weighted mean over the
    (2r+1)^2 window of the valid neighbours within max_step_rel of the centre's depth (a truncated bilateral
    filter). Invalid pixels stay invalid. Returns (H, W) float64 metres."""
    if _use_native(backend):
        return _ext.smooth_depth(np.asarray(depth_m, dtype=np.float64), int(radius_px), float(sigma_px),
                                 float(max_step_rel))
    return smooth_depth_reference(depth_m, radius_px=radius_px, sigma_px=sigma_px, max_step_rel=max_step_rel)


def smooth_depth_reference(depth_m: np.ndarray, *, radius_px: int = 2, sigma_px: float = 1.5,
                           max_step_rel: float = 0.03) -> np.ndarray:
    """numpy twin of `smooth_depth` (the reference the native kernel is tested against)."""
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
              *, smooth_radius_px: int = 0, backend: str | None = None) -> "RgbdPyramid":
        """depth_m (H, W) metres (0 invalid), gray (H, W) in [0, 1], at the intrinsics' size.

        smooth_radius_px > 0: edge-preserving smoothing of the depth first (`smooth_depth`), as KinectFusion
        bilateral-filters before taking normals. backend: "native" | "numpy" | None (`align_backend()`)."""
        backend = backend or align_backend()
        depth_m = np.asarray(depth_m, dtype=np.float64)
        if smooth_radius_px > 0:
            depth_m = smooth_depth(depth_m, radius_px=smooth_radius_px, backend=backend)
        gray = np.asarray(gray, dtype=np.float64)
        make = build_level if backend == "native" else build_level_reference
        out = {}
        for s in strides:
            # Stride sampling keeps depth unmixed across edges; pixel s*i of the full image is pixel i here, so
            # the principal point and focal length simply divide by s. Gray is low-passed first (`sampled_gray`).
            out[s] = make(np.ascontiguousarray(depth_m[::s, ::s]), sampled_gray(gray, s), s,
                          intrinsics.fx / s, intrinsics.fy / s, intrinsics.cx / s, intrinsics.cy / s)
        return cls(out)


# Gaussian sigma per unit of stride of the low-pass before a coarse level samples gray every s-th pixel. 0.25 left
# the open office's whiteboard glance tilted (1.3 deg); 0.35 / 0.5 / 0.7 fixed it (<= 0.1 deg) with `fast`
# tracking-only ATE on the office loop (seed 0, tuning) 0.279 cm unfiltered -> 0.306 / 0.318 / 0.323, office seed 1
# (held back) 0.530 -> 0.304 / 0.309 / 0.310. At 0.35, bench_speed's tracking-ATE rooms (its probe, unfiltered and
# filtered alternating): living 0.445 -> 0.446 / seed 1 0.363 -> 0.363, bedroom 0.167 -> 0.167 / 0.157 -> 0.157 cm.
_LOWPASS_SIGMA_PER_STRIDE = 0.35


def sampled_gray(gray: np.ndarray, stride: int) -> np.ndarray:
    """Every stride-th pixel of (H, W) gray after a centred Gaussian low-pass of sigma 0.35 * stride (edges
    replicated): (ceil(H / s), ceil(W / s)) float64, contiguous; stride 1 is gray itself.

    Why: texture finer than the stride (writing on a whiteboard, 1-px lines at 160x120) sampled without a low-pass
    becomes a moire that moves unlike the view, and the coarse levels' photometric term followed it: the open
    office's first glance at its whiteboard (frames 6-10, the camera turning in place) tilted tracking by 1-3
    degrees, which every later pose kept (the map 5 cm low at the camera, keyboards boxed off in height). Centred,
    so pixel s*i keeps its place and the level's intrinsics stay exact. The blur is evaluated at the kept pixels
    only (each pass a sum of a few strided shifted copies)."""
    gray = np.asarray(gray, dtype=np.float64)
    if stride <= 1:
        return np.ascontiguousarray(gray)
    sigma = _LOWPASS_SIGMA_PER_STRIDE * stride
    r = int(np.ceil(3 * sigma))
    k = np.exp(-0.5 * (np.arange(-r, r + 1) / sigma) ** 2)
    k /= k.sum()
    g = np.pad(gray, r, mode="edge")
    h, w = gray.shape
    cols = sum(k[i] * g[:, i:i + w:stride] for i in range(2 * r + 1))          # (h + 2r, ceil(w / s))
    return np.ascontiguousarray(sum(k[i] * cols[i:i + h:stride] for i in range(2 * r + 1)))


def sampled_gray_reference(gray: np.ndarray, stride: int) -> np.ndarray:
    """Twin of `sampled_gray`: the whole image blurred by scipy's Gaussian filter (same sigma, same radius), then
    sampled."""
    from scipy.ndimage import gaussian_filter

    gray = np.asarray(gray, dtype=np.float64)
    if stride <= 1:
        return gray
    sigma = _LOWPASS_SIGMA_PER_STRIDE * stride
    return gaussian_filter(gray, sigma, mode="nearest", truncate=np.ceil(3 * sigma) / sigma)[::stride, ::stride]


def build_level(depth_m: np.ndarray, gray: np.ndarray, stride: int, fx: float, fy: float, cx: float, cy: float
                ) -> _Level:
    """One pyramid level from its (h, w) depth (metres, 0 invalid) and gray, intrinsics already divided by the
    stride: vertices, normals, intensity gradients, valid points (native kernel)."""
    verts, normals, nok, gray_grads, points, point_gray = _ext.build_level(depth_m, gray, fx, fy, cx, cy)
    return _Level(stride, fx, fy, cx, cy, np.asarray(depth_m, np.float64), verts, normals, nok.view(bool), points,
                  point_gray, gray_grads)


def build_level_reference(depth_m: np.ndarray, gray: np.ndarray, stride: int, fx: float, fy: float, cx: float,
                          cy: float) -> _Level:
    """numpy twin of `build_level`."""
    d = np.asarray(depth_m, np.float64)
    g = np.asarray(gray, np.float64)
    verts = _vertices(d, fx, fy, cx, cy)
    normals, nok = _normals(d, verts)
    gv, gu = np.gradient(g)
    sel = d > 0
    return _Level(stride, fx, fy, cx, cy, d, verts, normals, nok, verts[sel], g[sel],
                  np.stack([g, gu, gv], -1).reshape(-1, 3))


_MIN_BRIGHTNESS_PAIRS = 50          # fewer associated pixels than this: no fit, identity
_BRIGHTNESS_GAIN_RANGE = (0.5, 2.0)  # exposure steps are +-0.6 stops at most (a gain of 1.5); beyond is a bad fit


def brightness_affine(src: _Level, ref: _Level, ref_from_source: np.ndarray, cfg: AlignConfig,
                      iterations: int = 4, *, backend: str | None = None) -> tuple[float, float]:
    """(a, b) such that a * source gray + b best matches the reference gray at this pose (the affine brightness
    model of direct odometry, DSO's exposure compensation in its simplest form).

    Pairs: source points that project (nearest pixel) onto valid reference depth within max_pair_distance_m of
    their own depth (the same surface). Fitted by iteratively reweighted least squares with the Huber weights of
    the photometric term (occlusions and specular spots are outliers). (1, 0) when too few pairs or the fit leaves
    the plausible gain range. backend: "native" | "numpy" | None (`align_backend()`); the native kernel is the
    fast twin of `brightness_affine_reference` (the same pairs; sums in another order, so equal to round-off).
    Why native: in numpy it was a fifth of tracking's CPU, and its many small array operations each took the GIL
    back from the mapping thread."""
    if _use_native(backend):
        return _ext.brightness_affine(src.points, src.point_gray, ref.depth, ref.gray_grads,
                                      np.ascontiguousarray(ref_from_source, np.float64), ref.fx, ref.fy, ref.cx,
                                      ref.cy, cfg.max_pair_distance_m, cfg.huber_color, int(iterations),
                                      _MIN_BRIGHTNESS_PAIRS, *_BRIGHTNESS_GAIN_RANGE)
    return brightness_affine_reference(src, ref, ref_from_source, cfg, iterations)


def brightness_affine_reference(src: _Level, ref: _Level, ref_from_source: np.ndarray, cfg: AlignConfig,
                                iterations: int = 4) -> tuple[float, float]:
    """numpy twin of `brightness_affine`."""
    rot, t = ref_from_source[:3, :3], ref_from_source[:3, 3]
    y = src.points @ rot.T + t
    h, w = ref.depth.shape
    z = y[:, 2]
    front = z > 1e-3
    zs = np.where(front, z, 1.0)
    ui = np.rint(ref.fx * y[:, 0] / zs + ref.cx).astype(np.int64)
    vi = np.rint(ref.fy * y[:, 1] / zs + ref.cy).astype(np.int64)
    inside = front & (ui >= 0) & (ui < w) & (vi >= 0) & (vi < h)
    idx = np.nonzero(inside)[0]
    flat = vi[idx] * w + ui[idx]
    ref_z = ref.depth.reshape(-1)[flat]
    same = (ref_z > 0) & (np.abs(ref_z - z[idx]) < cfg.max_pair_distance_m)
    x = src.point_gray[idx[same]]
    g = ref.gray_grads[flat[same], 0]
    if len(x) < _MIN_BRIGHTNESS_PAIRS:
        return 1.0, 0.0
    a, b = 1.0, 0.0
    wt = np.ones_like(x)
    for _ in range(iterations):
        sw, sx, sg = wt.sum(), (wt * x).sum(), (wt * g).sum()
        sxx, sxg = (wt * x * x).sum(), (wt * x * g).sum()
        det = sw * sxx - sx * sx
        if det <= 1e-12 * max(sw * sxx, 1e-30):   # one intensity only: a gain and an offset are not separable
            return 1.0, 0.0
        a = (sw * sxg - sx * sg) / det
        b = (sg - a * sx) / sw
        wt = _huber_weights(g - (a * x + b), cfg.huber_color)
    if not (_BRIGHTNESS_GAIN_RANGE[0] <= a <= _BRIGHTNESS_GAIN_RANGE[1]) or not np.isfinite(b):
        return 1.0, 0.0
    return float(a), float(b)


def _relit(src: _Level, ref: _Level, ref_from_source: np.ndarray, cfg: AlignConfig, backend: str | None) -> _Level:
    """The source level with its intensities mapped into the reference's brightness (cfg.affine_brightness)."""
    if not cfg.affine_brightness or cfg.color_weight <= 0:
        return src
    a, b = brightness_affine(src, ref, ref_from_source, cfg, backend=backend)
    if a == 1.0 and b == 0.0:
        return src
    return dataclasses.replace(src, point_gray=a * src.point_gray + b)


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


@dataclass(frozen=True)
class NormalEquations:
    """One Gauss-Newton iteration's system at one level: jtj xi = -jtr (both terms, Huber and colour weights in)."""

    jtj: np.ndarray             # (6, 6) float64, sum w J^T J
    jtr: np.ndarray             # (6,) float64, sum w J^T r
    geo_count: int              # point-to-plane residuals (associated pairs)
    color_count: int            # photometric residuals
    inliers: int                # point-to-plane residuals with |r| <= inlier_threshold_m(cfg)
    inlier_sq_sum_m2: float     # sum of their r^2, m^2
    r_geo: np.ndarray | None    # (geo_count,) metres, in source-point order; only when asked for
    r_col: np.ndarray | None    # (color_count,) gray; only when asked for


def normal_equations(src: _Level, ref: _Level, ref_from_source: np.ndarray, cfg: AlignConfig, *,
                     want_residuals: bool = False, backend: str | None = None) -> NormalEquations:
    """The normal equations of `residuals` at one level and pose (native kernel unless backend says numpy)."""
    if not _use_native(backend):
        return normal_equations_reference(src, ref, ref_from_source, cfg)
    a, g, n_geo, n_col, n_in, sq, r_geo, r_col = _ext.normal_equations(
        src.points, src.point_gray, ref.vertices, ref.normals, np.asarray(ref.normal_ok).view(np.uint8), ref.depth,
        ref.gray_grads, np.asarray(ref_from_source, np.float64), ref.fx, ref.fy, ref.cx, ref.cy,
        cfg.max_pair_distance_m, cfg.huber_depth_m, cfg.huber_color, cfg.color_weight, inlier_threshold_m(cfg),
        want_residuals)
    return NormalEquations(a, g, int(n_geo), int(n_col), int(n_in), float(sq), r_geo, r_col)


def normal_equations_reference(src: _Level, ref: _Level, ref_from_source: np.ndarray,
                               cfg: AlignConfig) -> NormalEquations:
    """numpy twin of `normal_equations`, built on `residuals` (always returns the residuals)."""
    r_geo, j_geo, w_geo, r_col, j_col, w_col = residuals(src, ref, ref_from_source, cfg)
    a = (j_geo * w_geo[:, None]).T @ j_geo + (j_col * w_col[:, None]).T @ j_col
    g = (j_geo * w_geo[:, None]).T @ r_geo + (j_col * w_col[:, None]).T @ r_col
    inliers = np.abs(r_geo) <= inlier_threshold_m(cfg)
    return NormalEquations(a, g, len(r_geo), len(r_col), int(inliers.sum()), float(np.sum(r_geo[inliers] ** 2)),
                           r_geo, r_col)


def _gauss_newton_reference(src: _Level, ref: _Level, pose: np.ndarray, cfg: AlignConfig, n_iter: int,
                            step_tolerance: float) -> tuple[np.ndarray, int, bool]:
    """Up to n_iter Gauss-Newton steps at one level from ref_from_source `pose`, on the numpy kernels.
    Returns (pose, steps, well_posed); stops early when |xi| < step_tolerance."""
    steps = 0
    for _ in range(n_iter):
        ne = normal_equations_reference(src, ref, pose, cfg)
        a, g = ne.jtj, ne.jtr
        eig = np.linalg.eigvalsh(a)
        if eig[0] <= 1e-9 * max(eig[-1], 1e-30):
            return pose, steps, False
        xi = -np.linalg.solve(a, g)
        step = np.eye(4)
        step[:3, :3] = rotation_from_vector(xi[:3])
        step[:3, 3] = xi[3:]
        pose = orthonormalized(step @ pose)
        steps += 1
        if float(np.linalg.norm(xi)) < step_tolerance:
            break
    return pose, steps, True


def _gauss_newton_native(src: _Level, ref: _Level, pose: np.ndarray, cfg: AlignConfig, n_iter: int,
                         step_tolerance: float) -> tuple[np.ndarray, int, bool]:
    """`_gauss_newton_reference` in one native call (the loop too: its numpy bookkeeping cost ~40 % of the kernel);
    the rotation is re-orthonormalised once per level instead of once per step."""
    pose, steps, well_posed = _ext.gauss_newton(
        src.points, src.point_gray, ref.vertices, ref.normals, np.asarray(ref.normal_ok).view(np.uint8), ref.depth,
        ref.gray_grads, np.ascontiguousarray(pose, np.float64), ref.fx, ref.fy, ref.cx, ref.cy,
        cfg.max_pair_distance_m, cfg.huber_depth_m, cfg.huber_color, cfg.color_weight, inlier_threshold_m(cfg),
        int(n_iter), float(step_tolerance))
    return orthonormalized(pose), int(steps), bool(well_posed)


def align(source: RgbdPyramid, reference: RgbdPyramid, ref_from_source_guess: np.ndarray, *,
          cfg: AlignConfig = AlignConfig(), backend: str | None = None) -> AlignResult:
    """Gauss-Newton on point-to-plane + photometric residuals, coarse to fine, from a guess of ref_from_source.
    backend: "native" | "numpy" | None (`align_backend()`); both give the same pose to float64 round-off."""
    backend = backend or align_backend()
    level_fit = _gauss_newton_native if _use_native(backend) else _gauss_newton_reference
    pose = orthonormalized(ref_from_source_guess)
    steps = 0
    well_posed = True
    for k, (s, n_iter) in enumerate(zip(cfg.levels, cfg.iterations)):
        tol = cfg.step_tolerance if k == len(cfg.levels) - 1 else cfg.coarse_step_tolerance
        src = _relit(source.levels[s], reference.levels[s], pose, cfg, backend)   # brightness re-fitted per level
        pose, n, well_posed = level_fit(src, reference.levels[s], pose, cfg, n_iter, tol)
        steps += n
        if not well_posed:
            break
    finest = source.levels[cfg.levels[-1]]
    n_inliers, inlier_sq = 0, 0.0
    if well_posed:   # score the final pose: geometric inliers only, so the colour term need not run
        last = normal_equations(finest, reference.levels[cfg.levels[-1]], pose,
                                dataclasses.replace(cfg, color_weight=0.0), backend=backend)
        n_inliers, inlier_sq = last.inliers, last.inlier_sq_sum_m2
    n_valid = max(len(finest.points), 1)
    frac = float(n_inliers) / n_valid
    rms = float(np.sqrt(inlier_sq / n_inliers)) if n_inliers else float("nan")
    correction = invert_pose(orthonormalized(ref_from_source_guess)) @ pose
    moved_m = float(np.linalg.norm(correction[:3, 3]))
    turned_deg = rotation_angle_deg(np.eye(3), correction[:3, :3])
    converged = well_posed and frac >= cfg.min_inlier_fraction and bool(np.all(np.isfinite(pose)))
    ok = converged and moved_m <= cfg.max_correction_m and turned_deg <= cfg.max_correction_deg
    return AlignResult(ref_from_source=pose, ok=ok, converged=converged, inlier_fraction=frac, rms_depth_m=rms,
                       iterations=steps)


def align_reference(source: RgbdPyramid, reference: RgbdPyramid, ref_from_source_guess: np.ndarray, *,
                    cfg: AlignConfig = AlignConfig()) -> AlignResult:
    """`align` on the numpy reference kernels (the twin the native path is tested against)."""
    return align(source, reference, ref_from_source_guess, cfg=cfg, backend="numpy")


def photometric_error(source: RgbdPyramid, reference: RgbdPyramid, ref_from_source: np.ndarray, *,
                      cfg: AlignConfig = AlignConfig(), backend: str | None = None) -> float:
    """Median |reference intensity - source intensity| (gray in [0, 1]) over the source pixels that land on valid
    reference depth at the finest level, at this pose; inf when none do. With cfg.affine_brightness the source
    intensity is first mapped into the reference's brightness (`brightness_affine` at this pose). Geometry alone
    cannot tell poses slid along a flat wall apart, texture can."""
    s = cfg.levels[-1]
    # The colour term is skipped at weight 0; the residual returned is unweighted either way.
    cfg = dataclasses.replace(cfg, color_weight=max(cfg.color_weight, 1e-6))
    src = _relit(source.levels[s], reference.levels[s], ref_from_source, cfg, backend)
    r_col = normal_equations(src, reference.levels[s], ref_from_source, cfg,
                             want_residuals=True, backend=backend).r_col
    return float(np.median(np.abs(r_col))) if len(r_col) else float("inf")
