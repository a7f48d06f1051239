"""The whole chain on a tiny simulated log: simulate -> mapper build -> mapstore verify -> query -> eval."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    d = tmp_path_factory.mktemp("e2e")
    log, out = d / "office.mcap", d / "office.map"
    run = lambda *a: subprocess.run([sys.executable, "-m", *a], capture_output=True, text=True, timeout=600)
    r = run("mapper.cli", "simulate", "--scene", "office", "--frames", "48", "--width", "80", "--height", "60",
            "--out", str(log))
    assert r.returncode == 0, r.stderr
    r = run("mapper.cli", "build", str(log), "--out", str(out), "--preset", "fast", "--poses", "log", "--json")
    assert r.returncode == 0, r.stderr
    return log, out, json.loads(r.stdout)


def test_build_stores_objects_classes_and_instance_labels(built):
    from mapstore import open_map, verify

    log, out, report = built
    assert not verify(out).problems
    m = open_map(out)
    labels = {o.label for o in m.objects}
    assert {"office chair", "desk"} <= labels
    assert {c.label for c in m.classes} == labels
    assert m.config["segmenter"] == "annotations"
    assert "office chair" in m.config["instance_labels"].values()
    ids = np.asarray(m.splats.object_ids)
    # The furniture's Gaussians carry object ids: about as many as the share of object pixels in the keyframes.
    pixel_share = np.mean([np.mean(m.keyframe_instances(k.id) > 0) for k in m.keyframes])
    assert (ids > 0).mean() > 0.5 * pixel_share


def test_query_on_a_built_map_lands_on_the_chairs(built):
    from mapper.sim import ground_truth_objects, make_scene
    from queryd import QueryEngine
    from queryd._eval import score_query

    log, out, _ = built
    engine = QueryEngine.from_map_dir(out, plan=False)
    hits = engine.localize("swivel chair").objects
    gt = [(np.asarray(g.min), np.asarray(g.max)) for g in ground_truth_objects(make_scene("office", seed=0))
          if g.label == "office chair"]
    tp, precision, recall, _ = score_query([(h.bbox_min, h.bbox_max) for h in hits], gt)
    assert tp >= 1 and precision >= 0.5


def test_eval_cli_prints_the_table(built):
    log, out, _ = built
    r = subprocess.run([sys.executable, "-m", "queryd.cli", "eval", str(out), "--log", str(log), "--json"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout)
    assert set(result["methods"]) == {"go-slam", "baseline1", "baseline2"}
    assert result["methods"]["go-slam"]["recall"] > 0
