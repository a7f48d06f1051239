"""mapstore: the durable on-disk goslam map (see docs/ARCHITECTURE.md).

Write with `MapWriter.create(...)` (atomic, manifest last), read with `open_map(path)` (read-only, splats
memory-mapped), check with `verify(path)`.
"""
from typing import TYPE_CHECKING

from ._atomic import AtomicFile, atomic_write, write_bytes_atomic
from ._camera import (Intrinsics, backproject, invert_pose, look_at, matrix_to_quat, pose_from_quat_trans,
                      quat_to_matrix)
from ._errors import (
    CorruptMapError,
    MapInputError,
    MapstoreError,
    MapWriteError,
    NotAMapError,
    RenderUnavailableError,
    UnsupportedVersionError,
)
from ._manifest import FORMAT_VERSION, map_id
from ._migrate import migrate
from ._ply import SH_C0, LazySplats, canonical_colors, canonical_opacities
from ._reader import Map, open_map
from ._types import (ClassEntry, FramePoses, Keyframe, KeyframeQuality, MapObject, Observation, Splats,
                     keyframe_quality_summary)
from ._verify import Problem, VerifyReport, verify
from ._writer import MapWriter, TempDir, find_temp_dirs, remove_stale_temp_dirs


def render_top_down(*args, **kwargs):
    """Top-down (z-up, orthographic) picture of a map; see mapstore._render.render_top_down."""
    from ._render import render_top_down as _impl

    return _impl(*args, **kwargs)


# Foxglove (foxglove-sdk) is imported on first use only: `import mapstore` stays light for queryd workers.
_LAZY = {
    "export_mcap": "._foxglove", "write_mcap": "._foxglove", "McapWritten": "._foxglove",
    "box_entity": "._foxglove", "path_entity": "._foxglove", "scene_update": "._foxglove",
    "static_messages": "._foxglove", "FoxgloveUnavailableError": "._foxglove",
    "FoxgloveView": "._view", "MapView": "._view", "ViewOptions": "._view", "ViewServerError": "._view",
}

if TYPE_CHECKING:
    from ._foxglove import (FoxgloveUnavailableError, McapWritten, box_entity, export_mcap, path_entity,
                            scene_update, static_messages, write_mcap)
    from ._view import FoxgloveView, MapView, ViewOptions, ViewServerError


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'mapstore' has no attribute {name!r}")


__all__ = [
    "AtomicFile", "atomic_write", "write_bytes_atomic",
    "Intrinsics", "backproject", "invert_pose", "look_at", "matrix_to_quat", "pose_from_quat_trans", "quat_to_matrix",
    "MapstoreError", "MapInputError", "NotAMapError", "UnsupportedVersionError", "CorruptMapError", "MapWriteError",
    "RenderUnavailableError",
    "Splats", "LazySplats", "MapObject", "Observation", "Keyframe", "ClassEntry", "FramePoses",
    "KeyframeQuality", "keyframe_quality_summary",
    "MapWriter", "Map", "open_map", "verify", "VerifyReport", "Problem", "migrate", "render_top_down",
    "FORMAT_VERSION", "SH_C0", "canonical_colors", "canonical_opacities", *_LAZY,
    "map_id", "TempDir", "find_temp_dirs", "remove_stale_temp_dirs",
]
