"""mapper: build goslam maps from ROS 2 MCAP RGB-D logs (ingest, slam, segment, fuse).

Subpackages are imported lazily so that `mapper info` does not pay for torch.
"""
import os as _os

# torch and the native rasterizer share one OpenMP runtime; its idle threads spin by default and, on a small
# machine, eat the cores the next kernel needs (fwd+bwd 36 ms -> 110-170 ms measured, bench/RESULTS.md).
# Only takes effect when set before torch loads, which `import mapper` normally precedes; a user's value wins.
_os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from ._errors import InputError, MapperError  # noqa: E402

__all__ = ["InputError", "MapperError"]
