"""Maps and logs for bench_queryd: cached oracle maps (simulator ground truth) or user-given `mapper build` maps.

An oracle map is `tests/queryd/_oracle_map.build_oracle_map` (back-projected ground-truth pixels, exact instance ids,
no SLAM): it isolates the daemon's own cost from map quality. Its evaluation log is `mapper.sim.simulate_log` with
the same scene, frames, size and seed 0, so /groundtruth/objects matches the map's instance ids.
"""
from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

CACHE_VERSION = 1          # bump when the oracle map recipe changes, so stale caches are rebuilt
DEFAULT_CACHE = Path(tempfile.gettempdir()) / "goslam-bench-queryd"


class BenchInputError(Exception):
    """A --maps / --logs argument the benchmark cannot use (exit 2 with this message)."""


@dataclass(frozen=True)
class BenchMap:
    scene: str | None          # simulated scene name (office, living, bedroom) when known: picks the query set
    map_dir: Path
    log: Path | None           # log with /groundtruth/objects (evaluation), None when unknown
    source: str                # "oracle map from simulator ground truth" | "mapper build map"
    frames: int | None = None
    width: int | None = None
    height: int | None = None


def _scenes() -> tuple[str, ...]:
    from mapper.sim import SCENES

    return tuple(SCENES)


def _oracle_paths(scene: str, frames: int, width: int, height: int, cache: Path) -> BenchMap:
    root = Path(cache) / f"v{CACHE_VERSION}-{scene}-{frames}f-{width}x{height}"
    return BenchMap(scene, root / "map", root / f"{scene}.mcap", "oracle map from simulator ground truth", frames,
                    width, height)


def cached_oracle_map(scene: str, *, frames: int, width: int, height: int, cache: Path = DEFAULT_CACHE
                      ) -> BenchMap | None:
    """The cached oracle map and log of `scene` when both are there and the map opens, else None."""
    from mapstore import MapstoreError, open_map

    bm = _oracle_paths(scene, frames, width, height, cache)
    if not bm.log.is_file():
        return None
    try:
        open_map(bm.map_dir)
    except MapstoreError:
        return None  # damaged or partial: the caller rebuilds it
    return bm


def build_oracle_map_cached(scene: str, *, frames: int, width: int, height: int, cache: Path = DEFAULT_CACHE,
                            embedder=None) -> tuple[BenchMap, float]:
    """(Re)build the oracle map and log of `scene` into the cache; returns (map, seconds)."""
    import time

    from tests.queryd._oracle_map import build_oracle_map

    bm = _oracle_paths(scene, frames, width, height, cache)
    root, map_dir, log = bm.map_dir.parent, bm.map_dir, bm.log
    t0 = time.perf_counter()
    root.mkdir(parents=True, exist_ok=True)
    # Build beside the target and rename: a half-built cache entry is never picked up by the next run.
    tmp = Path(tempfile.mkdtemp(dir=root, prefix=".build-"))
    try:
        build_oracle_map(tmp / "map", scene=scene, frames=frames, width=width, height=height, embedder=embedder)
        from mapper.sim import simulate_log

        simulate_log(scene, tmp / "log.mcap", frames=frames, width=width, height=height, seed=0, progress=False)
        if map_dir.exists():
            shutil.rmtree(map_dir)
        os.replace(tmp / "map", map_dir)
        os.replace(tmp / "log.mcap", log)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return bm, time.perf_counter() - t0


def _guess_scene(*names: str) -> str | None:
    scenes = _scenes()
    for name in names:
        low = name.lower()
        for s in scenes:
            if s in low:
                return s
    return None


def _find_log(map_dir: Path) -> Path | None:
    """A log next to the map: MAP.mcap, MAP_DIR/../<name>.mcap, or the manifest's source_log."""
    import json

    cands = [map_dir.with_suffix(".mcap"), map_dir.parent / f"{map_dir.name}.mcap"]
    try:
        src = json.loads((map_dir / "manifest.json").read_text()).get("source_log")
    except (OSError, ValueError):
        src = None
    if isinstance(src, dict):   # format v2: {"path", "sha256", "size"}
        src = src.get("path")
    if isinstance(src, str) and src:
        p = Path(src)
        cands.append(p if p.is_absolute() else map_dir.parent / p)
    logs = sorted(map_dir.parent.glob("*.mcap"))
    if len(logs) == 1:
        cands.append(logs[0])
    return next((c for c in cands if c.is_file()), None)


def given_maps(maps: list[Path], logs: list[Path] | None, scenes: list[str] | None) -> list[BenchMap]:
    """--maps DIR ... [--logs LOG ...] [--scene NAME ...]: real maps, each checked with open_map."""
    from mapstore import MapstoreError, open_map

    if logs and len(logs) != len(maps):
        raise BenchInputError(f"--logs: got {len(logs)} logs for {len(maps)} maps (give one log per map, same order)")
    if scenes and len(scenes) != len(maps):
        raise BenchInputError(f"--scene: got {len(scenes)} names for {len(maps)} maps (one per map, same order)")
    out = []
    for i, m in enumerate(maps):
        m = Path(m)
        try:
            open_map(m)
        except MapstoreError as exc:
            raise BenchInputError(f"--maps {m}: not a readable map ({exc})") from None
        log = Path(logs[i]) if logs else _find_log(m)
        if log is not None and not log.is_file():
            raise BenchInputError(f"--logs {log}: no such file")
        scene = scenes[i] if scenes else _guess_scene(m.resolve().name, m.resolve().parent.name,
                                                      log.stem if log else "")
        if scene is not None and scene not in _scenes():
            raise BenchInputError(f"--scene {scene!r}: unknown scene (known: {', '.join(_scenes())})")
        out.append(BenchMap(scene, m, log, "maps given with --maps (`mapper build` output)"))
    return out


def query_texts(bm: BenchMap) -> list[str]:
    """The scene's default query set (queryd/queries/<scene>.json); without a scene, one query per map label."""
    import json

    from queryd._eval import default_query_file

    qf = default_query_file(bm.scene) if bm.scene else None
    if qf is not None:
        return [q["text"] for q in json.loads(qf.read_text())]
    from mapstore import open_map

    return sorted({o.label for o in open_map(bm.map_dir).objects})
