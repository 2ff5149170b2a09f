"""Reader of the project's model source format (.mbt, docs/model-source.md).

A base file holds geometry and animation; an overlay (read_mbt(path, base=model))
holds only animation records whose indices refer to the base model's vertices, so a
foreign mesh (CANDIDE, a glTF scan) gets our AUs without being rewritten.
Vertex and AU references may point forward, so they are checked once the whole
file is read, but each error still cites the line of the reference.
Semantic checks that do not need the line (AU ranges, rest lengths, FEP clamping)
are left to validate.py, which sees every format.
"""
from __future__ import annotations

import re

import copy
from typing import Dict, List, Optional, Tuple

import numpy as np

from ..model import ActionUnit, Expression, Jaw, Model, ModelError
from ._common import at, check_name, name_from_path, parse_float, parse_floats, parse_index, read_lines

FORMAT_VERSION = "1"

# record -> (field count, what the fields are: "'f' needs 3 vertex indices, got 2")
_RECORDS: Dict[str, Tuple[int, str]] = {
    "mbc-model-source": (1, "a format version"),
    "name": (1, "a NAME"),
    "centre": (3, "3 coordinates x y z"),
    "v": (3, "3 coordinates x y z"),
    "f": (3, "3 vertex indices"),
    "au": (6, "6 fields NAME attach effect min max stationary (and optionally rings=N)"),
    "jaw": (7, "7 fields px py pz ax ay az max_deg"),
    "jv": (2, "2 fields index weight"),
    "fep": (3, "3 fields NAME AU pct"),
    "fp": (2, "2 fields NAME index"),
    "shade": (2, "2 fields index value"),
}
_ONCE = ("name", "centre", "jaw")          # records that may appear at most once
_GEOMETRY = ("v", "f")                     # records an overlay may not hold


class _Reader:
    def __init__(self, path: str, base: Optional[Model]):
        self.path = path
        self.base = base
        self.vertices: List[Tuple[float, float, float]] = []
        self.vertex_where: List[str] = []
        self.triangles: List[Tuple[int, int, int]] = []
        self.triangle_where: List[str] = []
        self.aus: List[ActionUnit] = []
        self.au_where: Dict[str, str] = {}
        self.jaw: Optional[Jaw] = None
        self.jaw_vertices: List[Tuple[int, float]] = []
        self.jv_where: Dict[int, str] = {}
        self.first_jv_line = 0
        self.feps: Dict[str, Expression] = {}
        self.fep_entry_where: Dict[Tuple[str, str], str] = {}
        self.fps: Dict[str, int] = {}
        self.shades: Dict[int, float] = {}
        self.shade_where: Dict[int, str] = {}
        self.fp_where: Dict[str, str] = {}
        self.name: Optional[str] = None
        self.centre: Optional[np.ndarray] = None
        self.once_line: Dict[str, int] = {}
        # (line, vertex index, what) and (line, fep, AU) checked after the whole file
        self.vertex_refs: List[Tuple[int, int, str]] = []
        self.au_refs: List[Tuple[int, str, str]] = []

    # ---- reading ------------------------------------------------------------
    def read(self) -> None:
        seen_header = False
        for lineno, raw in enumerate(read_lines(self.path), start=1):
            toks = raw.split("#", 1)[0].split()
            if not toks:
                continue
            where = at(self.path, lineno)
            rec, fields = toks[0], toks[1:]
            if rec not in _RECORDS:
                raise ModelError(where, f"unknown record '{rec}'")
            if not seen_header and rec != "mbc-model-source":
                raise ModelError(where, f"the first record must be 'mbc-model-source {FORMAT_VERSION}', got '{rec}'")
            count, what = _RECORDS[rec]
            if len(fields) != count and not (rec == "au" and len(fields) == count + 1):
                raise ModelError(where, f"'{rec}' needs {what}, got {len(fields)}")
            if rec == "mbc-model-source":
                if seen_header:
                    raise ModelError(where, "second 'mbc-model-source' record")
                if fields[0] != FORMAT_VERSION:
                    raise ModelError(where, f"format version '{fields[0]}' is not supported (this reader reads {FORMAT_VERSION})")
                seen_header = True
                continue
            if self.base is not None and rec in _GEOMETRY:
                raise ModelError(where, f"an overlay may not hold '{rec}' records: the geometry comes from "
                                        f"the base model {self.base.source}")
            if rec in _ONCE:
                if rec in self.once_line:
                    raise ModelError(where, f"second '{rec}' record (the first is at line {self.once_line[rec]})")
                self.once_line[rec] = lineno
            getattr(self, "_rec_" + rec.replace("-", "_"))(lineno, where, fields)
        if not seen_header:
            raise ModelError(self.path, f"no 'mbc-model-source {FORMAT_VERSION}' record (empty file?)")

    def _rec_name(self, lineno, where, f):
        self.name = check_name(f[0], where, "model")

    def _rec_centre(self, lineno, where, f):
        self.centre = np.array(parse_floats(f, where, "'centre' coordinate"), dtype=np.float64)

    def _rec_v(self, lineno, where, f):
        self.vertices.append(parse_floats(f, where, "'v' coordinate"))
        self.vertex_where.append(where)

    def _rec_f(self, lineno, where, f):
        tri = tuple(parse_index(t, where, "'f' vertex index") for t in f)
        for i in tri:
            self.vertex_refs.append((lineno, i, "face vertex"))
        self.triangles.append(tri)
        self.triangle_where.append(where)

    def _rec_au(self, lineno, where, f):
        name = check_name(f[0], where, "AU")
        if name in self.au_where:
            raise ModelError(where, f"duplicate AU name {name} (first defined at {self.au_where[name]})")
        if self.base is not None and any(a.name == name for a in self.base.aus):
            raise ModelError(where, f"AU {name} is already defined by the base model {self.base.source}")
        attach = parse_index(f[1], where, f"au {name} attach vertex")
        effect = parse_index(f[2], where, f"au {name} effect vertex")
        lo, hi, stat = parse_floats(f[3:6], where, f"au {name} amplitude")
        rings = None
        if len(f) == 7:
            m = re.fullmatch(r"rings=([0-8])", f[6])
            if not m:
                raise ModelError(where, f"au {name}: 7th field must be rings=N with N in 0..8, got '{f[6]}'")
            rings = int(m.group(1))
        self.vertex_refs.append((lineno, attach, f"au {name} attach vertex"))
        self.vertex_refs.append((lineno, effect, f"au {name} effect vertex"))
        self.aus.append(ActionUnit(name, attach, effect, lo, hi, stat, where=where, rings=rings))
        self.au_where[name] = where

    def _rec_jaw(self, lineno, where, f):
        if self.base is not None and self.base.jaw is not None:
            raise ModelError(where, f"the base model {self.base.source} already has a jaw")
        vals = parse_floats(f, where, "'jaw' field")
        self.jaw = Jaw(pivot=np.array(vals[0:3]), axis=np.array(vals[3:6]), max_angle_deg=vals[6], where=where)

    def _vertex_fraction(self, lineno, where, f, record, label, value_word, seen):
        """'RECORD index value': a vertex named once per record kind, a value in 0..1."""
        index = parse_index(f[0], where, f"'{record}' vertex index")
        value = parse_float(f[1], where, f"'{record}' {value_word}")
        if not 0.0 <= value <= 1.0:
            raise ModelError(where, f"{label} {index} {value_word} {f[1]} is outside 0..1")
        if index in seen:
            raise ModelError(where, f"{label} {index} is listed twice (first at {seen[index]})")
        seen[index] = where
        self.vertex_refs.append((lineno, index, label))
        return index, value

    def _rec_jv(self, lineno, where, f):
        index, weight = self._vertex_fraction(lineno, where, f, "jv", "jaw vertex", "weight", self.jv_where)
        self.first_jv_line = self.first_jv_line or lineno
        self.jaw_vertices.append((index, weight))

    def _rec_fep(self, lineno, where, f):
        name = check_name(f[0], where, "FEP")
        au = check_name(f[1], where, "AU")
        pct = parse_float(f[2], where, f"fep {name} {au} percent")
        if name not in self.feps:
            if self.base is not None and any(e.name == name for e in self.base.feps):
                raise ModelError(where, f"FEP {name} is already defined by the base model {self.base.source}")
            self.feps[name] = Expression(name, where=where)
        if (name, au) in self.fep_entry_where:
            raise ModelError(where, f"fep {name} names {au} twice (first at {self.fep_entry_where[(name, au)]})")
        self.fep_entry_where[(name, au)] = where
        self.feps[name].entries.append((au, pct))
        self.au_refs.append((lineno, name, au))

    def _rec_fp(self, lineno, where, f):
        name = check_name(f[0], where, "feature point")
        if name in self.fp_where:
            raise ModelError(where, f"duplicate feature point {name} (first defined at {self.fp_where[name]})")
        if self.base is not None and name in self.base.feature_points:
            raise ModelError(where, f"feature point {name} is already defined by the base model {self.base.source}")
        index = parse_index(f[1], where, f"fp {name} vertex")
        self.vertex_refs.append((lineno, index, f"fp {name} vertex"))
        self.fps[name] = index
        self.fp_where[name] = where

    def _rec_shade(self, lineno, where, f):
        index, value = self._vertex_fraction(lineno, where, f, "shade", "shaded vertex", "shade", self.shade_where)
        self.shades[index] = value

    # ---- references, once the whole file is known ---------------------------
    def resolve(self) -> None:
        if self.base is None:
            n = len(self.vertices)
            has = f"model has {n} vertices"
        else:
            n = len(self.base.vertices)
            has = f"base model {self.base.source} has {n} vertices"
        known_aus = set(self.au_where) | {a.name for a in (self.base.aus if self.base else [])}
        problems = []
        for lineno, index, what in self.vertex_refs:
            if index >= n:
                problems.append((lineno, f"{what} {index} does not exist ({has})"))
        for lineno, fep, au in self.au_refs:
            if au not in known_aus:
                problems.append((lineno, f"fep {fep} names AU {au}, which no 'au' record defines"))
        if self.jaw_vertices and self.jaw is None and (self.base is None or self.base.jaw is None):
            problems.append((self.first_jv_line, "'jv' record but no 'jaw' record"))
        if problems:
            lineno, reason = min(problems, key=lambda p: p[0])   # the first one in the file
            raise ModelError(at(self.path, lineno), reason)
        if self.base is None:
            if not self.vertices:
                raise ModelError(self.path, "no 'v' records (an overlay of animation records is read with a base model)")
            if not self.triangles:
                raise ModelError(self.path, f"has {len(self.vertices)} vertices but no 'f' records")

    # ---- the Model ------------------------------------------------------------
    def model(self) -> Model:
        if self.base is None:
            m = Model(name=self.name or name_from_path(self.path),
                      vertices=np.array(self.vertices, dtype=np.float64).reshape(-1, 3),
                      triangles=np.array(self.triangles, dtype=np.int64).reshape(-1, 3),
                      source=self.path,
                      vertex_where=self.vertex_where, triangle_where=self.triangle_where)
        else:
            m = copy.deepcopy(self.base)
            m.extras.setdefault("overlays", []).append(self.path)
            if self.name is not None:
                m.name = self.name
        m.aus.extend(self.aus)
        if self.jaw is not None:
            m.jaw = self.jaw
        if m.jaw is not None:
            m.jaw.vertices.extend(self.jaw_vertices)
            _check_jaw_unique(m.jaw, self.jv_where)
        m.feps.extend(self.feps.values())
        m.feature_points.update(self.fps)
        m.shades.update(self.shades)
        if self.centre is not None:
            m.centre = self.centre
        return m


def _check_jaw_unique(jaw: Jaw, jv_where: Dict[int, str]) -> None:
    """An overlay's jv may repeat a jaw vertex the base model already lists."""
    seen = set()
    for index, _ in jaw.vertices:
        if index in seen:
            raise ModelError(jv_where.get(index, jaw.where), f"jaw vertex {index} is listed twice")
        seen.add(index)


def read_mbt(path: str, base: Optional[Model] = None) -> Model:
    """Read a .mbt model source; with `base`, read it as an overlay of animation
    records on top of that model (a new Model is returned, `base` is not changed)."""
    reader = _Reader(path, base)
    reader.read()
    reader.resolve()
    return reader.model()
