"""Camera tracking against the Gaussian map (SplaTAM): Adam on the pose, Gaussians fixed.

The unknown is a correction applied in the camera frame of the initial guess, camera_from_world = delta @ guess, with
delta an unnormalised quaternion (w, x, y, z) + translation (SplaTAM optimises camera_from_world directly, which
is only well conditioned while the camera sits near the world origin; the map frame here is the log's, so a
rotation update would swing the camera about a distant origin). Loss over pixels whose
rendered silhouette exceeds `silhouette_threshold` (the map is trusted there) and whose observed depth is valid:
sum |depth - rendered depth| + color_weight * sum |rgb - rendered rgb|. The best-loss pose seen is returned.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from mapstore import invert_pose

from ._config import TrackingConfig
from ._gaussians import GaussianMap
from ._pose import orthonormalized, pose_from_quat_trans_t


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
    return orthonormalized(last @ motion)


def tracking_loss(gmap: GaussianMap, params: dict, camera_from_world: torch.Tensor, rgb: torch.Tensor,
                  depth_m: torch.Tensor, intrinsics, cfg: TrackingConfig,
                  mask: torch.Tensor | None = None) -> tuple[torch.Tensor, int]:
    """Tracking loss at a pose; `mask` (H, W) bool fixes the pixel set (else: silhouette > threshold here)."""
    r = gmap.render(camera_from_world, intrinsics, params=params)
    if mask is None:
        with torch.no_grad():
            mask = (r.silhouette > cfg.silhouette_threshold) & (depth_m > 0)
    m = mask.to(rgb.dtype)
    loss = ((r.depth - depth_m).abs() * m).sum() + cfg.color_weight * ((r.color - rgb).abs() * m[..., None]).sum()
    return loss, int(mask.sum())


def _pose_f64(q: torch.Tensor, t: torch.Tensor, guess_cam_from_world: np.ndarray) -> np.ndarray:
    """The float64 camera_from_world of the current correction (keeps the guess at full precision)."""
    with torch.no_grad():
        delta = pose_from_quat_trans_t(q.detach().double().cpu(), t.detach().double().cpu()).numpy()
    return delta @ guess_cam_from_world


def track_frame(gmap: GaussianMap, rgb: torch.Tensor, depth_m: torch.Tensor, guess_world_from_camera: np.ndarray,
                intrinsics, cfg: TrackingConfig) -> TrackResult:
    """Estimate world_from_camera of a frame (rgb (H, W, 3) in [0, 1], depth (H, W) m) starting from a guess."""
    dtype, device = gmap.dtype, gmap.device
    cam_from_world = invert_pose(guess_world_from_camera)
    guess_t = torch.as_tensor(cam_from_world, dtype=dtype, device=device)
    q = torch.tensor([1.0, 0.0, 0.0, 0.0], dtype=dtype, device=device, requires_grad=True)
    t = torch.zeros(3, dtype=dtype, device=device, requires_grad=True)
    opt = torch.optim.Adam([{"params": [q], "lr": cfg.lr_rotation}, {"params": [t], "lr": cfg.lr_translation}])
    pose_of = lambda: pose_from_quat_trans_t(q, t) @ guess_t  # noqa: E731
    params = {k: v.detach() for k, v in gmap.parameters().items()}
    best = (float("inf"), cam_from_world, 0)
    initial = None
    history: list[float] = []
    it = 0
    mask = None
    for it in range(1, cfg.iterations + 1):
        pose = pose_of()
        if cfg.fixed_mask and mask is None:
            with torch.no_grad():
                r0 = gmap.render(pose, intrinsics, params=params)
                mask = (r0.silhouette > cfg.silhouette_threshold) & (depth_m > 0)
        loss, used = tracking_loss(gmap, params, pose, rgb, depth_m, intrinsics, cfg, mask)
        value = float(loss.detach())
        if initial is None:
            initial = value
        if value < best[0] and used > 0:
            best = (value, _pose_f64(q, t, cam_from_world), used)
        if not loss.requires_grad:   # nothing of the map is in view: no gradient to follow
            break
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        history.append(value)
        k = cfg.early_stop_window
        if cfg.early_stop_loss_rel > 0 and len(history) > k:
            # plateau: the loss fell by less than early_stop_loss_rel of itself over the last k steps
            if history[-k - 1] - history[-1] < cfg.early_stop_loss_rel * abs(history[-k - 1]):
                break
    if cfg.iterations > 0:
        # The pose after the last step was never scored: score it too so the best one really is the best.
        with torch.no_grad():
            pose = pose_of()
            loss, used = tracking_loss(gmap, params, pose, rgb, depth_m, intrinsics, cfg, mask)
        if float(loss) < best[0] and used > 0:
            best = (float(loss), _pose_f64(q, t, cam_from_world), used)
    return TrackResult(world_from_camera=invert_pose(best[1]), loss=best[0] if best[0] < float("inf") else float("nan"),
                       initial_loss=initial if initial is not None else float("nan"), iterations=it,
                       used_pixels=best[2])
