"""Native CPU rasterizer: torch autograd wrapper around the C++/OpenMP kernel `_native_ext`.

Same math and signature as `splatraster._reference.rasterize_camera_reference` (see docs/ARCHITECTURE.md); forward and
hand-written backward run in float32 over 64x16 tiles, parallel over tiles on every available core (AVX2 + FMA
kernels where the CPU has them, SSE2 otherwise: `_native_ext.isa()`).

Using it::

    from splatraster import _native
    if _native.available():
        color, depth, sil = _native.rasterize_camera_native(means_cam, cov_cam, colors, opacities, fx=...,)

`from splatraster._native import rasterize_camera_native` raises ImportError (with the build command) when
the extension was not built, so a dispatcher may also guard the import itself.

Gradient convention for `cov_cam`: the kernel returns exactly what autograd of the reference returns, i.e. each
of the 9 entries is an independent input. Only `cov2d[0, 0]`, `cov2d[0, 1]`, `cov2d[1, 1]` of
`cov2d = J cov_cam J^T` are read, so `grad_cov_cam = J^T [[g00, g01], [0, g11]] J` is in general *not* symmetric;
for a symmetric parametrisation (e.g. `cov = R S R^T` built in torch, as `to_camera` does) autograd upstream
sums both halves, so the final gradients are right either way.
"""
from __future__ import annotations

import os

import torch

from ._errors import NativeRasterError

try:
    from . import _native_ext as _ext
except ImportError as exc:  # not built (optional extension): the torch path is the fallback
    _ext = None
    _IMPORT_ERROR: ImportError | None = exc
else:
    _IMPORT_ERROR = None

_BUILD_HINT = "build it with `pip install --no-build-isolation -e .` or `python setup.py build_ext --inplace`"


def available() -> bool:
    """True when the compiled extension imported."""
    return _ext is not None


def default_num_threads() -> int:
    """Cores this process may run on (affinity-aware), the default OpenMP team size."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def _as_f32_numpy(t: torch.Tensor):
    return t.detach().to(torch.float32).contiguous().numpy()


class _RasterizeNative(torch.autograd.Function):
    @staticmethod
    def forward(ctx, means_cam, cov_cam, colors, opacities, camera, num_threads):
        fx, fy, cx, cy, width, height = camera
        m = means_cam.detach().to(torch.float32).contiguous()
        c = cov_cam.detach().to(torch.float32).contiguous()
        color, depth, sil, state = _ext.forward(
            m.numpy(), c.numpy(), _as_f32_numpy(colors), _as_f32_numpy(opacities),
            fx, fy, cx, cy, width, height, num_threads,
        )
        ctx.state = state
        ctx.save_for_backward(m, c)
        dtypes = (means_cam.dtype, cov_cam.dtype, colors.dtype, opacities.dtype)
        ctx.dtypes = dtypes
        out_dtype = means_cam.dtype
        return (
            torch.from_numpy(color).to(out_dtype),
            torch.from_numpy(depth).to(out_dtype),
            torch.from_numpy(sil).to(out_dtype),
        )

    @staticmethod
    @torch.autograd.function.once_differentiable
    def backward(ctx, g_color, g_depth, g_sil):
        m, c = ctx.saved_tensors
        gm, gc, gcol, gop = _ext.backward(
            ctx.state, _as_f32_numpy(g_color), _as_f32_numpy(g_depth), _as_f32_numpy(g_sil), m.numpy(), c.numpy()
        )
        grads = [torch.from_numpy(g).to(dt) for g, dt in zip((gm, gc, gcol, gop), ctx.dtypes)]
        grads = [g if need else None for g, need in zip(grads, ctx.needs_input_grad[:4])]
        return (*grads, None, None)


def _check(name: str, t, shape: tuple[int | None, ...]) -> None:
    if not isinstance(t, torch.Tensor):
        raise NativeRasterError(f"{name} must be a torch.Tensor, got {type(t).__name__}")
    if t.device.type != "cpu":
        raise NativeRasterError(f"{name} is on {t.device}; the native kernel is CPU-only (use the torch path on GPU)")
    if t.dtype not in (torch.float32, torch.float64):
        raise NativeRasterError(f"{name} must be float32 or float64, got {t.dtype}")
    if t.dim() != len(shape) or any(s is not None and s != d for s, d in zip(shape, t.shape)):
        want = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ")"
        raise NativeRasterError(f"{name} has shape {tuple(t.shape)}, expected {want}")


def _camera_and_threads(fx, fy, cx, cy, width, height, num_threads) -> tuple[tuple, int]:
    """The kernels' (fx, fy, cx, cy, width, height) tuple and thread count, checked."""
    width, height = int(width), int(height)
    if width <= 0 or height <= 0:
        raise NativeRasterError(f"image size must be positive, got width={width} height={height}")
    threads = default_num_threads() if num_threads is None else int(num_threads)
    if threads < 1:
        raise NativeRasterError(f"num_threads must be >= 1, got {threads}")
    return (float(fx), float(fy), float(cx), float(cy), width, height), threads


def _rasterize_camera_native(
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
    num_threads: int | None = None,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Render Gaussians given in the camera frame with the native CPU kernel.

    means_cam (N, 3) metres, camera frame; cov_cam (N, 3, 3) metres^2, camera frame; colors (N, 3);
    opacities (N,) in (0, 1); CPU float32 or float64 (computed in float32, returned in means_cam's dtype).
    Returns color (H, W, 3), depth (H, W) = sum w z (not normalised), silhouette (H, W) = sum w; background 0.
    Differentiable w.r.t. all four tensors (see the module docstring for the cov_cam gradient convention).
    num_threads: OpenMP threads, default every core this process may use.
    """
    if _ext is None:
        raise ImportError(f"native rasterizer extension is not built ({_IMPORT_ERROR}); {_BUILD_HINT}")
    _check("means_cam", means_cam, (None, 3))
    n = means_cam.shape[0]
    _check("cov_cam", cov_cam, (n, 3, 3))
    _check("colors", colors, (n, 3))
    _check("opacities", opacities, (n,))
    camera, threads = _camera_and_threads(fx, fy, cx, cy, width, height, num_threads)
    return _RasterizeNative.apply(means_cam, cov_cam, colors, opacities, camera, threads)


class _RasterizeWorldIsotropicNative(torch.autograd.Function):
    @staticmethod
    def forward(ctx, means_world, log_scales, colors, opacity_logits, camera_from_world, view, camera, num_threads):
        fx, fy, cx, cy, width, height = camera
        lim_x, lim_y, near_m = view
        color, depth, sil, state = _ext.forward_world_isotropic(
            _as_f32_numpy(means_world), _as_f32_numpy(log_scales), _as_f32_numpy(colors),
            _as_f32_numpy(opacity_logits), _as_f32_numpy(camera_from_world), lim_x, lim_y, near_m,
            fx, fy, cx, cy, width, height, num_threads,
        )
        ctx.state = state
        ctx.dtypes = (means_world.dtype, log_scales.dtype, colors.dtype, opacity_logits.dtype)
        out_dtype = means_world.dtype
        return tuple(torch.from_numpy(a).to(out_dtype) for a in (color, depth, sil))

    @staticmethod
    @torch.autograd.function.once_differentiable
    def backward(ctx, g_color, g_depth, g_sil):
        grads = _ext.backward_world_isotropic(ctx.state, _as_f32_numpy(g_color), _as_f32_numpy(g_depth),
                                              _as_f32_numpy(g_sil))
        grads = [torch.from_numpy(g).to(dt) if need else None
                 for g, dt, need in zip(grads, ctx.dtypes, ctx.needs_input_grad[:4])]
        return (*grads, None, None, None, None)


def _rasterize_world_isotropic_native(
    means_world: torch.Tensor,
    colors: torch.Tensor,
    opacity_logits: torch.Tensor,
    log_scales: torch.Tensor,
    camera_from_world: torch.Tensor,
    *,
    fx: float,
    fy: float,
    cx: float,
    cy: float,
    width: int,
    height: int,
    lim_x: float,
    lim_y: float,
    near_m: float,
    num_threads: int | None = None,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Render isotropic world-frame Gaussians whose centres lie in the view cone, in one native call.

    means_world (N, 3) metres; colors (N, 3); opacity_logits (N,) (opacity = sigmoid); log_scales (N, 1) log metres;
    camera_from_world (4, 4), held fixed (no pose gradient: use `to_camera` + `rasterize_camera_native` for that).
    A centre is kept when its camera z > near_m, |x| <= lim_x z and |y| <= lim_y z; the others are not drawn and
    get zero gradients. Same result as that mask, the gathers, `to_camera`, sigmoid and `rasterize_camera_native`
    (tested), without the (N, 3, 3) covariances or the gathers' scatter-back. Differentiable w.r.t. the four
    Gaussian tensors.
    """
    if _ext is None:
        raise ImportError(f"native rasterizer extension is not built ({_IMPORT_ERROR}); {_BUILD_HINT}")
    _check("means_world", means_world, (None, 3))
    n = means_world.shape[0]
    _check("colors", colors, (n, 3))
    _check("opacity_logits", opacity_logits, (n,))
    _check("log_scales", log_scales, (n, 1))
    _check("camera_from_world", camera_from_world, (4, 4))
    camera, threads = _camera_and_threads(fx, fy, cx, cy, width, height, num_threads)
    view = (float(lim_x), float(lim_y), float(near_m))
    return _RasterizeWorldIsotropicNative.apply(means_world, log_scales, colors, opacity_logits,
                                                camera_from_world.detach(), view, camera, threads)


if _ext is not None:
    rasterize_camera_native = _rasterize_camera_native
    rasterize_world_isotropic_native = _rasterize_world_isotropic_native


def __getattr__(name: str):
    # Reached only when the extension is missing: make `from ... import rasterize_camera_native` fail cleanly.
    if name in ("rasterize_camera_native", "rasterize_world_isotropic_native"):
        raise ImportError(f"native rasterizer extension is not built ({_IMPORT_ERROR}); {_BUILD_HINT}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
