"""mapper.slam: differentiable Gaussian rasterizer and SplaTAM-style RGB-D SLAM behind `mapper build`.

Public API:
- `rasterize(means_world, colors, opacities, log_scales, camera_from_world, intrinsics, *, rotations, backend)`
  -> `RenderResult(color, depth, silhouette)`; `backend_name(device)` says which backend it uses.
- `run_build(args)`: the `mapper build` command (orchestration in `mapper._build`).
"""
from ._raster import RenderResult, backend_name, native_available, rasterize

__all__ = ["RenderResult", "backend_name", "native_available", "rasterize", "run_build"]


def run_build(args) -> int:
    """`mapper build` (argparse namespace from mapper.cli); imported lazily so `import mapper.slam` stays light."""
    from .._build import run_build as _run

    return _run(args)
