"""splatraster: the differentiable Gaussian rasterizer (the bottom layer both mapstore and mapper render with).

The math every implementation agrees on is fixed in docs/ARCHITECTURE.md ("splatraster"). Public API:
- `rasterize(means_world, colors, opacities, log_scales, camera_from_world, intrinsics, *, rotations, backend)`
  -> `RenderResult(color, depth, silhouette)`, differentiable in every tensor (pose included);
- `backend_name(device)` says which backend `rasterize` uses (env GOSLAM_RASTER=torch|native; default native on the
  CPU when the C++ extension imports, else the pure-torch tiled twin), `native_available()`;
- `rasterize_in_view(...)`: `rasterize` of the centres `in_view_cone` lets through (opacity logits in), one
  native call for an isotropic map at a fixed pose; `rasterize_in_view_reference` is its torch twin;
- `to_camera`, `quat_to_rotmat`: the torch half (world -> camera means and covariances);
- `rasterize_camera_reference`: the brute-force per-pixel twin every fast path is tested against.
"""
from ._dispatch import (BACKENDS, ENV_VAR, RenderResult, backend_name, camera_rasterizer, in_view_cone, native_available,
                        rasterize, rasterize_in_view, rasterize_in_view_reference, view_cone_limits)
from ._errors import NativeRasterError, RasterBackendError, RasterError
from ._project import quat_to_rotmat, to_camera
from ._reference import rasterize_camera_reference
from ._torch import rasterize_camera_torch

__all__ = [
    "BACKENDS", "ENV_VAR", "NativeRasterError", "RasterBackendError", "RasterError", "RenderResult", "backend_name",
    "camera_rasterizer", "in_view_cone", "native_available", "quat_to_rotmat", "rasterize", "rasterize_camera_reference",
    "rasterize_camera_torch", "rasterize_in_view", "rasterize_in_view_reference", "to_camera", "view_cone_limits",
]
