"""`queryd ask --png`: the answer's objects and path drawn over a top-down picture of the map."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def draw_answer(map_dir: Path, reply: dict, out: Path) -> None:
    from mapstore import open_map, render_top_down

    m = open_map(map_dir)
    ids = [int(i) for o in reply.get("objects", []) for i in o["object_ids"]]
    path = reply.get("path")
    path_xyz = np.asarray(path["waypoints"], float) if path else None
    render_top_down(m, path_xyz=path_xyz, highlight_ids=ids, out=out)
