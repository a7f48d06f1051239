"""The three rooms, modelled on the Replica scenes Go-SLAM evaluates on (office, living room, bedroom).

Room coordinates: origin at a floor corner, x east, y north, z up (metres). A wall-standing object faces into the
room: yaw 0 against the south wall (y = 0), pi against the north wall, -pi/2 against the west wall (x = 0),
+pi/2 against the east wall.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from . import _furniture as F
from ._errors import UnknownSceneError
from ._scene import CameraPath, Light, Material, Scene, SceneObject, Stop, WalkPath

P = math.pi
SCENES: tuple[str, ...] = ("office", "living", "bedroom")
#: the cluttered real-scale rooms of mapper.sim._clutter (issue 19); `apartment` is held back from tuning
CLUTTERED_SCENES: tuple[str, ...] = ("kitchen", "openoffice", "apartment")
ALL_SCENES: tuple[str, ...] = SCENES + CLUTTERED_SCENES


def _fabric(rgb) -> Material:
    return Material(tuple(rgb), "fabric")


def _objects(specs) -> tuple[SceneObject, ...]:
    return tuple(SceneObject(i + 1, label, tuple(parts), tuple(float(v) for v in pos), float(yaw), mat)
                 for i, (label, parts, pos, yaw, mat) in enumerate(specs))


def _lights(lx, ly, lz) -> tuple[Light, ...]:
    return (Light(0.75, position=(lx * 0.5, ly * 0.5, lz - 0.15), falloff_m=3.5),
            Light(0.35, direction=(-0.45, 0.3, -0.84)))


def _walk(*stops) -> WalkPath:
    """A person's walk (`--path person`; these rooms' default stays the loop) through (at, look) stops."""
    return WalkPath(tuple(Stop(at, look, 0.4, 0.12) for at, look in stops), eye_height_m=1.5)


def _office(rng) -> Scene:
    lx, ly, lz = 6.0, 5.0, 2.7
    blue = _fabric((0.15, 0.25, 0.55))
    specs = [
        ("desk", F.desk(1.7, 0.75, m=F.LIGHT_WOOD), (2.25, 4.57, 0), P, F.LIGHT_WOOD),
        ("desktop monitor", F.monitor(), (2.2, 4.7, 0.75), P, F.BLACK),
        ("office chair", F.office_chair(m=blue), (2.2, 3.85, 0), P + 0.25, blue),
        ("office chair", F.office_chair(m=blue), (5.15, 1.4, 0), -0.1, blue),
        ("whiteboard", F.whiteboard(), (0.0, 2.5, 0), -P / 2, F.WHITE),
        ("bookshelf", F.bookshelf(rng, w=1.0), (1.05, 0.18, 0), 0.0, F.WOOD),
        ("backpack", F.backpack(m=_fabric((0.75, 0.12, 0.10)), trim=_fabric((0.2, 0.2, 0.22))),
         (3.45, 4.65, 0), P + 0.3, _fabric((0.75, 0.12, 0.10))),
        ("water bottle", F.water_bottle(m=Material((0.1, 0.55, 0.85), "plain")), (3.1, 4.55, 0.75), 0.0,
         Material((0.1, 0.55, 0.85), "plain")),
        ("tablet", F.tablet(), (2.85, 4.4, 0.75), P - 0.3, F.BLACK),
        ("plant", F.plant(rng, height=1.3), (5.55, 4.55, 0), 0.0, F.GREEN_LEAVES),
        ("lamp", F.floor_lamp(shade_m=_fabric((0.92, 0.85, 0.65))), (0.35, 4.6, 0), 0.0, F.METAL),
        ("table", F.table(1.3, 0.85, 0.74, m=F.WOOD), (5.2, 2.6, 0), P / 2, F.WOOD),
        ("trash bin", F.trash_bin(m=Material((0.3, 0.5, 0.3), "noise")), (4.0, 4.7, 0), 0.0,
         Material((0.3, 0.5, 0.3), "noise")),
        ("cabinet", F.cabinet(0.5, 0.6, 0.72, drawers=3, m=Material((0.55, 0.57, 0.6), "noise", 0.5)),
         (4.3, 0.32, 0), 0.0, Material((0.55, 0.57, 0.6), "noise", 0.5)),
        ("printer", F.printer(m=Material((0.85, 0.85, 0.82), "noise", 0.5)), (4.3, 0.32, 0.72), 0.0,
         Material((0.85, 0.85, 0.82), "noise", 0.5)),
    ]
    return Scene(
        name="office", size=(lx, ly, lz),
        floor=Material((0.45, 0.47, 0.5), "tiles", scale=1.0, color2=(0.32, 0.34, 0.38)),
        walls=Material((0.86, 0.84, 0.78), "plaster"),
        ceiling=Material((0.92, 0.92, 0.92), "plaster", scale=2.0),
        wall_materials=(Material((0.86, 0.84, 0.78), "plaster"), Material((0.55, 0.68, 0.78), "plaster"),
                        Material((0.86, 0.84, 0.78), "plaster"), Material((0.80, 0.72, 0.60), "plaster")),
        objects=_objects(specs), lights=_lights(lx, ly, lz), ambient=0.35,
        path=CameraPath(center=(3.0, 2.5), radii=(1.25, 0.85), height_m=1.35),
        texture_seed=0,
        walk=_walk(((3.0, 2.5), (2.3, 4.5, 0.8)), ((1.6, 2.6), (0.0, 2.5, 1.4)), ((1.6, 1.6), (1.05, 0.2, 1.0)),
                   ((3.9, 1.6), (4.3, 0.3, 0.85)), ((4.2, 2.6), (5.2, 2.6, 0.75))),
    )


def _living(rng) -> Scene:
    lx, ly, lz = 7.0, 5.5, 2.8
    grey = _fabric((0.45, 0.47, 0.52))
    sofa_cushion = _fabric((0.55, 0.57, 0.62))
    specs = [
        ("sofa", F.sofa(2.2, 0.9, m=grey, cushion_m=sofa_cushion), (3.5, 0.47, 0), 0.0, grey),
        ("cushion", F.cushion(m=_fabric((0.85, 0.55, 0.15))), (2.95, 0.42, 0.47), 0.0, _fabric((0.85, 0.55, 0.15))),
        ("cushion", F.cushion(m=_fabric((0.2, 0.55, 0.55))), (4.05, 0.42, 0.47), 0.0, _fabric((0.2, 0.55, 0.55))),
        ("coffee table", F.table(1.1, 0.6, 0.45, m=F.DARK_WOOD), (3.5, 1.25, 0), 0.0, F.DARK_WOOD),
        ("tv stand", F.cabinet(1.6, 0.42, 0.5, drawers=1, m=F.WOOD), (3.5, 5.27, 0), P, F.WOOD),
        ("tv", F.tv(), (3.5, 5.3, 0.5), P, F.BLACK),
        ("guitar", F.guitar(m=Material((0.80, 0.50, 0.20), "wood", 0.6)), (6.88, 3.9, 0), P / 2,
         Material((0.80, 0.50, 0.20), "wood", 0.6)),
        ("lamp", F.floor_lamp(shade_m=_fabric((0.95, 0.9, 0.75))), (0.4, 5.1, 0), 0.0, F.METAL),
        ("plant", F.plant(rng, height=1.4, pot_r=0.2), (6.55, 0.45, 0), 0.0, F.GREEN_LEAVES),
        ("bookshelf", F.bookshelf(rng, w=1.2, h=1.8), (0.18, 2.3, 0), -P / 2, F.DARK_WOOD),
        ("armchair", F.armchair(m=_fabric((0.55, 0.25, 0.2))), (0.95, 0.85, 0), -P / 4, _fabric((0.55, 0.25, 0.2))),
        ("side table", F.round_table(0.24, 0.55, m=F.LIGHT_WOOD), (5.05, 0.45, 0), 0.0, F.LIGHT_WOOD),
        ("vase", F.vase(m=Material((0.2, 0.35, 0.7), "noise", 0.5)), (4.45, 5.25, 0.5), 0.0,
         Material((0.2, 0.35, 0.7), "noise", 0.5)),
        ("picture", F.picture(w=1.0, h=0.7, art=Material((0.8, 0.5, 0.3), "stripes", 1.5, (0.2, 0.4, 0.7))),
         (7.0, 1.9, 0), P / 2, F.DARK_WOOD),
    ]
    return Scene(
        name="living", size=(lx, ly, lz),
        floor=Material((0.60, 0.44, 0.28), "wood", scale=2.0),
        walls=Material((0.88, 0.86, 0.80), "plaster"),
        ceiling=Material((0.93, 0.93, 0.93), "plaster", scale=2.0),
        wall_materials=(Material((0.72, 0.78, 0.70), "plaster"), Material((0.88, 0.86, 0.80), "plaster"),
                        Material((0.88, 0.80, 0.74), "plaster"), Material((0.88, 0.86, 0.80), "plaster")),
        objects=_objects(specs), lights=_lights(lx, ly, lz), ambient=0.35,
        path=CameraPath(center=(3.5, 3.0), radii=(1.3, 0.85), height_m=1.25),
        texture_seed=0,
        walk=_walk(((3.5, 3.0), (3.5, 5.3, 0.8)), ((2.0, 3.0), (0.2, 2.3, 1.0)), ((2.5, 2.1), (3.5, 1.0, 0.4)),
                   ((4.1, 2.1), (6.0, 0.6, 0.6)), ((4.7, 2.9), (6.88, 3.9, 0.7))),
    )


def _bedroom(rng) -> Scene:
    lx, ly, lz = 5.5, 4.5, 2.6
    specs = [
        ("bed", F.bed(m=F.WOOD, sheet_m=_fabric((0.92, 0.92, 0.95)), blanket_m=_fabric((0.25, 0.35, 0.6))),
         (1.115, 2.25, 0), -P / 2, F.WOOD),
        ("pillow", F.pillow(m=_fabric((0.95, 0.93, 0.88))), (0.35, 1.88, 0.5), P / 2, _fabric((0.95, 0.93, 0.88))),
        ("pillow", F.pillow(m=_fabric((0.85, 0.8, 0.9))), (0.35, 2.62, 0.5), P / 2, _fabric((0.85, 0.8, 0.9))),
        ("nightstand", F.cabinet(0.45, 0.4, 0.55, drawers=2, m=F.LIGHT_WOOD), (0.24, 0.95, 0), -P / 2, F.LIGHT_WOOD),
        ("nightstand", F.cabinet(0.45, 0.4, 0.55, drawers=2, m=F.LIGHT_WOOD), (0.24, 3.55, 0), -P / 2, F.LIGHT_WOOD),
        ("lamp", F.table_lamp(shade_m=_fabric((0.95, 0.85, 0.6))), (0.24, 3.55, 0.55), 0.0, F.METAL),
        ("wardrobe", F.wardrobe(m=Material((0.82, 0.80, 0.76), "wood", 0.5)), (5.2, 3.55, 0), P / 2,
         Material((0.82, 0.80, 0.76), "wood", 0.5)),
        ("desk", F.desk(1.2, 0.6, m=F.WOOD), (3.6, 0.32, 0), 0.0, F.WOOD),
        ("chair", F.chair(m=F.DARK_WOOD), (3.55, 0.95, 0), P + 0.2, F.DARK_WOOD),
        ("backpack", F.backpack(m=_fabric((0.15, 0.3, 0.6)), trim=_fabric((0.9, 0.7, 0.1))),
         (4.6, 0.3, 0), 0.2, _fabric((0.15, 0.3, 0.6))),
        ("sports bag", F.sports_bag(m=_fabric((0.1, 0.12, 0.15)), trim=_fabric((0.85, 0.2, 0.2))),
         (4.6, 1.75, 0), P / 2 + 0.15, _fabric((0.1, 0.12, 0.15))),
        ("water bottle", F.water_bottle(m=Material((0.85, 0.3, 0.6), "plain")), (3.15, 0.3, 0.75), 0.0,
         Material((0.85, 0.3, 0.6), "plain")),
        ("laptop", F.laptop(m=Material((0.7, 0.7, 0.72), "plain")), (3.75, 0.35, 0.75), 0.0,
         Material((0.7, 0.7, 0.72), "plain")),
        ("plant", F.plant(rng, height=1.0, pot_r=0.15, pot_h=0.3), (5.1, 0.4, 0), 0.0, F.GREEN_LEAVES),
        ("mirror", F.mirror(), (2.75, 4.5, 0), P, F.LIGHT_WOOD),
        ("laundry basket", F.basket(m=Material((0.75, 0.62, 0.4), "stripes", 0.5, (0.6, 0.45, 0.28))),
         (3.7, 4.15, 0), 0.0, Material((0.75, 0.62, 0.4), "stripes", 0.5)),
    ]
    return Scene(
        name="bedroom", size=(lx, ly, lz),
        floor=Material((0.55, 0.40, 0.26), "wood", scale=2.0),
        walls=Material((0.85, 0.82, 0.86), "plaster"),
        ceiling=Material((0.93, 0.93, 0.93), "plaster", scale=2.0),
        wall_materials=(Material((0.62, 0.66, 0.78), "plaster"), Material((0.85, 0.82, 0.86), "plaster"),
                        Material((0.85, 0.82, 0.86), "plaster"), Material((0.85, 0.82, 0.86), "plaster")),
        objects=_objects(specs), lights=_lights(lx, ly, lz), ambient=0.35,
        path=CameraPath(center=(2.85, 2.3), radii=(0.9, 0.55), height_m=1.45),
        texture_seed=0,
        walk=_walk(((2.8, 2.2), (1.1, 2.25, 0.5)), ((3.0, 1.5), (3.6, 0.3, 0.8)), ((3.9, 2.3), (5.2, 3.55, 1.2)),
                   ((3.2, 3.3), (3.0, 4.4, 0.9))),
    )


def _builders() -> dict:
    from . import _clutter

    return {"office": _office, "living": _living, "bedroom": _bedroom, **{
        name: getattr(_clutter, f"_{name}") for name in CLUTTERED_SCENES}}


def _jitter(scene: Scene, rng: np.random.Generator, *, slide_m: float = 0.03) -> Scene:
    """Seed-dependent variation: each object slides up to `slide_m` along its own x axis (so wall-standing
    objects stay on their wall) and its colours change by up to 8 %. The cluttered rooms do not slide (their
    neighbours touch: a slide would push one into the next)."""
    objects = []
    for obj in scene.objects:
        shift = float(rng.uniform(-slide_m, slide_m))
        pos = (obj.position[0] + shift * math.cos(obj.yaw), obj.position[1] + shift * math.sin(obj.yaw),
               obj.position[2])
        gain = float(rng.uniform(0.92, 1.08))
        tint = lambda m: None if m is None else replace(m, color=tuple(min(1.0, c * gain) for c in m.color))
        parts = tuple(replace(p, material=tint(p.material)) for p in obj.parts)
        objects.append(replace(obj, position=pos, parts=parts, material=tint(obj.material)))
    return replace(scene, objects=tuple(objects))


def make_scene(name: str, *, seed: int = 0) -> Scene:
    """The frozen description of room `name` (one of ALL_SCENES); `seed` varies book/leaf layout, object
    placement (+- 3 cm), colours and the texture noise, deterministically."""
    builders = _builders()
    if name not in builders:
        raise UnknownSceneError(name, ALL_SCENES)
    rng = np.random.default_rng([int(seed) & 0xFFFFFFFF, ALL_SCENES.index(name)])
    scene = builders[name](rng)
    if seed != 0:
        scene = _jitter(scene, rng, slide_m=0.0 if name in CLUTTERED_SCENES else 0.03)
    return replace(scene, texture_seed=int(seed) & 0xFFFFFFFF)
