"""`mapstore export --ply --sh-degree 3 --axes ...`: the INRIA 3DGS field set, read back with plyfile."""
from __future__ import annotations

import numpy as np
import pytest
from plyfile import PlyData

import mapstore as ms
from mapstore import SH_C0
from mapstore.cli import main

INRIA_FIELDS = (["x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2"]
                + [f"f_rest_{i}" for i in range(45)]
                + ["opacity", "scale_0", "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"])


def _inria_load(path):
    """What the INRIA 3DGS loader (GaussianModel.load_ply) does with a file, as arrays: it asserts the f_rest count
    for SH degree 3 and gathers every property by name."""
    v = PlyData.read(str(path)).elements[0]
    names = [p.name for p in v.properties]
    extra = sorted([n for n in names if n.startswith("f_rest_")], key=lambda n: int(n.split("_")[-1]))
    assert len(extra) == 3 * (3 + 1) ** 2 - 3
    xyz = np.stack([v["x"], v["y"], v["z"]], axis=1)
    f_dc = np.stack([v["f_dc_0"], v["f_dc_1"], v["f_dc_2"]], axis=1)
    f_rest = np.stack([v[n] for n in extra], axis=1)
    scales = np.stack([v[n] for n in sorted((n for n in names if n.startswith("scale_")))], axis=1)
    rots = np.stack([v[n] for n in sorted((n for n in names if n.startswith("rot")))], axis=1)
    return names, xyz, f_dc, f_rest, np.asarray(v["opacity"]), scales, rots, np.asarray(v["object_id"])


def _splats(built_map):
    with ms.open_map(built_map) as m:
        return m.splats.load()


def test_sh3_z_up_has_the_62_inria_fields_and_values_round_trip(built_map, tmp_path, capsys):
    out = tmp_path / "inria.ply"
    assert main(["export", str(built_map), "--ply", str(out), "--sh-degree", "3"]) == 0
    assert "SH degree 3" in capsys.readouterr().out
    names, xyz, f_dc, f_rest, opacity, scales, rots, ids = _inria_load(out)
    assert names[:62] == INRIA_FIELDS and names[62:] == ["object_id"]
    s = _splats(built_map)
    np.testing.assert_array_equal(xyz, s.means)
    np.testing.assert_allclose(f_dc * SH_C0 + 0.5, s.colors, atol=1e-6)
    assert not np.any(f_rest)
    np.testing.assert_allclose(1 / (1 + np.exp(-opacity.astype(np.float64))), s.opacities, atol=1e-6)
    np.testing.assert_array_equal(scales, np.repeat(s.log_scales, 3, axis=1))   # isotropic: three equal scales
    np.testing.assert_array_equal(rots, s.rotations)
    np.testing.assert_array_equal(ids, s.object_ids)


def test_opencv_axes_turn_means_and_rotations_and_keep_the_rest(built_map, tmp_path):
    out = tmp_path / "cv.ply"
    assert main(["export", str(built_map), "--ply", str(out), "--sh-degree", "3", "--axes", "opencv"]) == 0
    _, xyz, f_dc, _, opacity, scales, rots, ids = _inria_load(out)
    s = _splats(built_map)
    # OpenCV / COLMAP: y down, z forward; the map's up (+z) becomes -y, its +y becomes +z
    np.testing.assert_allclose(xyz[:, 0], s.means[:, 0], atol=1e-6)
    np.testing.assert_allclose(xyz[:, 1], -s.means[:, 2], atol=1e-6)
    np.testing.assert_allclose(xyz[:, 2], s.means[:, 1], atol=1e-6)
    r_cv = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], float)
    np.testing.assert_allclose(ms.quat_to_matrix(rots.astype(np.float64)),
                               r_cv @ ms.quat_to_matrix(s.rotations.astype(np.float64)), atol=1e-5)
    np.testing.assert_allclose(np.linalg.norm(rots, axis=1), np.linalg.norm(s.rotations, axis=1), atol=1e-5)
    np.testing.assert_allclose(f_dc * SH_C0 + 0.5, s.colors, atol=1e-6)
    np.testing.assert_array_equal(scales, np.repeat(s.log_scales, 3, axis=1))
    np.testing.assert_array_equal(ids, s.object_ids)


def test_anisotropic_map_exports_its_three_scales(tmp_path, content):
    from ._helpers import make_content, write_map

    c = make_content(seed=3, n_splats=200, isotropic=False)
    mp = write_map(tmp_path / "aniso", c)
    out = tmp_path / "a.ply"
    assert main(["export", str(mp), "--ply", str(out), "--sh-degree", "3"]) == 0
    _, xyz, _, _, _, scales, _, _ = _inria_load(out)
    np.testing.assert_array_equal(xyz, c["splats"].means)
    np.testing.assert_array_equal(scales, c["splats"].log_scales)


def test_default_export_is_still_the_maps_own_file(built_map, tmp_path):
    out = tmp_path / "plain.ply"
    assert main(["export", str(built_map), "--ply", str(out)]) == 0
    assert out.read_bytes() == (built_map / "splats.ply").read_bytes()
    names = [p.name for p in PlyData.read(str(out)).elements[0].properties]
    assert not any(n.startswith("f_rest_") for n in names)


def test_degree_3_of_a_damaged_map_is_refused(map_copy, tmp_path, capsys):
    ply = map_copy / "splats.ply"
    data = bytearray(ply.read_bytes())
    data[-5] ^= 0xFF
    ply.write_bytes(bytes(data))
    out = tmp_path / "x.ply"
    assert main(["export", str(map_copy), "--ply", str(out), "--sh-degree", "3"]) == 2
    assert "splats.ply" in capsys.readouterr().err
    assert not out.exists() and list(tmp_path.glob(".x.ply*")) == []


@pytest.mark.parametrize("flag,value", [("--sh-degree", "2"), ("--axes", "y-up")])
def test_bad_export_options_exit_2(built_map, tmp_path, flag, value, capsys):
    with pytest.raises(SystemExit) as e:
        main(["export", str(built_map), "--ply", str(tmp_path / "o.ply"), flag, value])
    assert e.value.code == 2
    assert flag in capsys.readouterr().err
