"""Query answers in Foxglove: `queryd ask --mcap OUT.mcap` records them, `queryd serve --foxglove PORT` shows each
one live over the map (mapstore's view) as it is answered.

Topic /goslam/query (foxglove.SceneUpdate, frame `map`): per answer, one entity per returned object (its box and
"text -> label score" above it) and one for the PRM path (start green, goal red); each update replaces the last.
"""
from __future__ import annotations

import json
import threading
import time
from pathlib import Path
from typing import Sequence

import numpy as np

TOPIC_QUERY = "/goslam/query"
BOX_RGB = (230, 30, 30)
PATH_RGB = (0, 190, 255)


def answer_entities(reply: dict, *, key: str, stamp_ns: int) -> list:
    """SceneEntities of one reply (CONTRACT.md section 3): `<key>/object/<i>` boxes and `<key>/path`."""
    from mapstore import box_entity, path_entity

    out = []
    for i, o in enumerate(reply.get("objects") or [], 1):
        out.append(box_entity(f"{key}/object/{i}", o["bbox_min"], o["bbox_max"],
                              text=f"{reply['query']!r} -> {o['label']} {o['score']:.2f}", rgb=BOX_RGB,
                              stamp_ns=stamp_ns, fill_alpha=0.35,
                              metadata={"query": reply["query"], "label": o["label"], "score": f"{o['score']:.3f}",
                                        "object_ids": ",".join(str(v) for v in o["object_ids"]),
                                        "gaussians": str(o["gaussian_count"])}))
    path = reply.get("path")
    if path and path.get("waypoints"):
        out.append(path_entity(f"{key}/path", np.asarray(path["waypoints"], np.float64), rgb=PATH_RGB,
                               stamp_ns=stamp_ns, text=f"{path['planner']} {path['length_m']:.2f} m"))
    return out


def answers_update(answers: Sequence[tuple[str, dict]], *, stamp_ns: int):
    """One SceneUpdate of (key, reply) pairs that replaces whatever /goslam/query showed before."""
    from mapstore import scene_update

    ents = [e for key, reply in answers for e in answer_entities(reply, key=key, stamp_ns=stamp_ns)]
    return scene_update(ents, replace=True, stamp_ns=stamp_ns)


def write_answers_mcap(answers: Sequence[tuple[str, dict]], out: Path, *, map_dir: Path | None = None):
    """`queryd ask --mcap`: the answers (key, reply) as an MCAP file (atomic), each reply also kept verbatim as a
    metadata record; with `map_dir`, the map's splats, objects and trajectory are recorded too, for context."""
    from mapstore import open_map, static_messages, write_mcap

    now = time.time_ns()
    messages = [(TOPIC_QUERY, now, answers_update(answers, stamp_ns=now))]
    if map_dir is not None:
        with open_map(map_dir) as m:
            messages += [(topic, now, msg) for topic, msg in static_messages(m, stamp_ns=now)]
    meta = {f"goslam.answer.{i}": {"key": key, "reply": json.dumps(reply)} for i, (key, reply) in enumerate(answers)}
    return write_mcap(out, messages, metadata=meta)


class PublishingEngine:
    """An Engine (see _server.Engine) that answers through `inner` and shows each answer on a Foxglove view."""

    def __init__(self, inner, view, *, key: str) -> None:
        self._inner = inner
        self._view = view
        self._key = key
        self._lock = threading.Lock()   # answers from several workers: the latest published is the latest answered

    def answer(self, request) -> dict:
        reply = self._inner.answer(request)
        now = time.time_ns()
        with self._lock:
            try:
                self._view.publish(TOPIC_QUERY, answers_update([(self._key, reply)], stamp_ns=now))
            except Exception:  # noqa: BLE001 - the viewer is a side show: a query is answered whatever it does
                import logging

                logging.getLogger("queryd").exception("could not publish the answer to Foxglove")
        return reply

    @property
    def map_id(self) -> str | None:
        return getattr(self._inner, "map_id", None)

    def info(self, **options) -> dict:
        return self._inner.info(**options)

    def close(self) -> None:
        self._inner.close()
