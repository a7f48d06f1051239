"""`mapper simulate`: render a scene and write every contract topic through mapper.ingest.LogWriter."""
from __future__ import annotations

import sys
from pathlib import Path

from ._errors import SimulateOptionError
from ._layouts import make_scene
from ._render import intrinsics_for, render_frames
from ._scene import ground_truth_objects
from ._sensor import DEPTH_FRAME, SensorTraits
from ._walk import scene_trajectory

COLOR_FORMATS = ("rgb8", "bgr8", "jpeg", "png")
DEPTH_FORMATS = ("16UC1", "32FC1")
MAX_SIDE = 4096


def check_options(*, frames: int, width: int, height: int, color_format: str = "rgb8",
                  depth_format: str = "16UC1") -> None:
    """Raise SimulateOptionError (an InputError) for an option out of range."""
    if not isinstance(frames, int) or frames < 1:
        raise SimulateOptionError("frames", frames, "need an integer >= 1")
    for name, v in (("width", width), ("height", height)):
        if not isinstance(v, int) or not 8 <= v <= MAX_SIDE:
            raise SimulateOptionError(name, v, f"need an integer in [8, {MAX_SIDE}]")
    if color_format not in COLOR_FORMATS:
        raise SimulateOptionError("color_format", color_format, f"choose one of {', '.join(COLOR_FORMATS)}")
    if depth_format not in DEPTH_FORMATS:
        raise SimulateOptionError("depth_format", depth_format, f"choose one of {', '.join(DEPTH_FORMATS)}")


def simulate_log(name: str, out, *, frames: int = 300, width: int = 160, height: int = 120, seed: int = 0,
                 depth_noise: bool = False, color_format: str = "rgb8", depth_format: str = "16UC1",
                 progress: bool | None = None, path: str | None = None,
                 traits: SensorTraits | None = None) -> Path:
    """Render scene `name` and write it to the MCAP log `out` (atomically: LogWriter renames a temp file).

    Topics: colour (`color_format`), depth (`depth_format`, 16UC1 millimetres by default), camera_info per frame,
    /tf map -> camera_color_optical_frame ground-truth poses, instance images, labels JSON per frame and
    /groundtruth/objects once. `path` names the camera path ("loop", "person"; None = the scene's default).
    `progress=None` shows a bar only when stderr is a terminal.
    `traits` (SensorTraits, default all off) adds real-sensor traits; with an unregistered depth camera the depth
    images are in camera_depth_optical_frame, with their own CameraInfo on /camera/depth/camera_info and the
    colour <- depth extrinsic on /tf_static, as realsense-ros writes them without align_depth.
    Returns the written path.
    """
    check_options(frames=frames, width=width, height=height, color_format=color_format, depth_format=depth_format)
    if traits is not None and not isinstance(traits, SensorTraits):
        raise SimulateOptionError("traits", type(traits).__name__, "expected a mapper.sim.SensorTraits")
    if depth_noise and traits is not None and traits.noise_model is not None:
        raise SimulateOptionError("depth_noise", depth_noise,
                                  f"--depth-noise and the {traits.noise_model} noise model exclude each other")
    scene = make_scene(name, seed=seed)     # raises UnknownSceneError before any file is touched
    scene_trajectory(scene, 1, path)        # raises SimulateOptionError for an unknown or missing path
    from mapper.ingest import CAMERA_FRAME, LogWriter, Topics

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    intr = intrinsics_for(width=width, height=height)
    gt = ground_truth_objects(scene)
    show = sys.stderr.isatty() if progress is None else progress
    from tqdm import tqdm

    # LogWriter is atomic (temp file renamed on a clean exit, removed on an exception).
    with LogWriter(out) as writer:
        it = render_frames(scene, frames=frames, width=width, height=height, seed=seed, depth_noise=depth_noise,
                           path=path, traits=traits)
        for k, f in enumerate(tqdm(it, total=frames, desc=f"simulate {name}", unit="frame", disable=not show)):
            if k == 0:
                writer.write_ground_truth(gt, stamp_ns=f.stamp_ns)
                if f.depth_intrinsics is not None:
                    writer.write_transform(CAMERA_FRAME, DEPTH_FRAME, traits.rig.color_from_depth,
                                           stamp_ns=f.stamp_ns, static=True)
            writer.write_camera_info(intr, stamp_ns=f.stamp_ns)
            if f.depth_intrinsics is not None:
                writer.write_camera_info(f.depth_intrinsics, stamp_ns=f.stamp_ns, topic=Topics().depth_camera_info,
                                         frame_id=DEPTH_FRAME)
            writer.write_frame(stamp_ns=f.stamp_ns, rgb=f.rgb, depth_m=f.depth_m,
                               world_from_camera=f.world_from_camera, instances=f.instances,
                               labels=dict(f.labels), color_format=color_format, depth_format=depth_format,
                               depth_frame_id=DEPTH_FRAME if f.depth_intrinsics is not None else CAMERA_FRAME)
    return out
