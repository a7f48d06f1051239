"""Loop closure: revisits among keyframes, verified by the RGB-D alignment, closed by a keyframe pose graph.

Tracking aligns each frame to the previous one and to the oldest keyframe that sees most of the view, refusing a
keyframe re-alignment that moves the pose more than a few centimetres; so drift only grows while the camera explores,
but what it gathered over a long lap stays in the keyframes of that lap. Per keyframe (`LoopCloser.on_keyframe`):

1. **Odometry edge**: the keyframe aligned to the previous keyframe (from their tracked relative pose), on its own,
   so the graph sees the motion the images measure and not the tracker's keyframe snaps.
2. **Candidates**: older keyframes, at least `min_gap_keyframes` back, whose camera is within `max_distance_m` and
   `max_angle_deg` of this one at the current (drifted) poses, ranked by a global descriptor (an 8x6 thumbnail of
   gray and of depth, zero-mean and unit-norm each: cosine similarity, at least `min_similarity`).
3. **Verification**: `align` from the pose guess (and, when that does not converge, from `_reloc`'s FPFH + RANSAC
   global guesses); a loop is accepted when the fit converged with `min_inlier_fraction` inliers, an RMS
   point-to-plane residual <= `max_rms_m`, a median gray residual <= `max_photometric` and a correction of the
   current poses of at most `max_correction_m` / `max_correction_deg` (drift, not a jump across the room).
   Bounded: the FPFH retries (three more alignments and two feature extractions, the costly part) run for at most
   one candidate per keyframe, and not for a candidate within `refusal_radius_keyframes` of one refused in the last
   `refusal_cooldown_keyframes` (consecutive keyframes see the same candidates: without this a stretch that sees an
   old lap but cannot verify against it paid every retry on every keyframe, doubling s/frame).
4. **Pose graph** (Open3D `PoseGraph` + `global_optimization`, Levenberg-Marquardt with the line process): keyframe
   nodes, odometry edges and the tracker's keyframe re-alignments (`SplatSlam.keyframe_snap` of a keyframe's frame:
   certain), loop edges (uncertain: the line process prunes loops that disagree with the rest of the graph; pruned
   loops are recorded as refused). Information matrices from the two keyframes' clouds. The window: the loop's
   keyframes and back to the oldest keyframe (within `max_gap_keyframes`) their edges reach, that one fixed; older
   keyframes their edges reach take part too, held where they are.
5. **Correction**: each keyframe's new_world_from_old_world moves the Gaussians anchored to it (`GaussianMap.
   move_with_keyframes`); a non-keyframe pose takes its two neighbouring keyframes' corrections, interpolated
   (slerp / lerp by frame index); the frames after the last keyframe take its correction.

Frames: poses are world_from_camera (4, 4); an edge (source s, target t, T) says pose_s = pose_t @ T (T =
target_from_source, what `align(source, reference=target)` returns). Cost per keyframe: one alignment, a
vectorised candidate test over the keyframe poses, at most `max_candidates` verifications (one of them with the FPFH
retries); an optimisation only after an accepted loop, and no new detection for `cooldown_keyframes` after it.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from mapstore import invert_pose
from schemas.config import check_at_least, check_non_negative

from ._align import AlignConfig, RgbdPyramid, align, gray_from_rgb, photometric_error
from ._open3d import serial_open3d
from ._pose import orthonormalized, rotation_angle_deg
from ._reloc import RelocConfig, motion_hypotheses


@dataclass(frozen=True)
class LoopConfig:
    enabled: bool = False             # detect and close loops (`[loop]` of the build TOML)
    min_gap_keyframes: int = 30       # a candidate is at least this many keyframes older ...
    max_gap_keyframes: int = 160      # ... and at most this many (the graph optimised spans the loop: its dense
                                      # solve is cubic in keyframes, 0.2 s at 120, 15 s at 600)
    max_distance_m: float = 0.6       # ... with its camera centre this close (current poses)
    max_angle_deg: float = 35.0       # ... and its optical axis this close
    min_similarity: float = 0.3       # global descriptor cosine similarity a candidate needs
    max_candidates: int = 2           # verified per keyframe, most similar first
    min_inlier_fraction: float = 0.5  # geometric inliers of the verifying alignment
    max_rms_m: float = 0.012          # its RMS point-to-plane residual
    max_photometric: float = 0.025    # its median gray residual (0-1)
    max_correction_m: float = 0.3     # the loop may move the current relative pose this far ...
    max_correction_deg: float = 15.0  # ... and turn it this much
    global_guesses: bool = True       # retry a candidate from FPFH + RANSAC guesses when the guess does not converge
    cooldown_keyframes: int = 10      # no detection for this many keyframes after a closed loop
    refusal_cooldown_keyframes: int = 10  # no FPFH retries for a refused candidate for this many keyframes ...
    refusal_radius_keyframes: int = 3     # ... nor for the keyframes this close to it (they see the same place)
    info_distance_m: float = 0.03     # correspondence distance of the information matrices and the line process
    edge_prune_threshold: float = 0.25  # loop edges whose line-process weight falls below this are pruned
    preference_loop_closure: float = 1.0  # weight of loop edges against odometry edges in the optimisation

    def __post_init__(self) -> None:
        check_non_negative(self)
        check_at_least(self, 1, "min_gap_keyframes", "max_candidates")
        if self.max_gap_keyframes < self.min_gap_keyframes:
            raise ValueError("max_gap_keyframes must be >= min_gap_keyframes")
        if not 0 < self.info_distance_m:
            raise ValueError("info_distance_m must be > 0")


@dataclass(frozen=True)
class Loop:
    """A closed loop: keyframe `slot` seen again from keyframe `match` (older), with the verifying fit."""

    slot: int
    match: int
    rms_m: float
    inlier_fraction: float
    photometric: float
    correction_m: float               # how far the loop moved slot relative to match, before the optimisation
    global_guess: bool                # found from an FPFH + RANSAC guess

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass
class _Edge:
    source: int
    target: int
    target_from_source: np.ndarray    # (4, 4)
    information: np.ndarray | None    # (6, 6); None until an optimisation needs it (odometry edges: most never do)
    loop: Loop | None = None          # None: odometry


DESCRIPTOR_SIZE = (8, 6)  # (W, H) thumbnail cells
# Information of the stiff edges that hold keyframes older than a loop's window in place (`LoopCloser.optimise`): a
# thousand times a point-cloud edge's (whose diagonal is about the number of corresponding points).
ANCHOR_INFORMATION = 1e6


def descriptor(gray: np.ndarray, depth_m: np.ndarray) -> np.ndarray:
    """(96,) float64 unit vector: an 8x6 block-mean thumbnail of gray (H, W) and of depth (H, W; 0 = invalid
    counts as the cell's mean), each zero-mean and unit-norm, concatenated and scaled by 1/sqrt(2). The blocks are
    np.array_split's; `descriptor_reference` is the loop-per-cell twin."""
    w, h = DESCRIPTOR_SIZE
    depth = np.asarray(depth_m, np.float64)
    valid = depth > 0
    gray_sum, n = _block_sums(np.asarray(gray, np.float64), h, w)
    depth_sum, n_valid = _block_sums(np.where(valid, depth, 0.0), h, w, valid)
    out = []
    for total, count in ((gray_sum, n), (depth_sum, n_valid)):
        with np.errstate(invalid="ignore", divide="ignore"):
            cells = np.where(count > 0, total / count, np.nan)
        out.append(_unit_thumbnail(cells))
    return np.concatenate(out) / np.sqrt(2.0)


def _block_sums(img: np.ndarray, h: int, w: int, mask: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(h, w) sums of img (H, W) over np.array_split's blocks, and (h, w) how many pixels (of `mask`) each holds."""
    rows, cols = _split_starts(img.shape[0], h), _split_starts(img.shape[1], w)
    sums = np.add.reduceat(np.add.reduceat(img, rows[0], axis=0), cols[0], axis=1)
    sizes = np.outer(rows[1], cols[1])
    if mask is None:
        return sums, sizes
    counts = np.add.reduceat(np.add.reduceat(mask.astype(np.int64), rows[0], axis=0), cols[0], axis=1)
    return sums, np.where(sizes > 0, counts, 0)   # reduceat gives a[i], not 0, for an empty block


def _split_starts(n: int, parts: int) -> tuple[np.ndarray, np.ndarray]:
    """(start index clipped to the last valid one, size) of np.array_split(range(n), parts)'s blocks."""
    sizes = np.full(parts, n // parts) + (np.arange(parts) < n % parts)
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    return np.minimum(starts, max(n - 1, 0)), sizes


def _unit_thumbnail(cells: np.ndarray) -> np.ndarray:
    """(h * w,) zero-mean unit-norm cells; empty cells (NaN) count as the mean of the others."""
    cells = np.where(np.isfinite(cells), cells, np.nanmean(cells) if np.isfinite(cells).any() else 0.0)
    v = cells.ravel() - cells.mean()
    n = np.linalg.norm(v)
    return v / n if n > 0 else v


def descriptor_reference(gray: np.ndarray, depth_m: np.ndarray) -> np.ndarray:
    """`descriptor` one block at a time (np.array_split blocks, a mean per cell)."""
    out = []
    w, h = DESCRIPTOR_SIZE
    for img, mask in ((np.asarray(gray, np.float64), None), (np.asarray(depth_m, np.float64), depth_m > 0)):
        rows = np.array_split(np.arange(img.shape[0]), h)
        cols = np.array_split(np.arange(img.shape[1]), w)
        cells = np.full((h, w), np.nan)
        for i, r in enumerate(rows):
            for j, c in enumerate(cols):
                block = img[np.ix_(r, c)]
                if mask is not None:
                    block = block[mask[np.ix_(r, c)]]
                if block.size:
                    cells[i, j] = block.mean()
        out.append(_unit_thumbnail(cells))
    return np.concatenate(out) / np.sqrt(2.0)


def information_matrix(source: RgbdPyramid, target: RgbdPyramid, target_from_source: np.ndarray,
                       distance_m: float) -> np.ndarray:
    """(6, 6) Open3D information matrix (rotation, translation) of an edge from the two clouds (stride-2 level)."""
    import open3d as o3d

    def cloud(p: RgbdPyramid):
        level = p.levels[sorted(p.levels)[min(1, len(p.levels) - 1)]]
        return o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(level.points, np.float64)))

    with serial_open3d():    # reproducible: its threads' partial sums are added in the order they finish
        return np.asarray(o3d.pipelines.registration.get_information_matrix_from_point_clouds(
            cloud(source), cloud(target), distance_m, np.asarray(target_from_source, np.float64)), np.float64)


def optimise_pose_graph(poses: dict[int, np.ndarray], edges: list[_Edge], cfg: LoopConfig, *,
                        reference: int) -> tuple[dict[int, np.ndarray], set[int]]:
    """Keyframe poses {slot: world_from_camera} after Open3D's global optimisation of the `edges` between them
    (keyframe `reference` fixed; edges reaching a slot not in `poses` are left out), and the indices into `edges`
    of the loop edges the line process pruned."""
    import open3d as o3d

    reg = o3d.pipelines.registration
    slots = sorted(poses)
    node = {k: i for i, k in enumerate(slots)}
    graph = reg.PoseGraph()
    for k in slots:
        graph.nodes.append(reg.PoseGraphNode(np.asarray(poses[k], np.float64)))
    used = [i for i, e in enumerate(edges) if e.source in node and e.target in node]
    for i in used:
        e = edges[i]
        graph.edges.append(reg.PoseGraphEdge(node[e.source], node[e.target], e.target_from_source, e.information,
                                             uncertain=e.loop is not None))
    option = reg.GlobalOptimizationOption(max_correspondence_distance=cfg.info_distance_m,
                                          edge_prune_threshold=cfg.edge_prune_threshold,
                                          preference_loop_closure=cfg.preference_loop_closure,
                                          reference_node=node[reference])
    level = o3d.utility.get_verbosity_level()
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    try:
        with serial_open3d():   # reproducible, whatever of it runs in parallel
            reg.global_optimization(graph, reg.GlobalOptimizationLevenbergMarquardt(),
                                    reg.GlobalOptimizationConvergenceCriteria(), option)
    finally:
        o3d.utility.set_verbosity_level(level)
    kept = {(slots[e.source_node_id], slots[e.target_node_id]) for e in graph.edges if e.uncertain}
    pruned = {i for i in used if edges[i].loop is not None and (edges[i].source, edges[i].target) not in kept}
    return {k: orthonormalized(np.asarray(n.pose, np.float64)) for k, n in zip(slots, graph.nodes)}, pruned


def interpolate_corrections(before: np.ndarray, after: np.ndarray, t: np.ndarray) -> np.ndarray:
    """(M, 4, 4) corrections between keyframe corrections before[i] and after[i] (M, 4, 4) at t[i] in [0, 1]:
    rotation slerp, translation lerp."""
    from scipy.spatial.transform import Rotation

    t = np.asarray(t, np.float64)
    ra, rb = Rotation.from_matrix(before[:, :3, :3]), Rotation.from_matrix(after[:, :3, :3])
    rel = (ra.inv() * rb).as_rotvec()
    out = np.tile(np.eye(4), (len(t), 1, 1))
    out[:, :3, :3] = (ra * Rotation.from_rotvec(rel * t[:, None])).as_matrix()
    out[:, :3, 3] = (1 - t[:, None]) * before[:, :3, 3] + t[:, None] * after[:, :3, 3]
    return out


@dataclass
class LoopCloser:
    """Loop closure state of one SLAM run: descriptors, pose-graph edges, the loops closed and refused."""

    config: LoopConfig
    align_config: AlignConfig
    reloc_config: RelocConfig = RelocConfig()
    seed: int = 0
    descriptors: list[np.ndarray] = field(default_factory=list)
    edges: list[_Edge] = field(default_factory=list)
    loops: list[Loop] = field(default_factory=list)        # closed (kept by the optimisation)
    refused: int = 0                                       # verified candidates refused, and loops pruned
    optimisations: int = 0
    verifications: int = 0                                 # candidates verified (alignments from the pose guess)
    global_attempts: int = 0                               # of which retried from FPFH + RANSAC guesses
    _cooldown_until: int = -1
    _refused_until: dict[int, int] = field(default_factory=dict)   # refused candidate slot -> keyframe it may return

    # -- the SLAM hook -----------------------------------------------------------------------------------------
    def on_keyframe(self, slam, slot: int, pyramid: RgbdPyramid) -> Loop | None:
        """Called by SplatSlam once keyframe `slot` (and its frame's pose) is stored; closes a loop when it finds
        one, moving keyframes, frame poses and Gaussians. Returns the loop closed, if any."""
        kf = slam.keyframes.get(slot)
        poses = slam.keyframes.poses
        self.add_keyframe(slot, pyramid, gray_from_rgb(kf.rgb), kf.depth_m,
                          previous=None if slot == 0 else slam._keyframe_pyramid(slot - 1),
                          previous_from_current=None if slot == 0 else invert_pose(poses[slot - 1]) @ poses[slot])
        if slam.keyframe_snap is not None:
            self.add_tracker_edge(slot, *slam.keyframe_snap)
        loop = self.detect(slot, poses, slam._keyframe_pyramid, pyramid)
        if loop is None:
            return None
        new_poses, pruned = self.optimise(poses, loop, slam._keyframe_pyramid)
        if loop in pruned:
            return None
        apply_corrections(slam, new_poses)
        return loop

    # -- the parts (tested on their own) -----------------------------------------------------------------------
    def add_keyframe(self, slot: int, pyramid: RgbdPyramid, gray: np.ndarray, depth_m: np.ndarray, *,
                     previous: RgbdPyramid | None, previous_from_current: np.ndarray | None,
                     measure: bool = True) -> None:
        """Keep keyframe `slot`'s descriptor and its odometry edge to slot - 1: the alignment of the two keyframes
        from `previous_from_current` (kept as is when the alignment is refused or `measure` is off). Its
        information matrix waits for the first optimisation whose window holds it (`optimise`)."""
        if slot != len(self.descriptors):
            raise ValueError(f"keyframe {slot} added out of order (expected {len(self.descriptors)})")
        self.descriptors.append(descriptor(gray, depth_m))
        if previous is None or previous_from_current is None:
            return
        t = np.asarray(previous_from_current, np.float64)
        if measure:
            res = align(pyramid, previous, t, cfg=self.align_config)
            if res.ok:
                t = res.ref_from_source
        self.edges.append(_Edge(slot, slot - 1, t, None))

    def add_tracker_edge(self, slot: int, target: int, target_from_source: np.ndarray) -> None:
        """Keep the tracker's re-alignment of keyframe `slot` to the older keyframe `target` (target_from_source
        (4, 4)) as an edge. On a revisit it ties the keyframe to one a lap old: without these edges the graph had
        only odometry between loops and undid what the re-alignments had held (office laps, 1000 frames, 80x60,
        tracking + loop closure only: ATE 2.05 -> 1.74 cm). An edge to slot - 1 is the odometry edge's twin: left
        out."""
        if target < slot - 1:
            self.edges.append(_Edge(slot, target, np.asarray(target_from_source, np.float64), None))

    def candidates(self, slot: int, poses: list[np.ndarray]) -> list[int]:
        """Older keyframes that may see what `slot` sees: far enough back, near in space, most similar first."""
        cfg = self.config
        last = slot - cfg.min_gap_keyframes
        if last < 0 or slot < self._cooldown_until:
            return []
        first = max(0, slot - cfg.max_gap_keyframes)
        p = np.stack(poses[first:last + 1])
        cur = poses[slot]
        near = np.linalg.norm(p[:, :3, 3] - cur[:3, 3], axis=1) <= cfg.max_distance_m
        cos = np.clip(p[:, :3, 2] @ cur[:3, 2], -1.0, 1.0)
        near &= np.degrees(np.arccos(cos)) <= cfg.max_angle_deg
        idx = np.nonzero(near)[0] + first
        if not len(idx):
            return []
        sim = np.stack([self.descriptors[i] for i in idx]) @ self.descriptors[slot]
        order = np.argsort(-sim, kind="stable")
        return [int(idx[i]) for i in order if sim[i] >= cfg.min_similarity][:cfg.max_candidates]

    def verify(self, slot: int, match: int, pyramid: RgbdPyramid, match_pyramid: RgbdPyramid,
               match_from_slot_guess: np.ndarray, *, global_guesses: bool | None = None
               ) -> tuple[Loop, np.ndarray] | None:
        """(loop, match_from_slot) when the alignment of `slot` to `match` passes every test, else None; the FPFH
        retries when the guess does not converge and `global_guesses` (default: the config's) allows them."""
        cfg = self.config
        acfg = self.align_config
        self.verifications += 1
        fits = [(align(pyramid, match_pyramid, match_from_slot_guess, cfg=acfg), False)]
        if not fits[0][0].converged and (cfg.global_guesses if global_guesses is None else global_guesses):
            self.global_attempts += 1
            fits += [(align(pyramid, match_pyramid, h, cfg=acfg), True)
                     for h in motion_hypotheses(pyramid, match_pyramid, self.reloc_config, seed=self.seed)]
        best = None
        for res, global_guess in fits:
            if not (res.converged and res.inlier_fraction >= cfg.min_inlier_fraction and res.rms_depth_m <= cfg.max_rms_m):
                continue
            corr = invert_pose(orthonormalized(match_from_slot_guess)) @ res.ref_from_source
            moved = float(np.linalg.norm(corr[:3, 3]))
            if moved > cfg.max_correction_m or rotation_angle_deg(np.eye(3), corr[:3, :3]) > cfg.max_correction_deg:
                continue
            photo = photometric_error(pyramid, match_pyramid, res.ref_from_source, cfg=acfg)
            if photo > cfg.max_photometric or (best is not None and photo >= best[0].photometric):
                continue
            best = (Loop(slot=slot, match=match, rms_m=res.rms_depth_m, inlier_fraction=res.inlier_fraction,
                         photometric=photo, correction_m=moved, global_guess=global_guess), res.ref_from_source)
        return best

    def detect(self, slot: int, poses: list[np.ndarray], pyramid_of, pyramid: RgbdPyramid) -> Loop | None:
        """Verify `slot`'s candidates (pyramid_of(k) -> RgbdPyramid); the first that passes becomes a loop edge.
        At most one candidate gets the FPFH retries, and none near a candidate refused within the refusal cooldown
        (the alignment from the pose guess, one per candidate, still runs: it is what closes most loops)."""
        cfg = self.config
        attempts = self.global_attempts
        self._refused_until = {m: u for m, u in self._refused_until.items() if u > slot}
        cooling = np.fromiter(self._refused_until, np.int64)
        for match in self.candidates(slot, poses):
            match_pyramid = pyramid_of(match)
            retry = (cfg.global_guesses and self.global_attempts == attempts
                     and not (np.abs(cooling - match) <= cfg.refusal_radius_keyframes).any())
            found = self.verify(slot, match, pyramid, match_pyramid, invert_pose(poses[match]) @ poses[slot],
                                global_guesses=retry)
            if found is None:
                self.refused += 1
                if cfg.refusal_cooldown_keyframes:
                    self._refused_until[match] = slot + cfg.refusal_cooldown_keyframes
                continue
            loop, t = found
            self.edges.append(_Edge(slot, match, t, information_matrix(pyramid, match_pyramid, t, cfg.info_distance_m),
                                    loop))
            self._cooldown_until = slot + cfg.cooldown_keyframes
            return loop
        return None

    def optimise(self, poses: list[np.ndarray], loop: Loop, pyramid_of) -> tuple[dict[int, np.ndarray], list[Loop]]:
        """Optimise the keyframes of `loop` from `poses`: from loop.match, or the oldest keyframe within
        max_gap_keyframes of loop.slot that a tracker or loop edge of loop.match .. loop.slot reaches, which is
        held fixed, up to loop.slot (office laps probe: 1.74 -> 1.48 cm against the window from loop.match with
        loop.match fixed, which dropped the re-alignments to the older lap); keyframes older than that which the
        window's tracker or loop edges reach are held in place (stiff edges to the fixed keyframe) with those edges
        in the graph; pruned loop edges are dropped (counted refused). Returns ({slot: new pose}, the loops pruned); `loops` then lists every loop edge
        still in the graph. pyramid_of(k) -> RgbdPyramid of keyframe k, for the information matrices of the
        window's edges that have none yet."""
        # The window reaches back to the oldest keyframe an edge of the loop's keyframes ties them to (a tracker
        # re-alignment to an older lap), within max_gap_keyframes; that keyframe is the fixed one.
        first = loop.match
        for e in self.edges:
            if loop.match <= e.source <= loop.slot and e.target < e.source - 1:   # not odometry
                first = min(first, e.target)
        first = max(first, loop.slot - self.config.max_gap_keyframes)
        window = {k: poses[k] for k in range(first, loop.slot + 1)}
        # Keyframes older than the window that its edges still reach (on a long log the tracker re-aligns to a lap
        # more than max_gap_keyframes back) stay where they are, held to the fixed keyframe by a stiff edge, and
        # their edges take part. Left out, the window moved away from them at every loop while tracking kept
        # snapping back to them: 3000-frame office laps, tracking + loop closure only, ATE 1.4 cm at frame 1000
        # grew to 6.0 cm at 3000 (1.8 cm with the window from loop.match).
        anchors = sorted({e.target for e in self.edges
                          if e.source in window and e.target < first and e.target < e.source - 1})   # not odometry
        stiff = [_Edge(a, first, invert_pose(poses[first]) @ poses[a], ANCHOR_INFORMATION * np.eye(6))
                 for a in anchors]
        nodes = {**window, **{a: poses[a] for a in anchors}}
        for e in self.edges:
            if e.information is None and e.source in nodes and e.target in nodes:
                e.information = information_matrix(pyramid_of(e.source), pyramid_of(e.target), e.target_from_source,
                                                   self.config.info_distance_m)
        new, pruned = optimise_pose_graph(nodes, self.edges + stiff, self.config, reference=first)
        new = {k: v for k, v in new.items() if k in window}
        self.optimisations += 1
        gone = [self.edges[i].loop for i in sorted(pruned)]
        self.edges = [e for i, e in enumerate(self.edges) if i not in pruned]
        self.refused += len(gone)
        self.loops = [e.loop for e in self.edges if e.loop is not None]
        return new, gone

    def finish(self, slam) -> dict[int, np.ndarray] | None:
        """One optimisation of every keyframe (keyframe 0 fixed) over every edge, once the log has ended and a loop
        has closed; moves the SLAM state as `on_keyframe` does. Returns the corrections, or None."""
        if not self.loops:
            return None
        poses = slam.keyframes.poses
        window = {k: poses[k] for k in range(len(poses))}
        for e in self.edges:
            if e.information is None:
                e.information = information_matrix(slam._keyframe_pyramid(e.source), slam._keyframe_pyramid(e.target),
                                                   e.target_from_source, self.config.info_distance_m)
        new, pruned = optimise_pose_graph(window, self.edges, self.config, reference=0)
        self.optimisations += 1
        self.refused += len(pruned)
        self.edges = [e for i, e in enumerate(self.edges) if i not in pruned]
        self.loops = [e.loop for e in self.edges if e.loop is not None]
        return apply_corrections(slam, new)

    def record(self) -> dict:
        """What the map stores (metrics "loop_closure"): loops closed (keyframe pairs, residuals), refused count."""
        return {"loops": [lp.to_dict() for lp in self.loops], "refused": int(self.refused),
                "optimisations": int(self.optimisations), "verifications": int(self.verifications),
                "global_attempts": int(self.global_attempts)}


def apply_corrections(slam, new_keyframe_poses: dict[int, np.ndarray]) -> dict[int, np.ndarray]:
    """Move the SLAM state onto the optimised poses {slot: world_from_camera} of some keyframes (the others keep
    theirs): keyframe poses (in place, so cached keyframes see it), the frame poses from the first moved keyframe on
    (interpolated corrections), the previous-frame pose tracking continues from, and the Gaussians anchored to each
    keyframe. Returns {slot: new_world_from_old_world}."""
    kfs = slam.keyframes
    corr = {k: orthonormalized(new @ invert_pose(kfs.poses[k])) for k, new in new_keyframe_poses.items()}
    first = min(corr)
    table = np.tile(np.eye(4), (len(kfs) + 1, 1, 1))       # per slot; the last row repeats the last keyframe's
    for k, c in corr.items():
        table[k] = c
    table[len(kfs)] = table[len(kfs) - 1]
    kf_frames = np.asarray(kfs.frame_indices, np.float64)
    frames = np.asarray(slam.frame_indices, np.float64)
    start = int(np.searchsorted(frames, kf_frames[first]))
    f = frames[start:]
    k = np.clip(np.searchsorted(kf_frames, f, side="right") - 1, 0, len(kfs) - 1)
    nxt = np.minimum(k + 1, len(kfs))
    span = np.where(nxt < len(kfs), kf_frames[np.minimum(nxt, len(kfs) - 1)] - kf_frames[k], 1.0)
    t = np.where(nxt < len(kfs), (f - kf_frames[k]) / np.maximum(span, 1e-9), 0.0)
    per_frame = interpolate_corrections(table[k], table[nxt], np.clip(t, 0.0, 1.0))
    for i, c in zip(range(start, len(frames)), per_frame):
        slam.poses[i] = orthonormalized(c @ slam.poses[i])
    for slot, new in new_keyframe_poses.items():
        kfs.poses[slot][...] = new
    if slam._previous is not None:
        slam._previous = (slam.poses[-1], slam._previous[1])
    slam.gaussians.move_with_keyframes(corr)
    return corr
