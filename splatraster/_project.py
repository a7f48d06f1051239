"""World -> camera transform of Gaussians, in torch so autograd carries pose, scale and rotation gradients.

Shared by every rasterizer backend: backends only implement `rasterize_camera` (see docs/ARCHITECTURE.md).
"""
from __future__ import annotations

import torch

NEAR_M = 0.01          # Gaussians with camera z <= NEAR_M are culled
LOWPASS_PX2 = 0.3      # added to the 2D covariance diagonal (3DGS anti-aliasing filter)
MAX_ALPHA = 0.99
MIN_ALPHA = 1.0 / 255.0
MIN_TRANSMITTANCE = 1e-4
MAX_MAHALANOBIS_SQ = 9.0  # 3-sigma ellipse


def quat_to_rotmat(q_wxyz: torch.Tensor) -> torch.Tensor:
    """(..., 4) quaternion (w, x, y, z), any norm -> (..., 3, 3) rotation matrix."""
    q = q_wxyz / q_wxyz.norm(dim=-1, keepdim=True).clamp_min(1e-12)
    w, x, y, z = q.unbind(-1)
    return torch.stack(
        [
            1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
            2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
            2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
        ],
        dim=-1,
    ).reshape(q.shape[:-1] + (3, 3))


def to_camera(
    means_world: torch.Tensor,
    log_scales: torch.Tensor,
    camera_from_world: torch.Tensor,
    rotations: torch.Tensor | None = None,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Transform Gaussians into the camera frame.

    means_world: (N, 3) metres, world. log_scales: (N, 1) isotropic or (N, 3) with rotations (N, 4) (w, x, y, z).
    camera_from_world: (4, 4). Returns means_cam (N, 3) and cov_cam (N, 3, 3), camera frame, metres^2.
    """
    r_cw = camera_from_world[:3, :3]
    t_cw = camera_from_world[:3, 3]
    means_cam = means_world @ r_cw.T + t_cw
    var = torch.exp(2.0 * log_scales)
    if log_scales.shape[-1] == 1:
        # Isotropic: s^2 I is invariant under rotation, so R s^2 I R^T = s^2 I.
        eye = torch.eye(3, dtype=means_world.dtype, device=means_world.device)
        cov_cam = var[:, :, None] * eye
    else:
        if rotations is None:
            raise ValueError("anisotropic log_scales (N, 3) need rotations (N, 4)")
        r = r_cw @ quat_to_rotmat(rotations)          # (N, 3, 3): camera_from_gaussian
        cov_cam = (r * var[:, None, :]) @ r.transpose(1, 2)
    return means_cam, cov_cam


def project_2d(means_cam: torch.Tensor, cov_cam: torch.Tensor, fx: float, fy: float, cx: float, cy: float):
    """EWA projection: returns mean2d (N, 2) px and cov2d (N, 2, 2) px^2 (with the low-pass term).

    Callers must cull z <= NEAR_M first; no clamping is applied.
    """
    x, y, z = means_cam.unbind(-1)
    inv_z = 1.0 / z
    zeros = torch.zeros_like(z)
    jac = torch.stack(
        [fx * inv_z, zeros, -fx * x * inv_z * inv_z, zeros, fy * inv_z, -fy * y * inv_z * inv_z], dim=-1
    ).reshape(-1, 2, 3)
    cov2d = jac @ cov_cam @ jac.transpose(1, 2)
    cov2d = cov2d + LOWPASS_PX2 * torch.eye(2, dtype=cov2d.dtype, device=cov2d.device)
    mean2d = torch.stack([fx * x * inv_z + cx, fy * y * inv_z + cy], dim=-1)
    return mean2d, cov2d
