"""Test helper: exact depth images of axis-aligned solid boxes (the synthetic rooms' ground truth), ray-box slabs."""
import numpy as np
from mapstore import look_at  # noqa: F401  (the tests import it from here)



def render_depth(solids, world_from_camera, fx, fy, cx, cy, width, height) -> np.ndarray:
    """(H, W) float32 optical-axis depth of the nearest box face along each pixel's ray (0 = no hit)."""
    u, v = np.meshgrid(np.arange(width, dtype=np.float64), np.arange(height, dtype=np.float64))
    d_cam = np.stack([(u - cx) / fx, (v - cy) / fy, np.ones_like(u)], -1).reshape(-1, 3)
    rot, o = world_from_camera[:3, :3], world_from_camera[:3, 3]
    d = d_cam @ rot.T                     # t along d is the optical depth (d_cam has z = 1)
    best = np.full(len(d), np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / d
        for lo, hi in solids:
            t0 = (np.asarray(lo) - o) * inv
            t1 = (np.asarray(hi) - o) * inv
            tn = np.nanmax(np.minimum(t0, t1), axis=1)
            tf = np.nanmin(np.maximum(t0, t1), axis=1)
            hit = (tf >= tn) & (tn > 1e-6)
            best = np.where(hit & (tn < best), tn, best)
    return np.where(np.isfinite(best), best, 0.0).reshape(height, width).astype(np.float32)
