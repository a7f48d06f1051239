"""Kernels of the real-camera ingest against their obviously-correct twins: RVL, compressedDepth, undistortion,
depth registration, /tf interpolation, and topic discovery as a pure function of the channels."""
from __future__ import annotations

import numpy as np
import pytest

from mapper.ingest import (CameraModel, ChannelSummary, MissingTopicError, Topics, UnsupportedEncodingError,
                           decode_compressed_depth, encode_compressed_depth, register_depth, register_depth_reference,
                           resolve_topics, rvl_decode, rvl_decode_reference, rvl_encode, undistort_maps,
                           undistort_maps_reference)
from mapper.ingest import _msgdefs as md
from mapper.ingest._camera import remap_depth, remap_depth_reference
from mapper.ingest._tf import TfBuffer
from mapstore import pose_from_quat_trans


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_rvl_round_trip_and_reference(seed):
    rng = np.random.default_rng(seed)
    a = rng.integers(1, 65535, (37, 23)).astype(np.uint16)
    a[rng.random(a.shape) < 0.35] = 0
    a[:4] = 0                                 # a long run of zeros
    a[-1, -7:] = 0                            # ends in zeros
    stream = rvl_encode(a)
    np.testing.assert_array_equal(rvl_decode(stream, a.size).reshape(a.shape), a)
    np.testing.assert_array_equal(rvl_decode_reference(stream, a.size).reshape(a.shape), a)
    with pytest.raises(ValueError, match="RVL"):
        rvl_decode(stream[: len(stream) // 3], a.size)


@pytest.mark.parametrize("encoding", ["16UC1", "32FC1"])
@pytest.mark.parametrize("compression", ["png", "rvl"])
def test_compressed_depth_codecs(encoding, compression):
    rng = np.random.default_rng(4)
    d = rng.uniform(0.3, 6.0, (12, 16)).astype(np.float32)
    d[0, :4] = 0
    d[1, 0] = np.nan
    fmt, data = encode_compressed_depth(d, encoding=encoding, compression=compression)
    assert fmt == f"{encoding}; compressedDepth {compression}" and data[:4] == b"\x01\0\0\0"
    out = decode_compressed_depth(fmt, data)
    ok = np.isfinite(d) & (d > 0)
    assert np.all(out[~ok] == 0)
    # 16UC1 is exact to the millimetre; 32FC1 is quantised inverse depth (image_transport's default parameters)
    tol = 5e-4 if encoding == "16UC1" else 0.004 * 6.0 ** 2 / 1.0
    assert np.abs(out[ok] - d[ok]).max() <= tol


def test_invalid_depth_codes_16uc1():
    mm = np.array([[0, 1000, 65535, 2500]], np.uint16)
    from PIL import Image
    import io
    import struct

    buf = io.BytesIO()
    Image.fromarray(mm).save(buf, format="PNG")
    data = struct.pack("<iff", 1, 0.0, 0.0) + buf.getvalue()
    np.testing.assert_array_equal(decode_compressed_depth("16UC1; compressedDepth png", data), [[0, 1.0, 0, 2.5]])
    # the old, header-only format string is png too
    np.testing.assert_array_equal(decode_compressed_depth("16UC1; compressedDepth", data), [[0, 1.0, 0, 2.5]])


def _cam(model, d, w=24, h=18):
    k = np.array([[30.0, 0, 11.3], [0, 31.0, 8.6], [0, 0, 1]])
    return CameraModel(k, w, h, model, d)


@pytest.mark.parametrize("model,d", [("plumb_bob", (-0.2, 0.05, 0.001, -0.002, 0.01)),
                                     ("rational_polynomial", (-0.2, 0.05, 0.001, -0.002, 0.01, 0.02, 0.001, 0.003)),
                                     ("equidistant", (0.1, -0.02, 0.005, -0.001))])
def test_undistort_maps_match_the_reference(model, d):
    cam = _cam(model, d)
    mu, mv = undistort_maps(cam)
    ru, rv = undistort_maps_reference(cam)
    np.testing.assert_allclose(mu, ru, atol=1e-4)
    np.testing.assert_allclose(mv, rv, atol=1e-4)
    assert np.abs(mu - np.arange(24)[None, :]).max() > 0.5      # it really moves pixels


def test_short_d_is_padded_and_unknown_models_refused():
    assert _cam("plumb_bob", (-0.1,)).coefficients() == (-0.1, 0.0, 0.0, 0.0, 0.0)
    assert _cam("kannala_brandt", (0.1,)).unsupported_reason() is not None
    assert _cam("kannala_brandt", (0.0, 0.0)).unsupported_reason() is None    # no distortion to undo
    assert "coefficients" in _cam("plumb_bob", (0, 0, 0, 0, 0, 0.3)).unsupported_reason()


def test_remap_depth_never_blends_across_an_edge():
    d = np.full((10, 10), 1.0, np.float32)
    d[:, 5:] = 3.0
    d[0, 0] = 0.0
    mu = np.full((1, 4), 4.5, np.float32)
    mv = np.array([[3.0, 3.0, 3.0, 0.3]], np.float32)
    mu[0, 3] = 0.4
    out = remap_depth(d, mu, mv)
    ref = remap_depth_reference(d, mu, mv)
    np.testing.assert_array_equal(out, ref)
    assert set(np.unique(out[0, :3])) <= {1.0, 3.0}       # nearest, never 2.0
    rng = np.random.default_rng(1)
    smooth = (1.0 + 0.01 * rng.random((10, 10))).astype(np.float32)
    mu, mv = rng.uniform(-1, 10, (2, 5, 7)).astype(np.float32)
    np.testing.assert_allclose(remap_depth(smooth, mu, mv), remap_depth_reference(smooth, mu, mv), atol=1e-6)


def test_register_depth_matches_the_reference_and_the_geometry():
    # a tilted plane seen by a depth camera 2 cm to the side of the colour camera
    w, h = 20, 15
    kd = np.array([[18.0, 0, 9.7], [0, 18.5, 7.2], [0, 0, 1]])
    kc = np.array([[20.0, 0, 9.5], [0, 20.0, 7.0], [0, 0, 1]])
    color_from_depth = pose_from_quat_trans([np.cos(0.01), 0, np.sin(0.01), 0], [-0.02, 0.001, 0.0])
    v, u = np.mgrid[0:h, 0:w].astype(np.float64)
    # plane z = 2 + 0.3 x in the depth frame: depth along each pixel ray
    x = (u - kd[0, 2]) / kd[0, 0]
    depth = (2.0 / (1 - 0.3 * x)).astype(np.float32)
    depth[5:8, 5:8] = 1.0                      # a box in front: occlusion edges
    kw = dict(depth_k=kd, color_k=kc, color_from_depth=color_from_depth, color_size=(w, h))
    fast = register_depth(depth, **kw)
    ref = register_depth_reference(depth, **kw)
    np.testing.assert_allclose(fast, ref, atol=1e-5)
    # on the plane, away from the box, every colour pixel's depth is the ray-plane intersection
    d_from_c = np.linalg.inv(color_from_depth)
    n_d = np.array([-0.3, 0.0, 1.0])            # plane n . X = 2 in the depth frame
    ray = np.stack([(u - kc[0, 2]) / kc[0, 0], (v - kc[1, 2]) / kc[1, 1], np.ones_like(u)], -1)
    r, t = d_from_c[:3, :3], d_from_c[:3, 3]
    z = (2.0 - n_d @ t) / (ray @ (r.T @ n_d))
    plane = (fast > 0) & (fast > 1.5)
    assert plane.mean() > 0.6
    np.testing.assert_allclose(fast[plane], z[plane], rtol=2e-3)


def test_tf_interpolation_matches_scipy_slerp():
    tf = TfBuffer()
    rng = np.random.default_rng(5)
    stamps = np.cumsum(rng.integers(20, 40, 30)) * 1_000_000
    for s in stamps:
        q = rng.normal(size=4)
        tf.add("odom", "base_link", rng.normal(size=3), q / np.linalg.norm(q), stamp_ns=int(s), static=False)
    tf.add("base_link", "cam", (0.1, 0, 0.3), (0.5, -0.5, 0.5, -0.5), stamp_ns=0, static=True)
    for s in rng.integers(stamps[0], stamps[-1], 50):
        a = tf.lookup("odom", "cam", int(s), tol_ns=0, max_gap_ns=10**9)
        b = tf.lookup_reference("odom", "cam", int(s), max_gap_ns=10**9)
        np.testing.assert_allclose(a, b, atol=1e-9)
    m, why = tf.resolve("odom", "cam", int(stamps[3] + 1), tol_ns=0, max_gap_ns=1)
    assert m is None and why == "gap"
    assert tf.root_of("cam") == "odom"


def _ch(topic, type_name, encoding=None, size=(16, 12), info=False, frame=""):
    return ChannelSummary(topic=topic, type=type_name, count=3, encoding=encoding, size=size, has_camera_info=info,
                          frame_id=frame)


REALSENSE = [
    _ch("/camera/camera/color/image_raw", md.IMAGE, "rgb8"),
    _ch("/camera/camera/color/camera_info", md.CAMERA_INFO, info=True),
    _ch("/camera/camera/depth/image_rect_raw", md.IMAGE, "16UC1", size=(8, 6)),
    _ch("/camera/camera/depth/camera_info", md.CAMERA_INFO, info=True),
    _ch("/camera/camera/aligned_depth_to_color/image_raw", md.IMAGE, "16UC1"),
    _ch("/camera/camera/aligned_depth_to_color/image_raw/compressedDepth", md.COMPRESSED_IMAGE,
        "16UC1; compressedDepth png"),
    _ch("/camera/camera/aligned_depth_to_color/camera_info", md.CAMERA_INFO, info=True),
    _ch("/tf", md.TF_MESSAGE), _ch("/tf_static", md.TF_MESSAGE),
]


def test_resolve_topics_on_realsense_names():
    rt = resolve_topics(REALSENSE, Topics())
    assert rt.color == "/camera/camera/color/image_raw"
    assert rt.depth == "/camera/camera/aligned_depth_to_color/image_raw"     # raw beats its compressedDepth twin
    assert rt.camera_info == "/camera/camera/color/camera_info"
    assert rt.tf == ("/tf", "/tf_static") and len(rt.choices) == 3
    only_compressed = [c for c in REALSENSE if c.topic != "/camera/camera/aligned_depth_to_color/image_raw"]
    rt = resolve_topics(only_compressed, Topics())
    assert rt.depth.endswith("/compressedDepth") and rt.depth_compressed
    no_aligned = [c for c in only_compressed if "aligned" not in c.topic]
    rt = resolve_topics(no_aligned, Topics())
    assert rt.depth == "/camera/camera/depth/image_rect_raw"
    assert rt.depth_camera_info == "/camera/camera/depth/camera_info"


def test_resolve_topics_errors_name_the_topics_that_are_there():
    chans = [c for c in REALSENSE if "depth" not in c.topic]
    with pytest.raises(MissingTopicError) as ei:
        resolve_topics(chans, Topics())
    assert "/camera/camera/color/image_raw (Image, rgb8)" in str(ei.value)
    bad = [*chans, _ch("/camera/depth/image_raw/compressedDepth", md.COMPRESSED_IMAGE, "16UC1; compressedDepth zip")]
    with pytest.raises(UnsupportedEncodingError, match="compressedDepth zip"):
        resolve_topics(bad, Topics())


def test_undistorter_equals_the_remap_functions():
    from mapper.ingest import Undistorter
    from mapper.ingest._camera import remap_bilinear, remap_nearest

    cam = _cam("plumb_bob", (-0.25, 0.06, 0.002, -0.001, 0.0))
    und = Undistorter(cam)
    rng = np.random.default_rng(2)
    rgb = rng.integers(0, 256, (18, 24, 3), dtype=np.uint8)
    depth = (1.0 + 0.01 * rng.random((18, 24))).astype(np.float32)
    depth[:, 12:] += 1.0
    depth[3, 3] = 0
    ids = rng.integers(0, 5, (18, 24)).astype(np.uint16)
    np.testing.assert_array_equal(und.color(rgb), remap_bilinear(rgb, und.map_u, und.map_v))
    np.testing.assert_allclose(und.depth(depth), remap_depth(depth, und.map_u, und.map_v), atol=1e-6)
    np.testing.assert_array_equal(und.labels(ids), remap_nearest(ids, und.map_u, und.map_v))
