"""mapper.slam: differentiable Gaussian rasterizer and SplaTAM-style RGB-D SLAM behind `mapper build`.

Public API:
- `rasterize(means_world, colors, opacities, log_scales, camera_from_world, intrinsics, *, rotations, backend)`
  -> `RenderResult(color, depth, silhouette)`; `backend_name(device)` says which backend it uses
  (env GOSLAM_RASTER=torch|native; default native on CPU when it imports, else torch).
- `SplatSlam(intrinsics, config, device=...)`.process(...) per frame; `load_config(preset, override_toml)` ->
  frozen `SlamConfig` (presets in mapper/slam/presets/*.toml).
- Metrics (CONTRACT.md section 4): `ate_rmse_cm`, `psnr_db`, `depth_l1_cm`, `ssim`, `align_rigid`.
- `run_build(args)`: the `mapper build` command (orchestration in `mapper._build`).
"""
from ._config import ConfigError, SlamConfig, load_config
from ._metrics import align_rigid, ate_rmse_cm, depth_l1_cm, psnr_db, ssim
from ._raster import RasterBackendError, RenderResult, backend_name, native_available, rasterize
from ._slam import FrameStats, SplatSlam

__all__ = [
    "ConfigError", "FrameStats", "RasterBackendError", "RenderResult", "SlamConfig", "SplatSlam", "align_rigid",
    "ate_rmse_cm", "backend_name", "depth_l1_cm", "load_config", "native_available", "psnr_db", "rasterize",
    "run_build", "ssim",
]


def run_build(args) -> int:
    """`mapper build` (argparse namespace from mapper.cli); imported lazily so `import mapper.slam` stays light."""
    from .._build import run_build as _run

    return _run(args)
