"""A small standalone top-down picture of a plan (debugging, and `queryd ask --png` when mapstore's renderer is absent)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ._errors import PlannerInputError


def render_plan_png(planner, result=None, out=None, *, scale_px: int | None = None,
                    goal_box: tuple[np.ndarray, np.ndarray] | None = None,
                    slice_z_m: float | None = None) -> np.ndarray:
    """Draw the planner's occupancy seen from above (+x right, +y up) and the path; write a PNG atomically to `out`.

    Ground robots: the floor band projected; aerial robots: the slice at slice_z_m (default the start's height).
    Colours: black = occupied (in the band / slice), grey = blocked by inflation or unobserved,
    white = free for the robot, red = path, green = start, blue = goal, orange = the goal box outline.
    Returns the (H, W, 3) uint8 image.
    """
    from PIL import Image, ImageDraw

    g = planner.grid
    if planner.robot.kind == "ground":
        valid2 = planner.valid
        k0, k1 = planner.band_layers
        occ2 = planner.occupied[:, :, k0:k1 + 1].any(axis=2)
    else:
        # Aerial: a horizontal slice at the start's height (or slice_z_m / the first camera's / the middle).
        z = slice_z_m
        if z is None and result is not None:
            z = float(np.asarray(result.start)[2])
        if z is None and planner.first_camera_xyz is not None:
            z = float(planner.first_camera_xyz[2])
        g3 = planner.grid3
        k = int(np.clip(np.floor(((z if z is not None else 0.5 * (g3.bounds_min[2] + g3.bounds_max[2]))
                                  - g3.origin[2]) / g3.resolution_m), 0, g3.shape[2] - 1))
        valid2 = planner.valid[:, :, k]
        occ2 = planner.occupied[:, :, k]
    nx, ny = valid2.shape
    s = scale_px or max(1, int(np.ceil(480 / max(nx, ny))))
    img = np.full((ny, nx, 3), 140, np.uint8)
    img[valid2.T] = (255, 255, 255)
    img[occ2.T] = (0, 0, 0)
    img = img[::-1]                                     # row 0 = max y
    pil = Image.fromarray(img).resize((nx * s, ny * s), Image.NEAREST)
    draw = ImageDraw.Draw(pil)

    def px(xy):
        u = (xy[0] - g.origin[0]) / g.resolution_m * s
        v = (ny - (xy[1] - g.origin[1]) / g.resolution_m) * s
        return (float(u), float(v))

    if goal_box is not None:
        lo, hi = (np.asarray(b, np.float64) for b in goal_box)
        a, b = px(lo), px(hi)
        draw.rectangle([min(a[0], b[0]), min(a[1], b[1]), max(a[0], b[0]), max(a[1], b[1])], outline=(255, 140, 0), width=2)
    if result is not None:
        wp = np.asarray(result.waypoints)
        if len(wp) >= 2:
            draw.line([px(p) for p in wp], fill=(220, 0, 0), width=max(2, s // 2))
        r = max(3, s)
        for p, col in ((result.start, (0, 170, 0)), (result.goal, (0, 60, 255))):
            c = px(p)
            draw.ellipse([c[0] - r, c[1] - r, c[0] + r, c[1] + r], fill=col)
    arr = np.asarray(pil)
    if out is not None:
        out = Path(out)
        if out.suffix.lower() != ".png":
            raise PlannerInputError("out", f"must be a .png path, got {str(out)!r}")
        from mapstore import atomic_write

        with atomic_write(out) as f:
            pil.save(f, format="PNG")
    return arr
