"""The open-vocabulary object query (Go-SLAM, "Open-vocabulary object queries"), over one map.

    text --vocabulary-grounded match (mapper.vocab)--> the map's classes, or "absent" (a known concept no object
         carries: answered with no objects), or "unknown" (re-segment every keyframe with the text)
         --prune--> keyframes showing those classes
         --re-segment with the full text--> masks (fallback: the other keyframes when none is found)
         --back-project with depth and pose--> a 3D box per mask
         --Gaussians inside the box vote--> object IDs --expand--> every Gaussian of those IDs --> boxes, ranked

Which objects may answer: those of the matched classes only (a detector prompted "toaster" also masks the toaster
oven; its votes answer nothing), and of one class alone when the query names it exactly ("toaster" beside a matched
"toaster oven"); a query naming none of them exactly is ambiguous and keeps them all ("oven": microwave, toaster oven).

Frames: every 3D quantity is metres in the world frame `map`.
"""
from __future__ import annotations

import logging
import threading
import time
from collections import OrderedDict
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from mapper.vocab import ClassMatcher, ConceptHit, MatchConfig, packaged_vocabulary
from mapper.vocab import normalize as vocab_normalize
from mapstore import Map, backproject, open_map
from schemas.config import check_at_least, check_non_negative

from ._request import QueryRequest

log = logging.getLogger("queryd")


@dataclass(frozen=True)
class EngineConfig:
    """Query tuning; defaults are what the benchmarks ran with."""

    match: MatchConfig = MatchConfig()  # the text step: query -> classes (mapper.vocab.ClassMatcher)
    keyframes_per_object: int = 3     # keyframes re-segmented per candidate object ...
    max_keyframes: int = 12           # ... and in all, per pass
    # Masks smaller than this are too noisy to back-project. 12, the fusion's own floor (FuseConfig.min_detection_points):
    # at 30 an 8 cm mug 2.8 m away (16-25 px at 160x120) was in the map and never answered (tests/queryd/test_clutter.py).
    min_mask_pixels: int = 12
    box_percentile: float = 2.0       # robust box of the back-projected mask: [p, 100 - p] percentiles per axis
    box_pad_m: float = 0.03           # padding of that box (depth noise, splat extent)
    min_coverage: float = 0.40        # an ID is voted in when this share of its Gaussians lies in the box ...
    min_vote_share: float = 0.05      # ... and it holds this share of the labelled Gaussians in the box
    min_dominant_share: float = 0.5   # an ID holding this share of the box is in whatever its coverage
    min_support: float = 0.34         # groups seen in fewer than this share of the best group's keyframes are dropped
    robot: Literal["aerial", "ground"] = "aerial"   # planner robot model
    robot_radius_m: float = 0.15
    plan_time_limit_s: float = 0.25
    # Annotations backend at query time: a present label matches the query when cos >= this. all-MiniLM-L6-v2 puts
    # unrelated object names at <= 0.40 and most paraphrases at >= 0.45 (bench/RESULTS.md, bench_queryd).
    annotations_match_threshold: float = 0.45
    keyframe_cache_mb: float = 256.0  # decoded keyframes kept in memory (160x120: ~0.4 MB each, +0.9 MB at 640x480)
    # Re-segment a map's segmentation images (its keyframes' colour at a detector's resolution) when it has them;
    # false: the keyframes at the SLAM resolution (faster, finds less; bench_kf_resolution measures both).
    use_segmentation_images: bool = True

    def __post_init__(self) -> None:
        check_non_negative(self)
        check_at_least(self, 1, "keyframes_per_object", "max_keyframes")


@dataclass(frozen=True)
class ObjectHit:
    object_ids: tuple[int, ...]
    label: str
    score: float
    bbox_min: np.ndarray          # (3,) metres, world
    bbox_max: np.ndarray          # (3,)
    gaussian_count: int
    keyframes: tuple[int, ...]

    def to_json(self) -> dict:
        lo, hi = self.bbox_min.astype(float), self.bbox_max.astype(float)
        return {"object_ids": [int(i) for i in self.object_ids], "label": self.label, "score": round(float(self.score), 4),
                "bbox_min": [round(v, 4) for v in lo.tolist()], "bbox_max": [round(v, 4) for v in hi.tolist()],
                "center": [round(v, 4) for v in ((lo + hi) / 2).tolist()],
                "gaussian_count": int(self.gaussian_count), "keyframes": [int(k) for k in self.keyframes]}


@dataclass(frozen=True)
class _KeyframeData:
    rgb: np.ndarray          # (H, W, 3) uint8: what the segmenter sees (the segmentation image when it is used)
    depth: np.ndarray        # (H, W') float32 metres, at the keyframe's (map intrinsics') resolution
    instances: np.ndarray | None
    world: np.ndarray        # (h, w, 3) float32 metres, world: every keyframe pixel back-projected

    @property
    def nbytes(self) -> int:
        return self.rgb.nbytes + self.depth.nbytes + self.world.nbytes + (0 if self.instances is None
                                                                         else self.instances.nbytes)


@dataclass
class Localization:
    """verdict: "matched" (classes found), "absent" (the text names a known concept no object carries: no objects),
    "unknown" (the vocabulary did not place it: every keyframe was re-segmented with the text)."""

    matched_class: str | None
    class_score: float | None
    objects: list[ObjectHit]
    timing_ms: dict[str, float] = field(default_factory=dict)
    verdict: str = "matched"
    concept: ConceptHit | None = None
    classes: tuple[str, ...] = ()


# -- planning in worker processes (OMPL's solve() holds the GIL) ----------------------------------------------------
_WORKER_PLANNER = None


def _watch_parent(parent_pid: int, *, interval_s: float = 0.5) -> None:
    """Exit this worker when the daemon that started it is gone (even after kill -9, which runs no cleanup).

    A watchdog on the parent pid rather than PR_SET_PDEATHSIG: the kernel sends that signal when the *thread*
    that forked us exits, and the planner pool is (re)started from short-lived query threads. When the worker
    exits, the multiprocessing resource tracker loses its last writer and exits too.
    """
    import os
    import threading

    def watch() -> None:
        while True:
            if os.getppid() != parent_pid:
                os._exit(0)
            time.sleep(interval_s)

    threading.Thread(target=watch, name="parent-watchdog", daemon=True).start()


def _planner_worker_init(map_dir: str, robot: str, radius_m: float, parent_pid: int) -> None:
    global _WORKER_PLANNER
    import atexit
    import os
    import sys

    from planner import Planner, RobotModel

    _watch_parent(parent_pid)

    # OMPL's nanobind bindings print hundreds of "leaked" lines at interpreter exit; a worker has nothing to
    # finalise, so it leaves without the interpreter's teardown.
    atexit.register(lambda: (sys.stdout.flush(), sys.stderr.flush(), os._exit(0)))

    m = open_map(map_dir)
    model = RobotModel.ground(radius_m=radius_m) if robot == "ground" else RobotModel.aerial(radius_m=radius_m)
    _WORKER_PLANNER = Planner.from_map(m, robot=model)
    _WORKER_PLANNER.build_roadmap()


def _planner_worker_plan(start, box_min, box_max, time_limit_s: float) -> dict:
    result = _WORKER_PLANNER.plan(np.asarray(start, float), np.asarray(box_min, float), np.asarray(box_max, float),
                                  time_limit_s=time_limit_s)
    return {"ok": bool(result.ok), "path": result.to_json() if result.ok else None, "reason": result.reason,
            "start_snapped": bool(getattr(result, "start_snapped", False))}


class PlannerPool:
    """Planning in a worker process (OMPL's solve() holds the GIL), started early and restarted if it dies."""

    def __init__(self, map_dir: str, *, robot: str, radius_m: float, time_limit_s: float) -> None:
        import os

        self._args = (map_dir, robot, radius_m, os.getpid())
        self._time_limit_s = time_limit_s
        self._lock = threading.Lock()
        self._pool = self._start()
        self._warm = self._pool.submit(_noop)

    def _start(self) -> ProcessPoolExecutor:
        import multiprocessing as mp

        return ProcessPoolExecutor(max_workers=1, mp_context=mp.get_context("spawn"),
                                   initializer=_planner_worker_init, initargs=self._args)

    def wait_ready(self, timeout_s: float = 120.0) -> None:
        """The worker has loaded the map, built the occupancy and the roadmap."""
        self._warm.result(timeout=timeout_s)

    def plan(self, start, box_min, box_max) -> dict:
        from concurrent.futures.process import BrokenProcessPool

        with self._lock:
            pool = self._pool
        try:
            return pool.submit(_planner_worker_plan, list(map(float, start)), list(map(float, box_min)),
                               list(map(float, box_max)), self._time_limit_s).result(timeout=60.0)
        except BrokenProcessPool:
            log.error("planner worker died; restarting it")
            with self._lock:
                if self._pool is pool:
                    self._pool = self._start()
            return {"ok": False, "path": None, "reason": "planner worker crashed (restarted); retry the query",
                    "start_snapped": False}

    def close(self) -> None:
        with self._lock:
            self._pool.shutdown(wait=True, cancel_futures=True)


class QueryEngine:
    """Answers QueryRequests against one map. Thread-safe: the daemon calls answer() from several threads."""

    def __init__(self, m: Map, *, embedder, segmenter, config: EngineConfig = EngineConfig(),
                 plan: bool | PlannerPool = True) -> None:
        self.map = m
        self.embedder = embedder
        self.segmenter = segmenter
        self.config = config
        self.intrinsics = m.intrinsics
        # Decoded once: the lazy PLY columns would otherwise be re-read for every box.
        self._means = np.ascontiguousarray(np.asarray(m.splats.means, dtype=np.float32))
        self._ids = np.ascontiguousarray(np.asarray(m.splats.object_ids, dtype=np.int32))
        # Sorted by x so a box query touches only the splats in its x slab, not all of them.
        self._x_order = np.argsort(self._means[:, 0], kind="stable")
        self._x_sorted = self._means[self._x_order, 0]
        self._vote_cache: dict[tuple[int, int], list[int]] = {}
        self._objects = {o.id: o for o in m.objects}
        max_id = max(self._objects, default=0)
        self._id_counts = np.bincount(self._ids[self._ids > 0], minlength=max_id + 1) if max_id else np.zeros(1, int)
        self._class_labels = [c.label for c in m.classes]
        # The build stores each class's concepts (config "class_concepts"); a map from before that, or from another
        # vocabulary version, has its class names resolved here instead.
        stored = m.config.get("class_concepts") or {}
        concepts = (stored.get("classes") if stored.get("vocabulary") == packaged_vocabulary().version else None)
        self.matcher = ClassMatcher(self._class_labels, embedder=embedder, config=config.match,
                                    class_concepts=concepts, class_vectors=_class_vectors(m, embedder))
        self._objects_by_label: dict[str, list[int]] = {}
        for o in self._objects.values():
            self._objects_by_label.setdefault(o.label, []).append(o.id)
        self._instance_labels = {int(k): str(v) for k, v in (m.config.get("instance_labels") or {}).items()}
        self._all_keyframes = [k.id for k in m.keyframes]
        fp = m.frame_poses()
        if len(fp.world_from_camera):
            self.default_start = fp.world_from_camera[0][:3, 3].copy()
        elif self._all_keyframes:
            self.default_start = m.keyframe_pose(self._all_keyframes[0])[:3, 3].copy()
        else:
            self.default_start = np.zeros(3)
        # A map built with a model segmenter keeps each keyframe's colour at a detector's resolution too (640 px
        # wide by default): re-segment that, carry the masks down and back-project them at the keyframe's depth.
        # The annotations backend reads instance masks stored at the keyframe's resolution, so it keeps that one.
        self._segmentation_images = config.use_segmentation_images and bool(m.has_segmentation_images) and \
            getattr(segmenter, "name", "") != "annotations"
        self._cache: OrderedDict[int, _KeyframeData] = OrderedDict()
        self._cache_bytes = 0
        self._cache_limit = int(config.keyframe_cache_mb * 2 ** 20)
        self._cache_lock = threading.Lock()
        self._planner: PlannerPool | None = None
        if plan:
            self._planner = plan if isinstance(plan, PlannerPool) else PlannerPool(
                str(m.path), robot=config.robot, radius_m=config.robot_radius_m,
                time_limit_s=config.plan_time_limit_s)
        # Warm everything a first query would otherwise pay for (faiss import, label embeddings, the worker),
        # before the daemon says it is ready.
        if self._class_labels:
            self.localize(self._class_labels[0])
        if self._planner is not None:
            self._planner.wait_ready()

    @classmethod
    def from_map_dir(cls, map_dir: str | Path, *, segmenter: str | None = None, config: EngineConfig = EngineConfig(),
                     plan: bool = True) -> "QueryEngine":
        from mapper.embed import make_embedder
        from mapper.segment import make_segmenter

        m = open_map(map_dir)
        # The planner worker loads in its own process while the models load here.
        planner = PlannerPool(str(m.path), robot=config.robot, radius_m=config.robot_radius_m,
                              time_limit_s=config.plan_time_limit_s) if plan else False
        embedder = CachedEmbedder(make_embedder(m.embedder or "minilm"))
        name = segmenter or m.config.get("segmenter") or "annotations"
        seg_config = dict(m.config.get("segmenter_config") or {})
        if name == "annotations":
            seg_config.setdefault("match_threshold", config.annotations_match_threshold)
        # Model paths recorded relative to the map folder (mapper.segment.record_model_paths) resolve against it.
        seg = make_segmenter(name, seg_config, embedder=embedder, base_dir=m.path)
        return cls(m, embedder=embedder, segmenter=seg, config=config, plan=planner)

    def close(self) -> None:
        if self._planner is not None:
            self._planner.close()
            self._planner = None

    # -- info -------------------------------------------------------------------------------------------------
    @property
    def map_id(self) -> str:
        """The served map's id (mapstore.map_id: one build of one map); replies carry it."""
        from mapstore import map_id

        return map_id(self.map.manifest)

    def info(self, *, include_paths: bool = False) -> dict:
        """Map-relative facts for KEY/info (any peer may read it): name, id, format, counts, classes, objects.

        include_paths adds the map's absolute directory and its source log's path (off unless the operator asks:
        they disclose the server's file system)."""
        m = self.map
        man = m.manifest
        src = man.get("source_log") if isinstance(man.get("source_log"), dict) else None
        out = {"name": m.path.name, "map_id": self.map_id,
               "format": {"name": man.get("format", "goslam-map"), "version": man.get("format_version")},
               "created_utc": man.get("created_utc"), "counts": man.get("counts"),
               "source_log": None if src is None else {"name": Path(src["path"]).name, "sha256": src["sha256"],
                                                       "size": src["size"]},
               "objects": [{"id": o.id, "label": o.label, "bbox_min": np.asarray(o.bbox_min).tolist(),
                            "bbox_max": np.asarray(o.bbox_max).tolist(), "splat_count": int(o.splat_count)}
                           for o in m.objects],
               "classes": self._class_labels, "segmenter": getattr(self.segmenter, "name", "?"),
               "embedder": getattr(self.embedder, "name", "?")}
        if include_paths:
            out["map_dir"] = str(m.path.resolve())
            if src is not None:
                out["source_log"]["path"] = src["path"]
        return out

    # -- the query --------------------------------------------------------------------------------------------
    def answer(self, request: QueryRequest) -> dict:
        t0 = time.perf_counter()
        loc = self.localize(request.text, max_results=request.max_results)
        timing = dict(loc.timing_ms)
        path = None
        t_plan = time.perf_counter()
        extra: dict = {}
        if request.plan and loc.objects and self._planner is not None:
            start = request.start if request.start is not None else self.default_start
            best = loc.objects[0]
            planned = self._planner.plan(start, best.bbox_min, best.bbox_max)
            path = planned["path"]
            if path is None:
                extra["no_path_reason"] = planned.get("reason") or "no path"
            elif planned["start_snapped"]:
                extra["start_snapped"] = True
        timing["plan"] = (time.perf_counter() - t_plan) * 1e3
        timing["total"] = (time.perf_counter() - t0) * 1e3
        reply = {"query": request.text, "matched_class": loc.matched_class,
                 "segmenter": getattr(self.segmenter, "name", None),
                 "class_score": None if loc.class_score is None else round(float(loc.class_score), 4),
                 "objects": [o.to_json() for o in loc.objects], "path": path,
                 "timing_ms": {k: round(v, 3) for k, v in timing.items()},
                 "class_match": loc.verdict, "concept": None if loc.concept is None else loc.concept.to_json()}
        reply.update(extra)
        return reply

    def localize(self, text: str, *, max_results: int = 5) -> Localization:
        cfg = self.config
        timing: dict[str, float] = {}
        t = time.perf_counter()
        vec = self.embedder.embed([vocab_normalize(text) or text])[0]
        match = self.matcher.match(text, vec=vec)
        timing["match"] = (time.perf_counter() - t) * 1e3
        if match.verdict == "absent":
            # A known concept that no object of this map carries: answering with the nearest present class would
            # send the robot to the wrong object.
            return Localization(None, None, [], timing, "absent", match.concept)

        t = time.perf_counter()
        classes = _exact_class_first(text, list(match.classes))
        candidate_ids = [oid for lab in classes for oid in self._objects_by_label.get(lab, [])]
        pruned = self._pick_keyframes(candidate_ids)
        # Matched: the annotations backend re-segments for exactly the matched labels (its own embedding match would
        # bring back "notebook computer" -> tablet); a detector gets the full text, whose modifiers pick the
        # instance. Unknown: the text alone.
        if not classes:
            prompts = [text]
        elif getattr(self.segmenter, "name", "") == "annotations":
            prompts = classes
        elif getattr(self.segmenter, "closed_vocabulary", False):
            # A closed-vocabulary backend (detect) scores only the classes the text or its matched classes name.
            prompts = [text, *[c for c in classes if c != text]]
        else:
            prompts = [text]
        timing["prune"] = (time.perf_counter() - t) * 1e3

        t = time.perf_counter()
        detections = self._segment(pruned, prompts)
        if not detections:
            rest = [k for k in self._all_keyframes if k not in set(pruned)]
            fallback = _spread(rest, cfg.max_keyframes * 2)
            detections = self._segment(fallback, prompts)
        timing["segment"] = (time.perf_counter() - t) * 1e3

        t = time.perf_counter()
        hits = self._localize(detections, set(classes))[:max_results]
        timing["localize"] = (time.perf_counter() - t) * 1e3
        return Localization(match.matched_class, match.score if classes else None, hits, timing, match.verdict,
                            match.concept, tuple(classes))

    # -- steps ------------------------------------------------------------------------------------------------
    def _pick_keyframes(self, object_ids: list[int]) -> list[int]:
        """The keyframes that show each candidate object best, a few per object so every instance is looked at."""
        cfg = self.config
        chosen: list[int] = []
        for oid in object_ids:
            for k in self.map.keyframes_showing([oid], order="pixels")[: cfg.keyframes_per_object]:
                if k not in chosen:
                    chosen.append(k)
        return chosen[: max(cfg.max_keyframes, len(object_ids))]

    def _keyframe(self, k: int) -> "_KeyframeData":
        """Decoded keyframe images and world points, cached: PNG decoding would dominate a query otherwise."""
        with self._cache_lock:
            hit = self._cache.get(k)
            if hit is not None:
                self._cache.move_to_end(k)
                return hit
        depth = self.map.keyframe_depth(k)
        pose = self.map.keyframe_pose(k)
        cam = backproject(depth, self.intrinsics).astype(np.float64)
        world = (cam @ pose[:3, :3].T + pose[:3, 3]).astype(np.float32)
        rgb = self.map.keyframe_rgb(k, resolution="segmentation" if self._segmentation_images else "keyframe")
        data = _KeyframeData(rgb, depth, self.map.keyframe_instances(k), world)
        with self._cache_lock:
            self._cache[k] = data
            self._cache_bytes += data.nbytes
            while self._cache_bytes > self._cache_limit and len(self._cache) > 1:
                _, old = self._cache.popitem(last=False)
                self._cache_bytes -= old.nbytes
        return data

    def _segment(self, keyframes: list[int], prompts: list[str]) -> list[tuple[int, object, np.ndarray]]:
        """Re-segment keyframes with the prompts (the query text; the matched classes for the annotations and the
        closed-vocabulary backends) -> [(keyframe, detection, world points (M, 3))]."""
        from mapper.segment import segment_at_resolution

        out = []
        h, w = self.intrinsics.height, self.intrinsics.width
        for k in keyframes:
            kf = self._keyframe(k)
            if kf.rgb.shape[:2] != (h, w):      # a segmentation image: masks come back at (h, w)
                dets = segment_at_resolution(self.segmenter, kf.rgb, kf.depth, width=w, height=h, prompts=prompts,
                                             instances=None, labels=self._instance_labels or None)
            else:
                dets = self.segmenter.segment(kf.rgb, depth_m=kf.depth, prompts=prompts, instances=kf.instances,
                                              labels=self._instance_labels or None)
            for d in dets:
                mask = np.asarray(d.mask, bool) & (kf.depth > 0)
                if np.count_nonzero(mask) < self.config.min_mask_pixels:
                    continue
                out.append((k, d, kf.world[mask].astype(np.float64)))
            # (a detection from the annotations backend is the same mask for the same instance every time)
        return out

    def _vote(self, world: np.ndarray, labels: set[str], *, strict: bool = False) -> list[int]:
        """Object IDs voted in by the Gaussians inside the robust 3D box of one back-projected mask.

        An ID is in when most of its Gaussians lie in the box (a chair seen whole) or when it holds most of the
        box (a bed seen in part). Among the IDs in, those whose label is one of `labels` win: the pillow lying
        wholly inside a bed's box is not the bed. strict (the query matched classes): only those; a detector's mask
        on the toaster oven beside the toaster asked for votes the toaster oven, which is no answer to "toaster".
        """
        cfg = self.config
        lo, hi = np.percentile(world, [cfg.box_percentile, 100 - cfg.box_percentile], axis=0)
        lo, hi = (lo - cfg.box_pad_m).astype(np.float32), (hi + cfg.box_pad_m).astype(np.float32)
        a = np.searchsorted(self._x_sorted, lo[0], side="left")
        b = np.searchsorted(self._x_sorted, hi[0], side="right")
        cand = self._x_order[a:b]
        pts = self._means[cand]
        inside = np.all((pts >= lo) & (pts <= hi), axis=1)
        ids = self._ids[cand[inside]]
        ids = ids[ids > 0]
        if ids.size == 0:
            return []
        counts = np.bincount(ids, minlength=len(self._id_counts))
        present = np.flatnonzero(counts)
        coverage = counts[present] / np.maximum(self._id_counts[present], 1)
        share = counts[present] / ids.size
        keep = present[((coverage >= cfg.min_coverage) | (share >= cfg.min_dominant_share))
                       & (share >= cfg.min_vote_share)]
        keep = [int(i) for i in keep if int(i) in self._objects]
        same = [i for i in keep if self._objects[i].label in labels]
        return same if strict else (same or keep)

    def _localize(self, detections, classes: set[str]) -> list[ObjectHit]:
        """Group detections that vote for the same IDs into instances, expand each to all its Gaussians."""
        cfg = self.config
        groups: list[dict] = []  # {"ids": set, "keyframes": set, "scores": list, "labels": list}
        for k, det, world in detections:
            # Matched classes decide which objects answer; the detection's own label only where none matched (a
            # detector names what it was prompted with, near neighbours included).
            labels = set(classes) if classes else {det.label}
            key = (k, int(getattr(det, "instance_id", 0) or 0), frozenset(labels))
            if key[1] > 0 and key in self._vote_cache:
                ids = set(self._vote_cache[key])
            else:
                voted = self._vote(world, labels, strict=bool(classes))
                if key[1] > 0:
                    if len(self._vote_cache) > 100_000:   # bounded: a daemon lives for weeks of queries
                        self._vote_cache.clear()
                    self._vote_cache[key] = voted
                ids = set(voted)
            if not ids:
                continue
            merged = [g for g in groups if g["ids"] & ids]
            g = {"ids": set(ids), "keyframes": {k}, "scores": [float(det.score)], "labels": [det.label]}
            for other in merged:
                g["ids"] |= other["ids"]
                g["keyframes"] |= other["keyframes"]
                g["scores"] += other["scores"]
                g["labels"] += other["labels"]
                groups.remove(other)
            groups.append(g)
        if not groups:
            return []
        best_support = max(len(g["keyframes"]) for g in groups)
        hits = []
        for g in groups:
            support = len(g["keyframes"])
            if support < cfg.min_support * best_support:
                continue
            objs = [self._objects[i] for i in sorted(g["ids"])]
            lo = np.min([np.asarray(o.bbox_min, float) for o in objs], axis=0)
            hi = np.max([np.asarray(o.bbox_max, float) for o in objs], axis=0)
            count = int(sum(int(self._id_counts[o.id]) if o.id < len(self._id_counts) else 0 for o in objs))
            main = max(objs, key=lambda o: self._id_counts[o.id] if o.id < len(self._id_counts) else 0)
            score = float(np.mean(g["scores"])) * min(1.0, support / max(1, best_support)) ** 0.5
            hits.append(ObjectHit(tuple(sorted(g["ids"])), main.label, score, lo, hi, count,
                                  tuple(sorted(g["keyframes"]))))
        hits.sort(key=lambda h: (-h.score, -h.gaussian_count, h.object_ids))
        return hits


class CachedEmbedder:
    """An LRU cache in front of a text embedder: the class match and the segmenter embed the same query text."""

    def __init__(self, inner, *, size: int = 4096) -> None:
        self.inner = inner
        self.name = inner.name
        self.dim = inner.dim
        self._size = size
        self._cache: OrderedDict[str, np.ndarray] = OrderedDict()
        self._lock = threading.Lock()

    def embed(self, texts):
        texts = list(texts)
        with self._lock:
            missing = [t for t in dict.fromkeys(texts) if t not in self._cache]
        if missing:
            vecs = self.inner.embed(missing)
            with self._lock:
                for t, v in zip(missing, vecs):
                    self._cache[t] = np.asarray(v, np.float32)
                while len(self._cache) > self._size:
                    self._cache.popitem(last=False)
        with self._lock:
            out = []
            for t in texts:
                v = self._cache.get(t)
                if v is None:  # evicted meanwhile by another thread
                    v = np.asarray(self.inner.embed([t])[0], np.float32)
                out.append(v)
        return np.stack(out) if out else np.zeros((0, self.dim), np.float32)


def _noop() -> None:
    return None


def _class_vectors(m: Map, embedder) -> np.ndarray | None:
    """The map's class embeddings, row i = m.classes[i], when they are in this embedder's space, else None."""
    index = m.class_index if m.classes else None
    if index is None or index.ntotal != len(m.classes) or index.d != getattr(embedder, "dim", -1) \
            or (m.embedder and m.embedder != getattr(embedder, "name", None)):
        return None
    return index.reconstruct_n(0, index.ntotal)


def _exact_class_first(text: str, classes: list[str]) -> list[str]:
    """The matched classes a query may be answered with: when the query names one of them exactly (after
    normalising: "the Toaster" names "toaster"), that one alone, so "toaster" never also returns the toaster oven
    the matcher found close by; otherwise all of them (the query is ambiguous: "oven" -> microwave, toaster oven)."""
    if len(classes) < 2:
        return classes
    said = vocab_normalize(text)
    exact = [c for c in classes if vocab_normalize(c) == said]
    return exact[:1] or classes


def _spread(items: list[int], n: int) -> list[int]:
    """Up to n items evenly spread over the list (keyframes are in time order)."""
    if len(items) <= n:
        return list(items)
    idx = np.linspace(0, len(items) - 1, n).round().astype(int)
    return [items[i] for i in sorted(set(idx.tolist()))]
