"""The glTF reader: files written by trimesh and by hand (conftest.gltf_document),
node placement, and bad files: NaN, out-of-range indices, non-triangle primitives."""
import json

import numpy as np
import pytest
import trimesh

from mbc_pack.model import ModelError
from mbc_pack.readers import read_model
from mbc_pack.validate import validate

TRI = {"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "indices": [0, 1, 2]}
QUAD = {"positions": [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], "indices": [0, 1, 2, 0, 2, 3]}


@pytest.mark.parametrize("kind", ["glb", "gltf"])
def test_trimesh_export_round_trip(tmp_path, kind):
    box = trimesh.creation.box(extents=(2, 2, 2))
    out = trimesh.Scene(box).export(file_type=kind)
    if kind == "glb":
        path = tmp_path / "box.glb"
        path.write_bytes(out)
    else:                                    # model.gltf plus its .bin buffers
        for name, blob in out.items():
            (tmp_path / name).write_bytes(blob)
        path = tmp_path / "model.gltf"
    m = read_model(str(path))
    assert m.vertices.shape == (8, 3) and m.triangles.shape == (12, 3)
    assert np.allclose(np.sort(np.abs(m.vertices), axis=0), 1.0)
    assert m.name == ("box" if kind == "glb" else "model")


@pytest.mark.parametrize("name", ["two.gltf", "two.glb"])
def test_meshes_primitives_and_nodes_are_concatenated(make_gltf, name):
    nodes = [{"mesh": 0, "name": "a"},
             {"mesh": 1, "translation": [10, 0, 0], "children": [2]},
             {"mesh": 0, "scale": [2, 2, 2]}]                       # child: translated then scaled
    path = make_gltf(name, [[TRI, QUAD], [TRI]], nodes=nodes, mesh_names=["Head", None])
    m = read_model(path)
    # node 0: TRI + QUAD of mesh 0; node 1: TRI of mesh 1 at x+10; node 2: mesh 0 scaled 2 at x+10
    assert m.vertices.shape == (3 + 4 + 3 + 3 + 4, 3)
    assert m.triangles.shape == (1 + 2 + 1 + 1 + 2, 3)
    assert m.vertices[7].tolist() == [10, 0, 0]
    assert m.vertices[10:13].tolist() == [[10, 0, 0], [12, 0, 0], [10, 2, 0]]
    assert m.triangles[:3].tolist() == [[0, 1, 2], [3, 4, 5], [3, 5, 6]]   # offsets added
    assert m.vertex_where[4].endswith(f"{name}: mesh 0 'Head' primitive 1 vertex 1")
    assert m.triangle_where[3].endswith(f"{name}: mesh 1 primitive 0 triangle 0")


def test_mirroring_node_keeps_triangles_counter_clockwise(make_gltf):
    path = make_gltf("mirror.gltf", [[TRI]], nodes=[{"mesh": 0, "scale": [-1, 1, 1]}])
    m = read_model(path)
    assert m.vertices[1].tolist() == [-1, 0, 0]
    assert m.triangles.tolist() == [[0, 2, 1]]
    # the mirrored triangle still faces +z, as in the file (glTF 2.0, 3.7.4)
    v = m.vertices[m.triangles[0]]
    assert np.cross(v[1] - v[0], v[2] - v[0])[2] > 0


def test_matrix_node(make_gltf):
    matrix = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1]   # column-major: translate z by 5
    m = read_model(make_gltf("m.gltf", [[TRI]], nodes=[{"mesh": 0, "matrix": matrix}]))
    assert m.vertices[:, 2].tolist() == [5, 5, 5]


def test_triangle_strip_is_read(make_gltf):
    strip = {"positions": QUAD["positions"], "indices": [0, 1, 3, 2], "mode": 5}
    assert read_model(make_gltf("s.gltf", [[strip]])).triangles.shape == (2, 3)


def test_nan_position(make_gltf):
    bad = {"positions": [[0, 0, 0], [np.nan, 0, 0], [0, 1, 0]], "indices": [0, 1, 2]}
    path = make_gltf("nan.glb", [[TRI, bad]], mesh_names=["Head"])
    with pytest.raises(ModelError) as e:
        read_model(path)
    assert "nan.glb: mesh 0 'Head' primitive 1: vertex 1 position [nan, 0.0, 0.0] is not finite" in str(e.value)


def test_out_of_range_index(make_gltf):
    bad = {"positions": TRI["positions"], "indices": [0, 1, 2, 0, 2, 7]}
    path = make_gltf("idx.gltf", [[TRI], [bad]])
    with pytest.raises(ModelError) as e:
        read_model(path)
    assert "idx.gltf: mesh 1 primitive 0: triangle 1 names vertex 7, the primitive has 3 vertices" in str(e.value)


def test_out_of_range_index_crafted_in_buffer(tmp_path):
    # Corrupt the index bytes of a trimesh-written .glb directly.
    box = trimesh.creation.box()
    blob = bytearray(trimesh.Scene(box).export(file_type="glb"))
    js_len = int.from_bytes(blob[12:16], "little")
    doc = json.loads(blob[20:20 + js_len])
    acc = doc["accessors"][doc["meshes"][0]["primitives"][0]["indices"]]
    view = doc["bufferViews"][acc["bufferView"]]
    assert acc["componentType"] == 5125                        # uint32 indices
    start = 20 + js_len + 8 + view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    blob[start + 4 * 5:start + 4 * 6] = (1000).to_bytes(4, "little")   # triangle 1, third corner
    path = tmp_path / "corrupt.glb"
    path.write_bytes(bytes(blob))
    with pytest.raises(ModelError) as e:
        read_model(str(path))
    assert "triangle 1 names vertex 1000, the primitive has 8 vertices" in str(e.value)


@pytest.mark.parametrize("mode,kind", [(0, "points"), (1, "lines"), (2, "line loop"), (3, "line strip"),
                                       (6, "triangle fan"), (9, "mode 9")])
def test_non_triangle_primitives_refused(make_gltf, mode, kind):
    prim = dict(TRI, mode=mode)
    path = make_gltf("p.gltf", [[TRI, prim]], mesh_names=["M"])
    with pytest.raises(ModelError) as e:
        read_model(path)
    assert f"p.gltf: mesh 0 'M' primitive 1: {kind} primitive: only triangles" in str(e.value)


def test_index_count_not_multiple_of_three(make_gltf):
    path = make_gltf("n3.gltf", [[{"positions": TRI["positions"], "indices": [0, 1, 2, 0]}]])
    with pytest.raises(ModelError) as e:
        read_model(path)
    assert "n3.gltf: mesh 0 primitive 0: 4 indices is not a multiple of 3" in str(e.value)


def test_no_meshes(make_gltf):
    def strip(doc):
        doc["meshes"] = []
        doc["nodes"] = [{"name": "empty"}]
    with pytest.raises(ModelError) as e:
        read_model(make_gltf("none.gltf", [[TRI]], edit=strip))
    assert str(e.value).endswith("none.gltf: no meshes")


def test_scene_places_no_mesh(make_gltf):
    def unplace(doc):
        doc["nodes"] = [{"name": "camera"}]
    with pytest.raises(ModelError) as e:
        read_model(make_gltf("np.gltf", [[TRI]], edit=unplace))
    assert "np.gltf: the scene places no mesh" in str(e.value)


def test_missing_position(make_gltf):
    def drop(doc):
        del doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"]
    with pytest.raises(ModelError) as e:
        read_model(make_gltf("nopos.gltf", [[TRI]], edit=drop))
    assert "nopos.gltf: mesh 0 primitive 0: has no valid POSITION accessor" in str(e.value)


def test_required_compression_extension_refused(make_gltf):
    def require(doc):
        doc["extensionsRequired"] = ["KHR_draco_mesh_compression"]
    with pytest.raises(ModelError) as e:
        read_model(make_gltf("d.gltf", [[TRI]], edit=require))
    assert "d.gltf: requires the glTF extension KHR_draco_mesh_compression" in str(e.value)


def test_broken_json_and_magic(tmp_path):
    (tmp_path / "b.gltf").write_text('{"asset": {"version": "2.0"},')
    with pytest.raises(ModelError) as e:
        read_model(str(tmp_path / "b.gltf"))
    assert "b.gltf: the glTF JSON does not parse" in str(e.value)
    (tmp_path / "b.glb").write_bytes(b"NOPE" + bytes(40))
    with pytest.raises(ModelError) as e:
        read_model(str(tmp_path / "b.glb"))
    assert "b.glb: not a binary glTF file" in str(e.value)


def test_gltf_version_1_refused(make_gltf):
    def old(doc):
        doc["asset"]["version"] = "1.0"
    with pytest.raises(ModelError) as e:
        read_model(make_gltf("old.gltf", [[TRI]], edit=old))
    assert "old.gltf: glTF asset version '1.0' (only 2.x is read)" in str(e.value)


def test_lee_perry_smith_scan(shared):
    path = shared("data/LeePerrySmith.glb")
    m = read_model(path)
    assert m.vertices.shape == (9279, 3)
    assert m.triangles.shape == (17684, 3)
    # y up and the face toward +z, as glTF and mbc agree: the nose tip is the
    # most forward vertex, near the midline, above the centre
    tip = m.vertices[np.argmax(m.vertices[:, 2])]
    assert abs(tip[0]) < 0.2 and tip[1] > 0.5
    report = validate(m)
    # 435 vertices are copies (UV seams): merging gives one closed surface
    assert report.merged_vertices == 435
    assert m.vertices.shape == (8844, 3)
    assert m.triangles.shape == (17684, 3)
    assert (report.dropped_faces, report.holes, report.non_manifold_edges, report.rewound_faces) == (0, 0, 0, 0)
