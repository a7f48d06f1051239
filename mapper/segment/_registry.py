"""The segmenter registry: the one place a backend says its name, its config, its model files and its factory.

A backend module ends with

    BACKEND = register_segmenter(SegmenterBackend(
        name="detect", config_type=DetectConfig, factory=_make, path_keys=("model", "sam_encoder", "sam_decoder")))

and `mapper/segment/__init__.py` imports that module. Everything else reads the registry:
`make_segmenter(name, table)`, the CLIs' `--segmenter` choices (`segmenter_names()`), the `[segment]` key check
(the union of the registered configs' fields), and the model paths a map records (`path_keys`).

The `[segment]` TOML table (the build's; a map stores it as `segmenter_config`):

    [segment]                    # keys here apply to whichever backend is chosen ...
    segmenter = "detect"         # (read by the build itself, like `embedder`)
    min_pixels = 20
    [segment.detect]             # ... and the chosen backend's own table overrides them
    model = "models/yolox_nano.onnx"   # a path key: relative paths are against base_dir (the config file's folder)

A config field holding a frozen dataclass (GroundedConfig.vlm) is a sub-table, read from `[segment.<field>]` and then
from `[segment.<backend>.<field>]`. Config dataclasses are frozen, every field has a default, lists are tuples.
"""
from __future__ import annotations

import dataclasses
import os
import typing
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._model_errors import ModelConfigError
from ._types import Segmenter

# Keys of the [segment] table that the build reads itself (which backend, which embedder, the stored keyframe
# images: mapper._config.KeyframeImagesConfig); not backend options.
PASS_THROUGH_KEYS = ("segmenter", "embedder", "keyframe_width_px", "keyframe_jpeg_quality")


@dataclass(frozen=True)
class SegmenterBackend:
    """name: the `--segmenter` value and the `[segment.NAME]` table; config_type: its frozen config dataclass;
    factory(config, *, embedder, device, base_dir) -> Segmenter (opens and checks its model files);
    path_keys: config fields that name model files; needs_instances: it reads the simulator's instance masks."""

    name: str
    config_type: type
    factory: Callable[..., Segmenter]
    path_keys: tuple[str, ...] = ()
    needs_instances: bool = False
    summary: str = ""


_BACKENDS: dict[str, SegmenterBackend] = {}


def register_segmenter(backend: SegmenterBackend) -> SegmenterBackend:
    """Add a backend (once per name); returns it so a module can keep it as BACKEND."""
    if not dataclasses.is_dataclass(backend.config_type):
        raise TypeError(f"segmenter {backend.name!r}: config_type must be a dataclass")
    fields = {f.name for f in dataclasses.fields(backend.config_type)}
    missing = [k for k in backend.path_keys if k not in fields]
    if missing:
        raise TypeError(f"segmenter {backend.name!r}: path keys {missing} are not fields of "
                        f"{backend.config_type.__name__}")
    old = _BACKENDS.get(backend.name)
    if old is not None and old != backend:
        raise ValueError(f"segmenter {backend.name!r} is registered twice")
    _BACKENDS[backend.name] = backend
    return backend


def segmenter_names() -> tuple[str, ...]:
    """The registered backend names, in registration order (the CLIs' --segmenter choices)."""
    return tuple(_BACKENDS)


def segmenter_backend(name: str) -> SegmenterBackend:
    try:
        return _BACKENDS[name]
    except KeyError:
        raise ModelConfigError("segmenter", f"unknown segmenter {name!r}; expected one of "
                               f"{list(_BACKENDS)}") from None


# -- the [segment] table -> a backend's frozen config -----------------------------------------------------------

def _hints(cls) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def _is_config(t: Any) -> bool:
    return isinstance(t, type) and dataclasses.is_dataclass(t)


def _nested_fields(cls) -> dict[str, type]:
    return {k: t for k, t in _hints(cls).items() if _is_config(t)}


def build_config(cls, section: str, values: Mapping[str, Any]):
    """A frozen `cls` from a TOML table through the project's one config loader (`schemas.config.merge_table`); an
    unknown key or a wrongly typed value is a ModelConfigError naming `[section] key`."""
    from schemas.config import ConfigError, merge_table

    try:
        return merge_table(cls(), dict(values), source="", table_name=section)
    except ConfigError as exc:
        raise ModelConfigError(exc.where.removeprefix(": "), exc.problem) from None


def _all_option_keys() -> set[str]:
    return {f.name for b in _BACKENDS.values() for f in dataclasses.fields(b.config_type)}


def parse_segment_config(name: str, table: Mapping[str, Any] | None):
    """The [segment] table -> `name`'s frozen config: shared top-level keys, then [segment.NAME] over them.

    A top-level key no registered backend knows is an error (a typo must not be silently ignored); keys that belong
    to other backends are skipped."""
    backend = segmenter_backend(name)
    cls = backend.config_type
    table = dict(table or {})
    own_fields = {f.name for f in dataclasses.fields(cls)}
    nested = _nested_fields(cls)
    sub_tables = {n for b in _BACKENDS.values() for n in _nested_fields(b.config_type)}
    known = _all_option_keys()
    merged: dict[str, Any] = {}
    for k, v in table.items():
        if k in _BACKENDS or k in PASS_THROUGH_KEYS:
            continue
        if k in sub_tables:
            if k in nested:
                if not isinstance(v, Mapping):
                    raise ModelConfigError(f"[segment] {k}", "expected a table")
                build_config(nested[k], f"segment.{k}", v)      # a bad key is named in the table it is in
                merged[k] = dict(v)
            continue
        if k not in known:
            raise ModelConfigError("[segment]", f"unknown key {k!r}; known: {sorted(known)} and the tables "
                                   f"{sorted(set(_BACKENDS) | sub_tables)}")
        if k in own_fields:
            merged[k] = v
    own = table.get(name) or {}
    if not isinstance(own, Mapping):
        raise ModelConfigError(f"[segment] {name}", "expected a table")
    for k, v in own.items():
        if k in nested and isinstance(v, Mapping) and isinstance(merged.get(k), Mapping):
            merged[k] = {**merged[k], **v}
        else:
            merged[k] = v
    return build_config(cls, f"segment.{name}", merged)


def make_segmenter(name: str, config: Mapping[str, Any] | Any | None = None, *, embedder=None, device: str = "cpu",
                   base_dir: str | Path | None = None) -> Segmenter:
    """The registered backend `name`, built from the [segment] table (a mapping, see module doc) or from its own
    typed config. embedder: matches prompts to labels (annotations, detect). Model files are opened and their
    signatures checked here, so a bad file fails before a build starts; relative model paths are against base_dir.
    Call `.check()` on the result to reach external services (the VLM tagger) too."""
    backend = segmenter_backend(name)
    if isinstance(config, backend.config_type):
        cfg = config
    elif config is None or isinstance(config, Mapping):
        cfg = parse_segment_config(name, config)
    else:                                            # another backend's typed config: only the defaults apply
        cfg = backend.config_type()
    return backend.factory(cfg, embedder=embedder, device=device, base_dir=Path(base_dir) if base_dir else None)


# -- model paths ---------------------------------------------------------------------------------------------------

def model_path(value: str | None, key: str, *, backend: str, base_dir: Path | None, why: str) -> Path:
    """A configured model path made usable: `~` expanded, relative ones against base_dir. Not set: an error naming
    `[segment.backend] key` and `why` it is needed."""
    if not value:
        raise ModelConfigError(f"[segment.{backend}] {key}", f"not set; {why} (see docs/MODELS.md)")
    p = Path(value).expanduser()
    return p if p.is_absolute() or base_dir is None else Path(base_dir) / p


def _path_places(name: str, table: Mapping[str, Any]):
    """(sub-table or None, key) for every path key of backend `name` present in the [segment] table."""
    keys = segmenter_backend(name).path_keys
    for k in keys:
        if isinstance(table.get(k), str):
            yield None, k
    own = table.get(name)
    if isinstance(own, Mapping):
        for k in keys:
            if isinstance(own.get(k), str):
                yield name, k


def record_model_paths(name: str, table: Mapping[str, Any] | None, *, base_dir: Path | None,
                       map_dir: Path | None) -> dict:
    """The [segment] table as a map records it: `name`'s model paths resolved against base_dir (the config file's
    folder), then written relative to map_dir when the model lies beside the map (under the map folder's parent,
    so moving both together keeps them valid), absolute otherwise. queryd resolves them against the map folder."""
    out = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in dict(table or {}).items()}
    if name not in _BACKENDS:
        return out
    for sub, key in list(_path_places(name, out)):
        holder = out if sub is None else out[sub]
        p = Path(holder[key]).expanduser()
        if not p.is_absolute():
            p = (Path(base_dir) if base_dir else Path.cwd()) / p
        p = Path(os.path.abspath(p))
        if map_dir is not None:
            root = Path(os.path.abspath(map_dir))
            rel = Path(os.path.relpath(p, root))
            if rel.parts[:1] != ("..",) or rel.parts[1:2] != ("..",):
                holder[key] = rel.as_posix()
                continue
        holder[key] = str(p)
    return out
