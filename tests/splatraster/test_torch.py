"""The pure-torch tile rasterizer against the brute-force reference: forward, backward, finite differences."""
from __future__ import annotations

import math

import pytest
import torch

from mapper.slam._pose import pose_from_axis_angle_trans_t, pose_from_quat_trans_t
from splatraster._project import to_camera
from splatraster import RasterBackendError, backend_name, rasterize
from splatraster._reference import rasterize_camera_reference
from splatraster._torch import rasterize_camera_torch
from mapstore import Intrinsics

D = torch.float64
W, H = 64, 48
K = dict(fx=55.0, fy=52.0, cx=31.7, cy=23.2, width=W, height=H)


def _scene(n: int, seed: int, *, aniso: bool = False, dtype=D):
    """Random Gaussians in front of a camera at the origin, plus the awkward cases the culling must get right."""
    g = torch.Generator().manual_seed(seed)
    means = torch.randn(n, 3, generator=g, dtype=dtype) * torch.tensor([0.9, 0.7, 0.6], dtype=dtype)
    means[:, 2] += 2.0
    means[:4, 2] = torch.tensor([-1.0, 0.0, 0.005, 0.01], dtype=dtype)     # behind / at / just past the near plane
    means[4:8, 0] = torch.tensor([8.0, -8.0, 3.0, -3.0], dtype=dtype)      # off-screen, some overlapping the edge
    scales = torch.rand(n, 3 if aniso else 1, generator=g, dtype=dtype) * 0.12 + 0.01
    logits = torch.randn(n, generator=g, dtype=dtype) * 1.5
    logits[8:11] = torch.tensor([-7.0, -5.6, -5.4], dtype=dtype)           # opacity around 1/255: nearly transparent
    colors = torch.rand(n, 3, generator=g, dtype=dtype)
    rot = torch.randn(n, 4, generator=g, dtype=dtype) if aniso else None
    return means, scales.log(), logits, colors, rot


def _deep_stack(n: int, dtype=D):
    """Opaque Gaussians piled along the optical axis: every central pixel hits the 1e-4 transmittance stop."""
    z = torch.linspace(1.0, 3.0, n, dtype=dtype)
    jitter = torch.sin(torch.arange(n, dtype=dtype) * 1.7)[:, None] * 0.03
    means = torch.stack([jitter[:, 0], -jitter[:, 0] * 0.5, z], dim=1)
    log_scales = torch.full((n, 1), math.log(0.25), dtype=dtype)
    logits = torch.full((n,), 4.0, dtype=dtype) + 0.1 * torch.cos(torch.arange(n, dtype=dtype))
    colors = torch.rand(n, 3, generator=torch.Generator().manual_seed(3), dtype=dtype)
    return means, log_scales, logits, colors, None


def _render(fn, means, log_scales, logits, colors, rot, q, t, axis_angle=False):
    pose = pose_from_axis_angle_trans_t(q, t) if axis_angle else pose_from_quat_trans_t(q, t)
    mc, cc = to_camera(means, log_scales, pose, rot)
    return fn(mc, cc, colors, torch.sigmoid(logits), **K)


def _loss(out, seed=0):
    """A generic scalar with non-trivial weights on every output channel."""
    color, depth, sil = out
    g = torch.Generator().manual_seed(seed)
    wc = torch.rand(color.shape, generator=g, dtype=color.dtype)
    wd = torch.rand(depth.shape, generator=g, dtype=color.dtype)
    return (wc * color).sum() + (wd * depth).sum() + ((1 - sil) ** 2).sum()


def _compare(params, *, axis_angle=False, rtol=1e-7, atol=1e-9):
    means, log_scales, logits, colors, rot = params
    q = torch.tensor([0.0, 0.03, -0.02, 0.01], dtype=D) if axis_angle else torch.tensor([0.99, 0.03, -0.02, 0.01], dtype=D)
    t = torch.tensor([0.05, -0.03, 0.1], dtype=D)
    leaves = [x.clone().requires_grad_(True) for x in (means, log_scales, logits, colors, q, t)]
    rot_leaf = rot.clone().requires_grad_(True) if rot is not None else None
    grads = {}
    outs = {}
    for name, fn in (("ref", rasterize_camera_reference), ("torch", rasterize_camera_torch)):
        out = _render(fn, *leaves[:4], rot_leaf, leaves[4], leaves[5], axis_angle=axis_angle)
        wrt = leaves + ([rot_leaf] if rot_leaf is not None else [])
        grads[name] = torch.autograd.grad(_loss(out), wrt)
        outs[name] = [o.detach() for o in out]
    for a, b, what in zip(outs["ref"], outs["torch"], ("color", "depth", "silhouette")):
        torch.testing.assert_close(b, a, rtol=rtol, atol=atol, msg=lambda m: f"{what}: {m}")
    names = ["means", "log_scales", "opacity_logits", "colors", "pose_rotation", "pose_translation", "rotations"]
    for a, b, what in zip(grads["ref"], grads["torch"], names):
        assert a.abs().max() > 0, f"d loss / d {what} is zero: the test scene exercises nothing"
        torch.testing.assert_close(b, a, rtol=rtol, atol=atol, msg=lambda m: f"grad {what}: {m}")
    return outs["torch"]


def test_isotropic_forward_backward_matches_reference():
    color, depth, sil = _compare(_scene(150, seed=1))
    assert sil.max() > 0.9 and sil.min() < 0.3   # both covered and thin pixels


def test_anisotropic_forward_backward_matches_reference():
    _compare(_scene(120, seed=2, aniso=True))


def test_axis_angle_pose_gradient_matches_reference():
    _compare(_scene(80, seed=4), axis_angle=True)


def test_deep_stack_hits_transmittance_stop_like_reference():
    params = _deep_stack(40)
    color, depth, sil = _compare(params)
    # Pixels near the centre saw far more opaque layers than it takes to reach T < 1e-4: they must have stopped,
    # i.e. accumulated 1 - T with T in [1e-4, 1e-4 / (1 - alpha_max)) and never the full 1.
    centre = sil[H // 2 - 2:H // 2 + 2, W // 2 - 2:W // 2 + 2]
    assert (centre > 1 - 0.02).all() and (centre < 1 - 1e-4 + 1e-12).all()
    # The stop cut off the far layers: depth stays near the front of the stack.
    assert depth[H // 2, W // 2] < 1.6


def test_culled_cases_render_nothing():
    dtype = D
    means = torch.tensor([[0.0, 0.0, -1.0], [0.0, 0.0, 0.01], [30.0, 0.0, 1.0], [0.0, 0.0, 2.0]], dtype=dtype)
    cov = torch.eye(3, dtype=dtype).expand(4, 3, 3) * 0.01
    colors = torch.ones(4, 3, dtype=dtype)
    ops = torch.tensor([0.9, 0.9, 0.9, 1.0 / 256.0], dtype=dtype)  # last one is below 1/255 everywhere
    for fn in (rasterize_camera_reference, rasterize_camera_torch):
        c, d, s = fn(means, cov, colors, ops, **K)
        assert s.abs().max() == 0 and c.abs().max() == 0 and d.abs().max() == 0


def test_float32_matches_reference():
    params = [p.float() if p is not None else None for p in _scene(100, seed=5)]
    means, ls, logits, colors, _ = params
    pose = torch.eye(4)
    mc, cc = to_camera(means, ls, pose)
    ref = rasterize_camera_reference(mc, cc, colors, torch.sigmoid(logits), **K)
    out = rasterize_camera_torch(mc, cc, colors, torch.sigmoid(logits), **K)
    for a, b in zip(ref, out):
        assert b.dtype == torch.float32
        torch.testing.assert_close(b, a, rtol=1e-4, atol=1e-5)


def test_gradcheck_finite_differences_smooth_configuration():
    # Few, well separated-in-depth, mid-opacity Gaussians on a tiny image: no pixel sits near the q = 9,
    # alpha = 1/255 or T = 1e-4 boundaries, so the renderer is smooth there and finite differences apply.
    kw = dict(fx=20.0, fy=20.0, cx=7.3, cy=5.6, width=16, height=12)
    means = torch.tensor([[0.05, 0.02, 1.0], [-0.1, 0.05, 1.3], [0.12, -0.08, 1.6]], dtype=D, requires_grad=True)
    log_scales = torch.tensor([[-2.3], [-2.0], [-1.9]], dtype=D, requires_grad=True)
    colors = torch.tensor([[0.9, 0.2, 0.1], [0.1, 0.8, 0.3], [0.2, 0.3, 0.9]], dtype=D, requires_grad=True)
    logits = torch.tensor([0.1, -0.2, 0.3], dtype=D, requires_grad=True)

    def f(m, ls, c, lg):
        mc, cc = to_camera(m, ls, torch.eye(4, dtype=D))
        color, depth, sil = rasterize_camera_torch(mc, cc, c, torch.sigmoid(lg), **kw)
        return color.sum(-1).flatten()[::3], depth.flatten()[::5], sil.flatten()[::7]

    assert torch.autograd.gradcheck(f, (means, log_scales, colors, logits), eps=1e-6, atol=1e-5, rtol=1e-4)


def test_public_rasterize_matches_camera_frame_path_and_env_backend(monkeypatch):
    means, ls, logits, colors, _ = _scene(60, seed=6)
    intr = Intrinsics(**{k: K[k] for k in ("fx", "fy", "cx", "cy")}, width=W, height=H)
    pose = pose_from_quat_trans_t(torch.tensor([0.98, 0.05, 0.1, 0.0], dtype=D), torch.tensor([0.1, 0.0, 0.2], dtype=D))
    monkeypatch.setenv("GOSLAM_RASTER", "torch")
    assert backend_name("cpu") == "torch"
    r = rasterize(means, colors, torch.sigmoid(logits), ls, pose, intr)
    mc, cc = to_camera(means, ls, pose)
    ref = rasterize_camera_reference(mc, cc, colors, torch.sigmoid(logits), **K)
    torch.testing.assert_close(r.color, ref[0])
    torch.testing.assert_close(r.depth, ref[1])
    torch.testing.assert_close(r.silhouette, ref[2])
    assert r.color.shape == (H, W, 3) and r.depth.shape == (H, W) and r.silhouette.shape == (H, W)
    monkeypatch.setenv("GOSLAM_RASTER", "bogus")
    with pytest.raises(RasterBackendError, match="bogus"):
        rasterize(means, colors, torch.sigmoid(logits), ls, pose, intr)
    monkeypatch.delenv("GOSLAM_RASTER")
    assert backend_name("cuda") == "torch"  # the native kernel is CPU-only
    with pytest.raises(ValueError, match="colors"):
        rasterize(means, colors[:5], torch.sigmoid(logits), ls, pose, intr)


def test_memory_bounded_by_overlaps_not_n_times_pixels():
    # 20k small Gaussians at 320x240: N x pixels would be 1.5e9 entries (12 GB in float64) in a dense renderer.
    g = torch.Generator().manual_seed(7)
    n = 20_000
    means = torch.rand(n, 3, generator=g) * torch.tensor([2.0, 1.5, 1.0]) + torch.tensor([-1.0, -0.75, 1.5])
    cov = torch.eye(3).expand(n, 3, 3) * (0.004 ** 2)
    colors = torch.rand(n, 3, generator=g)
    ops = torch.full((n,), 0.6)
    c, d, s = rasterize_camera_torch(means, cov, colors, ops, fx=160.0, fy=160.0, cx=159.5, cy=119.5,
                                     width=320, height=240)
    assert s.shape == (240, 320) and s.mean() > 0.2


@pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device on this machine")
def test_cuda_matches_cpu():
    means, ls, logits, colors, _ = _scene(100, seed=8)
    mc, cc = to_camera(means, ls, torch.eye(4, dtype=D))
    cpu = rasterize_camera_torch(mc, cc, colors, torch.sigmoid(logits), **K)
    gpu = rasterize_camera_torch(mc.cuda(), cc.cuda(), colors.cuda(), torch.sigmoid(logits).cuda(), **K)
    for a, b in zip(cpu, gpu):
        torch.testing.assert_close(b.cpu(), a)
