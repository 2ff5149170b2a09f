"""Shared fixtures: paths to the fixture files and to the optional third-party
material in ../shared/data (tests that need it skip when it is absent), and a
builder of small glTF files whose buffers the tests can corrupt."""
from __future__ import annotations

import base64
import json
import os
import struct
import sys

import numpy as np
import pytest

TOOLS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REPO = os.path.dirname(TOOLS)
if TOOLS not in sys.path:
    sys.path.insert(0, TOOLS)

DATA = os.path.join(TOOLS, "tests", "data")
SHARED = os.environ.get("MBC_SHARED_DATA", os.path.join(os.path.dirname(REPO), "shared"))


@pytest.fixture
def data():
    """Path of a fixture file in tests/data."""
    return lambda name: os.path.join(DATA, name)


@pytest.fixture
def repo():
    return REPO


@pytest.fixture
def shared():
    """Path of a file in ../shared (data/ or spec/); skips the test if it is absent."""
    def get(rel):
        path = os.path.join(SHARED, rel)
        if not os.path.exists(path):
            pytest.skip(f"{path} is not available")
        return path
    return get


@pytest.fixture
def write(tmp_path):
    """Write text to tmp_path/name and return the path."""
    def put(name, text):
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        return str(path)
    return put


def gltf_document(primitives, nodes=None, mesh_names=None, positions_dtype=np.float32):
    """A glTF 2.0 document (dict, buffers as one embedded base64 buffer) and its
    binary buffer. primitives: list of meshes, each a list of dicts with
    'positions' (N,3), optional 'indices' (flat), optional 'mode'."""
    blob = bytearray()
    views, accessors, meshes = [], [], []

    def add(array, component, kind):
        array = np.ascontiguousarray(array)
        while len(blob) % 4:
            blob.append(0)
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": array.nbytes})
        blob.extend(array.tobytes())
        acc = {"bufferView": len(views) - 1, "componentType": component,
               "count": int(array.shape[0]), "type": kind}
        if kind == "VEC3":
            finite = array[np.all(np.isfinite(array), axis=1)] if len(array) else array
            acc["min"] = (finite.min(axis=0) if len(finite) else np.zeros(3)).tolist()
            acc["max"] = (finite.max(axis=0) if len(finite) else np.zeros(3)).tolist()
        accessors.append(acc)
        return len(accessors) - 1

    for k, prims in enumerate(primitives):
        out = []
        for p in prims:
            prim = {"attributes": {"POSITION": add(np.asarray(p["positions"], positions_dtype), 5126, "VEC3")}}
            if "indices" in p:
                prim["indices"] = add(np.asarray(p["indices"], np.uint32).reshape(-1), 5125, "SCALAR")
            if "mode" in p:
                prim["mode"] = p["mode"]
            out.append(prim)
        mesh = {"primitives": out}
        if mesh_names and mesh_names[k]:
            mesh["name"] = mesh_names[k]
        meshes.append(mesh)
    if nodes is None:
        nodes = [{"mesh": k} for k in range(len(meshes))]
    doc = {"asset": {"version": "2.0"}, "scene": 0,
           "scenes": [{"nodes": [k for k in range(len(nodes)) if not any(k in n.get("children", []) for n in nodes)]}],
           "nodes": nodes, "meshes": meshes, "bufferViews": views, "accessors": accessors,
           "buffers": [{"byteLength": len(blob)}]}
    return doc, bytes(blob)


def save_gltf(path, doc, blob):
    """.gltf with the buffer embedded as a data URI, or .glb with a BIN chunk."""
    doc = json.loads(json.dumps(doc))
    if str(path).endswith(".glb"):
        js = json.dumps(doc).encode()
        js += b" " * (-len(js) % 4)
        bin_ = blob + b"\0" * (-len(blob) % 4)
        total = 12 + 8 + len(js) + 8 + len(bin_)
        with open(path, "wb") as fh:
            fh.write(b"glTF" + struct.pack("<II", 2, total))
            fh.write(struct.pack("<I", len(js)) + b"JSON" + js)
            fh.write(struct.pack("<I", len(bin_)) + b"BIN\0" + bin_)
    else:
        doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
        with open(path, "w") as fh:
            json.dump(doc, fh)
    return str(path)


@pytest.fixture
def make_gltf(tmp_path):
    """make_gltf(name, primitives, nodes=None, mesh_names=None, edit=None) -> path.
    `edit(doc)` may change the JSON (e.g. a mode) before it is written."""
    def make(name, primitives, nodes=None, mesh_names=None, edit=None):
        doc, blob = gltf_document(primitives, nodes, mesh_names)
        if edit:
            edit(doc)
        return save_gltf(tmp_path / name, doc, blob)
    return make
