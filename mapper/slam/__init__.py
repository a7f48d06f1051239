"""mapper.slam: differentiable Gaussian rasterizer and SplaTAM-style RGB-D SLAM behind `mapper build`.

Public API:
- `rasterize`, `RenderResult`, `backend_name`, `native_available`: re-exported from `splatraster`, the layer below.
- `SplatSlam(intrinsics, config, device=...)`.process(...) per frame; `load_config(preset, override_toml)` /
  `preset_config(preset)` -> frozen `SlamConfig` (presets in mapper/slam/presets/*.toml).
- Metrics (CONTRACT.md section 4): `ate_rmse_cm`, `psnr_db`, `depth_l1_cm`, `ssim`, `align_rigid`; per keyframe
  `view_quality` with the degenerate-view thresholds `DEGENERATE_STD`, `DEGENERATE_PSNR_DB`, `DEGENERATE_COVERAGE`.
- `apply_exposure(color, exposure)`: a render under a keyframe's exposure (`SplatSlam.keyframe_exposure`).
"""
from ._config import ConfigError, SlamConfig, load_config, preset_config, slam_table
from ._frames import resize_nearest, resize_rgb
from ._mapping import apply_exposure
from ._metrics import (DEGENERATE_COVERAGE, DEGENERATE_PSNR_DB, DEGENERATE_STD, align_rigid, ate_rmse_cm, depth_l1_cm,
                       psnr_db, ssim, view_quality)
from splatraster import RasterBackendError, RenderResult, backend_name, native_available, rasterize
from ._slam import FrameStats, SplatSlam

__all__ = [
    "DEGENERATE_COVERAGE", "DEGENERATE_PSNR_DB", "DEGENERATE_STD", "view_quality",
    "ConfigError", "FrameStats", "RasterBackendError", "RenderResult", "SlamConfig", "SplatSlam", "align_rigid",
    "apply_exposure",
    "ate_rmse_cm", "backend_name", "depth_l1_cm", "load_config", "native_available", "preset_config", "psnr_db",
    "rasterize", "resize_nearest", "resize_rgb", "slam_table", "ssim",
]
