"""The Gaussian map being optimised: isotropic 3D Gaussians in the world frame (SplaTAM parameterisation).

Parameters (torch, one device, float32):
    means (N, 3) metres, world; colors (N, 3) RGB (unclamped while optimising, clamped to [0, 1] on export);
    opacity_logits (N,) (opacity = sigmoid); log_scales (N, 1) log metres (isotropic radius).
Not optimised: keyframe_ids (N,) int64, the keyframe slot each Gaussian is anchored to (the latest keyframe when it
was added, -1 unanchored); loop closure moves a Gaussian with its keyframe (`move_with_keyframes`).
"""
from __future__ import annotations

import numpy as np
import torch

from splatraster import RenderResult, in_view_cone, rasterize_in_view


# SLAM-side view culling before rasterizing (the rasterizer math itself is fixed, docs/ARCHITECTURE.md): a Gaussian
# close to the camera but outside the view gets a huge linearised (EWA) footprint that is not physical and would
# paint over the whole image, so like 3DGS we drop centres outside a 1.3x guard band of the frustum or nearer
# than VIEW_NEAR_M.
FRUSTUM_GUARD = 1.3
VIEW_NEAR_M = 0.1


def view_mask(means_world: torch.Tensor, camera_from_world: torch.Tensor, intrinsics) -> torch.Tensor:
    """(N,) bool: Gaussian centres in front of the camera (z > VIEW_NEAR_M) and inside the guard-banded frustum."""
    return in_view_cone(means_world, camera_from_world, intrinsics, guard=FRUSTUM_GUARD, near_m=VIEW_NEAR_M)


def footprint_fractions(means_world: torch.Tensor, log_scales: torch.Tensor, opacities: torch.Tensor,
                        camera_from_world: torch.Tensor, intrinsics, *, alpha: float = 0.5,
                        min_fraction: float = 0.01) -> tuple[torch.Tensor, torch.Tensor]:
    """Which Gaussians alone cover a large part of the view: (indices (K,), fractions (K,)) of the Gaussians whose
    alpha >= `alpha` on more than `min_fraction` of the image's pixels, with that fraction.

    Uses the rasterizer's own footprint (docs/ARCHITECTURE.md): isotropic cov s^2 I, Sigma2d = s^2 J J^T + 0.3 I,
    alpha = opacity exp(-q / 2) within q <= 9, and only the centres `view_mask` lets through (as `render` does).
    A Gaussian passes alpha where q <= min(9, 2 ln(opacity / alpha)). The ellipse area bounds the pixel count, so
    only the few candidates big enough are counted pixel by pixel.
    """
    with torch.no_grad():
        dev, dt = means_world.device, means_world.dtype
        empty = (torch.zeros(0, dtype=torch.long, device=dev), torch.zeros(0, dtype=dt, device=dev))
        ok = view_mask(means_world, camera_from_world, intrinsics) & (opacities > alpha)
        idx = torch.nonzero(ok).flatten()
        if idx.numel() == 0:
            return empty
        r, t = camera_from_world[:3, :3].to(dt), camera_from_world[:3, 3].to(dt)
        pc = means_world[idx] @ r.T + t
        x, y, z = pc[:, 0], pc[:, 1], pc[:, 2]
        s2 = torch.exp(2 * log_scales[idx].amax(dim=1))
        fx, fy = intrinsics.fx, intrinsics.fy
        a = s2 * (fx ** 2 / z ** 2 + fx ** 2 * x ** 2 / z ** 4) + 0.3
        c = s2 * (fy ** 2 / z ** 2 + fy ** 2 * y ** 2 / z ** 4) + 0.3
        b = s2 * fx * fy * x * y / z ** 4
        det = a * c - b * b
        qmax = torch.clamp(2 * torch.log(opacities[idx] / alpha), max=9.0)
        n_px = intrinsics.width * intrinsics.height
        cand = torch.nonzero(torch.pi * torch.sqrt(det) * qmax > min_fraction * n_px).flatten()
        if cand.numel() == 0:
            return empty
        vv, uu = torch.meshgrid(torch.arange(intrinsics.height, device=dev, dtype=dt),
                                torch.arange(intrinsics.width, device=dev, dtype=dt), indexing="ij")
        fracs = []
        for k in cand.tolist():   # few: only Gaussians whose ellipse could cover min_fraction of the view
            du = uu - (fx * x[k] / z[k] + intrinsics.cx)
            dv = vv - (fy * y[k] / z[k] + intrinsics.cy)
            q = (c[k] * du * du - 2 * b[k] * du * dv + a[k] * dv * dv) / det[k]
            fracs.append((q <= qmax[k]).to(dt).mean())
        fr = torch.stack(fracs)
        keep = fr > min_fraction
        return idx[cand[keep]], fr[keep]


class GaussianMap:
    """Growable set of isotropic Gaussians; `render` goes through `mapper.slam.rasterize`."""

    def __init__(self, *, device: str | torch.device = "cpu", dtype: torch.dtype = torch.float32,
                 backend: str | None = None) -> None:
        self.device = torch.device(device)
        self.dtype = dtype
        self.backend = backend
        z = lambda *s: torch.zeros(*s, dtype=dtype, device=self.device)  # noqa: E731
        self.means, self.colors, self.opacity_logits, self.log_scales = z(0, 3), z(0, 3), z(0), z(0, 1)
        self.keyframe_ids = torch.zeros(0, dtype=torch.int64, device=self.device)
        self.anchor_keyframe = -1

    def __len__(self) -> int:
        return int(self.means.shape[0])

    def parameters(self) -> dict[str, torch.Tensor]:
        return {"means": self.means, "colors": self.colors, "opacity_logits": self.opacity_logits,
                "log_scales": self.log_scales}

    def set_parameters(self, params: dict[str, torch.Tensor]) -> None:
        for k, v in params.items():
            setattr(self, k, v.detach())

    def add(self, means: torch.Tensor, colors: torch.Tensor, log_scales: torch.Tensor,
            opacity_logits: torch.Tensor, *, keyframe: int | None = None) -> None:
        """Append Gaussians: means (M, 3), colors (M, 3), log_scales (M, 1), opacity_logits (M,), all anchored to
        keyframe slot `keyframe` (None: `anchor_keyframe`, which the SLAM sets to the latest keyframe per frame)."""
        keyframe = self.anchor_keyframe if keyframe is None else keyframe
        cast = lambda t: t.detach().to(dtype=self.dtype, device=self.device)  # noqa: E731
        self.keyframe_ids = torch.cat([self.keyframe_ids, torch.full((int(means.shape[0]),), int(keyframe),
                                                                     dtype=torch.int64, device=self.device)])
        self.means = torch.cat([self.means, cast(means)])
        self.colors = torch.cat([self.colors, cast(colors)])
        self.log_scales = torch.cat([self.log_scales, cast(log_scales).reshape(-1, 1)])
        self.opacity_logits = torch.cat([self.opacity_logits, cast(opacity_logits).reshape(-1)])

    def keep(self, mask: torch.Tensor) -> int:
        """Keep only Gaussians where mask (N,) bool is true; returns how many were removed."""
        removed = int((~mask).sum())
        if removed:
            for k, v in self.parameters().items():
                setattr(self, k, v[mask].detach())
            self.keyframe_ids = self.keyframe_ids[mask]
        return removed

    def move_with_keyframes(self, corrections: dict[int, np.ndarray]) -> int:
        """Apply new_world_from_old_world (4, 4) of keyframe slot k to every Gaussian anchored to k (its mean; the
        Gaussians are isotropic, so the rotation leaves their shape alone). Returns how many Gaussians moved."""
        if not corrections or not len(self):
            return 0
        with torch.no_grad():
            top = max(max(corrections), int(self.keyframe_ids.max())) + 1
            table = np.tile(np.eye(4), (top + 1, 1, 1))          # row `top` (and unlisted slots): identity
            for slot, corr in corrections.items():
                table[int(slot)] = corr
            ids = torch.where(self.keyframe_ids < 0, torch.full_like(self.keyframe_ids, top), self.keyframe_ids)
            moved = torch.as_tensor(~np.all(np.isclose(table, np.eye(4), rtol=0, atol=0), axis=(1, 2)),
                                    device=self.device)[ids]
            t = torch.as_tensor(table, dtype=self.dtype, device=self.device)[ids[moved]]
            self.means[moved] = torch.einsum("nij,nj->ni", t[:, :3, :3], self.means[moved]) + t[:, :3, 3]
            return int(moved.sum())

    def render(self, camera_from_world: torch.Tensor, intrinsics, *, params: dict | None = None) -> RenderResult:
        """Render with the stored (or the given, possibly grad-carrying) parameters from camera_from_world (4, 4).

        Only Gaussians passing `view_mask` are rasterized (the others get no gradient from this view); on the native
        backend with a fixed pose the mask, gathers and covariances are the kernel's (`rasterize_in_view`).
        """
        p = params or self.parameters()
        return rasterize_in_view(p["means"], p["colors"], p["opacity_logits"], p["log_scales"], camera_from_world,
                                 intrinsics, guard=FRUSTUM_GUARD, near_m=VIEW_NEAR_M, backend=self.backend)

    def footprints(self, camera_from_world: torch.Tensor, intrinsics, *, alpha: float = 0.5,
                   min_fraction: float = 0.01) -> tuple[torch.Tensor, torch.Tensor]:
        """`footprint_fractions` of the stored Gaussians from camera_from_world (4, 4)."""
        return footprint_fractions(self.means, self.log_scales, torch.sigmoid(self.opacity_logits),
                                   camera_from_world, intrinsics, alpha=alpha, min_fraction=min_fraction)

    def to_splats(self):
        """Export as `mapstore.Splats` (float32 numpy, colours clamped to [0, 1], identity rotations)."""
        from mapstore import Splats

        n = len(self)
        rot = np.zeros((n, 4), dtype=np.float32)
        rot[:, 0] = 1.0
        return Splats(
            means=self.means.detach().cpu().numpy().astype(np.float32),
            log_scales=self.log_scales.detach().cpu().numpy().astype(np.float32),
            rotations=rot,
            colors=self.colors.detach().clamp(0, 1).cpu().numpy().astype(np.float32),
            opacities=torch.sigmoid(self.opacity_logits.detach()).cpu().numpy().astype(np.float32),
            object_ids=np.zeros(n, dtype=np.int32),
        )


_AXES = ((0, 1), (1, 0), (1, 1), (1, -1))     # (dv, du): horizontal, vertical and the two diagonals


def depth_edge_mask(depth_m: torch.Tensor, rel: float) -> torch.Tensor:
    """(H, W) bool: flying pixels, valid pixels whose depth lies *between* their two neighbours along some axis
    (horizontal, vertical or diagonal), more than `rel` of their depth away from each.

    At a jump between a foreground and a background surface a depth sensor returns mixed pixels that belong to
    neither; a pixel of a real surface agrees with the neighbour on its own side (a foreground edge pixel with
    the foreground, a thin structure is nearer than both sides, not between them). Invalid neighbours decide
    nothing. rel <= 0: nothing is masked.
    """
    out = torch.zeros_like(depth_m, dtype=torch.bool)
    if rel <= 0:
        return out
    h, w = depth_m.shape
    pad = torch.nn.functional.pad(depth_m[None, None], (1, 1, 1, 1))[0, 0]
    z = depth_m
    gap = rel * z
    for dv, du in _AXES:
        a = pad[1 + dv:1 + dv + h, 1 + du:1 + du + w]
        b = pad[1 - dv:1 - dv + h, 1 - du:1 - du + w]
        lo, hi = torch.minimum(a, b), torch.maximum(a, b)
        out |= (lo > 0) & (z > 0) & (z > lo + gap) & (z < hi - gap)
    return out


def depth_edge_mask_reference(depth_m: np.ndarray, rel: float) -> np.ndarray:
    """Slow twin of `depth_edge_mask`: the same test written as a loop over pixels and axes."""
    h, w = depth_m.shape
    out = np.zeros((h, w), bool)
    if rel <= 0:
        return out
    for v in range(h):
        for u in range(w):
            z = float(depth_m[v, u])
            for dv, du in _AXES:
                if not (0 <= v + dv < h and 0 <= u + du < w and 0 <= v - dv < h and 0 <= u - du < w):
                    continue
                za, zb = float(depth_m[v + dv, u + du]), float(depth_m[v - dv, u - du])
                if z > 0 and za > 0 and zb > 0 and min(za, zb) + rel * z < z < max(za, zb) - rel * z:
                    out[v, u] = True
    return out


def _valid_neighbourhood(depth_m: torch.Tensor) -> torch.Tensor:
    """(H, W, 9) the 3x3 neighbourhood of every pixel, invalid (0) and outside pixels as nan."""
    d = torch.where(depth_m > 0, depth_m, torch.full_like(depth_m, float("nan")))
    pad = torch.nn.functional.pad(d[None, None], (1, 1, 1, 1), value=float("nan"))[0, 0]
    h, w = depth_m.shape
    return torch.stack([pad[dy:dy + h, dx:dx + w] for dy in range(3) for dx in range(3)], dim=-1)


def seed_gaussians(rgb: torch.Tensor, depth_m: torch.Tensor, world_from_camera: torch.Tensor, intrinsics,
                   mask: torch.Tensor, *, subsample_px: int, scale_factor: float, opacity_logit: float,
                   max_depth_m: float, edge_rel: float = 0.0):
    """Back-project masked pixels to new Gaussians (SplaTAM): one per kept pixel, colour from the pixel.

    rgb (H, W, 3) in [0, 1]; depth_m (H, W) metres (0 invalid); world_from_camera (4, 4); mask (H, W) bool.
    Radius = scale_factor * subsample_px * depth / mean focal (the pixel footprint at that depth).
    Pixels of `depth_edge_mask(depth_m, edge_rel)` (flying pixels) seed nothing.
    Returns means (M, 3) world, colors (M, 3), log_scales (M, 1), opacity_logits (M,).
    """
    h, w = depth_m.shape
    sel = mask & (depth_m > 0) & (depth_m <= max_depth_m) & ~depth_edge_mask(depth_m, edge_rel)
    if subsample_px > 1:
        grid = torch.zeros_like(sel)
        grid[::subsample_px, ::subsample_px] = True
        sel = sel & grid
    v, u = torch.nonzero(sel, as_tuple=True)
    z = depth_m[v, u]
    x = (u.to(z.dtype) - intrinsics.cx) * z / intrinsics.fx
    y = (v.to(z.dtype) - intrinsics.cy) * z / intrinsics.fy
    pts_cam = torch.stack([x, y, z], dim=-1)
    pose = world_from_camera.to(z.dtype)
    means = pts_cam @ pose[:3, :3].T + pose[:3, 3]
    focal = 0.5 * (intrinsics.fx + intrinsics.fy)
    log_scales = torch.log(scale_factor * subsample_px * z / focal)[:, None]
    logits = torch.full_like(z, opacity_logit)
    return means, rgb[v, u], log_scales, logits
