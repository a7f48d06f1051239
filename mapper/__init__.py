"""mapper: build goslam maps from ROS 2 MCAP RGB-D logs (ingest, slam, segment, fuse).

Subpackages are imported lazily so that `mapper info` does not pay for torch.
"""
import os as _os
import sys as _sys
import warnings as _warnings

# torch and the native rasterizer share one OpenMP runtime; its idle threads spin by default and, on a small
# machine, eat the cores the next kernel needs (fwd+bwd 36 ms -> 110-170 ms measured, bench/RESULTS.md).
# Only takes effect when set before torch loads, which `import mapper` normally precedes; a user's value wins.
if "torch" in _sys.modules and "OMP_WAIT_POLICY" not in _os.environ:
    # Too late to take effect: say so rather than let a script run at a third of its speed (a `fast` build measured
    # 0.92 instead of 0.31 s/frame, at three times the CPU).
    _warnings.warn("torch was imported before mapper, so its OpenMP threads spin while idle and slow the build "
                   "down about 3x on small machines: import mapper first, or set OMP_WAIT_POLICY=PASSIVE in the "
                   "environment", RuntimeWarning, stacklevel=2)
_os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")


def _keep_freed_memory() -> bool:
    """glibc: keep freed blocks up to 32 MiB in the heap instead of unmapping / trimming them back to the OS.

    A mapping step allocates and frees the same few-MB buffers every step (torch temporaries, the kernels' tile
    lists); by default glibc returns them and the next step page-faults them in again. At 320x240 (82k Gaussians)
    that was ~1300 faults per SSIM call and 84 -> 70 CPU ms per mapping step (bench/RESULTS.md bench_map_step).
    The price is that the process keeps up to its peak heap. A user's MALLOC_MMAP_THRESHOLD_ /
    MALLOC_TRIM_THRESHOLD_ wins; other C libraries are left alone. Returns whether the policy was set.
    """
    if any(k in _os.environ for k in ("MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_", "GLIBC_TUNABLES")):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL(None)
        mallopt = libc.mallopt
    except (OSError, AttributeError):   # not glibc (musl, macOS, Windows)
        return False
    m_trim_threshold, m_mmap_threshold = -1, -3
    return bool(mallopt(m_mmap_threshold, 32 << 20)) and bool(mallopt(m_trim_threshold, 256 << 20))


_MALLOC_KEEPS_FREED = _keep_freed_memory()

from ._errors import InputError, MapperError  # noqa: E402


def load_build_config(preset: str = "fast", config_path=None):
    """The build's config tree (`BuildConfig`: slam, segment, fuse) from a preset and an optional TOML file."""
    from ._config import load_build_config as _load   # lazy: `mapper info` must not pay for torch

    return _load(preset, config_path)


__all__ = ["InputError", "MapperError", "load_build_config"]
