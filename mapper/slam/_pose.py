"""Pose helpers: differentiable parameterisations (torch) used by tracking and the tests, and numpy utilities.

Poses are (4, 4) matrices `a_from_b`; quaternions are (w, x, y, z).
"""
from __future__ import annotations

import numpy as np
import torch

from splatraster import quat_to_rotmat


def pose_from_quat_trans_t(q_wxyz: torch.Tensor, t_xyz: torch.Tensor) -> torch.Tensor:
    """(4,) quaternion (any norm) + (3,) translation -> (4, 4) rigid transform, differentiable in both."""
    r = quat_to_rotmat(q_wxyz)
    top = torch.cat([r, t_xyz.reshape(3, 1)], dim=1)
    bottom = torch.tensor([[0.0, 0.0, 0.0, 1.0]], dtype=top.dtype, device=top.device)
    return torch.cat([top, bottom], dim=0)


def axis_angle_to_rotmat(w: torch.Tensor) -> torch.Tensor:
    """(3,) axis-angle (radians) -> (3, 3) rotation (Rodrigues), smooth at 0 via a series for small angles."""
    theta2 = (w * w).sum()
    theta = torch.sqrt(theta2 + 1e-30)
    small = theta2 < 1e-8
    a = torch.where(small, 1 - theta2 / 6, torch.sin(theta) / theta)
    b = torch.where(small, 0.5 - theta2 / 24, (1 - torch.cos(theta)) / (theta2 + 1e-30))
    zero = torch.zeros((), dtype=w.dtype, device=w.device)
    k = torch.stack([zero, -w[2], w[1], w[2], zero, -w[0], -w[1], w[0], zero]).reshape(3, 3)
    return torch.eye(3, dtype=w.dtype, device=w.device) + a * k + b * (k @ k)


def pose_from_axis_angle_trans_t(w: torch.Tensor, t_xyz: torch.Tensor) -> torch.Tensor:
    """(3,) axis-angle + (3,) translation -> (4, 4), differentiable."""
    top = torch.cat([axis_angle_to_rotmat(w), t_xyz.reshape(3, 1)], dim=1)
    bottom = torch.tensor([[0.0, 0.0, 0.0, 1.0]], dtype=top.dtype, device=top.device)
    return torch.cat([top, bottom], dim=0)


def rotation_angle_deg(r_a: np.ndarray, r_b: np.ndarray) -> float:
    """Angle (degrees) of the relative rotation between two (3, 3) rotations."""
    c = (np.trace(r_a.T @ r_b) - 1.0) / 2.0
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def orthonormalized(pose: np.ndarray) -> np.ndarray:
    """The nearest rigid (4, 4) transform: products of float rotations drift off SO(3), and invert_pose transposes,
    so a chain of them compounds the drift frame after frame."""
    out = np.array(pose, dtype=np.float64, copy=True)
    u, _, vt = np.linalg.svd(out[:3, :3])
    out[:3, :3] = u @ vt
    if np.linalg.det(out[:3, :3]) < 0:
        u[:, -1] *= -1
        out[:3, :3] = u @ vt
    return out
