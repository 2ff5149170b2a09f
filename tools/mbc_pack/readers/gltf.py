"""glTF 2.0 reader (.gltf, .glb): trimesh decodes the buffers, this module
checks what trimesh lets through and places the meshes.

trimesh silently accepts NaN positions and out-of-range indices and silently
drops triangle fans, so the JSON is checked first (modes, index counts) and each
decoded primitive afterwards (finite positions, indices in range). The node tree
is walked here rather than by trimesh so that the vertex order is deterministic
and messages name the element: "head.glb: mesh 0 'Head' primitive 1: ...".
Vertices stay unmerged (validate.py merges). glTF axes are ours: +y up, the
asset faces +z, +x is its own left.
"""
from __future__ import annotations

import json
import struct
from typing import Dict, List, Optional, Tuple

import numpy as np

from ..model import Model, ModelError
from ._common import name_from_path

_MODES = {0: "points", 1: "lines", 2: "line loop", 3: "line strip", 4: "triangles",
          5: "triangle strip", 6: "triangle fan"}
_READ_MODES = (4, 5)                 # what trimesh decodes into triangles
# Extensions that do not change geometry; anything else required is refused.
_HARMLESS_PREFIXES = ("KHR_materials_", "KHR_texture_", "KHR_lights_punctual", "KHR_mesh_quantization")


def _load_json(path: str) -> dict:
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError as exc:
        raise ModelError(path, f"cannot read: {exc.strerror or exc}") from exc
    if path.lower().endswith(".glb"):
        if len(data) < 20 or data[:4] != b"glTF":
            raise ModelError(path, "not a binary glTF file (no 'glTF' magic)")
        version, _length = struct.unpack_from("<II", data, 4)
        chunk_len, chunk_type = struct.unpack_from("<II", data, 12)
        if version != 2:
            raise ModelError(path, f"binary glTF version {version} (only 2 is read)")
        if chunk_type != 0x4E4F534A or 20 + chunk_len > len(data):
            raise ModelError(path, "the first chunk of the binary glTF is not a complete JSON chunk")
        data = data[20:20 + chunk_len]
    try:
        return json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ModelError(path, f"the glTF JSON does not parse: {exc}") from None


def _element(gltf: dict, mesh: int, prim: Optional[int] = None) -> str:
    name = gltf["meshes"][mesh].get("name")
    text = f"mesh {mesh} '{name}'" if name else f"mesh {mesh}"
    return text if prim is None else f"{text} primitive {prim}"


def _check_json(path: str, gltf: dict) -> List[Tuple[int, int]]:
    """Refuse what cannot become triangles; returns the (mesh, primitive) list."""
    version = str(gltf.get("asset", {}).get("version", ""))
    if not version.startswith("2"):
        raise ModelError(path, f"glTF asset version '{version}' (only 2.x is read)")
    for ext in gltf.get("extensionsRequired", []):
        if not ext.startswith(_HARMLESS_PREFIXES):
            raise ModelError(path, f"requires the glTF extension {ext}, which this reader cannot decode")
    meshes = gltf.get("meshes") or []
    if not meshes:
        raise ModelError(path, "no meshes")
    accessors = gltf.get("accessors", [])
    prims = []
    for i, mesh in enumerate(meshes):
        if not mesh.get("primitives"):
            raise ModelError(f"{path}: {_element(gltf, i)}", "has no primitives")
        for j, prim in enumerate(mesh["primitives"]):
            where = f"{path}: {_element(gltf, i, j)}"
            mode = prim.get("mode", 4)
            if mode not in _READ_MODES:
                kind = _MODES.get(mode, f"mode {mode}")
                raise ModelError(where, f"{kind} primitive: only triangles (and triangle strips) are accepted")
            pos = prim.get("attributes", {}).get("POSITION")
            if not isinstance(pos, int) or not 0 <= pos < len(accessors):
                raise ModelError(where, "has no valid POSITION accessor")
            count_of = prim.get("indices", pos)
            if not isinstance(count_of, int) or not 0 <= count_of < len(accessors):
                raise ModelError(where, f"indices accessor {count_of} does not exist")
            count = accessors[count_of].get("count", 0)
            if mode == 4 and count % 3:
                what = "indices" if "indices" in prim else "vertices (no index accessor)"
                raise ModelError(where, f"{count} {what} is not a multiple of 3")
            prims.append((i, j))
    return prims


def _node_matrix(node: dict) -> np.ndarray:
    if "matrix" in node:
        return np.array(node["matrix"], dtype=np.float64).reshape(4, 4).T   # column-major
    t = np.eye(4)
    t[:3, 3] = node.get("translation", [0, 0, 0])
    x, y, z, w = node.get("rotation", [0, 0, 0, 1])
    r = np.eye(4)
    r[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                 [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                 [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    s = np.diag(list(node.get("scale", [1, 1, 1])) + [1.0])
    return t @ r @ s


def _placements(path: str, gltf: dict) -> List[Tuple[int, str, np.ndarray]]:
    """(mesh index, node label, world matrix) for every mesh node of the scene, in
    depth-first JSON order."""
    nodes = gltf.get("nodes", [])
    scenes = gltf.get("scenes")
    if scenes:
        index = gltf.get("scene", 0)
        if not isinstance(index, int) or not 0 <= index < len(scenes):
            raise ModelError(path, f"default scene {index} does not exist")
        roots = scenes[index].get("nodes", [])
    else:                                   # no scene: every node that is nobody's child
        children = {c for n in nodes for c in n.get("children", [])}
        roots = [k for k in range(len(nodes)) if k not in children]
    out: List[Tuple[int, str, np.ndarray]] = []
    stack = [(k, np.eye(4), ()) for k in reversed(roots)]
    while stack:
        k, parent, path_k = stack.pop()
        if not isinstance(k, int) or not 0 <= k < len(nodes):
            raise ModelError(path, f"node {k} does not exist")
        if k in path_k:
            raise ModelError(path, f"node {k} is its own ancestor (a cycle in the node tree)")
        node = nodes[k]
        label = f"node {k} '{node['name']}'" if node.get("name") else f"node {k}"
        world = parent @ _node_matrix(node)
        if not np.all(np.isfinite(world)):
            raise ModelError(f"{path}: {label}", "has a transform that is not finite")
        if "mesh" in node:
            out.append((node["mesh"], label, world))
        for c in reversed(node.get("children", [])):
            stack.append((c, world, path_k + (k,)))
    return out


def _decoded(path: str, gltf: dict, prims: List[Tuple[int, int]]) -> Dict[Tuple[int, int], Tuple[np.ndarray, np.ndarray]]:
    """(vertices, faces) of each primitive, decoded by trimesh and checked here."""
    import trimesh                          # imported late: the text readers do not need it
    try:
        scene = trimesh.load(path, process=False, force="scene")
    except Exception as exc:                # trimesh raises many kinds on broken buffers
        raise ModelError(path, f"trimesh cannot decode it: {exc}") from None
    geoms = list(scene.geometry.values())
    if len(geoms) != len(prims):
        raise ModelError(path, f"trimesh decoded {len(geoms)} geometries for {len(prims)} primitives")
    out = {}
    for (i, j), geom in zip(prims, geoms):
        where = f"{path}: {_element(gltf, i, j)}"
        verts = np.asarray(geom.vertices, dtype=np.float64)
        faces = np.asarray(getattr(geom, "faces", np.zeros((0, 3))), dtype=np.int64).reshape(-1, 3)
        bad = np.flatnonzero(~np.all(np.isfinite(verts), axis=1))
        if bad.size:
            raise ModelError(where, f"vertex {bad[0]} position {verts[bad[0]].tolist()} is not finite "
                                    f"({bad.size} such vertices)")
        out_of_range = np.flatnonzero(np.any((faces < 0) | (faces >= len(verts)), axis=1))
        if out_of_range.size:
            t = out_of_range[0]
            raise ModelError(where, f"triangle {t} names vertex {faces[t].max()}, the primitive has "
                                    f"{len(verts)} vertices ({out_of_range.size} such triangles)")
        out[(i, j)] = (verts, faces)
    return out


def read_gltf(path: str) -> Model:
    """Read every triangle primitive placed in the glTF scene into one Model."""
    gltf = _load_json(path)
    prims = _check_json(path, gltf)
    data = _decoded(path, gltf, prims)
    placements = _placements(path, gltf)
    if not placements:
        raise ModelError(path, "the scene places no mesh (no node has a 'mesh')")
    verts: List[np.ndarray] = []
    tris: List[np.ndarray] = []
    vwhere: List[str] = []
    twhere: List[str] = []
    base = 0
    for mesh, label, world in placements:
        if not 0 <= mesh < len(gltf["meshes"]):
            raise ModelError(f"{path}: {label}", f"names mesh {mesh}, which does not exist")
        for j in range(len(gltf["meshes"][mesh]["primitives"])):
            v, f = data[(mesh, j)]
            el = f"{path}: {_element(gltf, mesh, j)}"
            placed = v @ world[:3, :3].T + world[:3, 3]
            if np.linalg.det(world[:3, :3]) < 0:
                f = f[:, [0, 2, 1]]         # a mirroring node flips the winding (glTF 2.0, 3.7.4)
            verts.append(placed)
            tris.append(f + base)
            vwhere.extend(f"{el} vertex {k}" for k in range(len(v)))
            twhere.extend(f"{el} triangle {k}" for k in range(len(f)))
            base += len(v)
    model = Model(name=name_from_path(path), vertices=np.concatenate(verts).reshape(-1, 3),
                  triangles=np.concatenate(tris).reshape(-1, 3), source=path,
                  vertex_where=vwhere, triangle_where=twhere)
    if len(model.triangles) == 0:
        raise ModelError(path, "the placed meshes hold no triangles")
    return model
