"""Camera tracking against the Gaussian map (SplaTAM): Adam on the pose, Gaussians fixed.

The pose is camera_from_world as an unnormalised quaternion (w, x, y, z) + translation. Loss over pixels whose
rendered silhouette exceeds `silhouette_threshold` (the map is trusted there) and whose observed depth is valid:
sum |depth - rendered depth| + color_weight * sum |rgb - rendered rgb|. The best-loss pose seen is returned.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from mapstore import invert_pose, matrix_to_quat

from ._config import TrackingConfig
from ._gaussians import GaussianMap
from ._pose import pose_from_quat_trans_t


@dataclass(frozen=True)
class TrackResult:
    world_from_camera: np.ndarray   # (4, 4) float64, the best-loss pose
    loss: float                     # its loss
    initial_loss: float
    iterations: int
    used_pixels: int                # pixels in the loss at the best pose


def constant_velocity_guess(poses: list[np.ndarray]) -> np.ndarray:
    """world_from_camera guess for the next frame: last pose composed with the last inter-frame motion."""
    if len(poses) < 2:
        return poses[-1].copy()
    prev, last = poses[-2], poses[-1]
    motion = invert_pose(prev) @ last        # prev_camera_from_last_camera
    guess = last @ motion
    # Re-orthonormalise the rotation (products of float64 rotations drift very slowly).
    u, _, vt = np.linalg.svd(guess[:3, :3])
    guess[:3, :3] = u @ vt
    return guess


def tracking_loss(gmap: GaussianMap, params: dict, camera_from_world: torch.Tensor, rgb: torch.Tensor,
                  depth_m: torch.Tensor, intrinsics, cfg: TrackingConfig) -> tuple[torch.Tensor, int]:
    r = gmap.render(camera_from_world, intrinsics, params=params)
    with torch.no_grad():
        mask = (r.silhouette > cfg.silhouette_threshold) & (depth_m > 0)
    m = mask.to(rgb.dtype)
    loss = ((r.depth - depth_m).abs() * m).sum() + cfg.color_weight * ((r.color - rgb).abs() * m[..., None]).sum()
    return loss, int(mask.sum())


def track_frame(gmap: GaussianMap, rgb: torch.Tensor, depth_m: torch.Tensor, guess_world_from_camera: np.ndarray,
                intrinsics, cfg: TrackingConfig) -> TrackResult:
    """Estimate world_from_camera of a frame (rgb (H, W, 3) in [0, 1], depth (H, W) m) starting from a guess."""
    dtype, device = gmap.dtype, gmap.device
    cam_from_world = invert_pose(guess_world_from_camera)
    q = torch.tensor(matrix_to_quat(cam_from_world[:3, :3]), dtype=dtype, device=device, requires_grad=True)
    t = torch.tensor(cam_from_world[:3, 3], dtype=dtype, device=device, requires_grad=True)
    opt = torch.optim.Adam([{"params": [q], "lr": cfg.lr_rotation}, {"params": [t], "lr": cfg.lr_translation}])
    params = {k: v.detach() for k, v in gmap.parameters().items()}
    best = (float("inf"), cam_from_world, 0)
    initial = None
    history: list[float] = []
    it = 0
    for it in range(1, cfg.iterations + 1):
        pose = pose_from_quat_trans_t(q, t)
        loss, used = tracking_loss(gmap, params, pose, rgb, depth_m, intrinsics, cfg)
        value = float(loss)
        if initial is None:
            initial = value
        if value < best[0] and used > 0:
            best = (value, pose.detach().double().cpu().numpy(), used)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        history.append(value)
        if cfg.early_stop_loss_rel > 0 and len(history) > 10:
            if history[-11] - history[-1] < cfg.early_stop_loss_rel * abs(history[-11]):
                break
    if cfg.iterations > 0:
        # The pose after the last step was never scored: score it too so the best one really is the best.
        with torch.no_grad():
            pose = pose_from_quat_trans_t(q, t)
            loss, used = tracking_loss(gmap, params, pose, rgb, depth_m, intrinsics, cfg)
        if float(loss) < best[0] and used > 0:
            best = (float(loss), pose.double().cpu().numpy(), used)
    cam = best[1].copy()
    u, _, vt = np.linalg.svd(cam[:3, :3])      # float32 rendering of the matrix: snap back to a rotation
    cam[:3, :3] = u @ vt
    return TrackResult(world_from_camera=invert_pose(cam), loss=best[0] if best[0] < float("inf") else float("nan"),
                       initial_loss=initial if initial is not None else float("nan"), iterations=it,
                       used_pixels=best[2])
