"""The CANDIDE .wfm reader on a small fixture, on the real CANDIDE-3.1.6 file
(skipped when ../shared/data is absent), and on broken counts; plus the
CANDIDE animation overlay models/candide3.anim.mbt."""
import csv
import os

import numpy as np
import pytest

from mbc_pack.model import ModelError
from mbc_pack.readers import read_model
from mbc_pack.validate import validate


def test_small_file(data):
    m = read_model(data("small.wfm"))
    assert m.name == "small"
    assert m.vertices.tolist() == [[0, 1, 0], [-1, -1, 1], [1, -1, 1], [0, -1, -1]]
    assert m.triangles.tolist() == [[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]]
    assert m.vertex_where[0].endswith("small.wfm:6") and m.triangle_where[3].endswith("small.wfm:16")
    aus = m.extras["candide_animation_units"]
    assert [u["name"] for u in aus] == ["AUV0 Top raiser (AU1)", "FAP 3 open_jaw"]
    assert aus[0]["displacements"] == [(0, 0.0, 0.1, 0.0)]
    assert aus[1]["displacements"] == [(1, 0.0, -1.0, 0.0), (2, 0.0, -1.0, 0.5)]
    assert aus[1]["notes"] == ["MNS"] and aus[0]["notes"] == []
    sus = m.extras["candide_shape_units"]
    assert [(u["name"], len(u["displacements"])) for u in sus] == [("Head height", 2)]
    assert m.extras["candide_animation_parameters"] == [(0, 0.5)]
    assert m.extras["candide_shape_parameters"] == []
    assert m.extras["candide_global_motion"]["scale"] == (1.0, 1.0, 1.0)
    assert "warnings" not in m.extras


SMALL_HEAD = "# VERTEX LIST:\n3\n0 0 0\n1 0 0\n0 1 0\n# FACE LIST:\n1\n0 1 2\n"


@pytest.mark.parametrize("text,line,reason", [
    (SMALL_HEAD.replace("3\n0 0 0", "4\n0 0 0"), 5, "VERTEX LIST: the section ends before vertex 3 of 4"),
    (SMALL_HEAD.replace("3\n0 0 0", "2\n0 0 0"), 5, "VERTEX LIST: data after the 2 vertices the count announced"),
    (SMALL_HEAD.replace("1 0 0", "1 0"), 4, "vertex 1: needs 3 coordinates x y z, got 2"),
    (SMALL_HEAD.replace("1 0 0", "1 0 nan"), 4, "vertex 1 coordinate is 'nan': nan and inf are not allowed"),
    (SMALL_HEAD.replace("1 0 0", "1 0 0.0.0"), 4, "vertex 1 coordinate '0.0.0' is not a number"),
    (SMALL_HEAD.replace("3\n0 0 0", "three\n0 0 0"), 2, "VERTEX LIST: count of vertices 'three' is not a non-negative integer"),
    (SMALL_HEAD.replace("0 1 2", "0 1 5"), 8, "face 0 names vertex 5, there are 3 vertices"),
    (SMALL_HEAD.replace("0 1 2", "0 1"), 8, "face 0: needs 3 vertex indices, got 2"),
    (SMALL_HEAD + "# ANIMATION UNITS LIST:\n1\n# AUV0 x\n1\n0 0 1\n", 13, "animation unit 'AUV0 x': needs 'vertex dx dy dz', got 3 fields"),
    (SMALL_HEAD + "# ANIMATION UNITS LIST:\n1\n# AUV0 x\n1\n7 0 1 0\n", 13, "animation unit 'AUV0 x' moves vertex 7, there are 3 vertices"),
    (SMALL_HEAD + "# ANIMATION UNITS LIST:\n2\n# AUV0 x\n1\n0 0 1 0\n", 13, "ANIMATION UNITS LIST: the section ends before animation unit 1 of 2"),
    (SMALL_HEAD + "# ANIMATION UNITS LIST:\n1\n# AUV0 x\n2\n0 0 1 0\n", 13, "ANIMATION UNITS LIST: the section ends before line 2 of 2 of animation unit 'AUV0 x'"),
    (SMALL_HEAD + "# SHAPE UNITS LIST:\n1\n# Head\n1 2\n", 12, "shape unit 'Head': expected its count of vertex lines, got '1 2'"),
    (SMALL_HEAD + "# SHAPE PARAMETERS:\n1\n0\n", 11, "SHAPE PARAMETERS: needs 'index value', got 1 fields"),
    (SMALL_HEAD + "# GLOBAL MOTION:\n0 0 0\n1 1\n0 0 0\n", 11, "GLOBAL MOTION: the scale line needs 3 numbers, got 2"),
    (SMALL_HEAD + "# TEXTURE:\n0\nface.png\n", 11, "TEXTURE: data after a count of 0"),
    (SMALL_HEAD + "# VERTEX LIST:\n0\n", 9, "second 'VERTEX LIST' section (the first is at line 1)"),
    ("3\n" + SMALL_HEAD, 1, "data before the first section header"),
])
def test_bad_files(write, text, line, reason):
    with pytest.raises(ModelError) as e:
        read_model(write("c.wfm", text))
    assert f"c.wfm:{line}: {reason}" in str(e.value)


def test_bad_count_fixture(data):
    with pytest.raises(ModelError) as e:
        read_model(data("bad_count.wfm"))
    assert "bad_count.wfm:5: VERTEX LIST: the section ends before vertex 3 of 4" in str(e.value)


def test_missing_sections(write):
    with pytest.raises(ModelError) as e:
        read_model(write("nf.wfm", "# VERTEX LIST:\n1\n0 0 0\n"))
    assert str(e.value).endswith("nf.wfm: has 1 vertices but no '# FACE LIST:' section")
    with pytest.raises(ModelError) as e:
        read_model(write("nv.wfm", "# comment only\n"))
    assert str(e.value).endswith("nv.wfm: no '# VERTEX LIST:' section")


def test_unknown_section_is_a_warning(write):
    m = read_model(write("u.wfm", SMALL_HEAD + "# WRINKLES:\n2\n1 2\n# END OF FILE\nignored\n"))
    assert m.extras["warnings"] == [m.source + ":9: unknown section 'WRINKLES': skipped 2 data line(s)"]


# ---- the real CANDIDE-3.1.6 --------------------------------------------------------------

def test_candide3(shared):
    m = read_model(shared("data/candide3.wfm"))
    assert m.vertices.shape == (113, 3) and m.triangles.shape == (184, 3)
    assert m.vertices[5].tolist() == [0.0, -0.222, 0.21]
    assert m.triangles[0].tolist() == [0, 11, 1] and m.triangles[183].tolist() == [107, 23, 72]
    aus = m.extras["candide_animation_units"]
    sus = m.extras["candide_shape_units"]
    assert len(aus) == 65 and len(sus) == 14
    assert sum(u["name"].startswith("AUV") for u in aus) == 11
    assert sum(u["name"].startswith("FAP") for u in aus) == 54
    jaw = next(u for u in aus if u["name"] == "AUV11 Jaw drop (AU26/27)")
    assert len(jaw["displacements"]) == 12 and jaw["displacements"][0] == (40, 0.0, -0.26, -0.05)
    fap3 = next(u for u in aus if u["name"] == "FAP 3 open_jaw")
    assert fap3["notes"] == ["MNS"] and [d[0] for d in fap3["displacements"]] == [10, 32, 65]
    assert sus[0]["name"] == "Head height" and len(sus[0]["displacements"]) == 16
    assert sus[-1]["name"] == "Chin width" and sus[-1]["displacements"] == [(30, 0.1, 0.0, 0.0), (63, -0.1, 0.0, 0.0)]
    assert m.extras["candide_global_motion"]["translation"] == (0.0, 0.0, 0.0)


def test_candide3_axes(shared):
    """What docs/model-import.md states: y up, the face toward +z, +x = the head's own left."""
    m = read_model(shared("data/candide3.wfm"))
    v = m.vertices
    assert np.argmax(v[:, 2]) == 5                      # the nose tip is the most forward vertex
    assert v[0, 1] == v[:, 1].max() and v[10, 1] == v[:, 1].min()    # crown top, chin bottom
    units = {u["name"]: u for u in m.extras["candide_animation_units"]}
    (corner, dx, _, _), = units["FAP53 stretch_l_cornerlip_o"]["displacements"]
    assert corner == 31 and v[31, 0] > 0 and dx > 0    # MPEG-4 left lip corner at +x, stretches to +x
    (lid, *_), *_ = units["FAP19 close_t_l_eyelid"]["displacements"]
    assert lid == 21 and v[21, 0] > 0


def test_candide3_validates(shared):
    m = read_model(shared("data/candide3.wfm"))
    r = validate(m)
    # duplicates 35-39 of 2-6, 41-43 of 8-10, and the lips' 87/40, 83/81, 84/82 merge; 4 is unused
    assert (r.merged_vertices, r.dropped_vertices) == (11, 1)
    assert m.vertices.shape == (101, 3) and m.triangles.shape == (184, 3)
    assert r.holes == 1                                  # the outer rim; merging closed the mouth
    # CANDIDE's winding is neither ours nor consistent (32 edges run the same way by both
    # faces): re-wound, every face agrees with its neighbours and the mask faces +z
    assert r.non_manifold_edges == 0 and r.rewound_faces == 160
    v, t = m.vertices, m.triangles
    normal_z = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])[:, 2]
    assert np.count_nonzero(normal_z > 0) == 172         # the rest: nose and rim sides
    assert len(m.extras["candide_animation_units"]) == 65
    # units follow the new indices: AUV11 moved vertex 40 first, still the same position
    jaw = next(u for u in m.extras["candide_animation_units"] if u["name"].startswith("AUV11"))
    assert m.vertices[jaw["displacements"][0][0]].tolist() == [0.0, -0.461, 0.124]


# ---- models/candide3.anim.mbt ------------------------------------------------------------

def _table(shared, name):
    with open(shared(f"spec/{name}"), newline="") as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


@pytest.fixture
def candide(shared, repo):
    return read_model(shared("data/candide3.wfm"), overlay=os.path.join(repo, "models", "candide3.anim.mbt"))


def test_overlay_aus_match_the_table(candide, shared):
    table = _table(shared, "au_table.csv")
    assert [a.name for a in candide.aus] == [row["au"] for row in table]
    for au, row in zip(candide.aus, table):
        assert (au.min_pct, au.max_pct, au.stationary_pct) == (
            float(row["min_pct"]), float(row["max_pct"]), float(row["stationary_pct"])), au.name


def test_overlay_references_real_vertices(candide):
    v = candide.vertices
    used = set(candide.triangles.reshape(-1).tolist())
    effects = [au.effect for au in candide.aus]
    assert len(set(effects)) == len(effects)            # no two AUs move the same vertex
    for au in candide.aus:
        assert 0 <= au.attach < 113 and 0 <= au.effect < 113, au.name
        assert au.attach in used and au.effect in used, au.name      # on the surface
        assert np.linalg.norm(v[au.effect] - v[au.attach]) > 0.04, au.name
        side = au.name[-1]
        x = v[au.effect, 0]
        if side == "L":
            assert x > 0, au.name                        # L = the head's own left = +x
        elif side == "R":
            assert x < 0, au.name
        else:
            assert x == 0, au.name
    for index, weight in candide.jaw.vertices:
        assert index in used and 0 < weight <= 1
    for name, index in candide.feature_points.items():
        assert index in used, name


def test_overlay_is_mirror_symmetric(candide):
    v = candide.vertices
    by_name = {a.name: a for a in candide.aus}
    for name, au in by_name.items():
        if name.endswith("L"):
            twin = by_name[name[:-1] + "R"]
            for a, b in ((au.attach, twin.attach), (au.effect, twin.effect)):
                assert np.allclose(v[a] * [-1, 1, 1], v[b]), name


def test_overlay_feps_match_the_table(candide, shared):
    table = _table(shared, "fep_table.csv")
    got = [(f.name, au, pct) for f in candide.feps for au, pct in f.entries]
    assert got == [(r["expression"], r["au"], float(r["pct"])) for r in table]


def test_overlay_validates(candide):
    jaw_position = candide.vertices[40].copy()
    r = validate(candide)
    # the four out-of-range FEP values of the reference tables are clamped
    clamps = [w for w in r.warnings if "clamped" in w]
    assert len(clamps) == 4
    joy = next(f for f in candide.feps if f.name == "joy")
    assert dict(joy.entries)["AU3L"] == 110 and dict(joy.entries)["AU10C"] == 100
    # the lips' coincident pairs differ in jaw weight: kept apart, so the mouth stays open
    assert any("kept apart" in w for w in r.warnings)
    assert r.holes == 2                                  # the rim and the mouth
    assert candide.vertices.shape == (104, 3)
    assert candide.jaw.axis.tolist() == [1.0, 0.0, 0.0] and len(candide.jaw.vertices) == 12
    au25 = next(a for a in candide.aus if a.name == "AU25")
    assert candide.vertices[au25.effect].tolist() == jaw_position.tolist()
