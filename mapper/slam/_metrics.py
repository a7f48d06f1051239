"""Map quality metrics (CONTRACT.md section 4), shared by `mapper build`, `queryd eval` and the benchmarks.

- `ate_rmse_cm(est, gt)`: RMSE of camera positions after a rigid SE(3) Umeyama alignment (no scale), centimetres.
- `psnr_db(rendered, target)`: colour PSNR for images in [0, 1].
- `depth_l1_cm(rendered, target)`: mean |depth error| over pixels with valid target depth (> 0), centimetres.
- `ssim(a, b)`: SSIM with an 11 x 11 Gaussian window (sigma 1.5), as in 3DGS / SplaTAM; differentiable (torch).
- `view_quality(...)`: one keyframe's PSNR, depth L1, render std and largest one-Gaussian coverage, and whether the
  view is degenerate (`DEGENERATE_*`).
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


# A degenerate view (issue 17: keyframes of a real kitchen rendered as one flat beige image, std 4 of 255):
# a render this flat, or this far from the keyframe, or one Gaussian painting this much of the view. Normal
# keyframes of the simulated scenes measure std 40-70, PSNR 22-32 dB and a largest coverage of a few percent.
DEGENERATE_STD = 10.0           # render colour std, 0-255
DEGENERATE_PSNR_DB = 12.0
DEGENERATE_COVERAGE = 0.25      # fraction of the view one Gaussian covers at alpha >= 0.5


def view_quality(rendered_rgb, rendered_depth, rgb, depth_m, *, max_coverage: float):
    """mapstore.KeyframeQuality fields of one view (keyframe_id left 0): rendered_rgb (H, W, 3) in [0, 1],
    rendered_depth (H, W) metres, rgb (H, W, 3) target in [0, 1], depth_m (H, W) target (0 invalid), max_coverage
    the largest one-Gaussian fraction of the view (`GaussianMap.footprints`)."""
    from mapstore import KeyframeQuality

    psnr = psnr_db(rendered_rgb, rgb)
    l1 = depth_l1_cm(rendered_depth, depth_m)
    as_t = lambda x: torch.as_tensor(np.asarray(x) if not torch.is_tensor(x) else x).double()  # noqa: E731
    std = float(as_t(rendered_rgb).clamp(0, 1).std()) * 255.0
    # Flat only counts when the keyframe is not: a keyframe of a blank wall rightly renders blank.
    flat = std < DEGENERATE_STD <= float(as_t(rgb).std()) * 255.0
    degenerate = flat or psnr < DEGENERATE_PSNR_DB or max_coverage > DEGENERATE_COVERAGE
    return KeyframeQuality(0, psnr, l1, std, float(max_coverage), bool(degenerate))


try:
    from . import _ssim_native_ext as _ssim_ext
except ImportError:   # not built (optional extension): the torch twin `_SsimToTarget` runs
    _ssim_ext = None


_WINDOWS: dict = {}
_BANDS: dict = {}
_SSIM_SIZE, _SSIM_SIGMA = 11, 1.5


def _gauss_1d(size: int = _SSIM_SIZE, sigma: float = _SSIM_SIGMA) -> torch.Tensor:
    x = torch.arange(size, dtype=torch.float64) - (size - 1) / 2
    g = torch.exp(-(x ** 2) / (2 * sigma ** 2))
    return g / g.sum()


def _window(dtype, device, size: int = _SSIM_SIZE, sigma: float = _SSIM_SIGMA) -> torch.Tensor:
    key = (dtype, str(device), size, sigma)
    if key not in _WINDOWS:
        g = _gauss_1d(size, sigma)
        _WINDOWS[key] = (g[:, None] * g[None, :]).to(dtype=dtype, device=device)[None, None]
    return _WINDOWS[key]


def _band(n: int, dtype, device, size: int = _SSIM_SIZE, sigma: float = _SSIM_SIGMA) -> torch.Tensor:
    """(n, n) matrix B with (B @ x)[i] = sum_k g[k] x[i + k - size // 2], zero outside: a 1D zero-padded blur."""
    key = (n, dtype, str(device), size, sigma)
    if key not in _BANDS:
        g = _gauss_1d(size, sigma)
        half = size // 2
        i = torch.arange(n)[:, None]
        j = torch.arange(n)[None, :]
        k = j - i + half
        inside = (k >= 0) & (k < size)
        b = torch.where(inside, g[k.clamp(0, size - 1)], torch.zeros((), dtype=torch.float64))
        _BANDS[key] = b.to(dtype=dtype, device=device)
    return _BANDS[key]


def _ssim_map(mu_x, mu_y, sxx, syy, sxy):
    c1, c2 = 0.01 ** 2, 0.03 ** 2
    return ((2 * mu_x * mu_y + c1) * (2 * sxy + c2)) / ((mu_x ** 2 + mu_y ** 2 + c1) * (sxx + syy + c2))


_BLOCK = 32   # output rows / columns per banded-product block (an 11-tap band: 32 outputs read 42 inputs)


def _band_blocks(n: int, dtype, device) -> list[tuple[int, int, torch.Tensor]]:
    """`_band(n)` cut into row blocks: (lo, hi, B[j0:j1, lo:hi]) with lo:hi the inputs rows j0:j1 read."""
    key = ("blocks", n, dtype, str(device))
    if key not in _BANDS:
        b, half, out = _band(n, dtype, device), _SSIM_SIZE // 2, []
        for j0 in range(0, n, _BLOCK):
            j1 = min(n, j0 + _BLOCK)
            lo, hi = max(0, j0 - half), min(n, j1 + half)
            out.append((lo, hi, b[j0:j1, lo:hi].contiguous()))
        _BANDS[key] = out
    return _BANDS[key]


def _blur(x: torch.Tensor) -> torch.Tensor:
    """(C, H, W) -> B_h X B_w^T, the zero-padded separable Gaussian blur, as blocks of the banded products: the
    band's zeros outside +-5 of the diagonal are skipped (a quarter of the multiplies at 160x120, fewer still larger).
    B is symmetric (the window is), so the blur is its own adjoint: `_SsimToTarget.backward` blurs with it too."""
    c, h, w = x.shape
    x2 = x.reshape(c * h, w)
    y = torch.cat([x2[:, lo:hi] @ s.T for lo, hi, s in _band_blocks(w, x.dtype, x.device)], dim=1).reshape(c, h, w)
    return torch.cat([s @ y[:, lo:hi] for lo, hi, s in _band_blocks(h, x.dtype, x.device)], dim=1)


def ssim_target(b: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """The target image's half of `ssim`: its blurred mean and second moment (3, H, W) each. A mapping round
    compares many renders with the same frame, so it blurs the frame once (`ssim(a, b, target=ssim_target(b))`)."""
    if _ssim_ext is not None and b.device.type == "cpu" and b.dtype == torch.float32 and b.shape[-1] == 3:
        mu_y, eyy = _ssim_ext.target_moments(b.detach().permute(2, 0, 1).contiguous().numpy())
        return torch.from_numpy(mu_y), torch.from_numpy(eyy)
    return ssim_target_torch(b)


def ssim_target_torch(b: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """`ssim_target` through the torch twin's blur (any device and dtype)."""
    y = b.detach().permute(2, 0, 1)
    mu_y, eyy = _blur(torch.cat([y, y * y])).split(3)
    return mu_y, eyy


class _SsimToTarget(torch.autograd.Function):
    """Mean SSIM of x (3, H, W) against a fixed target (y, its blurred mean and second moment), with the gradient
    w.r.t. x written out: one blur of three stacked images each way and no autograd graph of the ~30 elementwise
    temporaries (`ssim_band_reference` is the same function through autograd)."""

    @staticmethod
    def forward(ctx, x, y, mu_y, eyy):
        c1, c2 = 0.01 ** 2, 0.03 ** 2
        # x, y arrive as (H, W, 3) images permuted: made contiguous first, torch.cat of strided views is ~5x slower
        x, y = x.contiguous(), y.contiguous()
        mu_x, exx, exy = _blur(torch.cat([x, x * x, x * y])).split(3)
        mxy = mu_x * mu_y
        a1, a2 = 2 * mxy + c1, 2 * (exy - mxy) + c2
        d1 = mu_x * mu_x + mu_y * mu_y + c1
        d2 = (exx - mu_x * mu_x) + (eyy - mu_y * mu_y) + c2
        inv = 1.0 / (d1 * d2)
        s = a1 * a2 * inv
        ctx.save_for_backward(x, y, mu_x, mu_y, a1, a2, d1, d2, inv, s)
        return s.mean()

    @staticmethod
    @torch.autograd.function.once_differentiable
    def backward(ctx, g):
        x, y, mu_x, mu_y, a1, a2, d1, d2, inv, s = ctx.saved_tensors
        k = g / s.numel()
        d_sxy = (2 * k) * a1 * inv                       # ds/d sigma_xy
        d_sxx = -k * s / d2                              # ds/d sigma_xx
        # ds/d mu_x through a1 and d1, then through sigma_xx = exx - mu_x^2 and sigma_xy = exy - mu_x mu_y
        d_mu = (2 * k) * mu_y * a2 * inv - (2 * k) * s * mu_x / d1 - 2 * mu_x * d_sxx - mu_y * d_sxy
        b_mu, b_xx, b_xy = _blur(torch.cat([d_mu, d_sxx, d_sxy])).split(3)
        return b_mu + 2 * x * b_xx + y * b_xy, None, None, None


def native_ssim_available() -> bool:
    """True when the compiled SSIM kernel (native/ssim.cpp) imported."""
    return _ssim_ext is not None


class _SsimToTargetNative(torch.autograd.Function):
    """`_SsimToTarget` in C++ (native/ssim.cpp): value and gradient in one pass over cache-resident rows, float32,
    CPU. x, y (3, H, W); the gradient is computed in forward (the mapping step always takes it) and scaled here."""

    @staticmethod
    def forward(ctx, x, y, mu_y, eyy):
        as_np = lambda t: t.detach().contiguous().numpy()  # noqa: E731
        value, grad = _ssim_ext.ssim_to_target(as_np(x), as_np(y), as_np(mu_y), as_np(eyy), x.requires_grad)
        ctx.grad = torch.from_numpy(grad)
        return x.new_tensor(value)

    @staticmethod
    @torch.autograd.function.once_differentiable
    def backward(ctx, g):
        return ctx.grad * g, None, None, None


def ssim_to_target_native(a: torch.Tensor, b: torch.Tensor, target: tuple[torch.Tensor, torch.Tensor]) -> torch.Tensor:
    """`ssim(a, b, target=...)` through the native kernel: a, b (H, W, 3) float32 on the CPU."""
    if _ssim_ext is None:
        raise ImportError("mapper.slam._ssim_native_ext is not built (`python setup.py build_ext --inplace`)")
    return _SsimToTargetNative.apply(a.permute(2, 0, 1), b.detach().permute(2, 0, 1), *target)


def ssim_to_target_torch(a: torch.Tensor, b: torch.Tensor, target: tuple[torch.Tensor, torch.Tensor]) -> torch.Tensor:
    """`ssim(a, b, target=...)` through the torch twin (any device and dtype)."""
    return _SsimToTarget.apply(a.permute(2, 0, 1), b.detach().permute(2, 0, 1), *target)


def ssim(a: torch.Tensor, b: torch.Tensor, *, target: tuple[torch.Tensor, torch.Tensor] | None = None) -> torch.Tensor:
    """Mean SSIM of two (H, W, 3) images in [0, 1] (zero padding at the borders, like 3DGS); differentiable.

    The 11 x 11 Gaussian window is separable, so the blur is two banded matrix products (B_h X B_w^T, `_blur`):
    the same sums as the 2D convolution (`ssim_conv_reference`), but ~20x cheaper forward + backward on the CPU
    than conv2d's backward with one thread (which dominated a mapping step).
    `target`: `ssim_target(b)`, precomputed: b is then a constant (no gradient w.r.t. it) and the gradient w.r.t. a
    is hand-written: the native kernel for float32 CPU images when it is built (`ssim_to_target_native`, ~4x
    cheaper at 160x120), else the torch twin (`ssim_to_target_torch`); without it, autograd through both images
    (`ssim_band_reference`).
    """
    if target is None:
        return ssim_band_reference(a, b)
    if _ssim_ext is not None and a.device.type == "cpu" and a.dtype == torch.float32 and a.shape[-1] == 3:
        return ssim_to_target_native(a, b, target)
    return ssim_to_target_torch(a, b, target)


def ssim_band_reference(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Reference twin of `ssim` with a target: full (unblocked) banded products, autograd through every
    elementwise step, gradients w.r.t. both images."""
    x = a.permute(2, 0, 1)                # (3, H, W)
    y = b.permute(2, 0, 1)
    bh = _band(a.shape[0], a.dtype, a.device)
    bw = _band(a.shape[1], a.dtype, a.device)
    mu_x, mu_y, exx, eyy, exy = (bh @ torch.cat([x, y, x * x, y * y, x * y]) @ bw.T).split(3)
    return _ssim_map(mu_x, mu_y, exx - mu_x ** 2, eyy - mu_y ** 2, exy - mu_x * mu_y).mean()


def ssim_conv_reference(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Reference twin of `ssim`: the textbook 2D conv2d with the 11 x 11 window (slow backward on CPU)."""
    x = a.permute(2, 0, 1)[:, None]       # (3, 1, H, W)
    y = b.permute(2, 0, 1)[:, None]
    w = _window(a.dtype, a.device)
    pad = w.shape[-1] // 2
    conv = lambda t: torch.nn.functional.conv2d(t, w, padding=pad)  # noqa: E731
    mu_x, mu_y = conv(x), conv(y)
    return _ssim_map(mu_x, mu_y, conv(x * x) - mu_x ** 2, conv(y * y) - mu_y ** 2, conv(x * y) - mu_x * mu_y).mean()
