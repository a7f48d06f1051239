"""Map optimisation, densification and pruning (SplaTAM).

Mapping loss for one view: depth L1 (mean over valid observed depth, metres)
    + color_weight * ((1 - ssim_weight) * L1(rgb) + ssim_weight * (1 - SSIM(rgb)))
    [+ EXPOSURE_PRIOR_WEIGHT * (|gain - 1|^2 + |bias|^2) for a view whose exposure is optimised],
where rgb is the render under the view's exposure, gain * colour + bias per channel (`apply_exposure`).

Exposure (issue 17, `mapping.lr_exposure` > 0): a camera's auto exposure / white balance changes the colours of one
surface from frame to frame, which one colour per Gaussian cannot follow. Each view of a mapping round carries an
affine colour (2, 3): row 0 the per-channel gain, row 1 the bias, observed ~ gain * rendered + bias; the Gaussian
colours are in the exposure of the gauge keyframe (slot 0, held at identity), the others' exposures are optimised
with the map (DSO / MonoGS-style exposure compensation).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from ._config import DensifyConfig, InitConfig, MappingConfig, PruneConfig
from ._gaussians import GaussianMap, _valid_neighbourhood, seed_gaussians, view_mask
from ._metrics import ssim, ssim_target


@dataclass(frozen=True)
class View:
    """A frame used for mapping: rgb (H, W, 3) in [0, 1], depth_m (H, W), camera_from_world (4, 4) on the map device.

    exposure: (2, 3) [gain; bias] the view's exposure at the start of the round, optimised with the map when
    `lr_exposure` > 0; None: identity, held (the gauge keyframe, or exposure off). slot: the keyframe slot the
    exposure belongs to (None: the frame is no keyframe), for the caller's bookkeeping only.
    """

    rgb: torch.Tensor
    depth_m: torch.Tensor
    camera_from_world: torch.Tensor
    exposure: torch.Tensor | None = None
    slot: int | None = None


# Pull of a fitted exposure toward identity, per unit squared gain / bias deviation. Weak on purpose: it only
# decides what the data leave free (a set of Gaussians seen by no keyframe tied to the gauge could drift in colour
# together with their keyframes' exposures), and the colour term's slope (~0.2 per unit gain far from the fit)
# outweighs it by 30x at a 0.3 gain offset, which the simulator's auto exposure reaches (+-0.9 stops in linear light).
EXPOSURE_PRIOR_WEIGHT = 0.01
# A closed-form fit needs this fraction of the view covered by the map (silhouette > 0.99), else the prior stands.
EXPOSURE_FIT_MIN_COVERAGE = 0.1
EXPOSURE_GAIN_RANGE = (0.25, 4.0)   # a fit outside this is a bad fit (a mostly misaligned view), not an exposure


def identity_exposure(*, device=None, dtype=torch.float32) -> torch.Tensor:
    """(2, 3) [gain; bias] = [1, 1, 1; 0, 0, 0]."""
    return torch.stack([torch.ones(3, device=device, dtype=dtype), torch.zeros(3, device=device, dtype=dtype)])


def apply_exposure(color: torch.Tensor, exposure) -> torch.Tensor:
    """color (..., 3) under exposure (2, 3) [gain; bias] (or a (gain (3,), bias (3,)) pair): gain * color + bias
    per channel; None: color."""
    if exposure is None:
        return color
    gain, bias = exposure
    return torch.addcmul(bias, color, gain)


def fit_exposure(rendered: torch.Tensor, observed: torch.Tensor, weight: torch.Tensor, *,
                 prior: torch.Tensor) -> torch.Tensor:
    """(2, 3) a frame's starting exposure against the map's render: per-channel gain = mean observed / mean rendered
    over the pixels where weight (H, W) bool is true, bias 0; rendered / observed (H, W, 3) in [0, 1]. Returns
    `prior` (2, 3) when fewer than EXPOSURE_FIT_MIN_COVERAGE of the pixels count or a gain leaves
    EXPOSURE_GAIN_RANGE (no exposure explains that).

    A new keyframe starts here, not at the latest keyframe's exposure: Adam alone moves an exposure ~lr per step,
    far less than an auto-exposure step within one round. A ratio of means, not a least-squares affine: the render
    is a blurred, slightly misregistered copy of the frame, which biases a regressed gain low and its bias high
    (regression dilution, slope ~0.97); chained from keyframe to keyframe through the Gaussians each one seeds, that
    took the gain of a drift-free 300-frame office log to 0.72 and its bias to +0.14 (raw PSNR 28.2 -> 24.1 dB). A
    mean is unbiased under blur (gains within 1 +- 0.03 there); the bias is left to the optimiser."""
    with torch.no_grad():
        w = weight.to(rendered.dtype)[..., None]                     # (H, W, 1)
        n = w.sum()
        if float(n) < EXPOSURE_FIT_MIN_COVERAGE * weight.numel():
            return prior.clone()
        mr, mo = (rendered * w).sum(dim=(0, 1)) / n, (observed * w).sum(dim=(0, 1)) / n       # (3,)
        gain = mo / mr.clamp_min(1e-6)
        lo, hi = EXPOSURE_GAIN_RANGE
        if not bool(((gain >= lo) & (gain <= hi) & (mr > 1e-3)).all()):
            return prior.clone()
        return torch.stack([gain, torch.zeros_like(gain)]).to(prior.dtype)


@dataclass(frozen=True)
class _Target:
    """A view as the loss compares with it, prepared once per round: rgb (H, W, 3), depth_m (H, W), valid (H, W) bool,
    n_valid, the SSIM moments of rgb (`ssim_target`), camera_from_world (4, 4), at `intrinsics`' size."""

    rgb: torch.Tensor
    depth_m: torch.Tensor
    valid: torch.Tensor
    n_valid: int
    moments: tuple[torch.Tensor, torch.Tensor]
    camera_from_world: torch.Tensor
    intrinsics: object

    @classmethod
    def of(cls, rgb: torch.Tensor, depth_m: torch.Tensor, camera_from_world: torch.Tensor, intrinsics) -> "_Target":
        valid = depth_m > 0
        return cls(rgb, depth_m, valid, int(valid.sum()), ssim_target(rgb), camera_from_world, intrinsics)

    def half(self) -> "_Target":
        """The view at half resolution (`Intrinsics.scaled(0.5)`, even sizes): colour 2x2 box averaged, depth sampled
        at the bottom-right pixel of each 2x2 block (never blended across a depth edge), as `resize_nearest`."""
        intr = self.intrinsics.scaled(0.5)
        h, w = intr.height, intr.width
        rgb = self.rgb[:2 * h, :2 * w].reshape(h, 2, w, 2, 3).mean(dim=(1, 3))
        return _Target.of(rgb, self.depth_m[1:2 * h:2, 1:2 * w:2].contiguous(), self.camera_from_world, intr)


def _target_loss(gmap: GaussianMap, params: dict, t: _Target, cfg: MappingConfig, exposure=None) -> torch.Tensor:
    """The module docstring's loss of one prepared view, the prior left out (`optimise_map` adds it as weight
    decay); exposure as `apply_exposure` takes it."""
    r = gmap.render(t.camera_from_world, t.intrinsics, params=params)
    # mean over valid pixels as a masked sum: no boolean gather (and its scatter in backward) per step.
    # SplaTAM's plain sum w z. Tried: the silhouette-normalised depth plus a (1 - silhouette) term; floor Gaussians
    # sat 1 cm higher (they sit 3-5 cm under a slanted floor either way) and depth L1 fell 1.47 -> 1.34 cm on the
    # bedroom log, but PSNR fell 0.1 dB: not worth a second mode. Boxes take the floor from raw depth instead.
    depth_l1 = ((r.depth - t.depth_m).abs() * t.valid).sum() / t.n_valid if t.n_valid else r.depth.sum() * 0
    rgb = apply_exposure(r.color, exposure)
    l1 = (rgb - t.rgb).abs().mean()
    color = (1 - cfg.ssim_weight) * l1 + cfg.ssim_weight * (1 - ssim(rgb, t.rgb, target=t.moments))
    return depth_l1 + cfg.color_weight * color


def mapping_loss(gmap: GaussianMap, params: dict, view: View, intrinsics, cfg: MappingConfig) -> torch.Tensor:
    """Loss of one view (the module docstring's formula) at the view's resolution, under its exposure (held)."""
    return _target_loss(gmap, params, _Target.of(view.rgb, view.depth_m, view.camera_from_world, intrinsics), cfg,
                        view.exposure)


def optimise_map(gmap: GaussianMap, views: list[View], intrinsics, cfg: MappingConfig, *,
                 iterations: int) -> tuple[float, list[torch.Tensor | None]]:
    """Adam over all Gaussian parameters, cycling through `views` (current view first), and over the views'
    exposures when `lr_exposure` > 0 (a view whose exposure is None stays at identity: the gauge).
    Returns (the mean loss, every view's exposure (2, 3) after the round, None where it had none).

    A fresh optimiser each round, as SplaTAM does: the Gaussian set changes between rounds (densify / prune).
    The first `half_res_fraction` of the steps render at half resolution (a quarter of the pixels: the coarse
    shape and colour), the rest at full resolution (the detail); each view's targets are prepared once per round.
    """
    exposures = [None if v.exposure is None else v.exposure.detach().clone() for v in views]
    if iterations <= 0 or len(gmap) == 0 or not views:
        return float("nan"), exposures
    params = {k: v.detach().clone().requires_grad_(True) for k, v in gmap.parameters().items()}
    lrs = {"means": cfg.lr_means, "colors": cfg.lr_colors, "opacity_logits": cfg.lr_opacity_logits,
           "log_scales": cfg.lr_log_scales}
    # fused: one kernel per parameter instead of ~10 elementwise passes; Adam runs over the whole map every step
    # (not only the Gaussians in view), so it grows with the map. Same update up to float rounding (bench_map_step).
    groups = [{"params": [params[k]], "lr": lrs[k]} for k in params]
    # The optimised exposure of a view: leaves (gain - 1 (3,), bias (3,)), one pair per view, so a view's exposure
    # gets a gradient (and an Adam step) only when that view is rendered; the prior toward identity is Adam's
    # L2 weight decay on them (its gradient 2 w x is the prior's), which costs no autograd work per step.
    free = [None if e is None or cfg.lr_exposure <= 0 else (e[0] - 1, e[1].clone()) for e in exposures]
    if any(f is not None for f in free):
        leaves = [x.requires_grad_(True) for f in free if f is not None for x in f]
        groups.append({"params": leaves, "lr": cfg.lr_exposure, "weight_decay": 2 * EXPOSURE_PRIOR_WEIGHT})
    opt = torch.optim.Adam(groups, fused=True)
    total = 0.0
    with torch.no_grad():
        full = [_Target.of(v.rgb, v.depth_m, v.camera_from_world, intrinsics) for v in views]
        coarse = int(cfg.half_res_fraction * iterations)
        half = [t.half() for t in full] if coarse else []
    for it in range(iterations):
        k = it % len(views)
        t = (half if it < coarse else full)[k]
        f = free[k]
        loss = _target_loss(gmap, params, t, cfg, exposures[k] if f is None else (1 + f[0], f[1]))
        total += float(loss.detach())
        if not loss.requires_grad:   # no Gaussian in this view
            continue
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
    gmap.set_parameters(params)
    return total / iterations, [e if f is None else torch.stack([1 + f[0], f[1]]).detach()
                                for e, f in zip(exposures, free)]


def densify(gmap: GaussianMap, rgb: torch.Tensor, depth_m: torch.Tensor, world_from_camera: torch.Tensor,
            camera_from_world: torch.Tensor, intrinsics, cfg: DensifyConfig, init_cfg: InitConfig, *,
            rendered=None, exposure: torch.Tensor | None = None) -> int:
    """Add Gaussians where the map does not explain the frame; returns how many were added.

    New Gaussians go where the rendered silhouette < silhouette_threshold, or where the depth error exceeds
    depth_error_factor x its median and the observed surface is in front of the rendered one (SplaTAM).
    rendered: the map's RenderResult from camera_from_world if the caller has it (else rendered here).
    exposure: the frame's (2, 3) [gain; bias]; new Gaussians take the pixel colour taken back through it,
    (rgb - bias) / gain, so that every Gaussian's colour is in the gauge's exposure. None: the pixel colour.
    """
    with torch.no_grad():
        if len(gmap):
            r = rendered if rendered is not None else gmap.render(camera_from_world, intrinsics)
            err = (r.depth - depth_m).abs()
            valid = depth_m > 0
            med = err[valid].median() if bool(valid.any()) else err.new_tensor(0.0)
            mask = (r.silhouette < cfg.silhouette_threshold) | (
                (err > cfg.depth_error_factor * med) & (r.depth > depth_m))
        else:
            mask = torch.ones_like(depth_m, dtype=torch.bool)
        if exposure is not None:
            rgb = (rgb - exposure[1]) / exposure[0]
        new = seed_gaussians(rgb, depth_m, world_from_camera, intrinsics, mask, subsample_px=cfg.subsample_px,
                             scale_factor=init_cfg.scale_factor, opacity_logit=init_cfg.opacity_logit,
                             max_depth_m=init_cfg.max_depth_m, edge_rel=cfg.edge_mask_rel)
        gmap.add(*new)
        return int(new[0].shape[0])


def seen_through(gmap: GaussianMap, depth_m: torch.Tensor, camera_from_world: torch.Tensor, intrinsics,
                 rel: float) -> torch.Tensor:
    """(N,) bool: Gaussians the depth sensor sees through in this view (free-space carving).

    A Gaussian is seen through when its centre is in view, projects inside the image, and its whole 3-sigma extent
    lies in front of (1 - rel) x the *nearest* valid depth of the 3x3 pixels around it: the sensor measured a
    surface further away along every ray near it, so nothing solid is there. The nearest of nine, not the one
    pixel, so a thin or edge structure some neighbouring ray does hit is kept; invalid depth (holes, closer than
    the sensor's minimum range) carves nothing.
    """
    n = len(gmap)
    out = torch.zeros(n, dtype=torch.bool, device=gmap.device)
    if n == 0 or rel <= 0:
        return out
    with torch.no_grad():
        idx = torch.nonzero(view_mask(gmap.means, camera_from_world, intrinsics)).flatten()
        pc = gmap.means[idx] @ camera_from_world[:3, :3].T + camera_from_world[:3, 3]
        u = torch.round(intrinsics.fx * pc[:, 0] / pc[:, 2] + intrinsics.cx).long()
        v = torch.round(intrinsics.fy * pc[:, 1] / pc[:, 2] + intrinsics.cy).long()
        inside = (u >= 0) & (u < intrinsics.width) & (v >= 0) & (v < intrinsics.height)
        idx, pc, u, v = idx[inside], pc[inside], u[inside], v[inside]
        nearest = torch.nan_to_num(_valid_neighbourhood(depth_m).nan_to_num(float("inf")).amin(dim=-1),
                                   posinf=0.0)[v, u]
        extent = 3 * torch.exp(gmap.log_scales[idx].amax(dim=1))
        out[idx[(nearest > 0) & (pc[:, 2] + extent < (1 - rel) * nearest)]] = True
    return out


def clear_view(gmap: GaussianMap, depth_m: torch.Tensor, camera_from_world: torch.Tensor, intrinsics,
               cfg: PruneConfig) -> int:
    """Remove what the current view shows to be wrong; returns how many Gaussians went.

    - `carve_rel` > 0: Gaussians the observed depth sees through (`seen_through`);
    - `max_view_fraction` > 0: Gaussians that alone cover more than that fraction of the view at alpha >= 0.5.
      No surface element of a map at the pixel footprint of its creation depth does, unless the camera is almost
      touching it; a near-camera floater or a blown-up Gaussian does, and paints a blank view (issue 17).
    """
    if len(gmap) == 0:
        return 0
    with torch.no_grad():
        drop = seen_through(gmap, depth_m, camera_from_world, intrinsics, cfg.carve_rel)
        if cfg.max_view_fraction > 0:
            idx, _ = gmap.footprints(camera_from_world, intrinsics, min_fraction=cfg.max_view_fraction)
            drop[idx] = True
        return gmap.keep(~drop)


def prune(gmap: GaussianMap, cfg: PruneConfig, *, scene_radius_m: float) -> int:
    """Remove nearly transparent and oversized Gaussians; returns how many were removed."""
    if len(gmap) == 0:
        return 0
    with torch.no_grad():
        max_scale = min(cfg.max_scale_m, cfg.max_scale_frac_of_scene * scene_radius_m) if scene_radius_m > 0 \
            else cfg.max_scale_m
        keep = (torch.sigmoid(gmap.opacity_logits) >= cfg.min_opacity) & (
            torch.exp(gmap.log_scales).amax(dim=1) <= max_scale) & torch.isfinite(gmap.means).all(dim=1)
        return gmap.keep(keep)


def frame_tensors(rgb: np.ndarray, depth_m: np.ndarray, *, device, dtype=torch.float32):
    """uint8 (H, W, 3) rgb, float (H, W) depth -> torch rgb in [0, 1] and depth in metres on `device`."""
    t_rgb = torch.tensor(np.asarray(rgb), device=device, dtype=dtype) / 255.0
    t_depth = torch.tensor(np.asarray(depth_m, dtype=np.float32), device=device, dtype=dtype)
    t_depth = torch.where(torch.isfinite(t_depth) & (t_depth > 0), t_depth, torch.zeros_like(t_depth))
    return t_rgb, t_depth
