"""The root error of splatraster; each subclass builds its own message."""
from __future__ import annotations

from schemas import GoslamError, UserInputError


class RasterError(GoslamError):
    """Root of every error the rasterizer raises on purpose."""


class RasterBackendError(RasterError, UserInputError):
    """An unknown or unavailable rasterizer backend was requested (by argument or GOSLAM_RASTER)."""

    def __init__(self, what: str) -> None:
        super().__init__(f"rasterizer backend: {what}")


class NativeRasterError(RasterError, ValueError):
    """Input the native rasterizer cannot take (wrong device, shape or dtype)."""

    def __init__(self, what: str) -> None:
        super().__init__(f"native rasterizer: {what}")
