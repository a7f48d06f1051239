"""mapper: build goslam maps from ROS 2 MCAP RGB-D logs (ingest, slam, segment, fuse).

Subpackages are imported lazily so that `mapper info` does not pay for torch.
"""
from ._errors import InputError, MapperError

__all__ = ["InputError", "MapperError"]
