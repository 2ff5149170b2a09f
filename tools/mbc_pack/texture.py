"""Procedural spherical texture for a head model (SPEC 5), until the encoder
extracts a real one from video: the face is painted from the model's geometry
and its named feature points.

Texture convention (the renderer uses exactly this)
---------------------------------------------------
A W x H map is indexed by the spherical angles of a direction from the model
centre (the `centre` record):

    ER(gamma, beta) = (cos g sin b, sin g, cos g cos b)          (SPEC 5)
    u = (beta + pi) / (2 pi) * W      column; beta = 0 (the face, +z) is u = W/2
    v = (pi/2 - gamma) / pi * H       row; v = 0 is the top (gamma = +pi/2, the crown)

Texel (i, j) (column i, row j) covers u in [i, i+1), v in [j, j+1); its
centre is at (i + 0.5, j + 0.5). Model coordinates: +y up, +z out of the
face, +x the head's own left, so the head's left side (beta = +pi/2) is at
u = 3W/4 and its right side at u = W/4; the back of the head is at the left
and right edges (u wraps around).

Painting: each texel is supersampled (2 x 2 rays by default); each ray from
the centre is intersected with the mesh (eq 5.1) and the *outermost* hit is
coloured, i.e. the surface a camera sees from outside, which is what texture
extraction fills in. (The nearest hit would paint the skin behind an ear, the
back of an eyeball or the mouth pocket instead of what is in front of it.)
Colours come from soft regions placed with the feature points' 3D positions.

Run:  python -m mbc_pack.texture MODEL.mbt -o head_tex.png --size 256x128
      [--ppm] [--preview front.png]
"""
from __future__ import annotations

import argparse
import os
import sys
from typing import List, Optional, Tuple

import numpy as np

from .model import Model, ModelError
from .readers import read_model

# ---------------------------------------------------------------------------
# The convention
# ---------------------------------------------------------------------------


def direction_of_uv(u: np.ndarray, v: np.ndarray, w: int, h: int) -> np.ndarray:
    """Unit direction ER(gamma, beta) of continuous map coordinates (u, v)."""
    beta = np.asarray(u, np.float64) / w * 2.0 * np.pi - np.pi
    gamma = np.pi / 2.0 - np.asarray(v, np.float64) / h * np.pi
    cg = np.cos(gamma)
    return np.stack([cg * np.sin(beta), np.sin(gamma), cg * np.cos(beta)], axis=-1)


def uv_of_direction(d: np.ndarray, w: int, h: int) -> Tuple[np.ndarray, np.ndarray]:
    """Continuous map coordinates (u, v) of directions d (..., 3), any length."""
    d = np.asarray(d, np.float64)
    beta = np.arctan2(d[..., 0], d[..., 2])
    gamma = np.arctan2(d[..., 1], np.hypot(d[..., 0], d[..., 2]))
    return (beta + np.pi) / (2.0 * np.pi) * w, (np.pi / 2.0 - gamma) / np.pi * h


def texel_of_point(model: Model, p, w: int, h: int) -> Tuple[int, int]:
    """(column, row) of the texel that covers model point p."""
    u, v = uv_of_direction(np.asarray(p, np.float64) - _centre(model), w, h)
    return int(np.floor(u)) % w, min(max(int(np.floor(v)), 0), h - 1)


def _centre(model: Model) -> np.ndarray:
    if model.centre is not None:
        return np.asarray(model.centre, np.float64)
    return model.vertices.mean(axis=0)      # no centre record: the vertex mean


# ---------------------------------------------------------------------------
# Ray casting (eq 5.1), vectorised over (triangle, ray) pairs
# ---------------------------------------------------------------------------


def _pairs(j0: np.ndarray, nj: np.ndarray, k0: np.ndarray, nk: np.ndarray,
           wrap: int, chunk: int = 1 << 20):
    """Yield (triangle, column, row) index arrays for every cell of each
    triangle's box [j0, j0+nj) x [k0, k0+nk), columns taken modulo `wrap`,
    in chunks of about `chunk` pairs so memory stays bounded."""
    count = nj * nk
    ends = np.cumsum(count)
    start = 0
    while start < len(count):
        stop = int(np.searchsorted(ends, ends[start] - count[start] + chunk, side="right"))
        stop = max(stop, start + 1)
        c = count[start:stop]
        tri = np.repeat(np.arange(start, stop), c)
        first = np.repeat(np.cumsum(c) - c, c)
        idx = np.arange(int(c.sum())) - first
        col = (j0[tri] + idx % nj[tri]) % wrap
        row = k0[tri] + idx // nj[tri]
        yield tri, col, row
        start = stop


def _angular_boxes(tv: np.ndarray, ws: int, hs: int):
    """Per-triangle box of ray-grid cells that can see the triangle. tv holds
    the triangles' vertices relative to the centre, (T, 3, 3)."""
    # Edges seen from the centre are great-circle arcs that bulge past their
    # end points, so the box is taken over points along the edges as well.
    s = np.linspace(0.0, 1.0, 4, endpoint=False)
    pts = np.concatenate([tv[:, i, None] + s[:, None] * (tv[:, (i + 1) % 3, None] - tv[:, i, None])
                          for i in range(3)] + [tv.mean(axis=1, keepdims=True)], axis=1)
    beta = np.sort(np.arctan2(pts[..., 0], pts[..., 2]), axis=1)
    gamma = np.arctan2(pts[..., 1], np.hypot(pts[..., 0], pts[..., 2]))
    # beta interval: the complement of the largest gap, so the seam at beta =
    # +-pi needs no special case.
    ext = np.concatenate([beta, beta[:, :1] + 2 * np.pi], axis=1)
    gaps = np.diff(ext, axis=1)
    g = np.argmax(gaps, axis=1)
    lo = ext[np.arange(len(ext)), (g + 1) % beta.shape[1]]
    span = 2 * np.pi - gaps[np.arange(len(gaps)), g]
    j0 = np.floor((lo + np.pi) / (2 * np.pi) * ws - 0.5).astype(np.int64) - 1
    j1 = np.ceil((lo + span + np.pi) / (2 * np.pi) * ws - 0.5).astype(np.int64) + 1
    k0 = np.floor((np.pi / 2 - gamma.max(axis=1)) / np.pi * hs - 0.5).astype(np.int64) - 1
    k1 = np.ceil((np.pi / 2 - gamma.min(axis=1)) / np.pi * hs - 0.5).astype(np.int64) + 1
    # a triangle around a pole is seen by every column down to its rim
    for pole, sign in ((0, 1.0), (1, -1.0)):
        hit = _ray_tri(np.zeros(3), np.array([0.0, sign, 0.0]), tv[:, 0], tv[:, 1], tv[:, 2])[0]
        around = np.isfinite(hit)
        j0[around], j1[around] = 0, ws - 1
        if pole == 0:
            k0[around] = 0
        else:
            k1[around] = hs - 1
    j1 = np.minimum(j1, j0 + ws - 1)
    k0, k1 = np.clip(k0, 0, hs - 1), np.clip(k1, 0, hs - 1)
    return j0 % ws, j1 - j0 + 1, k0, k1 - k0 + 1


def _ray_tri(o, d, a, b, c, eps: float = 1e-9):
    """Moller-Trumbore: distance t along d (nan when missed) and the
    barycentrics (bu, bv) of hit point a + bu (b - a) + bv (c - a)."""
    e1, e2 = b - a, c - a
    pv = np.cross(d, e2)
    det = np.einsum("...i,...i", e1, pv)
    ok = np.abs(det) > 1e-15
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    tv = o - a
    bu = np.einsum("...i,...i", tv, pv) * inv
    qv = np.cross(tv, e1)
    bv = np.einsum("...i,...i", d, qv) * inv
    t = np.einsum("...i,...i", e2, qv) * inv
    # the small tolerance closes cracks along shared edges
    inside = ok & (bu >= -eps) & (bv >= -eps) & (bu + bv <= 1 + eps) & (t > 1e-9)
    return np.where(inside, t, np.nan), bu, bv


def cast(model: Model, ws: int, hs: int):
    """Outermost hit of the ray through the centre of every cell of a ws x hs
    grid (the map's convention). Returns (points (hs, ws, 3), triangle index
    (hs, ws), -1 where nothing was hit; the point is then nan)."""
    c = _centre(model)
    tv = model.vertices[model.triangles] - c
    j0, nj, k0, nk = _angular_boxes(tv, ws, hs)
    best_t = np.full(hs * ws, -np.inf)
    best_tri = np.full(hs * ws, -1, np.int64)
    for tri, col, row in _pairs(j0, nj, k0, nk, ws):
        d = direction_of_uv(col + 0.5, row + 0.5, ws, hs)
        t = _ray_tri(np.zeros(3), d, tv[tri, 0], tv[tri, 1], tv[tri, 2])[0]
        hit = np.isfinite(t)
        cell, t, tri = row[hit] * ws + col[hit], t[hit], tri[hit]
        # keep the farthest hit per cell; ties go to the lower triangle index
        order = np.lexsort((tri, -t, cell))
        cell, t, tri = cell[order], t[order], tri[order]
        first = np.r_[True, cell[1:] != cell[:-1]]
        cell, t, tri = cell[first], t[first], tri[first]
        better = t > best_t[cell]
        best_t[cell[better]], best_tri[cell[better]] = t[better], tri[better]
    dirs = direction_of_uv(*np.meshgrid(np.arange(ws) + 0.5, np.arange(hs) + 0.5), ws, hs)
    pts = c + dirs * np.where(best_tri >= 0, best_t, np.nan).reshape(hs, ws, 1)
    return pts, best_tri.reshape(hs, ws)


# ---------------------------------------------------------------------------
# Painting
# ---------------------------------------------------------------------------

def _rgb(*c: float) -> np.ndarray:
    return np.array(c, np.float64) / 255.0


SKIN = _rgb(226, 178, 148)
SKIN_RED = _rgb(222, 140, 125)      # cheeks, ears, nose tip tint
SKIN_SHADOW = _rgb(170, 120, 98)    # under the jaw, the neck
HAIR = _rgb(62, 42, 30)
BROW = _rgb(52, 36, 28)
SCLERA = _rgb(238, 232, 226)
IRIS = _rgb(92, 64, 40)
IRIS_RIM = _rgb(40, 28, 22)
PUPIL = _rgb(12, 10, 10)
LID = _rgb(60, 36, 30)
LIP_TOP = _rgb(178, 84, 86)
LIP_BOTTOM = _rgb(192, 96, 96)
MOUTH_LINE = _rgb(100, 42, 42)
MOUTH_INSIDE = _rgb(70, 24, 28)
NOSTRIL = _rgb(92, 50, 44)
EAR_INNER = _rgb(160, 98, 84)


def _smooth(x: np.ndarray, width: float) -> np.ndarray:
    """0 -> 1 as x goes from -width/2 to +width/2 (smoothstep): soft edges."""
    s = np.clip(x / width + 0.5, 0.0, 1.0)
    return s * s * (3 - 2 * s)


def _mix(col: np.ndarray, paint: np.ndarray, alpha: np.ndarray) -> None:
    col += (paint - col) * alpha[..., None]


def _unit(a: np.ndarray) -> np.ndarray:
    return a / np.linalg.norm(a)


def _curve(p0, p1, p2, n: int = 48) -> np.ndarray:
    """Quadratic through p0, p1, p2 (at 0, 1/2, 1), sampled at n points."""
    s = np.linspace(0.0, 1.0, n)[:, None]
    return (p0 * (1 - s) * (1 - 2 * s) + p1 * 4 * s * (1 - s) + p2 * s * (2 * s - 1))


def _dist_to_polyline(p: np.ndarray, line: np.ndarray):
    """Distance from each point to a polyline and the arc-length fraction
    (0..1) of the nearest point on it."""
    a, b = line[:-1], line[1:]
    ab = b - a
    t = np.clip(np.einsum("nsi,si->ns", p[:, None] - a, ab) / np.einsum("si,si->s", ab, ab), 0, 1)
    q = a + t[..., None] * ab
    d = np.linalg.norm(p[:, None] - q, axis=-1)
    k = np.argmin(d, axis=1)
    seg = np.linalg.norm(ab, axis=1)
    cum = np.r_[0.0, np.cumsum(seg)]
    frac = (cum[k] + t[np.arange(len(p)), k] * seg[k]) / cum[-1]
    return d[np.arange(len(p)), k], frac


class _Frame:
    """A local frame on the face: origin, e1 (along a feature, e.g. corner to
    corner), e2 (up, orthogonalised) and n (out of the face)."""

    def __init__(self, origin, along, up):
        self.o = np.asarray(origin, np.float64)
        self.e1 = _unit(along)
        self.e2 = _unit(up - (up @ self.e1) * self.e1)
        self.n = np.cross(self.e1, self.e2)

    def local(self, p: np.ndarray):
        q = p - self.o
        return q @ self.e1, q @ self.e2, q @ self.n


class Painter:
    """Colours surface points from the feature points. Regions whose feature
    points the model lacks are skipped, so foreign models still get skin."""

    def __init__(self, model: Model):
        self.centre = _centre(model)
        self.fp = {k: model.vertices[i] for k, i in model.feature_points.items()}
        # lengths below are for a head 2 units from chin to crown
        if self.has("chin", "crown"):
            self.scale = float(np.linalg.norm(self.fp["crown"] - self.fp["chin"])) / 2.0
        else:
            self.scale = float(np.ptp(model.vertices[:, 1])) / 2.5   # the head and some neck
        self.soft = 0.008 * self.scale               # width of a soft edge

    def has(self, *names: str) -> bool:
        return all(n in self.fp for n in names)

    def __call__(self, p: np.ndarray, normal: np.ndarray) -> np.ndarray:
        col = np.tile(SKIN, (len(p), 1))
        self.skin(p, normal, col)
        self.hair(p, col)
        for s in "lr":
            self._near(p, col, self.ear, s)
            self._near(p, col, self.nostril, s)
            self._near(p, col, self.brow, s)
            self._near(p, col, self.eye, s)
        self._near(p, col, self.lips, "")
        return col

    def _near(self, p, col, region, side):
        """Run a small region only on the points within its reach (speed)."""
        reach = region(None, None, side)
        if reach is None:
            return
        centre, radius = reach
        idx = np.nonzero(np.sum((p - centre) ** 2, axis=1) < radius * radius)[0]
        sub = col[idx]
        region(p[idx], sub, side)
        col[idx] = sub

    def _get(self, names):
        return [self.fp[n] for n in names] if self.has(*names) else None

    # -- skin: gentle tint variation, a darker jaw underside and neck ---------
    def skin(self, p, normal, col):
        for s in "lr":
            f = self._get([f"eye_outer_{s}", f"eye_inner_{s}", f"mouth_{s}"])
            if f:
                o, i, m = f
                cheek = 0.5 * (o + i) / 2 + 0.5 * m + 0.35 * (o - i)
                r = np.linalg.norm(p - cheek, axis=1) / (1.2 * np.linalg.norm(o - i))
                _mix(col, SKIN_RED, 0.3 * np.exp(-r * r))
        if self.has("nose_tip"):
            r = np.linalg.norm(p - self.fp["nose_tip"], axis=1) / (0.08 * self.scale)
            _mix(col, SKIN_RED, 0.2 * np.exp(-r * r))
        if self.has("chin", "mouth_l"):
            # below the mouth, surfaces that face down (under the jaw) are darker,
            # and the neck a little darker the lower it is
            below = _smooth(self.fp["mouth_l"][1] - p[:, 1], 0.2 * self.scale)
            down = np.clip(-normal[:, 1], 0.0, 1.0) ** 1.5
            low = _smooth(self.fp["chin"][1] - p[:, 1], 0.4 * self.scale)
            _mix(col, SKIN_SHADOW, np.clip(0.55 * down * below + 0.2 * low, 0.0, 0.7))

    # -- hair: a hairline that follows the azimuth round the head -------------
    def hair(self, p, col):
        f = self._get(["brow_mid_l", "brow_outer_l", "nostril_l", "ear_top_l", "ear_tragus_l",
                       "ear_lobe_l"])
        if not f:
            return
        brow, brow_out, nostril, ear_top, tragus, lobe = f
        c, sc = self.centre, self.scale
        third = brow[1] - nostril[1]                  # one third of the face
        az = lambda q: np.abs(np.degrees(np.arctan2(q[..., 0] - c[0], q[..., 2] - c[2])))
        a_ear, a_tragus = az(ear_top), az(tragus)
        # (azimuth in degrees from the face, hairline height) round to the nape
        knots = np.array([
            (0.0, brow[1] + 0.9 * third),
            (30.0, brow[1] + 0.82 * third),
            (50.0, brow[1] + 0.6 * third),
            (a_tragus - 22.0, brow_out[1] + 0.3 * third),    # temple
            (a_tragus - 14.0, tragus[1] + 0.04 * sc),         # sideburn, down to
            (a_tragus - 3.0, tragus[1] + 0.04 * sc),          # the tragus
            (a_tragus + 4.0, ear_top[1] + 0.06 * sc),         # over the ear
            (a_ear + 25.0, ear_top[1] + 0.02 * sc),
            (a_ear + 50.0, lobe[1]),
            (180.0, lobe[1] - 0.10 * sc),                     # nape
        ])
        a = az(p)
        # averaging over a few degrees rounds the corners between the knots
        line = np.mean([np.interp(a + k, knots[:, 0], knots[:, 1]) for k in (-2, -1, 0, 1, 2)], axis=0)
        # an uneven edge reads as hair, a straight one as a cap
        rad = np.radians(a)
        line += sc * (0.006 * np.sin(rad * 37.0) + 0.004 * np.sin(rad * 89.0 + 1.0))
        alpha = _smooth(p[:, 1] - line, 0.05 * sc)
        # faint strands running down from the crown
        strand = (np.sin(rad * 140.0 + 3.0 * p[:, 1] / sc) + 0.6 * np.sin(rad * 317.0)) / 1.6
        _mix(col, HAIR * (1.0 + 0.1 * strand[:, None]), alpha)

    # -- eyebrows: dark tapering arcs through inner, mid and outer points ----
    def brow(self, p, col, s):
        f = self._get([f"brow_inner_{s}", f"brow_mid_{s}", f"brow_outer_{s}"])
        if not f:
            return None
        if p is None:
            return f[1], np.linalg.norm(f[2] - f[0]) + 0.05 * self.scale
        d, frac = _dist_to_polyline(p, _curve(*f))
        half = self.scale * (0.036 - 0.02 * frac ** 1.5)       # thick inner end
        _mix(col, BROW, 0.92 * _smooth(half - d, 1.4 * self.soft))

    # -- eyes: almond of sclera between the corners, iris, pupil, lid lines ---
    def eye(self, p, col, s):
        f = self._get([f"eye_outer_{s}", f"eye_inner_{s}", f"eye_top_{s}", f"eye_bottom_{s}"])
        if not f:
            return None
        o, i, t, b = f
        a = np.linalg.norm(o - i) / 2
        if p is None:
            return (o + i) / 2, 1.6 * a
        fr = _Frame((o + i) / 2, o - i, t - b)
        x, y, z = fr.local(p)
        near = np.abs(z) < a                   # only this side of the head
        (xt,), (yt,), _ = fr.local(t[None])
        (xb,), (yb,), _ = fr.local(b[None])
        up, lo = self._arch(x, a, xt, yt), self._arch(x, a, xb, yb)
        opening = _smooth(np.minimum(np.minimum(up - y, y - lo), 0.5 * (a - np.abs(x))),
                          self.soft) * near
        # iris centred between eye_top and eye_bottom, clipped by the lids
        r = np.hypot(x - (xt + xb) / 2, y - (yt + yb) / 2)
        ri = 0.42 * a
        eye = np.tile(SCLERA, (len(p), 1))
        _mix(eye, _rgb(222, 168, 158), _smooth(np.abs(x) - 0.8 * a, 0.3 * a))   # pink corners
        iris = IRIS + (IRIS_RIM - IRIS) * _smooth(r - 0.8 * ri, 0.3 * ri)[:, None]
        _mix(eye, iris, _smooth(ri - r, 0.6 * self.soft))
        _mix(eye, PUPIL, _smooth(0.42 * ri - r, 0.6 * self.soft))
        _mix(col, eye, opening)
        # dark upper lid line, thicker towards the outer corner (lashes); a faint lower one
        out = np.clip(x / a, 0, 1)                    # e1 points to the outer corner
        span = (np.abs(x) < 1.05 * a) & near
        w_up = (0.009 + 0.008 * out) * self.scale
        _mix(col, LID, 0.95 * _smooth(w_up - np.abs(y - up), 0.6 * self.soft) * span)
        _mix(col, LID, 0.4 * _smooth(0.005 * self.scale - np.abs(y - lo), 0.6 * self.soft) * span)
        # lid crease: a soft shadow arc above the upper lid
        crease = np.exp(-((y - up - 0.55 * yt) / (0.02 * self.scale)) ** 2)
        _mix(col, SKIN_SHADOW, 0.3 * crease * (np.abs(x) < 0.95 * a) * near)

    @staticmethod
    def _arch(x, a, xt, yt):
        """Height of a lid margin at x: zero at the corners x = +-a, yt at xt."""
        half = np.where(x < xt, xt + a, a - xt)
        return yt * np.clip(1 - ((x - xt) / half) ** 2, 0, 1) ** 0.8

    # -- lips: upper lip with a Cupid's bow, fuller lower lip, mouth line ------
    def lips(self, p, col, _side):
        f = self._get(["mouth_l", "mouth_r", "lip_top", "lip_bottom"])
        if not f:
            return None
        ml, mr, top, bot = f
        a = np.linalg.norm(ml - mr) / 2
        if p is None:
            return (ml + mr) / 2, 2.0 * a
        fr = _Frame((ml + mr) / 2, ml - mr, top - bot)
        x, y, z = fr.local(p)
        ht, hb = fr.local(top[None])[1][0], -fr.local(bot[None])[1][0]
        xa = np.clip(np.abs(x) / a, 0, 1)
        bow = 1 - 0.18 * np.exp(-(x / (0.12 * a)) ** 2) + 0.08 * np.exp(-((xa - 0.3) / 0.12) ** 2)
        upper = ht * bow * (1 - xa ** 2.2) ** 0.6
        lower = -hb * (1 - xa ** 2) ** 0.7
        seam = 0.12 * ht * (1 - xa ** 2)           # the mouth line sags at the corners
        near = np.abs(z) < 0.6 * a
        lip = _smooth(np.minimum(np.minimum(upper - y, y - lower), 0.3 * (a - np.abs(x))), self.soft)
        _mix(col, np.where((y > seam)[:, None], LIP_TOP, LIP_BOTTOM), 0.85 * lip * near)
        line = _smooth(0.006 * self.scale - np.abs(y - seam), 0.8 * self.soft) * (np.abs(x) < 1.02 * a)
        _mix(col, MOUTH_LINE, 0.9 * line * near)
        # the mouth pocket: surface well behind the lips (whose depth falls from
        # the midline to the corners), inside their outline. It is what shows
        # through the slit between the lips, and when the jaw opens.
        zmid = (fr.local(top[None])[2][0] + fr.local(bot[None])[2][0]) / 2
        behind = zmid * (1 - xa ** 2) - z - 0.035 * self.scale
        inside = (np.abs(x) < a) & (y < upper) & (y > lower) & (z > -a)
        _mix(col, MOUTH_INSIDE, _smooth(behind, 0.02 * self.scale) * inside)

    # -- nose: darker nostrils --------------------------------------------------
    def nostril(self, p, col, s):
        f = self._get([f"nostril_{s}"])
        if not f:
            return None
        if p is None:
            return f[0], 0.04 * self.scale
        r = np.linalg.norm(p - f[0], axis=1) / (0.03 * self.scale)
        _mix(col, NOSTRIL, 0.9 * _smooth(1 - r, 0.6))

    # -- ears: an oval through top, lobe and tragus, redder, with a darker
    # hollow inside the rim and a dark bowl (concha) in front of the middle
    def ear(self, p, col, s):
        f = self._get([f"ear_top_{s}", f"ear_tragus_{s}", f"ear_lobe_{s}"])
        if not f:
            return None
        top, tragus, lobe = f
        mid = (top + lobe) / 2
        a = np.linalg.norm(top - lobe) / 2
        if p is None:
            return mid, 1.3 * a
        fr = _Frame(mid, top - lobe, tragus - mid)     # e1 up the ear, e2 forward
        x, y, z = fr.local(p)
        b = fr.local(tragus[None])[1][0]
        b = np.where(y > 0, b, 1.3 * b)                 # wider behind the middle
        rho = np.hypot(x / a, y / b)
        ear = SKIN + (SKIN_RED - SKIN) * 0.45
        ear = ear + (EAR_INNER - ear) * (0.5 * np.exp(-((rho - 0.72) / 0.12) ** 2))[:, None]
        bowl = np.hypot((x + 0.1 * a) / (0.45 * a), (y - 0.2 * b) / (0.5 * b))
        ear = ear + (EAR_INNER * 0.8 - ear) * _smooth(1 - bowl, 0.5)[:, None]
        _mix(col, ear, _smooth(1.12 - rho, 0.15) * (np.abs(z) < a))   # a margin: no hair on the rim


def make_texture(model: Model, width: int, height: int, supersample: int = 2) -> np.ndarray:
    """The W x H spherical texture of `model` as an (H, W, 3) uint8 array."""
    ss = supersample
    pts, tri = cast(model, width * ss, height * ss)
    flat = pts.reshape(-1, 3)
    hit = tri.reshape(-1) >= 0
    v = model.vertices[model.triangles[tri.reshape(-1)[hit]]]
    normal = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
    col = np.tile(SKIN_SHADOW, (len(flat), 1))        # rays that miss: a hole
    col[hit] = Painter(model)(flat[hit], normal)
    # average the ss x ss samples of each texel (the anti-aliasing)
    col = col.reshape(height, ss, width, ss, 3).mean(axis=(1, 3))
    return np.clip(np.round(col * 255.0), 0, 255).astype(np.uint8)


# ---------------------------------------------------------------------------
# Preview: z-buffer rasteriser with a per-pixel spherical lookup
# ---------------------------------------------------------------------------

def _rotation(yaw_deg: float, pitch_deg: float) -> np.ndarray:
    y, x = np.radians(yaw_deg), np.radians(pitch_deg)
    ry = np.array([[np.cos(y), 0, np.sin(y)], [0, 1, 0], [-np.sin(y), 0, np.cos(y)]])
    rx = np.array([[1, 0, 0], [0, np.cos(x), -np.sin(x)], [0, np.sin(x), np.cos(x)]])
    return rx @ ry


def sample(tex: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Bilinear lookup at continuous map coordinates; u wraps, v clamps."""
    h, w = tex.shape[:2]
    x, y = u - 0.5, np.clip(v - 0.5, 0, h - 1)
    x0, y0 = np.floor(x).astype(np.int64), np.floor(y).astype(np.int64)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    x0, x1 = x0 % w, (x0 + 1) % w
    y1 = np.minimum(y0 + 1, h - 1)
    t = tex.astype(np.float64)
    top = t[y0, x0] * (1 - fx) + t[y0, x1] * fx
    bot = t[y1, x0] * (1 - fx) + t[y1, x1] * fx
    return top * (1 - fy) + bot * fy


def render(model: Model, tex: np.ndarray, yaw_deg: float = 0.0, pitch_deg: float = 0.0,
           size: int = 384) -> np.ndarray:
    """Orthographic view of the textured head, (size, size, 3) uint8, the
    viewer on +z. yaw_deg > 0 turns the nose to the viewer's right, showing
    more of the head's right side (-x); pitch_deg > 0 tips the nose down."""
    c = _centre(model)
    rot = _rotation(yaw_deg, pitch_deg)
    q = (model.vertices - c) @ rot.T
    lo, hi = q[:, :2].min(axis=0), q[:, :2].max(axis=0)
    mid, half = (lo + hi) / 2, 0.54 * (hi - lo).max()    # the model fills the frame
    sx = ((q[:, 0] - mid[0]) / half + 1) * size / 2      # viewer looks along -z
    sy = (1 - (q[:, 1] - mid[1]) / half) * size / 2
    tri = model.triangles
    x, y = sx[tri], sy[tri]
    # back faces (clockwise on screen, whose y runs down) are dropped
    area = (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0])
    keep = np.nonzero(area < 0)[0]
    x, y, tri = x[keep], y[keep], tri[keep]
    j0 = np.floor(x.min(1) - 0.5).clip(0, size - 1).astype(np.int64)
    j1 = np.ceil(x.max(1) - 0.5).clip(0, size - 1).astype(np.int64)
    k0 = np.floor(y.min(1) - 0.5).clip(0, size - 1).astype(np.int64)
    k1 = np.ceil(y.max(1) - 0.5).clip(0, size - 1).astype(np.int64)
    zbuf = np.full(size * size, -np.inf)
    owner = np.full(size * size, -1, np.int64)
    bary = np.zeros((size * size, 3))
    for t, col, row in _pairs(j0, j1 - j0 + 1, k0, k1 - k0 + 1, 1 << 40):
        px, py = col + 0.5, row + 0.5
        ax, ay = x[t, 0], y[t, 0]
        d = (x[t, 1] - ax) * (y[t, 2] - ay) - (x[t, 2] - ax) * (y[t, 1] - ay)
        l1 = ((px - ax) * (y[t, 2] - ay) - (x[t, 2] - ax) * (py - ay)) / d
        l2 = ((x[t, 1] - ax) * (py - ay) - (px - ax) * (y[t, 1] - ay)) / d
        l0 = 1 - l1 - l2
        inside = (l0 >= -1e-9) & (l1 >= -1e-9) & (l2 >= -1e-9)
        t, cell = t[inside], (row * size + col)[inside]
        l = np.stack([l0, l1, l2], 1)[inside]
        z = np.einsum("ni,ni->n", l, q[tri[t]][:, :, 2])   # larger z is nearer the viewer
        order = np.lexsort((t, -z, cell))
        first = order[np.r_[True, cell[order][1:] != cell[order][:-1]]]
        better = z[first] > zbuf[cell[first]]
        f = first[better]
        zbuf[cell[f]], owner[cell[f]], bary[cell[f]] = z[f], keep[t[f]], l[f]
    img = np.full((size * size, 3), 96.0)
    seen = owner >= 0
    # the rest-pose surface point gives the texel: direction from the centre
    tv = model.vertices[model.triangles[owner[seen]]]
    pt = np.einsum("ni,nij->nj", bary[seen], tv)
    u, v = uv_of_direction(pt - c, tex.shape[1], tex.shape[0])
    albedo = sample(tex, u, v)
    # smooth (vertex-normal) Lambert shading, light from the upper front left
    vn = np.zeros_like(model.vertices)
    fv = model.vertices[model.triangles]
    fn = np.cross(fv[:, 1] - fv[:, 0], fv[:, 2] - fv[:, 0])
    for k in range(3):
        np.add.at(vn, model.triangles[:, k], fn)
    vn /= np.maximum(np.linalg.norm(vn, axis=1, keepdims=True), 1e-300)
    n = np.einsum("ni,nij->nj", bary[seen], vn[model.triangles[owner[seen]]]) @ rot.T
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    light = _unit(np.array([-0.35, 0.45, 1.0]))
    shade = 0.35 + 0.65 * np.clip(n @ light, 0, 1)
    img[seen] = albedo * shade[:, None]
    return np.clip(np.round(img), 0, 255).astype(np.uint8).reshape(size, size, 3)


def preview(model: Model, tex: np.ndarray, size: int = 384) -> np.ndarray:
    """Front and three-quarter views side by side."""
    return np.concatenate([render(model, tex, 0.0, 0.0, size),
                           render(model, tex, 35.0, 0.0, size)], axis=1)


# ---------------------------------------------------------------------------
# Command line
# ---------------------------------------------------------------------------

def write_image(path: str, img: np.ndarray, ppm: bool = False) -> None:
    """PNG through Pillow, or a binary PPM (P6) the C tools read without a library."""
    tmp = path + ".tmp"
    if ppm:
        h, w = img.shape[:2]
        with open(tmp, "wb") as f:
            f.write(b"P6\n%d %d\n255\n" % (w, h) + np.ascontiguousarray(img).tobytes())
    else:
        from PIL import Image
        Image.fromarray(img, "RGB").save(tmp, format="PNG")
    os.replace(tmp, path)          # never leave a half-written output


def _size(text: str) -> Tuple[int, int]:
    try:
        w, h = (int(s) for s in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must be WxH, e.g. 256x128, got '{text}'")
    if w < 4 or h < 2:
        raise argparse.ArgumentTypeError(f"size {text} is too small")
    return w, h


def main(argv: Optional[List[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="python -m mbc_pack.texture",
                                description="Paint a procedural spherical texture (SPEC 5) for a head model.")
    p.add_argument("model", help="model file (.mbt, .obj, .gltf/.glb, .wfm) with feature points")
    p.add_argument("-o", "--output", required=True, help="texture to write (.png, or .ppm)")
    p.add_argument("--overlay", help=".mbt overlay with feature points and a centre (see mbc-pack)")
    p.add_argument("--size", type=_size, default=(256, 128), help="W x H of the map (default 256x128)")
    p.add_argument("--ppm", action="store_true",
                   help="also write a binary PPM (P6) beside the PNG (same name, .ppm)")
    p.add_argument("--supersample", type=int, default=2, help="rays per texel side (default 2)")
    p.add_argument("--preview", metavar="PNG", help="also render the textured head, front and three-quarter")
    args = p.parse_args(argv)
    try:
        model = read_model(args.model, overlay=args.overlay)
    except ModelError as e:
        print(f"texture: error: {e}", file=sys.stderr)
        return 1
    tex = make_texture(model, *args.size, supersample=max(1, args.supersample))
    stem, ext = os.path.splitext(args.output)
    try:
        write_image(args.output, tex, ppm=ext.lower() == ".ppm")
        if args.ppm and ext.lower() != ".ppm":
            write_image(stem + ".ppm", tex, ppm=True)
        if args.preview:
            write_image(args.preview, preview(model, tex))
    except OSError as e:
        print(f"texture: error: {e}", file=sys.stderr)
        return 1
    missing = [n for n in ("nose_tip", "eye_top_l", "mouth_l", "crown") if n not in model.feature_points]
    if missing:
        print(f"texture: warning: no feature point {', '.join(missing)}; those regions are skin",
              file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
