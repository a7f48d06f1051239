"""View-consistent procedural textures: albedo as a function of the 3D world hit point only.

Because the colour depends on the world point (never on the pixel or the view), a surface point has the same
albedo in every frame, which is what photometric tracking and a consistent map need. Feature sizes run from
~1.5 cm to ~40 cm so that 160x120 frames at 1-4 m carry gradients at every scale.
"""
from __future__ import annotations

import numpy as np

_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_PX, _PY, _PZ, _PS = (np.uint64(0x9E3779B97F4A7C15), np.uint64(0xC2B2AE3D27D4EB4F),
                      np.uint64(0x165667B19E3779F9), np.uint64(0xD6E8FEB86659FD93))


def _hash01(ix: np.ndarray, iy: np.ndarray, iz: np.ndarray, seed: int) -> np.ndarray:
    """Lattice hash: int64 arrays -> float64 in [0, 1), splitmix64 finaliser (wrapping uint64 arithmetic)."""
    with np.errstate(over="ignore"):
        h = ix.view(np.uint64) * _PX + iy.view(np.uint64) * _PY + iz.view(np.uint64) * _PZ \
            + np.uint64(seed & 0xFFFFFFFFFFFFFFFF) * _PS
        h ^= h >> np.uint64(30)
        h *= _M1
        h ^= h >> np.uint64(27)
        h *= _M2
        h ^= h >> np.uint64(31)
    return (h >> np.uint64(11)).astype(np.float64) * (1.0 / 2.0**53)


def value_noise(points: np.ndarray, cell_m: float, seed: int) -> np.ndarray:
    """Smooth 3D value noise in [0, 1]: points (N, 3) float64 world metres, lattice spacing `cell_m`.

    Random values on the integer lattice of points / cell_m, blended trilinearly with smoothstep weights.
    """
    f = np.asarray(points, dtype=np.float64) / cell_m
    i = np.floor(f)
    t = f - i
    s = t * t * (3.0 - 2.0 * t)
    i = i.astype(np.int64)
    out = np.zeros(len(f))
    for dx in (0, 1):
        wx = s[:, 0] if dx else 1.0 - s[:, 0]
        for dy in (0, 1):
            wy = s[:, 1] if dy else 1.0 - s[:, 1]
            for dz in (0, 1):
                wz = s[:, 2] if dz else 1.0 - s[:, 2]
                out += wx * wy * wz * _hash01(i[:, 0] + dx, i[:, 1] + dy, i[:, 2] + dz, seed)
    return out


def value_noise_reference(point, cell_m: float, seed: int) -> float:
    """Reference twin of `value_noise` for one point: explicit corner loop in plain Python floats."""
    import math

    f = [c / cell_m for c in point]
    base = [math.floor(c) for c in f]
    s = [(c - b) * (c - b) * (3 - 2 * (c - b)) for c, b in zip(f, base)]
    total = 0.0
    for dx in (0, 1):
        for dy in (0, 1):
            for dz in (0, 1):
                w = (s[0] if dx else 1 - s[0]) * (s[1] if dy else 1 - s[1]) * (s[2] if dz else 1 - s[2])
                h = _hash01(np.array([base[0] + dx]), np.array([base[1] + dy]), np.array([base[2] + dz]), seed)
                total += w * float(h[0])
    return total


def fbm(points: np.ndarray, cells_m, seed: int) -> np.ndarray:
    """Multi-scale noise in [0, 1] with contrast restored (sums of noise regress to the mean)."""
    acc = np.zeros(len(points))
    weight = 0.0
    for k, cell in enumerate(cells_m):
        w = 0.6 ** k
        acc += w * value_noise(points, cell, seed + 7919 * (k + 1))
        weight += w
    return np.clip(0.5 + 1.6 * (acc / weight - 0.5), 0.0, 1.0)


def albedo(kind: str, points: np.ndarray, color: np.ndarray, color2: np.ndarray | None, scale: float,
           seed: int) -> np.ndarray:
    """Albedo (N, 3) float64 in [0, 1] of texture `kind` at world points (N, 3) for base colour (3,)."""
    p = np.asarray(points, dtype=np.float64)
    c = np.asarray(color, dtype=np.float64)[None, :]
    c2 = c * 0.5 if color2 is None else np.asarray(color2, dtype=np.float64)[None, :]
    sc = float(scale)
    if kind == "plaster":
        k = 0.72 + 0.28 * fbm(p, [0.4 * sc, 0.13 * sc, 0.045 * sc], seed)
        out = c * k[:, None]
    elif kind == "noise":
        k = 0.55 + 0.45 * fbm(p, [0.2 * sc, 0.07 * sc, 0.025 * sc], seed)
        out = c * k[:, None]
    elif kind == "fabric":
        weave = 0.5 + 0.5 * np.sin(2 * np.pi * (p[:, 0] + p[:, 1] + p[:, 2]) / (0.02 * sc))
        k = 0.6 + 0.3 * fbm(p, [0.08 * sc, 0.025 * sc], seed) + 0.1 * weave
        out = c * k[:, None]
    elif kind == "wood":
        warp = 0.25 * fbm(p, [0.3 * sc], seed)
        d = (p[:, 0] * 0.8 + p[:, 1] * 0.6) * 0.3 + p[:, 2] * 0.05 + warp
        grain = 0.5 + 0.5 * np.sin(2 * np.pi * d / (0.018 * sc))
        k = (0.7 + 0.3 * grain) * (0.8 + 0.25 * fbm(p, [0.12 * sc, 0.03 * sc], seed + 1))
        out = c * k[:, None]
    elif kind == "tiles":
        size = 0.5 * sc
        gx, gy = p[:, 0] / size, p[:, 1] / size
        checker = ((np.floor(gx) + np.floor(gy)) % 2.0)[:, None]
        grout = (np.minimum(np.abs(gx - np.round(gx)), np.abs(gy - np.round(gy))) * size < 0.008)[:, None]
        k = (0.75 + 0.25 * fbm(p, [0.15 * sc, 0.04 * sc], seed))[:, None]
        out = np.where(grout, 0.35 * c, (c * (1 - checker) + c2 * checker) * k)
    elif kind == "stripes":
        band = np.floor((p[:, 0] + p[:, 1] + 1.7 * p[:, 2]) / (0.06 * sc)).astype(np.int64)
        mix = _hash01(band, band * 3 + 1, band * 7 + 2, seed)[:, None]
        k = (0.8 + 0.2 * fbm(p, [0.05 * sc], seed))[:, None]
        out = (c * (1 - mix) + c2 * mix) * k
    elif kind == "plain":
        k = 0.88 + 0.12 * fbm(p, [0.15 * sc, 0.05 * sc], seed)
        out = c * k[:, None]
    elif kind == "leaves":
        k = 0.35 + 0.65 * fbm(p, [0.06 * sc, 0.02 * sc], seed)
        out = c * k[:, None]
    elif kind == "marker":
        wave = np.abs(np.sin(2 * np.pi * p[:, 2] / (0.09 * sc) + 8.0 * value_noise(p, 0.35 * sc, seed)))
        ink = ((wave < 0.2) & (value_noise(p, 0.3 * sc, seed + 3) > 0.45))[:, None]
        k = (0.92 + 0.08 * fbm(p, [0.1 * sc], seed))[:, None]
        out = np.where(ink, c2, c * k)
    else:
        raise ValueError(f"unknown texture kind {kind!r}")
    return np.clip(out, 0.0, 1.0)
