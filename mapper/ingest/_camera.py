"""Camera geometry of real logs: lens undistortion and depth registered to the colour camera.

Undistortion keeps the camera matrix K: a rectified pixel (u, v) is normalised with K, pushed through the
CameraInfo distortion model (the forward model, so no iterative inversion), and the source image is sampled at
the distorted position -- colour bilinearly, depth bilinearly only inside one surface (the four neighbours agree
within 3 %) and by nearest neighbour elsewhere, so no depth is ever invented by blending a foreground edge with
the background behind it; instance ids by nearest neighbour. Pixels whose source lies outside the image become 0 (invalid).

Registration forward-projects every valid depth pixel into the colour camera (depth K, color_from_depth, colour K)
and keeps the nearest surface per colour pixel (z-buffer); colour pixels no depth pixel lands on stay 0.

Every fast function has a per-pixel `*_reference` twin the tests compare it with.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# distortion_model -> number of coefficients it reads from CameraInfo.d
DISTORTION_MODELS = {"plumb_bob": 5, "rational_polynomial": 8, "equidistant": 4}


@dataclass(frozen=True)
class CameraModel:
    """A CameraInfo: k (3, 3) float64 pixels; width, height pixels; distortion model and its d coefficients."""

    k: np.ndarray
    width: int
    height: int
    distortion_model: str
    d: tuple[float, ...]
    frame_id: str = ""

    @property
    def distorted(self) -> bool:
        return any(v != 0.0 for v in self.d)

    def coefficients(self) -> tuple[float, ...]:
        """d padded with zeros to the model's length (a short d is what many drivers write)."""
        n = DISTORTION_MODELS[self.distortion_model]
        return tuple(self.d[:n]) + (0.0,) * max(0, n - len(self.d))

    def unsupported_reason(self) -> str | None:
        """Why this distortion cannot be undistorted here, or None."""
        if not self.distorted:
            return None
        if self.distortion_model not in DISTORTION_MODELS:
            return (f"distortion model {self.distortion_model!r} with d = {list(self.d)} is not supported "
                    f"(supported: {', '.join(DISTORTION_MODELS)})")
        n = DISTORTION_MODELS[self.distortion_model]
        if any(v != 0.0 for v in self.d[n:]):
            return f"{self.distortion_model} takes {n} coefficients, d has {len(self.d)} non-zero ones"
        return None


def distort_normalised(x: np.ndarray, y: np.ndarray, model: str, d) -> tuple[np.ndarray, np.ndarray]:
    """Distorted normalised coordinates of undistorted ones (x = X/Z, y = Y/Z), any matching shapes."""
    if model == "equidistant":
        k1, k2, k3, k4 = d
        r = np.sqrt(x * x + y * y)
        theta = np.arctan(r)
        t2 = theta * theta
        theta_d = theta * (1 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * k4))))
        with np.errstate(divide="ignore", invalid="ignore"):
            scale = np.where(r > 1e-12, theta_d / r, 1.0)
        return x * scale, y * scale
    if model == "plumb_bob":
        k1, k2, p1, p2, k3 = d
        k4 = k5 = k6 = 0.0
    else:
        k1, k2, p1, p2, k3, k4, k5, k6 = d
    r2 = x * x + y * y
    radial = (1 + r2 * (k1 + r2 * (k2 + r2 * k3))) / (1 + r2 * (k4 + r2 * (k5 + r2 * k6)))
    xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
    yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
    return xd, yd


def undistort_maps(cam: CameraModel) -> tuple[np.ndarray, np.ndarray]:
    """(map_u, map_v): (H, W) float32 source pixel of each rectified pixel (same K), in the distorted image."""
    k = cam.k
    fx, fy, cx, cy, skew = k[0, 0], k[1, 1], k[0, 2], k[1, 2], k[0, 1]
    v, u = np.mgrid[0:cam.height, 0:cam.width].astype(np.float64)
    y = (v - cy) / fy
    x = (u - cx - skew * y) / fx
    xd, yd = distort_normalised(x, y, cam.distortion_model, cam.coefficients())
    return (fx * xd + skew * yd + cx).astype(np.float32), (fy * yd + cy).astype(np.float32)


def undistort_maps_reference(cam: CameraModel) -> tuple[np.ndarray, np.ndarray]:
    """Pixel-by-pixel twin of undistort_maps, each model written out from its textbook formula."""
    k = cam.k
    fx, fy, cx, cy, skew = k[0, 0], k[1, 1], k[0, 2], k[1, 2], k[0, 1]
    d = cam.coefficients()
    mu = np.zeros((cam.height, cam.width), np.float32)
    mv = np.zeros((cam.height, cam.width), np.float32)
    for v in range(cam.height):
        for u in range(cam.width):
            y = (v - cy) / fy
            x = (u - cx - skew * y) / fx
            if cam.distortion_model == "equidistant":
                r = math.hypot(x, y)
                th = math.atan(r)
                thd = th * (1 + d[0] * th ** 2 + d[1] * th ** 4 + d[2] * th ** 6 + d[3] * th ** 8)
                s = thd / r if r > 1e-12 else 1.0
                xd, yd = x * s, y * s
            else:
                kk = list(d) + [0.0] * (8 - len(d))
                k1, k2, p1, p2, k3, k4, k5, k6 = kk
                r2 = x * x + y * y
                radial = (1 + k1 * r2 + k2 * r2 ** 2 + k3 * r2 ** 3) / (1 + k4 * r2 + k5 * r2 ** 2 + k6 * r2 ** 3)
                xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
                yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
            mu[v, u] = fx * xd + skew * yd + cx
            mv[v, u] = fy * yd + cy
    return mu, mv


def remap_nearest(img: np.ndarray, map_u: np.ndarray, map_v: np.ndarray) -> np.ndarray:
    """img sampled at the nearest source pixel; outside the image -> 0. img: (H, W[, C]); maps (H', W')."""
    h, w = img.shape[:2]
    ui = np.rint(map_u).astype(np.int64)
    vi = np.rint(map_v).astype(np.int64)
    ok = (ui >= 0) & (ui < w) & (vi >= 0) & (vi < h)
    out = np.zeros(map_u.shape + img.shape[2:], dtype=img.dtype)
    out[ok] = img[vi[ok], ui[ok]]
    return out


def remap_depth(depth_m: np.ndarray, map_u: np.ndarray, map_v: np.ndarray, *, edge_ratio: float = 0.03,
                edges: str = "nearest") -> np.ndarray:
    """Depth (H, W) float32 metres sampled at (map_u, map_v), edge-aware: bilinear where the four neighbours are
    valid and within `edge_ratio` of each other (one surface), else the nearest neighbour (edges="nearest") or
    0 (edges="invalid") -- so no depth is ever blended across an occlusion edge or with an invalid pixel.
    Outside the image -> 0."""
    h, w = depth_m.shape
    near = remap_nearest(depth_m, map_u, map_v) if edges == "nearest" else np.zeros(map_u.shape, np.float32)
    u0 = np.floor(map_u).astype(np.int64)
    v0 = np.floor(map_v).astype(np.int64)
    inside = (u0 >= 0) & (u0 + 1 < w) & (v0 >= 0) & (v0 + 1 < h)
    u0c, v0c = np.clip(u0, 0, w - 2), np.clip(v0, 0, h - 2)
    d00, d01 = depth_m[v0c, u0c], depth_m[v0c, u0c + 1]
    d10, d11 = depth_m[v0c + 1, u0c], depth_m[v0c + 1, u0c + 1]
    lo = np.minimum(np.minimum(d00, d01), np.minimum(d10, d11))
    hi = np.maximum(np.maximum(d00, d01), np.maximum(d10, d11))
    smooth = inside & (lo > 0) & (hi - lo <= edge_ratio * lo)
    fu = (map_u - u0).astype(np.float32)
    fv = (map_v - v0).astype(np.float32)
    bil = (1 - fv) * ((1 - fu) * d00 + fu * d01) + fv * ((1 - fu) * d10 + fu * d11)
    return np.where(smooth, bil, near).astype(np.float32)


def remap_depth_reference(depth_m: np.ndarray, map_u: np.ndarray, map_v: np.ndarray, *,
                          edge_ratio: float = 0.03, edges: str = "nearest") -> np.ndarray:
    """Pixel-by-pixel twin of remap_depth."""
    h, w = depth_m.shape
    out = np.zeros(map_u.shape, np.float32)
    for i in range(map_u.shape[0]):
        for j in range(map_u.shape[1]):
            u, v = float(map_u[i, j]), float(map_v[i, j])
            u0, v0 = math.floor(u), math.floor(v)
            if 0 <= u0 and u0 + 1 < w and 0 <= v0 and v0 + 1 < h:
                q = [float(depth_m[v0, u0]), float(depth_m[v0, u0 + 1]), float(depth_m[v0 + 1, u0]),
                     float(depth_m[v0 + 1, u0 + 1])]
                if min(q) > 0 and max(q) - min(q) <= edge_ratio * min(q):
                    a, b = u - u0, v - v0
                    out[i, j] = (1 - b) * ((1 - a) * q[0] + a * q[1]) + b * ((1 - a) * q[2] + a * q[3])
                    continue
            ui, vi = int(np.rint(u)), int(np.rint(v))
            if edges == "nearest" and 0 <= ui < w and 0 <= vi < h:
                out[i, j] = depth_m[vi, ui]
    return out


def remap_bilinear(img: np.ndarray, map_u: np.ndarray, map_v: np.ndarray) -> np.ndarray:
    """img (H, W, C) uint8 sampled bilinearly at (map_u, map_v); a source outside the image -> 0."""
    h, w = img.shape[:2]
    u0 = np.floor(map_u).astype(np.int64)
    v0 = np.floor(map_v).astype(np.int64)
    fu = (map_u - u0).astype(np.float32)[..., None]
    fv = (map_v - v0).astype(np.float32)[..., None]
    ok = (map_u >= -0.5) & (map_u <= w - 0.5) & (map_v >= -0.5) & (map_v <= h - 0.5)
    u0c, u1c = np.clip(u0, 0, w - 1), np.clip(u0 + 1, 0, w - 1)
    v0c, v1c = np.clip(v0, 0, h - 1), np.clip(v0 + 1, 0, h - 1)
    f = img.astype(np.float32)
    out = ((1 - fv) * ((1 - fu) * f[v0c, u0c] + fu * f[v0c, u1c]) + fv * ((1 - fu) * f[v1c, u0c] + fu * f[v1c, u1c]))
    out[~ok] = 0
    return np.clip(np.rint(out), 0, 255).astype(img.dtype)


class Undistorter:
    """Maps computed once per camera, with the neighbour indices and weights precomputed, so a frame costs only
    the gathers; colour(), depth() and labels() give the same values as remap_bilinear / remap_depth /
    remap_nearest with the maps (tests compare them)."""

    def __init__(self, cam: CameraModel, *, edge_ratio: float = 0.03) -> None:
        self.cam = cam
        self.edge_ratio = edge_ratio
        self.map_u, self.map_v = mu, mv = undistort_maps(cam)
        h, w = cam.height, cam.width
        u0 = np.floor(mu).astype(np.int64)
        v0 = np.floor(mv).astype(np.int64)
        self._fu = (mu - u0).astype(np.float32).ravel()
        self._fv = (mv - v0).astype(np.float32).ravel()
        self._ok_color = ((mu >= -0.5) & (mu <= w - 0.5) & (mv >= -0.5) & (mv <= h - 0.5)).ravel()
        u0c, u1c = np.clip(u0, 0, w - 1), np.clip(u0 + 1, 0, w - 1)
        v0c, v1c = np.clip(v0, 0, h - 1), np.clip(v0 + 1, 0, h - 1)
        self._c = [(v0c * w + u0c).ravel(), (v0c * w + u1c).ravel(), (v1c * w + u0c).ravel(), (v1c * w + u1c).ravel()]
        self._inside = ((u0 >= 0) & (u0 + 1 < w) & (v0 >= 0) & (v0 + 1 < h)).ravel()
        ud, vd = np.clip(u0, 0, w - 2), np.clip(v0, 0, h - 2)
        self._d = [(vd * w + ud).ravel(), (vd * w + ud + 1).ravel(), ((vd + 1) * w + ud).ravel(),
                   ((vd + 1) * w + ud + 1).ravel()]
        ui, vi = np.rint(mu).astype(np.int64), np.rint(mv).astype(np.int64)
        self._near_ok = ((ui >= 0) & (ui < w) & (vi >= 0) & (vi < h)).ravel()
        self._near = (np.clip(vi, 0, h - 1) * w + np.clip(ui, 0, w - 1)).ravel()
        self._shape = (h, w)

    def color(self, rgb: np.ndarray) -> np.ndarray:
        f = rgb.reshape(-1, rgb.shape[-1]).astype(np.float32)
        fu, fv = self._fu[:, None], self._fv[:, None]
        a, b, c, d = (f[i] for i in self._c)
        out = (1 - fv) * ((1 - fu) * a + fu * b) + fv * ((1 - fu) * c + fu * d)
        out[~self._ok_color] = 0
        return np.clip(np.rint(out), 0, 255).astype(rgb.dtype).reshape(self._shape + rgb.shape[2:])

    def depth(self, depth_m: np.ndarray) -> np.ndarray:
        f = depth_m.ravel()
        near = np.where(self._near_ok, f[self._near], 0).astype(np.float32)
        d00, d01, d10, d11 = (f[i] for i in self._d)
        lo = np.minimum(np.minimum(d00, d01), np.minimum(d10, d11))
        hi = np.maximum(np.maximum(d00, d01), np.maximum(d10, d11))
        smooth = self._inside & (lo > 0) & (hi - lo <= self.edge_ratio * lo)
        fu, fv = self._fu, self._fv
        bil = (1 - fv) * ((1 - fu) * d00 + fu * d01) + fv * ((1 - fu) * d10 + fu * d11)
        return np.where(smooth, bil, near).astype(np.float32).reshape(self._shape)

    def labels(self, ids: np.ndarray) -> np.ndarray:
        f = ids.ravel()
        return np.where(self._near_ok, f[self._near], 0).astype(ids.dtype).reshape(self._shape)


def _forward_zbuffer(depth_m, depth_k, color_k, color_from_depth, color_size) -> np.ndarray:
    """(H_c, W_c) float64: nearest forward-projected depth per colour pixel (0 where none lands)."""
    wc, hc = color_size
    v, u = np.nonzero(depth_m > 0)
    z = depth_m[v, u].astype(np.float64)
    pix = np.stack([u.astype(np.float64), v.astype(np.float64), np.ones_like(z)])
    pts = (np.linalg.inv(depth_k) @ pix) * z                       # (3, N) depth optical frame
    pc = color_from_depth[:3, :3] @ pts + color_from_depth[:3, 3:4]
    front = pc[2] > 1e-6
    proj = color_k @ pc[:, front]
    uc = np.rint(proj[0] / proj[2]).astype(np.int64)
    vc = np.rint(proj[1] / proj[2]).astype(np.int64)
    zc = pc[2, front]
    ok = (uc >= 0) & (uc < wc) & (vc >= 0) & (vc < hc)
    flat, zc = vc[ok] * wc + uc[ok], zc[ok]
    # z-buffer: the nearest surface wins (sort by pixel, then depth; keep each pixel's first)
    order = np.lexsort((zc, flat))
    flat, zc = flat[order], zc[order]
    first = np.ones(len(flat), bool)
    first[1:] = flat[1:] != flat[:-1]
    out = np.zeros(wc * hc)
    out[flat[first]] = zc[first]
    return out.reshape(hc, wc)


def _seed_fill(z: np.ndarray) -> np.ndarray:
    """Holes of a forward-projected z-buffer seeded with the nearest surface among their 3x3 neighbours."""
    big = np.where(z > 0, z, np.inf)
    p = np.pad(big, 1, constant_values=np.inf)
    h, w = z.shape
    m = np.min(np.stack([p[i:i + h, j:j + w] for i in range(3) for j in range(3)]), axis=0)
    return np.where(z > 0, z, np.where(np.isfinite(m), m, 0.0))


def register_depth(depth_m: np.ndarray, *, depth_k: np.ndarray, color_k: np.ndarray, color_from_depth: np.ndarray,
                   color_size: tuple[int, int], iterations: int = 3, tolerance: float = 0.01) -> np.ndarray:
    """Depth seen by the colour camera: (H_c, W_c) float32 metres, 0 where it is not known.

    depth_m: (H_d, W_d) float32 metres in the depth optical frame (0 invalid); depth_k, color_k: (3, 3);
    color_from_depth: (4, 4) metres, colour optical <- depth optical; color_size: (width, height).
    Forward projection with a z-buffer gives each colour pixel the nearest surface landing on it (holes seeded
    from their neighbours); each colour pixel's ray is then intersected with that surface exactly, by sampling
    the depth image where the ray's point projects (bilinear inside one surface only, `remap_depth`) and moving
    along the ray until the two agree. A pixel whose ray meets no such surface within `tolerance` (relative) -- an
    occlusion edge, a hole -- stays 0, so no depth is invented across an edge and the 0.5 px rounding of the z-buffer is gone.
    """
    wc, hc = color_size
    seed = _seed_fill(_forward_zbuffer(depth_m, depth_k, color_k, color_from_depth, color_size))
    v, u = np.nonzero(seed > 0)
    z = seed[v, u]
    ray = np.linalg.inv(color_k) @ np.stack([u.astype(np.float64), v.astype(np.float64), np.ones(len(u))])
    depth_from_color = np.linalg.inv(color_from_depth)
    r, t = depth_from_color[:3, :3], depth_from_color[:3, 3:4]
    ok = np.ones(len(z), bool)
    for _ in range(iterations):
        pd = r @ (ray * z) + t
        proj = depth_k @ pd
        ud, vd = proj[0] / proj[2], proj[1] / proj[2]
        sampled = remap_depth(depth_m, ud[None, :].astype(np.float32), vd[None, :].astype(np.float32),
                              edges="invalid")[0]
        ok = sampled > 0
        # near-parallel optical axes: moving the colour depth by the depth-frame mismatch converges in a few steps
        z = np.where(ok, z + (sampled - pd[2]), z)
    pd = r @ (ray * z) + t
    proj = depth_k @ pd
    sampled = remap_depth(depth_m, (proj[0] / proj[2])[None, :].astype(np.float32),
                          (proj[1] / proj[2])[None, :].astype(np.float32), edges="invalid")[0]
    # the refined depth must stay on the surface the z-buffer saw (not slide along an occlusion edge onto another)
    good = ok & (sampled > 0) & (np.abs(sampled - pd[2]) <= tolerance * sampled) & (z > 0) \
        & (np.abs(z - seed[v, u]) <= 3 * tolerance * seed[v, u])
    out = np.zeros((hc, wc), np.float32)
    out[v[good], u[good]] = z[good]
    return out


def register_depth_reference(depth_m: np.ndarray, *, depth_k: np.ndarray, color_k: np.ndarray,
                             color_from_depth: np.ndarray, color_size: tuple[int, int], iterations: int = 3,
                             tolerance: float = 0.01) -> np.ndarray:
    """Pixel-by-pixel twin of register_depth (no skew in either K)."""
    wc, hc = color_size
    zbuf = np.zeros((hc, wc), np.float64)
    fx, fy, cx, cy = depth_k[0, 0], depth_k[1, 1], depth_k[0, 2], depth_k[1, 2]
    for vv in range(depth_m.shape[0]):
        for uu in range(depth_m.shape[1]):
            zz = float(depth_m[vv, uu])
            if zz <= 0:
                continue
            q = color_from_depth @ np.array([(uu - cx) / fx * zz, (vv - cy) / fy * zz, zz, 1.0])
            if q[2] <= 1e-6:
                continue
            ui = int(np.rint(color_k[0, 0] * q[0] / q[2] + color_k[0, 2]))
            vi = int(np.rint(color_k[1, 1] * q[1] / q[2] + color_k[1, 2]))
            if 0 <= ui < wc and 0 <= vi < hc and (zbuf[vi, ui] == 0 or q[2] < zbuf[vi, ui]):
                zbuf[vi, ui] = q[2]
    out = np.zeros((hc, wc), np.float32)
    d_from_c = np.linalg.inv(color_from_depth)

    def sample(ud, vd):
        return float(remap_depth_reference(depth_m, np.array([[ud]], np.float32), np.array([[vd]], np.float32),
                                           edges="invalid")[0, 0])

    for vv in range(hc):
        for uu in range(wc):
            zz = zbuf[vv, uu]
            if zz <= 0:
                nb = [zbuf[i, j] for i in range(max(vv - 1, 0), min(vv + 2, hc))
                      for j in range(max(uu - 1, 0), min(uu + 2, wc)) if zbuf[i, j] > 0]
                if not nb:
                    continue
                zz = min(nb)
            ray = np.array([(uu - color_k[0, 2]) / color_k[0, 0], (vv - color_k[1, 2]) / color_k[1, 1], 1.0])
            ok = True
            for _ in range(iterations):
                pd = d_from_c @ np.append(ray * zz, 1.0)
                s = sample(depth_k[0, 0] * pd[0] / pd[2] + depth_k[0, 2], depth_k[1, 1] * pd[1] / pd[2] + depth_k[1, 2])
                ok = s > 0
                if ok:
                    zz = zz + (s - pd[2])
            pd = d_from_c @ np.append(ray * zz, 1.0)
            s = sample(depth_k[0, 0] * pd[0] / pd[2] + depth_k[0, 2], depth_k[1, 1] * pd[1] / pd[2] + depth_k[1, 2])
            z0 = zbuf[vv, uu] if zbuf[vv, uu] > 0 else min(nb)
            if ok and s > 0 and abs(s - pd[2]) <= tolerance * s and zz > 0 and abs(zz - z0) <= 3 * tolerance * z0:
                out[vv, uu] = zz
    return out
