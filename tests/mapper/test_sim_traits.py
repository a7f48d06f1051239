"""Real-sensor traits of the simulator (mapper.sim.SensorTraits): each does what it says on a tiny scene, the
logs go through the real ingest, and with every trait off the simulator writes exactly what it wrote before."""
from __future__ import annotations

import json
from itertools import islice

import numpy as np
import pytest

from mapper.cli import main
from mapper.ingest import LogReader, summarise_log
from mapper.sim import (RIGS, Renderer, camera_trajectory, SensorTraits, SimulateOptionError, exposure_gains, forward_register,
                        forward_register_reference, intrinsics_for, kinect_v1_noise, make_scene,
                        realsense_d435_noise, render_frames, simulate_log)
from mapper.sim._scene import CameraPath, Light, Material, Part, Scene, SceneObject
from mapper.sim._sensor import (EDGE_JUMP, edge_candidates, emitter_shadow, exposure_poses, mixed_pixels,
                                sensor_frame, weak_return_drop)
from mapstore import look_at

W, H = 64, 48


def tiny_scene() -> Scene:
    """A 4 x 4 x 2.6 m room with one 0.6 m box: a sharp fg / bg depth edge in front of the camera."""
    grey = Material((0.6, 0.6, 0.6), "noise")
    box = SceneObject(id=1, label="box", parts=(Part("box", (0.6, 0.6, 0.8), (0.0, 0.0, 0.4)),),
                      position=(2.0, 2.0, 0.0), yaw=0.0, material=Material((0.8, 0.3, 0.2), "wood"))
    return Scene(name="tiny", size=(4.0, 4.0, 2.6), floor=grey, walls=Material((0.7, 0.7, 0.6), "plaster"),
                 ceiling=grey, objects=(box,), lights=(Light(0.7, direction=(0.2, 0.3, -1.0)),), ambient=0.35,
                 path=CameraPath(center=(2.0, 2.0), radii=(1.0, 1.0), height_m=1.2), texture_seed=3)


def tiny_pose(x: float = 2.0) -> np.ndarray:
    return look_at(np.array([x, 0.5, 0.7]), np.array([x, 2.0, 0.5]))


@pytest.fixture(scope="module")
def tiny():
    sc = tiny_scene()
    return sc, Renderer(sc), intrinsics_for(width=W, height=H)


def test_all_traits_off_is_exactly_the_old_simulator(tmp_path):
    """Default traits change nothing: the same frames as a plain cast + shade, and a byte-identical log."""
    sc = make_scene("office", seed=0)
    plain = list(islice(render_frames(sc, frames=30, width=W, height=H, seed=3), 3))
    off = list(islice(render_frames(sc, frames=30, width=W, height=H, seed=3, traits=SensorTraits()), 3))
    r = Renderer(sc)
    intr = intrinsics_for(width=W, height=H)
    for a, b in zip(plain, off):
        hits = r.cast(a.world_from_camera, intr)
        assert np.array_equal(a.rgb, r.shade(hits)) and np.array_equal(a.depth_m, hits.depth_m)
        assert np.array_equal(a.rgb, b.rgb) and np.array_equal(a.depth_m, b.depth_m)
        assert b.depth_intrinsics is None
    a = simulate_log("office", tmp_path / "a.mcap", frames=3, width=W, height=H, progress=False)
    b = simulate_log("office", tmp_path / "b.mcap", frames=3, width=W, height=H, progress=False,
                     traits=SensorTraits())
    assert a.read_bytes() == b.read_bytes()


def test_flying_pixels_lie_between_foreground_and_background_at_edges_only(tiny):
    sc, r, intr = tiny
    pose = tiny_pose()
    clean = r.cast(pose, intr).depth_m
    rng = np.random.default_rng(0)
    out, mixed = mixed_pixels(lambda o, d: r.cast_rays(o, d).depth_m, clean, intr, pose, rng)
    assert mixed.sum() >= 20                          # the box outline
    # nowhere else: every other pixel keeps its clean depth exactly
    assert np.array_equal(out[~mixed], clean[~mixed])
    # at an edge: each mixed pixel has neighbours on both sides of a jump
    pad = np.pad(clean, 1, mode="edge")
    nb = np.stack([pad[dy:dy + H, dx:dx + W] for dy in range(3) for dx in range(3)])
    lo, hi = nb.min(0), nb.max(0)
    assert np.all(hi[mixed] - lo[mixed] > EDGE_JUMP * lo[mixed])
    flying = mixed & (out > 0)
    dropped = mixed & (out == 0)
    assert flying.sum() > dropped.sum() > 0           # EDGE_DROP (35 %) return nothing
    # strictly between the foreground and background depths around it, not snapped to either
    z = out[flying]
    assert np.all(z > lo[flying] * (1 + 1e-3)) and np.all(z < hi[flying] * (1 - 1e-3))


def test_missing_returns_at_grazing_angles_and_on_dark_far_surfaces():
    rng = np.random.default_rng(1)
    z = np.full((50, 50), 2.0, np.float32)
    bright = np.full((50, 50), 0.6)
    assert not weak_return_drop(z, np.full((50, 50), 0.9), bright, rng).any()
    assert weak_return_drop(z, np.full((50, 50), 0.05), bright, rng).all()         # grazing
    dark = np.full((50, 50), 0.02)
    assert weak_return_drop(z * 1.5, np.full((50, 50), 0.9), dark, rng).all()      # dark and 3 m away
    assert not weak_return_drop(z * 0.4, np.full((50, 50), 0.9), dark, rng).any()  # the same surface at 0.8 m


def _blur_energy(rgb_a, rgb_b):
    return float(np.abs(rgb_a.astype(float) - rgb_b.astype(float)).mean())


def _sharpness(rgb):
    g = rgb.astype(float).mean(-1)
    return float(np.abs(np.diff(g, axis=1)).mean())


def test_motion_blur_grows_with_speed_and_is_zero_at_rest(tiny):
    sc, r, intr = tiny
    traits = SensorTraits(motion_blur_s=0.03)
    rest = np.stack([tiny_pose()] * 3)
    rgb_rest = sensor_frame(r, rest, 1, intr, traits, seed=0, gains=None)[0]
    sharp = r.shade(r.cast(rest[1], intr))
    assert np.array_equal(rgb_rest, sharp)
    assert len(exposure_poses(rest, 1, 0.03, intr)) == 1
    out = {}
    for speed in (0.01, 0.04):                         # metres per frame, sideways
        poses = np.stack([tiny_pose(2.0 - speed), tiny_pose(2.0), tiny_pose(2.0 + speed)])
        rgb = sensor_frame(r, poses, 1, intr, traits, seed=0, gains=None)[0]
        out[speed] = (_blur_energy(rgb, sharp), _sharpness(rgb))
    assert 0 < out[0.01][0] < out[0.04][0]
    assert _sharpness(sharp) > out[0.01][1] > out[0.04][1]


def test_exposure_drift_is_smooth_with_occasional_steps():
    g = exposure_gains(900, seed=5)
    stops = np.log2(g[:, 1])
    step = np.abs(np.diff(stops))
    assert stops.max() - stops.min() > 0.3             # it does drift
    assert step.max() < 0.15                           # never a jump within one frame (AE settles in ~0.15 s)
    assert np.median(step) < 0.01                      # smooth most of the time
    assert (step > 0.04).sum() >= 2                    # and auto-exposure steps happen
    wb = g[:, 0] / g[:, 1]
    assert 0.85 < wb.min() < wb.max() < 1.15 and wb.max() - wb.min() > 0.03
    assert np.array_equal(exposure_gains(300, seed=5), g[:300])    # frame k does not depend on the log length


def test_exposure_changes_brightness_clips_and_the_ingest_reads_it(tmp_path):
    traits = SensorTraits(exposure_drift=True)
    frames = 20
    log = simulate_log("office", tmp_path / "exp.mcap", frames=frames, width=W, height=H, progress=False,
                       traits=traits)
    clean = list(render_frames(make_scene("office", seed=0), frames=frames, width=W, height=H))
    read = list(LogReader(log).frames())
    assert len(read) == frames
    g = exposure_gains(frames, seed=0)[:, 1]
    ratio = np.array([f.rgb.mean() / c.rgb.mean() for f, c in zip(read, clean)])
    # brighter frames where the gain is higher (sRGB: ~gain^(1/2.4) away from clipping)
    assert np.corrcoef(ratio, g)[0, 1] > 0.95
    k = int(np.argmax(g))
    if g[k] > 1.2:
        assert (read[k].rgb == 255).mean() > (clean[k].rgb == 255).mean()   # clipped highlights
    assert np.array_equal(read[0].depth_m > 0, clean[0].depth_m > 0)       # colour only


def test_forward_registration_matches_its_reference():
    sc = make_scene("bedroom", seed=0)
    r = Renderer(sc)
    intr = intrinsics_for(width=20, height=16)
    rig = RIGS["realsense"]
    dk = rig.depth_intrinsics(intr)
    pose = camera_trajectory(sc, 30)[4]
    d = r.cast(pose @ rig.color_from_depth, dk).depth_m
    d[3, 4] = 0.0
    fast = forward_register(d, dk, intr, rig.color_from_depth)
    ref = forward_register_reference(d, dk, intr, rig.color_from_depth)
    np.testing.assert_allclose(fast, ref, rtol=1e-6)
    assert (fast > 0).mean() > 0.8


def test_registered_depth_has_occlusion_holes_beside_foreground_edges():
    r = Renderer(tiny_scene())
    intr = intrinsics_for(width=160, height=120)      # parallax of fg vs bg ~2 px: more than a footprint
    traits = SensorTraits(depth_camera="registered")
    pose = tiny_pose()
    _, depth, _, dk = sensor_frame(r, np.stack([pose]), 0, intr, traits, seed=0, gains=None)
    assert dk is None
    truth = r.cast(pose, intr).depth_m
    both = (depth > 0) & (truth > 0)
    assert np.median(np.abs(depth - truth)[both] / truth[both]) < 5e-3   # footprint splatting: <= 0.5 px off
    holes = (depth == 0) & (truth > 0)
    inner = holes.copy()                                # away from the borders the narrower IR FOV leaves
    inner[:, :12] = inner[:, -12:] = False
    inner[:12], inner[-12:] = False, False
    assert inner.sum() > 5
    # every such hole is background just beside the box, which the offset depth camera cannot see
    near_edge = np.array([edge_candidates(truth)[v - 3:v + 4, u - 3:u + 4].any() for v, u in zip(*np.nonzero(inner))])
    assert near_edge.all() and not (inner & (r.cast(pose, intr).instances == 1)).any()


def test_unregistered_depth_builds_through_the_ingest_and_matches_the_registered_variant(tmp_path):
    kw = dict(frames=4, width=80, height=60, progress=False)
    unreg = simulate_log("office", tmp_path / "unreg.mcap", traits=SensorTraits(depth_camera="unregistered"), **kw)
    reg = simulate_log("office", tmp_path / "reg.mcap", traits=SensorTraits(depth_camera="registered"), **kw)
    r = LogReader(unreg)
    assert r.info().depth_registered and any("registered" in c for c in r.choices)
    assert r.used_topics["depth_camera_info"] == "/camera/depth/camera_info"
    a = [f.depth_m for f in r.frames(max_frames=3)]
    b = [f.depth_m for f in LogReader(reg).frames(max_frames=3)]
    for da, db in zip(a, b):
        both = (da > 0) & (db > 0)
        assert both.mean() > 0.7                      # the Kinect IR camera's narrower FOV leaves borders
        rel = np.abs(da - db)[both] / db[both]
        assert np.median(rel) < 0.015                 # the driver-style splat is up to 0.5 px off
        # within a pixel: the ingest's exact registration lies inside the range of the driver-style splat's 3x3
        # neighbourhood (the splat keeps the nearest of overlapping footprints: up to ~1 px nearer on slopes)
        h, w = db.shape
        pad = np.pad(np.where(db > 0, db, np.nan), 1, constant_values=np.nan)
        nb = np.stack([pad[dy:dy + h, dx:dx + w] for dy in range(3) for dx in range(3)])
        sel = (da > 0) & np.isfinite(nb).any(0)
        lo, hi = np.nanmin(nb[:, sel], axis=0), np.nanmax(nb[:, sel], axis=0)
        within = (da[sel] >= lo * (1 - 2e-3)) & (da[sel] <= hi * (1 + 2e-3))
        assert within.mean() > 0.98, within.mean()
    assert not summarise_log(unreg).lacks          # what `mapper build` checks before it starts


def test_kinect_v1_noise_follows_nguyen_and_quantises_disparity():
    rng = np.random.default_rng(2)
    for z0 in (1.0, 3.0):
        z = np.full((200, 200), z0, np.float32)
        out = kinect_v1_noise(z, np.ones_like(z), rng).astype(np.float64)
        sigma = 0.0012 + 0.0019 * (z0 - 0.4) ** 2
        step = z0 ** 2 / (8 * 580.0 * 0.075)
        expect = np.sqrt(sigma ** 2 + step ** 2 / 12)
        assert 0.8 * expect < out.std() < 1.25 * expect, (z0, out.std(), expect)
        levels = np.unique(out)
        gaps = np.diff(levels)
        assert np.median(gaps) == pytest.approx(step, rel=0.1)          # disparity steps ~ z^2
    far = kinect_v1_noise(np.full((10, 10), 6.0, np.float32), np.ones((10, 10)), rng)
    assert not far.any()                                                # beyond 5 m: no return
    # noisier towards grazing angles
    z = np.full((200, 200), 2.0, np.float32)
    flat = kinect_v1_noise(z, np.ones_like(z), rng).std()
    slanted = kinect_v1_noise(z, np.full_like(z, np.cos(np.radians(80))), rng).std()
    assert slanted > 1.5 * flat


def test_kinect_lateral_noise_jitters_edges():
    rng = np.random.default_rng(3)
    z = np.full((120, 160), 3.0, np.float32)
    z[:, 80:] = 1.0
    out = kinect_v1_noise(z, np.ones_like(z), rng)
    col = out[:, 78:83]
    # columns next to the edge get samples from the other side, columns far from it never do
    assert ((col[:, 1] < 2) | (col[:, 2] > 2)).any()
    assert np.all(out[:, :75] > 2) and np.all(out[:, 86:] < 2)


def test_realsense_d435_noise_is_z_squared():
    rng = np.random.default_rng(4)
    stds = []
    for z0 in (1.0, 2.0, 4.0):
        out = realsense_d435_noise(np.full((200, 200), z0, np.float32), np.ones((200, 200)), rng)
        stds.append(out.std())
        expect = z0 ** 2 * 0.08 / (430.0 * 0.05)
        assert 0.85 * expect < out.std() < 1.15 * expect
    assert stds[2] / stds[1] == pytest.approx(4.0, rel=0.15)
    assert np.allclose(np.round(out * 1000), out * 1000, atol=1e-3)     # 1 mm depth units


def test_projector_shadow_lies_beside_the_foreground_edge(tiny):
    sc, r, intr = tiny
    rig = RIGS["kinect"]
    pose = tiny_pose()
    hits = r.cast(pose, intr)
    shadow = emitter_shadow(lambda o, d: r.cast_rays(o, d).depth_m, hits.points, hits.depth_m, pose, rig, intr)
    box = hits.instances == 1
    assert shadow.sum() > 5 and not (shadow & box).any()
    # the projector is right (+x) of the depth camera: the shadow falls on the background left of the box
    for v in np.nonzero(shadow.any(1))[0]:
        cols = np.nonzero(box[v])[0]
        su = np.nonzero(shadow[v])[0]
        su = su[(su > 2) & (su < W - 3)]
        if len(cols) and len(su):
            assert su.max() < cols.min()
            assert cols.min() - su.min() <= 4              # ~ f b (1/z_fg - 1/z_bg) pixels wide


def test_realistic_presets_and_options_are_checked(tmp_path, capsys):
    k = SensorTraits.realistic("kinect")
    assert k.depth_camera == "registered" and k.noise_model == "kinect" and k.exposure_drift and k.depth_edges
    assert k.motion_blur_s > 0 and SensorTraits.realistic("realsense").depth_camera == "unregistered"
    assert SensorTraits.realistic("kinect", motion_blur_s=0.0).motion_blur_s == 0.0
    for bad in ({"depth_camera": "aligned"}, {"noise_model": "tof"}, {"motion_blur_s": 0.5}):
        with pytest.raises(SimulateOptionError):
            SensorTraits(**bad)
    out = tmp_path / "real.mcap"
    assert main(["simulate", "--scene", "office", "--out", str(out), "--frames", "3", "--width", "32",
                 "--height", "24", "--realistic", "realsense", "--motion-blur", "0", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["sensor_traits"]["noise_model"] == "realsense" and info["sensor_traits"]["motion_blur_s"] == 0
    assert LogReader(out).info().depth_registered
    assert main(["simulate", "--scene", "office", "--out", str(tmp_path / "x.mcap"), "--frames", "2",
                 "--depth-noise", "--noise-model", "kinect"]) == 2
    assert "exclude each other" in capsys.readouterr().err
    assert not (tmp_path / "x.mcap").exists()
