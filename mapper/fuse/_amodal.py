"""Amodal box completion: grow each object's box into space that no camera has seen, up to the next surface.

A map only holds the surfaces a camera saw: a coffee table seen from above is a flat top, a television against a
wall is its front face. Their boxes are far thinner than the objects, so 3D IoU against the true extent collapses.
The space behind and under such surfaces is *unobserved*, not free. We therefore push every face of an object's box
outwards in small steps while the slab it sweeps is

- not observed free: few of its sample points lie in front of the measured depth in some keyframe (a ray passed
  through them), and
- not another surface: few of its sample points fall in a voxel holding Gaussians of the room or of another object,
  or inside another object's box (the unseen underside of a laptop is the desk),
- inside the room (the percentile box of all Gaussians),

and stop at the first slab that fails either test (the floor under a table, the wall behind a TV) or at
`max_grow_m`. Objects seen from all sides do not grow: the space around them is observed free.

Downwards, growth also stops on a support: a horizontal surface seen in a ring just outside the footprint (a mug's
counter top, seen around the mug and never under it). Upwards, only objects whose top a view cut grow
(`FusedObject.open_top`: the image's top row, no depth, an occluder above ended their outline there): a wardrobe
seen below 1.5 m grows through the space no ray crossed until a slab was seen free (rays to the wall passed over
its top), another surface (a shelf, the ceiling) or the room's top.

Downwards, the floor is also known directly: `floor_height` finds it in the keyframes' raw depth (the densest
horizontal level near the bottom), and no box reaches below it. The Gaussians are no guide here: a floor seen at a
slant is fitted 3-5 cm too deep by isotropic splats, and nobody sees the floor under a bed. Objects with a
footprint thinner than `min_footprint_m` (a mirror, a picture) hang on walls and never grow down.

Frames: metres, world. Keyframe depth is optical-axis depth (camera frame z), 0 = invalid.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ._geometry import backproject_pixels


@dataclass(frozen=True)
class AmodalConfig:
    step_m: float = 0.02            # slab thickness per growth step
    max_grow_down_m: float = 1.5    # towards the floor: down to whatever supports the object
    max_grow_side_m: float = 0.10   # sideways: behind an object against a wall, never across the room ...
    max_reach_side_m: float = 0.8   # ... unless the unobserved space goes on and a surface closes it within this
                                    # (a fridge or wardrobe seen from the front, its back on the wall) ...
    min_reach_height_m: float = 1.2  # ... for furniture at least this tall standing on the floor: what stands
                                     # against a wall. Shorter things stand free as often (office trash bin IoU
                                     # 0.85 -> 0.73 with the reach; an apple at the back of a counter grew to the
                                     # wall), and what hangs (a curtain before its window) is no furniture
    room_percentile: float = 0.05   # the room is the [p, 100 - p] percentile box of the observed points; never grow out
    samples_per_axis: int = 7       # slab samples: a samples x samples grid on the face
    face_shrink: float = 0.15       # shrink the face's extent by this share per side (neighbours touch corners)
    free_tolerance_m: float = 0.01  # a point is observed free when it is this much in front of the measured depth.
                                    # It only decides slabs next to seen surfaces, and every seen face grew one
                                    # step towards the camera while the slab's middle (step / 2 out) was within
                                    # it. Was 4 cm for drifting poses; 2 cm / 1 cm: bedroom query IoU 0.67 ->
                                    # 0.69 -> 0.71 (fast maps), office, living and the noisy office unchanged.
    max_free_share: float = 0.25    # stop when more of the slab than this was seen free ...
    max_surface_share: float = 0.25  # ... or holds other surfaces
    surface_voxel_m: float = 0.04
    directions: tuple[str, ...] = ("-z", "+x", "-x", "+y", "-y", "+z")   # up last (footprint known), open tops only
    min_footprint_m: float = 0.08   # thinner than this in x or y: hangs on a wall, does not grow down
    floor_bin_m: float = 0.01       # histogram bin of the floor search ...
    floor_window_m: float = 0.04    # ... and the slab whose point count it maximises. 1 cm (one bin): the SLAM
                                    # kitchen's floor at its rug's top (1.6 cm), the drifting open office none
    floor_min_share: float = 0.05   # the floor level must hold this share of the observed points
    support_ring_m: float = 0.04    # a support is looked for this far outside the footprint ...
    support_share: float = 0.5      # ... and found when this share of the ring holds a horizontal surface (foreign
                                    # Gaussians at the slab's level, none support_clear_m above): a mug on a counter
                                    # whose top the camera saw only around it, not under it. Walls and neighbours
                                    # beside an object rise above the level and are no support.
    support_clear_m: float = 0.10
    max_grow_up_m: float = 1.2      # upwards (open tops only): a wardrobe the camera saw only below 1.5 m grows
                                    # through space no ray crossed until observed free space, another surface or the
                                    # room's top caps it
    max_leg_gap_m: float = 0.8      # a box whose downward growth met seen-free space at most this far above the
                                    # floor, with nothing but free space and unlabelled Gaussians under it, stands
                                    # on legs or feet the masks missed (a chair seen above its seat, a filing
                                    # cabinet on feet, a table seen from above): it reaches the floor. Mounted
                                    # things hang higher (wall cabinets 1.45 m, pictures 1.3 m, a whiteboard 0.87)
    max_foreign_below_share: float = 0.1  # ... "nothing under it": at most this share of the column's samples in
                                          # another object's Gaussians or box (a pillow on a couch stays put)


@dataclass(frozen=True)
class View:
    """A keyframe for free-space tests. depth_m (h, w); K for that resolution; camera_from_world (4, 4)."""

    depth_m: np.ndarray
    fx: float
    fy: float
    cx: float
    cy: float
    camera_from_world: np.ndarray


def _observed_free(points: np.ndarray, views: Sequence[View], tol_m: float) -> np.ndarray:
    """(M, 3) world points -> (M,) bool: some view's ray passed through the point (it lies in front of the depth)."""
    free = np.zeros(len(points), bool)
    for v in views:
        pc = points @ v.camera_from_world[:3, :3].T + v.camera_from_world[:3, 3]
        z = pc[:, 2]
        ok = z > 0.05
        u = np.full(len(points), -1, np.int64)
        w = np.full(len(points), -1, np.int64)
        u[ok] = np.round(v.fx * pc[ok, 0] / z[ok] + v.cx).astype(np.int64)
        w[ok] = np.round(v.fy * pc[ok, 1] / z[ok] + v.cy).astype(np.int64)
        h, wd = v.depth_m.shape
        ok &= (u >= 0) & (u < wd) & (w >= 0) & (w < h)
        d = np.zeros(len(points), np.float32)
        d[ok] = v.depth_m[w[ok], u[ok]]
        free |= ok & (d > 0) & (z < d - tol_m)
    return free


def observed_points(views: Sequence[View], *, max_points: int = 200_000) -> np.ndarray:
    """(M, 3) world points of the views' valid depth (a seeded subsample of at most max_points)."""
    out = []
    for v in views:
        rows, cols = np.nonzero(np.asarray(v.depth_m) > 0)
        if len(rows):   # a View carries fx, fy, cx, cy: it serves as the intrinsics
            out.append(backproject_pixels(rows, cols, v.depth_m, v, np.linalg.inv(v.camera_from_world)))
    if not out:
        return np.zeros((0, 3))
    pts = np.concatenate(out)
    if len(pts) > max_points:
        pts = pts[np.random.default_rng(0).choice(len(pts), max_points, replace=False)]
    return pts


def floor_height(observed: np.ndarray, config: AmodalConfig = AmodalConfig()) -> float | None:
    """World z (m) of the floor: the median of the densest `floor_window_m` slab among the lowest fifth of the
    keyframes' observed points (`observed_points`, (M, 3)), if it holds `floor_min_share` of them; None when no floor
    was seen."""
    cfg = config
    z = np.asarray(observed, np.float64).reshape(-1, 3)[:, 2]
    if len(z) == 0:
        return None
    low = z[z <= np.percentile(z, 20)]
    if len(low) == 0:
        return None
    # The densest floor_window_m slab (a sliding sum of floor_bin_m bins): in a SLAM map the floor's drift
    # spreads it over a few cm, and a 1 cm level would pick a rug's top, or nothing.
    k = max(1, int(round(cfg.floor_window_m / cfg.floor_bin_m)))
    edges = np.arange(low.min(), low.max() + (k + 1) * cfg.floor_bin_m, cfg.floor_bin_m)
    counts, edges = np.histogram(low, bins=edges)
    window = np.convolve(counts, np.ones(k, np.int64), mode="valid")
    i = int(np.argmax(window))
    if window[i] < cfg.floor_min_share * len(z):
        return None
    level = low[(low >= edges[i]) & (low <= edges[i + k])]
    return float(np.median(level))


def complete_boxes(boxes: Sequence[tuple[np.ndarray, np.ndarray]], object_ids: Sequence[int],
                   splat_means: np.ndarray, splat_ids: np.ndarray, views: Sequence[View],
                   config: AmodalConfig = AmodalConfig(), *, floor_z: float | None = None,
                   observed: np.ndarray | None = None,
                   open_top: Sequence[bool] | None = None,
                   explain: list | None = None) -> list[tuple[np.ndarray, np.ndarray]]:
    """Grown boxes, one per input box. splat_means (N, 3) world; splat_ids (N,) object id per Gaussian (0 = room).

    floor_z: the floor's world z (`floor_height`); boxes never reach below it. None: no floor known.
    observed: `observed_points(views)` if the caller has them already.
    open_top: per box, whether a view cut it at its top (`FusedObject.open_top`); only those grow up. None: none.
    explain: a list to append, per box, {direction: why its growth stopped} to (diagnostics; None: not kept)."""
    cfg = config
    # The room: what the cameras measured, when there are views (Gaussians of a wall seen at a slant sit behind it,
    # and a mirror on that wall would grow into it), else the Gaussians.
    seen = observed_points(views) if observed is None else np.asarray(observed, np.float64).reshape(-1, 3)
    room_pts = seen if len(seen) >= 1000 else np.asarray(splat_means, np.float64)
    room_lo = np.percentile(room_pts, cfg.room_percentile, axis=0)
    room_hi = np.percentile(room_pts, 100 - cfg.room_percentile, axis=0)
    vox = np.floor(np.asarray(splat_means, np.float64) / cfg.surface_voxel_m).astype(np.int64)
    ids = np.asarray(splat_ids)
    # One hash per occupied voxel and owner, so "another surface" excludes the object's own Gaussians.
    keys = _hash(vox)
    order = np.argsort(keys, kind="stable")
    keys_sorted, ids_sorted = keys[order], ids[order]
    z_sorted = np.asarray(splat_means, np.float64)[order, 2]
    others_lo = np.array([np.asarray(b[0], np.float64) for b in boxes]).reshape(-1, 3)
    others_hi = np.array([np.asarray(b[1], np.float64) for b in boxes]).reshape(-1, 3)
    out = []
    for j, ((lo, hi), oid) in enumerate(zip(boxes, object_ids)):
        lo = np.asarray(lo, np.float64).copy()
        hi = np.asarray(hi, np.float64).copy()
        if floor_z is not None and hi[2] > floor_z:
            lo[2] = max(lo[2], floor_z)
        thin = min(hi[0] - lo[0], hi[1] - lo[1]) < cfg.min_footprint_m
        centre = (lo + hi) / 2
        holds = np.all((others_lo <= centre) & (centre <= others_hi), axis=1)
        holds[j] = True    # (and never its own box)
        stopped: dict[str, str | None] = {}
        depth_axis = int(np.argmin(hi[:2] - lo[:2]))     # the seen part's thinner horizontal axis (as fused)
        # The object's skin: voxels next to its own Gaussians. Unlabelled Gaussians there are its own surface's
        # (a SLAM map's splats settle a few cm behind a surface, and not all of them carry the id), not a wall.
        own_vox = vox[ids == oid]
        skin = np.unique(_hash((own_vox[:, None, :] + _NEIGHBOURS[None]).reshape(-1, 3))) if len(own_vox) else None
        up_columns = None
        if open_top is not None and open_top[j] and hi[2] - lo[2] > cfg.step_m:
            inside = ~_observed_free(_slab_samples(lo, hi, 2, hi[2] - cfg.step_m * 0.5, cfg), views,
                                     cfg.free_tolerance_m)
            up_columns = inside if inside.sum() >= cfg.samples_per_axis else None
        for direction in cfg.directions:
            if direction == "-z" and thin:
                continue
            if direction == "+z" and not (open_top is not None and open_top[j]):
                continue
            axis = "xyz".index(direction[1])
            sign = 1 if direction[0] == "+" else -1
            limit = {"-z": cfg.max_grow_down_m, "+z": cfg.max_grow_up_m}.get(direction, cfg.max_grow_side_m)
            # Vertically, only boxes below (above) the object's middle can stop the growth: the desk under a
            # laptop (whose points may reach a few cm into it), the shelf over a wardrobe. A neighbour beside it
            # (whose axis-aligned box, in a room turned off the axes, overlaps this one's footprint) is not what it
            # stands on; nor is a box whose top is well above the object's seen bottom: the desk an office chair's
            # seat is pushed under (whose box the slabs under the seat fall in) is not what the chair stands on.
            blocking = ~holds
            if direction == "-z":
                blocking = blocking & (others_hi[:, 2] <= min(centre[2], lo[2] + 2 * cfg.surface_voxel_m))
            elif direction == "+z":
                blocking = blocking & (others_lo[:, 2] >= centre[2])
            def stop(lo, hi) -> str | None:
                """Why the next slab in this direction is not the object's (None: it is); may set lo[2] to the
                floor when the slab reaches it through unobserved space."""
                face = hi[axis] if sign > 0 else lo[axis]
                # The floor before the room's bottom: the room's percentile bottom sits at the floor too, and a rug
                # 1 cm above it would keep its zero-height top face as its box.
                if direction == "-z" and floor_z is not None and face - cfg.step_m < floor_z:
                    # the next slab reaches the floor: rest on it if the gap is unobserved, else stop here
                    # (A gap the free-space test cannot resolve is no gap: a rug 1 cm above the floor lies on it,
                    # and points under it seen at a slant fall within the tolerance of the floor around it.)
                    if face > floor_z and (face - floor_z <= 2 * cfg.free_tolerance_m or np.mean(_observed_free(
                            _slab_samples(lo, hi, axis, (face + floor_z) / 2, cfg), views,
                            cfg.free_tolerance_m)) <= cfg.max_free_share):
                        lo[2] = floor_z
                    return "floor"
                if (sign > 0 and face + cfg.step_m > room_hi[axis]) or (sign < 0 and face - cfg.step_m < room_lo[axis]):
                    return "room"
                mid = face + sign * cfg.step_m * 0.5
                # (Near the floor, the floor is the support and the rule above rests the box on it.)
                if direction == "-z" and (floor_z is None or mid - floor_z > 2 * cfg.surface_voxel_m):
                    share, support_z = _support(lo, hi, mid, oid, keys_sorted, ids_sorted, z_sorted, cfg)
                    if share >= cfg.support_share:
                        if np.isfinite(support_z):    # rest on its top
                            lo[2] = min(lo[2], max(support_z, face - cfg.step_m))
                        return "support"
                pts = _slab_samples(lo, hi, axis, mid, cfg)
                if direction == "+z" and up_columns is not None:
                    # Up, only the columns the object fills at its seen top: in a room turned off the axes a wall
                    # cabinet's box holds room in front of it, which the rays to its front crossed (seen free).
                    pts = pts[up_columns]
                # Sideways, a surface may sit a voxel off the slab (a mirror 1 cm proud of its wall); downwards the
                # floor is the slab itself, and a dilated test would stop a bag 8 cm above it.
                if _surface_share(pts, oid, keys_sorted, ids_sorted, cfg.surface_voxel_m,
                                  dilate=direction[1] != "z",
                                  skin=skin if direction[1] != "z" else None) > cfg.max_surface_share:
                    return "surface"
                # The unseen underside of a laptop is the desk it stands on, not more laptop. A box that holds this
                # one (the bed around its pillows) is no neighbour: inside it is where the object lies.
                if _inside_share(pts, others_lo[blocking], others_hi[blocking]) > cfg.max_surface_share:
                    return "inside"
                if np.mean(_observed_free(pts, views, cfg.free_tolerance_m)) > cfg.max_free_share:
                    return "free"
                return None

            def grow(lo, hi, limit, covered: bool = False) -> str | None:
                grown = 0.0
                while grown + cfg.step_m <= limit + 1e-9:
                    why = stop(lo, hi)
                    if why is not None:
                        return why
                    if covered and not _covered(lo, hi, axis, sign, oid, keys_sorted, ids_sorted, cfg):
                        return "uncovered"
                    if sign > 0:
                        hi[axis] += cfg.step_m
                    else:
                        lo[axis] -= cfg.step_m
                    grown += cfg.step_m
                return None

            why = grow(lo, hi, limit)
            stopped[direction] = why
            if direction == "-z" and why == "free" and floor_z is not None and \
                    0 < lo[2] - floor_z <= cfg.max_leg_gap_m and \
                    _foreign_below(lo, hi, floor_z, oid, keys_sorted, ids_sorted, others_lo[~holds],
                                   others_hi[~holds], cfg) <= cfg.max_foreign_below_share:
                # Seen free under it and nothing else there: it stands on legs the masks missed (module doc).
                lo[2] = floor_z
                stopped[direction] = "legs"
            if why is None and direction[1] != "z" and cfg.max_reach_side_m > limit:
                # Still unobserved at the sideways limit: the object goes on where no ray reached, up to the surface
                # that closes that space (the wall behind a fridge seen from the front), if one does within reach.
                # Tall furniture standing on the floor does (what stands against a wall), and so does whatever a
                # seen surface covers right above its top all the way (a cabinet row under its countertop, seen
                # only from the front): the cover says the space behind the front is furniture, not room, and the
                # cover's end is the object's end when no wall comes first. Covered, only along the axis the seen
                # part is thinner in (its missing depth): along the row, the cover goes on over the neighbours.
                tall = hi[2] - lo[2] >= cfg.min_reach_height_m and \
                    lo[2] - (room_lo[2] if floor_z is None else floor_z) <= 2 * cfg.surface_voxel_m
                far_lo, far_hi = lo.copy(), hi.copy()
                if tall:
                    far = grow(far_lo, far_hi, cfg.max_reach_side_m - limit)
                    ok = far in ("surface", "inside", "room")
                elif axis == depth_axis:
                    far = grow(far_lo, far_hi, cfg.max_reach_side_m - limit, covered=True)
                    ok = far in ("surface", "inside", "room", "uncovered") and \
                        far_hi[axis] - far_lo[axis] > hi[axis] - lo[axis]
                else:
                    ok = False
                if ok:
                    lo, hi = far_lo, far_hi
                    stopped[direction] = f"reach: {far}"
        out.append((lo, hi))
        if explain is not None:
            explain.append(stopped)
    return out


def _support(lo, hi, z, oid, keys_sorted, ids_sorted, z_sorted, cfg: AmodalConfig) -> tuple[float, float]:
    """(share, height): the share of a ring of points just outside the footprint [lo, hi] (x, y) at height z that
    lies on a horizontal surface (a foreign Gaussian in a voxel beside it at z, none support_clear_m above: a
    counter top, not a wall), and the median z of those Gaussians (nan when none)."""
    r = cfg.support_ring_m
    n = cfg.samples_per_axis
    xs = np.linspace(lo[0], hi[0], n)
    ys = np.linspace(lo[1], hi[1], n)
    ring = np.concatenate([np.column_stack([xs, np.full(n, lo[1] - r)]), np.column_stack([xs, np.full(n, hi[1] + r)]),
                           np.column_stack([np.full(n, lo[0] - r), ys]), np.column_stack([np.full(n, hi[0] + r), ys])])
    at = np.column_stack([ring, np.full(len(ring), z)])
    # Beside, not above or below: dilated in z, the floor 8 cm under an armchair's seen bottom would be its support.
    on = _surface_hits(at, oid, keys_sorted, ids_sorted, cfg.surface_voxel_m, dilate="xy")
    # Above, the exact voxels: dilated, the ring's neighbourhood would reach the object itself, whose Gaussians
    # are not all labelled when it is small.
    clear = np.ones(len(at), bool)
    for dz in (0.5, 1.0):
        clear &= ~_surface_hits(at + (0.0, 0.0, dz * cfg.support_clear_m), oid, keys_sorted, ids_sorted,
                                cfg.surface_voxel_m, dilate=False)
    hit = on & clear
    if not hit.any():
        return 0.0, float("nan")
    left, right = _voxel_ranges(at[hit], keys_sorted, cfg.surface_voxel_m, "xy")
    zs = [z_sorted[a:b][ids_sorted[a:b] != oid] for a, b in zip(left, right) if b > a]
    zs = np.concatenate(zs) if zs else np.zeros(0)
    return float(hit.mean()), float(np.median(zs)) if len(zs) else float("nan")


def _foreign_below(lo, hi, floor_z, oid, keys_sorted, ids_sorted, others_lo, others_hi, cfg: AmodalConfig) -> float:
    """The largest share, over slabs from a voxel above the floor up to the box's bottom, of sample points under the
    footprint of box [lo, hi] that fall in another object's Gaussians (labelled ones: unlabelled Gaussians there
    are legs or floor) or inside another object's box (others_lo / others_hi (K, 3))."""
    top = lo[2] - cfg.step_m * 0.5
    bottom = floor_z + cfg.surface_voxel_m
    if top <= bottom:
        return 0.0
    # A box under the footprint whose top is at (or just above) this one's bottom is what it rests on (a desk lamp
    # whose base the masks missed, on a desk seen only as its top): its share of the footprint counts too.
    under = (others_hi[:, 2] >= bottom) & (others_hi[:, 2] <= lo[2] + 2 * cfg.surface_voxel_m)
    foot = _slab_samples(lo, hi, 2, lo[2], cfg)[:, :2]
    worst = float(np.mean(np.any(np.all((foot[:, None] >= others_lo[under, None, :2].transpose(1, 0, 2))
                                        & (foot[:, None] <= others_hi[under, None, :2].transpose(1, 0, 2)), axis=2),
                                 axis=1))) if under.any() else 0.0
    for z in np.arange(top, bottom, -cfg.surface_voxel_m):
        pts = _slab_samples(lo, hi, 2, z, cfg)
        keys = _voxel_keys(pts, cfg.surface_voxel_m, False)
        left, right = _voxel_ranges(pts, keys_sorted, cfg.surface_voxel_m, False, keys=keys)
        hit = np.array([np.any((ids_sorted[a:b] != oid) & (ids_sorted[a:b] != 0)) for a, b in zip(left, right)])
        hit |= _inside_mask(pts, others_lo, others_hi)
        worst = max(worst, float(hit.mean()))
    return worst


def _covered(lo, hi, axis, sign, oid, keys_sorted, ids_sorted, cfg: AmodalConfig) -> bool:
    """Whether the next sideways slab of box [lo, hi] (along axis, sign) has a foreign surface right above the box's
    top (within support_clear_m) over at least support_share of it: the countertop over a cabinet."""
    face = hi[axis] if sign > 0 else lo[axis]
    pts = _slab_samples(lo, hi, axis, face + sign * cfg.step_m * 0.5, cfg)
    at = pts.copy()
    hit = np.zeros(len(at), bool)
    for dz in (0.25, 0.75):
        at[:, 2] = hi[2] + dz * cfg.support_clear_m
        hit |= _surface_hits(at, oid, keys_sorted, ids_sorted, cfg.surface_voxel_m, dilate="xy")
    return bool(hit.mean() >= cfg.support_share)


def _inside_mask(pts, los, his) -> np.ndarray:
    inside = np.zeros(len(pts), bool)
    for lo, hi in zip(los, his):
        inside |= np.all((pts >= lo) & (pts <= hi), axis=1)
    return inside


def _inside_share(pts, los, his) -> float:
    return float(_inside_mask(pts, los, his).mean())


def _hash(vox: np.ndarray) -> np.ndarray:
    v = vox.astype(np.int64) + (1 << 20)
    return (v[:, 0] << 42) | (v[:, 1] << 21) | v[:, 2]


def _slab_samples(lo, hi, axis, mid, cfg: AmodalConfig) -> np.ndarray:
    others = [a for a in range(3) if a != axis]
    grids = []
    for a in others:
        span = hi[a] - lo[a]
        grids.append(np.linspace(lo[a] + cfg.face_shrink * span, hi[a] - cfg.face_shrink * span, cfg.samples_per_axis))
    ga, gb = np.meshgrid(*grids, indexing="ij")
    pts = np.empty((ga.size, 3))
    pts[:, axis] = mid
    pts[:, others[0]] = ga.ravel()
    pts[:, others[1]] = gb.ravel()
    return pts


_NEIGHBOURS = np.array([(a, b, c) for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1)], np.int64)
_NEIGHBOURS_XY = _NEIGHBOURS[_NEIGHBOURS[:, 2] == 0]   # the 9 at the same height
_DILATION = {True: _NEIGHBOURS, "xy": _NEIGHBOURS_XY, False: np.zeros((1, 3), np.int64)}


def _surface_share(pts, oid, keys_sorted, ids_sorted, voxel_m, *, dilate: bool = True, skin=None) -> float:
    """Share of sample points with a foreign Gaussian in their voxel or a neighbouring one (surfaces are sampled
    sparsely, and a mirror 1 cm in front of its wall must still see the wall)."""
    return float(_surface_hits(pts, oid, keys_sorted, ids_sorted, voxel_m, dilate=dilate, skin=skin).mean())


def _voxel_keys(pts, voxel_m, dilate: bool | str) -> np.ndarray:
    """(M * D,) hashed keys of the D voxels of `_DILATION[dilate]` around each point pts (M, 3), point-major."""
    vox = np.floor(pts / voxel_m).astype(np.int64)
    return _hash((vox[:, None, :] + _DILATION[dilate][None]).reshape(-1, 3))


def _voxel_ranges(pts, keys_sorted, voxel_m, dilate: bool | str, *,
                  keys: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(M * D,) [left, right) ranges into keys_sorted of the D voxels of `_DILATION[dilate]` around each point
    pts (M, 3), point-major; keys: those voxels' `_voxel_keys`, when the caller has them already."""
    k = _voxel_keys(pts, voxel_m, dilate) if keys is None else keys
    return np.searchsorted(keys_sorted, k, side="left"), np.searchsorted(keys_sorted, k, side="right")


def _surface_hits(pts, oid, keys_sorted, ids_sorted, voxel_m, *, dilate: bool | str = True,
                  skin: np.ndarray | None = None) -> np.ndarray:
    """(M,) bool: the sample point has a foreign Gaussian in its voxel (or, dilate, a neighbouring one; "xy": a
    neighbour at the same height). skin: sorted voxel keys where unlabelled (id 0) Gaussians do not count."""
    keys = _voxel_keys(pts, voxel_m, dilate)
    left, right = _voxel_ranges(pts, keys_sorted, voxel_m, dilate, keys=keys)
    in_skin = np.isin(keys, skin) if skin is not None else np.zeros(len(left), bool)
    hit = np.zeros(len(left), bool)
    for i in np.flatnonzero(right > left):
        there = ids_sorted[left[i]:right[i]]
        hit[i] = np.any((there != oid) & (there != 0)) if in_skin[i] else np.any(there != oid)
    return hit.reshape(len(pts), -1).any(axis=1)
