"""Errors and warnings of log ingest; every error is an InputError (the CLI exits 2) and builds its own message."""
from __future__ import annotations

from .._errors import InputError


class IngestError(InputError):
    """Root of the ingest errors: something is wrong with a log or a dataset folder."""


class NotMcapError(IngestError):
    def __init__(self, path, detail: str) -> None:
        self.path = str(path)
        self.detail = detail
        super().__init__(f"{path} is not an MCAP log: {detail}")


class LogNotFoundError(IngestError):
    def __init__(self, path) -> None:
        self.path = str(path)
        super().__init__(f"log {path} does not exist or is not a file")


class MissingTopicError(IngestError):
    def __init__(self, topic: str, *, what: str = "", hint: str = "") -> None:
        self.topic = topic
        msg = f"log has no topic {topic}"
        if what:
            msg += f" ({what})"
        if hint:
            msg += f"; {hint}"
        super().__init__(msg)


class WrongTopicTypeError(IngestError):
    def __init__(self, topic: str, *, expected: str, actual: str) -> None:
        self.topic, self.expected, self.actual = topic, expected, actual
        super().__init__(f"topic {topic} has type {actual}, expected {expected}")


class CorruptLogError(IngestError):
    def __init__(self, offset: int, detail: str, *, path=None) -> None:
        self.offset = int(offset)
        self.detail = detail
        where = f"{path}: " if path is not None else ""
        super().__init__(f"{where}corrupt log at byte offset {offset}: {detail}")


class UnsupportedEncodingError(IngestError):
    def __init__(self, topic: str, encoding: str, *, supported=()) -> None:
        self.topic, self.encoding = topic, encoding
        msg = f"topic {topic} has unsupported encoding {encoding!r}"
        if supported:
            msg += f" (supported: {', '.join(supported)})"
        super().__init__(msg)


class ImageSizeMismatchError(IngestError):
    def __init__(self, topic_a: str, size_a: tuple[int, int], topic_b: str, size_b: tuple[int, int],
                 *, detail: str = "") -> None:
        self.topic_a, self.size_a, self.topic_b, self.size_b = topic_a, tuple(size_a), topic_b, tuple(size_b)
        msg = (f"image size mismatch: {topic_a} is {size_a[0]}x{size_a[1]} but {topic_b} is "
               f"{size_b[0]}x{size_b[1]} (width x height)")
        if detail:
            msg += f"; {detail}"
        super().__init__(msg)


class NoPairedFramesError(IngestError):
    def __init__(self, color_topic: str, color_count: int, depth_topic: str, depth_count: int, tol_ms: float) -> None:
        self.color_topic, self.depth_topic = color_topic, depth_topic
        super().__init__(f"no colour image on {color_topic} ({color_count} messages) has a depth image on "
                         f"{depth_topic} ({depth_count} messages) within {tol_ms:g} ms of its header.stamp")


class BadMessageError(IngestError):
    """A message that decodes but whose content is unusable (bad JSON, uncalibrated camera_info...)."""

    def __init__(self, topic: str, detail: str) -> None:
        self.topic, self.detail = topic, detail
        super().__init__(f"bad message on {topic}: {detail}")


class BadOptionError(IngestError):
    def __init__(self, name: str, value, reason: str) -> None:
        self.name, self.value = name, value
        super().__init__(f"bad {name} {value!r}: {reason}")


class DatasetError(IngestError):
    """A dataset folder (TUM, Replica) that lacks a file or holds a malformed one."""

    def __init__(self, path, detail: str) -> None:
        self.path = str(path)
        self.detail = detail
        super().__init__(f"{path}: {detail}")


class UnknownFrameError(IngestError):
    """--world-frame / --camera-frame names a frame the log's tf tree does not hold (or cannot reach)."""

    def __init__(self, flag: str, frame: str, frames, *, detail: str = "") -> None:
        self.flag, self.frame = flag, frame
        listed = ", ".join(frames) if frames else "none (the log has no /tf or /tf_static)"
        why = detail or "the tf tree has no such frame"
        super().__init__(f"{flag} {frame}: {why}; tf frames in the log: {listed}")


class DistortionError(IngestError):
    """A CameraInfo whose lens distortion cannot be undistorted here (it is never ignored)."""

    def __init__(self, topic: str, detail: str) -> None:
        self.topic, self.detail = topic, detail
        super().__init__(f"camera_info on {topic}: {detail}; record rectified images (image_proc's image_rect) "
                         f"or convert them first")


class DepthFrameError(IngestError):
    """Depth in another optical frame than colour that cannot be registered to it."""

    def __init__(self, topic: str, depth_frame: str, color_frame: str, reason: str) -> None:
        self.topic, self.depth_frame, self.color_frame = topic, depth_frame, color_frame
        super().__init__(f"depth on {topic} is in frame {depth_frame}, colour in {color_frame}, and it cannot be "
                         f"registered: {reason}; or record depth aligned to colour (realsense-ros: "
                         f"align_depth.enable:=true, topic .../aligned_depth_to_color/image_raw)")


class LogDamageWarning(UserWarning):
    """Kept for callers that import it; damage is now reported through the `mapper.ingest` logger."""
