"""Synthetic scenes for tests and benchmarks; the product never imports these.

- `slam_scene`: a textured box room rendered by exact ray casts (`render_frame`, `trajectory`, `default_intrinsics`).
- `fuse_scene`: analytic shapes seen by orbiting cameras, with perfect or perturbed detections, for fusion tests.

(The simulator behind `mapper simulate`, `mapper.sim`, is product code: it writes contract logs.)
"""
