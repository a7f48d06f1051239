"""mapper: build goslam maps from ROS 2 MCAP RGB-D logs (ingest, slam, segment, fuse).

Subpackages are imported lazily so that `mapper info` does not pay for torch.
"""
import os as _os

# torch and the native rasterizer share one OpenMP runtime; its idle threads spin by default and, on a small
# machine, eat the cores the next kernel needs (fwd+bwd 36 ms -> 110-170 ms measured, bench/RESULTS.md).
# Only takes effect when set before torch loads, which `import mapper` normally precedes; a user's value wins.
_os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from ._errors import InputError, MapperError  # noqa: E402


def load_build_config(preset: str = "fast", config_path=None):
    """The build's config tree (`BuildConfig`: slam, segment, fuse) from a preset and an optional TOML file."""
    from ._config import load_build_config as _load   # lazy: `mapper info` must not pay for torch

    return _load(preset, config_path)


__all__ = ["InputError", "MapperError", "load_build_config"]
