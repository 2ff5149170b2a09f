"""Wavefront OBJ reader (polygon geometry only), hand-written so that every
message cites the line: "head.obj:12: face names vertex 99, the file has 40 vertices".

Kept: `v` positions and `f` faces (v, v/vt, v/vt/vn, v//vn; negative indices count
back from the last vertex read). Ignored: texture coordinates, normals, groups,
smoothing and materials, which the packed model does not carry. Polygons with
more than 3 vertices are fan-triangulated when that is safe (see polygon.py);
otherwise they are refused, because a wrong split would fold the surface.
"""
from __future__ import annotations

from typing import Dict, List, Tuple

import numpy as np

from ..model import Model, ModelError
from ._common import at, name_from_path, parse_float, read_lines
from .polygon import fan_triangulate

# Attributes the packed model has no use for: skipped without a word.
_IGNORED = {"vt", "vn", "vp", "g", "o", "s", "usemtl", "mtllib", "mg", "maplib", "usemap",
            "lod", "bevel", "c_interp", "d_interp", "shadow_obj", "trace_obj", "ctech", "stech"}
# Not surfaces: skipped, with a warning so a user knows they are gone.
_NOT_SURFACES = {"l": "line", "p": "point"}
# Free-form geometry: refused, since dropping it would lose the surface.
_FREEFORM = {"cstype", "deg", "bmat", "step", "curv", "curv2", "surf", "parm", "trim",
             "hole", "scrv", "sp", "end", "con"}


def _logical_lines(path: str):
    """(first line number, text) with '\\' continuations joined and comments cut."""
    pending, first = "", 0
    for lineno, raw in enumerate(read_lines(path), start=1):
        text = raw.split("#", 1)[0].rstrip()
        if not pending:
            first = lineno
        if text.endswith("\\"):
            pending += text[:-1] + " "
            continue
        yield first, pending + text
        pending = ""
    if pending:
        yield first, pending


def _vertex_ref(tok: str, count: int, where: str) -> int:
    """0-based vertex index of one face corner 'v', 'v/vt', 'v/vt/vn' or 'v//vn'."""
    parts = tok.split("/")
    if len(parts) > 3:
        raise ModelError(where, f"face corner '{tok}' has more than 3 '/'-separated parts")
    for k, part in enumerate(parts):
        if part == "" and k > 0:
            continue                      # v//vn or a trailing '/': no texture index
        try:
            int(part)
        except ValueError:
            raise ModelError(where, f"face corner '{tok}': '{part}' is not an integer index") from None
    index = int(parts[0])
    if index == 0:
        raise ModelError(where, f"face corner '{tok}': OBJ indices start at 1 (0 is not an index)")
    if index < 0:
        absolute = count + index          # relative: -1 is the last vertex read so far
        if absolute < 0:
            raise ModelError(where, f"face corner '{tok}' reaches before the first vertex "
                                    f"({count} vertices so far)")
        return absolute
    return index - 1


def read_obj(path: str) -> Model:
    """Read a Wavefront OBJ file into a Model (vertices unmerged, as in the file)."""
    vertices: List[Tuple[float, float, float]] = []
    vertex_where: List[str] = []
    polygons: List[Tuple[str, List[int]]] = []
    skipped: Dict[str, List[int]] = {}
    for lineno, text in _logical_lines(path):
        toks = text.split()
        if not toks:
            continue
        where, key, args = at(path, lineno), toks[0], toks[1:]
        if key == "v":
            # x y z, optionally w (ignored) or r g b vertex colours (ignored)
            if len(args) not in (3, 4, 6, 7):
                raise ModelError(where, f"'v' needs 3 coordinates (optionally w, or r g b), got {len(args)} numbers")
            nums = [parse_float(t, where, "'v' coordinate") for t in args]
            vertices.append((nums[0], nums[1], nums[2]))
            vertex_where.append(where)
        elif key == "f":
            if len(args) < 3:
                raise ModelError(where, f"a face needs at least 3 vertices, got {len(args)}")
            polygons.append((where, [_vertex_ref(t, len(vertices), where) for t in args]))
        elif key in _IGNORED:
            continue
        elif key in _FREEFORM:
            raise ModelError(where, f"free-form geometry ('{key}') is not supported: export polygons")
        else:
            skipped.setdefault(key, []).append(lineno)

    n = len(vertices)
    if n == 0:
        raise ModelError(path, "no vertices ('v' records)")
    if not polygons:
        raise ModelError(path, f"has {n} vertices but no faces ('f' records)")
    positions = np.array(vertices, dtype=np.float64)
    triangles: List[Tuple[int, int, int]] = []
    triangle_where: List[str] = []
    for where, poly in polygons:
        for index in poly:
            if index >= n:
                raise ModelError(where, f"face names vertex {index + 1}, the file has {n} vertices")
        for tri in fan_triangulate(positions, poly, where):
            triangles.append(tri)
            triangle_where.append(where)

    model = Model(name=name_from_path(path), vertices=positions,
                  triangles=np.array(triangles, dtype=np.int64).reshape(-1, 3), source=path,
                  vertex_where=vertex_where, triangle_where=triangle_where)
    warnings = []
    for key, lines in skipped.items():
        kind = _NOT_SURFACES.get(key)
        what = f"{kind} elements ('{key}') are not surfaces" if kind else f"unknown OBJ statement '{key}'"
        warnings.append(f"{at(path, lines[0])}: {what}: skipped {len(lines)} line(s)")
    if warnings:
        model.extras["warnings"] = warnings
    return model
