"""The root error of the planner package; each subclass builds its own message."""
from __future__ import annotations

from schemas import GoslamError, UserInputError


class PlannerError(GoslamError):
    """Root of every error the planner raises on purpose."""


class PlannerInputError(PlannerError, UserInputError):
    """Bad input (points, bounds, a start, a goal box, a config value): the CLI exits 2."""

    def __init__(self, what: str, problem: str) -> None:
        super().__init__(f"{what}: {problem}")
        self.what = what
        self.problem = problem
