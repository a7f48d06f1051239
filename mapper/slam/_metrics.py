"""Map quality metrics (CONTRACT.md section 4), shared by `mapper build`, `queryd eval` and the benchmarks.

- `ate_rmse_cm(est, gt)`: RMSE of camera positions after a rigid SE(3) Umeyama alignment (no scale), centimetres.
- `psnr_db(rendered, target)`: colour PSNR for images in [0, 1].
- `depth_l1_cm(rendered, target)`: mean |depth error| over pixels with valid target depth (> 0), centimetres.
- `ssim(a, b)`: SSIM with an 11 x 11 Gaussian window (sigma 1.5), as in 3DGS / SplaTAM; differentiable (torch).
"""
from __future__ import annotations

import math

import numpy as np
import torch


def align_rigid(src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Umeyama without scale: (R (3, 3), t (3,)) minimising sum |R src_i + t - dst_i|^2. src, dst: (N, 3)."""
    src = np.asarray(src, dtype=np.float64)
    dst = np.asarray(dst, dtype=np.float64)
    if src.shape != dst.shape or src.ndim != 2 or src.shape[1] != 3:
        raise ValueError(f"align_rigid needs two (N, 3) arrays, got {src.shape} and {dst.shape}")
    mu_s, mu_d = src.mean(0), dst.mean(0)
    cov = (dst - mu_d).T @ (src - mu_s) / len(src)
    u, _, vt = np.linalg.svd(cov)
    s = np.eye(3)
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        s[2, 2] = -1.0
    r = u @ s @ vt
    return r, mu_d - r @ mu_s


def ate_rmse_cm(est_world_from_camera: np.ndarray, gt_world_from_camera: np.ndarray) -> float:
    """ATE RMSE (cm) of (F, 4, 4) estimated vs ground-truth camera poses after rigid alignment of positions."""
    est = np.asarray(est_world_from_camera, dtype=np.float64)[:, :3, 3]
    gt = np.asarray(gt_world_from_camera, dtype=np.float64)[:, :3, 3]
    if len(est) == 0:
        raise ValueError("ate_rmse_cm: no poses")
    if len(est) < 3:  # rotation is not determined by fewer than 3 points: translation-only alignment
        err = (est - est.mean(0)) - (gt - gt.mean(0))
    else:
        r, t = align_rigid(est, gt)
        err = est @ r.T + t - gt
    return float(np.sqrt((err ** 2).sum(1).mean()) * 100.0)


def psnr_db(rendered, target) -> float:
    """PSNR (dB) of two images with values in [0, 1] (numpy or torch, any matching shape)."""
    a = torch.as_tensor(np.asarray(rendered) if not torch.is_tensor(rendered) else rendered).double()
    b = torch.as_tensor(np.asarray(target) if not torch.is_tensor(target) else target).double().to(a.device)
    mse = float(((a.clamp(0, 1) - b) ** 2).mean())
    return float("inf") if mse == 0 else 10.0 * math.log10(1.0 / mse)


def depth_l1_cm(rendered_depth, target_depth) -> float:
    """Mean |rendered - target| (cm) over pixels where the target depth is valid (> 0); nan if none are."""
    a = torch.as_tensor(np.asarray(rendered_depth) if not torch.is_tensor(rendered_depth) else rendered_depth).double()
    b = torch.as_tensor(np.asarray(target_depth) if not torch.is_tensor(target_depth) else target_depth).double()
    b = b.to(a.device)
    valid = b > 0
    if not bool(valid.any()):
        return float("nan")
    return float((a[valid] - b[valid]).abs().mean()) * 100.0


_WINDOWS: dict = {}


def _window(dtype, device, size: int = 11, sigma: float = 1.5) -> torch.Tensor:
    key = (dtype, str(device), size, sigma)
    if key not in _WINDOWS:
        x = torch.arange(size, dtype=torch.float64) - (size - 1) / 2
        g = torch.exp(-(x ** 2) / (2 * sigma ** 2))
        g = g / g.sum()
        _WINDOWS[key] = (g[:, None] * g[None, :]).to(dtype=dtype, device=device)[None, None]
    return _WINDOWS[key]


def ssim(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Mean SSIM of two (H, W, 3) images in [0, 1] (zero padding at the borders, like 3DGS); differentiable."""
    x = a.permute(2, 0, 1)[:, None]       # (3, 1, H, W)
    y = b.permute(2, 0, 1)[:, None]
    w = _window(a.dtype, a.device)
    pad = w.shape[-1] // 2
    conv = lambda t: torch.nn.functional.conv2d(t, w, padding=pad)  # noqa: E731
    mu_x, mu_y = conv(x), conv(y)
    sxx = conv(x * x) - mu_x ** 2
    syy = conv(y * y) - mu_y ** 2
    sxy = conv(x * y) - mu_x * mu_y
    c1, c2 = 0.01 ** 2, 0.03 ** 2
    s = ((2 * mu_x * mu_y + c1) * (2 * sxy + c2)) / ((mu_x ** 2 + mu_y ** 2 + c1) * (sxx + syy + c2))
    return s.mean()
