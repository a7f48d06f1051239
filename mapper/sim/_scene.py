"""Scene description: rooms made of primitive parts, and their triangle meshes.

Frames: world `map` is z-up metres with the origin at the room's floor corner, so the room spans
`[0, size_x] x [0, size_y] x [0, size_z]`. An object's local frame has its origin on the floor under the
object, z up and its front facing local +y; `yaw` (radians about z) turns it into the world.

Instance ids: every object has an id >= 1; floor, walls and ceiling have instance id 0 ("none" in the contract),
so the annotation segmenter never turns the room shell into objects. Ground truth lists only the objects.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import open3d as o3d

from ..ingest import GroundTruthObject

Vec3 = tuple[float, float, float]

#: texture kinds understood by mapper.sim._texture
TEXTURES = ("plaster", "noise", "fabric", "wood", "tiles", "stripes", "plain", "leaves", "marker")


@dataclass(frozen=True)
class Material:
    """Base colour (linear RGB in [0, 1]) modulated by a procedural texture of the world hit point."""

    color: Vec3
    texture: str = "noise"
    scale: float = 1.0                 # texture feature size multiplier (1 = the kind's default size)
    color2: Vec3 | None = None         # secondary colour for two-tone textures (stripes, marker, tiles)


@dataclass(frozen=True)
class Part:
    """A unit primitive ("box", "cylinder" along local z, "sphere") scaled to `size` (full extents, metres),
    rotated by `rpy` (roll, pitch, yaw radians; R = Rz Ry Rx) and centred at `center` in the object frame."""

    shape: str
    size: Vec3
    center: Vec3
    rpy: Vec3 = (0.0, 0.0, 0.0)
    material: Material | None = None   # None: the object's material


@dataclass(frozen=True)
class SceneObject:
    """One labelled object: parts in its local frame, placed at `position` (floor point) turned by `yaw`."""

    id: int
    label: str
    parts: tuple[Part, ...]
    position: Vec3
    yaw: float
    material: Material


@dataclass(frozen=True)
class Light:
    """A point light (`position`, metres, world) or, when `position` is None, a directional light shining
    along `direction` (world). `intensity` multiplies the Lambert term; point lights fall off as
    1 / (1 + (d / falloff_m)^2)."""

    intensity: float
    position: Vec3 | None = None
    direction: Vec3 | None = None
    falloff_m: float = 3.0


@dataclass(frozen=True)
class CameraPath:
    """Hand-held loop: an ellipse around `center` (x, y) with half-axes `radii` at `height_m`.

    The heading is the loop's polar angle (looking straight out from the room centre) plus `lead_rad` towards the
    direction of travel, swinging by +- `swing_rad` once per loop so the view sweeps across the furniture;
    the camera pitches down by `pitch_rad` (see _trajectory)."""

    center: tuple[float, float]
    radii: tuple[float, float]
    height_m: float
    lead_rad: float = 0.7
    swing_rad: float = 0.5
    pitch_rad: float = -0.3
    swing_phase_rad: float = 0.0


@dataclass(frozen=True)
class Stop:
    """One place on a person's walk: stand at floor point `at` (x, y world) looking at `look` (x, y, z world),
    for `dwell_s` seconds (0 = walk on without pausing) while glancing `glance_rad` either side of it."""

    at: tuple[float, float]
    look: Vec3
    dwell_s: float = 1.0
    glance_rad: float = 0.3


@dataclass(frozen=True)
class WalkPath:
    """A person walking through the room with a hand-held camera (see _walk): through the `stops` in order,
    the camera at `eye_height_m` (bobbing with each step), `speed_m_s` between stops."""

    stops: tuple[Stop, ...]
    eye_height_m: float = 1.45
    speed_m_s: float = 0.6
    turn_rad_s: float = 0.7


@dataclass(frozen=True)
class Scene:
    """A frozen room: size (metres), shell materials, objects, lights and the camera paths.

    `room_yaw_rad` turns the room shell about the world z axis through the origin corner: the room spans
    `[0, size]` in its own frame, `world_from_room()` maps that frame into the world. Objects, lights and paths
    are given in the world frame (layouts place them in the room frame, then turn them). `walk` is the person's
    path (`--path person`); `default_path` the one `mapper simulate` uses when none is named."""

    name: str
    size: Vec3
    floor: Material
    walls: Material
    ceiling: Material
    objects: tuple[SceneObject, ...]
    lights: tuple[Light, ...]
    ambient: float
    path: CameraPath
    texture_seed: int
    wall_materials: tuple[Material, ...] = field(default=())   # optional per-wall (x=0, x=L, y=0, y=L) override
    room_yaw_rad: float = 0.0
    walk: WalkPath | None = None
    default_path: str = "loop"

    def world_from_room(self) -> np.ndarray:
        """(4, 4) float64: the room frame (origin at its floor corner, walls along its axes) in the world."""
        pose = np.eye(4)
        if self.room_yaw_rad:
            pose[:3, :3] = rotation_rpy((0.0, 0.0, self.room_yaw_rad))
        return pose

    @property
    def labels(self) -> dict[int, str]:
        """instance id -> label of every object."""
        return {o.id: o.label for o in self.objects}


# The contract's /groundtruth/objects entry is the ingest type: the simulator writes what the reader returns.
GroundTruthBox = GroundTruthObject


# ---------------------------------------------------------------------------------------------- geometry


def rotation_rpy(rpy: Vec3) -> np.ndarray:
    """(3, 3) rotation R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


@lru_cache(maxsize=None)
def _unit_primitive(shape: str) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (V, 3) float64 of a primitive spanning [-0.5, 0.5]^3 and triangles (T, 3) int64."""
    if shape == "box":
        mesh = o3d.geometry.TriangleMesh.create_box(1.0, 1.0, 1.0)
        mesh.translate((-0.5, -0.5, -0.5))
    elif shape == "cylinder":
        mesh = o3d.geometry.TriangleMesh.create_cylinder(radius=0.5, height=1.0, resolution=20, split=1)
    elif shape == "sphere":
        mesh = o3d.geometry.TriangleMesh.create_sphere(radius=0.5, resolution=10)
    else:
        raise ValueError(f"unknown primitive shape {shape!r}")
    v = np.asarray(mesh.vertices, dtype=np.float64).copy()
    t = np.asarray(mesh.triangles, dtype=np.int64).copy()
    v.setflags(write=False)
    t.setflags(write=False)
    return v, t


def part_vertices(part: Part, world_from_object: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World vertices (V, 3) float64 and triangles (T, 3) of one part."""
    v, t = _unit_primitive(part.shape)
    local = (v * np.asarray(part.size)) @ rotation_rpy(part.rpy).T + np.asarray(part.center)
    world = local @ world_from_object[:3, :3].T + world_from_object[:3, 3]
    return world, t


def world_from_object(obj: SceneObject) -> np.ndarray:
    """(4, 4) float64 pose of the object's local frame in the world."""
    pose = np.eye(4)
    pose[:3, :3] = rotation_rpy((0.0, 0.0, obj.yaw))
    pose[:3, 3] = obj.position
    return pose


@dataclass(frozen=True)
class SceneMesh:
    """Every triangle of a scene, tagged: vertices (V, 3) float32 world metres, triangles (T, 3) uint32,
    tri_instance (T,) uint16 (0 = room shell), tri_material (T,) int32 index into `materials`."""

    vertices: np.ndarray
    triangles: np.ndarray
    tri_instance: np.ndarray
    tri_material: np.ndarray
    materials: tuple[Material, ...]


def _shell_parts(scene: Scene) -> list[tuple[Part, Material]]:
    """Floor, ceiling and four walls as 0.1 m slabs whose inner faces are the room's boundary planes."""
    lx, ly, lz = scene.size
    t = 0.1
    walls = list(scene.wall_materials) or [scene.walls] * 4
    return [
        (Part("box", (lx + 2 * t, ly + 2 * t, t), (lx / 2, ly / 2, -t / 2)), scene.floor),
        (Part("box", (lx + 2 * t, ly + 2 * t, t), (lx / 2, ly / 2, lz + t / 2)), scene.ceiling),
        (Part("box", (t, ly + 2 * t, lz), (-t / 2, ly / 2, lz / 2)), walls[0]),
        (Part("box", (t, ly + 2 * t, lz), (lx + t / 2, ly / 2, lz / 2)), walls[1]),
        (Part("box", (lx, t, lz), (lx / 2, -t / 2, lz / 2)), walls[2]),
        (Part("box", (lx, t, lz), (lx / 2, ly + t / 2, lz / 2)), walls[3]),
    ]


def build_mesh(scene: Scene) -> SceneMesh:
    """Triangulate the room shell and every object part, tagging triangles with instance id and material."""
    materials: list[Material] = []
    index: dict[Material, int] = {}

    def mat_id(m: Material) -> int:
        if m not in index:
            index[m] = len(materials)
            materials.append(m)
        return index[m]

    verts, tris, inst, mats = [], [], [], []
    offset = 0

    def add(part: Part, pose: np.ndarray, instance: int, material: Material) -> None:
        nonlocal offset
        v, t = part_vertices(part, pose)
        verts.append(v)
        tris.append(t + offset)
        inst.append(np.full(len(t), instance, np.uint16))
        mats.append(np.full(len(t), mat_id(material), np.int32))
        offset += len(v)

    shell_pose = scene.world_from_room()
    for part, material in _shell_parts(scene):
        add(part, shell_pose, 0, material)
    for obj in scene.objects:
        pose = world_from_object(obj)
        for part in obj.parts:
            add(part, pose, obj.id, part.material or obj.material)
    return SceneMesh(
        vertices=np.concatenate(verts).astype(np.float32),
        triangles=np.concatenate(tris).astype(np.uint32),
        tri_instance=np.concatenate(inst),
        tri_material=np.concatenate(mats),
        materials=tuple(materials),
    )


def ground_truth_objects(scene: Scene) -> list[GroundTruthBox]:
    """Axis-aligned world box of every object (the exact bounds of its triangles), sorted by id."""
    out = []
    for obj in sorted(scene.objects, key=lambda o: o.id):
        pose = world_from_object(obj)
        pts = np.concatenate([part_vertices(p, pose)[0] for p in obj.parts])
        out.append(GroundTruthBox(obj.id, obj.label, pts.min(axis=0), pts.max(axis=0)))
    return out
