"""SplaTAM-style RGB-D SLAM over a stream of frames: init, track, densify, map, prune, keyframes.

    slam = SplatSlam(intrinsics, config, device="cpu")
    for f in frames:
        stats = slam.process(index=f.index, stamp_ns=f.stamp_ns, rgb=f.rgb, depth_m=f.depth_m,
                             world_from_camera=f.world_from_camera)   # the log pose: anchor / --poses log
    slam.poses  # list of (4, 4) world_from_camera, one per processed frame
    slam.gaussians.to_splats()

Per frame (after the first): constant-velocity guess -> tracking (dense RGB-D alignment to the previous frame and to
the oldest keyframe that sees most of the view, with SplaTAM's splat-loss gradient descent where that fails; or the
log pose with use_log_poses) ->
densification at that pose -> every `mapping.every_n_frames` a mapping round over the current frame, the last
keyframe and the best-overlap keyframes -> pruning (with `mapping.densify_between_rounds = false` the frames between
rounds do no map work at all: densification and clearing happen at the round's frames only). Every `keyframes.every_n_frames`-th frame becomes a keyframe;
`on_keyframe(KeyframeData)` is called once per keyframe (the build streams it to the map writer).

With `mapping.lr_exposure` > 0 every keyframe but the first (the gauge) has an exposure, a per-channel affine colour
[gain; bias] (2, 3) fitted with the map (mapper/slam/_mapping.py): it starts from a per-channel gain (mean of the
frame over mean of the map's render at its pose, `fit_exposure`), seeds the frame's new Gaussians in the gauge's colours, and is optimised in
every round the keyframe takes part in. `keyframe_exposure(slot)` reads it.

With concurrent_mapping=True a frame's map work (densify, mapping round, pruning) runs on a worker thread
(`_pipeline.MapWorker`) while the caller tracks the next frame; the result is the same as inline (the tracker
reads the map only in its splat-loss fallback, which waits for the worker). Call `finish_mapping()` before reading
`gaussians` directly.
"""
from __future__ import annotations

import dataclasses
import functools
import time
from collections import OrderedDict
from dataclasses import dataclass
from typing import Callable

import numpy as np
import torch

from mapstore import invert_pose

from .._errors import InputError
from ._align import AlignConfig, RgbdPyramid, align, gray_from_rgb, photometric_error, pyramid_strides
from ._config import SlamConfig
from ._gaussians import GaussianMap
from ._keyframes import KeyframeData, KeyframeStore
from ._loop import LoopCloser
from ._mapping import (View, clear_view, densify, fit_exposure, frame_tensors, identity_exposure, optimise_map,
                       prune)
from ._pipeline import MapWorker
from ._pose import orthonormalized
from ._reloc import RelocConfig, choose, motion_hypotheses
from ._tracking import constant_velocity_guess, track_frame


class MissingPoseError(InputError):
    def __init__(self, index: int) -> None:
        super().__init__(f"frame {index} has no /tf pose, but --poses log needs one for every frame")


@dataclass(frozen=True)
class FrameStats:
    index: int
    stamp_ns: int
    world_from_camera: np.ndarray     # (4, 4) float64
    tracking_loss: float              # splat loss of the tracked pose; nan when gradient descent did not run
    align_rms_m: float                # RMS point-to-plane residual of the RGB-D alignment; nan when not aligned
    tracking_fallback: bool           # the RGB-D alignment failed and the splat gradient descent tracked the frame
    relocalized: bool                 # the alignment from the guess was refused and relocalisation kept a fit
    mapping_loss: float               # nan when no mapping round ran
    gaussians: int
    added: int
    pruned: int
    keyframe_slot: int | None
    tracking_s: float
    mapping_s: float                  # map work finished during this call (with concurrent mapping: the worker's)
    mapped_index: int | None = None   # the frame mapping_loss / gaussians / added / pruned describe: this one, or
                                      # with concurrent mapping the latest one the worker finished (None: none yet)


@dataclass(frozen=True)
class _MapWork:
    """What one frame's map work did (densify, mapping round, pruning)."""

    index: int
    mapping_loss: float
    gaussians: int
    added: int
    pruned: int
    seconds: float
    cpu_seconds: float                # the CPU time of the thread that did it (less sensitive to a shared machine)


class SplatSlam:
    def __init__(self, intrinsics, config: SlamConfig, *, device: str | torch.device = "cpu",
                 backend: str | None = None, use_log_poses: bool = False,
                 on_keyframe: Callable[[KeyframeData], None] | None = None, concurrent_mapping: bool = False) -> None:
        self.intrinsics = intrinsics
        self.config = config
        self.device = torch.device(device)
        self.use_log_poses = use_log_poses
        self.on_keyframe = on_keyframe
        self.gaussians = GaussianMap(device=self.device, backend=backend)
        self.keyframes = KeyframeStore(cache_in_memory=config.keyframes.cache_in_memory,
                                       max_scored=config.keyframes.max_scored)
        self.poses: list[np.ndarray] = []
        self.stamps_ns: list[int] = []
        self.frame_indices: list[int] = []
        self.scene_radius_m = 0.0
        self.tracking_fallbacks = 0       # frames the RGB-D alignment could not track
        self.relocalizations = 0          # frames it tracked only from a global (relocalisation) guess
        self._previous: tuple[np.ndarray, RgbdPyramid] | None = None   # last frame's pose and pyramid
        self._keyframe_pyramids: OrderedDict[int, RgbdPyramid] = OrderedDict()
        # This frame's keyframe re-alignment, when tracking took it: (keyframe slot, keyframe_from_camera (4, 4)).
        # Loop closure keeps it as a pose-graph edge when the frame becomes a keyframe.
        self.keyframe_snap: tuple[int, np.ndarray] | None = None
        self._align_config = AlignConfig(levels=pyramid_strides(intrinsics.width, intrinsics.height),
                                         color_weight=config.tracking.align_color_weight,
                                         affine_brightness=config.tracking.align_affine_brightness)
        tc = config.tracking
        self._reloc_config = RelocConfig(voxel_m=tc.reloc_voxel_m, tries=tc.reloc_tries,
                                         max_photometric=tc.reloc_max_photometric)
        # Loop closure (mapper/slam/_loop.py): per keyframe; may move every pose and Gaussian.
        self.loop_closer = LoopCloser(config.loop, self._align_config, self._reloc_config, config.seed) \
            if config.loop.enabled and config.tracking.align == "rgbd" and not use_log_poses else None
        torch.manual_seed(config.seed)
        self._worker = MapWorker() if concurrent_mapping else None
        self._last_map: _MapWork | None = None
        self.mapping_seconds = 0.0        # map work finished so far, seconds (worker thread time with concurrency)
        self.mapping_cpu_seconds = 0.0    # ... its CPU seconds (thread CPU time of whichever thread did it)
        # keyframe slot -> exposure (2, 3) [gain; bias] on the map device (lr_exposure > 0; slot 0 is the gauge and
        # never listed). Read and written by the map work only (which may be the worker thread), in frame order.
        self._exposures: dict[int, torch.Tensor] = {}

    def _t(self, pose: np.ndarray) -> torch.Tensor:
        return torch.as_tensor(pose, dtype=self.gaussians.dtype, device=self.device)

    def _view(self, rgb: np.ndarray, depth: np.ndarray, world_from_camera: np.ndarray) -> View:
        t_rgb, t_depth = frame_tensors(rgb, depth, device=self.device)
        return View(t_rgb, t_depth, self._t(invert_pose(world_from_camera)))

    def process(self, *, index: int, stamp_ns: int, rgb: np.ndarray, depth_m: np.ndarray,
                world_from_camera: np.ndarray | None = None, instances: np.ndarray | None = None,
                labels=None) -> FrameStats:
        """Add one frame. rgb (H, W, 3) uint8, depth_m (H, W) float metres (0 invalid), at the intrinsics' size.

        world_from_camera: the log's pose if it has one (anchors frame 0; is the pose with use_log_poses).
        instances / labels: optional simulator annotations, kept with the frame if it becomes a keyframe.
        """
        cfg = self.config
        h, w = self.intrinsics.height, self.intrinsics.width
        if rgb.shape != (h, w, 3) or depth_m.shape != (h, w):
            raise InputError(f"frame {index}: rgb {rgb.shape} / depth {depth_m.shape} do not match the "
                             f"{w}x{h} intrinsics")
        n = len(self.poses)
        t_rgb, t_depth = frame_tensors(rgb, depth_m, device=self.device)
        track_loss = align_rms = float("nan")
        fallback = relocalized = False
        seconds_before = self.mapping_seconds
        t0 = time.perf_counter()
        pyramid = None
        self.keyframe_snap = None
        if cfg.tracking.align == "rgbd" and not self.use_log_poses:
            pyramid = RgbdPyramid.build(np.where(np.isfinite(depth_m), depth_m, 0.0), gray_from_rgb(rgb),
                                        self.intrinsics, self._align_config.levels,
                                        smooth_radius_px=cfg.tracking.align_smooth_px)
        if n == 0:
            pose = np.asarray(world_from_camera, np.float64).copy() if world_from_camera is not None else np.eye(4)
            valid = t_depth[t_depth > 0]
            self.scene_radius_m = float(valid.max()) / 2 if valid.numel() else 0.0
        elif self.use_log_poses:
            if world_from_camera is None:
                raise MissingPoseError(index)
            pose = np.asarray(world_from_camera, np.float64).copy()
        else:
            guess = constant_velocity_guess(self.poses) if cfg.tracking.constant_velocity else self.poses[-1].copy()
            aligned = False
            if pyramid is not None:
                pose, aligned, align_rms, relocalized = self._align(pyramid, depth_m, guess)
                fallback = not aligned
                self.relocalizations += int(relocalized)
                self.tracking_fallbacks += int(fallback)
            if not aligned or cfg.tracking.refine_after_align:
                self._wait_for_map()      # the splat loss reads the map: it must hold every earlier frame
                tr = track_frame(self.gaussians, t_rgb, t_depth, pose if aligned else guess, self.intrinsics,
                                 cfg.tracking)
                pose, track_loss = tr.world_from_camera, tr.loss
        t1 = time.perf_counter()
        if self.use_log_poses and world_from_camera is None:
            raise MissingPoseError(index)

        t_views, c_views = time.perf_counter(), time.thread_time()
        # The keyframe images of the mapping round are read here, on the caller's thread: the store is not shared.
        views = self._mapping_views(n, t_depth, pose) if n and n % cfg.mapping.every_n_frames == 0 else []
        self.mapping_seconds += time.perf_counter() - t_views
        self.mapping_cpu_seconds += time.thread_time() - c_views
        if n == 0 or n % cfg.mapping.every_n_frames == 0 or cfg.mapping.densify_between_rounds:
            # A frame with no map work submits nothing, so it does not wait for the round in flight either: the
            # round overlaps the tracking of every frame up to the next mapping frame (the map trails tracking by
            # fewer than every_n_frames frames), and the map goes through the same states in the same order.
            work = functools.partial(self._map_frame, n, int(index), pose, t_rgb, t_depth, views)
            self._finished(work() if self._worker is None else self._worker.submit(work))

        slot = None
        if n % cfg.keyframes.every_n_frames == 0:
            kf = self.keyframes.add(frame_index=index, stamp_ns=stamp_ns, world_from_camera=pose, rgb=rgb,
                                    depth_m=depth_m, instances=instances, labels=labels)
            slot = kf.slot
            if pyramid is not None:
                self._keep_keyframe_pyramid(slot, pyramid)
            if self.on_keyframe is not None:
                self.on_keyframe(kf)
        if pyramid is not None:
            self._previous = (pose, pyramid)
        self.poses.append(pose)
        self.stamps_ns.append(int(stamp_ns))
        self.frame_indices.append(int(index))
        if self.loop_closer is not None and slot is not None:
            self._wait_for_map()      # the Gaussians it moves must hold every frame up to this one
            t_loop, c_loop = time.perf_counter(), time.thread_time()
            self.loop_closer.on_keyframe(self, slot, pyramid)
            pose = self.poses[-1]
            self.mapping_seconds += time.perf_counter() - t_loop   # loop closure counts as map work
            self.mapping_cpu_seconds += time.thread_time() - c_loop
        m = self._last_map
        return FrameStats(index=index, stamp_ns=int(stamp_ns), world_from_camera=pose, tracking_loss=track_loss,
                          align_rms_m=align_rms, tracking_fallback=fallback, relocalized=relocalized,
                          mapping_loss=m.mapping_loss if m else float("nan"), gaussians=m.gaussians if m else 0,
                          added=m.added if m else 0, pruned=m.pruned if m else 0, keyframe_slot=slot,
                          tracking_s=t1 - t0, mapping_s=self.mapping_seconds - seconds_before,
                          mapped_index=m.index if m else None)

    def _mapping_views(self, n: int, t_depth: torch.Tensor, pose: np.ndarray) -> list[View]:
        """The keyframe views of frame n's mapping round (the current frame's own view is added by the job)."""
        cfg = self.config
        chosen: list[int] = []
        if len(self.keyframes):
            chosen.append(len(self.keyframes) - 1)           # the latest keyframe always takes part
        chosen += self.keyframes.best_overlap(
            t_depth, pose, self.intrinsics, k=cfg.mapping.window_size - 1 - len(chosen),
            samples=cfg.mapping.overlap_samples, exclude=set(chosen), seed=cfg.seed + n)
        views = []
        for slot in chosen:
            kf = self.keyframes.get(slot)
            views.append(dataclasses.replace(self._view(kf.rgb, kf.depth_m, kf.world_from_camera), slot=slot))
        return views

    def _map_frame(self, n: int, index: int, pose: np.ndarray, t_rgb: torch.Tensor, t_depth: torch.Tensor,
                   keyframe_views: list[View]) -> _MapWork:
        """Frame n's map work at its tracked pose: seed the map (n = 0) or densify, the mapping round over the frame
        and `keyframe_views` when n is a mapping frame, pruning. May run on the worker thread: touches only the
        Gaussians and its arguments."""
        cfg = self.config
        t0, c0 = time.perf_counter(), time.thread_time()
        map_loss = float("nan")
        pruned = 0
        cam_from_world = self._t(invert_pose(pose))
        self.gaussians.anchor_keyframe = n // cfg.keyframes.every_n_frames   # this frame's keyframe or the last
        if n == 0:
            from ._gaussians import seed_gaussians

            ic = cfg.init
            new = seed_gaussians(t_rgb, t_depth, self._t(pose), self.intrinsics, torch.ones_like(t_depth, dtype=torch.bool),
                                 subsample_px=ic.subsample_px, scale_factor=ic.scale_factor,
                                 opacity_logit=ic.opacity_logit, max_depth_m=ic.max_depth_m,
                                 edge_rel=cfg.densify.edge_mask_rel)
            self.gaussians.add(*new)
            added = int(new[0].shape[0])
            views = [View(t_rgb, t_depth, cam_from_world)]
            map_loss, _ = optimise_map(self.gaussians, views, self.intrinsics, cfg.mapping,
                                       iterations=cfg.mapping.first_frame_iterations)
            pruned = prune(self.gaussians, cfg.prune, scene_radius_m=self.scene_radius_m)
        else:
            pruned = clear_view(self.gaussians, t_depth, cam_from_world, self.intrinsics, cfg.prune)
            rendered = exposure = None
            if cfg.mapping.lr_exposure > 0 and len(self.gaussians):
                # densify's own render, made here so the frame's exposure can be fitted on it first
                with torch.no_grad():
                    rendered = self.gaussians.render(cam_from_world, self.intrinsics)
                exposure = self._fit_exposure(rendered, t_rgb, t_depth)
            added = densify(self.gaussians, t_rgb, t_depth, self._t(pose), cam_from_world, self.intrinsics,
                            cfg.densify, cfg.init, rendered=rendered, exposure=exposure)
            if n % cfg.mapping.every_n_frames == 0:
                own_slot = n // cfg.keyframes.every_n_frames if n % cfg.keyframes.every_n_frames == 0 else None
                views = [View(t_rgb, t_depth, cam_from_world, exposure, own_slot),
                         *(self._with_exposure(v) for v in keyframe_views)]
                map_loss, fitted = optimise_map(self.gaussians, views, self.intrinsics, cfg.mapping,
                                                iterations=cfg.mapping.iterations)
                for v, e in zip(views, fitted):
                    if v.slot is not None and e is not None:   # a frame that is no keyframe keeps no exposure
                        self._exposures[v.slot] = e
                pruned += prune(self.gaussians, cfg.prune, scene_radius_m=self.scene_radius_m)
        return _MapWork(index=index, mapping_loss=map_loss, gaussians=len(self.gaussians), added=added,
                        pruned=pruned, seconds=time.perf_counter() - t0, cpu_seconds=time.thread_time() - c0)

    def _fit_exposure(self, rendered, t_rgb: torch.Tensor, t_depth: torch.Tensor) -> torch.Tensor:
        """A frame's starting exposure (2, 3) against the map's render at its pose over the pixels the map covers
        (silhouette > 0.99, valid depth; `fit_exposure`); the latest keyframe's where too little is covered
        (exposure drifts slowly between neighbouring frames)."""
        latest = self._exposures[max(self._exposures)] if self._exposures else identity_exposure(
            device=self.device, dtype=self.gaussians.dtype)
        return fit_exposure(rendered.color, t_rgb, (rendered.silhouette > 0.99) & (t_depth > 0), prior=latest)

    def _with_exposure(self, view: View) -> View:
        """A keyframe view with its exposure: None for the gauge (slot 0); a keyframe no round has seen yet (one
        between two rounds) gets its first fit here."""
        if self.config.mapping.lr_exposure <= 0 or view.slot is None or view.slot == 0:
            return view
        if view.slot not in self._exposures:
            with torch.no_grad():
                r = self.gaussians.render(view.camera_from_world, self.intrinsics)
            self._exposures[view.slot] = self._fit_exposure(r, view.rgb, view.depth_m)
        return dataclasses.replace(view, exposure=self._exposures[view.slot])

    def keyframe_exposure(self, slot: int) -> torch.Tensor | None:
        """Keyframe `slot`'s exposure (2, 3) [gain; bias] (observed ~ gain * rendered + bias per channel), on the map
        device; None when it has none (exposure off, the gauge keyframe 0, or a keyframe no round has used)."""
        self._wait_for_map()
        e = self._exposures.get(int(slot))
        return None if e is None else e.clone()

    def _finished(self, work: _MapWork | None) -> None:
        if work is not None:
            self._last_map = work
            self.mapping_seconds += work.seconds
            self.mapping_cpu_seconds += work.cpu_seconds

    def _wait_for_map(self) -> None:
        if self._worker is not None:
            self._finished(self._worker.wait())

    def finish_mapping(self) -> float:
        """Wait for the map work in flight (concurrent mapping); afterwards `gaussians` holds every frame processed.
        Returns the seconds of map work that finished while waiting."""
        before = self.mapping_seconds
        self._wait_for_map()
        return self.mapping_seconds - before

    _KEYFRAME_PYRAMIDS = 6   # pyramids kept in RAM (about 2 MB each at 160x120); older ones are rebuilt

    def _keep_keyframe_pyramid(self, slot: int, pyramid: RgbdPyramid) -> None:
        self._keyframe_pyramids[slot] = pyramid
        self._keyframe_pyramids.move_to_end(slot)
        while len(self._keyframe_pyramids) > self._KEYFRAME_PYRAMIDS:
            self._keyframe_pyramids.popitem(last=False)

    def _keyframe_pyramid(self, slot: int) -> RgbdPyramid:
        if slot not in self._keyframe_pyramids:
            kf = self.keyframes.get(slot)
            self._keep_keyframe_pyramid(slot, RgbdPyramid.build(
                kf.depth_m, gray_from_rgb(kf.rgb), self.intrinsics, self._align_config.levels,
                smooth_radius_px=self.config.tracking.align_smooth_px))
        self._keyframe_pyramids.move_to_end(slot)
        return self._keyframe_pyramids[slot]

    def _align(self, pyramid: RgbdPyramid, depth_m: np.ndarray,
               guess: np.ndarray) -> tuple[np.ndarray, bool, float, bool]:
        """world_from_camera by RGB-D alignment: to the previous frame from the guess (or, when that is refused and
        `relocalize` is on, from global motion guesses), then to the oldest keyframe that sees `keyframe_overlap` of
        the view (so drift only grows while the camera explores new space).
        Returns (pose, ok, RMS point-to-plane residual in metres, relocalised)."""
        tc = self.config.tracking
        acfg = self._align_config
        prev_pose, prev_pyramid = self._previous
        prev_pose = orthonormalized(prev_pose)
        res = align(pyramid, prev_pyramid, invert_pose(prev_pose) @ guess, cfg=acfg)
        relocalized = False
        if not res.ok and tc.relocalize:
            rcfg = self._reloc_config
            fits = [align(pyramid, prev_pyramid, h, cfg=acfg)
                    for h in motion_hypotheses(pyramid, prev_pyramid, rcfg, seed=self.config.seed)]
            best = choose([res, *fits], lambda r: photometric_error(pyramid, prev_pyramid, r.ref_from_source,
                                                                     cfg=acfg), rcfg)
            if best is not None:
                res, relocalized = best, True
        if not (res.ok or relocalized):
            return guess, False, res.rms_depth_m, False
        pose = orthonormalized(prev_pose @ res.ref_from_source)
        rms = res.rms_depth_m
        if tc.keyframe_overlap > 0 and len(self.keyframes):
            score = self.keyframes.overlap_scores(depth_m, pose, self.intrinsics,
                                                  samples=self.config.mapping.overlap_samples, seed=self.config.seed)
            seen = np.nonzero(score >= tc.keyframe_overlap)[0]
            if len(seen):
                slot = int(seen.min())
                kf_pose = orthonormalized(self.keyframes.poses[slot])
                # The frame-to-frame pose is already within a millimetre or so: the finest level alone suffices
                # (tracking-only ATE, office/living/bedroom 300-frame loops: with level 2 too 0.32/0.44/0.23 cm,
                # without 0.26/0.44/0.23; bench/RESULTS.md bench_speed).
                kres = align(pyramid, self._keyframe_pyramid(slot), invert_pose(kf_pose) @ pose,
                             cfg=dataclasses.replace(acfg, levels=acfg.levels[-1:], iterations=acfg.iterations[-1:]))
                if kres.ok:
                    kpose = orthonormalized(kf_pose @ kres.ref_from_source)
                    moved_m = float(np.linalg.norm(kpose[:3, 3] - pose[:3, 3]))
                    if moved_m <= tc.max_keyframe_correction_m and (
                            moved_m <= self._TRUSTED_KEYFRAME_CORRECTION_M
                            or self._texture_confirms(pyramid, slot, kf_pose, kres.ref_from_source, pose)):
                        pose, rms = kpose, kres.rms_depth_m
                        self.keyframe_snap = (slot, kres.ref_from_source)
        return pose, True, rms, relocalized

    # Keyframe corrections up to this are taken as fitted; a larger one (a revisit taking back a lap's drift) must
    # also match the keyframe's texture, as relocalisation's fits must: without brightness compensation an old
    # keyframe under another exposure pulled a revisit 7 cm the wrong way (office laps, frame 805), and this test
    # refused it (median gray residual 0.171 at the corrected pose, 0.185 at the uncorrected one, limit 0.025).
    _TRUSTED_KEYFRAME_CORRECTION_M = 0.05

    def _texture_confirms(self, pyramid: RgbdPyramid, slot: int, kf_pose: np.ndarray, kf_from_frame: np.ndarray,
                          pose: np.ndarray) -> bool:
        """The keyframe fit kf_from_frame matches the keyframe's texture (photometric error at most
        reloc_max_photometric) better than the frame-to-frame pose (world_from_camera) does."""
        ref = self._keyframe_pyramid(slot)
        fitted = photometric_error(pyramid, ref, kf_from_frame, cfg=self._align_config)
        unfitted = photometric_error(pyramid, ref, invert_pose(kf_pose) @ pose, cfg=self._align_config)
        return fitted <= self.config.tracking.reloc_max_photometric and fitted < unfitted

    def finish_loops(self) -> float:
        """At the end of the log, once a loop has closed: one pose-graph optimisation of every keyframe over every
        edge (`LoopCloser.finish`), moving poses and Gaussians as a loop does. Each loop's optimisation spans only
        its window, so laps that two windows never share stay apart; the joint solve took the office / bedroom laps
        logs (1000 frames, 80x60, tracking + loop closure only) from 1.48 / 1.51 to 1.00 / 1.09 cm ATE. One dense
        solve (Open3D: 15 s at 600 keyframes). Returns its seconds (counted as map work)."""
        if self.loop_closer is None:
            return 0.0
        self._wait_for_map()      # the Gaussians it moves must hold every frame
        t0, c0 = time.perf_counter(), time.thread_time()
        self.loop_closer.finish(self)
        seconds = time.perf_counter() - t0
        self.mapping_seconds += seconds
        self.mapping_cpu_seconds += time.thread_time() - c0
        return seconds

    def render_keyframe(self, kf: KeyframeData):
        """Render the current map from a keyframe's pose (no grad); returns RenderResult."""
        self._wait_for_map()
        with torch.no_grad():
            return self.gaussians.render(self._t(invert_pose(kf.world_from_camera)), self.intrinsics)

    def keyframe_footprints(self, kf: KeyframeData) -> tuple[torch.Tensor, torch.Tensor]:
        """`GaussianMap.footprints` of the current map from a keyframe's pose: (indices, fractions of the image)."""
        self._wait_for_map()
        return self.gaussians.footprints(self._t(invert_pose(kf.world_from_camera)), self.intrinsics)

    def close(self) -> None:
        if self._worker is not None:
            self._worker.close()
        self.keyframes.close()
