"""Shared by the simulator tests: how big each object gets along a camera path."""
from __future__ import annotations

import numpy as np

from mapper.sim import Renderer


def best_pixel_counts(scene, poses, intr) -> dict[int, int]:
    """{object id: the most pixels it covers in any of `poses` (N, 4, 4) world_from_camera} at `intr`; 0 if never
    seen."""
    renderer = Renderer(scene)
    best = {o.id: 0 for o in scene.objects}
    for pose in poses:
        ids, counts = np.unique(renderer.cast(pose, intr).instances, return_counts=True)
        for i, c in zip(ids, counts):
            if i:
                best[int(i)] = max(best[int(i)], int(c))
    return best
