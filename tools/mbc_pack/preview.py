"""Preview pictures of a .mbt head model: a small numpy z-buffer renderer.

For looking at a model, not for production: it has its own minimal .mbt
parser (the official reader is readers/; this one only splits lines), paints
vertex colours by region (skin, lips, brows, eyes and iris, inner mouth)
guessed from the model's feature points, applies AUs and the jaw
approximately, and writes PNGs with Pillow.

AU deformation (SPEC 6.2): the effect vertex moves to D * E/100 + V_attach
(eq 6.3-6.5, D = rest vector attach -> effect); its displacement spreads to
the skin around it with a falloff over the geodesic (along-the-mesh)
distance, or, with --spread rings, the way the packer spreads it (eq 4.1
swept over the vertices within two edges, see docs/model-format.md). The jaw
AU (AU26) rotates the `jv` vertices about the jaw axis (right-hand rule) by
weight * max_deg * E/100 instead.

    PYTHONPATH=tools python3 -m mbc_pack.preview models/generic_head.mbt --out docs/images
    ... --au AU26=100 --au AU45L=20 --view 30,5 --wire --name test
"""
from __future__ import annotations

import argparse
import heapq
import math
import os
import sys
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
from PIL import Image

# colours (linear-ish RGB 0..1)
SKIN = (0.87, 0.66, 0.54)
LIPS = (0.74, 0.36, 0.36)
BROW = (0.30, 0.20, 0.14)
SCLERA = (0.95, 0.94, 0.92)
IRIS = (0.28, 0.42, 0.55)
PUPIL = (0.05, 0.05, 0.06)
MOUTH = (0.30, 0.06, 0.08)
BACKGROUND = (0.93, 0.93, 0.94)
WIRE = (0.15, 0.15, 0.20)


# ---------------------------------------------------------------------------
# Minimal .mbt parser (docs/model-source.md)
# ---------------------------------------------------------------------------

class Mbt:
    def __init__(self) -> None:
        self.name = ""
        self.centre = np.zeros(3)
        self.v: List[Tuple[float, float, float]] = []
        self.f: List[Tuple[int, int, int]] = []
        self.aus: Dict[str, Tuple[int, int, float, float, float]] = {}
        self.jaw: Optional[Tuple[np.ndarray, np.ndarray, float]] = None
        self.jv: List[Tuple[int, float]] = []
        self.feps: Dict[str, Dict[str, float]] = {}
        self.fp: Dict[str, int] = {}


def read_mbt(path: str) -> Mbt:
    m = Mbt()
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            w = line.split("#", 1)[0].split()
            if not w:
                continue
            k, a = w[0], w[1:]
            if k == "v":
                m.v.append(tuple(float(x) for x in a))
            elif k == "f":
                m.f.append(tuple(int(x) for x in a))
            elif k == "au":
                m.aus[a[0]] = (int(a[1]), int(a[2]), float(a[3]), float(a[4]), float(a[5]))
            elif k == "jaw":
                x = [float(t) for t in a]
                m.jaw = (np.array(x[0:3]), np.array(x[3:6]), x[6])
            elif k == "jv":
                m.jv.append((int(a[0]), float(a[1])))
            elif k == "fep":
                m.feps.setdefault(a[0], {})[a[1]] = float(a[2])
            elif k == "fp":
                m.fp[a[0]] = int(a[1])
            elif k == "centre":
                m.centre = np.array([float(t) for t in a])
            elif k == "name":
                m.name = a[0]
    return m


# ---------------------------------------------------------------------------
# Regions, from the feature points
# ---------------------------------------------------------------------------

def front_depth(v: np.ndarray, f: np.ndarray,
                size: int = 300) -> Tuple[np.ndarray, float, np.ndarray]:
    """Z-buffer of the front view (orthographic along -z), for occlusion."""
    lo, hi = v[:, :2].min(0), v[:, :2].max(0)
    scale = (size - 1) / float((hi - lo).max())
    xy = (v[:, :2] - lo) * scale
    z = np.full((size, size), -np.inf)
    for t in f:
        p = xy[t]
        ax, ay = p[:, 0], p[:, 1]
        x0, x1 = int(max(0, math.floor(ax.min()))), int(min(size - 1, math.ceil(ax.max())))
        y0, y1 = int(max(0, math.floor(ay.min()))), int(min(size - 1, math.ceil(ay.max())))
        if x1 < x0 or y1 < y0:
            continue
        gx, gy = np.meshgrid(np.arange(x0, x1 + 1), np.arange(y0, y1 + 1))
        b = _bary(p, gx, gy)
        if b is None:
            continue
        inside = (b >= -1e-6).all(0)
        zz = b[0] * v[t[0], 2] + b[1] * v[t[1], 2] + b[2] * v[t[2], 2]
        sub = z[y0:y1 + 1, x0:x1 + 1]
        np.copyto(sub, np.maximum(sub, np.where(inside, zz, -np.inf)))
    return z, scale, lo


def classify(m: Mbt) -> np.ndarray:
    """A region colour for every vertex, from the feature points: the eye
    inside the lid-margin curves through the four eye points (iris and pupil
    by distance from the middle, in model units of a ~2-unit head), lips
    between the mouth corners and the lip top/bottom points, the inner mouth
    where that region is hidden behind the lips at rest, brows along the
    three brow points."""
    v = np.array(m.v)
    f = np.array(m.f)
    col = np.tile(np.array(SKIN), (len(v), 1))
    fp = {k: v[i] for k, i in m.fp.items()}
    # lips and inner mouth
    if all(k in fp for k in ("mouth_l", "mouth_r", "lip_top", "lip_bottom")):
        cl, cr = fp["mouth_l"], fp["mouth_r"]
        x0, yc = 0.5 * (cl[0] + cr[0]), 0.5 * (cl[1] + cr[1])
        w = 0.5 * abs(cl[0] - cr[0])
        t = (v[:, 0] - x0) / (w * 1.02)
        shape = np.sqrt(np.clip(1.0 - t ** 2, 0.0, 1.0))
        top = yc + (fp["lip_top"][1] - yc) * 1.02 * shape
        bot = yc + (fp["lip_bottom"][1] - yc) * 1.02 * shape
        in_lens = (np.abs(t) <= 1.0) & (v[:, 1] <= top + 1e-6) & (v[:, 1] >= bot - 1e-6)
        near = v[:, 2] > min(cl[2], cr[2]) - 0.25
        zbuf, scale, lo = front_depth(v, f)
        px = np.clip(((v[:, :2] - lo) * scale).round().astype(int), 0, zbuf.shape[0] - 1)
        hidden = v[:, 2] < zbuf[px[:, 1], px[:, 0]] - 0.01
        box = (np.abs(v[:, 0] - x0) < w * 1.1) & (v[:, 1] < top.max() + 0.08) & \
              (v[:, 1] > bot.min() - 0.08) & near
        lips = in_lens & near & ~hidden
        col[lips] = LIPS
        # the lips' outer border half skin-coloured: Gouraud blends colours
        # over a whole triangle, so a fully red border bleeds onto the skin
        depth = np.where(v[:, 1] >= yc, (v[:, 1] - yc) / np.maximum(top - yc, 1e-9),
                         (yc - v[:, 1]) / np.maximum(yc - bot, 1e-9))
        border = lips & (depth > 0.75)
        col[border] = 0.55 * np.array(LIPS) + 0.45 * np.array(SKIN)
        col[box & hidden] = MOUTH
    # eyes: inside the lid margins, which run from each corner to the top
    # (bottom) point as t^2 (the curve models/gen_generic_head.py uses)
    for s in ("l", "r"):
        keys = ["eye_inner_" + s, "eye_outer_" + s, "eye_top_" + s, "eye_bottom_" + s]
        if not all(k in fp for k in keys):
            continue
        ci, co, ct, cb = (fp[k] for k in keys)
        xm, half = 0.5 * (ci[0] + co[0]), 0.5 * (co[0] - ci[0])
        t = (v[:, 0] - xm) / half
        corner = ci[1] + (co[1] - ci[1]) * (t + 1.0) / 2.0
        top = ct[1] + (corner - ct[1]) * t * t
        bot = cb[1] + (corner - cb[1]) * t * t
        zmid = 0.25 * (ci[2] + co[2] + ct[2] + cb[2])
        eye = (np.abs(t) < 1 - 1e-4) & (v[:, 1] < top - 1e-4) & (v[:, 1] > bot + 1e-4) & \
              (np.abs(v[:, 2] - zmid) < 0.15)
        dx, dy = v[:, 0] - ct[0], v[:, 1] - 0.5 * (ci[1] + co[1])
        r = np.hypot(dx, dy)
        col[eye] = SCLERA
        col[eye & (r < 0.05)] = IRIS
        col[eye & (r < 0.012)] = PUPIL
    # brows
    for s in ("l", "r"):
        keys = ["brow_inner_" + s, "brow_mid_" + s, "brow_outer_" + s]
        if not all(k in fp for k in keys):
            continue
        pts = [fp[k] for k in keys]
        d = np.full(len(v), np.inf)
        for p, q in zip(pts, pts[1:]):
            e = q[:2] - p[:2]
            h = np.clip(((v[:, :2] - p[:2]) @ e) / (e @ e), 0, 1)
            d = np.minimum(d, np.linalg.norm(v[:, :2] - (p[:2] + h[:, None] * e), axis=1))
        brow = (d < 0.02) & (v[:, 2] > pts[1][2] - 0.15)
        col[brow] = BROW
    return col


# ---------------------------------------------------------------------------
# Deformation: AUs and the jaw
# ---------------------------------------------------------------------------

def neighbours(n: int, f: np.ndarray) -> List[List[int]]:
    nb: List[set] = [set() for _ in range(n)]
    for a, b, c in f:
        nb[a].update((b, c))
        nb[b].update((a, c))
        nb[c].update((a, b))
    return [sorted(s) for s in nb]


def geodesic(v: np.ndarray, nb: List[List[int]], src: int, allowed: np.ndarray,
             limit: float) -> Dict[int, float]:
    """Dijkstra along mesh edges over the allowed vertices, up to `limit`."""
    dist = {src: 0.0}
    heap = [(0.0, src)]
    while heap:
        d, u = heapq.heappop(heap)
        if d > dist.get(u, math.inf) or d > limit:
            continue
        for w in nb[u]:
            if not allowed[w]:
                continue
            nd = d + float(np.linalg.norm(v[w] - v[u]))
            if nd < dist.get(w, math.inf):
                dist[w] = nd
                heapq.heappush(heap, (nd, w))
    return dist


def influence_falloff(v, nb, effect, attach, allowed) -> Dict[int, float]:
    """Weight 1 at the effect vertex, 1 - (d/R)^3 over the geodesic
    distance d (flat near the effect vertex, so a lid or a lip moves as a
    whole), R from the AU's length; the attach vertex stays put."""
    length = float(np.linalg.norm(v[effect] - v[attach]))
    radius = max(0.06, min(0.2, 1.1 * length))
    out = {k: max(0.0, 1.0 - (d / radius) ** 3)
           for k, d in geodesic(v, nb, effect, allowed, radius).items()}
    out[effect] = 1.0
    out.pop(attach, None)
    return out


def influence_rings(v, nb, effect, attach, rings: int = 2) -> Dict[int, float]:
    """As the packer does it: eq 4.1 swept over the vertices within `rings`
    edges, the effect vertex held at 1, the attach vertex and the next ring
    at 0 (docs/model-format.md, AUIN)."""
    dist = {effect: 0}
    frontier = [effect]
    for r in range(1, rings + 2):
        nxt = []
        for u in frontier:
            for w in nb[u]:
                if w not in dist:
                    dist[w] = r
                    nxt.append(w)
        frontier = sorted(nxt)
    free = sorted(k for k, r in dist.items() if 0 < r <= rings and k != attach)
    val = {k: 0.0 for k in dist}
    val[effect] = 1.0
    wts = {}
    for k in free:
        d = np.linalg.norm(v[nb[k]] - v[k], axis=1)
        w = d.sum() / (len(d) * d)                       # eq 4.2
        wts[k] = w / w.sum()                             # eq 4.3
    for _ in range(10000):
        change = 0.0
        for k in free:
            r = float(sum(val.get(n, 0.0) * w for n, w in zip(nb[k], wts[k])))   # eq 4.1
            change = max(change, abs(r - val[k]))
            val[k] = r
        if change < 1e-12:
            break
    return {k: x for k, x in val.items() if x > 0}


def deform(m: Mbt, ext: Dict[str, float], spread: str = "falloff",
           colours: Optional[np.ndarray] = None) -> np.ndarray:
    """Vertices with the AU extensions `ext` (percent) applied."""
    v0 = np.array(m.v)
    v = v0.copy()
    f = np.array(m.f)
    nb = neighbours(len(v0), f)
    if colours is None:
        colours = classify(m)
    # AUs spread over the skin only: not into the eyes or the mouth's inside
    skin = ~(np.all(colours == SCLERA, 1) | np.all(colours == IRIS, 1) |
             np.all(colours == PUPIL, 1) | np.all(colours == MOUTH, 1))
    jaw_pct = 0.0
    for name, pct in ext.items():
        if name not in m.aus:
            raise SystemExit("no AU %s in the model" % name)
        att, eff, lo, hi, _ = m.aus[name]
        pct = min(max(pct, lo), hi)
        if name == "AU26" and m.jaw is not None:
            jaw_pct = pct
            continue
        d = v0[eff] - v0[att]
        delta = d * pct / 100.0 + v0[att] - v0[eff]      # eq 6.3-6.5
        if spread == "rings":
            infl = influence_rings(v0, nb, eff, att)
        else:
            allowed = skin.copy()
            allowed[eff] = True
            infl = influence_falloff(v0, nb, eff, att, allowed)
        for k, w in infl.items():
            v[k] += w * delta
    if m.jaw is not None and jaw_pct:
        pivot, axis, max_deg = m.jaw
        axis = axis / np.linalg.norm(axis)
        for k, w in m.jv:
            a = math.radians(w * max_deg * jaw_pct / 100.0)
            p = v[k] - pivot
            # Rodrigues' rotation, right-hand rule about the axis
            p = (p * math.cos(a) + np.cross(axis, p) * math.sin(a) +
                 axis * (axis @ p) * (1 - math.cos(a)))
            v[k] = pivot + p
    return v


# ---------------------------------------------------------------------------
# Rendering
# ---------------------------------------------------------------------------

def _bary(p: np.ndarray, gx: np.ndarray, gy: np.ndarray) -> Optional[np.ndarray]:
    """Barycentric coordinates of pixel centres in screen triangle p (3x2)."""
    (x0, y0), (x1, y1), (x2, y2) = p
    den = (y1 - y2) * (x0 - x2) + (x2 - x1) * (y0 - y2)
    if abs(den) < 1e-12:
        return None
    b0 = ((y1 - y2) * (gx - x2) + (x2 - x1) * (gy - y2)) / den
    b1 = ((y2 - y0) * (gx - x2) + (x0 - x2) * (gy - y2)) / den
    return np.stack([b0, b1, 1.0 - b0 - b1])


def fit_frame(v: np.ndarray) -> Tuple[np.ndarray, float]:
    """Middle of the bounding box and a half-width with a 10 % margin, so
    that the model fits in every view."""
    lo, hi = v.min(0), v.max(0)
    return 0.5 * (lo + hi), 0.55 * float((hi - lo).max())


def corner_normals(f: np.ndarray, fn: np.ndarray, fnu: np.ndarray, nv: int,
                   crease_deg: float = 50.0) -> np.ndarray:
    """Smooth normal at each triangle corner: the area-weighted sum of the
    normals of the triangles round that vertex that are within crease_deg
    of this triangle's, so lips, lids and the ear's rim keep their edges."""
    around: List[List[int]] = [[] for _ in range(nv)]
    for ti, t in enumerate(f):
        for k in t:
            around[k].append(ti)
    cos_crease = math.cos(math.radians(crease_deg))
    out = np.zeros((len(f), 3, 3))
    for ti, t in enumerate(f):
        for k in range(3):
            g = np.array(around[t[k]])
            keep = g[fnu[g] @ fnu[ti] > cos_crease]
            n = fn[keep].sum(0)
            out[ti, k] = n / (np.linalg.norm(n) + 1e-12)
    return out


def rotation(yaw_deg: float, pitch_deg: float) -> np.ndarray:
    """Model to camera: the camera orbits yaw degrees toward the head's
    left (+x) and pitch degrees up; it looks along -z."""
    a, b = math.radians(-yaw_deg), math.radians(pitch_deg)
    ry = np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])
    rx = np.array([[1, 0, 0], [0, math.cos(b), -math.sin(b)], [0, math.sin(b), math.cos(b)]])
    return rx @ ry


def render(v: np.ndarray, f: np.ndarray, colours: np.ndarray, yaw: float = 0.0,
           pitch: float = 0.0, size: int = 400, wire: bool = False, flat: bool = False,
           frame: Optional[Tuple[np.ndarray, float]] = None,
           supersample: int = 2) -> Image.Image:
    """Orthographic z-buffer render, Gouraud (or flat) shaded vertex colours
    with a key light from the upper left and a weaker fill from the right.
    `frame` = (model point at the picture's middle, half the picture's width
    in model units); by default the bounding box of v."""
    n = size * supersample
    r = rotation(yaw, pitch)
    cv = v @ r.T
    if frame is None:
        frame = fit_frame(v)
    cx, cy, _ = r @ frame[0]
    half = frame[1]
    sx = (cv[:, 0] - cx + half) / (2 * half) * n
    sy = (cy + half - cv[:, 1]) / (2 * half) * n
    scr = np.column_stack([sx, sy])
    fn = np.cross(cv[f[:, 1]] - cv[f[:, 0]], cv[f[:, 2]] - cv[f[:, 0]])
    fnu = fn / (np.linalg.norm(fn, axis=1, keepdims=True) + 1e-12)
    cn = corner_normals(f, fn, fnu, len(cv))
    key = np.array([-0.40, 0.42, 0.81])
    key /= np.linalg.norm(key)
    fill = np.array([0.6, 0.1, 0.5])
    fill /= np.linalg.norm(fill)

    def light(nrm: np.ndarray) -> np.ndarray:
        return 0.28 + 0.72 * np.clip(nrm @ key, 0, 1) + 0.22 * np.clip(nrm @ fill, 0, 1)

    ccol = colours[f] * light(cn.reshape(-1, 3)).reshape(len(f), 3)[:, :, None]
    img = np.tile(np.array(BACKGROUND), (n, n, 1))
    zbuf = np.full((n, n), -np.inf)
    edge = np.full((n, n), np.inf)
    for ti, t in enumerate(f):
        if fn[ti, 2] <= 0:                               # back face
            continue
        p = scr[t]
        x0, x1 = max(0, int(math.floor(p[:, 0].min()))), min(n - 1, int(math.ceil(p[:, 0].max())))
        y0, y1 = max(0, int(math.floor(p[:, 1].min()))), min(n - 1, int(math.ceil(p[:, 1].max())))
        if x1 < x0 or y1 < y0:
            continue
        gx, gy = np.meshgrid(np.arange(x0, x1 + 1) + 0.5, np.arange(y0, y1 + 1) + 0.5)
        b = _bary(p, gx, gy)
        if b is None:
            continue
        inside = (b >= -1e-6).all(0)           # a hair of overlap: no cracks
        if not inside.any():
            continue
        z = b[0] * cv[t[0], 2] + b[1] * cv[t[1], 2] + b[2] * cv[t[2], 2]
        sub = zbuf[y0:y1 + 1, x0:x1 + 1]
        win = inside & (z > sub)
        if not win.any():
            continue
        sub[win] = z[win]
        if flat:
            c = colours[t].mean(0) * light(fnu[ti])
            img[y0:y1 + 1, x0:x1 + 1][win] = c
        else:
            c = np.einsum("kij,kc->ijc", b, ccol[ti])
            img[y0:y1 + 1, x0:x1 + 1][win] = c[win]
        if wire:
            # distance in pixels to the nearest edge: b_k times the altitude
            area2 = abs((p[1, 0] - p[0, 0]) * (p[2, 1] - p[0, 1]) -
                        (p[2, 0] - p[0, 0]) * (p[1, 1] - p[0, 1]))
            lens = [np.linalg.norm(p[(k + 1) % 3] - p[(k + 2) % 3]) for k in range(3)]
            dpx = np.min([b[k] * area2 / max(lens[k], 1e-9) for k in range(3)], axis=0)
            edge[y0:y1 + 1, x0:x1 + 1][win] = dpx[win]
    if wire:
        mask = edge < 0.6 * supersample
        img[mask] = 0.55 * img[mask] + 0.45 * np.array(WIRE)
    out = Image.fromarray((np.clip(img, 0, 1) ** (1 / 1.15) * 255 + 0.5).astype(np.uint8))
    return out.resize((size, size), Image.LANCZOS) if supersample > 1 else out


# ---------------------------------------------------------------------------
# Command line
# ---------------------------------------------------------------------------

# The standard pictures: (suffix, yaw, pitch, AU extensions)
STANDARD = [
    ("front", 0.0, 0.0, {}),
    ("profile", 90.0, 0.0, {}),
    ("three_quarter", 35.0, 6.0, {}),
    ("jaw_open", 20.0, 4.0, {"AU26": 100.0}),
    ("eyes_closed", 0.0, 0.0, {"AU45L": 20.0, "AU45R": 20.0}),
]


def parse_au(text: str) -> Tuple[str, float]:
    name, _, pct = text.partition("=")
    return name, float(pct)


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="python3 -m mbc_pack.preview",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("model", help=".mbt file")
    ap.add_argument("--out", required=True, help="directory for the PNGs")
    ap.add_argument("--size", type=int, default=400)
    ap.add_argument("--name", help="write one picture NAME.png with --view/--au/--fep "
                                   "instead of the standard set")
    ap.add_argument("--view", default="0,0", help="yaw,pitch in degrees (with --name)")
    ap.add_argument("--au", action="append", default=[], type=parse_au, metavar="AU=PCT")
    ap.add_argument("--fep", help="apply a FEP (clamped to the AU ranges, like the packer)")
    ap.add_argument("--wire", action="store_true", help="draw the triangle edges")
    ap.add_argument("--flat", action="store_true", help="flat shading")
    ap.add_argument("--spread", choices=("falloff", "rings"), default="falloff")
    args = ap.parse_args(argv)

    m = read_mbt(args.model)
    f = np.array(m.f)
    colours = classify(m)
    os.makedirs(args.out, exist_ok=True)
    stem = os.path.splitext(os.path.basename(args.model))[0]
    if args.name:
        yaw, pitch = (float(x) for x in args.view.split(","))
        ext: Dict[str, float] = {}
        if args.fep:
            ext.update(m.feps[args.fep])
        ext.update(dict(args.au))
        jobs = [(args.name, yaw, pitch, ext)]
    else:
        jobs = [("%s_%s" % (stem, s), yaw, pitch, ext) for s, yaw, pitch, ext in STANDARD]
    frame = fit_frame(np.array(m.v))            # the same scale in every picture
    for name, yaw, pitch, ext in jobs:
        v = deform(m, ext, args.spread, colours) if ext else np.array(m.v)
        img = render(v, f, colours, yaw, pitch, args.size, args.wire, args.flat, frame)
        path = os.path.join(args.out, name + ".png")
        img.save(path, optimize=True)
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
