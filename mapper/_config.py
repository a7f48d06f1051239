"""The build's one config tree: `BuildConfig(slam, segment, fuse)`, loaded once from a preset plus `--config` TOML.

File layout (one TOML for the whole build; every key optional):

    [tracking] / [mapping] / [init] / [densify] / [prune] / [keyframes] / seed   -> BuildConfig.slam (SlamConfig)
    [segment] (+ [segment.<backend>])                                            -> BuildConfig.segment
    [segment] keyframe_width_px, keyframe_jpeg_quality                           -> BuildConfig.keyframe_images
    [fuse]                                                                       -> BuildConfig.fuse (FuseConfig)

`load_build_config` is the only place a build reads its TOML; every table goes through `schemas.config.merge_table`,
so a bad key or value is a `ConfigError` naming the file, the table and the key. The whole resolved tree is stored in
the map (`config["build"]`) and shown by `mapstore inspect`.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from schemas.config import ConfigError, merge_table, read_toml, to_table

from .fuse import FuseConfig
from .slam import SlamConfig, preset_config, slam_table


@dataclass(frozen=True)
class KeyframeImagesConfig:
    """The keyframe colour a map keeps for query-time re-segmentation (`[segment]` keys).

    keyframe_width_px: each keyframe's full-resolution colour is also stored downscaled to this width (never
    upscaled; the height keeps the aspect) when the log's colour is wider than the SLAM frames and the segmenter
    is a model (detect, grounded): YOLOX-Nano finds little at 160x120 and most COCO furniture at 640x480.
    0 keeps the SLAM resolution only. keyframe_jpeg_quality: those images are JPEG (~50 KB at 640x480, q 90)."""

    keyframe_width_px: int = 640
    keyframe_jpeg_quality: int = 90

    def __post_init__(self) -> None:
        if self.keyframe_width_px < 0:
            raise ValueError(f"keyframe_width_px must be >= 0 (0 = SLAM resolution only), got {self.keyframe_width_px}")
        if not 1 <= self.keyframe_jpeg_quality <= 95:
            raise ValueError(f"keyframe_jpeg_quality must be in [1, 95], got {self.keyframe_jpeg_quality}")


KEYFRAME_IMAGE_KEYS = tuple(f.name for f in fields(KeyframeImagesConfig))


@dataclass(frozen=True)
class BuildConfig:
    """slam: tracking / mapping settings; segment: the `[segment]` table (its backend's options, read by the
    segmenter registry); fuse: object fusion; base_dir: the folder relative model paths are resolved against
    (the config file's)."""

    slam: SlamConfig = field(default_factory=SlamConfig)
    segment: Mapping[str, Any] = field(default_factory=dict)
    fuse: FuseConfig = field(default_factory=FuseConfig)
    base_dir: Path | None = None
    keyframe_images: KeyframeImagesConfig = field(default_factory=KeyframeImagesConfig)

    def to_table(self) -> dict:
        """The resolved tree as plain data (stored in the map)."""
        return {"slam": to_table(self.slam), "segment": {**to_table(dict(self.segment)),
                                                          **to_table(self.keyframe_images)},
                "fuse": to_table(self.fuse)}


def load_build_config(preset: str = "fast", config_path: str | Path | None = None) -> BuildConfig:
    """Preset `fast` / `accurate` with the `--config` TOML (if any) merged over it."""
    slam = preset_config(preset)
    if config_path is None:
        return BuildConfig(slam=slam)
    path = Path(config_path)
    data = read_toml(path)
    source = str(path)
    slam = merge_table(slam, slam_table(data), source=source)
    segment = data.get("segment", {})
    if not isinstance(segment, Mapping):
        raise ConfigError(f"{source}: segment", "must be a table")
    images = merge_table(KeyframeImagesConfig(), {k: v for k, v in segment.items() if k in KEYFRAME_IMAGE_KEYS},
                         source=source, table_name="segment")
    segment = {k: v for k, v in segment.items() if k not in KEYFRAME_IMAGE_KEYS}
    fuse = merge_table(FuseConfig(), data.get("fuse", {}), source=source, table_name="fuse")
    return BuildConfig(slam=slam, segment=segment, fuse=fuse, base_dir=path.resolve().parent,
                       keyframe_images=images)
