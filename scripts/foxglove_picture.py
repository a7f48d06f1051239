"""Draw what goslam sends to Foxglove, seen from above: decode MCAP files (`mapstore export --mcap`, `queryd ask
--mcap`) with the schemas stored in them and draw the point cloud (its own RGB fields), the scene-update boxes and
labels, the trajectory and keyframe frustums, and any query answer's boxes and path.

    python scripts/foxglove_picture.py MAP.mcap [ANSWER.mcap ...] --out docs/foxglove_top_down.png [--max-z M]

Nothing is read from the map itself: the picture shows the messages as a Foxglove client decodes them.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from mcap.reader import make_reader
from PIL import Image, ImageDraw, ImageFont

BACKGROUND = (22, 22, 28)   # Foxglove's dark 3D panel


def decode(paths: list[Path]) -> dict[str, list]:
    """topic -> [decoded protobuf message] over every file, in log-time order."""
    out: dict[str, list] = {}
    for path in paths:
        classes = {}
        with open(path, "rb") as f:
            for schema, channel, msg in make_reader(f).iter_messages(log_time_order=True):
                if schema.id not in classes:
                    pool = descriptor_pool.DescriptorPool()
                    for fd in descriptor_pb2.FileDescriptorSet.FromString(schema.data).file:
                        pool.Add(fd)
                    classes[schema.id] = message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.name))
                out.setdefault(channel.topic, []).append(classes[schema.id].FromString(msg.data))
    return out


def cloud_records(msg) -> np.ndarray:
    kinds = {1: "u1", 2: "i1", 3: "<u2", 4: "<i2", 5: "<u4", 6: "<i4", 7: "<f4", 8: "<f8"}
    dt = np.dtype({"names": [f.name for f in msg.fields], "formats": [kinds[f.type] for f in msg.fields],
                   "offsets": [f.offset for f in msg.fields], "itemsize": msg.point_stride})
    return np.frombuffer(msg.data, dtype=dt)


def _rgb(c) -> tuple[int, int, int]:
    return int(c.r * 255), int(c.g * 255), int(c.b * 255)


def draw(topics: dict[str, list], *, size_px: int, max_z_m: float | None) -> Image.Image:
    clouds = topics.get("/goslam/splats", [])
    if not clouds:
        raise SystemExit("no /goslam/splats message in the input")
    rec = cloud_records(clouds[-1])
    if max_z_m is not None:
        rec = rec[rec["z"] <= max_z_m]
    xy = np.stack([rec["x"], rec["y"]], axis=1).astype(np.float64)
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    margin = size_px // 16
    scale = (size_px - 2 * margin) / float(max(hi - lo))
    centre = (lo + hi) / 2

    def px(p) -> tuple[float, float]:
        return (size_px / 2 + (p[0] - centre[0]) * scale, size_px / 2 - (p[1] - centre[1]) * scale)

    canvas = np.empty((size_px, size_px, 3), np.uint8)
    canvas[:] = BACKGROUND
    order = np.argsort(rec["z"], kind="stable")      # higher points on top, as seen from above
    uv = np.stack([size_px / 2 + (xy[order, 0] - centre[0]) * scale,
                   size_px / 2 - (xy[order, 1] - centre[1]) * scale], axis=1).astype(np.int64)
    cols = np.stack([rec["red"], rec["green"], rec["blue"]], axis=1)[order]
    for du, dv in ((0, 0), (1, 0), (0, 1), (1, 1)):    # 2x2 px points: a sparse cloud stays visible
        u, v = uv[:, 0] + du, uv[:, 1] + dv
        ok = (u >= 0) & (u < size_px) & (v >= 0) & (v < size_px)
        canvas[v[ok], u[ok]] = cols[ok]
    img = Image.fromarray(canvas)
    d = ImageDraw.Draw(img)
    try:
        font = ImageFont.load_default(size=max(11, size_px // 70))
    except TypeError:
        font = ImageFont.load_default()

    for update in topics.get("/goslam/trajectory", [])[-1:]:
        for e in update.entities:
            for line in e.lines:
                pts = [px((p.x, p.y)) for p in line.points]
                if line.type == 0:     # line strip: the camera path
                    d.line(pts, fill=_rgb(line.color), width=2)
                else:                  # line list: keyframe frustums
                    for a, b in zip(pts[::2], pts[1::2]):
                        d.line([a, b], fill=_rgb(line.color), width=1)

    def boxes(update, width: int, *, text_below: bool = False) -> None:
        for e in update.entities:
            for cube in e.cubes:
                c, s = cube.pose.position, cube.size
                (u0, v1), (u1, v0) = px((c.x - s.x / 2, c.y - s.y / 2)), px((c.x + s.x / 2, c.y + s.y / 2))
                d.rectangle([u0, v0, u1, v1], outline=_rgb(cube.color), width=width)
                for t in e.texts:
                    d.text((u0 + 2, v1 + 3) if text_below else (u0 + 2, v0 - font.size - 3), t.text,
                           fill=_rgb(t.color), font=font)
            for line in e.lines if not e.cubes else []:
                pts = [px((p.x, p.y)) for p in line.points]
                d.line(pts, fill=_rgb(line.color), width=4)
            for sph in e.spheres:
                u, v = px((sph.pose.position.x, sph.pose.position.y))
                r = max(4, size_px // 120)
                d.ellipse([u - r, v - r, u + r, v + r], fill=_rgb(sph.color))

    for update in topics.get("/goslam/objects", [])[-1:]:
        boxes(update, 2)
    for update in topics.get("/goslam/query", [])[-1:]:
        boxes(update, 4, text_below=True)   # the answer's label under its box, the object's name above
    bar = scale   # 1 m
    y = size_px - margin // 2
    d.line([(margin, y), (margin + bar, y)], fill=(230, 230, 230), width=3)
    d.text((margin, y - font.size - 5), "1 m", fill=(230, 230, 230), font=font)
    return img


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("mcap", nargs="+", type=Path)
    p.add_argument("--out", required=True, type=Path)
    p.add_argument("--size", type=int, default=900)
    p.add_argument("--max-z", type=float, default=None, metavar="M", help="drop points above M metres (the ceiling)")
    args = p.parse_args(argv)
    img = draw(decode(args.mcap), size_px=args.size, max_z_m=args.max_z)
    img.save(args.out)
    print(f"wrote {args.out} ({img.width}x{img.height})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
