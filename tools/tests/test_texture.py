"""Procedural spherical texture (mbc_pack.texture): convention, ray casting,
regions on an ellipsoid test head and on the generic head, determinism."""
from __future__ import annotations

import os

import numpy as np
import pytest
from PIL import Image

from mbc_pack import texture as T
from mbc_pack.readers import read_model

HERE = os.path.dirname(os.path.abspath(__file__))
GENERIC = os.path.join(HERE, "..", "..", "models", "generic_head.mbt")

# Feature points of the ellipsoid head as (azimuth, elevation) in degrees seen
# from its centre; azimuth > 0 is the head's left (+x). The right side mirrors.
_FP_LEFT = {
    "eye_inner_l": (7, 8), "eye_outer_l": (25, 8), "eye_top_l": (16, 12), "eye_bottom_l": (16, 4),
    "brow_inner_l": (6, 17), "brow_mid_l": (16, 19), "brow_outer_l": (27, 16),
    "nostril_l": (3, -12), "mouth_l": (12, -24), "ear_top_l": (90, 6), "ear_tragus_l": (84, -2),
    "ear_lobe_l": (90, -10), "jaw_l": (60, -40),
}
_FP_MID = {"nose_tip": (0, -8), "nose_bridge": (0, 8), "lip_top": (0, -20), "lip_bottom": (0, -29),
           "chin": (0, -45), "crown": (0, 89)}


def _direction(az: float, el: float) -> np.ndarray:
    a, e = np.radians(az), np.radians(el)
    return np.array([np.cos(e) * np.sin(a), np.sin(e), np.cos(e) * np.cos(a)])


@pytest.fixture(scope="module")
def ellipsoid_head(tmp_path_factory) -> str:
    """A lat-long ellipsoid 'head' (2 units tall) with the generic head's
    feature point names, written as .mbt so the reader is exercised too."""
    ng, nb = 61, 120
    g = np.radians(np.linspace(-90, 90, ng)[1:-1])
    b = np.radians(np.arange(nb) * 360.0 / nb - 180.0)
    G, B = np.meshgrid(g, b, indexing="ij")
    d = np.stack([np.cos(G) * np.sin(B), np.sin(G), np.cos(G) * np.cos(B)], -1).reshape(-1, 3)
    d = np.vstack([d, [[0, 1, 0], [0, -1, 0]]])
    v = d * np.array([0.75, 1.0, 0.85])
    top, bottom, rows = len(v) - 2, len(v) - 1, ng - 2
    f = []
    for i in range(rows - 1):
        for j in range(nb):
            a, c = i * nb + j, i * nb + (j + 1) % nb
            f += [(a, c, c + nb), (a, c + nb, a + nb)]
    for j in range(nb):
        f += [(bottom, (j + 1) % nb, j), (top, (rows - 1) * nb + j, (rows - 1) * nb + (j + 1) % nb)]
    fps = dict(_FP_MID)
    for k, (az, el) in _FP_LEFT.items():
        fps[k] = (az, el)
        fps[k[:-1] + "r"] = (-az, el)
    lines = ["mbc-model-source 1", "name egghead", "centre 0 0 0"]
    lines += ["v %.9f %.9f %.9f" % tuple(p) for p in v]
    lines += ["f %d %d %d" % t for t in f]
    lines += ["fp %s %d" % (k, int(np.argmax(d @ _direction(*ae)))) for k, ae in sorted(fps.items())]
    path = tmp_path_factory.mktemp("tex") / "egghead.mbt"
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def _texel(model, tex, name=None, point=None):
    h, w = tex.shape[:2]
    p = model.vertices[model.feature_points[name]] if point is None else point
    col, row = T.texel_of_point(model, p, w, h)
    return tex[row, col].astype(int)


def _is_skin(c) -> bool:
    r, g, b = c
    return r > 170 and r > g > b and 20 < r - g < 90


def _is_eye(c) -> bool:
    return max(c) < 120 or min(c) > 195          # iris / pupil, or sclera


def _is_lip(c) -> bool:
    return c[0] - c[1] > 65 and c[0] - c[2] > 55


def _is_hair(c) -> bool:
    return max(c) < 110 and c[0] >= c[2]


# ---- the convention ---------------------------------------------------------

def test_convention():
    w, h = 256, 128
    u, v = T.uv_of_direction(np.array([[0, 0, 1], [1, 0, 0], [-1, 0, 0], [0, 1e-9, -1.0]]), w, h)
    assert np.allclose(u[:3], [w / 2, 3 * w / 4, w / 4]) and np.allclose(v[:3], h / 2)
    assert np.isclose(u[3] % w, 0.0) or np.isclose(u[3], w)       # the back is the seam
    assert np.isclose(T.uv_of_direction(np.array([0.0, 1.0, 0.0]), w, h)[1], 0.0)
    uu, vv = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    d = T.direction_of_uv(uu, vv, w, h)
    u2, v2 = T.uv_of_direction(d, w, h)
    assert np.allclose(u2, uu) and np.allclose(v2, vv)


def test_cast_hits_the_surface(ellipsoid_head):
    m = read_model(ellipsoid_head)
    pts, tri = T.cast(m, 96, 48)
    assert (tri >= 0).all()                         # closed mesh: every ray hits
    q = pts / np.array([0.75, 1.0, 0.85])
    assert np.allclose(np.linalg.norm(q, axis=-1), 1.0, atol=0.01)  # on the ellipsoid


# ---- regions -----------------------------------------------------------------

def _check_regions(m, tex):
    f = {k: m.vertices[i] for k, i in m.feature_points.items()}
    assert _is_skin(_texel(m, tex, "nose_tip")), _texel(m, tex, "nose_tip")
    for s in "lr":
        eye = (f[f"eye_top_{s}"] + f[f"eye_bottom_{s}"]) / 2
        assert _is_eye(_texel(m, tex, point=eye)), (s, _texel(m, tex, point=eye))
    mouth = (f["mouth_l"] + f["mouth_r"]) / 2
    for lip in ("lip_top", "lip_bottom"):
        p = 0.6 * f[lip] + 0.4 * mouth                # inside the lip, off its border
        assert _is_lip(_texel(m, tex, point=p)), (lip, _texel(m, tex, point=p))
    assert _is_hair(_texel(m, tex, "crown")), _texel(m, tex, "crown")


def test_regions_ellipsoid(ellipsoid_head):
    m = read_model(ellipsoid_head)
    tex = T.make_texture(m, 256, 128)
    assert tex.shape == (128, 256, 3) and tex.dtype == np.uint8
    _check_regions(m, tex)


@pytest.mark.skipif(not os.path.exists(GENERIC), reason="models/generic_head.mbt not built yet")
def test_regions_generic_head():
    m = read_model(GENERIC)
    _check_regions(m, T.make_texture(m, 256, 128))


# ---- command line -------------------------------------------------------------

def test_cli_size_ppm_and_determinism(ellipsoid_head, tmp_path):
    outs = []
    for k in range(2):
        png = tmp_path / f"tex{k}.png"
        assert T.main([ellipsoid_head, "-o", str(png), "--size", "96x48", "--ppm"]) == 0
        outs.append(png.read_bytes())
        with Image.open(png) as im:
            assert im.size == (96, 48) and im.mode == "RGB"
        ppm = (tmp_path / f"tex{k}.ppm").read_bytes()
        assert ppm.startswith(b"P6\n96 48\n255\n") and len(ppm) == len(b"P6\n96 48\n255\n") + 96 * 48 * 3
    assert outs[0] == outs[1]


def test_cli_rejects_bad_size(ellipsoid_head, tmp_path):
    with pytest.raises(SystemExit):
        T.main([ellipsoid_head, "-o", str(tmp_path / "x.png"), "--size", "256"])
