"""Pure-torch differentiable rasterizer: the math of `_reference.rasterize_camera_reference`, memory bounded by Gaussian-pixel overlaps.

Pipeline (all vectorised, device-agnostic, autograd does the backward pass):

1. cull `z <= NEAR_M`, depth-sort the rest (stable, so ties go by index like the reference);
2. per Gaussian an exact pixel-space cut-off `q_max = min(9, 2 ln(255 opacity))` (past it `alpha < 1/255`, so the
   reference would skip the pixel anyway) and a conservative bounding box of radius `sqrt(q_max * lambda_max)`,
   clipped to the image; off-screen, too transparent or degenerate Gaussians are dropped;
3. 16x16 tile binning: each Gaussian's box is split into its Gaussian-tile pairs, generated in (depth, tile) order
   and then sorted by (tile, depth); each pair expands to the pixels of (box intersect tile);
4. per (pair, pixel) entry: Mahalanobis `q`, `alpha`; entries failing the reference's tests are dropped *before*
   anything differentiable is built, so autograd only stores real contributions;
5. a stable sort by pixel gives per-pixel front-to-back segments; transmittance is the segment-wise exclusive
   cumulative sum of `log(1 - alpha)` (in float64, to keep the global prefix-sum difference exact), and the
   reference's early-stop rule becomes "keep the entry while the inclusive transmittance is >= 1e-4" (it only falls
   along a segment, so the first failure and every later entry are dropped, as in the reference);
6. `index_add` of `w c`, `w z`, `w` into the image.

Peak memory is O(entries), i.e. O(sum over Gaussians of their on-screen 3-sigma footprint), never N x pixels.
"""
from __future__ import annotations

import math

import torch

from ._project import MAX_ALPHA, MAX_MAHALANOBIS_SQ, MIN_ALPHA, MIN_TRANSMITTANCE, NEAR_M, project_2d

TILE_PX = 16
_LOG_MIN_T = math.log(MIN_TRANSMITTANCE)


def _expand(counts: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """For segment lengths `counts` (K,), return (owner (M,), local index within owner (M,))."""
    device = counts.device
    owner = torch.repeat_interleave(torch.arange(counts.numel(), device=device), counts)
    starts = torch.cumsum(counts, 0) - counts
    local = torch.arange(owner.numel(), device=device) - starts[owner]
    return owner, local


def rasterize_camera_torch(
    means_cam: torch.Tensor,
    cov_cam: torch.Tensor,
    colors: torch.Tensor,
    opacities: torch.Tensor,
    *,
    fx: float,
    fy: float,
    cx: float,
    cy: float,
    width: int,
    height: int,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Render Gaussians given in the camera frame.

    means_cam (N, 3) metres, camera frame; cov_cam (N, 3, 3) metres^2; colors (N, 3); opacities (N,) in (0, 1).
    Returns color (H, W, 3), depth (H, W) = sum w z (not normalised), silhouette (H, W) = sum w; background 0.
    Same semantics as `rasterize_camera_reference` (see docs/ARCHITECTURE.md); differentiable w.r.t. every input.
    """
    dtype, device = means_cam.dtype, means_cam.device
    n_pix = height * width
    color_out = torch.zeros(n_pix, 3, dtype=dtype, device=device)
    depth_out = torch.zeros(n_pix, dtype=dtype, device=device)
    sil_out = torch.zeros(n_pix, dtype=dtype, device=device)

    def _finish(c, d, s):
        return c.reshape(height, width, 3), d.reshape(height, width), s.reshape(height, width)

    z_all = means_cam[:, 2]
    with torch.no_grad():
        idx = torch.nonzero(z_all > NEAR_M).flatten()
    if idx.numel() == 0:
        return _finish(color_out, depth_out, sil_out)
    with torch.no_grad():
        order = idx[torch.sort(z_all[idx], stable=True).indices]  # front to back, ties by index

    # --- cull on the projected footprint (discrete decisions, no gradient) ---------------------------------------
    with torch.no_grad():
        m2d, c2d = project_2d(means_cam[order], cov_cam[order], fx, fy, cx, cy)
        a, b, c = c2d[:, 0, 0], c2d[:, 0, 1], c2d[:, 1, 1]
        det = a * c - b * b
        op = opacities[order]
        q_max = torch.clamp(2.0 * torch.log(torch.clamp(op * 255.0, min=1e-30)), max=MAX_MAHALANOBIS_SQ)
        lam_max = 0.5 * (a + c) + torch.sqrt(torch.clamp(0.25 * (a - c) ** 2 + b * b, min=0.0))
        # Conservative radius (the exact q test below decides); the margin absorbs rounding at the boundary.
        radius = torch.sqrt(torch.clamp(q_max, min=0.0) * torch.clamp(lam_max, min=0.0)) * (1 + 1e-6) + 1e-4
        mx = torch.nan_to_num(m2d[:, 0], nan=-1e30, posinf=1e30, neginf=-1e30)
        my = torch.nan_to_num(m2d[:, 1], nan=-1e30, posinf=1e30, neginf=-1e30)
        u0 = torch.clamp(torch.ceil(mx - radius), 0, width).long()
        u1 = torch.clamp(torch.floor(mx + radius), -1, width - 1).long()
        v0 = torch.clamp(torch.ceil(my - radius), 0, height).long()
        v1 = torch.clamp(torch.floor(my + radius), -1, height - 1).long()
        vis = (det > 0) & (q_max >= 0) & (u0 <= u1) & (v0 <= v1) & torch.isfinite(radius)
        keep = torch.nonzero(vis).flatten()
    if keep.numel() == 0:
        return _finish(color_out, depth_out, sil_out)
    gauss = order[keep]                       # original indices, front-to-back (rank = position)
    u0, u1, v0, v1 = u0[keep], u1[keep], v0[keep], v1[keep]
    n_vis = gauss.numel()

    with torch.no_grad():
        # --- 16x16 tile binning: Gaussian-tile pairs sorted by (tile, depth rank) --------------------------------
        tiles_x = (width + TILE_PX - 1) // TILE_PX
        tx0, tx1 = u0 // TILE_PX, u1 // TILE_PX
        ty0, ty1 = v0 // TILE_PX, v1 // TILE_PX
        ntx = tx1 - tx0 + 1
        pair_rank, local = _expand(ntx * (ty1 - ty0 + 1))
        ptx = tx0[pair_rank] + local % ntx[pair_rank]
        pty = ty0[pair_rank] + local // ntx[pair_rank]
        tile = pty * tiles_x + ptx
        perm = torch.sort(tile * n_vis + pair_rank).indices
        pair_rank, ptx, pty = pair_rank[perm], ptx[perm], pty[perm]
        # Pixel rectangle of each pair: the Gaussian's box clipped to its tile.
        pu0 = torch.maximum(u0[pair_rank], ptx * TILE_PX)
        pu1 = torch.minimum(u1[pair_rank], ptx * TILE_PX + (TILE_PX - 1))
        pv0 = torch.maximum(v0[pair_rank], pty * TILE_PX)
        pv1 = torch.minimum(v1[pair_rank], pty * TILE_PX + (TILE_PX - 1))
        rw = pu1 - pu0 + 1
        entry_pair, local = _expand(rw * (pv1 - pv0 + 1))
        eu = pu0[entry_pair] + local % rw[entry_pair]
        ev = pv0[entry_pair] + local // rw[entry_pair]
        erank = pair_rank[entry_pair]
        del entry_pair, local

        # --- the reference's per-pixel tests, evaluated without autograd -----------------------------------------
        m2d_v, c2d_v = m2d[keep], c2d[keep]
        a, b, c = c2d_v[:, 0, 0], c2d_v[:, 0, 1], c2d_v[:, 1, 1]
        det = a * c - b * b
        conic = torch.stack([c / det, -b / det, a / det], dim=-1)
        dx = eu.to(dtype) - m2d_v[erank, 0]
        dy = ev.to(dtype) - m2d_v[erank, 1]
        cn = conic[erank]
        q = cn[:, 0] * dx * dx + 2 * cn[:, 1] * dx * dy + cn[:, 2] * dy * dy
        alpha = torch.clamp(op[keep][erank] * torch.exp(-0.5 * q), max=MAX_ALPHA)
        ok = torch.nonzero((q <= MAX_MAHALANOBIS_SQ) & (alpha >= MIN_ALPHA)).flatten()
        eu, ev, erank = eu[ok], ev[ok], erank[ok]
        del dx, dy, cn, q, alpha, ok
        # Per-pixel segments, front to back: entries of one pixel all come from one tile, where they are already in
        # depth order, so a stable sort by pixel keeps that order.
        pix = ev * width + eu
        perm = torch.sort(pix, stable=True).indices
        pix, erank, eu, ev = pix[perm], erank[perm], eu[perm], ev[perm]
        if pix.numel() == 0:
            return _finish(color_out, depth_out, sil_out)
        seg_first = torch.ones_like(pix, dtype=torch.bool)
        seg_first[1:] = pix[1:] != pix[:-1]
        seg_id = torch.cumsum(seg_first.long(), 0) - 1
        seg_start = torch.nonzero(seg_first).flatten()

    # --- differentiable part, on real contributions only -------------------------------------------------------
    # index_select rather than [] indexing: its backward is an index_add, not a slow accumulating index_put.
    mean2d, cov2d = project_2d(means_cam.index_select(0, gauss), cov_cam.index_select(0, gauss), fx, fy, cx, cy)
    a, b, c = cov2d[:, 0, 0], cov2d[:, 0, 1], cov2d[:, 1, 1]
    det = a * c - b * b
    # One gather of every per-Gaussian quantity an entry needs (its backward is a single index_add); unbind, not
    # column slicing, so the backward builds one (M, 10) gradient instead of ten zero-filled ones.
    packed = torch.cat(
        [mean2d, torch.stack([c / det, -b / det, a / det], dim=-1), opacities.index_select(0, gauss)[:, None],
         means_cam.index_select(0, gauss)[:, 2:3], colors.index_select(0, gauss)],
        dim=-1,
    )
    e_mx, e_my, e_ca, e_cb, e_cc, e_op, e_z, e_r, e_g, e_b = packed.index_select(0, erank).unbind(1)
    dx = eu.to(dtype) - e_mx
    dy = ev.to(dtype) - e_my
    q = e_ca * dx * dx + 2 * e_cb * dx * dy + e_cc * dy * dy
    alpha = torch.clamp(e_op * torch.exp(-0.5 * q), max=MAX_ALPHA)
    log_1ma = torch.log1p(-alpha).double()
    csum = torch.cumsum(log_1ma, 0)
    base = (csum - log_1ma).index_select(0, seg_start).index_select(0, seg_id)        # prefix sum before the segment
    log_t_incl = csum - base
    log_t_excl = log_t_incl - log_1ma
    with torch.no_grad():
        alive = (log_t_incl >= _LOG_MIN_T).to(dtype)    # early stop: the pixel stops *before* this entry
    w = alpha * torch.exp(log_t_excl).to(dtype) * alive
    color_out = color_out.index_add(0, pix, w[:, None] * torch.stack([e_r, e_g, e_b], dim=-1))
    depth_out = depth_out.index_add(0, pix, w * e_z)
    sil_out = sil_out.index_add(0, pix, w)
    return _finish(color_out, depth_out, sil_out)
