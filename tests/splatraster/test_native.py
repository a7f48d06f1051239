"""Native CPU rasterizer against the brute-force reference (and the torch tiled twin): outputs and gradients."""
from __future__ import annotations

import math

import pytest
import torch

from splatraster import _native as _raster_native
from splatraster._project import MIN_ALPHA, to_camera
from splatraster._reference import rasterize_camera_reference

if not _raster_native.available():
    pytest.skip("native extension not built (pip install --no-build-isolation -e .)", allow_module_level=True)

from splatraster._native import NativeRasterError, rasterize_camera_native  # noqa: E402

OUT_TOL = dict(atol=1e-4, rtol=1e-3)

_EXT = _raster_native._ext
_BEST_ISA = _EXT.isa()
# Both compiled copies of the tile kernels (AVX2 + FMA where this CPU has it, and the SSE2 fallback every x86-64
# user without AVX2 gets) must match the reference: every test here runs once per copy.
_ISAS = sorted({"generic", _BEST_ISA})


@pytest.fixture(params=_ISAS, autouse=True)
def isa(request):
    _EXT.set_isa(request.param)
    yield request.param
    _EXT.set_isa("auto")


def _intrinsics(width, height, f=None):
    f = f or 0.9 * width
    return dict(fx=f, fy=1.05 * f, cx=(width - 1) / 2 + 0.3, cy=(height - 1) / 2 - 0.2, width=width, height=height)


def _random_scene(n, *, seed, iso=False, spread=(0.8, 0.6), z=(1.0, 4.0), scale=(0.02, 0.25), opacity=(0.05, 0.95)):
    """Gaussians in front of the camera, anisotropic unless iso; float32 tensors means_cam, cov_cam, colors, opac."""
    g = torch.Generator().manual_seed(seed)
    zs = torch.empty(n).uniform_(*z, generator=g)
    xy = (torch.rand(n, 2, generator=g) * 2 - 1) * torch.tensor(spread) * zs[:, None]
    means_world = torch.cat([xy, zs[:, None]], 1)
    k = 1 if iso else 3
    log_scales = torch.empty(n, k).uniform_(math.log(scale[0]), math.log(scale[1]), generator=g)
    rot = torch.randn(n, 4, generator=g)
    means, cov = to_camera(means_world, log_scales, torch.eye(4), None if iso else rot)
    colors = torch.rand(n, 3, generator=g)
    opac = torch.empty(n).uniform_(*opacity, generator=g)
    return [t.detach().float().contiguous() for t in (means, cov, colors, opac)]


def _hard_scene(seed):
    """Every awkward case at once: behind the camera, at the near plane, off-screen, nearly transparent, clamped
    alpha, a stack deep enough to hit the transmittance stop, very thin anisotropic splats, exact depth ties."""
    parts = [_random_scene(60, seed=seed)]
    behind = _random_scene(8, seed=seed + 1)
    behind[0][:, 2] = torch.linspace(-2.0, 0.01, 8)  # z <= 0.01 is culled, 0.01 included
    parts.append(behind)
    near = _random_scene(3, seed=seed + 2)
    near[0][:, 2] = torch.tensor([0.0101, 0.012, 0.02])
    near[0][:, :2] *= 0.005
    parts.append(near)
    off = _random_scene(8, seed=seed + 3)
    off[0][:, 0] = torch.linspace(-40, 40, 8)  # far outside the frustum sideways, some straddle the border
    parts.append(off)
    faint = _random_scene(20, seed=seed + 4, opacity=(0.5 * MIN_ALPHA, 3 * MIN_ALPHA))
    parts.append(faint)
    stack = _random_scene(14, seed=seed + 5, iso=True, spread=(0.05, 0.05), scale=(0.3, 0.5), opacity=(0.6, 0.999))
    parts.append(stack)
    thin = _random_scene(10, seed=seed + 6, scale=(0.002, 0.4))
    parts.append(thin)
    ties = _random_scene(4, seed=seed + 7, opacity=(0.5, 0.9))
    ties[0][:, 2] = 2.0  # same depth: order by index
    parts.append(ties)
    return [torch.cat(ts) for ts in zip(*parts)]


def _run(fn, scene, intr, dtype, seed=0):
    xs = [t.to(dtype).clone().requires_grad_(True) for t in scene]
    out = fn(*xs, **intr)
    g = torch.Generator().manual_seed(seed)
    weights = [torch.randn(o.shape, generator=g).to(dtype) for o in out]
    loss = sum((o * w).sum() for o, w in zip(out, weights))
    loss.backward()
    return [o.detach() for o in out], [x.grad for x in xs]


def _assert_grads_close(got, want, names):
    for a, b, name in zip(got, want, names):
        assert a is not None, name
        scale = max(1.0, b.abs().max().item())
        torch.testing.assert_close(a.double(), b.double(), rtol=1e-3, atol=1e-4 * scale, msg=lambda m: f"{name}: {m}")


def _compare_to_ref(scene, intr, seed=0):
    out_n, grad_n = _run(rasterize_camera_native, scene, intr, torch.float32, seed)
    out_r, grad_r = _run(rasterize_camera_reference, scene, intr, torch.float64, seed)
    for a, b, name in zip(out_n, out_r, ("color", "depth", "silhouette")):
        torch.testing.assert_close(a.double(), b, **OUT_TOL, msg=lambda m: f"{name}: {m}")
    _assert_grads_close(grad_n, grad_r, ("means_cam", "cov_cam", "colors", "opacities"))
    return out_n, grad_n


@pytest.mark.parametrize(
    "n, width, height, seed",
    [(1, 16, 16, 0), (25, 32, 24, 1), (150, 40, 30, 2), (400, 48, 40, 3), (250, 17, 13, 4)],
)
def test_matches_reference_random_anisotropic(n, width, height, seed):
    scene = _random_scene(n, seed=seed)
    out, _ = _compare_to_ref(scene, _intrinsics(width, height), seed)
    assert out[2].max() > 0.3  # something was actually drawn


def test_matches_reference_isotropic_dense():
    scene = _random_scene(500, seed=11, iso=True, scale=(0.03, 0.1), opacity=(0.3, 0.99))
    out, _ = _compare_to_ref(scene, _intrinsics(40, 32), 11)
    assert (out[2] > 0.5).float().mean() > 0.3


@pytest.mark.parametrize("seed", [20, 21])
def test_matches_reference_hard_cases(seed):
    scene = _hard_scene(seed)
    intr = _intrinsics(36, 28)
    out, grads = _compare_to_ref(scene, intr, seed)
    # The stack really hits the stop: the centre pixels keep drawing at most a few of its layers.
    assert out[2][14, 18] > 0.99
    # Culled Gaussians (z <= 0.01) and the off-screen ones get exactly zero gradient.
    behind = slice(60, 68)
    assert torch.all(grads[0][behind] == 0) and torch.all(grads[3][behind] == 0)
    off = slice(71, 79)
    assert torch.all(grads[3][off][[0, 1, -2, -1]] == 0)


def test_transmittance_stop_matches_reference_exactly():
    # Ten opaque layers over the whole image: the reference stops after a few and so must the kernel.
    n = 10
    means = torch.tensor([[0.0, 0.0, 1.0 + 0.1 * k] for k in range(n)])
    cov = torch.eye(3).expand(n, 3, 3) * 0.5**2
    colors = torch.rand(n, 3, generator=torch.Generator().manual_seed(0))
    opac = torch.full((n,), 0.9)
    _compare_to_ref([means, cov.contiguous(), colors, opac], _intrinsics(20, 18, f=10.0))


def _correlated_splats(ratios, *, z=2.0, f=30.0, sigma_px=2.5, seed=0):
    """Splats whose 2D footprint is an ellipse at 45 degrees with eigenvalue ratio ~`ratio` (correlation^2 about
    ((r - 1) / (r + 1))^2), scattered over the image, sized to span one or more 16-row tiles."""
    g = torch.Generator().manual_seed(seed)
    rows = []
    for r in ratios:
        s_small = sigma_px * z / f
        scales = torch.tensor([s_small * math.sqrt(r), s_small, s_small])
        c, s = math.cos(math.pi / 4), math.sin(math.pi / 4)
        rot = torch.tensor([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        rows.append(rot @ torch.diag(scales**2) @ rot.T)
    n = len(ratios)
    cov = torch.stack(rows)
    means = torch.cat([(torch.rand(n, 2, generator=g) - 0.5) * 1.6, torch.full((n, 1), z)], 1)
    means[:, 2] += torch.linspace(0, 0.5, n)  # distinct depths
    colors = torch.rand(n, 3, generator=g)
    opac = torch.empty(n).uniform_(0.2, 0.8, generator=g)
    return [means, cov, colors, opac]


@pytest.mark.parametrize("seed", [0, 1])
def test_row_walk_and_exp_paths_match_reference(seed):
    # exp(-q/2) is stepped down the rows by products for splats with correlation^2 <= 3/4 and evaluated by exp
    # for the others: ratios on both sides of the switch (ratio ~13.9), tall enough to walk whole 16-row tiles,
    # plus splats centred just outside the image edges (the walk starts at the clipped first row).
    ratios = [1.0, 4.0, 10.0, 12.0, 16.0, 30.0, 100.0] * 3
    scene = _correlated_splats(ratios, seed=seed)
    scene[0][-4:, 0] = torch.tensor([-0.75, 0.75, 0.0, 0.0]) * 2.5  # past the left / right edges
    scene[0][-2:, 1] = torch.tensor([-0.62, 0.62]) * 2.5            # past the top / bottom edges
    intr = dict(fx=30.0, fy=30.0, cx=31.7, cy=23.4, width=64, height=48)
    out, grads = _compare_to_ref(scene, intr, seed)
    assert out[2].max() > 0.5
    assert all(g.abs().sum() > 0 for g in grads)


def test_opacity_aware_cutoff_matches_reference():
    # Below opacity e^4.5 / 255 = 0.353 the cut-off is q <= 2 ln(255 o) < 9 (decided on q, not on alpha);
    # above it q <= 9. Opacities straddling both switches (1/255 and 0.353), on isotropic and anisotropic splats.
    iso = _random_scene(200, seed=31, iso=True, scale=(0.05, 0.2), opacity=(0.5 * MIN_ALPHA, 0.45))
    aniso = _random_scene(200, seed=32, scale=(0.02, 0.3), opacity=(0.3, 0.4))
    scene = [torch.cat(ts) for ts in zip(iso, aniso)]
    out, grads = _compare_to_ref(scene, _intrinsics(48, 40), 31)
    assert out[2].max() > 0.3
    below = scene[3] < MIN_ALPHA
    assert torch.all(grads[3][below] == 0)  # never drawn, no gradient


def test_depth_ties_go_by_index():
    # Two identical splats at the same depth, red first by index: red is in front, as in the reference.
    means = torch.tensor([[0.0, 0.0, 2.0], [0.0, 0.0, 2.0]])
    cov = (torch.eye(3) * 0.2**2).expand(2, 3, 3).contiguous()
    colors = torch.tensor([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    opac = torch.tensor([0.7, 0.7])
    intr = _intrinsics(16, 16, f=20.0)
    (color, _, _), _ = _compare_to_ref([means, cov, colors, opac], intr)
    assert color[8, 8, 0] > 2 * color[8, 8, 2] > 0
    color_swapped, _, _ = rasterize_camera_native(means, cov, colors.flip(0), opac, **intr)
    assert color_swapped[8, 8, 2] > 2 * color_swapped[8, 8, 0]


def test_clamped_alpha_matches_reference():
    # Opacity near 1 on broad splats: alpha is clamped to 0.99 around their centres, where torch.clamp passes no
    # gradient to opacity or shape; the layers behind still draw (T = 0.01 > 1e-4) and get gradients.
    means = torch.tensor([[0.01, -0.02, 1.5], [0.03, 0.01, 2.0], [-0.02, 0.0, 2.5]])
    cov = torch.stack([torch.eye(3) * 0.3**2, torch.diag(torch.tensor([0.4, 0.3, 0.2])) ** 2, torch.eye(3) * 0.25**2])
    colors = torch.rand(3, 3, generator=torch.Generator().manual_seed(2))
    opac = torch.tensor([0.99999, 0.6, 0.5])
    out, grads = _compare_to_ref([means, cov, colors, opac], _intrinsics(24, 20, f=20.0))
    assert grads[2][1].abs().sum() > 0  # the layer behind the clamped one was drawn


def test_float64_inputs_keep_their_dtype():
    scene = [t.double() for t in _random_scene(20, seed=5)]
    xs = [t.clone().requires_grad_(True) for t in scene]
    color, depth, sil = rasterize_camera_native(*xs, **_intrinsics(24, 20))
    assert color.dtype == depth.dtype == sil.dtype == torch.float64
    (color.sum() + depth.sum() + sil.sum()).backward()
    assert all(x.grad.dtype == torch.float64 for x in xs)


def test_pose_gradients_flow_through_to_camera():
    # The kernel's cov/mean gradients must chain through to_camera's autograd like the reference's.
    g = torch.Generator().manual_seed(3)
    n = 40
    means_w = torch.cat([torch.randn(n, 2, generator=g) * 0.4, torch.rand(n, 1, generator=g) * 2 + 1.5], 1)
    log_scales = torch.log(torch.rand(n, 3, generator=g) * 0.1 + 0.03)
    rot = torch.randn(n, 4, generator=g)
    colors, opac = torch.rand(n, 3, generator=g), torch.rand(n, generator=g) * 0.8 + 0.1
    intr = _intrinsics(32, 24)
    results = []
    for fn, dtype in ((rasterize_camera_native, torch.float32), (rasterize_camera_reference, torch.float64)):
        twist = torch.zeros(6, dtype=dtype, requires_grad=True)
        ls = log_scales.to(dtype).clone().requires_grad_(True)
        q = rot.to(dtype).clone().requires_grad_(True)
        w = torch.zeros(4, 4, dtype=dtype)
        w[0, 1], w[0, 2], w[1, 2] = -twist[2], twist[1], -twist[0]
        w = w - w.T
        w[:3, 3] = twist[3:]
        cam_from_world = torch.linalg.matrix_exp(w)
        m, c = to_camera(means_w.to(dtype), ls, cam_from_world, q)
        color, depth, sil = fn(m, c, colors.to(dtype), opac.to(dtype), **intr)
        (color.square().sum() + depth.sum() + 0.3 * sil.sum()).backward()
        results.append((twist.grad, ls.grad, q.grad))
    _assert_grads_close(results[0], results[1], ("pose twist", "log_scales", "rotations"))


def test_finite_differences_smooth_case():
    # Broad, semi-transparent Gaussians covering the whole small image: no threshold (q <= 9, alpha >= 1/255,
    # alpha clamp, transmittance stop) is anywhere near, so the image is a smooth function of every input.
    means = torch.tensor([[0.05, -0.03, 2.0], [-0.1, 0.08, 2.5], [0.02, 0.1, 3.0]], dtype=torch.float64)
    a = torch.tensor([[0.6, 0.1, 0.05], [0.0, 0.5, -0.1], [0.1, 0.0, 0.4]], dtype=torch.float64)
    cov = 4.0 * torch.stack([a @ a.T, 1.3 * (a.T @ a), 0.8 * torch.eye(3, dtype=torch.float64) + 0.1 * (a + a.T)])
    colors = torch.tensor([[0.9, 0.2, 0.1], [0.1, 0.8, 0.3], [0.2, 0.3, 0.9]], dtype=torch.float64)
    opac = torch.tensor([0.45, 0.35, 0.6], dtype=torch.float64)
    intr = dict(fx=12.0, fy=13.0, cx=7.3, cy=5.6, width=16, height=12)
    g = torch.Generator().manual_seed(0)
    wc, wd, ws = torch.randn(12, 16, 3, generator=g), torch.randn(12, 16, generator=g), torch.randn(12, 16, generator=g)

    def loss(m, c, col, op):
        color, depth, sil = rasterize_camera_native(m, c, col, op, **intr)
        return (color * wc.double()).sum() + (depth * wd.double()).sum() + (sil * ws.double()).sum()

    xs = [t.clone().requires_grad_(True) for t in (means, cov, colors, opac)]
    loss(*xs).backward()
    for k, (x, eps) in enumerate(zip(xs, (1e-2, 1e-2, 1e-2, 1e-2))):
        d = torch.randn(x.shape, generator=g, dtype=torch.float64)
        args = [t.detach() for t in xs]
        plus = [t + eps * d if i == k else t for i, t in enumerate(args)]
        minus = [t - eps * d if i == k else t for i, t in enumerate(args)]
        fd = (loss(*plus) - loss(*minus)).item() / (2 * eps)
        analytic = (x.grad * d).sum().item()
        assert analytic == pytest.approx(fd, rel=1e-2, abs=2e-3), (k, analytic, fd)


def test_matches_torch_twin_when_present():
    twin = pytest.importorskip("splatraster._torch", reason="torch tiled rasterizer not written yet")
    scene = _random_scene(600, seed=30, iso=False, scale=(0.01, 0.12), opacity=(0.2, 0.99))
    intr = _intrinsics(64, 48)
    out_n, grad_n = _run(rasterize_camera_native, scene, intr, torch.float32, 30)
    out_t, grad_t = _run(twin.rasterize_camera_torch, scene, intr, torch.float64, 30)
    for a, b, name in zip(out_n, out_t, ("color", "depth", "silhouette")):
        torch.testing.assert_close(a.double(), b, **OUT_TOL, msg=lambda m: f"{name}: {m}")
    _assert_grads_close(grad_n, grad_t, ("means_cam", "cov_cam", "colors", "opacities"))


def test_empty_and_fully_culled_scenes():
    intr = _intrinsics(20, 10)
    empty = [torch.zeros(0, 3), torch.zeros(0, 3, 3), torch.zeros(0, 3), torch.zeros(0)]
    color, depth, sil = rasterize_camera_native(*empty, **intr)
    assert color.shape == (10, 20, 3) and depth.shape == sil.shape == (10, 20)
    assert color.abs().sum() == 0
    scene = _random_scene(5, seed=1)
    scene[0][:, 2] = -1.0
    xs = [t.clone().requires_grad_(True) for t in scene]
    color, depth, sil = rasterize_camera_native(*xs, **intr)
    (color.sum() + depth.sum() + sil.sum()).backward()
    assert sil.abs().sum() == 0 and all(torch.all(x.grad == 0) for x in xs)


def test_thread_count_does_not_change_the_result():
    # Big splats spanning every tile put each of those Gaussians in many threads' tiles at once.
    small = _random_scene(500, seed=8, scale=(0.01, 0.1))
    big = _random_scene(40, seed=9, iso=True, spread=(0.2, 0.2), scale=(0.5, 1.0), opacity=(0.02, 0.1))
    scene = [torch.cat(ts) for ts in zip(small, big)]
    intr = _intrinsics(96, 80)
    res = []
    for threads in (1, 2, 5):
        xs = [t.clone().requires_grad_(True) for t in scene]
        out = rasterize_camera_native(*xs, **intr, num_threads=threads)
        (out[0].sum() + out[1].sum() + out[2].sum()).backward()
        res.append(([o.detach() for o in out], [x.grad for x in xs]))
    for outs, grads in res[1:]:
        for a, b in zip(outs, res[0][0]):
            assert torch.equal(a, b)  # forward is per tile: bit-identical whatever the team size
        for a, b in zip(grads, res[0][1]):
            assert torch.equal(a, b)  # each pair's row is summed in tile order, not in thread order


def test_bad_inputs_get_clear_errors():
    scene = _random_scene(4, seed=0)
    intr = _intrinsics(8, 8)
    with pytest.raises(NativeRasterError, match="cov_cam has shape"):
        rasterize_camera_native(scene[0], scene[1][:3], scene[2], scene[3], **intr)
    with pytest.raises(NativeRasterError, match="CPU-only"):
        rasterize_camera_native(scene[0].to("meta"), scene[1], scene[2], scene[3], **intr)
    with pytest.raises(NativeRasterError, match="float32 or float64"):
        rasterize_camera_native(scene[0].half(), scene[1], scene[2], scene[3], **intr)
    with pytest.raises(NativeRasterError, match="image size"):
        rasterize_camera_native(*scene, **{**intr, "width": 0})
    with pytest.raises(ValueError, match="intrinsics"):
        rasterize_camera_native(*scene, **{**intr, "fx": float("nan")})


def test_missing_extension_fails_cleanly(monkeypatch):
    import importlib
    import sys

    import splatraster

    monkeypatch.setattr(splatraster, "_native", _raster_native)  # restored afterwards, like sys.modules
    monkeypatch.setitem(sys.modules, "splatraster._native_ext", None)  # makes the import raise ImportError
    monkeypatch.delattr(splatraster, "_native_ext", raising=False)
    monkeypatch.delitem(sys.modules, "splatraster._native")
    mod = importlib.import_module("splatraster._native")
    try:
        assert not mod.available()
        with pytest.raises(ImportError, match="not built"):
            from splatraster._native import rasterize_camera_native as _  # noqa: F401
    finally:
        sys.modules.pop("splatraster._native", None)
        monkeypatch.undo()
    assert importlib.import_module("splatraster._native").available()


@pytest.mark.skipif(_BEST_ISA != "avx2", reason="this CPU has no AVX2 + FMA: only one copy of the kernels runs")
def test_backward_runs_the_kernels_its_forward_ran(isa):
    # The two copies round differently (FMA), so the backward must replay the forward's copy, whatever is picked in
    # between: otherwise its alpha decisions could disagree with the forward's.
    scene = _random_scene(300, seed=12)
    intr = _intrinsics(40, 30)
    other = "generic" if isa == "avx2" else "avx2"
    grads = []
    for switch in (False, True):
        _EXT.set_isa(isa)
        xs = [t.clone().requires_grad_(True) for t in scene]
        out = rasterize_camera_native(*xs, **intr)
        if switch:
            _EXT.set_isa(other)
        (out[0].sum() + out[1].sum() + out[2].sum()).backward()
        grads.append([x.grad for x in xs])
    for a, b in zip(*grads):
        assert torch.equal(a, b)


def test_isa_choice_is_checked():
    with pytest.raises(ValueError, match="isa must be"):
        _EXT.set_isa("avx9000")


def _world_scene(n, *, seed):
    """Isotropic world-frame Gaussians around a posed camera, some outside its view cone or nearer than 0.1 m;
    returns (means_world, colors, opacity_logits, log_scales, camera_from_world), float32."""
    from splatraster._project import quat_to_rotmat

    g = torch.Generator().manual_seed(seed)
    zs = torch.empty(n).uniform_(0.02, 4.0, generator=g)
    xy = (torch.rand(n, 2, generator=g) * 2 - 1) * 1.4 * zs[:, None]      # past the 1.3x guard band too
    cam = torch.cat([xy, zs[:, None]], 1)
    world_from_camera = torch.eye(4)
    world_from_camera[:3, :3] = quat_to_rotmat(torch.randn(4, generator=g))
    world_from_camera[:3, 3] = torch.randn(3, generator=g)
    means_world = cam @ world_from_camera[:3, :3].T + world_from_camera[:3, 3]
    log_scales = torch.empty(n, 1).uniform_(math.log(0.01), math.log(0.15), generator=g)
    colors = torch.rand(n, 3, generator=g)
    logits = torch.randn(n, generator=g) * 2
    return means_world, colors, logits, log_scales, torch.linalg.inv(world_from_camera)


@pytest.mark.parametrize("n, width, height, seed", [(300, 40, 30, 0), (800, 64, 48, 1), (5, 17, 13, 2)])
def test_world_isotropic_matches_mask_gather_and_reference(n, width, height, seed):
    # rasterize_in_view's one native call (view-cone cull, sigmoid, s^2 I, world -> camera inside the kernel) is
    # the torch twin's mask + gathers + to_camera + rasterize: outputs and the gradients of all four map tensors.
    from mapstore import Intrinsics
    from splatraster import in_view_cone, rasterize_in_view, rasterize_in_view_reference

    *scene, cfw = _world_scene(n, seed=seed)
    f = 0.9 * width
    intr = Intrinsics(f, 1.05 * f, (width - 1) / 2 + 0.3, (height - 1) / 2 - 0.2, width, height)
    kw = dict(guard=1.3, near_m=0.1)

    def run(fn, dtype, backend):
        xs = [t.to(dtype).clone().requires_grad_(True) for t in scene]
        r = fn(*xs, cfw.to(dtype), intr, backend=backend, **kw)
        out = (r.color, r.depth, r.silhouette)
        g = torch.Generator().manual_seed(seed)
        (sum((o * torch.randn(o.shape, generator=g).to(dtype)).sum() for o in out)).backward()
        return [o.detach() for o in out], [x.grad for x in xs]

    out_n, grad_n = run(rasterize_in_view, torch.float32, "native")
    out_r, grad_r = run(rasterize_in_view_reference, torch.float64, "torch")
    for a, b, name in zip(out_n, out_r, ("color", "depth", "silhouette")):
        torch.testing.assert_close(a.double(), b, **OUT_TOL, msg=lambda m: f"{name}: {m}")
    _assert_grads_close(grad_n, grad_r, ("means_world", "colors", "opacity_logits", "log_scales"))
    keep = in_view_cone(scene[0], cfw, intr, **kw)
    assert 0 < int(keep.sum()) < n or n < 10             # some culled, some drawn
    assert out_n[2].max() > 0.3
    for grad in grad_n:                                    # the culled get exactly zero, not just small
        assert bool((grad[~keep] == 0).all())
    assert float(grad_n[0][keep].abs().max()) > 0


def test_world_isotropic_refuses_bad_shapes():
    from splatraster._native import rasterize_world_isotropic_native

    means, colors, logits, log_scales, cfw = _world_scene(10, seed=3)
    cam = dict(fx=20.0, fy=20.0, cx=10.0, cy=8.0, width=20, height=16, lim_x=1.0, lim_y=1.0, near_m=0.1)
    with pytest.raises(NativeRasterError, match="log_scales"):
        rasterize_world_isotropic_native(means, colors, logits, log_scales.expand(10, 3), cfw, **cam)
    with pytest.raises(NativeRasterError, match="camera_from_world"):
        rasterize_world_isotropic_native(means, colors, logits, log_scales, cfw[:3], **cam)


def test_render_with_a_pose_gradient_takes_the_torch_twin_path():
    # Tracking's splat descent needs d(render)/d(pose): that path keeps the mask + gathers + to_camera in torch.
    from mapstore import Intrinsics
    from splatraster import rasterize_in_view

    *scene, cfw = _world_scene(200, seed=4)
    intr = Intrinsics(30.0, 31.0, 16.0, 12.0, 32, 24)
    pose = cfw.clone().requires_grad_(True)
    r = rasterize_in_view(*scene, pose, intr, guard=1.3, near_m=0.1, backend="native")
    r.depth.sum().backward()
    assert pose.grad is not None and float(pose.grad.abs().sum()) > 0
