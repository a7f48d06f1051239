"""3DGS-convention binary little-endian PLY for splats, written in one pass and read lazily via np.memmap.

Vertex layout (all float32 except object_id int32, little endian, no padding):
x y z nx ny nz f_dc_0 f_dc_1 f_dc_2 opacity scale_0 scale_1 scale_2 rot_0 rot_1 rot_2 rot_3 object_id
- f_dc = (rgb - 0.5) / SH_C0 (degree-0 spherical harmonics, as 3DGS viewers expect)
- opacity is the logit of the opacity in (0, 1); scale_k is the log of the scale in metres
- rot = (w, x, y, z); normals are zero
- isotropic splats are written with three equal log-scales; the header comment `goslam isotropic 1` records it.
Colours and opacities are encoded/decoded in float64 and rounded to float32, so a round trip is within 1 ulp-ish of
the input (|error| < 1e-6); `canonical_colors`/`canonical_opacities` give exactly what a read returns.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ._errors import CorruptMapError, MapInputError
from ._types import Splats

SH_C0 = 0.28209479177387814
_OPACITY_EPS = 1e-12

VERTEX_FIELDS = (
    ["x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2", "opacity",
     "scale_0", "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"]
)
VERTEX_DTYPE = np.dtype([(name, "<f4") for name in VERTEX_FIELDS] + [("object_id", "<i4")])

_PLY_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2", "int16": "i2", "ushort": "u2",
    "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4", "float": "f4", "float32": "f4",
    "double": "f8", "float64": "f8",
}
_MAX_HEADER_BYTES = 64 * 1024


def encode_colors(rgb: np.ndarray) -> np.ndarray:
    """(N, 3) RGB in [0, 1] -> (N, 3) float32 f_dc."""
    return ((np.asarray(rgb, dtype=np.float64) - 0.5) / SH_C0).astype(np.float32)


def decode_colors(f_dc: np.ndarray) -> np.ndarray:
    """(N, 3) f_dc -> (N, 3) float32 RGB."""
    return (np.asarray(f_dc, dtype=np.float64) * SH_C0 + 0.5).astype(np.float32)


def encode_opacities(opacity: np.ndarray) -> np.ndarray:
    """(N,) opacity in (0, 1) -> (N,) float32 logit (clipped away from 0 and 1 so it stays finite)."""
    o = np.clip(np.asarray(opacity, dtype=np.float64), _OPACITY_EPS, 1.0 - _OPACITY_EPS)
    return np.log(o / (1.0 - o)).astype(np.float32)


def decode_opacities(logit: np.ndarray) -> np.ndarray:
    """(N,) logit -> (N,) float32 opacity."""
    return (1.0 / (1.0 + np.exp(-np.asarray(logit, dtype=np.float64)))).astype(np.float32)


def canonical_colors(rgb: np.ndarray) -> np.ndarray:
    """The colours a write + read of `rgb` returns (exactly)."""
    return decode_colors(encode_colors(rgb))


def canonical_opacities(opacity: np.ndarray) -> np.ndarray:
    """The opacities a write + read of `opacity` returns (exactly)."""
    return decode_opacities(encode_opacities(opacity))


def splats_to_vertices(splats: Splats) -> np.ndarray:
    """Splats -> (N,) structured array with VERTEX_DTYPE."""
    n = splats.count
    v = np.zeros(n, dtype=VERTEX_DTYPE)
    means = np.asarray(splats.means, dtype=np.float32)
    v["x"], v["y"], v["z"] = means[:, 0], means[:, 1], means[:, 2]
    f_dc = encode_colors(splats.colors)
    v["f_dc_0"], v["f_dc_1"], v["f_dc_2"] = f_dc[:, 0], f_dc[:, 1], f_dc[:, 2]
    v["opacity"] = encode_opacities(splats.opacities)
    s = np.asarray(splats.log_scales, dtype=np.float32)
    if s.shape[1] == 1:
        s = np.repeat(s, 3, axis=1)
    v["scale_0"], v["scale_1"], v["scale_2"] = s[:, 0], s[:, 1], s[:, 2]
    r = np.asarray(splats.rotations, dtype=np.float32)
    v["rot_0"], v["rot_1"], v["rot_2"], v["rot_3"] = r[:, 0], r[:, 1], r[:, 2], r[:, 3]
    v["object_id"] = np.asarray(splats.object_ids).astype(np.int32)
    return v


def header_bytes(count: int, *, isotropic: bool) -> bytes:
    lines = ["ply", "format binary_little_endian 1.0", "comment goslam splats (3DGS convention)",
             f"comment goslam isotropic {int(bool(isotropic))}", f"element vertex {int(count)}"]
    for name in VERTEX_FIELDS:
        lines.append(f"property float {name}")
    lines.append("property int object_id")
    lines.append("end_header")
    return ("\n".join(lines) + "\n").encode("ascii")


def write_ply(path: str | Path, splats: Splats, *, chunk: int = 1 << 18) -> int:
    """Write `splats` to `path` (not atomically: callers write into a temp dir). Returns the file size in bytes."""
    path = Path(path)
    if not np.all(np.isfinite(np.asarray(splats.means))):
        raise MapInputError("splat means contain NaN or inf")
    with open(path, "wb") as f:
        f.write(header_bytes(splats.count, isotropic=splats.isotropic))
        for start in range(0, splats.count, chunk):
            splats_to_vertices(splats.subset(slice(start, start + chunk))).tofile(f)
    return path.stat().st_size


@dataclass(frozen=True)
class PlyHeader:
    count: int
    dtype: np.dtype      # vertex record dtype (little endian)
    data_offset: int     # byte offset of the vertex block
    isotropic: bool | None   # from the goslam comment, None when absent
    comments: tuple[str, ...]


def read_header(path: str | Path, *, name: str = "splats.ply") -> PlyHeader:
    """Parse a binary little-endian PLY header with a single `vertex` element of scalar properties."""
    path = Path(path)
    with open(path, "rb") as f:
        head = f.read(_MAX_HEADER_BYTES)
    end = head.find(b"end_header\n")
    if not head.startswith(b"ply\n") or end < 0:
        raise CorruptMapError(name, "not a PLY file (missing 'ply' magic or 'end_header')")
    data_offset = end + len(b"end_header\n")
    try:
        lines = head[:end].decode("ascii").splitlines()[1:]
    except UnicodeDecodeError:
        raise CorruptMapError(name, "PLY header is not ASCII") from None
    count = None
    fields: list[tuple[str, str]] = []
    comments: list[str] = []
    fmt = None
    in_vertex = False
    for line in lines:
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "format":
            fmt = parts[1] if len(parts) > 1 else None
        elif parts[0] == "comment":
            comments.append(line[len("comment "):])
        elif parts[0] == "element":
            if len(parts) != 3 or not parts[2].isdigit():
                raise CorruptMapError(name, f"bad PLY element line {line!r}")
            if parts[1] != "vertex" or count is not None:
                raise CorruptMapError(name, f"unexpected PLY element {parts[1]!r} (only one 'vertex' element allowed)")
            count = int(parts[2])
            in_vertex = True
        elif parts[0] == "property":
            if not in_vertex or len(parts) != 3 or parts[1] not in _PLY_TYPES:
                raise CorruptMapError(name, f"unsupported PLY property line {line!r}")
            fields.append((parts[2], "<" + _PLY_TYPES[parts[1]]))
        elif parts[0] != "obj_info":
            raise CorruptMapError(name, f"unknown PLY header line {line!r}")
    if fmt != "binary_little_endian":
        raise CorruptMapError(name, f"PLY format {fmt!r} is not binary_little_endian")
    if count is None:
        raise CorruptMapError(name, "PLY has no vertex element")
    names = [n for n, _ in fields]
    missing = [n for n in VERTEX_FIELDS + ["object_id"] if n not in names]
    if missing:
        raise CorruptMapError(name, f"PLY lacks properties {missing}")
    isotropic = None
    for c in comments:
        if c.startswith("goslam isotropic "):
            isotropic = c.split()[-1] == "1"
    try:
        dtype = np.dtype(fields)
    except (TypeError, ValueError) as e:
        raise CorruptMapError(name, f"bad PLY property list: {e}") from None
    return PlyHeader(count=count, dtype=dtype, data_offset=data_offset, isotropic=isotropic,
                     comments=tuple(comments))


def check_size(path: Path, header: PlyHeader, *, name: str = "splats.ply") -> None:
    expected = header.data_offset + header.count * header.dtype.itemsize
    actual = path.stat().st_size
    if actual != expected:
        raise CorruptMapError(name, f"PLY holds {actual} bytes but its header promises {expected} "
                                    f"({header.count} vertices of {header.dtype.itemsize} bytes)")


class LazySplats:
    """Read-only splats backed by a memory-mapped PLY vertex block; each column is decoded on first access.

    Same attributes as `Splats` (means, log_scales, rotations, colors, opacities, object_ids), plus `vertices`
    (the raw (N,) structured memmap) and `load()` -> an in-memory `Splats`.
    """

    def __init__(self, path: str | Path, *, isotropic: bool | None = None, name: str = "splats.ply") -> None:
        self.path = Path(path)
        header = read_header(self.path, name=name)
        check_size(self.path, header, name=name)
        self.header = header
        self.isotropic = header.isotropic if isotropic is None else bool(isotropic)
        if header.count == 0:
            self.vertices = np.zeros(0, dtype=header.dtype)
        else:
            self.vertices = np.memmap(self.path, dtype=header.dtype, mode="r", offset=header.data_offset,
                                      shape=(header.count,))
        self._cache: dict[str, np.ndarray] = {}

    @property
    def count(self) -> int:
        return self.header.count

    def __len__(self) -> int:
        return self.header.count

    def _cols(self, names: list[str], dtype) -> np.ndarray:
        out = np.empty((self.count, len(names)), dtype=dtype)
        for i, n in enumerate(names):
            out[:, i] = self.vertices[n]
        return out

    def _get(self, key: str) -> np.ndarray:
        if key not in self._cache:
            v = self.vertices
            if key == "means":
                a = self._cols(["x", "y", "z"], np.float32)
            elif key == "log_scales":
                a = self._cols(["scale_0"] if self.isotropic else ["scale_0", "scale_1", "scale_2"], np.float32)
            elif key == "rotations":
                a = self._cols(["rot_0", "rot_1", "rot_2", "rot_3"], np.float32)
            elif key == "colors":
                a = decode_colors(self._cols(["f_dc_0", "f_dc_1", "f_dc_2"], np.float32))
            elif key == "opacities":
                a = decode_opacities(np.asarray(v["opacity"]))
            elif key == "object_ids":
                a = np.asarray(v["object_id"]).astype(np.int32)
            else:
                raise KeyError(key)
            a.setflags(write=False)
            self._cache[key] = a
        return self._cache[key]

    means = property(lambda self: self._get("means"))
    log_scales = property(lambda self: self._get("log_scales"))
    rotations = property(lambda self: self._get("rotations"))
    colors = property(lambda self: self._get("colors"))
    opacities = property(lambda self: self._get("opacities"))
    object_ids = property(lambda self: self._get("object_ids"))

    def load(self) -> Splats:
        """All columns decoded into an in-memory `Splats`."""
        return Splats(means=self.means, log_scales=self.log_scales, rotations=self.rotations, colors=self.colors,
                      opacities=self.opacities, object_ids=self.object_ids)

    def subset(self, idx) -> Splats:
        """Decoded splats at `idx`, reading only those records from disk."""
        v = np.asarray(self.vertices[idx])
        s = np.stack([v["scale_0"]] if self.isotropic else [v["scale_0"], v["scale_1"], v["scale_2"]], axis=1)
        return Splats(
            means=np.stack([v["x"], v["y"], v["z"]], axis=1).astype(np.float32),
            log_scales=s.astype(np.float32),
            rotations=np.stack([v["rot_0"], v["rot_1"], v["rot_2"], v["rot_3"]], axis=1).astype(np.float32),
            colors=decode_colors(np.stack([v["f_dc_0"], v["f_dc_1"], v["f_dc_2"]], axis=1)),
            opacities=decode_opacities(v["opacity"]),
            object_ids=v["object_id"].astype(np.int32),
        )


# -- export layouts (`mapstore export --ply`) ----------------------------------------------------------------------
# The INRIA 3DGS loader (and gsplat-based viewers) look properties up by name and assert that exactly
# 3 * (max_sh_degree + 1) ** 2 - 3 `f_rest_*` fields exist (45 for its default degree 3), so a degree-0 file fails
# there. Degree 3 writes the 62 INRIA fields in INRIA's order, the view-dependent terms zero (the map has none).
EXPORT_AXES = ("z-up", "opencv")
EXPORT_SH_DEGREES = (0, 3)

# world z-up (the map's frame) -> OpenCV / COLMAP convention (y down, z forward): x' = x, y' = -z, z' = y,
# a rotation of +90 degrees about x, so world "up" becomes -y as viewers built on COLMAP scenes expect.
OPENCV_FROM_ZUP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
_Q_OPENCV_FROM_ZUP = np.array([np.sqrt(0.5), np.sqrt(0.5), 0.0, 0.0])   # (w, x, y, z) of OPENCV_FROM_ZUP


def export_fields(sh_degree: int) -> list[str]:
    """The float32 vertex properties of an export of SH degree 0 or 3 (object_id, int32, follows them)."""
    if sh_degree not in EXPORT_SH_DEGREES:
        raise MapInputError(f"--sh-degree must be one of {list(EXPORT_SH_DEGREES)}, got {sh_degree}")
    if sh_degree == 0:
        return list(VERTEX_FIELDS)
    n_rest = 3 * (sh_degree + 1) ** 2 - 3
    return (["x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2"]
            + [f"f_rest_{i}" for i in range(n_rest)]
            + ["opacity", "scale_0", "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"])


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a * b of (4,) and (N, 4) quaternions (w, x, y, z), float64."""
    aw, ax, ay, az = a
    bw, bx, by, bz = np.moveaxis(np.asarray(b, dtype=np.float64), -1, 0)
    return np.stack([aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw], axis=-1)


def export_vertices(splats: Splats, *, sh_degree: int = 0, axes: str = "z-up") -> np.ndarray:
    """Splats -> (N,) structured little-endian records of `export_fields(sh_degree)` + object_id.

    axes="opencv" turns means and rotations by OPENCV_FROM_ZUP (scales, colours and opacities do not change:
    the degree-0 term is the same from every direction).
    """
    return _export_records(splats_to_vertices(splats), sh_degree=sh_degree, axes=axes)


def _export_records(base: np.ndarray, *, sh_degree: int, axes: str) -> np.ndarray:
    """Stored records (the VERTEX_FIELDS + object_id of a map's PLY) -> export records; see export_vertices."""
    if axes not in EXPORT_AXES:
        raise MapInputError(f"--axes must be one of {list(EXPORT_AXES)}, got {axes!r}")
    names = export_fields(sh_degree)
    out = np.zeros(len(base), dtype=np.dtype([(n, "<f4") for n in names] + [("object_id", "<i4")]))
    for n in VERTEX_FIELDS + ["object_id"]:
        out[n] = base[n]
    if axes == "opencv" and len(out):
        xyz = np.stack([base["x"], base["y"], base["z"]], axis=1).astype(np.float64) @ OPENCV_FROM_ZUP.T
        out["x"], out["y"], out["z"] = xyz[:, 0], xyz[:, 1], xyz[:, 2]
        q = _quat_mul(_Q_OPENCV_FROM_ZUP, np.stack([base[f"rot_{i}"] for i in range(4)], axis=1))
        for i in range(4):
            out[f"rot_{i}"] = q[:, i]
    return out


def export_header_bytes(count: int, *, isotropic: bool, sh_degree: int, axes: str) -> bytes:
    lines = ["ply", "format binary_little_endian 1.0", "comment goslam splats (3DGS convention)",
             f"comment goslam isotropic {int(bool(isotropic))}", f"comment goslam sh_degree {int(sh_degree)}",
             f"comment goslam axes {axes}", f"element vertex {int(count)}"]
    lines += [f"property float {name}" for name in export_fields(sh_degree)]
    lines += ["property int object_id", "end_header"]
    return ("\n".join(lines) + "\n").encode("ascii")


def write_export(f, splats, *, sh_degree: int, axes: str, chunk: int = 1 << 17) -> None:
    """Write an export PLY of `splats` (Splats or LazySplats) to the open binary file `f`, chunk by chunk."""
    n = len(splats)
    f.write(export_header_bytes(n, isotropic=bool(splats.isotropic), sh_degree=sh_degree, axes=axes))
    stored = getattr(splats, "vertices", None)   # a map's own records: copied bit for bit, not re-encoded
    for start in range(0, n, chunk):
        sl = slice(start, min(n, start + chunk))
        base = np.asarray(stored[sl]) if stored is not None else splats_to_vertices(splats.subset(sl))
        _export_records(base, sh_degree=sh_degree, axes=axes).tofile(f)
