"""The OBJ reader: corner forms, relative indices, fan triangulation and its
refusals, and errors with file:line."""
import numpy as np
import pytest

from mbc_pack.mesh import triangle_areas
from mbc_pack.model import ModelError
from mbc_pack.readers import read_model


def test_forms_and_relative_indices(data):
    m = read_model(data("forms.obj"))
    assert m.name == "forms"
    assert m.vertices.tolist() == [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0.5, 1]]
    assert m.triangles.tolist() == [
        [0, 1, 2],                 # f 1 2 3
        [0, 2, 3],                 # f 1/1 3/3 4/2
        [0, 1, 4],                 # f 1/1/1 2/2/1 5/3/1
        [0, 3, 1],                 # f -5//1 -2//1 -4//1 (5 vertices read)
        [0, 1, 2], [0, 2, 3],      # f -5 -4 -3 -2: a convex quad, fanned
    ]
    # the continued 'v' starts on line 7; the quad's two triangles both cite line 17
    assert m.vertex_where[4].endswith("forms.obj:7")
    assert [w.rsplit(":", 1)[1] for w in m.triangle_where] == ["13", "14", "15", "16", "17", "17"]
    assert m.extras["warnings"] == [m.source + ":18: line elements ('l') are not surfaces: skipped 1 line(s)"]


def test_split_cube_is_read_unmerged(data):
    m = read_model(data("cube_split.obj"))
    assert m.vertices.shape == (24, 3) and m.triangles.shape == (12, 3)
    assert m.triangles[:2].tolist() == [[0, 1, 2], [0, 2, 3]]
    # every triangle counter-clockwise seen from outside: normal along the centroid
    v, t = m.vertices, m.triangles
    normals = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
    assert np.all(np.sum(normals * v[t].mean(axis=1), axis=1) > 0)
    assert "warnings" not in m.extras      # o, mtllib, vn, vt, usemtl, s: ignored silently


def test_collinear_corner_gets_no_flat_triangle(write):
    # a square with an extra vertex in the middle of its first edge: fanning from
    # vertex 1 would make the flat triangle (1, 2, 3); the reader picks another apex
    path = write("pent.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 2 2 0\nv 0 2 0\nf 1 2 3 4 5\n")
    m = read_model(path)
    assert len(m.triangles) == 3
    assert np.all(triangle_areas(m.vertices, m.triangles) > 0.1)
    assert triangle_areas(m.vertices, m.triangles).sum() == pytest.approx(4.0)


def test_slightly_non_planar_quad_is_fanned(write):
    path = write("q.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0.01\nv 0 1 0\nf 1 2 3 4\n")
    assert len(read_model(path).triangles) == 2


def test_concave_polygon_refused(data):
    with pytest.raises(ModelError) as e:
        read_model(data("concave.obj"))
    assert "concave.obj:6: 4-vertex face is not convex (reflex corner at its vertex 4, file vertex 4)" in str(e.value)


def test_non_planar_polygon_refused(data):
    with pytest.raises(ModelError) as e:
        read_model(data("nonplanar.obj"))
    msg = str(e.value)
    assert "nonplanar.obj:6: 4-vertex face is not planar" in msg and "the limit is 2 %" in msg


def test_self_intersecting_polygon_refused(write):
    # a pentagram: every corner turns the same way, but twice around
    pts = [(np.cos(a), np.sin(a), 0) for a in np.radians([90, 234, 18, 162, 306])]
    text = "".join(f"v {x:.6f} {y:.6f} {z}\n" for x, y, z in pts) + "f 1 2 3 4 5\n"
    with pytest.raises(ModelError) as e:
        read_model(write("star.obj", text))
    assert "star.obj:6: 5-vertex face is self-intersecting (its corners turn 2.00 times)" in str(e.value)


def test_out_of_range_index(data):
    with pytest.raises(ModelError) as e:
        read_model(data("bad_index.obj"))
    assert str(e.value).endswith("bad_index.obj:5: face names vertex 9, the file has 3 vertices")


TRI = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"


@pytest.mark.parametrize("text,line,reason", [
    (TRI + "f 1 2 -4\n", 4, "face corner '-4' reaches before the first vertex (3 vertices so far)"),
    (TRI + "f 0 1 2\n", 4, "face corner '0': OBJ indices start at 1"),
    (TRI + "f 1 2\n", 4, "a face needs at least 3 vertices, got 2"),
    (TRI + "f 1 2 x\n", 4, "face corner 'x': 'x' is not an integer index"),
    (TRI + "f 1 2 3/a\n", 4, "face corner '3/a': 'a' is not an integer index"),
    (TRI + "f 1 2 3/1/1/1\n", 4, "face corner '3/1/1/1' has more than 3 '/'-separated parts"),
    ("v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n", 2, "'v' coordinate is 'nan': nan and inf are not allowed"),
    ("v 0 0 0\nv 1 -inf 0\nv 0 1 0\nf 1 2 3\n", 2, "'v' coordinate is '-inf': nan and inf"),
    ("v 0 0 0\nv 1 0 0.0.1\nv 0 1 0\nf 1 2 3\n", 2, "'v' coordinate '0.0.1' is not a number"),
    ("v 0 0\n", 1, "'v' needs 3 coordinates (optionally w, or r g b), got 2 numbers"),
    (TRI + "curv 0 1 1 2\n", 4, "free-form geometry ('curv') is not supported"),
])
def test_bad_lines(write, text, line, reason):
    with pytest.raises(ModelError) as e:
        read_model(write("head.obj", text))
    assert f"head.obj:{line}: {reason}" in str(e.value)


def test_vertices_but_no_faces(write):
    with pytest.raises(ModelError) as e:
        read_model(write("pts.obj", TRI + "vn 0 0 1\n"))
    assert str(e.value).endswith("pts.obj: has 3 vertices but no faces ('f' records)")


def test_no_vertices(write):
    with pytest.raises(ModelError) as e:
        read_model(write("none.obj", "# nothing\ng empty\n"))
    assert str(e.value).endswith("none.obj: no vertices ('v' records)")


def test_unknown_statement_is_a_warning(write):
    m = read_model(write("x.obj", TRI + "frobnicate 1\nf 1 2 3\nfrobnicate 2\n"))
    assert len(m.triangles) == 1
    assert m.extras["warnings"] == [m.source + ":4: unknown OBJ statement 'frobnicate': skipped 2 line(s)"]


def test_vertex_colours_and_w_are_ignored(write):
    m = read_model(write("c.obj", "v 0 0 0 1 0 0\nv 1 0 0 0.5\nv 0 1 0 1 0 0 1\nf 1 2 3\n"))
    assert m.vertices.tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0]]


def test_latin1_comment_is_read(tmp_path):
    path = tmp_path / "l1.obj"
    path.write_bytes(b"# J\xf6rgen\n" + TRI.encode() + b"f 1 2 3\n")
    assert len(read_model(str(path)).triangles) == 1
