"""Write a Model as .mbt text (docs/model-source.md): converts any input
format into the project's source format, and gives tests the validated
geometry in full float precision."""
from __future__ import annotations

from typing import List

from .model import Model


def _num(x: float) -> str:
    return repr(float(x))            # shortest text that reads back exactly


def to_mbt(model: Model) -> str:
    out: List[str] = ["mbc-model-source 1", f"name {model.name}"]
    if model.centre is not None:
        out.append("centre " + " ".join(_num(c) for c in model.centre))
    out += ["v " + " ".join(_num(c) for c in p) for p in model.vertices]
    out += ["f %d %d %d" % tuple(int(i) for i in t) for t in model.triangles]
    for au in model.aus:
        rings = "" if au.rings is None else f" rings={au.rings}"
        out.append(f"au {au.name} {au.attach} {au.effect} {au.min_pct:g} {au.max_pct:g} {au.stationary_pct:g}{rings}")
    if model.jaw is not None:
        j = model.jaw
        out.append("jaw " + " ".join(_num(c) for c in (*j.pivot, *j.axis, j.max_angle_deg)))
        out += [f"jv {i} {_num(w)}" for i, w in j.vertices]
    for fep in model.feps:
        out += [f"fep {fep.name} {a} {p:g}" for a, p in fep.entries]
    out += [f"fp {n} {i}" for n, i in model.feature_points.items()]
    out += [f"shade {i} {_num(s)}" for i, s in sorted(model.shades.items())]
    return "\n".join(out) + "\n"
