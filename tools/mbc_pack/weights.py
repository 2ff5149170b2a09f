"""What the receiver must not compute at run time: neighbour lists, the
eq 4.2 weights and each AU's influence on the mesh, all in fixed point.

SPEC 4: R_m = sum_n r_n w_mn / w_m                          (4.1)
        w_mn = (sum_k d_mk) / (N d_mn)                      (4.2)
        w_m  = sum_n w_mn                                   (4.3)
The packer stores the normalised weight w_mn / w_m in Q1.15 (32768 = 1.0);
the weights of one vertex sum to exactly 32768 so that spreading a uniform
displacement reproduces it exactly in the receiver.
"""
from __future__ import annotations

from typing import Dict, List, Sequence, Tuple

import numpy as np

Q15_ONE = 1 << 15
# Influence entries below this weight (Q1.15) are dropped: 1/512 of the
# effect vertex's displacement, under a micron on a 20 cm head.
MIN_INFLUENCE_Q15 = 64
DEFAULT_AU_RINGS = 2


def neighbour_lists(n_vertices: int, triangles: np.ndarray) -> List[List[int]]:
    """Vertices sharing an edge with each vertex, ascending (deterministic)."""
    nbrs: List[set] = [set() for _ in range(n_vertices)]
    for a, b, c in np.asarray(triangles, dtype=np.int64):
        for u, v in ((a, b), (b, c), (c, a)):
            nbrs[u].add(int(v))
            nbrs[v].add(int(u))
    return [sorted(s) for s in nbrs]


def quantise_unit_sum(weights: Sequence[float], one: int = Q15_ONE) -> List[int]:
    """Round non-negative weights summing to 1 into integers summing to `one`
    exactly (largest remainder; ties broken by position, deterministic)."""
    w = np.asarray(weights, dtype=np.float64)
    if w.size == 0:
        return []
    w = w / w.sum()
    scaled = w * one
    base = np.floor(scaled).astype(np.int64)
    short = int(one - base.sum())
    order = sorted(range(len(w)), key=lambda i: (-(scaled[i] - base[i]), i))
    for i in order[:short]:
        base[i] += 1
    return [int(x) for x in base]


def eq42_weights(vertices: np.ndarray, nbrs: List[List[int]]) -> List[List[int]]:
    """Normalised eq 4.2 weights w_mn / w_m in Q1.15, per vertex, in the
    order of `nbrs`. Nearer neighbours weigh more (w_mn ~ 1 / d_mn)."""
    out: List[List[int]] = []
    for m, lst in enumerate(nbrs):
        if not lst:
            out.append([])
            continue
        d = np.linalg.norm(vertices[lst] - vertices[m], axis=1)
        n = len(lst)
        w_mn = d.sum() / (n * d)          # (4.2)
        w_m = w_mn.sum()                  # (4.3)
        out.append(quantise_unit_sum(w_mn / w_m))
    return out


def _rings(nbrs: List[List[int]], seed: int, rings: int) -> Dict[int, int]:
    """Graph distance (in edges) from `seed` of every vertex up to `rings`+1."""
    dist = {seed: 0}
    frontier = [seed]
    for r in range(1, rings + 2):
        nxt = []
        for v in frontier:
            for n in nbrs[v]:
                if n not in dist:
                    dist[n] = r
                    nxt.append(n)
        frontier = sorted(nxt)
    return dist


def au_influence(vertices: np.ndarray, nbrs: List[List[int]], effect: int,
                 attach: int, rings: int = DEFAULT_AU_RINGS) -> List[Tuple[int, int]]:
    """Fraction of the effect vertex's displacement that each vertex takes
    (SPEC 6.2: the displacement spreads to its neighbours by 4.1-4.3).

    Solved once here, since 4.1 is linear in the displacement: the effect
    vertex is held at 1, the attach vertex (the AU's static end) and the ring
    just outside `rings` at 0, and 4.1 is swept over the vertices between
    until nothing changes. Returns (vertex, Q1.15 weight) with the effect
    vertex first at exactly 1.0, then ascending vertex order.
    """
    dist = _rings(nbrs, effect, rings)
    free = sorted(v for v, r in dist.items() if 0 < r <= rings and v != attach)
    value = {v: 0.0 for v in dist}
    value[effect] = 1.0
    nw = {}
    for v in free:
        lst = nbrs[v]
        d = np.linalg.norm(vertices[lst] - vertices[v], axis=1)
        w = d.sum() / (len(lst) * d)
        nw[v] = (lst, w / w.sum())
    for _ in range(10000):                # vertex by vertex, as SPEC 4 says
        change = 0.0
        for v in free:
            lst, w = nw[v]
            r = sum(value.get(n, 0.0) * wi for n, wi in zip(lst, w))   # (4.1)
            change = max(change, abs(r - value[v]))
            value[v] = r
        if change < 1e-12:
            break
    out = [(effect, Q15_ONE)]
    for v in free:
        q = int(round(value[v] * Q15_ONE))
        if q >= MIN_INFLUENCE_Q15:
            out.append((v, min(q, Q15_ONE)))
    return out
