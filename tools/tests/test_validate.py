"""The validator: merging duplicates (and remapping every reference), dropping
degenerate faces, holes, non-manifold edges, FEP clamping, and the errors."""
import numpy as np
import pytest

from mbc_pack.model import ActionUnit, Expression, Jaw, Model, ModelError
from mbc_pack.readers import read_model
from mbc_pack.validate import _same_cycle, validate

CUBE_V = [(-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1), (-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)]
CUBE_F = [(0, 3, 2), (0, 2, 1), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4),
          (2, 3, 7), (2, 7, 6), (1, 2, 6), (1, 6, 5), (3, 0, 4), (3, 4, 7)]


def cube(faces=CUBE_F, **kw):
    kw.setdefault("centre", np.zeros(3))
    return Model(name="cube", vertices=np.array(CUBE_V, float), triangles=np.array(faces, np.int64),
                 source="cube.test", **kw)


def au(name, attach, effect, lo=50, hi=150, stat=100, where=""):
    return ActionUnit(name, attach, effect, lo, hi, stat, where=where)


def test_closed_cube_is_clean():
    m = cube()
    r = validate(m)
    assert (r.merged_vertices, r.dropped_faces, r.dropped_vertices, r.holes, r.non_manifold_edges) == (0, 0, 0, 0, 0)
    assert r.warnings == []
    assert r.vertex_map.tolist() == list(range(8))


# ---- merging --------------------------------------------------------------------------

def test_split_cube_merges_and_remaps_every_reference(data):
    m = read_model(data("cube_split.obj"), overlay=data("cube_anim.mbt"))
    r = validate(m)
    assert r.merged_vertices == 16
    assert m.vertices.tolist() == [[1, -1, -1], [1, 1, -1], [1, 1, 1], [1, -1, 1],
                                   [-1, -1, -1], [-1, -1, 1], [-1, 1, 1], [-1, 1, -1]]
    assert m.triangles.shape == (12, 3) and m.triangles.max() == 7
    assert (r.holes, r.non_manifold_edges, r.dropped_faces) == (0, 0, 0)
    # references to later copies now name the first copy of their corner
    assert [(a.name, a.attach, a.effect) for a in m.aus] == [("AU12L", 4, 2), ("AU26", 3, 5)]
    assert m.jaw.vertices == [(5, 1.0)]              # three copies of one corner: one entry
    assert m.feature_points == {"corner": 0}
    assert m.jaw.axis.tolist() == [1.0, 0.0, 0.0]   # normalised from (2, 0, 0)
    assert r.vertex_map.tolist() == [0, 1, 2, 3, 4, 5, 6, 7, 7, 6, 2, 1, 4, 0, 3, 5, 5, 3, 2, 6, 4, 7, 1, 0]
    assert len(m.vertex_where) == 8 and m.vertex_where[4].endswith("cube_split.obj:9")
    # the merged faces still come from the lines that wrote them
    assert m.triangle_where[11].endswith("cube_split.obj:38")


def test_near_duplicates_merge_within_tolerance():
    v = np.array(CUBE_V + [(1 + 1e-10, 1, 1)], float)      # diagonal 2*sqrt(3): tol 3.5e-9
    m = Model(name="c", vertices=v, triangles=np.array(CUBE_F + [(8, 7, 4)]), source="n.test", centre=np.zeros(3))
    r = validate(m)
    assert r.merged_vertices == 1 and r.vertex_map[8] == 6
    assert r.dropped_faces == 1                          # (8, 7, 4) became a copy of face (4, 6, 7)


def test_points_further_apart_than_the_tolerance_stay():
    v = np.array(CUBE_V + [(1 + 1e-6, 1, 1)], float)
    m = Model(name="c", vertices=v, triangles=np.array(CUBE_F + [(8, 5, 1)]), source="n.test", centre=np.zeros(3))
    r = validate(m)
    assert r.merged_vertices == 0 and len(m.vertices) == 9


def test_coincident_vertices_with_different_jaw_weights_stay_apart():
    # a slit: vertex 8 is a copy of 6 used by the +z side and moved by the jaw,
    # so the two must be able to part
    faces = list(CUBE_F)
    faces[2:4] = [(4, 5, 8), (4, 8, 7)]
    m = cube(faces=faces)
    m.vertices = np.array(CUBE_V + [CUBE_V[6]], float)
    m.aus = [au("AU26", 0, 8, 0, 100, 0)]
    m.jaw = Jaw(pivot=np.zeros(3), axis=np.array([1.0, 0, 0]), max_angle_deg=20, vertices=[(8, 1.0)])
    r = validate(m)
    assert r.merged_vertices == 0 and len(m.vertices) == 9
    assert any("cube.test: 1 pair(s) of vertices share a position but have different jaw weights: kept apart"
               in w and "vertex 6 and vertex 8" in w for w in r.warnings)


def test_rest_length_zero_after_merge_is_an_error():
    v = np.array(CUBE_V + [CUBE_V[6]], float)
    m = cube(faces=CUBE_F + [(8, 5, 1)])
    m.vertices = v
    m.aus = [au("AU12L", 6, 8, where="head.mbt:40")]
    with pytest.raises(ModelError) as e:
        validate(m)
    assert str(e.value) == "head.mbt:40: au AU12L: attach and effect vertices are at the same position (rest length 0)"


# ---- faces ------------------------------------------------------------------------------

def test_degenerate_and_duplicate_faces_are_dropped():
    v = np.array(CUBE_V + [(0, 0, 0), (0.5, 0.5, 0.5)], float)    # 8 unused, 9 on the diagonal 0-6
    faces = CUBE_F + [(0, 0, 1),      # 12: repeated vertex
                      (0, 6, 9),      # 13: zero area, 0, (0.5,0.5,0.5) and 6 are collinear
                      (4, 5, 6),      # 14: copy of face 2
                      (4, 6, 5)]      # 15: face 2 wound the other way
    m = cube(faces=faces)
    m.vertices = v
    m.triangle_where = [f"t.obj:{10 + k}" for k in range(len(faces))]
    r = validate(m)
    assert r.dropped_faces == 4
    assert m.triangles.tolist() == [list(t) for t in CUBE_F]
    deg = next(w for w in r.warnings if "degenerate" in w)
    assert deg.startswith("cube.test: dropped 2 degenerate face(s): t.obj:22: face 12 repeats a vertex [0, 0, 1]")
    assert "t.obj:23: face 13 has area 0" in deg
    dup = next(w for w in r.warnings if "duplicate" in w)
    assert "t.obj:24: face 14 repeats face 2 (same winding)" in dup
    assert "t.obj:25: face 15 repeats face 2 (opposite winding)" in dup
    assert r.holes == 0 and r.non_manifold_edges == 0
    assert len(m.triangle_where) == 12
    # vertex 8 (unused) is dropped; vertex 9 was only used by the flat face
    assert r.dropped_vertices == 2 and len(m.vertices) == 8


def test_all_faces_degenerate():
    m = Model(name="flat", vertices=np.array([(0, 0, 0), (1, 0, 0), (2, 0, 0)], float),
              triangles=np.array([(0, 1, 2)]), source="flat.obj")
    with pytest.raises(ModelError) as e:
        validate(m)
    assert str(e.value) == "flat.obj: no triangles left after dropping degenerate faces"


# ---- topology ---------------------------------------------------------------------------

def test_open_box_has_one_hole():
    m = cube(faces=CUBE_F[2:])          # the z = -1 side removed
    r = validate(m)
    assert r.holes == 1 and r.non_manifold_edges == 0
    hole = next(w for w in r.warnings if "hole" in w)
    assert hole.startswith("cube.test: 1 boundary loop(s) (holes) with 4 boundary edges")


def test_tube_has_two_holes():
    m = cube(faces=CUBE_F[4:])          # both z sides removed
    assert validate(m).holes == 2


def test_two_holes_touching_at_a_vertex_count_twice():
    # two triangles sharing only vertex 0: a bow tie, its boundary is two loops
    m = Model(name="bow", vertices=np.array([(0, 0, 0), (1, 0, 0), (1, 1, 0), (-1, 0, 0), (-1, -1, 0)], float),
              triangles=np.array([(0, 1, 2), (0, 3, 4)]), source="bow.obj", centre=np.zeros(3))
    assert validate(m).holes == 2


def test_strict_makes_holes_errors():
    with pytest.raises(ModelError) as e:
        validate(cube(faces=CUBE_F[2:]), strict=True)
    assert "cube.test: 1 boundary loop(s) (holes)" in str(e.value)


def _fin():
    """The closed cube with a fin: a third face on edge 0-1."""
    m = cube(faces=CUBE_F + [(0, 1, 8)])
    m.vertices = np.array(CUBE_V + [(0, -3, -1)], float)
    return m


def test_edge_shared_by_three_faces():
    r = validate(_fin())
    # edge 0-1 has three faces; the fin's two outer edges are boundary edges but
    # close no loop of their own
    assert r.non_manifold_edges == 1 and r.holes == 0
    assert any("cube.test: 1 non-manifold edge(s): edge 0-1 used by 3 faces" in w for w in r.warnings)
    with pytest.raises(ModelError) as e:
        validate(_fin(), strict=True)
    assert "cube.test: 1 non-manifold edge(s): edge 0-1 used by 3 faces" == str(e.value)


def test_inconsistent_orientation():
    faces = list(CUBE_F)
    faces[0] = (0, 2, 3)                          # one triangle wound the wrong way
    m = cube(faces=faces)
    r = validate(m)
    # re-wound to agree with its neighbours: a closed, consistent mesh again
    assert r.rewound_faces == 1 and r.non_manifold_edges == 0 and r.holes == 0
    assert _same_cycle(m.triangles[0], np.array(CUBE_F[0]))
    assert any(w.startswith("cube.test: re-wound 1 face(s) so that neighbours agree") and "face 0" in w
               for w in r.warnings)
    assert validate(cube(faces=faces), strict=True).rewound_faces == 1      # a repair, not an error


def test_inward_mesh_turned_outward():
    """A consistent mesh wound inside out (every face clockwise seen from
    outside) faces away from the centre after validation; so does a surface
    that is half right (the majority does not decide: the centre does)."""
    inward = [(a, c, b) for a, b, c in CUBE_F]
    m = cube(faces=inward)
    r = validate(m)
    assert r.rewound_faces == 12 and r.non_manifold_edges == 0
    assert all(_same_cycle(t, np.array(f)) for t, f in zip(m.triangles, CUBE_F))
    mixed = inward[:7] + list(CUBE_F[7:])
    m = cube(faces=mixed)
    assert validate(m).rewound_faces == 7
    assert all(_same_cycle(t, np.array(f)) for t, f in zip(m.triangles, CUBE_F))
    # an outward mesh is left alone
    m = cube()
    assert validate(m).rewound_faces == 0 and m.triangles.tolist() == [list(f) for f in CUBE_F]


def _moebius(n=6, half=0.3):
    """A Moebius strip of n quads (2 triangles each): no consistent orientation."""
    v = []
    for k in range(n):
        t = 2 * np.pi * k / n
        for s in (half, -half):
            v.append((np.cos(t) * (1 + s * np.cos(t / 2)), np.sin(t) * (1 + s * np.cos(t / 2)), s * np.sin(t / 2)))
    top = [2 * k for k in range(n)] + [1]         # after a full turn top and bottom swap
    bot = [2 * k + 1 for k in range(n)] + [0]
    f = []
    for k in range(n):
        a, b, c, d = top[k], top[k + 1], bot[k + 1], bot[k]
        f += [(a, b, c), (a, c, d)]
    return Model(name="strip", vertices=np.array(v), triangles=np.array(f, np.int64), source="strip.test",
                 centre=np.zeros(3))


def test_moebius_strip_cannot_be_oriented():
    m = _moebius()
    before = m.triangles.copy()
    r = validate(m)
    assert r.rewound_faces == 0 and m.triangles.tolist() == before.tolist()
    assert any(w == "strip.test: 1 surface(s) cannot be oriented consistently (a Moebius-like strip): "
                    "left as they are" for w in r.warnings)
    assert r.non_manifold_edges >= 1              # the edge where the twist closes
    with pytest.raises(ModelError):
        validate(_moebius(), strict=True)


# ---- vertices nothing uses ----------------------------------------------------------------

def test_unused_vertices():
    m = cube()
    m.vertices = np.array(CUBE_V + [(5, 5, 5), (6, 6, 6)], float)
    m.vertex_where = [f"u.obj:{k + 1}" for k in range(10)]
    m.feature_points = {"ear_L": 9}
    r = validate(m)
    assert r.dropped_vertices == 1 and len(m.vertices) == 9
    assert m.feature_points == {"ear_L": 8}
    assert r.vertex_map.tolist() == [0, 1, 2, 3, 4, 5, 6, 7, -1, 8]
    assert any(w == "cube.test: dropped 1 vertex(es) used by no face and named by nothing: u.obj:9: vertex 8"
               for w in r.warnings)
    assert any("kept because the animation names them: u.obj:10: vertex 9 (fp ear_L)" in w for w in r.warnings)


# ---- FEPs --------------------------------------------------------------------------------

def test_fep_values_outside_the_range_are_clamped():
    m = cube(aus=[au("AU3L", 0, 6, 80, 110, 100), au("AU1L", 1, 7, 50, 120, 100)],
             feps=[Expression("joy", [("AU3L", 120), ("AU1L", 90)], where="h.mbt:30"),
                   Expression("surprise", [("AU1L", 40)], where="h.mbt:40")])
    r = validate(m)
    assert m.feps[0].entries == [("AU3L", 110.0), ("AU1L", 90.0)]
    assert m.feps[1].entries == [("AU1L", 50.0)]
    clamps = [w for w in r.warnings if "clamped" in w]
    assert clamps == ["h.mbt:30: fep joy: AU3L 120 % is outside AU3L's range 80..110: clamped to 110",
                      "h.mbt:40: fep surprise: AU1L 40 % is outside AU1L's range 50..120: clamped to 50"]


@pytest.mark.parametrize("entries,reason", [
    ([("AU99", 50)], "h.mbt:30: fep joy: names AU AU99, which the model does not define"),
    ([("AU3L", 90), ("AU3L", 95)], "h.mbt:30: fep joy: names AU AU3L twice"),
    ([("AU3L", float("nan"))], "h.mbt:30: fep joy: AU3L destination nan is not finite"),
])
def test_bad_fep(entries, reason):
    m = cube(aus=[au("AU3L", 0, 6, 80, 110, 100)], feps=[Expression("joy", entries, where="h.mbt:30")])
    with pytest.raises(ModelError) as e:
        validate(m)
    assert str(e.value) == reason


def test_fep_name_too_long_for_the_packed_format():
    m = cube(aus=[au("AU3L", 0, 6)], feps=[Expression("astonishment", [("AU3L", 100)])])
    with pytest.raises(ModelError) as e:
        validate(m)
    assert "cube.test: fep astonishment: bad FEP name" in str(e.value) and "at most 11 characters" in str(e.value)


# ---- AUs, jaw, feature points -------------------------------------------------------------

@pytest.mark.parametrize("unit,reason", [
    (au("AU12L", 3, 3, where="h.mbt:7"), "h.mbt:7: au AU12L: attach and effect are the same vertex 3"),
    (au("AU12L", 0, 8, where="h.mbt:7"), "h.mbt:7: au AU12L: effect vertex 8 does not exist (the model has 8 vertices)"),
    (au("AU12L", -1, 2, where="h.mbt:7"), "h.mbt:7: au AU12L: attach vertex -1 does not exist"),
    (au("AU12L", 0, 6, 100, 150, 90, where="h.mbt:7"),
     "h.mbt:7: au AU12L: needs min <= stationary <= max, got min 100, stationary 90, max 150"),
    (au("AU12L", 0, 6, 50, 2000, 100), "cube.test: au AU12L: amplitudes must lie within -1000..1000 %"),
    (au("AU12L", 0, 6, 50, float("inf"), 100), "cube.test: au AU12L: amplitudes (50, 100, inf) must be finite"),
    (au("AU12Left", 0, 6), "cube.test: au AU12Left: bad AU name"),
])
def test_bad_au(unit, reason):
    with pytest.raises(ModelError) as e:
        validate(cube(aus=[unit]))
    assert str(e.value).startswith(reason)


def test_duplicate_au_names():
    with pytest.raises(ModelError) as e:
        validate(cube(aus=[au("AU1L", 0, 6, where="a:1"), au("AU1L", 1, 7, where="a:2")]))
    assert str(e.value) == "a:2: au AU1L: duplicate AU name (also at a:1)"


def jawed(**kw):
    jaw = dict(pivot=np.zeros(3), axis=np.array([0, 0, 3.0]), max_angle_deg=20, vertices=[(4, 1.0), (5, 0.5)],
               where="h.mbt:50")
    jaw.update(kw)
    return cube(aus=[au("AU26", 0, 6, 0, 100, 0)], jaw=Jaw(**jaw))


def test_jaw_axis_is_normalised():
    m = jawed()
    validate(m)
    assert m.jaw.axis.tolist() == [0.0, 0.0, 1.0]
    assert m.jaw.vertices == [(4, 1.0), (5, 0.5)]


@pytest.mark.parametrize("change,reason", [
    (dict(axis=np.zeros(3)), "h.mbt:50: jaw: axis [0.0, 0.0, 0.0] has no direction"),
    (dict(vertices=[(4, 1.5)]), "h.mbt:50: jaw: jaw vertex 4 weight 1.5 is outside 0..1"),
    (dict(vertices=[(4, 1.0), (4, 0.5)]), "h.mbt:50: jaw: jaw vertex 4 is listed twice"),
    (dict(vertices=[(40, 1.0)]), "h.mbt:50: jaw: jaw vertex entry 0: vertex 40 does not exist"),
    (dict(max_angle_deg=120), "h.mbt:50: jaw: maximum angle 120 degrees is outside 0..90"),
    (dict(pivot=np.array([0, np.nan, 0])), "h.mbt:50: jaw: pivot, axis and angle must be finite"),
])
def test_bad_jaw(change, reason):
    with pytest.raises(ModelError) as e:
        validate(jawed(**change))
    assert str(e.value).startswith(reason)


def test_jaw_needs_au26():
    m = jawed()
    m.aus = []
    with pytest.raises(ModelError) as e:
        validate(m)
    assert str(e.value) == "h.mbt:50: jaw: no au AU26 drives it (add an 'au AU26 ...' record)"


def test_au26_without_jaw_warns():
    r = validate(cube(aus=[au("AU26", 0, 6, 0, 100, 0)]))
    assert any("au AU26 has no jaw record" in w for w in r.warnings)


def test_bad_feature_point():
    with pytest.raises(ModelError) as e:
        validate(cube(feature_points={"chin": 12}))
    assert str(e.value) == "cube.test: fp chin: vertex 12 does not exist (the model has 8 vertices)"


# ---- geometry values and limits ----------------------------------------------------------

def test_nan_vertex_names_file_line_and_element():
    m = cube()
    m.vertices[2, 1] = np.nan
    m.vertex_where = [f"head.obj:{k + 3}" for k in range(8)]
    with pytest.raises(ModelError) as e:
        validate(m)
    assert str(e.value) == "head.obj:5: vertex 2: position [1.0, nan, -1.0] is not finite (1 such vertices)"


def test_out_of_range_triangle_names_the_face():
    m = cube()
    m.triangles[5] = [0, 5, 99]
    with pytest.raises(ModelError) as e:
        validate(m)
    assert str(e.value) == "cube.test: face 5: names vertex 99, the model has 8 vertices"


def test_coordinates_beyond_the_packed_range():
    m = cube()
    m.vertices *= 300
    with pytest.raises(ModelError) as e:
        validate(m)
    assert "cube.test: vertex 0: position [-300.0, -300.0, -300.0] is beyond" in str(e.value)


def test_no_triangles():
    m = Model(name="e", vertices=np.zeros((3, 3)), triangles=np.zeros((0, 3), np.int64), source="e.obj")
    with pytest.raises(ModelError) as e:
        validate(m)
    assert str(e.value) == "e.obj: no triangles"


def grid(n):
    """An n x n vertex grid of 2 (n-1)^2 triangles, all vertices distinct."""
    y, x = np.mgrid[0:n, 0:n]
    v = np.column_stack([x.ravel(), y.ravel(), np.zeros(n * n)]).astype(float) / n
    q = (np.arange(n - 1)[:, None] * n + np.arange(n - 1)[None, :]).ravel()
    t = np.concatenate([np.column_stack([q, q + 1, q + n + 1]), np.column_stack([q, q + n + 1, q + n])])
    return Model(name="grid", vertices=v, triangles=t, source="grid.obj", centre=np.zeros(3))


def test_triangle_limit():
    m = grid(183)                          # 33,489 vertices, 66,248 triangles
    with pytest.raises(ModelError) as e:
        validate(m)
    assert str(e.value) == "grid.obj: 66248 triangles after repair; the receiver takes at most 65,535"


def test_vertex_limit():
    n = 21846                               # 65,538 vertices in separate triangles
    v = np.random.default_rng(1).random((3 * n, 3))
    m = Model(name="soup", vertices=v, triangles=np.arange(3 * n).reshape(-1, 3), source="soup.obj",
              centre=np.zeros(3))
    with pytest.raises(ModelError) as e:
        validate(m)
    assert str(e.value) == "soup.obj: 65538 vertices after repair; the receiver takes at most 65,535"


@pytest.mark.parametrize("field,count,reason", [
    ("aus", 65, "cube.test: 65 AUs; the receiver takes at most 64"),
    ("feps", 33, "cube.test: 33 FEPs; the receiver takes at most 32"),
    ("feature_points", 65, "cube.test: 65 feature points; the receiver takes at most 64"),
])
def test_animation_limits(field, count, reason):
    m = cube()
    if field == "aus":
        m.aus = [au(f"A{k}", 0, 6) for k in range(count)]
    elif field == "feps":
        m.feps = [Expression(f"e{k}", []) for k in range(count)]
    else:
        m.feature_points = {f"p{k}": 0 for k in range(count)}
    with pytest.raises(ModelError) as e:
        validate(m)
    assert str(e.value) == reason


# ---- centre, reader warnings, extras -------------------------------------------------------

def test_default_centre_is_the_bounding_box_centre():
    m = cube(centre=None)
    m.vertices = m.vertices + [0, 1, 2]
    r = validate(m)
    assert m.centre.tolist() == [0.0, 1.0, 2.0]
    assert "cube.test: no centre given: using the bounding-box centre (0, 1, 2)" in r.warnings


def test_reader_warnings_come_first(write):
    m = read_model(write("w.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nf 1 2 3\n"))
    r = validate(m)
    assert r.warnings[0].endswith("w.obj:4: line elements ('l') are not surfaces: skipped 1 line(s)")


def test_vertex_indexed_extras_follow_the_merge():
    faces = list(CUBE_F)
    faces[2] = (4, 5, 8)                          # face 2 uses a copy of vertex 6
    m = cube(faces=faces)
    m.vertices = np.array(CUBE_V + [CUBE_V[6]], float)
    m.extras["units"] = [{"name": "u", "displacements": [(8, 0.0, 1.0, 0.0), (6, 0.0, 2.0, 0.0), (7, 1.0, 0, 0)]}]
    validate(m)
    # 8 merged into 6: its entry now names 6 and the second entry for 6 is dropped
    assert m.extras["units"][0]["displacements"] == [(6, 0.0, 1.0, 0.0), (7, 1.0, 0, 0)]


def test_model_name_must_be_valid():
    m = cube()
    m.name = "my head"
    with pytest.raises(ModelError) as e:
        validate(m)
    assert "cube.test: bad model name 'my head'" in str(e.value)


def test_merged_vertices_keep_the_darker_shade(data):
    m = read_model(data("cube_split.obj"), overlay=data("cube_anim.mbt"))
    m.shades = {8: 0.5, 7: 0.2, 13: 0.9}           # 7 and 8 are one corner (map below), 13 is corner 0
    r = validate(m)
    assert r.vertex_map[7] == r.vertex_map[8] == 7 and r.vertex_map[13] == 0
    assert m.shades == {7: 0.2, 0: 0.9}
