"""Public rasterizer entry point: world-frame Gaussians + camera -> colour, depth, silhouette.

Backends implement only the camera-frame half (`rasterize_camera_*`, see docs/ARCHITECTURE.md):
- "torch": `_torch.rasterize_camera_torch`, any device, autograd backward;
- "native": `_native.rasterize_camera_native` (C++, CPU only), written separately; optional.

Choice: the `backend` argument, else env `GOSLAM_RASTER=torch|native`, else native when it imports and the tensors
are on the CPU, otherwise torch.
"""
from __future__ import annotations

import os
import warnings
from dataclasses import dataclass
from typing import Callable

import torch

from ._errors import RasterBackendError
from ._project import to_camera
from ._torch import rasterize_camera_torch

BACKENDS = ("torch", "native")
ENV_VAR = "GOSLAM_RASTER"

_native_cache: list = []  # [callable or None, import error message]


@dataclass(frozen=True)
class RenderResult:
    """color (H, W, 3) in [0, 1]-ish; depth (H, W) metres = sum w z (not normalised); silhouette (H, W) = sum w."""

    color: torch.Tensor
    depth: torch.Tensor
    silhouette: torch.Tensor


def _native() -> Callable | None:
    if not _native_cache:
        try:
            from ._native import rasterize_camera_native  # type: ignore[attr-defined]

            _native_cache[:] = [rasterize_camera_native, ""]
        except Exception as exc:  # ImportError, or a broken extension build: fall back to torch
            _native_cache[:] = [None, f"{type(exc).__name__}: {exc}"]
    return _native_cache[0]


def native_available() -> bool:
    """True when the C++ backend imports."""
    return _native() is not None


def backend_name(device: str | torch.device = "cpu", backend: str | None = None) -> str:
    """The backend `rasterize` uses for tensors on `device` ("torch" or "native")."""
    device = torch.device(device)
    requested = backend or os.environ.get(ENV_VAR, "").strip().lower() or None
    if requested is not None and requested not in BACKENDS:
        raise RasterBackendError(f"unknown {requested!r} (from {'argument' if backend else ENV_VAR}); "
                                 f"choose one of {', '.join(BACKENDS)}")
    if requested == "torch":
        return "torch"
    if requested == "native":
        if not native_available():
            raise RasterBackendError(f"'native' requested but splatraster._native does not import "
                                     f"({_native_cache[1]}); set {ENV_VAR}=torch")
        if device.type != "cpu":
            warnings.warn(f"native rasterizer is CPU-only; using torch on {device}", stacklevel=2)
            return "torch"
        return "native"
    return "native" if device.type == "cpu" and native_available() else "torch"


def camera_rasterizer(device: str | torch.device = "cpu", backend: str | None = None) -> Callable:
    """The `rasterize_camera_*` function for tensors on `device`."""
    return _native() if backend_name(device, backend) == "native" else rasterize_camera_torch


def view_cone_limits(intrinsics, guard: float) -> tuple[float, float]:
    """(lim_x, lim_y): the image's half-extent in normalised camera coordinates (x / z, y / z), times `guard`."""
    return (guard * max(intrinsics.cx + 0.5, intrinsics.width - 0.5 - intrinsics.cx) / intrinsics.fx,
            guard * max(intrinsics.cy + 0.5, intrinsics.height - 0.5 - intrinsics.cy) / intrinsics.fy)


def in_view_cone(means_world: torch.Tensor, camera_from_world: torch.Tensor, intrinsics, *, guard: float,
                 near_m: float) -> torch.Tensor:
    """(N,) bool: centres with camera z > near_m inside the frustum widened by `guard` (`view_cone_limits`)."""
    with torch.no_grad():
        pc = means_world.detach() @ camera_from_world[:3, :3].detach().T + camera_from_world[:3, 3].detach()
        z = pc[:, 2]
        lim_x, lim_y = view_cone_limits(intrinsics, guard)
        return (z > near_m) & (pc[:, 0].abs() <= lim_x * z) & (pc[:, 1].abs() <= lim_y * z)


def rasterize_in_view(
    means_world: torch.Tensor,
    colors: torch.Tensor,
    opacity_logits: torch.Tensor,
    log_scales: torch.Tensor,
    camera_from_world: torch.Tensor,
    intrinsics,
    *,
    guard: float,
    near_m: float,
    backend: str | None = None,
) -> RenderResult:
    """`rasterize` of the Gaussians `in_view_cone` lets through, with opacity = sigmoid(opacity_logits).

    The others are not drawn and get no gradient. For isotropic log_scales (N, 1) on the native backend with a
    fixed pose this is one native call (`_native.rasterize_world_isotropic_native`: no mask, gathers or (N, 3, 3)
    covariances in torch); otherwise, or when camera_from_world needs a gradient, the torch twin of it: the mask,
    index_select, sigmoid and `rasterize`.
    """
    if (log_scales.ndim == 2 and log_scales.shape[1] == 1 and not camera_from_world.requires_grad
            and backend_name(means_world.device, backend) == "native"):
        from ._native import rasterize_world_isotropic_native

        lim_x, lim_y = view_cone_limits(intrinsics, guard)
        color, depth, sil = rasterize_world_isotropic_native(
            means_world, colors, opacity_logits, log_scales, camera_from_world,
            fx=float(intrinsics.fx), fy=float(intrinsics.fy), cx=float(intrinsics.cx), cy=float(intrinsics.cy),
            width=int(intrinsics.width), height=int(intrinsics.height), lim_x=lim_x, lim_y=lim_y, near_m=near_m)
        return RenderResult(color=color, depth=depth, silhouette=sil)
    return rasterize_in_view_reference(means_world, colors, opacity_logits, log_scales, camera_from_world,
                                       intrinsics, guard=guard, near_m=near_m, backend=backend)


def rasterize_in_view_reference(means_world, colors, opacity_logits, log_scales, camera_from_world, intrinsics, *,
                                guard: float, near_m: float, backend: str | None = None) -> RenderResult:
    """Twin of `rasterize_in_view` in torch ops: mask, gathers, sigmoid, then `rasterize` (pose gradients too)."""
    idx = torch.nonzero(in_view_cone(means_world, camera_from_world, intrinsics, guard=guard,
                                     near_m=near_m)).flatten()
    return rasterize(means_world.index_select(0, idx), colors.index_select(0, idx),
                     torch.sigmoid(opacity_logits.index_select(0, idx)), log_scales.index_select(0, idx),
                     camera_from_world, intrinsics, backend=backend)


def rasterize(
    means_world: torch.Tensor,
    colors: torch.Tensor,
    opacities: torch.Tensor,
    log_scales: torch.Tensor,
    camera_from_world: torch.Tensor,
    intrinsics,
    *,
    rotations: torch.Tensor | None = None,
    backend: str | None = None,
) -> RenderResult:
    """Render Gaussians from one camera; differentiable w.r.t. every tensor argument (pose included).

    means_world (N, 3) metres, world; colors (N, 3); opacities (N,) in (0, 1); log_scales (N, 1) isotropic or
    (N, 3) anisotropic with rotations (N, 4) (w, x, y, z); camera_from_world (4, 4), same dtype/device;
    intrinsics: `mapstore.Intrinsics` (pixels). Returns `RenderResult` at intrinsics.height x intrinsics.width.
    """
    n = means_world.shape[0]
    if means_world.ndim != 2 or means_world.shape[1] != 3:
        raise ValueError(f"means_world must be (N, 3), got {tuple(means_world.shape)}")
    if colors.shape != (n, 3) or opacities.shape != (n,) or log_scales.shape[0] != n:
        raise ValueError(f"colors (N, 3), opacities (N,), log_scales (N, 1|3) must match N={n}: got "
                         f"{tuple(colors.shape)}, {tuple(opacities.shape)}, {tuple(log_scales.shape)}")
    if camera_from_world.shape != (4, 4):
        raise ValueError(f"camera_from_world must be (4, 4), got {tuple(camera_from_world.shape)}")
    fn = camera_rasterizer(means_world.device, backend)
    means_cam, cov_cam = to_camera(means_world, log_scales, camera_from_world, rotations)
    color, depth, sil = fn(
        means_cam, cov_cam, colors, opacities,
        fx=float(intrinsics.fx), fy=float(intrinsics.fy), cx=float(intrinsics.cx), cy=float(intrinsics.cy),
        width=int(intrinsics.width), height=int(intrinsics.height),
    )
    return RenderResult(color=color, depth=depth, silhouette=sil)
