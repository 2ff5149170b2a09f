#!/usr/bin/env python3
"""Generate the project's generic head model, models/generic_head.mbt.

The head is an implicit surface (a signed-distance-like function made of
ellipsoids and capsules blended with smooth unions) that is sampled by rows of
vertices running from the front midline (x = 0, +z) round to the back midline.
Rows are placed where the face needs them (brows, lid margins, nose, lips,
chin), so the face is much denser than the back of the skull. Neighbouring
rows are "zipped" into triangle strips; rows may share vertices, which is how
face rows end at the side of the head and how the eye and mouth corners are
made. Eyes, the mouth pocket and the ears are built onto the holes that the
lid margins, the lips and the ear base leave in the skin.

Only the left half (x >= 0) is built; the right half is its exact mirror
(x -> -x), so every L/R pair of AU vertices are mirror vertices and every
midline vertex has x == 0.0 exactly.

Run:  python3 models/gen_generic_head.py [--out PATH]
Deterministic: no random numbers; the output is identical on every run.
Needs Python 3.11 and numpy. Coordinates: +y up, +z out of the face,
+x to the head's own left. See docs/generic-head.md.
"""
from __future__ import annotations

import argparse
import csv
import math
import os
import sys
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))

# Centre of the spherical texture (SPEC 5) and of the radial vertex placement:
# roughly the middle of the skull, a little low so the chin is seen from it.
CENTRE = np.array([0.0, 0.08, -0.05])


# ---------------------------------------------------------------------------
# Implicit surface: f(p) < 0 inside the head.
# ---------------------------------------------------------------------------

def _v(*a: float) -> np.ndarray:
    return np.array(a, dtype=np.float64)


def sd_ellipsoid(p: np.ndarray, c, r) -> np.ndarray:
    """Approximate signed distance to an ellipsoid (exact sign)."""
    q = (p - np.asarray(c)) / np.asarray(r)
    k0 = np.linalg.norm(q, axis=-1)
    k1 = np.linalg.norm(q / np.asarray(r), axis=-1)
    return k0 * (k0 - 1.0) / np.maximum(k1, 1e-12)


def sd_capsule(p: np.ndarray, a, b, ra: float, rb: Optional[float] = None) -> np.ndarray:
    """Capsule from a to b, radius ra at a and rb at b (a round cone)."""
    a = np.asarray(a)
    ba = np.asarray(b) - a
    pa = p - a
    h = np.clip((pa @ ba) / (ba @ ba), 0.0, 1.0)
    r = ra if rb is None else ra + (rb - ra) * h
    return np.linalg.norm(pa - h[..., None] * ba, axis=-1) - r


def smin(a: np.ndarray, b: np.ndarray, k: float) -> np.ndarray:
    """Polynomial smooth union: blends the two surfaces over a width ~k."""
    h = np.clip(0.5 + 0.5 * (b - a) / k, 0.0, 1.0)
    return b + (a - b) * h - k * h * (1.0 - h)


def smax(a: np.ndarray, b: np.ndarray, k: float) -> np.ndarray:
    """Smooth intersection / subtraction (smax(a, -b) carves b out of a)."""
    return -smin(-a, -b, k)


def sd_ellipsoid_tilted(p: np.ndarray, c, r, tilt_deg: float) -> np.ndarray:
    """Ellipsoid whose y axis is tilted forward by tilt_deg (about +x)."""
    a = math.radians(tilt_deg)
    q = p - np.asarray(c)
    y = q[..., 1] * math.cos(a) + q[..., 2] * math.sin(a)
    z = -q[..., 1] * math.sin(a) + q[..., 2] * math.cos(a)
    return sd_ellipsoid(np.stack([q[..., 0], y, z], -1), (0, 0, 0), r)


def natural_spline(xs: Sequence[float], ys: Sequence[float]):
    """A natural cubic spline through (xs, ys), xs increasing; returns f(x).

    The face profiles below are splines so that the surface has no kinks
    (a kink shows as a band of light in the shading)."""
    x = np.asarray(xs, dtype=np.float64)
    y = np.asarray(ys, dtype=np.float64)
    n = len(x)
    h = np.diff(x)
    a = np.zeros((n, n))
    b = np.zeros(n)
    a[0, 0] = a[-1, -1] = 1.0
    for i in range(1, n - 1):
        a[i, i - 1] = h[i - 1]
        a[i, i] = 2.0 * (h[i - 1] + h[i])
        a[i, i + 1] = h[i]
        b[i] = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1])
    m = np.linalg.solve(a, b)           # second derivatives at the knots

    def f(t: np.ndarray) -> np.ndarray:
        t = np.clip(t, x[0], x[-1])
        i = np.clip(np.searchsorted(x, t) - 1, 0, n - 2)
        u = t - x[i]
        hi = h[i]
        c1 = (y[i + 1] - y[i]) / hi - hi * (2.0 * m[i] + m[i + 1]) / 6.0
        return y[i] + u * (c1 + u * (m[i] / 2.0 + u * (m[i + 1] - m[i]) / (6.0 * hi)))
    return f


# Face mass as a loft: at height y the horizontal section is an ellipse of
# half-width W, reaching forward to ZF, with depth D (its centre at ZF - D).
# The rows are the face's proportions from chin to forehead; the top row is
# inside the skull so that the face melts into it.
_LOFT_Y = (-1.02, -0.92, -0.80, -0.65, -0.50, -0.35, -0.20, -0.05, 0.10, 0.25, 0.42, 0.60)
_LOFT_W = (0.20, 0.34, 0.44, 0.50, 0.55, 0.59, 0.62, 0.635, 0.64, 0.635, 0.61, 0.52)
_LOFT_ZF = (0.70, 0.77, 0.77, 0.79, 0.80, 0.78, 0.76, 0.75, 0.79, 0.80, 0.76, 0.62)
_LOFT_D = (0.30, 0.40, 0.50, 0.58, 0.66, 0.72, 0.76, 0.78, 0.80, 0.78, 0.76, 0.70)
_LOFT_WF = natural_spline(_LOFT_Y, _LOFT_W)
_LOFT_ZFF = natural_spline(_LOFT_Y, _LOFT_ZF)
_LOFT_DF = natural_spline(_LOFT_Y, _LOFT_D)


def sd_face_loft(p: np.ndarray) -> np.ndarray:
    y = p[..., 1]
    w = _LOFT_WF(y)
    zf = _LOFT_ZFF(y)
    dd = _LOFT_DF(y)
    e = np.sqrt((p[..., 0] / w) ** 2 + ((p[..., 2] - (zf - dd)) / dd) ** 2) - 1.0
    f = e * np.minimum(w, dd)
    # under the jaw: a plane rising from the chin back to the jaw angles
    under = -1.0 + 0.37 * (0.60 - p[..., 2]) - y
    f = smax(f, under, 0.06)
    return smax(f, y - 0.60, 0.10)


def head_sdf(p: np.ndarray) -> np.ndarray:
    """The skin of the head (without ears: those are built as meshes).

    Paired features use |x|, so the surface is exactly mirror-symmetric.
    """
    m = p.copy()
    m[..., 0] = np.abs(m[..., 0])
    # skull and face mass
    d = sd_ellipsoid(p, (0, 0.24, -0.07), (0.64, 0.79, 0.84))
    d = smin(d, sd_face_loft(p), 0.10)
    # cheekbones, chin boss
    d = smin(d, sd_ellipsoid(m, (0.43, -0.12, 0.50), (0.15, 0.09, 0.15)), 0.10)
    d = smin(d, sd_ellipsoid(p, (0, -0.86, 0.64), (0.19, 0.12, 0.15)), 0.08)
    # the muzzle (dental arch) and the lips
    d = smin(d, sd_ellipsoid(p, (0, -0.50, 0.55), (0.31, 0.30, 0.30)), 0.10)
    lips = smin(sd_ellipsoid(p, (0, -0.535, 0.80), (0.21, 0.055, 0.10)),
                sd_ellipsoid(p, (0, -0.628, 0.78), (0.19, 0.06, 0.10)), 0.05)
    d = smin(d, lips, 0.02)
    # brow ridge
    d = smin(d, sd_capsule(m, (0.05, 0.13, 0.80), (0.42, 0.145, 0.63), 0.04, 0.035), 0.07)
    # nose: a tilted body for the sloping sides, dorsum, tip, wings, base
    nose = sd_ellipsoid_tilted(p, (0, -0.14, 0.83), (0.085, 0.22, 0.09), -30.0)
    nose = smin(nose, sd_capsule(p, (0, 0.04, 0.80), (0, -0.25, 0.985), 0.03, 0.045), 0.04)
    nose = smin(nose, sd_ellipsoid(p, (0, -0.285, 0.99), (0.058, 0.058, 0.068)), 0.03)
    nose = smin(nose, sd_ellipsoid(m, (0.095, -0.335, 0.865), (0.058, 0.046, 0.058)), 0.04)
    nose = smin(nose, sd_ellipsoid(p, (0, -0.35, 0.925), (0.04, 0.035, 0.06)), 0.03)
    d = smin(d, nose, 0.05)
    # eye sockets, then the eyeballs in them
    d = smax(d, -sd_ellipsoid(m, (0.27, 0.005, 0.80), (0.14, 0.095, 0.12)), 0.04)
    d = smin(d, sd_ellipsoid(m, (0.27, 0.0, 0.575), (0.125, 0.125, 0.125)), 0.04)
    # neck, cut flat at the bottom
    neck = sd_capsule(p, (0, -1.9, -0.10), (0, -0.45, -0.16), 0.42)
    neck = smax(neck, -(p[..., 1] + 1.45), 0.0001)
    d = smin(d, neck, 0.14)
    return d


# ---------------------------------------------------------------------------
# Placing vertices on the surface
# ---------------------------------------------------------------------------

def march(origins: np.ndarray, dirs: np.ndarray, length: float, step: float = 0.008) -> np.ndarray:
    """First crossing into the surface along each ray (origins outside).

    The step is smaller than the thinnest feature (the lips), then the hit is
    refined by bisection. Returns the hit points."""
    n = len(origins)
    t = np.zeros(n)
    todo = np.arange(n)
    for _ in range(int(length / step) + 1):
        if len(todo) == 0:
            break
        inside = head_sdf(origins[todo] + t[todo, None] * dirs[todo]) < 0
        todo = todo[~inside]
        t[todo] += step
    if len(todo):
        raise RuntimeError("a placement ray missed the head")
    lo, hi = t - step, t.copy()
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        inside = head_sdf(origins + mid[:, None] * dirs) < 0
        hi = np.where(inside, mid, hi)
        lo = np.where(inside, lo, mid)
    return origins + hi[:, None] * dirs


def direction(theta_deg: np.ndarray, phi_deg: np.ndarray) -> np.ndarray:
    """Unit ray of SPEC 5, ER = (cos g sin b, sin g, cos g cos b), b = azimuth."""
    t = np.radians(theta_deg)
    p = np.radians(phi_deg)
    return np.stack([np.cos(p) * np.sin(t), np.sin(p), np.cos(p) * np.cos(t)], -1)


def place_front(xy: np.ndarray) -> np.ndarray:
    """Face vertices: straight back from the front (exact x and y)."""
    o = np.column_stack([xy[:, 0], xy[:, 1], np.full(len(xy), 1.4)])
    d = np.tile(_v(0, 0, -1), (len(xy), 1))
    return march(o, d, 2.6)


def place_radial(theta_deg: np.ndarray, phi_deg: np.ndarray) -> np.ndarray:
    """Vertices on the ray from CENTRE (the outermost crossing)."""
    d = direction(theta_deg, phi_deg)
    return march(CENTRE + 1.75 * d, -d, 1.75)


def place_azimuth_height(theta_deg: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Vertices at azimuth theta round CENTRE at height y: bisect the
    elevation of the radial ray until the hit is at that height."""
    lo = np.full(len(y), -89.0)
    hi = np.full(len(y), 89.0)
    for _ in range(26):
        mid = 0.5 * (lo + hi)
        above = place_radial(theta_deg, mid)[:, 1] > y
        hi = np.where(above, mid, hi)
        lo = np.where(above, lo, mid)
    return place_radial(theta_deg, 0.5 * (lo + hi))


# ---------------------------------------------------------------------------
# The half mesh (x >= 0)
# ---------------------------------------------------------------------------

class HalfMesh:
    """Vertices with x >= 0 and the triangles of the left half of the head.

    Each vertex has a zip parameter `s` (its azimuth round the centre, in
    degrees) that orders it along its row."""

    def __init__(self) -> None:
        self.pos: List[np.ndarray] = []
        self.s: List[float] = []
        self.tris: List[Tuple[int, int, int]] = []
        self.named: Dict[str, int] = {}
        self.rows: Dict[str, List[int]] = {}

    def add(self, p: np.ndarray, name: Optional[str] = None, s: Optional[float] = None) -> int:
        p = np.array(p, dtype=np.float64)
        if abs(p[0]) < 1e-9:
            p[0] = 0.0                     # the midline is exactly x = 0
        if p[0] < 0:
            raise ValueError("half mesh vertex with x < 0: %r" % (p,))
        if s is None:
            s = math.degrees(math.atan2(p[0], p[2] - CENTRE[2]))
        self.pos.append(p)
        self.s.append(float(s))
        i = len(self.pos) - 1
        if name:
            if name in self.named:
                raise ValueError("vertex name used twice: " + name)
            self.named[name] = i
        return i

    def tri(self, a: int, b: int, c: int) -> None:
        if a != b and b != c and a != c:   # rows sharing a vertex give empty triangles
            self.tris.append((a, b, c))


# Row specifications. A row runs from the front midline to the back midline
# over the left half. Entries:
#   ("x", x, y[, name])     on the face, straight behind (x, y)
#   ("t", theta, y[, name]) at azimuth theta (deg) round the centre, height y
#   ("a", theta, phi[, name]) on the ray from the centre (azimuth, elevation)
#   ("p", point[, name])    an explicit point, or a function of the mesh giving one
#   ("v", name)             an existing vertex (shared with another row)
#   ("tail", row, name)     the rest of another row, from its vertex `name`
Spec = Tuple


def build_rows(m: HalfMesh, table: Sequence[Tuple[str, Sequence[Spec]]]) -> None:
    """Create the rows of `table` in order (a row may only share vertices
    with rows above it in the table). Placement is done in three vectorised
    batches first, since marching rays is the slow part."""
    batch: Dict[str, List[Tuple[float, float]]] = {"x": [], "t": [], "a": []}
    for _, specs in table:
        for sp in specs:
            if sp[0] in batch:
                batch[sp[0]].append((sp[1], sp[2]))
    placed: Dict[str, np.ndarray] = {}
    for kind, vals in batch.items():
        a = np.array(vals, dtype=np.float64).reshape(-1, 2)
        if kind == "x":
            placed[kind] = place_front(a)
        elif kind == "t":
            placed[kind] = place_azimuth_height(a[:, 0], a[:, 1])
        else:
            placed[kind] = place_radial(a[:, 0], a[:, 1])
    used = {k: 0 for k in batch}
    for row, specs in table:
        ids: List[int] = []
        for sp in specs:
            kind = sp[0]
            name = sp[3] if kind in batch and len(sp) > 3 else None
            if kind in batch:
                p = placed[kind][used[kind]].copy()
                used[kind] += 1
                s = None if kind == "x" else float(sp[1])
                if kind != "x" and sp[1] in (0.0, 180.0):
                    p[0] = 0.0
                ids.append(m.add(p, name, s))
            elif kind == "p":
                p = sp[1](m) if callable(sp[1]) else sp[1]
                ids.append(m.add(p, sp[2] if len(sp) > 2 else None))
            elif kind == "v":
                ids.append(m.named[sp[1]])
            elif kind == "tail":
                src = m.rows[sp[1]]
                ids.extend(src[src.index(m.named[sp[2]]):])
            else:
                raise ValueError(sp)
        svals = [m.s[i] for i in ids]
        if any(b < a - 1e-9 for a, b in zip(svals, svals[1:])):
            raise ValueError("row %s is not ordered front to back: %s" % (row, np.round(svals, 1)))
        m.rows[row] = ids


def zip_rows(m: HalfMesh, upper: Sequence[int], lower: Sequence[int]) -> None:
    """Triangulate the strip between two rows, counter-clockwise seen from
    outside. Advances along whichever row's next vertex comes first in s, so
    two rows with a vertex at the same azimuth always get the edge between
    those two (the ear's base depends on it). Shared vertices give empty
    triangles, which m.tri drops."""
    i = j = 0
    while i < len(upper) - 1 or j < len(lower) - 1:
        if j == len(lower) - 1 or (i < len(upper) - 1 and m.s[upper[i + 1]] <= m.s[lower[j + 1]]):
            m.tri(upper[i], lower[j], upper[i + 1])
            i += 1
        else:
            m.tri(upper[i], lower[j], lower[j + 1])
            j += 1


def _x(x, y, name=None): return ("x", x, y, name)
def _t(theta, y, name=None): return ("t", theta, y, name)
def _a(theta, phi, name=None): return ("a", theta, phi, name)
def _ref(name): return ("v", name)
def _tail(row, name): return ("tail", row, name)


# Ear base: an azimuth range at the side of the head, between the brow row,
# the lid row and the nose-base row. Inside it the rows have no vertices
# other than these, so the base is a hole with a 10-vertex rim.
EAR_THETA = (86.0, 93.0, 100.0, 107.0)
EYE_CENTRE_XY = (0.27, 0.0)
EYE_CORNERS = ((0.145, -0.008), (0.395, 0.008))     # inner, outer (x, y)
EYE_TOP_Y, EYE_BOTTOM_Y = 0.042, -0.046             # lid margins above/below the middle
# x of the lids' other margin vertices (t = -/+0.56 of the eye's half-width)
LID_X = (0.20, 0.34)


def lid_y(x: float, upper: bool) -> float:
    """Height of a lid margin at x: from the middle (top or bottom point) it
    curves as t^2 to the corners, t = -1 at the inner corner, +1 at the outer
    one. preview.py paints the eye with the same curve, from the four eye
    feature points, so the margins are exactly its boundary."""
    (xi, yi), (xo, yo) = EYE_CORNERS
    t = (x - 0.5 * (xi + xo)) / (0.5 * (xo - xi))
    corner = yi + (yo - yi) * (t + 1.0) / 2.0
    mid = EYE_TOP_Y if upper else EYE_BOTTOM_Y
    return mid + (corner - mid) * t * t


def lid_attach_point(m: HalfMesh) -> np.ndarray:
    """AU45's static end, below the lower lid: A = L + (L - U) / 4, so that at
    20 % (SPEC 6.3-6.5: V = A + 0.2 (U - A)) the upper lid's middle lands
    exactly on the lower lid's middle."""
    u = m.pos[m.named["eye_top_l"]]
    low = m.pos[m.named["eye_bottom_l"]]
    return low + 0.25 * (low - u)


def skin_rows() -> List[Tuple[str, List[Spec]]]:
    """The rows of the skin, in build order (shared vertices first).

    x, y positions are on the face of a head 2 units from chin to crown."""
    e0, e1, e2, e3 = EAR_THETA
    return [
        ("A0", [_a(0.0, 81.0), _a(60.0, 81.0), _a(120.0, 81.0), _a(180.0, 81.0)]),
        ("A1", [_a(0.0, 68.0), _a(36.0, 68.0), _a(72.0, 68.0), _a(108.0, 68.0), _a(144.0, 68.0),
                _a(180.0, 68.0)]),
        ("A2", [_a(0.0, 53.0), _a(25.0, 53.0), _a(50.0, 53.0), _a(75.0, 53.0), _a(100.0, 53.0),
                _a(125.0, 53.0), _a(152.0, 53.0), _a(180.0, 53.0)]),
        ("A3", [_x(0.0, 0.60), _x(0.20, 0.595), _x(0.38, 0.57), _t(70.0, 0.55), _t(95.0, 0.55),
                _t(125.0, 0.55), _t(155.0, 0.55), _t(180.0, 0.55)]),
        ("A4", [_x(0.0, 0.40), _x(0.12, 0.40, "au1_att"), _x(0.27, 0.405),
                _x(0.42, 0.385, "au2_att"),
                _t(72.0, 0.34), _t(97.0, 0.34), _t(125.0, 0.34), _t(155.0, 0.34), _t(180.0, 0.34)]),
        # brow row; its tail passes over the ear base
        ("A6", [_x(0.0, 0.145), _x(0.09, 0.148, "brow_inner_l"), _x(0.18, 0.165, "au4_eff"),
                _x(0.27, 0.175, "brow_mid_l"), _x(0.36, 0.168), _x(0.45, 0.145, "brow_outer_l"),
                _x(0.54, 0.12), _t(66.0, 0.12), _t(79.0, 0.12, "temple_b"),
                _t(e0, 0.12, "ear_t0"), _t(e1, 0.13), _t(e2, 0.13), _t(e3, 0.12, "ear_t3"),
                _t(135.0, 0.12), _t(158.0, 0.12), _t(180.0, 0.12)]),
        ("A5", [_x(0.0, 0.245), _x(0.09, 0.245), _x(0.18, 0.258), _x(0.27, 0.265), _x(0.36, 0.258),
                _x(0.46, 0.235), _tail("A6", "temple_b")]),
        # upper lid margin; after the outer eye corner it is the row through the ear
        ("Eu", [_x(0.0, 0.02, "nose_bridge"), _x(0.07, 0.015, "au4_att"),
                _x(*EYE_CORNERS[0], "eye_inner_l"), _x(LID_X[0], lid_y(LID_X[0], True)),
                _x(0.27, EYE_TOP_Y, "eye_top_l"), _x(LID_X[1], lid_y(LID_X[1], True)),
                _x(*EYE_CORNERS[1], "eye_outer_l"), _x(0.48, 0.0, "E_t0"),
                _t(65.0, -0.04, "E_t65"), _t(78.0, -0.08, "E_t1"),
                _t(e0, -0.10, "ear_m0"), _t(e3, -0.10, "ear_m1"),
                _t(135.0, -0.10), _t(158.0, -0.10), _t(180.0, -0.10)]),
        ("A7", [_x(0.0, 0.08), _x(0.075, 0.075), _x(0.165, 0.072), _x(0.27, 0.098, "au3_att"),
                _x(0.375, 0.085), _tail("Eu", "E_t0")]),
        # lower lid margin, sharing the eye corners with the upper one
        ("El", [_x(0.0, -0.06), _x(0.07, -0.06), _ref("eye_inner_l"),
                _x(LID_X[0], lid_y(LID_X[0], False)),
                _x(0.27, EYE_BOTTOM_Y, "eye_bottom_l"), _x(LID_X[1], lid_y(LID_X[1], False)),
                _ref("eye_outer_l"),
                _tail("Eu", "E_t0")]),
        ("R10", [_x(0.0, -0.125), _x(0.06, -0.12), _x(0.135, -0.075), _x(0.205, -0.066),
                 ("p", lid_attach_point, "au45_att"), _x(0.335, -0.064), _x(0.41, -0.04),
                 _tail("Eu", "E_t0")]),
        ("R11", [_x(0.0, -0.18), _x(0.05, -0.18, "au9_att"), _x(0.115, -0.17), _x(0.20, -0.15),
                 _x(0.29, -0.14), _x(0.37, -0.135), _x(0.45, -0.13), _x(0.53, -0.14),
                 _t(66.0, -0.17), _tail("Eu", "E_t1")]),
        # nose base; its tail is the lower edge of the ear base
        # (the nose base's vertices sit where the nose meets the lip)
        ("N", [_x(0.0, -0.395, "subnasale"), _x(0.05, -0.39), _x(0.11, -0.385, "nostril_l"),
               _x(0.165, -0.37, "au10l_att"), _x(0.26, -0.36, "N_26"), _x(0.37, -0.36),
               _x(0.47, -0.37), _t(65.0, -0.37), _t(78.0, -0.36, "N_side"),
               _t(e0, -0.35, "ear_b0"), _t(e1, -0.35), _t(e2, -0.35),
               _t(e3, -0.35, "ear_b3"), _t(135.0, -0.35), _t(158.0, -0.35), _t(180.0, -0.35)]),
        ("R12", [_x(0.0, -0.29, "nose_tip"), _x(0.055, -0.285), _x(0.115, -0.29, "au9_eff"),
                 _x(0.185, -0.27), _x(0.29, -0.255), _x(0.40, -0.25), _x(0.50, -0.26),
                 _t(66.0, -0.27), _tail("N", "N_side")]),
        # under the nose tip: columella, nostrils, the wings' widest part
        ("R13", [_x(0.0, -0.355), _x(0.045, -0.36), _x(0.10, -0.35), _x(0.15, -0.34),
                 _x(0.205, -0.325), _tail("N", "N_26")]),
        # upper lip's inner edge; after the mouth corner it is the row through the cheek
        ("M", [_x(0.0, -0.571, "upper_inner_c"), _x(0.06, -0.571), _x(0.12, -0.573),
               _x(0.17, -0.574, "au18_eff"), _x(0.215, -0.578, "mouth_l"), _x(0.28, -0.58, "M_t0"),
               _x(0.38, -0.60, "M_t1"), _x(0.47, -0.61), _t(66.0, -0.60), _t(80.0, -0.60, "M_t80"),
               _t(95.0, -0.60),
               _t(125.0, -0.58), _t(155.0, -0.58), _t(180.0, -0.58)]),
        ("R14", [_x(0.0, -0.46, "philtrum"), _x(0.06, -0.455), _x(0.14, -0.45),
                 _x(0.29, -0.45, "au12_att"), _x(0.44, -0.475), _t(66.0, -0.48),
                 _tail("M", "M_t80")]),
        ("R15", [_x(0.0, -0.515, "lip_top"), _x(0.065, -0.505), _x(0.13, -0.52, "au10l_eff"),
                 _x(0.185, -0.55), _tail("M", "M_t0")]),
        # lower lip's inner edge: separate vertices from the upper one, same corner
        ("L", [_x(0.0, -0.579, "lower_inner_c"), _x(0.06, -0.579, "au20_att"),
               _x(0.12, -0.58, "au27_eff"), _x(0.17, -0.58, "au20_eff"), _ref("mouth_l"),
               _tail("M", "M_t0")]),
        ("L18", [_x(0.0, -0.66, "lip_bottom"), _x(0.075, -0.655, "au16_eff"), _x(0.145, -0.635),
                 _tail("M", "M_t0")]),
        ("L19", [_x(0.0, -0.755), _x(0.10, -0.75), _x(0.20, -0.72), _x(0.30, -0.69),
                 _x(0.40, -0.68), _t(66.0, -0.68), _tail("M", "M_t80")]),
        # jaw line: chin bottom to the jaw angle, then round the nape
        ("J", [_x(0.0, -0.985, "chin"), _x(0.10, -0.975), _x(0.21, -0.94), _x(0.32, -0.88),
               _x(0.42, -0.81), _t(70.0, -0.78), _t(95.0, -0.72, "jaw_l"), _t(125.0, -0.78),
               _t(155.0, -0.80), _t(180.0, -0.80)]),
        ("L20", [_x(0.0, -0.87, "chin_boss"), _x(0.10, -0.865, "au16_att"), _x(0.20, -0.835),
                 _x(0.31, -0.79), _x(0.41, -0.73), _t(70.0, -0.72), _tail("J", "jaw_l")]),
        # under the chin, the neck, its bottom edge
        ("U", [_a(0.0, -68.0, "under_chin"), _a(25.0, -68.0), _a(50.0, -67.0), _a(78.0, -63.0),
               _t(110.0, -0.95), _t(145.0, -1.0), _t(180.0, -1.0)]),
        ("NK", [_t(0.0, -1.2), _t(36.0, -1.2), _t(72.0, -1.2), _t(108.0, -1.2), _t(144.0, -1.2),
                _t(180.0, -1.2)]),
        ("NB", [_t(0.0, -1.44), _t(30.0, -1.44), _t(60.0, -1.44), _t(90.0, -1.44),
                _t(120.0, -1.44), _t(150.0, -1.44), _t(180.0, -1.44)]),
    ]


# Top to bottom: the order in which rows are zipped into strips.
ZIP_ORDER = ["A0", "A1", "A2", "A3", "A4", "A5", "A6", "A7", "Eu", "El", "R10", "R11", "R12",
             "R13", "N", "R14", "R15", "M", "L", "L18", "L19", "L20", "J", "U", "NK", "NB"]


# ---------------------------------------------------------------------------
# Holes in the skin and what fills them
# ---------------------------------------------------------------------------

def cut_hole(m: HalfMesh, verts: Sequence[int]) -> None:
    """Remove the strip triangles whose three vertices all lie on a hole's rim."""
    rim = set(verts)
    m.tris = [t for t in m.tris if not set(t) <= rim]


def rim_path(m: HalfMesh, verts: Sequence[int]) -> Tuple[List[int], bool]:
    """The hole's rim as a directed path p0 -> p1 -> ..., in the direction the
    existing triangles run along it (so the filling must run the other way).
    Returns (path, closed); a rim cut by the midline is an open path."""
    rim = set(verts)
    used = {(a, b) for t in m.tris for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))}
    nxt = {a: b for a, b in used if a in rim and b in rim and (b, a) not in used}
    if len(nxt) == len(rim):                       # closed loop
        path, v = [min(nxt)], nxt[min(nxt)]
        while v != path[0]:
            path.append(v)
            v = nxt[v]
        return path, True
    start = (set(nxt) - set(nxt.values())).pop()   # open at the midline
    path = [start]
    while path[-1] in nxt:
        path.append(nxt[path[-1]])
    if len(path) != len(rim):
        raise RuntimeError("hole rim is not one path")
    return path, False


def extrude(m: HalfMesh, path: Sequence[int], ring: Sequence[int], closed: bool) -> None:
    """Quads between a rim (running p_k -> p_k+1 in the existing triangles)
    and a new ring of the same length; the ring then runs r_k -> r_k+1."""
    n = len(path) if closed else len(path) - 1
    for k in range(n):
        k1 = (k + 1) % len(path)
        m.tri(path[k1], path[k], ring[k])
        m.tri(path[k1], ring[k], ring[k1])


def fan(m: HalfMesh, path: Sequence[int], apex: int, closed: bool) -> None:
    n = len(path) if closed else len(path) - 1
    for k in range(n):
        m.tri(path[(k + 1) % len(path)], path[k], apex)


def build_eye(m: HalfMesh) -> Dict[str, List[int]]:
    """The left eye: the hole between the lid margins is filled by a
    recessed eyeball surface (sclera ring, iris ring, pupil). It lies behind
    the lid margins everywhere, so a closed lid (AU45 at 20 %) covers it."""
    up, lo = m.rows["Eu"], m.rows["El"]
    cin, cout = m.named["eye_inner_l"], m.named["eye_outer_l"]
    rim = up[up.index(cin):up.index(cout) + 1] + lo[lo.index(cin) + 1:lo.index(cout)]
    cut_hole(m, rim)
    path, closed = rim_path(m, rim)
    require(closed and len(path) == 8, "the eye's rim is not a loop of 8")
    pts = np.array([m.pos[i] for i in path])
    cx, cy = EYE_CENTRE_XY

    def rim_z(q: np.ndarray) -> float:
        # depth of the lid margins round q (inverse-distance weighted): the
        # eye's surface follows the margins, which lean back to the temple
        w = 1.0 / np.maximum(np.sum((pts[:, :2] - q) ** 2, axis=1), 1e-12)
        return float(w @ pts[:, 2] / w.sum())

    sclera, iris = [], []
    for p in pts:
        # the white tucks under the lid: in from the margin and back by about
        # the lid's thickness
        q = p[:2] + 0.18 * (np.array([cx, cy]) - p[:2])
        sclera.append(m.add((q[0], q[1], rim_z(q) - 0.022)))
    for k, p in enumerate(pts):
        d = p[:2] - (cx, cy)
        r = np.linalg.norm(d)
        q = np.array([cx, cy]) + d / r * min(0.046, 0.7 * r)
        iris.append(m.add((q[0], q[1], rim_z(q) - 0.018)))
    pupil = m.add((cx, cy, rim_z(np.array([cx, cy])) - 0.015), "pupil_l")
    extrude(m, path, sclera, True)
    extrude(m, sclera, iris, True)
    fan(m, iris, pupil, True)
    return {"rim": path, "sclera": sclera, "iris": iris, "pupil": [pupil]}


def build_mouth(m: HalfMesh) -> Dict[str, List[int]]:
    """The gap between the lips leads into a small closed pocket (the inside
    of the mouth), so the mesh stays closed and an open jaw shows a dark
    cavity instead of a hole.

    The pocket's walls run from the lips' inner edges straight toward the
    centre, so at rest they are edge-on to the texture rays (SPEC 5) and hide
    no skin from the centre; they also rise going back, so no line of sight
    passes through the slit from one side to the other."""
    up, lo = m.rows["M"], m.rows["L"]
    corner = m.named["mouth_l"]
    rim = up[:up.index(corner) + 1] + lo[:lo.index(corner)]
    cut_hole(m, rim)
    path, closed = rim_path(m, rim)
    require(not closed, "the mouth's rim (half) is not a path from the midline")
    lower = set(lo[:lo.index(corner)])
    ring = [m.add(CENTRE + 0.92 * (m.pos[v] - CENTRE)) for v in path]
    slit = 0.5 * (m.pos[m.named["upper_inner_c"]] + m.pos[m.named["lower_inner_c"]])
    apex = m.add(CENTRE + 0.84 * (slit - CENTRE), "mouth_back")
    extrude(m, path, ring, False)
    fan(m, ring, apex, False)
    return {"rim": path, "ring": ring, "apex": [apex],
            "ring_lower": [r for v, r in zip(path, ring) if v in lower],
            "ring_corner": [r for v, r in zip(path, ring) if v == corner]}


def ear_outline(alpha: float) -> Tuple[float, float, float]:
    """The ear seen from the side, as a function of the angle round its
    middle (0 = back, 90 = top): (back, up, stand-out from the skull).

    A tilted oval, narrower at the lobe, standing out most at the back and
    hardly at all at the front, where it joins the cheek."""
    half_w = 0.15 if math.sin(alpha) > 0 else 0.11
    u = half_w * math.cos(alpha)
    v = 0.28 * math.sin(alpha)
    tilt = math.radians(15.0)                 # the top leans back
    u, v = u * math.cos(tilt) + v * math.sin(tilt), -u * math.sin(tilt) + v * math.cos(tilt)
    out = 0.08 + 0.065 * math.cos(alpha) + 0.02 * math.sin(alpha)
    return u, v, out


def build_ear(m: HalfMesh) -> Dict[str, List[int]]:
    """The left ear: the ear base (a hole in the side of the skull) is
    extruded outward into a flattened ear: the outer edge, the rolled rim
    (helix), the hollow inside the rim (scapha) and the bowl (concha)."""
    a6, nb = m.rows["A6"], m.rows["N"]
    top = a6[a6.index(m.named["ear_t0"]):a6.index(m.named["ear_t3"]) + 1]
    bot = nb[nb.index(m.named["ear_b0"]):nb.index(m.named["ear_b3"]) + 1]
    rim = top + bot + [m.named["ear_m0"], m.named["ear_m1"]]
    cut_hole(m, rim)
    path, closed = rim_path(m, rim)
    require(closed and len(path) == 10, "the ear base's rim is not a loop of 10")
    pts = np.array([m.pos[i] for i in path])
    mid = pts.mean(axis=0)
    centre = mid + (0.0, 0.0, -0.06)          # the ear sits behind its base's middle
    floor = pts[:, 0].max() + 0.015           # inner parts stay clear of the skull
    # the outline's vertices are spread evenly round the ear, starting at the
    # front (alpha = 180 deg) and turning the way the rim turns
    angles = np.array([math.atan2(p[1] - mid[1], -(p[2] - mid[2])) for p in pts])
    front = int(np.argmax(pts[:, 2]))
    turn = np.sign(math.sin(angles[(front + 1) % 10] - angles[front]))
    outer, helix, scapha = [], [], []
    for k, p in enumerate(pts):
        alpha = math.pi + turn * 2.0 * math.pi * ((k - front) % 10) / 10.0
        u, v, out = ear_outline(alpha)
        q = np.array((p[0] + out, centre[1] + v, centre[2] - u))
        outer.append(m.add(q))
        r = centre + 0.84 * (q - centre)
        roll = 0.005 + 0.02 * (1.0 + math.cos(alpha)) / 2.0   # the helix rolls at the back
        helix.append(m.add((max(q[0] + roll, floor), r[1], r[2])))
        r = centre + 0.6 * (q - centre)
        scapha.append(m.add((max(q[0] - 0.05, floor), r[1], r[2])))
    # the bowl (concha) is deep, in front of the middle, near the ear canal
    bowl = m.add((floor + 0.005, centre[1] - 0.04, centre[2] + 0.05))
    extrude(m, path, outer, True)
    extrude(m, outer, helix, True)
    extrude(m, helix, scapha, True)
    fan(m, scapha, bowl, True)
    ys = [m.pos[o][1] for o in outer]
    zs = [m.pos[o][2] for o in outer]
    m.named["ear_top_l"] = outer[int(np.argmax(ys))]
    m.named["ear_lobe_l"] = outer[int(np.argmin(ys))]
    m.named["ear_tragus_l"] = outer[int(np.argmax(zs))]
    return {"rim": path, "outer": outer, "helix": helix, "scapha": scapha, "bowl": [bowl]}


def build_half() -> Tuple[HalfMesh, Dict[str, Dict[str, List[int]]]]:
    m = HalfMesh()
    crown = m.add(place_radial(np.array([0.0]), np.array([90.0]))[0], "crown", 0.0)
    build_rows(m, skin_rows())
    # the crown cap, the strips, the neck's bottom cap
    top = m.rows["A0"]
    for k in range(len(top) - 1):
        m.tri(crown, top[k], top[k + 1])
    for a, b in zip(ZIP_ORDER, ZIP_ORDER[1:]):
        zip_rows(m, m.rows[a], m.rows[b])
    bottom = m.rows["NB"]
    base = m.add((0.0, float(np.mean([m.pos[i][1] for i in bottom])), -0.13), "neck_base")
    for k in range(len(bottom) - 1):
        m.tri(base, bottom[k + 1], bottom[k])
    parts = {"eye": build_eye(m), "mouth": build_mouth(m), "ear": build_ear(m)}
    return m, parts


# ---------------------------------------------------------------------------
# The whole head: mirror, check
# ---------------------------------------------------------------------------

class Head:
    """The finished model: vertices, triangles, names, and the map from
    half-mesh vertices to (left index, right index)."""

    def __init__(self, m: HalfMesh, parts: Dict[str, Dict[str, List[int]]]):
        self.half = m
        self.parts = parts
        pos: List[np.ndarray] = []
        self.left: List[int] = []
        self.right: List[int] = []
        for p in m.pos:
            self.left.append(len(pos))
            pos.append(p)
            if p[0] > 0.0:
                q = p.copy()
                q[0] = -p[0]                   # exact mirror
                self.right.append(len(pos))
                pos.append(q)
            else:
                self.right.append(len(pos) - 1)
        self.v = np.array(pos)
        tl = [(self.left[a], self.left[b], self.left[c]) for a, b, c in m.tris]
        tr = [(self.right[a], self.right[c], self.right[b]) for a, b, c in m.tris]
        self.f = np.array(tl + tr, dtype=np.int64)

    def idx(self, name: str, side: str = "l") -> int:
        i = self.half.named[name]
        return self.left[i] if side == "l" else self.right[i]


def require(ok: bool, what: str) -> None:
    """A self-check: stop the generator (even under python -O) if it fails."""
    if not ok:
        raise SystemExit("gen_generic_head: self-check failed: " + what)


def triangle_normals(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    return np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])


def check_mesh(v: np.ndarray, f: np.ndarray) -> Dict[str, object]:
    """Assert the mesh is a closed, consistently oriented 2-manifold of genus
    0 with outward normals, no duplicate vertices and no degenerate
    triangles. Returns figures for the report."""
    nv, nf = len(v), len(f)
    require(f.min() >= 0 and f.max() < nv, "vertex index out of range")
    require(len(np.unique(f)) == nv, "unused vertices")
    # duplicates: also after rounding to the 6 decimals written out
    require(len(np.unique(np.round(v, 6), axis=0)) == nv, "duplicate vertex positions")
    d2 = ((v[:, None, :] - v[None, :, :]) ** 2).sum(-1) + np.eye(nv)
    min_dist = float(np.sqrt(d2.min()))
    require(min_dist > 1e-3, "vertices closer than 1e-3")
    area = 0.5 * np.linalg.norm(triangle_normals(v, f), axis=1)
    require(area.min() > 1e-6, "degenerate triangle")
    # every directed edge once, and its reverse once: closed and oriented
    directed = {}
    for t in f:
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            require((a, b) not in directed, "edge %d-%d used twice in one direction" % (a, b))
            directed[(a, b)] = True
    for a, b in directed:
        require((b, a) in directed, "open edge %d-%d" % (a, b))
    ne = len(directed) // 2
    euler = nv - ne + nf
    require(euler == 2, "Euler characteristic %d" % euler)
    # each vertex's triangles form one fan (no pinched vertices)
    around: Dict[int, Dict[int, int]] = {}
    for t in f:
        for k in range(3):
            around.setdefault(int(t[k]), {})[int(t[(k + 1) % 3])] = int(t[(k + 2) % 3])
    for c, link in around.items():
        start = next(iter(link))
        x, n = link[start], 1
        while x != start:
            x, n = link[x], n + 1
        require(n == len(link), "vertex %d is pinched" % c)
    # outward: positive volume (divergence theorem)
    vol = float(np.einsum("ij,ij->i", v[f[:, 0]], np.cross(v[f[:, 1]], v[f[:, 2]])).sum() / 6.0)
    require(vol > 0, "triangles face inward")
    return {"vertices": nv, "triangles": nf, "edges": ne, "euler": euler, "volume": vol,
            "min_area": float(area.min()), "min_vertex_distance": min_dist}


def check_mirror(head: Head) -> None:
    """The mesh maps onto itself under x -> -x (with reversed winding)."""
    v = head.v
    key = {tuple(np.round(p, 9)): i for i, p in enumerate(v)}
    mir = np.array([key[(round(-p[0], 9) + 0.0, round(p[1], 9), round(p[2], 9))] for p in v])
    require(np.all(v[mir][:, 0] == -v[:, 0]) and np.all(v[mir][:, 1:] == v[:, 1:]),
            "vertices are not mirror images")
    tris = {tuple(t) for t in head.f}
    for a, b, c in head.f:
        mirrored = {(mir[a], mir[c], mir[b]), (mir[c], mir[b], mir[a]), (mir[b], mir[a], mir[c])}
        require(bool(mirrored & tris), "mirror triangle missing")


def segment_hits(p0, p1, tri):
    """Does segment p0-p1 cross triangle tri (3x3)? Möller-Trumbore."""
    e1, e2 = tri[1] - tri[0], tri[2] - tri[0]
    d = p1 - p0
    h = np.cross(d, e2)
    a = e1 @ h
    if abs(a) < 1e-12:
        return False
    s = p0 - tri[0]
    u = (s @ h) / a
    q = np.cross(s, e1)
    w = (d @ q) / a
    t = (e2 @ q) / a
    return 1e-9 < t < 1 - 1e-9 and u > 1e-9 and w > 1e-9 and u + w < 1 - 1e-9


def count_self_intersections(v: np.ndarray, f: np.ndarray) -> int:
    """Edges of one triangle piercing another, not sharing a vertex."""
    lo = np.min(v[f], axis=1)
    hi = np.max(v[f], axis=1)
    edges = {tuple(sorted((int(t[a]), int(t[b])))) for t in f for a, b in ((0, 1), (1, 2), (2, 0))}
    hits = 0
    for a, b in edges:
        elo = np.minimum(v[a], v[b])
        ehi = np.maximum(v[a], v[b])
        cand = np.where(np.all(lo <= ehi, axis=1) & np.all(hi >= elo, axis=1))[0]
        for ti in cand:
            t = f[ti]
            if a in t or b in t:
                continue
            if segment_hits(v[a], v[b], v[t]):
                hits += 1
    return hits


def hidden_from_centre(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    """For each triangle: is its centroid hidden from CENTRE, i.e. does the
    segment from the centre to it cross another triangle first? (The
    spherical texture's rays, SPEC 5, should see every skin triangle.)"""
    a = v[f[:, 0]]
    e1 = v[f[:, 1]] - a
    e2 = v[f[:, 2]] - a
    s = CENTRE - a
    q = np.cross(s, e1)
    hidden = np.zeros(len(f), dtype=bool)
    for i, p in enumerate(v[f].mean(axis=1)):
        d = p - CENTRE
        h = np.cross(d, e2)
        det = np.einsum("ij,ij->i", e1, h)
        ok = np.abs(det) > 1e-12
        det = np.where(ok, det, 1.0)
        u = np.einsum("ij,ij->i", s, h) / det
        w = (q @ d) / det
        t = np.einsum("ij,ij->i", e2, q) / det
        hit = ok & (u >= 0) & (w >= 0) & (u + w <= 1) & (t > 1e-6) & (t < 1 - 1e-6)
        hit[i] = False
        hidden[i] = hit.any()
    return hidden


def star_shape_report(head: Head) -> Dict[str, object]:
    """How much of the surface the centre sees, per part of the head."""
    v, f = head.v, head.f
    area = 0.5 * np.linalg.norm(triangle_normals(v, f), axis=1)
    hidden = hidden_from_centre(v, f)
    part = np.full(len(v), "skin", dtype=object)
    for name, groups in head.parts.items():
        for key, ids in groups.items():
            if key == "rim":
                continue                   # the rim is skin
            for i in ids:
                part[head.left[i]] = part[head.right[i]] = name
    tri_part = [next((part[k] for k in t if part[k] != "skin"), "skin") for t in f]
    out: Dict[str, object] = {"hidden_area_share": float(area[hidden].sum() / area.sum())}
    for name in ("skin", "eye", "mouth", "ear"):
        sel = np.array([p == name for p in tri_part])
        out["hidden_tris_" + name] = "%d of %d" % (int((hidden & sel).sum()), int(sel.sum()))
    return out


# ---------------------------------------------------------------------------
# Animation definitions
# ---------------------------------------------------------------------------

# spec/au_table.csv of the reference design (Table 6.1): name, min, max, stationary
AU_TABLE = [
    ("AU1L", 50, 120, 100), ("AU1R", 50, 120, 100), ("AU2L", 70, 110, 100), ("AU2R", 70, 110, 100),
    ("AU3L", 80, 110, 100), ("AU3R", 80, 110, 100), ("AU4L", 50, 110, 100), ("AU4R", 50, 110, 100),
    ("AU9L", 70, 110, 100), ("AU9R", 70, 110, 100), ("AU10C", 50, 100, 100),
    ("AU10L", 70, 100, 100),
    ("AU10R", 70, 100, 100), ("AU12L", 60, 150, 100), ("AU12R", 60, 150, 100),
    ("AU16L", 70, 120, 100), ("AU16R", 70, 120, 100), ("AU17C", 100, 130, 100),
    ("AU18L", 70, 150, 100), ("AU18R", 70, 150, 100), ("AU20", 50, 150, 100),
    ("AU25", 100, 200, 100), ("AU26", 0, 100, 0), ("AU27L", 90, 130, 100), ("AU27R", 90, 130, 100),
    ("AU45L", 20, 100, 100), ("AU45R", 20, 100, 100),
]

# spec/fep_table.csv (Appendix B), copied as it is: four values lie outside
# their AU's range (joy AU3L/AU3R 120, joy AU10C 110, surprise AU1L 40); the
# packer clamps them with a warning (docs/model-format.md).
FEP_TABLE = {
    "sadness": [("AU1L", 120), ("AU1R", 120), ("AU2L", 110), ("AU2R", 110), ("AU3L", 110),
                ("AU3R", 110), ("AU4L", 70), ("AU4R", 70), ("AU12L", 140), ("AU12R", 140),
                ("AU16L", 110), ("AU16R", 110), ("AU18L", 85), ("AU18R", 85)],
    "anger": [("AU1L", 120), ("AU1R", 120), ("AU2L", 70), ("AU2R", 70), ("AU3L", 80), ("AU3R", 80),
              ("AU4L", 70), ("AU4R", 70), ("AU9L", 70), ("AU9R", 70), ("AU12L", 130),
              ("AU12R", 130),
              ("AU16L", 110), ("AU16R", 110), ("AU18L", 85), ("AU18R", 85)],
    "joy": [("AU1L", 90), ("AU1R", 90), ("AU2L", 90), ("AU2R", 90), ("AU3L", 120), ("AU3R", 120),
            ("AU4L", 105), ("AU4R", 105), ("AU10C", 110), ("AU12L", 70), ("AU12R", 70),
            ("AU18L", 110), ("AU18R", 110), ("AU26", 30)],
    "fear": [("AU1L", 90), ("AU1R", 90), ("AU2L", 110), ("AU2R", 110), ("AU3L", 110), ("AU3R", 110),
             ("AU4L", 110), ("AU4R", 80), ("AU9L", 80), ("AU9R", 110), ("AU12L", 140),
             ("AU12R", 140),
             ("AU16L", 120), ("AU16R", 120), ("AU18L", 80), ("AU18R", 80), ("AU26", 50)],
    "disgust": [("AU1L", 110), ("AU1R", 110), ("AU9L", 80), ("AU10C", 90), ("AU10L", 80),
                ("AU18L", 80)],
    "surprise": [("AU1L", 40), ("AU1R", 60), ("AU2L", 90), ("AU2R", 90), ("AU3L", 105),
                 ("AU3R", 105), ("AU18L", 150), ("AU18R", 150), ("AU26", 60)],
}

# Attach (static end) and effect vertex of each AU, by vertex name. Paired
# AUs name the left vertex; the R instance uses its mirror. No two AUs share
# an effect vertex, so absolute placement by eq 6.3-6.5 never conflicts.
# Why each one is where it is: docs/generic-head.md.
AU_VERTICES = {
    "AU1": ("au1_att", "brow_inner_l"),     # forehead above -> inner brow; < 100 % raises
    "AU2": ("au2_att", "brow_outer_l"),     # forehead above -> outer brow; < 100 % raises
    "AU3": ("au3_att", "brow_mid_l"),       # lid crease below -> mid brow; < 100 % lowers
    "AU4": ("au4_att", "au4_eff"),          # nose root -> brow; < 100 % lowers and draws in
    "AU9": ("au9_att", "au9_eff"),          # nose side -> nose wing; < 100 % lifts the wing
    "AU10C": ("subnasale", "lip_top"),      # nose base -> upper lip; < 100 % raises it
    "AU10": ("au10l_att", "au10l_eff"),     # nose wing base -> upper lip side
    "AU12": ("au12_att", "mouth_l"),        # cheek, on the line to the cheekbone -> mouth corner;
                                            # < 100 % smiles (up and out)
    "AU16": ("au16_att", "au16_eff"),       # chin -> lower lip; < 100 % depresses it
    "AU17C": ("chin", "chin_boss"),         # chin bottom -> chin boss; > 100 % raises it
    "AU18": ("upper_inner_c", "au18_eff"),  # mouth middle -> lip near the corner; < 100 % narrows
    "AU20": ("au20_att", "au20_eff"),       # along the lower lip's left half; > 100 % stretches
    "AU25": ("philtrum", "lower_inner_c"),  # upper lip -> lower lip's edge; > 100 % parts the lips
    "AU26": ("subnasale", "chin"),          # drives the jaw rotation (not moved as a vector)
    "AU27": ("au10l_att", "au27_eff"),      # nose wing base -> lower lip side; > 100 % opens
    "AU45": ("au45_att", "eye_top_l"),      # below the lower lid -> upper lid; 20 % closes
}

JAW_MAX_DEG = 22.0
FEATURE_POINTS = ["eye_outer", "eye_inner", "eye_top", "eye_bottom", "brow_inner", "brow_mid",
                  "brow_outer", "nose_tip", "nose_bridge", "nostril", "mouth", "lip_top",
                  "lip_bottom", "chin", "ear_top", "ear_lobe", "ear_tragus", "crown", "jaw"]
PAIRED_FP = {"eye_outer", "eye_inner", "eye_top", "eye_bottom", "brow_inner", "brow_mid",
             "brow_outer", "nostril", "mouth", "ear_top", "ear_lobe", "ear_tragus", "jaw"}


def au_records(head: Head) -> List[Tuple[str, int, int, int, int, int]]:
    out = []
    for name, lo, hi, stat in AU_TABLE:
        side = name[-1]
        key = name if name in AU_VERTICES else name[:-1]
        att, eff = AU_VERTICES[key]
        s = "r" if side == "R" else "l"
        out.append((name, head.idx(att, s), head.idx(eff, s), lo, hi, stat))
    return out


def feature_points(head: Head) -> List[Tuple[str, int]]:
    out = []
    for base in FEATURE_POINTS:
        if base in PAIRED_FP:
            out.append((base + "_l", head.idx(base + "_l", "l")))
        else:
            out.append((base, head.idx(base)))
    for base in FEATURE_POINTS:
        if base in PAIRED_FP:
            out.append((base + "_r", head.idx(base + "_l", "r")))
    return out


def jaw_pivot(head: Head) -> np.ndarray:
    """The temporomandibular joint: just in front of the ear's tragus and a
    little below it, on the midline (the axis is +x, so x does not matter)."""
    t = head.half.pos[head.half.named["ear_tragus_l"]]
    return _v(0.0, t[1] - 0.06, t[2] + 0.08)


def jaw_weights(head: Head) -> List[Tuple[int, float]]:
    """Weights of the vertices that turn with the jaw: 1 for the lower lip,
    chin and jaw line in front, tapering with the azimuth toward the cheeks
    and the ear (0.2 at the jaw angle), 0.5 at the mouth corners, and a
    weaker share for the cheek row at mouth level so the skin stretches."""
    m = head.half

    def taper(i: int) -> float:
        s = m.s[i]
        if s <= 30.0:
            return 1.0
        if s <= 95.0:
            return 1.0 - 0.8 * (s - 30.0) / 65.0
        return max(0.0, 0.2 - 0.2 * (s - 95.0) / 20.0)

    w: Dict[int, float] = {}
    rows = (("L", 1.0), ("L18", 1.0), ("L19", 1.0), ("L20", 1.0), ("J", 1.0), ("U", 0.9))
    for row, share in rows:
        for i in m.rows[row]:
            w.setdefault(i, share * taper(i))
    m_row = m.rows["M"]
    for i in m_row[m_row.index(m.named["M_t0"]):]:
        w[i] = 0.45 * taper(i)                       # the cheek row at mouth level
    w[m.named["mouth_l"]] = 0.5
    mouth = head.parts["mouth"]
    for i in mouth["ring_lower"]:
        w[i] = 1.0
    for i in mouth["ring_corner"] + mouth["apex"]:
        w[i] = 0.5
    out = []
    for i, x in sorted(w.items()):
        x = round(x, 3)
        if x <= 0.0:
            continue
        out.append((head.left[i], x))
        if head.right[i] != head.left[i]:
            out.append((head.right[i], x))
    return sorted(out)


def mouth_shades(head: Head) -> List[Tuple[int, float]]:
    """The inside of the mouth is in shadow: one spherical texture cannot
    tell the pocket from the lips in front of it (SPEC 5), so the pocket's
    vertices scale their lighting down instead, darker at the back."""
    mouth = head.parts["mouth"]
    out = []
    for ids, shade in ((mouth["ring"], 0.3), (mouth["apex"], 0.12)):
        for i in ids:
            out.append((head.left[i], shade))
            if head.right[i] != head.left[i]:
                out.append((head.right[i], shade))
    return sorted(out)


# ---------------------------------------------------------------------------
# Output
# ---------------------------------------------------------------------------

def fmt(x: float) -> str:
    s = "%.6f" % x
    return "0.000000" if s == "-0.000000" else s


def write_mbt(head: Head, path: str) -> None:
    v, f = head.v, head.f
    lines = ["mbc-model-source 1",
             "# generic_head: the mbc project's own generic head model.",
             "# GENERATED by models/gen_generic_head.py - do not edit by hand; change the",
             "# generator and run: python3 models/gen_generic_head.py",
             "# Units: about 2 from chin to crown; +y up, +z out of the face, +x the head's left.",
             "# %d vertices, %d triangles (closed, genus 0: F = 2V - 4). A vertex with x > 0"
             % (len(v), len(f)),
             "# is followed by its mirror image (x -> -x); midline vertices have x = 0.",
             "# See docs/generic-head.md.",
             "name generic_head",
             "centre " + " ".join(fmt(c) for c in CENTRE)]
    lines += ["v " + " ".join(fmt(c) for c in p) for p in v]
    lines += ["f %d %d %d" % tuple(t) for t in f]
    lines.append("# AUs: name attach effect min max stationary (spec/au_table.csv)")
    # The eyelids close along their whole width only if the blink spreads
    # over 4 rings of neighbours (the packer's default of 2 leaves a slit).
    lines += ["au %s %d %d %d %d %d" % r + (" rings=4" if r[0].startswith("AU45") else "")
              for r in au_records(head)]
    piv = jaw_pivot(head)
    lines.append("# jaw: AU26 = 100 % turns the jv vertices by weight * max_deg about +x")
    lines.append("jaw %s %s %s 1.000000 0.000000 0.000000 %s"
                 % (fmt(piv[0]), fmt(piv[1]), fmt(piv[2]), fmt(JAW_MAX_DEG)))
    lines += ["jv %d %s" % (i, fmt(w)) for i, w in jaw_weights(head)]
    lines.append("# FEPs: spec/fep_table.csv as it is; the packer clamps the four out-of-range")
    lines.append("# values (joy AU3L/AU3R 120, joy AU10C 110, surprise AU1L 40) with a warning.")
    for name, entries in FEP_TABLE.items():
        lines += ["fep %s %s %d" % (name, au, pct) for au, pct in entries]
    lines += ["fp %s %d" % fp for fp in feature_points(head)]
    lines.append("# the mouth pocket's walls and back in shadow (the texture shows lips there)")
    lines += ["shade %d %s" % (i, fmt(s)) for i, s in mouth_shades(head)]
    text = "\n".join(lines) + "\n"
    with open(path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(text)


def check_tables(spec_dir: str) -> None:
    """Compare the embedded tables with spec/au_table.csv and fep_table.csv."""
    def rows(name):
        with open(os.path.join(spec_dir, name), encoding="utf-8") as fh:
            body = [l for l in fh if l.strip() and not l.startswith("#")]
        return list(csv.reader(body))[1:]
    au = [(r[0], int(r[1]), int(r[2]), int(r[3])) for r in rows("au_table.csv")]
    require(au == [tuple(x) for x in AU_TABLE], "AU table differs from au_table.csv")
    fep: Dict[str, List[Tuple[str, int]]] = {}
    for e, a, p in rows("fep_table.csv"):
        fep.setdefault(e, []).append((a, int(p)))
    require(fep == FEP_TABLE, "FEP table differs from fep_table.csv")


def check_animation(head: Head) -> None:
    """AU names/ranges, distinct effect vertices, L/R AUs on mirror vertices,
    FEPs naming known AUs, AU45 at 20 % landing on the lower lid."""
    recs = {r[0]: r for r in au_records(head)}
    require(len(recs) == 27, "not 27 AUs")
    effects = [r[2] for r in recs.values()]
    require(len(set(effects)) == len(effects), "two AUs share an effect vertex")
    v = head.v
    for name, r in recs.items():
        require(r[1] != r[2] and np.linalg.norm(v[r[1]] - v[r[2]]) > 1e-3,
                name + ": attach and effect at the same place")
        if name.endswith("L") and name[:-1] + "R" in recs:
            q = recs[name[:-1] + "R"]
            for a, b in ((r[1], q[1]), (r[2], q[2])):
                require(v[a][0] == -v[b][0] and np.all(v[a][1:] == v[b][1:]),
                        name + ": L and R are not mirror vertices")
            require(v[r[2]][0] > 0, name + " is not on the head's left")
    for entries in FEP_TABLE.values():
        require(all(a in recs for a, _ in entries), "a FEP names an unknown AU")
    _, att, eff = recs["AU45L"][:3]
    closed = v[att] + 0.20 * (v[eff] - v[att])
    require(np.linalg.norm(closed - v[head.idx("eye_bottom_l")]) < 2e-6,
            "AU45 at 20 % does not reach the lower lid")


def build_head() -> Head:
    m, parts = build_half()
    head = Head(m, parts)
    head.v = np.round(head.v, 6)           # check exactly what is written
    return head


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=os.path.join(HERE, "generic_head.mbt"), help="output .mbt")
    ap.add_argument("--tables", metavar="DIR",
                    help="also compare the embedded AU/FEP tables with DIR/au_table.csv "
                         "and DIR/fep_table.csv")
    ap.add_argument("--intersections", action="store_true",
                    help="also prove that no edge pierces a triangle")
    args = ap.parse_args(argv)
    head = build_head()
    report = check_mesh(head.v, head.f)
    check_mirror(head)
    check_animation(head)
    if args.tables:
        check_tables(args.tables)
    report.update(star_shape_report(head))
    if args.intersections:
        report["self_intersections"] = count_self_intersections(head.v, head.f)
        require(report["self_intersections"] == 0, "the surface intersects itself")
    write_mbt(head, args.out)
    for k, x in report.items():
        print("%-24s %s" % (k, ("%.6g" % x) if isinstance(x, float) else x))
    print("wrote", args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
