"""Robot models: the shape that must stay clear of obstacles and the state space it moves in."""
from __future__ import annotations

import math
from dataclasses import dataclass

from ._errors import PlannerInputError


@dataclass(frozen=True)
class RobotModel:
    """A robot the planner plans for.

    kind: "aerial" (a sphere of radius_m moving in 3D; state (x, y, z)) or "ground" (a vertical cylinder of
    radius_m standing on the floor; state (x, y); the column from floor + z_min_m to floor + z_max_m must be free).
    floor_z_m: world z of the floor for ground robots; None = detected from the map (lowest dense z-layer).
    height_m: height above the floor of the ground robot's reported waypoints (its reference point).
    Build with `RobotModel.aerial(...)` / `RobotModel.ground(...)`.
    """

    kind: str
    radius_m: float
    z_min_m: float = 0.0
    z_max_m: float = 0.0
    height_m: float = 0.0
    floor_z_m: float | None = None

    def __post_init__(self) -> None:
        if self.kind not in ("aerial", "ground"):
            raise PlannerInputError("RobotModel.kind", f"must be 'aerial' or 'ground', got {self.kind!r}")
        for name in ("radius_m", "z_min_m", "z_max_m", "height_m"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise PlannerInputError(f"RobotModel.{name}", f"must be a finite number >= 0, got {v!r}")
        if self.floor_z_m is not None and not math.isfinite(self.floor_z_m):
            raise PlannerInputError("RobotModel.floor_z_m", f"must be finite or None, got {self.floor_z_m!r}")
        if self.kind == "ground":
            if self.z_max_m <= self.z_min_m:
                raise PlannerInputError("RobotModel.ground", f"z_max_m ({self.z_max_m}) must exceed z_min_m ({self.z_min_m})")
            if not self.z_min_m <= self.height_m <= self.z_max_m:
                raise PlannerInputError("RobotModel.ground",
                                        f"height_m ({self.height_m}) must lie in [z_min_m, z_max_m] = [{self.z_min_m}, {self.z_max_m}]")

    @property
    def dim(self) -> int:
        """Dimension of the planning state space: 3 (aerial) or 2 (ground)."""
        return 3 if self.kind == "aerial" else 2

    @staticmethod
    def aerial(*, radius_m: float = 0.15) -> "RobotModel":
        """A flying robot: a sphere of `radius_m` metres, moving freely in 3D."""
        return RobotModel(kind="aerial", radius_m=float(radius_m))

    @staticmethod
    def ground(*, radius_m: float = 0.2, z_min_m: float = 0.05, z_max_m: float = 1.5,
               height_m: float | None = None, floor_z_m: float | None = None) -> "RobotModel":
        """A wheeled robot: a cylinder of `radius_m` occupying [floor + z_min_m, floor + z_max_m].

        height_m: height above the floor of the waypoints it gets (default z_min_m, i.e. at its base).
        floor_z_m: world z of the floor; None = detected from the map.
        """
        return RobotModel(kind="ground", radius_m=float(radius_m), z_min_m=float(z_min_m), z_max_m=float(z_max_m),
                          height_m=float(z_min_m if height_m is None else height_m),
                          floor_z_m=None if floor_z_m is None else float(floor_z_m))
