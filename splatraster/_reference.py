"""Brute-force reference rasterizer: every pixel against every Gaussian. Slow, obviously correct.

It is the twin every fast backend is tested against (forward and backward); never use it on real frames.
Memory is O(N x pixels).
"""
from __future__ import annotations

import torch

from ._project import MAX_ALPHA, MAX_MAHALANOBIS_SQ, MIN_ALPHA, MIN_TRANSMITTANCE, NEAR_M, project_2d


def rasterize_camera_reference(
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
    """means_cam (N, 3), cov_cam (N, 3, 3), colors (N, 3), opacities (N,) in (0, 1).

    Returns color (H, W, 3), depth (H, W) = sum w z, silhouette (H, W) = sum w.
    """
    dtype, device = means_cam.dtype, means_cam.device
    color = torch.zeros(height * width, 3, dtype=dtype, device=device)
    depth = torch.zeros(height * width, dtype=dtype, device=device)
    sil = torch.zeros(height * width, dtype=dtype, device=device)

    keep = means_cam[:, 2] > NEAR_M
    idx = torch.nonzero(keep).flatten()
    if idx.numel() == 0:
        return color.reshape(height, width, 3), depth.reshape(height, width), sil.reshape(height, width)
    # Front to back by camera z; stable sort breaks ties by index.
    order = idx[torch.sort(means_cam[idx, 2], stable=True).indices]
    mean2d, cov2d = project_2d(means_cam[order], cov_cam[order], fx, fy, cx, cy)
    a, b, c = cov2d[:, 0, 0], cov2d[:, 0, 1], cov2d[:, 1, 1]
    det = a * c - b * b
    inv = torch.stack([c / det, -b / det, a / det], dim=-1)  # conic (N, 3)

    v, u = torch.meshgrid(
        torch.arange(height, dtype=dtype, device=device), torch.arange(width, dtype=dtype, device=device), indexing="ij"
    )
    pix = torch.stack([u.flatten(), v.flatten()], dim=-1)  # (P, 2), pixel centres at integers

    transmittance = torch.ones(height * width, dtype=dtype, device=device)
    done = torch.zeros(height * width, dtype=torch.bool, device=device)
    for k in range(order.numel()):
        g = order[k]
        d = pix - mean2d[k]
        q = inv[k, 0] * d[:, 0] ** 2 + 2 * inv[k, 1] * d[:, 0] * d[:, 1] + inv[k, 2] * d[:, 1] ** 2
        alpha = torch.clamp(opacities[g] * torch.exp(-0.5 * q), max=MAX_ALPHA)
        valid = (q <= MAX_MAHALANOBIS_SQ) & (alpha >= MIN_ALPHA) & ~done & (det[k] > 0)
        t_next = transmittance * (1 - alpha)
        stop = valid & (t_next < MIN_TRANSMITTANCE)
        done = done | stop
        valid = valid & ~stop
        w = torch.where(valid, alpha * transmittance, torch.zeros_like(alpha))
        color = color + w[:, None] * colors[g]
        depth = depth + w * means_cam[g, 2]
        sil = sil + w
        transmittance = torch.where(valid, t_next, transmittance)
    return color.reshape(height, width, 3), depth.reshape(height, width), sil.reshape(height, width)
