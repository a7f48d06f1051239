"""Furniture made of primitive parts, in the object frame (origin on the floor, z up, front = local +y).

Every builder returns a tuple of `Part`s; parts without a material take the object's material.
Dimensions are metres and follow ordinary furniture so that Replica-like rooms look right at 160x120.
"""
from __future__ import annotations

import math

import numpy as np

from ._scene import Material, Part

P = math.pi

WOOD = Material((0.56, 0.38, 0.22), "wood")
DARK_WOOD = Material((0.33, 0.21, 0.13), "wood")
LIGHT_WOOD = Material((0.78, 0.64, 0.45), "wood")
METAL = Material((0.62, 0.63, 0.66), "plain")
BLACK = Material((0.10, 0.10, 0.11), "plain")
SCREEN = Material((0.12, 0.16, 0.26), "stripes", scale=2.0, color2=(0.35, 0.50, 0.75))
WHITE = Material((0.90, 0.90, 0.88), "plain")
GREEN_LEAVES = Material((0.18, 0.45, 0.16), "leaves")
TERRACOTTA = Material((0.70, 0.36, 0.22), "noise")


def box(size, x, y, z0, rpy=(0.0, 0.0, 0.0), m=None) -> Part:
    """A box whose (unrotated) bottom face sits at height z0."""
    return Part("box", tuple(size), (x, y, z0 + size[2] / 2), tuple(rpy), m)


def cyl(r, h, x, y, z0, rpy=(0.0, 0.0, 0.0), m=None) -> Part:
    """A cylinder of radius r and height h, axis along local z, bottom at z0 (when unrotated)."""
    return Part("cylinder", (2 * r, 2 * r, h), (x, y, z0 + h / 2), tuple(rpy), m)


def ell(size, x, y, zc, rpy=(0.0, 0.0, 0.0), m=None) -> Part:
    """An ellipsoid with full extents `size` centred at (x, y, zc)."""
    return Part("sphere", tuple(size), (x, y, zc), tuple(rpy), m)


def table(w, d, h, *, leg=0.05, top=0.04, m=None, legs_m=None) -> tuple[Part, ...]:
    parts = [box((w, d, top), 0, 0, h - top, m=m)]
    for sx in (-1, 1):
        for sy in (-1, 1):
            parts.append(box((leg, leg, h - top), sx * (w / 2 - leg), sy * (d / 2 - leg), 0, m=legs_m))
    return tuple(parts)


def round_table(r, h, *, m=None) -> tuple[Part, ...]:
    return (cyl(r, 0.04, 0, 0, h - 0.04, m=m), cyl(0.04, h - 0.04, 0, 0, 0, m=m), cyl(r * 0.6, 0.03, 0, 0, 0, m=m))


def desk(w, d, h=0.75, *, m=None) -> tuple[Part, ...]:
    """A desk: top, two legs on the left, a drawer block on the right."""
    return (
        box((w, d, 0.04), 0, 0, h - 0.04, m=m),
        box((0.05, d - 0.06, h - 0.04), -w / 2 + 0.05, 0, 0, m=m),
        box((0.4, d - 0.06, h - 0.04), w / 2 - 0.22, 0, 0, m=m),
        box((0.36, 0.01, 0.02), w / 2 - 0.22, d / 2 - 0.025, h - 0.2, m=METAL),
        box((0.36, 0.01, 0.02), w / 2 - 0.22, d / 2 - 0.025, h - 0.45, m=METAL),
    )


def chair(*, seat_h=0.45, w=0.44, back_h=0.48, m=None) -> tuple[Part, ...]:
    """A four-legged chair, front +y, back on the -y side."""
    leg = 0.04
    parts = [box((w, w, 0.05), 0, 0, seat_h - 0.05, m=m),
             box((w, 0.04, back_h), 0, -w / 2 + 0.02, seat_h, m=m)]
    for sx in (-1, 1):
        for sy in (-1, 1):
            parts.append(box((leg, leg, seat_h - 0.05), sx * (w / 2 - leg), sy * (w / 2 - leg), 0, m=m))
    return tuple(parts)


def office_chair(*, m=None) -> tuple[Part, ...]:
    """Swivel chair: five-star base, gas post, seat, tilted back, armrests."""
    parts = [cyl(0.03, 0.38, 0, 0, 0.08, m=METAL),
             box((0.5, 0.5, 0.09), 0, 0, 0.45, m=m),
             box((0.46, 0.07, 0.55), 0, -0.25, 0.6, rpy=(-0.12, 0, 0), m=m),
             box((0.05, 0.05, 0.17), 0, -0.23, 0.48, m=METAL)]
    for k in range(5):
        a = 2 * P * k / 5
        parts.append(box((0.05, 0.3, 0.04), -0.15 * math.sin(a), 0.15 * math.cos(a), 0.04, rpy=(0, 0, a), m=BLACK))
        parts.append(ell((0.06, 0.06, 0.06), -0.29 * math.sin(a), 0.29 * math.cos(a), 0.03, m=BLACK))
    for sx in (-1, 1):
        parts.append(box((0.05, 0.3, 0.04), sx * 0.27, 0.0, 0.7, m=BLACK))
        parts.append(box((0.03, 0.03, 0.17), sx * 0.27, -0.05, 0.54, m=BLACK))
    return tuple(parts)


def monitor(*, w=0.58, h=0.36) -> tuple[Part, ...]:
    """Desktop monitor standing on its base (origin = base centre on the desk surface)."""
    return (box((0.24, 0.18, 0.02), 0, 0, 0, m=BLACK),
            box((0.05, 0.03, 0.16), 0, -0.03, 0.02, m=BLACK),
            box((w, 0.035, h), 0, -0.02, 0.14, m=BLACK),
            box((w - 0.03, 0.005, h - 0.03), 0, 0.0, 0.155, m=SCREEN))


def bookshelf(rng, *, w=0.9, d=0.34, h=1.9, shelves=5, m=None) -> tuple[Part, ...]:
    """Open bookshelf (front +y) filled with books of random sizes and colours (drawn from `rng`)."""
    t = 0.025
    parts = [box((t, d, h), -w / 2 + t / 2, 0, 0, m=m), box((t, d, h), w / 2 - t / 2, 0, 0, m=m),
             box((w, 0.01, h), 0, -d / 2 + 0.005, 0, m=m)]
    gap = (h - t) / shelves
    for k in range(shelves + 1):
        parts.append(box((w - 2 * t, d, t), 0, 0, k * gap, m=m))
    for k in range(shelves):
        x = -w / 2 + t + 0.01
        while True:
            bw = float(rng.uniform(0.025, 0.06))
            if x + bw > w / 2 - t - 0.01:
                break
            bh = float(rng.uniform(0.55, 0.85)) * (gap - t)
            colour = tuple(float(c) for c in rng.uniform(0.15, 0.85, 3))
            parts.append(box((bw, d * 0.8, bh), x + bw / 2, 0.0, k * gap + t,
                             m=Material(colour, "noise", scale=0.5)))
            x += bw + 0.003
    return tuple(parts)


def floor_lamp(*, shade_m=None) -> tuple[Part, ...]:
    return (cyl(0.16, 0.03, 0, 0, 0, m=METAL), cyl(0.015, 1.45, 0, 0, 0.03, m=METAL),
            cyl(0.22, 0.32, 0, 0, 1.38, m=shade_m))


def table_lamp(*, shade_m=None) -> tuple[Part, ...]:
    return (cyl(0.08, 0.03, 0, 0, 0, m=METAL), cyl(0.012, 0.25, 0, 0, 0.03, m=METAL),
            cyl(0.14, 0.2, 0, 0, 0.22, m=shade_m))


def plant(rng, *, pot_r=0.18, pot_h=0.34, height=1.2) -> tuple[Part, ...]:
    """Potted plant: a pot and a few leafy blobs above it (positions drawn from `rng`)."""
    parts = [cyl(pot_r, pot_h, 0, 0, 0, m=TERRACOTTA), cyl(0.02, height * 0.5, 0, 0, pot_h, m=DARK_WOOD)]
    for k in range(6):
        a = 2 * P * k / 6 + float(rng.uniform(-0.3, 0.3))
        rad = float(rng.uniform(0.05, 0.18))
        zc = pot_h + float(rng.uniform(0.35, 0.8)) * (height - pot_h)
        s = float(rng.uniform(0.28, 0.4))
        parts.append(ell((s, s, s * 0.8), rad * math.cos(a), rad * math.sin(a), min(zc, height - s * 0.4),
                         m=GREEN_LEAVES))
    return tuple(parts)


def guitar(*, m=None) -> tuple[Part, ...]:
    """Acoustic guitar leaning back against a wall behind it (-y), neck up."""
    tilt = -0.25   # lean back about local x
    parts_local = [("sphere", (0.40, 0.11, 0.42), (0, 0, 0.24)),
                   ("sphere", (0.31, 0.11, 0.32), (0, 0, 0.52)),
                   ("box", (0.055, 0.04, 0.52), (0, 0.02, 0.92)),
                   ("box", (0.085, 0.04, 0.17), (0, 0.02, 1.25)),
                   ("cylinder", (0.09, 0.09, 0.01), (0, 0.058, 0.42))]
    rot = np.array([[1, 0, 0], [0, math.cos(tilt), -math.sin(tilt)], [0, math.sin(tilt), math.cos(tilt)]])
    out = []
    for k, (shape, size, c) in enumerate(parts_local):
        cw = rot @ np.array(c, dtype=float) + np.array([0, 0, 0.03])
        mat = DARK_WOOD if k == 2 or k == 3 else (BLACK if k == 4 else m)
        rpy = (tilt + (P / 2 if shape == "cylinder" else 0.0), 0.0, 0.0)
        out.append(Part(shape, size, tuple(float(v) for v in cw), rpy, mat))
    return tuple(out)


def backpack(*, m=None, trim=None) -> tuple[Part, ...]:
    return (box((0.32, 0.2, 0.42), 0, 0, 0.0, m=m), ell((0.32, 0.2, 0.16), 0, 0, 0.42, m=m),
            box((0.24, 0.07, 0.2), 0, 0.12, 0.05, m=trim),
            box((0.05, 0.03, 0.4), -0.1, -0.11, 0.05, m=BLACK), box((0.05, 0.03, 0.4), 0.1, -0.11, 0.05, m=BLACK))


def sports_bag(*, m=None, trim=None) -> tuple[Part, ...]:
    """Duffel bag lying on the floor, long axis along local x."""
    return (Part("cylinder", (0.32, 0.32, 0.62), (0, 0, 0.165), (0, P / 2, 0), m),
            Part("cylinder", (0.33, 0.33, 0.08), (0, 0, 0.165), (0, P / 2, 0), trim),
            box((0.04, 0.03, 0.14), -0.12, 0, 0.31, m=BLACK), box((0.04, 0.03, 0.14), 0.12, 0, 0.31, m=BLACK),
            box((0.28, 0.03, 0.03), 0, 0, 0.44, m=BLACK))


def water_bottle(*, m=None) -> tuple[Part, ...]:
    return (cyl(0.045, 0.24, 0, 0, 0, m=m), cyl(0.03, 0.04, 0, 0, 0.24, m=m), cyl(0.032, 0.035, 0, 0, 0.28, m=BLACK))


def tablet(*, lean=0.45, w=0.3, h=0.22) -> tuple[Part, ...]:
    """Tablet propped on a small stand, screen facing +y, leaning back `lean` radians from vertical."""
    normal = (0.0, math.cos(lean), math.sin(lean))
    c = (0.0, -0.5 * h * math.sin(lean), 0.5 * h * math.cos(lean) + 0.01)
    return (Part("box", (w, 0.012, h), c, (lean, 0, 0), BLACK),
            Part("box", (w - 0.02, 0.002, h - 0.02), (0.0, c[1] + 0.007 * normal[1], c[2] + 0.007 * normal[2]),
                 (lean, 0, 0), SCREEN),
            box((0.12, 0.1, 0.02), 0, -0.06, 0.0, m=METAL))


def whiteboard(*, w=1.6, h=1.0, z0=0.95) -> tuple[Part, ...]:
    """Wall-mounted whiteboard, back on the wall (local y = 0), board facing +y."""
    return (box((w, 0.02, h), 0, 0.01, z0, m=Material((0.93, 0.93, 0.95), "marker", scale=1.0,
                                                          color2=(0.1, 0.2, 0.6))),
            box((w + 0.04, 0.03, 0.03), 0, 0.015, z0 - 0.03, m=METAL),
            box((w + 0.04, 0.03, 0.03), 0, 0.015, z0 + h, m=METAL),
            box((0.4, 0.07, 0.03), 0, 0.05, z0 - 0.06, m=METAL))


def picture(*, w=0.9, h=0.6, z0=1.3, art=None) -> tuple[Part, ...]:
    return (box((w, 0.03, h), 0, 0.015, z0, m=DARK_WOOD), box((w - 0.08, 0.005, h - 0.08), 0, 0.032, z0 + 0.04, m=art))


def tv(*, w=1.2, h=0.7) -> tuple[Part, ...]:
    """Flat TV on two feet (origin = feet on the stand top), screen facing +y."""
    return (box((0.08, 0.2, 0.04), -w / 2 + 0.15, 0, 0, m=BLACK), box((0.08, 0.2, 0.04), w / 2 - 0.15, 0, 0, m=BLACK),
            box((w, 0.05, h), 0, 0, 0.06, m=BLACK), box((w - 0.04, 0.005, h - 0.04), 0, 0.027, 0.08, m=SCREEN))


def cabinet(w, d, h, *, drawers=2, m=None) -> tuple[Part, ...]:
    parts = [box((w, d, h), 0, 0, 0, m=m)]
    for k in range(drawers):
        z = h * (k + 0.5) / drawers
        parts.append(box((w * 0.9, 0.01, h / drawers - 0.03), 0, d / 2 + 0.005, z - (h / drawers - 0.03) / 2, m=m))
        parts.append(box((0.14, 0.025, 0.025), 0, d / 2 + 0.02, z + 0.02, m=METAL))
    return tuple(parts)


def sofa(w=2.1, d=0.9, *, m=None, cushion_m=None) -> tuple[Part, ...]:
    parts = [box((w, d, 0.25), 0, 0, 0.08, m=m), box((w, 0.22, 0.5), 0, -d / 2 + 0.11, 0.33, m=m),
             box((0.2, d, 0.3), -w / 2 + 0.1, 0, 0.33, m=m), box((0.2, d, 0.3), w / 2 - 0.1, 0, 0.33, m=m)]
    for sx in (-1, 1):
        for sy in (-1, 1):
            parts.append(cyl(0.03, 0.08, sx * (w / 2 - 0.08), sy * (d / 2 - 0.08), 0, m=DARK_WOOD))
    n = 3
    seat_w = (w - 0.4) / n
    for k in range(n):
        parts.append(box((seat_w - 0.02, d - 0.25, 0.14), -w / 2 + 0.2 + seat_w * (k + 0.5), 0.11, 0.33, m=cushion_m))
    return tuple(parts)


def armchair(*, m=None) -> tuple[Part, ...]:
    return sofa(0.9, 0.85, m=m, cushion_m=m)[:8] + (box((0.5, 0.6, 0.14), 0, 0.1, 0.33, m=m),)


def cushion(*, w=0.45, t=0.16, h=0.42, m=None) -> tuple[Part, ...]:
    """Cushion standing against a backrest (origin under its centre)."""
    return (ell((w, t, h), 0, 0, h / 2, rpy=(-0.2, 0, 0), m=m),)


def pillow(*, m=None) -> tuple[Part, ...]:
    return (ell((0.62, 0.42, 0.16), 0, 0, 0.08, m=m),)


def bed(*, w=1.6, length=2.05, m=None, sheet_m=None, blanket_m=None) -> tuple[Part, ...]:
    """Bed with its headboard on local -y (against a wall), foot towards +y."""
    return (box((w, length, 0.3), 0, 0, 0.0, m=m),
            box((w - 0.05, length - 0.08, 0.2), 0, 0.02, 0.3, m=sheet_m),
            box((w + 0.02, length * 0.6, 0.05), 0, length * 0.2, 0.48, m=blanket_m),
            box((w + 0.06, 0.08, 0.95), 0, -length / 2 - 0.04, 0.0, m=m))


def wardrobe(w=1.2, d=0.6, h=2.05, *, m=None) -> tuple[Part, ...]:
    return (box((w, d, h), 0, 0, 0, m=m), box((0.01, 0.01, h - 0.1), 0, d / 2 + 0.005, 0.05, m=DARK_WOOD),
            box((0.025, 0.03, 0.3), -0.06, d / 2 + 0.015, 0.9, m=METAL),
            box((0.025, 0.03, 0.3), 0.06, d / 2 + 0.015, 0.9, m=METAL))


def laptop(*, m=None) -> tuple[Part, ...]:
    a = 1.9   # screen opened to ~110 degrees
    return (box((0.34, 0.24, 0.02), 0, 0, 0, m=m),
            Part("box", (0.34, 0.23, 0.012), (0, -0.12 - 0.115 * math.cos(a), 0.02 + 0.115 * math.sin(a)),
                 (a, 0, 0), m),
            Part("box", (0.31, 0.2, 0.002), (0, -0.12 - 0.115 * math.cos(a) + 0.007 * math.sin(a),
                                              0.02 + 0.115 * math.sin(a) - 0.007 * math.cos(a)), (a, 0, 0), SCREEN))


def basket(*, m=None) -> tuple[Part, ...]:
    return (cyl(0.22, 0.5, 0, 0, 0, m=m), cyl(0.23, 0.03, 0, 0, 0.5, m=m))


def trash_bin(*, m=None) -> tuple[Part, ...]:
    return (cyl(0.15, 0.38, 0, 0, 0, m=m), cyl(0.16, 0.02, 0, 0, 0.38, m=BLACK))


def vase(*, m=None) -> tuple[Part, ...]:
    return (cyl(0.07, 0.26, 0, 0, 0, m=m), cyl(0.045, 0.08, 0, 0, 0.26, m=m),
            ell((0.26, 0.26, 0.2), 0, 0, 0.42, m=Material((0.80, 0.25, 0.35), "leaves")))


def printer(*, m=None) -> tuple[Part, ...]:
    return (box((0.45, 0.38, 0.24), 0, 0, 0, m=m), box((0.3, 0.15, 0.01), 0, 0.22, 0.08, m=WHITE),
            box((0.32, 0.22, 0.02), 0, -0.06, 0.24, m=BLACK))


def mirror(*, w=0.6, h=1.1, z0=0.8) -> tuple[Part, ...]:
    return (box((w, 0.03, h), 0, 0.015, z0, m=LIGHT_WOOD),
            box((w - 0.08, 0.005, h - 0.08), 0, 0.032, z0 + 0.04, m=Material((0.72, 0.76, 0.80), "plain")))


# ------------------------------------------------------------------ cluttered rooms (kitchen, open office, apartment)
STEEL = Material((0.74, 0.75, 0.77), "plain")
CERAMIC = Material((0.93, 0.93, 0.90), "plain")
GLASS_DARK = Material((0.16, 0.18, 0.20), "plain")


def fridge(w=0.8, d=0.7, h=1.95, *, m=None) -> tuple[Part, ...]:
    """Two-door fridge (freezer below), handles on the front (+y)."""
    return (box((w, d, h), 0, 0, 0, m=m),
            box((w - 0.02, 0.01, 0.012), 0, d / 2 + 0.005, 0.72, m=BLACK),
            box((0.025, 0.035, 0.55), w / 2 - 0.08, d / 2 + 0.0175, 0.95, m=METAL),
            box((0.025, 0.035, 0.3), w / 2 - 0.08, d / 2 + 0.0175, 0.35, m=METAL))


def kitchen_cabinet(w=0.6, d=0.6, h=0.86, *, m=None, handle_x=0.2) -> tuple[Part, ...]:
    """Base cabinet: carcass with a recessed plinth, one door and a bar handle near its top."""
    return (box((w, d - 0.06, 0.1), 0, -0.03, 0, m=BLACK),
            box((w, d, h - 0.1), 0, 0, 0.1, m=m),
            box((w - 0.01, 0.008, h - 0.13), 0, d / 2 + 0.004, 0.115, m=m),
            box((0.12, 0.025, 0.02), handle_x, d / 2 + 0.0205, h - 0.12, m=METAL))


def wall_cabinet(w=0.6, d=0.35, h=0.7, *, z0=1.45, m=None) -> tuple[Part, ...]:
    """Wall-hung cabinet (bottom at z0), back on the wall (local y = -d / 2)."""
    return (box((w, d, h), 0, 0, z0, m=m), box((w - 0.01, 0.008, h - 0.02), 0, d / 2 + 0.004, z0 + 0.01, m=m),
            box((0.02, 0.025, 0.12), w / 2 - 0.06, d / 2 + 0.0205, z0 + 0.04, m=METAL))


def slab(w, d, t, *, z0, m=None) -> tuple[Part, ...]:
    """A flat slab (countertop, rug, shelf) with its bottom at z0."""
    return (box((w, d, t), 0, 0, z0, m=m),)


def stove(w=0.6, d=0.62, h=0.9, *, m=None) -> tuple[Part, ...]:
    """Freestanding range: body, black hob with four burners, oven window and a handle bar on stand-offs
    (4.5 cm in front of the door, room for a towel)."""
    parts = [box((w, d, h - 0.02), 0, 0, 0, m=m), box((w, d, 0.02), 0, 0, h - 0.02, m=BLACK),
             box((w - 0.12, 0.006, 0.32), 0, d / 2 + 0.003, 0.2, m=GLASS_DARK)]
    for sx in (-1, 1):
        for sy in (-1, 1):
            parts.append(cyl(0.07 if sy < 0 else 0.055, 0.012, sx * 0.14, sy * 0.14, h, m=METAL))
        parts.append(box((0.02, 0.045, 0.02), sx * 0.24, d / 2 + 0.0225, 0.66, m=METAL))
    parts.append(Part("cylinder", (0.024, 0.024, 0.52), (0.0, d / 2 + 0.057, 0.67), (0.0, P / 2, 0.0), METAL))
    return tuple(parts)


def towel_on_bar(*, w=0.28, drop_front=0.34, drop_back=0.2, bar_r=0.012, gap_back=0.033, m=None) -> tuple[Part, ...]:
    """A towel folded over a horizontal bar along local x: the bar's axis is the object origin's line at
    height 0 (so `position` puts the towel on the bar). Front panel hangs on +y, back panel between bar and door."""
    t = 0.006
    return (box((w, 2 * bar_r + 2 * t, t), 0, 0, bar_r, m=m),
            box((w, t, drop_front), 0, bar_r + t / 2, bar_r + t - drop_front, m=m),
            box((w, t, drop_back), 0, -bar_r - t / 2, bar_r + t - drop_back, m=m))


def microwave(w=0.5, d=0.38, h=0.3, *, m=None) -> tuple[Part, ...]:
    return (box((w, d, h), 0, 0, 0, m=m), box((w * 0.62, 0.006, h * 0.7), -w * 0.14, d / 2 + 0.003, h * 0.15,
                                                   m=GLASS_DARK),
            box((w * 0.2, 0.006, h * 0.8), w * 0.37, d / 2 + 0.003, h * 0.1, m=BLACK))


def toaster_oven(w=0.42, d=0.32, h=0.24, *, m=None) -> tuple[Part, ...]:
    parts = [box((w, d, h), 0, 0, 0, m=m), box((w * 0.68, 0.006, h * 0.62), -w * 0.12, d / 2 + 0.003, h * 0.2,
                                                   m=GLASS_DARK),
             box((w * 0.6, 0.02, 0.015), -w * 0.12, d / 2 + 0.016, h * 0.86, m=METAL)]
    for k in range(3):
        parts.append(cyl(0.016, 0.012, w * 0.36, d / 2 + 0.006, h * (0.25 + 0.25 * k), rpy=(-P / 2, 0, 0), m=BLACK))
    return tuple(parts)


def toaster(w=0.27, d=0.16, h=0.19, *, m=None) -> tuple[Part, ...]:
    return (box((w, d, h - 0.01), 0, 0, 0, m=m), box((w * 0.8, 0.03, 0.01), 0, -0.03, h - 0.01, m=BLACK),
            box((w * 0.8, 0.03, 0.01), 0, 0.03, h - 0.01, m=BLACK),
            box((0.03, 0.02, 0.015), w * 0.35, d / 2 + 0.01, h * 0.6, m=BLACK))


def sink(w=0.55, d=0.45, *, m=None) -> tuple[Part, ...]:
    """Sink basin standing on the counter with a faucet at its back (origin under the basin's centre)."""
    t, hb = 0.02, 0.14
    return (box((w, d, t), 0, 0, 0, m=m), box((w, t, hb), 0, -d / 2 + t / 2, t, m=m),
            box((w, t, hb), 0, d / 2 - t / 2, t, m=m), box((t, d - 2 * t, hb), -w / 2 + t / 2, 0, t, m=m),
            box((t, d - 2 * t, hb), w / 2 - t / 2, 0, t, m=m),
            cyl(0.02, 0.26, 0, -d / 2 - 0.04, 0, m=STEEL),
            box((0.03, 0.16, 0.03), 0, -d / 2 + 0.04, 0.23, m=STEEL))


def dish_rack(w=0.42, d=0.3, *, m=None, plate_m=None) -> tuple[Part, ...]:
    parts = [box((w, d, 0.02), 0, 0, 0, m=m), box((w, 0.01, 0.08), 0, -d / 2 + 0.005, 0.02, m=m),
             box((w, 0.01, 0.08), 0, d / 2 - 0.005, 0.02, m=m)]
    for k in range(4):
        parts.append(Part("cylinder", (0.22, 0.22, 0.012), (-w / 2 + 0.08 + 0.07 * k, 0.0, 0.131),
                          (0.0, P / 2, 0.0), plate_m or CERAMIC))
    return tuple(parts)


def kettle(*, m=None) -> tuple[Part, ...]:
    return (cyl(0.08, 0.17, 0, 0, 0, m=m), cyl(0.05, 0.02, 0, 0, 0.17, m=m),
            box((0.03, 0.05, 0.12), 0, -0.105, 0.05, m=BLACK),
            Part("cylinder", (0.025, 0.025, 0.08), (0.0, 0.105, 0.12), (-0.9, 0.0, 0.0), m))


def mug(*, r=0.04, h=0.095, m=None) -> tuple[Part, ...]:
    """Mug with its handle on local +x (max extent 11 cm)."""
    return (cyl(r, h, 0, 0, 0, m=m), box((0.025, 0.012, 0.06), r + 0.0125, 0, 0.018, m=m))


def bottle(*, r=0.03, h=0.14, m=None, cap_m=None) -> tuple[Part, ...]:
    return (cyl(r, h * 0.7, 0, 0, 0, m=m), cyl(r * 0.45, h * 0.2, 0, 0, h * 0.7, m=m),
            cyl(r * 0.5, h * 0.1, 0, 0, h * 0.9, m=cap_m or BLACK))


def small_box(w, d, h, *, m=None, top_m=None) -> tuple[Part, ...]:
    """A small block (sponge, phone, remote, book, stapler): body plus an optional top face of another colour."""
    if top_m is None:
        return (box((w, d, h), 0, 0, 0, m=m),)
    return (box((w, d, h * 0.8), 0, 0, 0, m=m), box((w * 0.92, d * 0.92, h * 0.2), 0, 0, h * 0.8, m=top_m))


def apple(*, r=0.04, m=None) -> tuple[Part, ...]:
    return (ell((2 * r, 2 * r, 1.8 * r), 0, 0, 0.9 * r, m=m), cyl(0.004, 0.015, 0, 0, 1.8 * r, m=DARK_WOOD))


def bowl(*, r=0.07, h=0.06, m=None) -> tuple[Part, ...]:
    return (cyl(r * 0.5, 0.01, 0, 0, 0, m=m), cyl(r, h - 0.01, 0, 0, 0.01, m=m))


def island(w=1.8, d=0.8, h=0.9, *, m=None, top_m=None) -> tuple[Part, ...]:
    """Kitchen island: a cabinet block with a countertop overhanging 5 cm on every side."""
    return (box((w - 0.1, d - 0.1, h - 0.04), 0, 0, 0, m=m), box((w, d, 0.04), 0, 0, h - 0.04, m=top_m))


def stool(*, seat_h=0.66, r=0.18, m=None) -> tuple[Part, ...]:
    """Bar stool: round seat on a post with a foot ring and a round base."""
    return (cyl(r, 0.05, 0, 0, seat_h - 0.05, m=m), cyl(0.025, seat_h - 0.07, 0, 0, 0.02, m=METAL),
            cyl(0.2, 0.02, 0, 0, 0, m=METAL), cyl(0.14, 0.015, 0, 0, 0.25, m=METAL))


def paper_towel(*, m=None) -> tuple[Part, ...]:
    return (cyl(0.075, 0.015, 0, 0, 0, m=METAL), cyl(0.06, 0.26, 0, 0, 0.015, m=m or WHITE))


def candle(*, r=0.035, h=0.1, m=None) -> tuple[Part, ...]:
    return (cyl(r, h, 0, 0, 0, m=m), cyl(0.003, 0.012, 0, 0, h, m=BLACK))


def curtain(w=1.2, h=2.3, *, folds=6, z0=0.12, m=None) -> tuple[Part, ...]:
    """A drawn curtain hanging from a rod against a wall (back at local y = 0): `folds` staggered panels."""
    parts = [Part("cylinder", (0.025, 0.025, w + 0.1), (0.0, 0.1, z0 + h + 0.03), (0.0, P / 2, 0.0), METAL)]
    pw = w / folds
    for k in range(folds):
        yk = 0.045 if k % 2 else 0.075
        parts.append(box((pw + 0.002, 0.012, h), -w / 2 + pw * (k + 0.5), yk, z0, m=m))
    return tuple(parts)


def keyboard(*, m=None) -> tuple[Part, ...]:
    return (box((0.44, 0.14, 0.02), 0, 0, 0, m=m or BLACK),
            box((0.42, 0.11, 0.008), 0, 0, 0.02, m=Material((0.25, 0.25, 0.27), "stripes", 0.3, (0.1, 0.1, 0.1))))


def computer_mouse(*, m=None) -> tuple[Part, ...]:
    return (ell((0.06, 0.11, 0.035), 0, 0, 0.0175, m=m),)


def desk_lamp(*, m=None, shade_m=None) -> tuple[Part, ...]:
    return (cyl(0.08, 0.02, 0, 0, 0, m=m), box((0.02, 0.02, 0.34), 0, 0, 0.02, rpy=(0.3, 0, 0), m=m),
            box((0.02, 0.22, 0.02), 0, -0.16, 0.33, m=m), cyl(0.06, 0.1, 0, -0.28, 0.24, m=shade_m or m))


def filing_cabinet(w=0.5, d=0.6, h=1.3, *, drawers=4, m=None) -> tuple[Part, ...]:
    return cabinet(w, d, h, drawers=drawers, m=m)


def water_cooler(*, m=None) -> tuple[Part, ...]:
    return (box((0.32, 0.32, 1.0), 0, 0, 0, m=m or WHITE), box((0.12, 0.03, 0.12), 0, 0.175, 0.75, m=BLACK),
            cyl(0.13, 0.42, 0, 0, 1.0, m=Material((0.55, 0.75, 0.95), "plain")))


def coat_rack(*, m=None) -> tuple[Part, ...]:
    parts = [cyl(0.22, 0.03, 0, 0, 0, m=m), cyl(0.02, 1.75, 0, 0, 0.03, m=m)]
    for k in range(4):
        a = P / 2 * k
        parts.append(box((0.2, 0.02, 0.02), 0.1 * math.cos(a), 0.1 * math.sin(a), 1.62, rpy=(0, 0, a), m=m))
    return tuple(parts)


def wall_clock(*, r=0.15, z0=1.9, m=None) -> tuple[Part, ...]:
    """Round clock on a wall (back at local y = 0), centre at z0 + r."""
    return (Part("cylinder", (2 * r, 2 * r, 0.04), (0.0, 0.02, z0 + r), (P / 2, 0.0, 0.0), m),
            Part("cylinder", (2 * r - 0.03, 2 * r - 0.03, 0.004), (0.0, 0.042, z0 + r), (P / 2, 0.0, 0.0), WHITE),
            box((0.01, 0.003, r * 0.7), 0, 0.0455, z0 + r, m=BLACK))


def conference_table(w=2.4, d=1.1, h=0.74, *, m=None) -> tuple[Part, ...]:
    return (box((w, d, 0.05), 0, 0, h - 0.05, m=m), box((0.1, d * 0.6, h - 0.05), -w / 2 + 0.4, 0, 0, m=METAL),
            box((0.1, d * 0.6, h - 0.05), w / 2 - 0.4, 0, 0, m=METAL))


def dresser(w=1.0, d=0.48, h=0.85, *, m=None) -> tuple[Part, ...]:
    return cabinet(w, d, h, drawers=3, m=m)


def towel_rack(*, w=0.6, h=1.0, m=None) -> tuple[Part, ...]:
    """Freestanding towel rack: two feet, two posts and a top bar at height h along local x."""
    parts = []
    for sx in (-1, 1):
        parts.append(box((0.04, 0.3, 0.03), sx * w / 2, 0, 0, m=m))
        parts.append(cyl(0.012, h - 0.03, sx * w / 2, 0, 0.03, m=m))
    parts.append(Part("cylinder", (0.024, 0.024, w - 0.024), (0.0, 0.0, h), (0.0, P / 2, 0.0), m))
    return tuple(parts)


def shoe(*, m=None) -> tuple[Part, ...]:
    return (box((0.1, 0.27, 0.03), 0, 0, 0, m=BLACK), ell((0.095, 0.2, 0.09), 0, -0.03, 0.05, m=m))
