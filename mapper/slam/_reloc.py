"""Relocalisation: a global guess of the motion between two RGB-D frames when the local alignment cannot find it.

The dense alignment (`_align.py`) refines a guess within a few centimetres and degrees of the truth. A log with
dropped frames (or a fast turn) moves further than that between two frames, the constant-velocity guess is wrong,
and the alignment is refused. Then both frames' points are matched by their FPFH geometry descriptors and RANSAC
finds the rigid motion most matches agree on (open3d's feature-based global registration); the dense alignment
refines each hypothesis. `choose` then picks among those fits and the refused one from the guess: in a room, flat
walls let several poses fit the geometry equally well (80 cm apart along a wall, 83-96% inliers each), and only
the texture tells them apart.

Frames: both clouds in their own camera frame; the result is reference_from_source, like `align`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from ._align import AlignResult, RgbdPyramid
from ._open3d import serial_open3d


@dataclass(frozen=True)
class RelocConfig:
    voxel_m: float = 0.03            # cloud resolution for descriptors and RANSAC (FPFH radius 5x, normals 2.5x)
    max_iterations: int = 100_000    # RANSAC hypotheses per try (it stops earlier at 99.9% confidence)
    tries: int = 3                   # RANSAC runs with different seeds; the alignment refines each result
    max_photometric: float = 0.025   # a relocalised fit is trusted only if its median intensity residual (gray,
                                     # 0-1) is this low: right fits measured 0.0007-0.02, fits slid along a wall or
                                     # RANSAC's wrong guesses 0.027-0.089 (the loops at every 12th frame)


_MIN_POINTS = 30   # fewer voxels than this (an empty or nearly empty frame) cannot be matched


def _cloud(pyramid: RgbdPyramid, voxel_m: float):
    """(voxelised cloud, FPFH features) of the finest level's valid points, or None when there are too few."""
    import open3d as o3d

    level = pyramid.levels[min(pyramid.levels)]     # the finest level
    pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(level.points, np.float64)))
    pc = pc.voxel_down_sample(voxel_m)
    if len(pc.points) < _MIN_POINTS:
        return None
    pc.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=2.5 * voxel_m, max_nn=30))
    features = o3d.pipelines.registration.compute_fpfh_feature(
        pc, o3d.geometry.KDTreeSearchParamHybrid(radius=5.0 * voxel_m, max_nn=100))
    return pc, features


def motion_hypotheses(source: RgbdPyramid, reference: RgbdPyramid, config: RelocConfig = RelocConfig(), *,
                      seed: int = 0) -> list[np.ndarray]:
    """reference_from_source (4, 4) candidates, one per RANSAC try (fewer when a cloud is too small to match)."""
    with serial_open3d():    # reproducible: RANSAC's threads share one generator
        return _motion_hypotheses(source, reference, config, seed)


def _motion_hypotheses(source: RgbdPyramid, reference: RgbdPyramid, config: RelocConfig, seed: int) -> list[np.ndarray]:
    import open3d as o3d

    reg = o3d.pipelines.registration
    src, ref = _cloud(source, config.voxel_m), _cloud(reference, config.voxel_m)
    if src is None or ref is None:
        return []
    (src, src_f), (ref, ref_f) = src, ref
    dist = 1.5 * config.voxel_m
    out = []
    for k in range(config.tries):
        o3d.utility.random.seed(seed + k)   # reproducible builds
        res = reg.registration_ransac_based_on_feature_matching(
            src, ref, src_f, ref_f, True, dist, reg.TransformationEstimationPointToPoint(False), 3,
            [reg.CorrespondenceCheckerBasedOnEdgeLength(0.9), reg.CorrespondenceCheckerBasedOnDistance(dist)],
            reg.RANSACConvergenceCriteria(config.max_iterations, 0.999))
        if res.fitness > 0:
            out.append(np.asarray(res.transformation, np.float64).copy())
    return out


def choose(candidates: Sequence[AlignResult], photometric_error: Callable[[AlignResult], float],
           config: RelocConfig = RelocConfig()) -> AlignResult | None:
    """The fit to keep among the refused fit from the constant-velocity guess and the fits from global guesses, or
    None. A fit is eligible if it converged (well posed, enough inliers; however far it moved from where it
    started, since a wrong guess is why we are here) and matches the texture: photometric error <=
    max_photometric. The eligible fit with the lowest photometric error wins."""
    best, best_error = None, config.max_photometric
    for r in candidates:
        if r.converged:
            error = photometric_error(r)
            if error <= best_error:
                best, best_error = r, error
    return best
