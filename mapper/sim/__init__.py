"""Procedural RGB-D scene simulator behind `mapper simulate` (Replica-like office, living room, bedroom; cluttered
real-scale kitchen, open office and apartment, _clutter).

Rooms are composed of open3d primitive meshes (one instance id per object, 0 for floor/walls/ceiling), ray cast
on the CPU with `open3d.t.geometry.RaycastingScene`, coloured with view-consistent procedural textures and
Lambertian light, along a smooth hand-held loop.

Instance ids: objects are 1..N (per scene, in `Scene.objects` order); floor, walls and ceiling are 0 ("none"),
so they carry no label and are not in the ground truth. World frame: z-up metres, origin at a floor corner. `simulate_log` writes every contract topic through
`mapper.ingest.LogWriter`.
"""
from ._errors import SimulateOptionError, UnknownSceneError
from ._layouts import ALL_SCENES, CLUTTERED_SCENES, SCENES, make_scene
from ._log import simulate_log
from ._render import Renderer, SimFrame, intrinsics_for, kinect_noise, render_frames
from ._scene import (CameraPath, GroundTruthBox, Light, Material, Part, Scene, SceneObject, Stop, WalkPath,
                     ground_truth_objects)
from ._sensor import (NOISE_MODELS, RIGS, SensorRig, SensorTraits, exposure_gains, forward_register,
                      forward_register_reference, kinect_v1_noise, realsense_d435_noise)
from ._trajectory import camera_trajectory
from ._walk import PATHS, person_trajectory, scene_trajectory

__all__ = [
    "ALL_SCENES", "CLUTTERED_SCENES", "PATHS", "SCENES", "CameraPath", "GroundTruthBox", "Light", "Material", "Part", "Renderer", "Scene", "SceneObject",
    "SimFrame", "SimulateOptionError", "UnknownSceneError", "camera_trajectory", "ground_truth_objects",
    "Stop", "WalkPath", "intrinsics_for", "kinect_noise", "make_scene", "person_trajectory", "render_frames",
    "scene_trajectory", "simulate_log",
    "NOISE_MODELS", "RIGS", "SensorRig", "SensorTraits", "exposure_gains", "forward_register",
    "forward_register_reference", "kinect_v1_noise", "realsense_d435_noise",
]
