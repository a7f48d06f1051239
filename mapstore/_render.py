"""Pictures of a map: a top-down view (orthographic, z-up) and a keyframe re-render next to the stored image.

`render_top_down` is a library function so planner/queryd can draw paths and query hits on the same picture.
"""
from __future__ import annotations

import colorsys
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from ._atomic import atomic_write
from ._errors import MapInputError, RenderUnavailableError

BACKGROUND = (250, 250, 250)
GREY = (150, 150, 150)
HIGHLIGHT = (230, 30, 30)
PATH_COLOR = (20, 20, 20)


def object_color(object_id: int) -> tuple[int, int, int]:
    """A distinct, saturated colour per object id (golden-ratio hue steps); grey for 0 (no object)."""
    if int(object_id) == 0:
        return GREY
    h = (int(object_id) * 0.618033988749895) % 1.0
    v = 0.85 if int(object_id) % 2 else 0.65
    r, g, b = colorsys.hsv_to_rgb(h, 0.85, v)
    return int(r * 255), int(g * 255), int(b * 255)


def _font(size: int):
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1
        return ImageFont.load_default()


def save_png_atomic(img: Image.Image, out: str | Path) -> Path:
    out = Path(out)
    with atomic_write(out) as f:
        img.save(f, format="PNG")
    return out


@dataclass(frozen=True)
class TopDownView:
    """The world -> pixel mapping of a top-down picture: u = (x - x0) * px_per_m, v = (y1 - y) * px_per_m."""

    x0: float
    y1: float
    px_per_m: float
    size_px: int

    def to_px(self, xy: np.ndarray) -> np.ndarray:
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        return np.stack([(xy[:, 0] - self.x0) * self.px_per_m, (self.y1 - xy[:, 1]) * self.px_per_m], axis=1)


def render_top_down(m, *, out: str | Path | None = None, path_xyz: np.ndarray | None = None,
                    highlight_ids: Iterable[int] | None = None, size_px: int = 800, max_z_m: float | None = None,
                    labels: bool = True) -> Image.Image:
    """Splat centres seen from above (drop z), coloured by object id, with object boxes and labels.

    m: an open `Map`. path_xyz: optional (K, 3) metres, world, drawn as a polyline (start green, goal red).
    highlight_ids: objects drawn emphasised (others dimmed). max_z_m: drop splats above this height (cut the
    ceiling). The picture is size_px x size_px, the map's xy extent fitted with a margin, north (+y) up.
    Saved atomically to `out` when given; returns the PIL image.
    """
    if size_px < 64:
        raise MapInputError(f"render size must be at least 64 px, got {size_px}")
    means = np.asarray(m.splats.means)
    ids = np.asarray(m.splats.object_ids)
    if max_z_m is not None:
        keep = means[:, 2] <= max_z_m
        means, ids = means[keep], ids[keep]
    highlight = set(int(i) for i in highlight_ids) if highlight_ids is not None else set()
    objects = list(m.objects)
    path = None if path_xyz is None else np.asarray(path_xyz, dtype=np.float64).reshape(-1, 3)

    pts = [means[:, :2].astype(np.float64)]
    pts += [np.array([o.bbox_min[:2], o.bbox_max[:2]], dtype=np.float64) for o in objects]
    if path is not None and len(path):
        pts.append(path[:, :2])
    allxy = np.concatenate(pts) if pts else np.zeros((0, 2))
    if len(allxy) == 0:
        allxy = np.array([[-1.0, -1.0], [1.0, 1.0]])
    lo, hi = allxy.min(axis=0), allxy.max(axis=0)
    span = float(max(hi[0] - lo[0], hi[1] - lo[1], 1e-3))
    margin_px = max(16, size_px // 20)
    px_per_m = (size_px - 2 * margin_px) / span
    centre = (lo + hi) / 2
    half = (size_px / 2) / px_per_m
    view = TopDownView(x0=float(centre[0] - half), y1=float(centre[1] + half), px_per_m=px_per_m, size_px=size_px)

    canvas = np.empty((size_px, size_px, 3), dtype=np.uint8)
    canvas[:] = BACKGROUND
    if len(means):
        uv = np.floor(view.to_px(means[:, :2])).astype(np.int64)
        order = np.argsort(means[:, 2], kind="stable")   # higher splats drawn last, i.e. on top
        uv, sid = uv[order], ids[order]
        uniq, inv = np.unique(sid, return_inverse=True)
        palette = np.array([object_color(i) for i in uniq], dtype=np.float64)
        if highlight:
            dim = np.array([int(i) not in highlight for i in uniq])
            palette[dim] = palette[dim] * 0.35 + np.array(BACKGROUND) * 0.65
        cols = palette[inv].astype(np.uint8)
        radius = 0 if len(means) > 200_000 else 1
        for du in range(-radius, radius + 1):
            for dv in range(-radius, radius + 1):
                u, v = uv[:, 0] + du, uv[:, 1] + dv
                ok = (u >= 0) & (u < size_px) & (v >= 0) & (v < size_px)
                canvas[v[ok], u[ok]] = cols[ok]
    img = Image.fromarray(canvas)
    draw = ImageDraw.Draw(img)
    font = _font(max(10, size_px // 60))
    for o in objects:
        (u0, v1), (u1, v0) = view.to_px(np.array([o.bbox_min[:2], o.bbox_max[:2]]))
        hot = o.id in highlight
        col = HIGHLIGHT if hot else object_color(o.id)
        if highlight and not hot:
            col = tuple(int(c * 0.5 + b * 0.5) for c, b in zip(col, BACKGROUND))
        draw.rectangle([u0, v0, u1, v1], outline=col, width=4 if hot else 1)
        if labels:
            draw.text((u0 + 2, max(0, v0 - font.size - 2) if hasattr(font, "size") else v0), f"{o.label} #{o.id}",
                      fill=col, font=font)
    if path is not None and len(path):
        puv = [tuple(p) for p in view.to_px(path[:, :2])]
        if len(puv) > 1:
            draw.line(puv, fill=PATH_COLOR, width=max(2, size_px // 300))
        r = max(4, size_px // 120)
        for (u, v), c in ((puv[0], (0, 170, 0)), (puv[-1], HIGHLIGHT)):
            draw.ellipse([u - r, v - r, u + r, v + r], fill=c, outline=PATH_COLOR)
    # scale bar: 1 m
    bar = px_per_m
    if bar < size_px / 3:
        y = size_px - margin_px // 2
        draw.line([(margin_px, y), (margin_px + bar, y)], fill=PATH_COLOR, width=3)
        draw.text((margin_px, y - font.size - 4) if hasattr(font, "size") else (margin_px, y - 14), "1 m",
                  fill=PATH_COLOR, font=font)
    if out is not None:
        save_png_atomic(img, out)
    return img


def render_keyframe(m, k: int, *, out: str | Path | None = None, highlight_ids: Iterable[int] | None = None,
                    device: str = "cpu", min_width_px: int = 320) -> Image.Image:
    """The stored keyframe k (left) next to the map rendered from its pose with splatraster.rasterize (right),
    under the keyframe's exposure when the map records one (`KeyframeQuality.exposure_gain` / `exposure_bias`: the
    camera's auto exposure / white balance at that keyframe, which the map's colours leave out).

    Small keyframes are enlarged by an integer factor to at least `min_width_px` per half; highlighted objects'
    observation boxes are drawn on both halves. Raises RenderUnavailableError when the rasterizer is missing.
    """
    try:
        import torch
        from splatraster import rasterize
    except Exception as e:  # ImportError (torch is optional for reading maps) or a broken build
        raise RenderUnavailableError("the map rasterizer splatraster.rasterize", f"{type(e).__name__}: {e}") from None
    kf = m.keyframe(k)
    stored = m.keyframe_rgb(k)
    intr = m.intrinsics
    s = m.splats
    from ._camera import invert_pose

    dev = torch.device(device)
    t = lambda a: torch.from_numpy(np.array(a, dtype=np.float32)).to(dev)  # noqa: E731  (a writable copy)
    with torch.no_grad():
        res = rasterize(t(s.means), t(s.colors), t(s.opacities), t(s.log_scales),
                        t(invert_pose(kf.world_from_camera)), intr,
                        rotations=None if s.log_scales.shape[1] == 1 else t(s.rotations))
    color = res.color.cpu().numpy()
    row = next((q for q in m.keyframe_quality if q.keyframe_id == kf.id), None)
    exposed = row is not None and row.exposure_gain is not None
    if exposed:
        color = color * np.asarray(row.exposure_gain, np.float32) + np.asarray(row.exposure_bias, np.float32)
    rendered = (np.clip(color, 0, 1) * 255 + 0.5).astype(np.uint8)
    if rendered.shape != stored.shape:
        raise MapInputError(f"rendered {rendered.shape} but keyframe {k} is {stored.shape}")
    h, w = stored.shape[:2]
    f = max(1, -(-min_width_px // w))
    both = np.concatenate([stored, rendered], axis=1)
    img = Image.fromarray(both).resize((2 * w * f, h * f), Image.NEAREST)
    draw = ImageDraw.Draw(img)
    hot = set(int(i) for i in highlight_ids) if highlight_ids is not None else set()
    for ob in m.observations:
        if ob.keyframe_id == kf.id and ob.object_id in hot:
            x0, y0, x1, y1 = (v * f for v in ob.box_xyxy)
            for off in (0, w * f):
                draw.rectangle([x0 + off, y0, x1 + off, y1], outline=HIGHLIGHT, width=2)
    font = _font(max(10, h * f // 25))
    draw.text((4, 4), f"stored keyframe {kf.id}", fill=(255, 255, 0), font=font)
    draw.text((w * f + 4, 4), "map render" + (" (keyframe exposure)" if exposed else ""), fill=(255, 255, 0),
              font=font)
    if out is not None:
        save_png_atomic(img, out)
    return img


EMBEDDER_ENTRY_POINTS = "goslam.text_embedders"


def plugin_embedder(spec: str, *, device: str = "cpu"):
    """The text embedder named `spec` (a map's manifest `embedder`), from the `goslam.text_embedders` entry points.

    mapstore sits below the packages that implement embedders, so it finds them the way pluggable backends are found
    (mapper registers `mapper.embed:make_embedder` in pyproject.toml); None when no factory is installed or it fails.
    """
    from importlib.metadata import entry_points

    for ep in entry_points(group=EMBEDDER_ENTRY_POINTS):
        try:
            return ep.load()(spec, device=device)
        except Exception:   # the embedder is optional here: the caller falls back to substring matching
            continue
    return None


def match_objects(m, text: str, *, min_score: float = 0.5, embedder=None) -> tuple[list[int], str]:
    """Object ids whose label matches `text`, and how they were found.

    With a class index and an `embedder` (a `TextEmbedder`: `.embed(texts) -> (n, D)` unit rows, the one the map
    was built with), the best-scoring class (cosine >= min_score) selects its objects; objects whose label contains
    the text (or is contained in it, case-insensitive) are always added. Without an embedder: substring match only.
    """
    q = text.strip().lower()
    if not q:
        raise MapInputError("--highlight text is empty")
    ids = {o.id for o in m.objects if q in o.label.lower() or o.label.lower() in q}
    how = "substring"
    if m.classes and embedder is not None:
        try:
            hits = m.search_classes(embedder.embed([text])[0], 1)
        except Exception:   # a wrong-dimension embedder: fall back to substring matching
            hits = []
        if hits and hits[0][1] >= min_score:
            label = hits[0][0]
            ids |= {o.id for o in m.objects if o.label == label}
            how = f"class '{label}' (score {hits[0][1]:.2f}) + substring"
    return sorted(ids), how
