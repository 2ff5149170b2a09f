"""Splitting an n-gon (n > 3) into triangles, or refusing to.

A fan (apex, v[k], v[k+1]) covers a polygon exactly only if the polygon is convex
and (nearly) flat; for anything else a fan can fold or overlap, and guessing a
better split is the modelling tool's job. The rule, measured on the polygon's
mean plane (Newell's normal):
  * planar-ish: every vertex lies within PLANAR_TOL (2 %) of the polygon's
    diameter from the plane;
  * convex: every corner turns the same way (no reflex corner) and the turns add
    up to one full turn (not a self-intersecting star).
Collinear corners are allowed; the apex is chosen so that no fan triangle is flat,
which would leave a crack where a neighbour uses the collinear vertex.
Polygons with no area at all are fanned as they are: validate.py drops the
degenerate triangles and says so.
"""
from __future__ import annotations

import math
from typing import List, Sequence, Tuple

import numpy as np

from ..model import ModelError

PLANAR_TOL = 0.02


def _newell_normal(p: np.ndarray) -> np.ndarray:
    q = np.roll(p, -1, axis=0)
    return np.array([np.sum((p[:, 1] - q[:, 1]) * (p[:, 2] + q[:, 2])),
                     np.sum((p[:, 2] - q[:, 2]) * (p[:, 0] + q[:, 0])),
                     np.sum((p[:, 0] - q[:, 0]) * (p[:, 1] + q[:, 1]))])


def _fan(poly: Sequence[int], apex: int) -> List[Tuple[int, int, int]]:
    n = len(poly)
    return [(poly[apex], poly[(apex + k) % n], poly[(apex + k + 1) % n]) for k in range(1, n - 1)]


def _fan_is_flat_free(p: np.ndarray, apex: int, eps: float) -> bool:
    n = len(p)
    for k in range(1, n - 1):
        a, b, c = p[apex], p[(apex + k) % n], p[(apex + k + 1) % n]
        if np.linalg.norm(np.cross(b - a, c - a)) <= eps:
            return False
    return True


def fan_triangulate(positions: np.ndarray, poly: Sequence[int], where: str) -> List[Tuple[int, int, int]]:
    """Triangles (same winding as the polygon) for polygon `poly` (vertex indices)."""
    n = len(poly)
    if n == 3:
        return [tuple(poly)]
    p = positions[list(poly)]
    size = max(np.linalg.norm(p[i] - p[j]) for i in range(n) for j in range(i + 1, n))
    normal = _newell_normal(p)
    length = np.linalg.norm(normal)
    if size == 0.0 or length <= 1e-12 * size * size:
        return _fan(poly, 0)
    normal /= length

    dev = np.abs((p - p.mean(axis=0)) @ normal)
    worst = int(np.argmax(dev))
    if dev[worst] > PLANAR_TOL * size:
        raise ModelError(where, f"{n}-vertex face is not planar: its vertex {worst + 1} (file vertex "
                                f"{poly[worst] + 1}) is {dev[worst]:.4g} off the face's mean plane, "
                                f"{100 * dev[worst] / size:.1f} % of the face's size (the limit is "
                                f"{100 * PLANAR_TOL:.0f} %); triangulate it before export")

    # Exterior angle at each corner of the polygon projected onto its plane, signed
    # about the normal (so they add up to exactly one turn); zero-length edges skipped.
    flat = p - np.outer((p - p.mean(axis=0)) @ normal, normal)
    keep = [i for i in range(n) if np.linalg.norm(flat[i] - flat[i - 1]) > 1e-12 * size]
    q = flat[keep]
    total = 0.0
    for k in range(len(q)):
        e0, e1 = q[k] - q[k - 1], q[(k + 1) % len(q)] - q[k]
        turn = math.atan2(float(np.cross(e0, e1) @ normal), float(e0 @ e1))
        if turn < -1e-9:
            corner = keep[k]
            raise ModelError(where, f"{n}-vertex face is not convex (reflex corner at its vertex "
                                    f"{corner + 1}, file vertex {poly[corner] + 1}); triangulate it "
                                    f"before export")
        total += turn
    if abs(total - 2 * math.pi) > 1e-6:
        raise ModelError(where, f"{n}-vertex face is self-intersecting (its corners turn "
                                f"{total / (2 * math.pi):.2f} times); triangulate it before export")

    eps = 1e-12 * size * size
    for apex in range(n):
        if _fan_is_flat_free(p, apex, eps):
            return _fan(poly, apex)
    return _fan(poly, 0)
