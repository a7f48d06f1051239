"""Cluttered rooms at real scale (issue 19): `kitchen` (a kitchen with a living area), `openoffice` (an open-plan
office) and `apartment` (a bedroom with a kitchenette: the held-back room, reported but never tuned on).

Each has >= 40 objects with everyday (LVIS-like) labels: small things (< 15 cm) on counters, tables and shelves;
rows of one class touching (cabinets, desks, filing cabinets, bookshelves) or standing close (stools, chairs);
tall furniture the walking camera never sees whole (fridge, wardrobe, bookshelves of 2 m and more); thin and draped
things (a towel over a bar, curtains, rugs); near-neighbour classes side by side (toaster, toaster oven,
microwave; coffee table, side table, nightstand, table). Each room is laid out in its own frame (origin at a floor
corner, walls along the axes, yaw convention of _layouts) and then turned about the world z axis
(`Scene.room_yaw_rad`), so no wall is aligned with the world axes. The default camera path is a person's walk
(_walk); the hand-held loop of the Replica-like rooms is there too (`--path loop`).
"""
from __future__ import annotations

import math

import numpy as np

from . import _furniture as F
from ._scene import CameraPath, Light, Material, Scene, SceneObject, Stop, WalkPath, rotation_rpy

P = math.pi


def _fabric(rgb) -> Material:
    return Material(tuple(rgb), "fabric")


def _plain(rgb) -> Material:
    return Material(tuple(rgb), "plain")


def _noise(rgb, scale=0.5) -> Material:
    return Material(tuple(rgb), "noise", scale)


def _turn(xy, yaw: float) -> tuple[float, float]:
    c, s = math.cos(yaw), math.sin(yaw)
    return (c * xy[0] - s * xy[1], s * xy[0] + c * xy[1])


def _room(name, size, room_yaw, specs, stops, *, eye_height_m, loop, floor, walls, wall_materials=(),
          ceiling=Material((0.93, 0.93, 0.93), "plaster", scale=2.0)) -> Scene:
    """A Scene from specs (label, parts, (x, y, z) room frame, yaw in the room, material) and walk stops
    ((x, y), (x, y, z) looked at, dwell_s, glance_rad) in the room frame, everything turned by room_yaw."""
    objects = []
    for i, (label, parts, pos, yaw, mat) in enumerate(specs):
        x, y = _turn(pos[:2], room_yaw)
        objects.append(SceneObject(i + 1, label, tuple(parts), (float(x), float(y), float(pos[2])),
                                   float(yaw + room_yaw), mat))
    walk = WalkPath(tuple(Stop(_turn(at, room_yaw), (*_turn(look[:2], room_yaw), float(look[2])), float(d), float(g))
                          for at, look, d, g in stops), eye_height_m=eye_height_m)
    lx, ly, lz = size
    lights = []
    for fx in (0.3, 0.7):
        cx, cy = _turn((lx * fx, ly * 0.5), room_yaw)
        lights.append(Light(0.45, position=(cx, cy, lz - 0.15), falloff_m=3.5))
    d = rotation_rpy((0.0, 0.0, room_yaw)) @ np.array([-0.45, 0.3, -0.84])
    lights.append(Light(0.35, direction=tuple(float(v) for v in d)))
    ccx, ccy = _turn(loop[0], room_yaw)
    return Scene(name=name, size=size, floor=floor, walls=walls, ceiling=ceiling, objects=tuple(objects),
                 lights=tuple(lights), ambient=0.35,
                 path=CameraPath(center=(ccx, ccy), radii=loop[1], height_m=1.4, lead_rad=0.7 + room_yaw),
                 texture_seed=0, wall_materials=tuple(wall_materials), room_yaw_rad=float(room_yaw), walk=walk,
                 default_path="person")


def _kitchen(rng) -> Scene:
    lx, ly, lz = 8.0, 5.5, 2.7
    cab = Material((0.82, 0.80, 0.74), "wood", 0.5)
    top = Material((0.30, 0.30, 0.32), "noise", 0.6)
    steel = F.STEEL
    red, cream, teal = _plain((0.75, 0.15, 0.12)), _plain((0.92, 0.88, 0.75)), _plain((0.15, 0.5, 0.5))
    grey = _fabric((0.42, 0.45, 0.5))
    specs = [
        ("refrigerator", F.fridge(m=steel), (0.45, 0.36, 0), 0.0, steel),
        *[("kitchen cabinet", F.kitchen_cabinet(m=cab, handle_x=0.2 if k % 2 else -0.2), (1.2 + 0.6 * k, 0.31, 0),
           0.0, cab) for k in range(5)],
        ("countertop", F.slab(3.0, 0.64, 0.04, z0=0.86, m=top), (2.4, 0.33, 0), 0.0, top),
        ("stove", F.stove(m=_plain((0.85, 0.85, 0.86))), (4.2, 0.32, 0), 0.0, _plain((0.85, 0.85, 0.86))),
        ("towel", F.towel_on_bar(m=Material((0.2, 0.35, 0.75), "stripes", 0.4, (0.9, 0.9, 0.85))),
         (4.15, 0.32 + 0.31 + 0.057, 0.67), 0.0, _fabric((0.2, 0.35, 0.75))),
        ("microwave", F.microwave(m=_plain((0.2, 0.2, 0.22))), (1.2, 0.22, 0.9), 0.0, _plain((0.2, 0.2, 0.22))),
        ("toaster oven", F.toaster_oven(m=steel), (1.76, 0.2, 0.9), 0.0, steel),
        ("toaster", F.toaster(m=red), (2.18, 0.2, 0.9), 0.0, red),
        ("kettle", F.kettle(m=cream), (2.5, 0.2, 0.9), 0.3, cream),
        ("mug", F.mug(m=teal), (2.2, 0.47, 0.9), 0.4, teal),
        ("mug", F.mug(m=_plain((0.9, 0.75, 0.2))), (2.36, 0.5, 0.9), -0.8, _plain((0.9, 0.75, 0.2))),
        ("sink", F.sink(m=steel), (3.05, 0.36, 0.9), 0.0, steel),
        ("bottle", F.bottle(m=_plain((0.3, 0.7, 0.2))), (3.4, 0.2, 0.9), 0.0, _plain((0.3, 0.7, 0.2))),
        ("sponge", F.small_box(0.1, 0.065, 0.03, m=_noise((0.95, 0.8, 0.1)), top_m=_plain((0.1, 0.5, 0.2))),
         (3.4, 0.47, 0.9), 0.2, _noise((0.95, 0.8, 0.1))),
        ("dish rack", F.dish_rack(0.36, m=_plain((0.6, 0.62, 0.66))), (3.66, 0.33, 0.9), 0.0,
         _plain((0.6, 0.62, 0.66))),
        *[("wall cabinet", F.wall_cabinet(m=cab), (1.2 + 0.6 * k, 0.185, 0), 0.0, cab) for k in range(3)],
        ("kitchen island", F.island(m=Material((0.35, 0.45, 0.55), "wood", 0.5), top_m=top), (2.4, 2.1, 0), 0.0,
         Material((0.35, 0.45, 0.55), "wood", 0.5)),
        ("bowl", F.bowl(m=_plain((0.85, 0.4, 0.2))), (2.0, 2.0, 0.9), 0.0, _plain((0.85, 0.4, 0.2))),
        ("apple", F.apple(m=_plain((0.75, 0.1, 0.1))), (2.15, 1.95, 0.9), 0.0, _plain((0.75, 0.1, 0.1))),
        ("apple", F.apple(m=_plain((0.55, 0.75, 0.15))), (2.2, 2.06, 0.9), 0.0, _plain((0.55, 0.75, 0.15))),
        ("cell phone", F.small_box(0.07, 0.145, 0.009, m=F.BLACK, top_m=F.SCREEN), (2.6, 1.9, 0.9), 0.4, F.BLACK),
        ("book", F.small_box(0.17, 0.24, 0.03, m=_noise((0.6, 0.2, 0.5))), (2.9, 2.15, 0.9), -0.2,
         _noise((0.6, 0.2, 0.5))),
        ("paper towel", F.paper_towel(), (1.7, 2.3, 0.9), 0.0, F.WHITE),
        ("glass", F.bottle(r=0.035, h=0.12, m=_plain((0.7, 0.8, 0.85)), cap_m=_plain((0.7, 0.8, 0.85)))[:1],
         (2.35, 2.25, 0.9), 0.0, _plain((0.7, 0.8, 0.85))),
        *[("stool", F.stool(m=F.DARK_WOOD), (1.85 + 0.55 * k, 2.78, 0), 0.0, F.DARK_WOOD) for k in range(3)],
        ("couch", F.sofa(2.2, 0.9, m=grey, cushion_m=_fabric((0.52, 0.55, 0.6))), (6.4, 5.04, 0), P, grey),
        ("pillow", F.cushion(m=_fabric((0.85, 0.55, 0.15))), (5.85, 5.09, 0.47), P, _fabric((0.85, 0.55, 0.15))),
        ("pillow", F.cushion(m=_fabric((0.2, 0.55, 0.55))), (6.95, 5.09, 0.47), P, _fabric((0.2, 0.55, 0.55))),
        ("rug", F.slab(2.2, 1.4, 0.01, z0=0.0, m=Material((0.7, 0.3, 0.25), "stripes", 1.0, (0.9, 0.8, 0.6))),
         (6.4, 3.85, 0), 0.0, Material((0.7, 0.3, 0.25), "stripes")),
        ("coffee table", F.table(1.1, 0.6, 0.45, m=F.DARK_WOOD), (6.4, 3.85, 0.01), 0.0, F.DARK_WOOD),
        ("remote control", F.small_box(0.045, 0.145, 0.02, m=F.BLACK, top_m=_noise((0.3, 0.3, 0.35))),
         (6.15, 3.8, 0.46), 0.3, F.BLACK),
        ("book", F.small_box(0.15, 0.22, 0.025, m=_noise((0.15, 0.3, 0.7))), (6.65, 3.9, 0.46), 0.0,
         _noise((0.15, 0.3, 0.7))),
        ("book", F.small_box(0.14, 0.2, 0.02, m=_noise((0.85, 0.75, 0.3))), (6.65, 3.9, 0.485), 0.25,
         _noise((0.85, 0.75, 0.3))),
        ("mug", F.mug(m=F.WHITE), (6.0, 4.0, 0.46), 1.0, F.WHITE),
        ("candle", F.candle(m=_plain((0.95, 0.92, 0.8))), (6.42, 3.7, 0.46), 0.0, _plain((0.95, 0.92, 0.8))),
        ("tv stand", F.cabinet(1.6, 0.42, 0.5, drawers=1, m=F.WOOD), (6.4, 0.22, 0), 0.0, F.WOOD),
        ("television set", F.tv(), (6.4, 0.22, 0.5), 0.0, F.BLACK),
        ("armchair", F.armchair(m=_fabric((0.55, 0.25, 0.2))), (7.5, 2.6, 0), P / 2, _fabric((0.55, 0.25, 0.2))),
        ("side table", F.round_table(0.24, 0.55, m=F.LIGHT_WOOD), (5.05, 5.0, 0), 0.0, F.LIGHT_WOOD),
        ("lamp", F.floor_lamp(shade_m=_fabric((0.95, 0.9, 0.75))), (7.75, 5.2, 0), 0.0, F.METAL),
        ("potted plant", F.plant(rng, height=1.3), (7.6, 0.45, 0), 0.0, F.GREEN_LEAVES),
        ("bookshelf", F.bookshelf(rng, w=1.0, h=2.1, shelves=6, m=F.WOOD), (7.82, 1.4, 0), P / 2, F.WOOD),
        ("curtain", F.curtain(1.2, 2.3, m=_fabric((0.75, 0.72, 0.55))), (8.0, 4.0, 0), P / 2,
         _fabric((0.75, 0.72, 0.55))),
        ("picture", F.picture(w=1.0, h=0.7, art=Material((0.8, 0.5, 0.3), "stripes", 1.5, (0.2, 0.4, 0.7))),
         (6.4, 5.5, 0), P, F.DARK_WOOD),
        ("trash can", F.trash_bin(m=_noise((0.3, 0.3, 0.32))), (4.75, 0.3, 0), 0.0, _noise((0.3, 0.3, 0.32))),
        ("clock", F.wall_clock(m=F.BLACK), (0.0, 3.5, 0), -P / 2, F.BLACK),
    ]
    stops = [((1.6, 1.2), (1.6, 0.3, 0.95), 0.4, 0.12),
             ((3.0, 1.2), (3.2, 0.3, 0.9), 0.4, 0.12),
             ((4.2, 2.0), (2.6, 2.3, 0.85), 0.4, 0.12),
             ((5.3, 2.6), (6.6, 3.6, 0.5), 0.4, 0.2)]
    return _room("kitchen", (lx, ly, lz), 0.35, specs, stops, eye_height_m=1.5, loop=((4.0, 2.6), (1.6, 0.7)),
                 floor=Material((0.62, 0.60, 0.56), "tiles", scale=0.8, color2=(0.5, 0.48, 0.45)),
                 walls=Material((0.86, 0.84, 0.78), "plaster"),
                 wall_materials=(Material((0.80, 0.72, 0.60), "plaster"), Material((0.86, 0.84, 0.78), "plaster"),
                                 Material((0.62, 0.72, 0.66), "plaster"), Material((0.86, 0.84, 0.78), "plaster")))


def _openoffice(rng) -> Scene:
    lx, ly, lz = 10.0, 7.0, 2.8
    desk_m = Material((0.85, 0.82, 0.76), "wood", 0.4)
    blue, green = _fabric((0.15, 0.25, 0.55)), _fabric((0.2, 0.45, 0.3))
    grey_metal = Material((0.55, 0.57, 0.6), "noise", 0.5)
    specs = []
    # a bench of four desks touching side by side (front +y, the chairs on their south side face them)
    for k in range(4):
        x = 2.2 + 1.4 * k
        specs += [
            ("desk", F.table(1.4, 0.7, 0.74, leg=0.04, m=desk_m, legs_m=F.METAL), (x, 2.6, 0), P, desk_m),
            ("computer monitor", F.monitor(), (x - 0.1, 2.75, 0.74), P, F.BLACK),
            ("keyboard", F.keyboard(), (x - 0.1, 2.45, 0.74), P, F.BLACK),
            ("computer mouse", F.computer_mouse(m=_plain((0.2, 0.2, 0.22) if k % 2 else (0.85, 0.85, 0.85))),
             (x + 0.22, 2.45, 0.74), 0.0, F.BLACK),
            ("office chair", F.office_chair(m=blue if k % 2 else green), (x - 0.1, 1.85, 0), 0.15 * (k - 1.5),
             blue if k % 2 else green),
        ]
    specs += [
        ("mug", F.mug(m=_plain((0.8, 0.2, 0.15))), (2.65, 2.8, 0.74), 0.5, _plain((0.8, 0.2, 0.15))),
        ("mug", F.mug(m=F.WHITE), (5.45, 2.8, 0.74), 2.0, F.WHITE),
        ("mug", F.mug(m=_plain((0.2, 0.4, 0.8))), (6.78, 2.3, 0.74), -0.5, _plain((0.2, 0.4, 0.8))),
        ("cell phone", F.small_box(0.07, 0.145, 0.009, m=F.BLACK, top_m=F.SCREEN), (3.95, 2.35, 0.74), 0.3,
         F.BLACK),
        ("stapler", F.small_box(0.04, 0.14, 0.05, m=_plain((0.7, 0.1, 0.1)), top_m=F.METAL), (1.75, 2.8, 0.74),
         0.2, _plain((0.7, 0.1, 0.1))),
        ("desk lamp", F.desk_lamp(m=F.BLACK, shade_m=_plain((0.9, 0.8, 0.3))), (7.45, 2.82, 0.74), P, F.BLACK),
        ("bottle", F.bottle(r=0.035, h=0.22, m=_plain((0.2, 0.6, 0.85))), (4.35, 2.85, 0.74), 0.0,
         _plain((0.2, 0.6, 0.85))),
        *[("filing cabinet", F.filing_cabinet(m=grey_metal), (0.8 + 0.5 * k, 6.69, 0), P, grey_metal)
          for k in range(3)],
        *[("bookshelf", F.bookshelf(rng, w=0.9, h=2.05, shelves=6, m=F.LIGHT_WOOD), (2.8 + 0.9 * k, 6.82, 0), P,
           F.LIGHT_WOOD) for k in range(2)],
        ("cabinet", F.cabinet(0.9, 0.5, 0.75, drawers=2, m=F.WHITE), (0.26, 4.2, 0), -P / 2, F.WHITE),
        ("printer", F.printer(m=_noise((0.85, 0.85, 0.82))), (0.3, 4.2, 0.75), -P / 2, _noise((0.85, 0.85, 0.82))),
        ("whiteboard", F.whiteboard(w=1.8), (0.0, 2.2, 0), -P / 2, F.WHITE),
        ("water cooler", F.water_cooler(), (0.3, 5.6, 0), -P / 2, F.WHITE),
        ("couch", F.sofa(2.0, 0.9, m=_fabric((0.5, 0.3, 0.45))), (8.3, 6.5, 0), P, _fabric((0.5, 0.3, 0.45))),
        ("rug", F.slab(2.4, 1.6, 0.01, z0=0.0, m=Material((0.35, 0.4, 0.5), "stripes", 1.2, (0.6, 0.65, 0.7))),
         (8.3, 5.1, 0), 0.0, Material((0.35, 0.4, 0.5), "stripes")),
        ("coffee table", F.round_table(0.4, 0.42, m=F.DARK_WOOD), (8.3, 5.1, 0.01), 0.0, F.DARK_WOOD),
        ("magazine", F.small_box(0.21, 0.28, 0.006, m=Material((0.9, 0.3, 0.3), "stripes", 0.3, (0.9, 0.9, 0.9))),
         (8.2, 5.05, 0.43), 0.4, _plain((0.9, 0.3, 0.3))),
        ("potted plant", F.plant(rng, height=1.4, pot_r=0.2), (9.6, 6.6, 0), 0.0, F.GREEN_LEAVES),
        ("potted plant", F.plant(rng, height=1.1, pot_r=0.16), (9.6, 0.4, 0), 0.0, F.GREEN_LEAVES),
        ("trash can", F.trash_bin(m=_noise((0.3, 0.5, 0.3))), (1.2, 3.15, 0), 0.0, _noise((0.3, 0.5, 0.3))),
        ("trash can", F.trash_bin(m=_noise((0.3, 0.3, 0.32))), (7.35, 3.2, 0), 0.0, _noise((0.3, 0.3, 0.32))),
        ("conference table", F.conference_table(m=F.WOOD), (5.6, 5.0, 0), 0.0, F.WOOD),
        *[("chair", F.chair(m=F.DARK_WOOD), (4.9 + 0.7 * (k % 3), 5.0 + (0.85 if k < 3 else -0.85), 0),
           P if k < 3 else 0.0, F.DARK_WOOD) for k in range(6)],
        ("laptop", F.laptop(m=_plain((0.7, 0.7, 0.72))), (5.2, 4.85, 0.74), 0.0, _plain((0.7, 0.7, 0.72))),
        ("notebook", F.small_box(0.15, 0.21, 0.012, m=_noise((0.1, 0.2, 0.5))), (5.95, 5.15, 0.74), 0.3,
         _noise((0.1, 0.2, 0.5))),
        ("bottle", F.bottle(r=0.033, h=0.14, m=_plain((0.85, 0.5, 0.1))), (6.3, 4.85, 0.74), 0.0,
         _plain((0.85, 0.5, 0.1))),
        ("coat rack", F.coat_rack(m=F.DARK_WOOD), (9.55, 3.2, 0), 0.0, F.DARK_WOOD),
        ("curtain", F.curtain(1.4, 2.3, m=_fabric((0.8, 0.78, 0.7))), (3.5, 0.0, 0), 0.0, _fabric((0.8, 0.78, 0.7))),
        ("curtain", F.curtain(1.4, 2.3, m=_fabric((0.8, 0.78, 0.7))), (6.5, 0.0, 0), 0.0, _fabric((0.8, 0.78, 0.7))),
        ("clock", F.wall_clock(m=F.BLACK), (10.0, 4.5, 0), P / 2, F.BLACK),
        ("backpack", F.backpack(m=_fabric((0.75, 0.12, 0.1)), trim=_fabric((0.2, 0.2, 0.22))), (7.35, 1.9, 0),
         0.4, _fabric((0.75, 0.12, 0.1))),
    ]
    stops = [((1.0, 1.3), (0.0, 2.2, 1.3), 0.4, 0.1),
             ((2.6, 1.0), (2.6, 2.6, 0.8), 0.4, 0.1),
             ((4.6, 1.0), (4.5, 2.6, 0.8), 0.4, 0.1),
             ((5.4, 1.2), (5.6, 5.0, 0.9), 0.4, 0.12),
             ((6.3, 1.2), (7.3, 0.1, 1.0), 0.4, 0.12)]
    return _room("openoffice", (lx, ly, lz), -0.45, specs, stops, eye_height_m=1.6, loop=((5.0, 3.6), (2.6, 0.4)),
                 floor=Material((0.45, 0.47, 0.5), "tiles", scale=1.2, color2=(0.36, 0.38, 0.42)),
                 walls=Material((0.86, 0.84, 0.78), "plaster"),
                 wall_materials=(Material((0.86, 0.84, 0.78), "plaster"), Material((0.55, 0.68, 0.78), "plaster"),
                                 Material((0.86, 0.84, 0.78), "plaster"), Material((0.80, 0.72, 0.60), "plaster")))


def _apartment(rng) -> Scene:
    lx, ly, lz = 7.5, 5.0, 2.6
    cab = Material((0.55, 0.62, 0.55), "wood", 0.5)
    top = Material((0.85, 0.83, 0.78), "noise", 0.6)
    nightstand = lambda: F.cabinet(0.45, 0.4, 0.55, drawers=2, m=F.LIGHT_WOOD)
    specs = [
        # bedroom half (x < 4)
        ("bed", F.bed(m=F.WOOD, sheet_m=_fabric((0.92, 0.92, 0.95)), blanket_m=_fabric((0.6, 0.3, 0.3))),
         (1.9, 3.88, 0), P, F.WOOD),
        ("pillow", F.pillow(m=_fabric((0.95, 0.93, 0.88))), (1.5, 4.55, 0.5), 0.0, _fabric((0.95, 0.93, 0.88))),
        ("pillow", F.pillow(m=_fabric((0.85, 0.8, 0.9))), (2.3, 4.55, 0.5), 0.0, _fabric((0.85, 0.8, 0.9))),
        ("nightstand", nightstand(), (0.8, 4.78, 0), P, F.LIGHT_WOOD),
        ("nightstand", nightstand(), (3.0, 4.78, 0), P, F.LIGHT_WOOD),
        ("lamp", F.table_lamp(shade_m=_fabric((0.95, 0.85, 0.6))), (0.8, 4.78, 0.55), 0.0, F.METAL),
        ("alarm clock", F.small_box(0.12, 0.06, 0.08, m=F.BLACK, top_m=_plain((0.8, 0.2, 0.1))),
         (3.05, 4.75, 0.55), P, F.BLACK),
        ("book", F.small_box(0.13, 0.2, 0.03, m=_noise((0.2, 0.5, 0.3))), (2.9, 4.8, 0.55), P + 0.3,
         _noise((0.2, 0.5, 0.3))),
        ("eyeglasses", F.small_box(0.14, 0.05, 0.03, m=F.BLACK), (0.95, 4.7, 0.55), 0.5, F.BLACK),
        ("wardrobe", F.wardrobe(1.2, 0.6, 2.15, m=Material((0.82, 0.80, 0.76), "wood", 0.5)), (0.31, 1.2, 0),
         -P / 2, Material((0.82, 0.80, 0.76), "wood", 0.5)),
        ("dresser", F.dresser(m=F.DARK_WOOD), (1.8, 0.25, 0), 0.0, F.DARK_WOOD),
        ("television set", F.tv(w=0.8, h=0.5), (1.8, 0.25, 0.85), 0.0, F.BLACK),
        ("remote control", F.small_box(0.045, 0.145, 0.02, m=F.BLACK), (2.15, 0.35, 0.85), 0.2, F.BLACK),
        ("mirror", F.mirror(), (3.4, 0.0, 0), 0.0, F.LIGHT_WOOD),
        ("rug", F.slab(1.6, 1.0, 0.01, z0=0.0, m=Material((0.3, 0.35, 0.6), "stripes", 1.0, (0.8, 0.75, 0.6))),
         (1.9, 2.35, 0), 0.0, Material((0.3, 0.35, 0.6), "stripes")),
        ("laundry basket", F.basket(m=Material((0.75, 0.62, 0.4), "stripes", 0.5, (0.6, 0.45, 0.28))),
         (3.5, 3.2, 0), 0.0, Material((0.75, 0.62, 0.4), "stripes")),
        ("shoe", F.shoe(m=_plain((0.45, 0.25, 0.15))), (0.85, 2.45, 0), 0.1, _plain((0.45, 0.25, 0.15))),
        ("shoe", F.shoe(m=_plain((0.45, 0.25, 0.15))), (0.96, 2.45, 0), 0.1, _plain((0.45, 0.25, 0.15))),
        ("towel rack", F.towel_rack(m=F.METAL), (3.55, 1.6, 0), P / 2, F.METAL),
        ("towel", F.towel_on_bar(w=0.4, drop_front=0.5, drop_back=0.45, bar_r=0.012, m=Material(
            (0.9, 0.9, 0.85), "stripes", 0.3, (0.8, 0.3, 0.3))), (3.55, 1.6, 1.0), P / 2, _fabric((0.9, 0.9, 0.85))),
        ("curtain", F.curtain(1.4, 2.25, m=_fabric((0.6, 0.7, 0.8))), (0.0, 3.2, 0), -P / 2, _fabric((0.6, 0.7, 0.8))),
        # kitchenette and table (x > 4)
        ("refrigerator", F.fridge(0.7, 0.68, 1.95, m=F.WHITE), (7.13, 0.36, 0), 0.0, F.WHITE),
        *[("kitchen cabinet", F.kitchen_cabinet(m=cab, handle_x=0.2 if k % 2 else -0.2), (4.7 + 0.6 * k, 0.31, 0),
           0.0, cab) for k in range(3)],
        ("countertop", F.slab(1.8, 0.64, 0.04, z0=0.86, m=top), (5.3, 0.33, 0), 0.0, top),
        ("microwave", F.microwave(0.46, 0.36, 0.28, m=F.WHITE), (4.7, 0.22, 0.9), 0.0, F.WHITE),
        ("toaster", F.toaster(m=F.STEEL), (5.2, 0.2, 0.9), 0.0, F.STEEL),
        ("kettle", F.kettle(m=F.BLACK), (5.55, 0.2, 0.9), 0.0, F.BLACK),
        ("mug", F.mug(m=_plain((0.9, 0.5, 0.1))), (5.35, 0.48, 0.9), 0.3, _plain((0.9, 0.5, 0.1))),
        ("cutting board", F.small_box(0.35, 0.24, 0.02, m=F.LIGHT_WOOD), (5.95, 0.4, 0.9), 0.0, F.LIGHT_WOOD),
        ("wall cabinet", F.wall_cabinet(0.9, m=cab), (4.85, 0.185, 0), 0.0, cab),
        ("wall cabinet", F.wall_cabinet(0.9, m=cab), (5.75, 0.185, 0), 0.0, cab),
        ("table", F.table(1.2, 0.8, 0.74, m=F.WOOD), (5.6, 2.9, 0), 0.0, F.WOOD),
        *[("chair", F.chair(m=_plain((0.3, 0.3, 0.32))), (5.3 + 0.6 * (k % 2), 2.9 + (0.62 if k < 2 else -0.62), 0),
           P if k < 2 else 0.0, _plain((0.3, 0.3, 0.32))) for k in range(4)],
        ("bowl", F.bowl(m=_plain((0.2, 0.5, 0.7))), (5.4, 2.8, 0.74), 0.0, _plain((0.2, 0.5, 0.7))),
        ("apple", F.apple(m=_plain((0.75, 0.1, 0.1))), (5.6, 2.95, 0.74), 0.0, _plain((0.75, 0.1, 0.1))),
        ("bottle", F.bottle(r=0.035, h=0.25, m=_plain((0.2, 0.35, 0.15))), (5.9, 2.8, 0.74), 0.0,
         _plain((0.2, 0.35, 0.15))),
        ("armchair", F.armchair(m=_fabric((0.3, 0.45, 0.55))), (6.85, 4.3, 0), P + 0.5, _fabric((0.3, 0.45, 0.55))),
        ("side table", F.round_table(0.22, 0.5, m=F.LIGHT_WOOD), (6.0, 4.6, 0), 0.0, F.LIGHT_WOOD),
        ("potted plant", F.plant(rng, height=1.2), (7.15, 2.3, 0), 0.0, F.GREEN_LEAVES),
        ("bookshelf", F.bookshelf(rng, w=0.8, h=1.95, m=F.WOOD), (4.5, 4.82, 0), P, F.WOOD),
        ("backpack", F.backpack(m=_fabric((0.15, 0.3, 0.6)), trim=_fabric((0.9, 0.7, 0.1))), (3.9, 4.7, 0), P,
         _fabric((0.15, 0.3, 0.6))),
    ]
    stops = [((1.7, 1.6), (1.9, 3.6, 0.5), 0.4, 0.12),
             ((2.0, 1.5), (0.3, 1.2, 1.3), 0.3, 0.08),
             ((3.0, 1.4), (1.8, 0.3, 1.0), 0.3, 0.1),
             ((4.5, 1.35), (5.1, 0.3, 0.95), 0.4, 0.1),
             ((5.7, 1.8), (5.6, 2.9, 0.6), 0.4, 0.15)]
    return _room("apartment", (lx, ly, lz), 0.6, specs, stops, eye_height_m=1.4, loop=((3.7, 2.0), (1.8, 0.4)),
                 floor=Material((0.55, 0.40, 0.26), "wood", scale=2.0),
                 walls=Material((0.85, 0.82, 0.86), "plaster"),
                 wall_materials=(Material((0.62, 0.66, 0.78), "plaster"), Material((0.85, 0.82, 0.86), "plaster"),
                                 Material((0.85, 0.82, 0.86), "plaster"), Material((0.80, 0.75, 0.65), "plaster")))
