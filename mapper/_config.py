"""The build's one config tree: `BuildConfig(slam, segment, fuse)`, loaded once from a preset plus `--config` TOML.

File layout (one TOML for the whole build; every key optional):

    [tracking] / [mapping] / [init] / [densify] / [prune] / [keyframes] / seed   -> BuildConfig.slam (SlamConfig)
    [segment] (+ [segment.<backend>])                                            -> BuildConfig.segment
    [fuse]                                                                       -> BuildConfig.fuse (FuseConfig)

`load_build_config` is the only place a build reads its TOML; every table goes through `schemas.config.merge_table`,
so a bad key or value is a `ConfigError` naming the file, the table and the key. The whole resolved tree is stored in
the map (`config["build"]`) and shown by `mapstore inspect`.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from schemas.config import ConfigError, merge_table, read_toml, to_table

from .fuse import FuseConfig
from .slam import SlamConfig, preset_config, slam_table


@dataclass(frozen=True)
class BuildConfig:
    """slam: tracking / mapping settings; segment: the `[segment]` table (its backend's options, read by the
    segmenter registry); fuse: object fusion; base_dir: the folder relative model paths are resolved against
    (the config file's)."""

    slam: SlamConfig = field(default_factory=SlamConfig)
    segment: Mapping[str, Any] = field(default_factory=dict)
    fuse: FuseConfig = field(default_factory=FuseConfig)
    base_dir: Path | None = None

    def to_table(self) -> dict:
        """The resolved tree as plain data (stored in the map)."""
        return {"slam": to_table(self.slam), "segment": to_table(dict(self.segment)), "fuse": to_table(self.fuse)}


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
    fuse = merge_table(FuseConfig(), data.get("fuse", {}), source=source, table_name="fuse")
    return BuildConfig(slam=slam, segment=dict(segment), fuse=fuse, base_dir=path.resolve().parent)
