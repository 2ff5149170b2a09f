"""The .mbt reader: every record of docs/model-source.md, overlays, and errors
that name file:line and the reason."""
import numpy as np
import pytest

from mbc_pack.model import ModelError
from mbc_pack.readers import read_model
from mbc_pack.readers.mbt import read_mbt

TETRA_GEOMETRY = """v 0 1 0
v -1 -1 1
v 1 -1 1
v 0 -1 -1
f 0 1 2
f 0 2 3
f 0 3 1
f 1 3 2
"""


def test_tetra_example(data):
    m = read_model(data("tetra.mbt"))
    assert m.name == "tetra"
    assert m.vertices.shape == (4, 3) and m.vertices.dtype == np.float64
    assert m.vertices[1].tolist() == [-1.0, -1.0, 1.0]
    assert m.triangles.tolist() == [[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]]
    assert m.triangles.dtype == np.int64
    assert m.centre.tolist() == [0.0, 0.0, 0.0]
    (au,) = m.aus
    assert (au.name, au.attach, au.effect, au.min_pct, au.max_pct, au.stationary_pct) == ("AU26", 0, 1, 0, 100, 0)
    assert au.where.endswith("tetra.mbt:13")
    assert [(e.name, e.entries) for e in m.feps] == [("joy", [("AU26", 30.0)])]
    assert m.feature_points == {"nose_tip": 0}
    assert m.jaw is None
    assert m.vertex_where[0].endswith("tetra.mbt:5") and m.triangle_where[3].endswith("tetra.mbt:12")


def test_project_octa_fixture(repo):
    # The C loader tests' model: every record kind, including jaw and jv.
    m = read_model(f"{repo}/tests/data/octa.mbt")
    assert (len(m.vertices), len(m.triangles), len(m.aus)) == (6, 8, 2)
    assert m.jaw.pivot.tolist() == [0, 0, -1] and m.jaw.axis.tolist() == [1, 0, 0]
    assert m.jaw.max_angle_deg == 20 and m.jaw.vertices == [(5, 1.0), (2, 0.5)]
    assert m.feps[0].entries == [("AU12L", 70.0), ("AU26", 30.0)]
    assert m.feature_points == {"nose_tip": 2, "chin": 5}


def test_forward_references(data):
    m = read_model(data("forward_refs.mbt"))
    assert [a.name for a in m.aus] == ["AU12L", "AU26"]
    assert m.jaw.vertices == [(3, 0.5)]
    assert m.feps[0].entries == [("AU12L", 70.0), ("AU26", 30.0)]
    assert m.feature_points == {"chin": 3}
    assert m.name == "forward_refs"          # no name record: from the file name


def test_errors_cite_reference_line(data):
    with pytest.raises(ModelError) as e:
        read_model(data("bad_ref.mbt"))
    assert str(e.value).endswith("bad_ref.mbt:10: au AU12L effect vertex 9999 does not exist (model has 4 vertices)")


def test_short_face(data):
    with pytest.raises(ModelError) as e:
        read_model(data("bad_face.mbt"))
    assert str(e.value).endswith("bad_face.mbt:5: 'f' needs 3 vertex indices, got 2")


HEAD = "mbc-model-source 1\n"

BAD = [
    # (text after the header, line, reason)
    ("vertex 0 0 0\n", 2, "unknown record 'vertex'"),
    ("v 0 0\n", 2, "'v' needs 3 coordinates x y z, got 2"),
    ("f 0 1 2 3\n", 2, "'f' needs 3 vertex indices, got 4"),
    ("v 0 nan 0\n", 2, "'v' coordinate is 'nan': nan and inf are not allowed"),
    ("v 0 1e999 0\n", 2, "nan and inf are not allowed"),
    ("v 0 0,5 0\n", 2, "'v' coordinate '0,5' is not a number"),
    ("f 0 -1 2\n", 2, "'f' vertex index '-1' is not a non-negative integer"),
    ("f 0 1.0 2\n", 2, "'f' vertex index '1.0' is not a non-negative integer"),
    ("au 12L 0 1 0 100 0\n", 2, "bad AU name '12L'"),
    ("au AU26 0 1 0 inf 0\n", 2, "nan and inf are not allowed"),
    ("au AU26 0 1 0 100\n", 2, "'au' needs 6 fields NAME attach effect min max stationary (and optionally rings=N), got 5"),
    ("name abcdefghijklmnopq\n", 2, "bad model name 'abcdefghijklmnopq'"),
    ("name my-head\n", 2, "bad model name 'my-head'"),
    ("name a\nname b\n", 3, "second 'name' record (the first is at line 2)"),
    ("centre 0 0 0\ncentre 1 1 1\n", 3, "second 'centre' record"),
    ("mbc-model-source 1\n", 2, "second 'mbc-model-source' record"),
    ("jv 0 1.5\n", 2, "jaw vertex 0 weight 1.5 is outside 0..1"),
    ("fp bad-name 0\n", 2, "bad feature point name 'bad-name'"),
]


@pytest.mark.parametrize("body,line,reason", BAD)
def test_bad_records(write, body, line, reason):
    path = write("head.mbt", HEAD + body + TETRA_GEOMETRY)
    with pytest.raises(ModelError) as e:
        read_model(path)
    assert f"head.mbt:{line}: " in str(e.value)
    assert reason in str(e.value)


REF_ERRORS = [
    ("au AU12L 0 1 60 150 100\nau AU12L 0 2 60 150 100\n", 3, "duplicate AU name AU12L (first defined at"),
    ("fep joy AU99 30\n", 2, "fep joy names AU AU99, which no 'au' record defines"),
    ("au AU26 0 1 0 100 0\nfep joy AU26 30\nfep joy AU26 40\n", 4, "fep joy names AU26 twice"),
    ("jv 1 1\n", 2, "'jv' record but no 'jaw' record"),
    ("jaw 0 0 0 1 0 0 20\njv 1 1\njv 1 0.5\n", 4, "jaw vertex 1 is listed twice"),
    ("jaw 0 0 0 1 0 0 20\njv 4 1\n", 3, "jaw vertex 4 does not exist (model has 4 vertices)"),
    ("fp chin 4\n", 2, "fp chin vertex 4 does not exist (model has 4 vertices)"),
    ("fp chin 1\nfp chin 2\n", 3, "duplicate feature point chin"),
    ("f 0 1 7\n", 2, "face vertex 7 does not exist (model has 4 vertices)"),
    # two problems: the first in the file is reported, whatever its kind
    ("au AU1L 0 1 50 120 100\nfp chin 9\nau AU2L 0 8 50 120 100\n", 3, "fp chin vertex 9 does not exist"),
]


@pytest.mark.parametrize("body,line,reason", REF_ERRORS)
def test_reference_errors(write, body, line, reason):
    path = write("head.mbt", HEAD + body + TETRA_GEOMETRY)
    with pytest.raises(ModelError) as e:
        read_model(path)
    assert f"head.mbt:{line}: {reason}" in str(e.value)


@pytest.mark.parametrize("text,where,reason", [
    ("", "empty.mbt", "no 'mbc-model-source 1' record"),
    ("# only a comment\n", "empty.mbt", "no 'mbc-model-source 1' record"),
    ("v 0 0 0\n", "empty.mbt:1", "the first record must be 'mbc-model-source 1', got 'v'"),
    ("mbc-model-source 2\n", "empty.mbt:1", "format version '2' is not supported"),
    ("mbc-model-source 1\nname x\n", "empty.mbt", "no 'v' records"),
    ("mbc-model-source 1\nv 0 0 0\nv 1 0 0\n", "empty.mbt", "has 2 vertices but no 'f' records"),
])
def test_file_level_errors(write, text, where, reason):
    path = write("empty.mbt", text)
    with pytest.raises(ModelError) as e:
        read_model(path)
    assert f"{where}: " in str(e.value) and reason in str(e.value)


def test_comments_tabs_and_blank_lines(write):
    path = write("c.mbt", "mbc-model-source 1   # header\n\n\t\nname\tc # tab separated\n" + TETRA_GEOMETRY)
    m = read_model(path)
    assert m.name == "c" and len(m.triangles) == 4


# ---- overlays ----------------------------------------------------------------------------

OVERLAY = """mbc-model-source 1
name cubeanim
centre 0 0.5 0
au AU12L 0 6 60 150 100
au AU26 1 7 0 100 0
jaw 0 0 -1 1 0 0 15
jv 7 1
jv 6 0.25
fep joy AU12L 70
fep joy AU26 30
fp corner 23
"""


def test_overlay_on_obj(data, write):
    base = read_model(data("cube_split.obj"))
    m = read_model(data("cube_split.obj"), overlay=write("anim.mbt", OVERLAY))
    assert m.name == "cubeanim"
    assert np.array_equal(m.vertices, base.vertices) and np.array_equal(m.triangles, base.triangles)
    assert [(a.name, a.attach, a.effect) for a in m.aus] == [("AU12L", 0, 6), ("AU26", 1, 7)]
    assert m.aus[0].where.endswith("anim.mbt:4")
    assert m.jaw.vertices == [(7, 1.0), (6, 0.25)] and m.jaw.max_angle_deg == 15
    assert m.centre.tolist() == [0, 0.5, 0]
    assert m.feature_points == {"corner": 23}
    assert m.source.endswith("cube_split.obj")          # geometry messages name the base file
    assert m.extras["overlays"][0].endswith("anim.mbt")


def test_overlay_does_not_change_base(data, write):
    base = read_model(data("tetra.mbt"))
    m = read_mbt(write("o.mbt", "mbc-model-source 1\nau AU1L 0 2 50 120 100\n"), base=base)
    assert [a.name for a in m.aus] == ["AU26", "AU1L"]
    assert [a.name for a in base.aus] == ["AU26"]


@pytest.mark.parametrize("body,line,reason", [
    ("v 0 0 0\n", 2, "an overlay may not hold 'v' records: the geometry comes from the base model"),
    ("f 0 1 2\n", 2, "an overlay may not hold 'f' records"),
    ("au AU12L 0 24 60 150 100\n", 2, "au AU12L effect vertex 24 does not exist (base model"),
    ("fp corner 99\n", 2, "has 24 vertices)"),
])
def test_overlay_errors(data, write, body, line, reason):
    path = write("o.mbt", HEAD + body)
    with pytest.raises(ModelError) as e:
        read_model(data("cube_split.obj"), overlay=path)
    assert f"o.mbt:{line}: " in str(e.value) and reason in str(e.value)


def test_overlay_name_clashes_with_base(data, write):
    path = write("o.mbt", HEAD + "au AU26 0 2 0 100 0\n")
    with pytest.raises(ModelError) as e:
        read_model(data("tetra.mbt"), overlay=path)
    assert "o.mbt:2: AU AU26 is already defined by the base model" in str(e.value)


def test_overlay_must_be_mbt(data):
    with pytest.raises(ModelError) as e:
        read_model(data("tetra.mbt"), overlay=data("cube_split.obj"))
    assert "cube_split.obj: an overlay must be an .mbt model source" in str(e.value)


def test_unknown_extension(write):
    path = write("head.stl", "solid x\n")
    with pytest.raises(ModelError) as e:
        read_model(path)
    assert "head.stl: unknown model file extension '.stl'" in str(e.value)


def test_missing_file(tmp_path):
    with pytest.raises(ModelError) as e:
        read_model(str(tmp_path / "nope.mbt"))
    assert "nope.mbt: cannot read" in str(e.value)


def test_au_rings_field(tmp_path):
    """An optional rings=N overrides the packer's spread for one AU; anything else is refused."""
    base = "mbc-model-source 1\nname t\nv 0 1 0\nv -1 -1 1\nv 1 -1 1\nv 0 -1 -1\nf 0 1 2\nf 0 2 3\nf 0 3 1\nf 1 3 2\n"
    good = tmp_path / "good.mbt"
    good.write_text(base + "au AU45L 0 1 20 100 100 rings=4\nau AU12L 0 2 60 150 100\n")
    m = read_model(str(good))
    assert [a.rings for a in m.aus] == [4, None]
    bad = tmp_path / "bad.mbt"
    bad.write_text(base + "au AU45L 0 1 20 100 100 rings=9\n")
    with pytest.raises(ModelError) as e:
        read_model(str(bad))
    assert "bad.mbt:11" in str(e.value) and "rings=N" in str(e.value)


def test_shade_records(tmp_path):
    """'shade INDEX VALUE' darkens a vertex's lighting (0..1); written to SHAD, read back as bytes."""
    from mbc_pack.mbm import pack, unpack
    from mbc_pack.mbt_writer import to_mbt
    from mbc_pack.validate import validate
    base = "mbc-model-source 1\nname t\nv 0 1 0\nv -1 -1 1\nv 1 -1 1\nv 0 -1 -1\nf 0 1 2\nf 0 2 3\nf 0 3 1\nf 1 3 2\n"
    good = tmp_path / "good.mbt"
    good.write_text(base + "shade 3 0.3\nshade 1 0\n")
    m = read_model(str(good))
    assert m.shades == {3: 0.3, 1: 0.0}
    validate(m)
    packed = unpack(pack(m))
    assert packed.sections[b"SHAD"][1] == bytes([255, 0, 255, 77])
    again = tmp_path / "again.mbt"
    again.write_text(to_mbt(m))
    assert read_model(str(again)).shades == {1: 0.0, 3: 0.3}
    # a fully lit model writes no SHAD section
    plain = tmp_path / "plain.mbt"
    plain.write_text(base + "shade 2 1\n")
    m2 = read_model(str(plain))
    validate(m2)
    assert b"SHAD" not in unpack(pack(m2)).sections
    for body, reason in (("shade 2 1.5\n", "outside 0..1"), ("shade 9 0.5\n", "does not exist"),
                         ("shade 2 0.5\nshade 2 0.4\n", "listed twice")):
        bad = tmp_path / "bad.mbt"
        bad.write_text(base + body)
        with pytest.raises(ModelError) as e:
            read_model(str(bad))
        assert "bad.mbt:11" in str(e.value) or "bad.mbt:12" in str(e.value)
        assert reason in str(e.value)
