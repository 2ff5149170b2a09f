"""Array-level mesh operations used by the validator (SPEC 3, design 3.4.1):
finding duplicated vertices, flat faces, holes and non-manifold edges.
Pure functions on numpy arrays; no messages here.
"""
from __future__ import annotations

from typing import Optional, Tuple

import numpy as np

# 27 neighbouring grid cells: a vertex within `tol` of another lies in one of them.
_OFFSETS = np.array([(i, j, k) for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)], dtype=np.int64)


def bbox_diagonal(vertices: np.ndarray) -> float:
    if len(vertices) == 0:
        return 0.0
    return float(np.linalg.norm(vertices.max(axis=0) - vertices.min(axis=0)))


def merge_map(vertices: np.ndarray, tol: float, group: Optional[np.ndarray] = None) -> np.ndarray:
    """rep[i] = the lowest index whose vertex i is a duplicate of (itself if none).

    Duplicates are exactly equal positions, or positions within `tol`, and (if
    `group` is given) equal group values: vertices of different groups are never
    merged. With a tolerance the first vertex of a cluster absorbs the ones within
    `tol` of it; chains longer than `tol` are not followed.
    """
    n = len(vertices)
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    key = vertices if group is None else np.column_stack([vertices, group])
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    rep = first[inverse.reshape(-1)].astype(np.int64)       # exact duplicates
    if tol <= 0.0:
        return rep
    # Near duplicates: hash the candidate vertices into cells of size tol, in index order.
    cells = {}
    near = np.arange(n, dtype=np.int64)
    for i in _near_candidates(vertices, np.unique(rep), tol):
        cell = np.floor(vertices[i] / tol).astype(np.int64)
        best = -1
        for off in _OFFSETS:
            for j in cells.get(tuple(cell + off), ()):
                if group is not None and group[j] != group[i]:
                    continue
                if np.linalg.norm(vertices[j] - vertices[i]) <= tol and (best < 0 or j < best):
                    best = j
        if best < 0:
            cells.setdefault(tuple(cell), []).append(i)
        else:
            near[i] = best
    return near[rep]


def _near_candidates(vertices: np.ndarray, distinct: np.ndarray, tol: float) -> np.ndarray:
    """The distinct vertices that may have another within `tol`: those sharing a
    cell of size 4 tol with another in one of 8 grids shifted by half a cell per
    axis (two points within tol straddle a cell border in at most one of the two
    shifts of each axis). Keeps the exact search below off the other vertices."""
    size = 4.0 * tol
    p = vertices[distinct] / size
    hit = np.zeros(len(distinct), dtype=bool)
    for shift in _OFFSETS[(_OFFSETS >= 0).all(axis=1)]:
        keys = np.floor(p + 0.5 * shift).astype(np.int64)
        _, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
        hit |= counts[inverse.reshape(-1)] > 1
    return distinct[hit]


def triangle_areas(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    if len(triangles) == 0:
        return np.zeros(0)
    a, b, c = (vertices[triangles[:, k]] for k in range(3))
    return 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)


def edge_report(triangles: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Undirected edges of the mesh, classified.

    Returns (edges (E, 2) sorted pairs, uses (E,) face count per edge,
    inconsistent (E,) bool: used by exactly two faces in the same direction,
    face_of (E,) one face using each edge).
    """
    if len(triangles) == 0:
        empty = np.zeros((0, 2), dtype=np.int64)
        return empty, np.zeros(0, dtype=np.int64), np.zeros(0, dtype=bool), np.zeros(0, dtype=np.int64)
    directed = triangles[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    undirected = np.sort(directed, axis=1)
    edges, first, inverse, uses = np.unique(undirected, axis=0, return_index=True,
                                            return_inverse=True, return_counts=True)
    inverse = inverse.reshape(-1)
    # +1 for a->b with a < b, -1 for the reverse: a consistent pair sums to 0.
    sign = np.where(directed[:, 0] < directed[:, 1], 1, -1)
    balance = np.zeros(len(edges), dtype=np.int64)
    np.add.at(balance, inverse, sign)
    inconsistent = (uses == 2) & (balance != 0)
    return edges, uses, inconsistent, first // 3


def count_loops(edges: np.ndarray) -> int:
    """Independent cycles of a graph (E - V + components): each boundary loop
    counts once, also when two loops touch at a vertex."""
    if len(edges) == 0:
        return 0
    parent = {}

    def find(x):
        while parent.setdefault(x, x) != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for a, b in edges.tolist():
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[ra] = rb
    components = len({find(v) for v in parent})
    return int(len(edges) - len(parent) + components)


def orient_faces(vertices: np.ndarray, triangles: np.ndarray,
                 centre: np.ndarray) -> Tuple[np.ndarray, np.ndarray, int]:
    """A consistent orientation, facing away from `centre`.

    Faces joined by an edge that exactly two faces use form connected
    surfaces; in each, faces are re-wound where needed so that both faces of
    every such edge run it in opposite directions (breadth first from the
    surface's first face), then the whole surface is turned over if its
    area-weighted outward flux, the sum of (centroid - centre) . (b - a) x
    (c - a), is negative. A surface that cannot be oriented (a Moebius-like
    strip) is left as it was. Returns (triangles, flipped (M,) bool: the faces
    re-wound, surfaces that cannot be oriented).
    """
    n = len(triangles)
    tris = np.array(triangles, dtype=np.int64, copy=True)
    if n == 0:
        return tris, np.zeros(0, dtype=bool), 0
    faces_of = {}
    for f, (a, b, c) in enumerate(tris.tolist()):
        for p, q in ((a, b), (b, c), (c, a)):
            faces_of.setdefault((min(p, q), max(p, q)), []).append((f, p < q))
    state = np.full(n, -1, dtype=np.int64)          # 1: re-wind, 0: keep
    v = np.asarray(vertices, dtype=np.float64)
    a, b, c = (v[tris[:, k]] for k in range(3))
    flux = np.einsum("ij,ij->i", (a + b + c) / 3.0 - np.asarray(centre, dtype=np.float64),
                     np.cross(b - a, c - a))
    bad = 0
    for seed in range(n):
        if state[seed] >= 0:
            continue
        state[seed] = 0
        members, queue, ok = [seed], [seed], True
        while queue:
            f = queue.pop()
            x, y, z = tris[f].tolist()
            for p, q in ((x, y), (y, z), (z, x)):
                users = faces_of[(min(p, q), max(p, q))]
                if len(users) != 2:
                    continue
                (f1, d1), (f2, d2) = users
                g, same = (f2 if f1 == f else f1), d1 == d2
                want = state[f] ^ int(same)
                if state[g] < 0:
                    state[g] = want
                    members.append(g)
                    queue.append(g)
                elif state[g] != want:
                    ok = False
        idx = np.array(members, dtype=np.int64)
        if not ok:
            bad += 1
            state[idx] = 0
            continue
        signed = np.where(state[idx] == 1, -flux[idx], flux[idx])
        total, scale = float(signed.sum()), float(np.abs(signed).sum())
        if total < -1e-9 * scale:
            state[idx] ^= 1
    flipped = state == 1
    tris[flipped] = tris[flipped][:, [0, 2, 1]]
    return tris, flipped, bad
