"""SLAM configuration: frozen dataclasses loaded from a TOML preset plus optional user overrides.

Presets live in `mapper/slam/presets/{fast,accurate}.toml`; every key is documented there with its unit.
`load_config(preset, override_path)` merges the override file (same sections and keys) over the preset with the one
config loader (`schemas.config`); an unknown section or key, a value of the wrong type or out of range is a
`ConfigError` naming the file, table and key. Every number is >= 0 unless a section says otherwise.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from schemas.config import ConfigError, check_at_least, check_non_negative, merge_table, read_toml

PRESET_DIR = Path(__file__).resolve().parent / "presets"
PRESETS = ("fast", "accurate")


@dataclass(frozen=True)
class InitConfig:
    subsample_px: int = 1            # seed a Gaussian at every k-th pixel in u and v
    opacity_logit: float = 0.0       # initial opacity = sigmoid(logit); 0 -> 0.5 (SplaTAM)
    scale_factor: float = 1.0        # initial radius = factor * subsample_px * depth / focal (metres)
    max_depth_m: float = 10.0        # ignore depth beyond this when seeding

    def __post_init__(self) -> None:
        check_non_negative(self, signed=("opacity_logit",))
        check_at_least(self, 1, "subsample_px")


@dataclass(frozen=True)
class TrackingConfig:
    align: Literal["rgbd", "none"] = "rgbd"  # "rgbd": dense RGB-D alignment (mapper/slam/_align.py) to the previous frame,
                                     # then to the oldest keyframe seeing keyframe_overlap of the view; the splat
                                     # gradient descent below runs only where it fails (or with refine_after_align).
                                     # "none": SplaTAM's splat-loss gradient descent alone.
    align_color_weight: float = 0.01  # photometric residual weight relative to point-to-plane (m^2)
    align_affine_brightness: bool = False  # the photometric term compares a * source + b with the reference gray,
                                     # (a, b) fitted per pyramid level (auto exposure / white balance drift); the
                                     # relocalisation and loop-closure photometric tests then compare relit too
    align_smooth_px: int = 0         # > 0: edge-preserving depth smoothing of this radius before aligning (noisy depth)
    keyframe_overlap: float = 0.7    # 0 off: re-align to the oldest keyframe that sees this fraction of the frame
    max_keyframe_correction_m: float = 0.05  # a keyframe re-alignment moving the pose further is refused
    refine_after_align: bool = False  # also run the splat gradient descent from the aligned pose
    relocalize: bool = True          # when the alignment to the previous frame is refused, try again from global
                                     # FPFH + RANSAC motion guesses (mapper/slam/_reloc.py) before falling back
    reloc_voxel_m: float = 0.03      # cloud resolution of that matching, metres
    reloc_tries: int = 3             # RANSAC runs (seeds), each refined by the alignment
    reloc_max_photometric: float = 0.025  # a relocalised pose must match the texture: median gray residual (0-1) at
                                         # most this (raise it for logs whose exposure changes between frames)
    iterations: int = 40             # Adam steps per frame
    lr_rotation: float = 0.0004      # on the unnormalised quaternion (w, x, y, z) of camera_from_world
    lr_translation: float = 0.002    # metres per step (roughly)
    silhouette_threshold: float = 0.99   # pixels used by the loss: rendered silhouette above this ...
    color_weight: float = 0.5        # loss = L1 depth (m) + color_weight * L1 colour, summed over used pixels
    constant_velocity: bool = True   # initial guess: previous pose + previous inter-frame motion
    early_stop_loss_rel: float = 0.0  # (0 off) stop when the loss improved by less than this fraction over
    early_stop_window: int = 10       # ... the last early_stop_window steps (>= 1)
    fixed_mask: bool = False         # choose the loss pixels once, at the initial guess (a per-step mask rewards
                                     # poses that shrink the overlap, but a fixed one keeps pixels that leave the
                                     # map; measured worse on the office log). SplaTAM re-masks every step.

    def __post_init__(self) -> None:
        check_non_negative(self)
        check_at_least(self, 1, "early_stop_window")
        if self.relocalize and not self.reloc_voxel_m > 0:
            raise ValueError("reloc_voxel_m must be > 0 when relocalize is on")


@dataclass(frozen=True)
class MappingConfig:
    every_n_frames: int = 1          # run a mapping round every n frames
    iterations: int = 30             # Adam steps per mapping round
    window_size: int = 8             # frames per round: the current one + best-overlap keyframes
    overlap_samples: int = 1600      # back-projected current-depth points used to score keyframe overlap
    lr_means: float = 0.001          # metres per step
    lr_colors: float = 0.0025
    lr_opacity_logits: float = 0.05
    lr_log_scales: float = 0.001
    color_weight: float = 0.5        # loss = depth L1 (m) + color_weight * ((1 - ssim_weight) L1 + ssim_weight (1 - SSIM))
    ssim_weight: float = 0.2
    first_frame_iterations: int = 60  # mapping steps on the first frame (the map starts there)
    densify_between_rounds: bool = True  # False: a frame between mapping rounds does no map work (densify, clearing)
    half_res_fraction: float = 0.0   # the first this fraction of a round's steps render at half resolution
    lr_exposure: float = 0.0         # > 0: every keyframe's affine colour (per-channel gain and bias) is fitted with
                                     # the map at this Adam rate (auto exposure / white balance drift, which one
                                     # colour per Gaussian cannot follow; mapper/slam/_mapping.py); 0: off

    def __post_init__(self) -> None:
        check_non_negative(self)
        check_at_least(self, 1, "every_n_frames", "window_size")
        if not 0 <= self.ssim_weight <= 1:
            raise ValueError(f"ssim_weight must be in [0, 1], got {self.ssim_weight}")
        if not self.half_res_fraction <= 1:
            raise ValueError(f"half_res_fraction must be in [0, 1], got {self.half_res_fraction}")


@dataclass(frozen=True)
class DensifyConfig:
    silhouette_threshold: float = 0.5   # add Gaussians where the rendered silhouette is below this ...
    depth_error_factor: float = 50.0    # ... or where |depth error| > factor * median error and the observation is in front
    subsample_px: int = 1               # ... at every k-th such pixel in u and v
    edge_mask_rel: float = 0.0          # (0 off) pixels whose depth differs from their 3x3 median by more than this
                                        # fraction (flying pixels at depth jumps) seed no Gaussian

    def __post_init__(self) -> None:
        check_non_negative(self)
        check_at_least(self, 1, "subsample_px")


@dataclass(frozen=True)
class PruneConfig:
    min_opacity: float = 0.005       # remove Gaussians less opaque than this after mapping
    max_scale_m: float = 0.5         # ... or larger than this radius (metres)
    max_scale_frac_of_scene: float = 0.1  # ... or than this fraction of the scene radius (half the first frame's max depth)
    carve_rel: float = 0.0           # (0 off) every frame: remove Gaussians whose 3-sigma extent lies in front of
                                     # (1 - carve_rel) x the nearest observed depth around them (seen through)
    max_view_fraction: float = 0.0   # (0 off) every frame: remove Gaussians that alone cover more than this fraction
                                     # of the view at alpha >= 0.5

    def __post_init__(self) -> None:
        check_non_negative(self)
        if not (self.carve_rel < 1 and self.max_view_fraction <= 1):
            raise ValueError(f"carve_rel must be < 1 and max_view_fraction <= 1, got {self.carve_rel} and "
                             f"{self.max_view_fraction}")


@dataclass(frozen=True)
class KeyframeConfig:
    every_n_frames: int = 5          # every n-th processed frame (the first included) is a keyframe
    cache_in_memory: int = 16        # keyframe images held in RAM; older ones spill to a temporary directory
    max_scored: int = 60             # view overlap is scored against at most this many keyframes (those that can
                                     # see the view, best by a coarse score): bounds the per-frame cost of a long log

    def __post_init__(self) -> None:
        check_at_least(self, 1, "every_n_frames", "cache_in_memory", "max_scored")


from ._loop import LoopConfig  # noqa: E402  (the [loop] table; its keys are documented there)


@dataclass(frozen=True)
class SlamConfig:
    preset: str = "fast"
    init: InitConfig = field(default_factory=InitConfig)
    tracking: TrackingConfig = field(default_factory=TrackingConfig)
    mapping: MappingConfig = field(default_factory=MappingConfig)
    densify: DensifyConfig = field(default_factory=DensifyConfig)
    prune: PruneConfig = field(default_factory=PruneConfig)
    keyframes: KeyframeConfig = field(default_factory=KeyframeConfig)
    loop: LoopConfig = field(default_factory=LoopConfig)
    seed: int = 0

    def __post_init__(self) -> None:
        check_non_negative(self)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    def replace(self, **sections) -> "SlamConfig":
        """Copy with sections replaced, e.g. cfg.replace(tracking={"iterations": 5})."""
        out = {}
        for name, val in sections.items():
            cur = getattr(self, name)
            out[name] = dataclasses.replace(cur, **val) if isinstance(val, dict) else val
        return dataclasses.replace(self, **out)


_SECTION_TYPES = {"init": InitConfig, "tracking": TrackingConfig, "mapping": MappingConfig,
                  "densify": DensifyConfig, "prune": PruneConfig, "keyframes": KeyframeConfig,
                  "loop": LoopConfig}


# Tables of the same build TOML that belong to later stages (mapper.BuildConfig reads them).
OTHER_STAGE_SECTIONS = ("segment", "fuse")


def slam_table(data: dict) -> dict:
    """The SLAM part of a build TOML: everything but the later stages' tables (and the preset name)."""
    return {k: v for k, v in data.items() if k not in OTHER_STAGE_SECTIONS and k != "preset"}


def load_config(preset: str = "fast", override_path: str | Path | None = None) -> SlamConfig:
    """Preset `fast` or `accurate`, with an optional TOML file of overrides on top."""
    cfg = preset_config(preset)
    if override_path is not None:
        cfg = merge_table(cfg, slam_table(read_toml(override_path)), source=str(override_path))
    return cfg


def preset_config(preset: str) -> SlamConfig:
    """The SLAM settings of preset `fast` or `accurate` (mapper/slam/presets/*.toml)."""
    if preset not in PRESETS:
        raise ConfigError("preset", f"unknown {preset!r}; choose one of {', '.join(PRESETS)}")
    return merge_table(SlamConfig(preset=preset), slam_table(read_toml(PRESET_DIR / f"{preset}.toml")),
                       source=f"preset {preset}")
