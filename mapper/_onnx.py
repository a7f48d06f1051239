"""Open an ONNX model with onnxruntime and check its signature before any work starts.

Shared by every ONNX backend (CLIP text encoder, Grounding DINO, SAM): a missing file, a file that is not an ONNX
model, or a model whose input/output names or ranks differ from what the backend feeds and reads is an input error
naming the file and the expected versus found names, raised at load time, never half-way through a build.
"""
from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ._model_errors import ModelConfigError, ModelFileError, ModelSignatureError

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class TensorSpec:
    """One tensor a backend feeds or reads: the accepted names (first = canonical), rank, and whether it must exist."""

    names: tuple[str, ...]
    rank: int | None = None
    required: bool = True


@dataclass(frozen=True)
class OnnxModel:
    """An open session plus the resolved names: `inputs[role]` / `outputs[role]` is the model's name for that role
    (roles that are optional and absent are missing from the dicts)."""

    path: Path
    session: Any                      # onnxruntime.InferenceSession
    inputs: dict[str, str]
    outputs: dict[str, str]
    input_shapes: dict[str, tuple]    # by model name; ints for fixed dims, str/None for dynamic ones
    input_dtypes: dict[str, Any]      # by model name; the numpy dtype the model declares

    def fixed_dims(self, role: str) -> tuple[int | None, ...]:
        """The shape of input `role` with dynamic dims as None."""
        shape = self.input_shapes[self.inputs[role]]
        return tuple(d if isinstance(d, int) and d > 0 else None for d in shape)

    def run(self, feeds: Mapping[str, Any], roles: tuple[str, ...]) -> list[Any]:
        """Run with feeds keyed by role (roles the model lacks are dropped) and return the outputs for `roles`."""
        # Cast to the declared types: exports differ (bool vs int64 masks, float vs int64 labels) for the same role.
        named = {}
        for r, v in feeds.items():
            if r in self.inputs:
                name = self.inputs[r]
                named[name] = np.ascontiguousarray(np.asarray(v).astype(self.input_dtypes[name], copy=False))
        return self.session.run([self.outputs[r] for r in roles], named)


def providers_for(device: str) -> list[str]:
    """onnxruntime execution providers for `device` ("cpu" or "cuda"); CUDA falls back to CPU with a warning."""
    import onnxruntime as ort

    if device == "cpu":
        return ["CPUExecutionProvider"]
    if device.startswith("cuda"):
        available = ort.get_available_providers()
        if "CUDAExecutionProvider" in available:
            return ["CUDAExecutionProvider", "CPUExecutionProvider"]
        log.warning("device=%s asked for, but onnxruntime has no CUDAExecutionProvider (install onnxruntime-gpu); "
                    "the ONNX models run on the CPU", device)
        return ["CPUExecutionProvider"]
    raise ModelConfigError("device", f"unknown device {device!r}; expected 'cpu' or 'cuda'")


def _describe(args) -> list[str]:
    return [f"{a.name}{list(a.shape) if a.shape is not None else ''}" for a in args]


def open_onnx(path: str | Path, *, role: str, device: str = "cpu", inputs: Mapping[str, TensorSpec],
              outputs: Mapping[str, TensorSpec]) -> OnnxModel:
    """Load `path` and resolve/validate its signature against `inputs` / `outputs` (role -> spec).

    Raises ModelFileError (missing / unreadable file) or ModelSignatureError (names or ranks differ, or the model has a
    required input this backend does not know how to feed).
    """
    import onnxruntime as ort

    path = Path(path).expanduser()
    if not path.is_file():
        raise ModelFileError(role, path, "no such file" if not path.exists() else "not a regular file")
    try:
        opts = ort.SessionOptions()
        opts.log_severity_level = 3          # onnxruntime's warnings about unused initializers are noise here
        session = ort.InferenceSession(str(path), sess_options=opts, providers=providers_for(device))
    except ModelConfigError:
        raise
    except Exception as exc:  # onnxruntime raises its own exception types (InvalidProtobuf, Fail, ...)
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ModelFileError(role, path, f"not a loadable ONNX model ({first[:300]})") from exc

    model_inputs = session.get_inputs()
    model_outputs = session.get_outputs()
    resolved_in = _resolve(role, path, "inputs", inputs, model_inputs)
    resolved_out = _resolve(role, path, "outputs", outputs, model_outputs)
    # A model input nobody feeds would make every run fail: report it now with the full picture.
    known = set(resolved_in.values())
    unfed = [a.name for a in model_inputs if a.name not in known]
    if unfed:
        raise ModelSignatureError(role, path, kind="inputs", expected=_expected(inputs), found=_describe(model_inputs),
                                  detail=f"this backend cannot feed {unfed}")
    shapes = {a.name: tuple(a.shape) if a.shape is not None else () for a in model_inputs}
    dtypes = {a.name: _ONNX_TYPES.get(a.type, np.float32) for a in model_inputs}
    return OnnxModel(path=path, session=session, inputs=resolved_in, outputs=resolved_out, input_shapes=shapes,
                     input_dtypes=dtypes)


_ONNX_TYPES = {"tensor(float)": np.float32, "tensor(float16)": np.float16, "tensor(double)": np.float64,
               "tensor(int64)": np.int64, "tensor(int32)": np.int32, "tensor(bool)": np.bool_,
               "tensor(uint8)": np.uint8, "tensor(int8)": np.int8}


def _expected(specs: Mapping[str, TensorSpec]) -> list[str]:
    out = []
    for spec in specs.values():
        name = " | ".join(spec.names)
        rank = f" (rank {spec.rank})" if spec.rank is not None else ""
        out.append(f"{name}{rank}{'' if spec.required else ' [optional]'}")
    return out


def _resolve(role: str, path: Path, kind: str, specs: Mapping[str, TensorSpec], args) -> dict[str, str]:
    by_name = {a.name: a for a in args}
    resolved: dict[str, str] = {}
    problems: list[str] = []
    for key, spec in specs.items():
        name = next((n for n in spec.names if n in by_name), None)
        if name is None:
            if spec.required:
                problems.append(f"missing {' | '.join(spec.names)}")
            continue
        shape = by_name[name].shape
        if spec.rank is not None and shape is not None and len(shape) != spec.rank:
            problems.append(f"{name} has rank {len(shape)}, expected {spec.rank}")
            continue
        resolved[key] = name
    if problems:
        raise ModelSignatureError(role, path, kind=kind, expected=_expected(specs), found=_describe(args),
                                  detail="; ".join(problems))
    return resolved
