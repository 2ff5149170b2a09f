"""CANDIDE wireframe reader (.wfm, e.g. CANDIDE-3.1.6 by J. Ahlberg).

The format is a list of sections, each opened by a comment header such as
"# VERTEX LIST:". Counted sections hold a count then that many data lines:
  VERTEX LIST            x y z
  FACE LIST              a b c (0-based)
  ANIMATION UNITS LIST   units; each unit: its name as comment line(s), a count,
  SHAPE UNITS LIST         then `vertex dx dy dz` lines
  ANIMATION PARAMETERS   index value
  SHAPE PARAMETERS       index value
GLOBAL MOTION holds 3 lines of 3 numbers; TEXTURE a count then lines whose layout
this reader does not need (kept raw). A count that does not match its lines is an
error, never skipped over. Nothing is converted: CANDIDE's axes already match ours
(see docs/model-import.md). Units are kept in model.extras for tools; the packer
takes its AUs from an .mbt overlay (models/candide3.anim.mbt).
"""
from __future__ import annotations

import re
from typing import Dict, List, Optional, Tuple

import numpy as np

from ..model import Model, ModelError
from ._common import at, name_from_path, parse_float, parse_index, read_lines

_HEADER = re.compile(r"#\s*([A-Z][A-Z ]*[A-Z])\s*:\s*")
_END = re.compile(r"#\s*END OF FILE\s*")

_Line = Tuple[int, str]            # (line number, text)


class _Section:
    """The lines of one section, read front to back; comments are collected so a
    unit can take its name from the comments just before it."""

    def __init__(self, path: str, title: str, lineno: int, lines: List[_Line]):
        self.path, self.title, self.lineno, self.lines = path, title, lineno, lines
        self.pos = 0
        self.comments: List[str] = []

    def next_data(self, what: str) -> Tuple[int, List[str]]:
        while self.pos < len(self.lines):
            lineno, text = self.lines[self.pos]
            self.pos += 1
            stripped = text.strip()
            if not stripped:
                continue
            if stripped.startswith("#"):
                self.comments.append(" ".join(stripped[1:].split()))
                continue
            return lineno, stripped.split("#", 1)[0].split()
        last = max([n for n, t in self.lines if t.strip()], default=self.lineno)
        raise ModelError(at(self.path, last), f"{self.title}: the section ends before {what}")

    def count(self, what: str) -> int:
        lineno, toks = self.next_data(f"the count of {what}")
        if len(toks) != 1:
            raise ModelError(at(self.path, lineno), f"{self.title}: expected the count of {what}, got '{' '.join(toks)}'")
        return parse_index(toks[0], at(self.path, lineno), f"{self.title}: count of {what}")

    def rest(self) -> List[_Line]:
        """Data lines left after the counted content (comments skipped)."""
        out = [(n, t) for n, t in self.lines[self.pos:] if t.strip() and not t.strip().startswith("#")]
        self.pos = len(self.lines)
        return out

    def expect_end(self, what: str) -> None:
        extra = self.rest()
        if extra:
            raise ModelError(at(self.path, extra[0][0]), f"{self.title}: data after the {what} the count announced")


def _split_sections(path: str) -> List[_Section]:
    sections: List[_Section] = []
    current: Optional[Tuple[str, int, List[_Line]]] = None
    for lineno, text in enumerate(read_lines(path), start=1):
        stripped = text.strip()
        if _END.fullmatch(stripped):
            break                          # CANDIDE's last line; anything after it is not read
        header = _HEADER.fullmatch(stripped)
        if header:
            if current:
                sections.append(_Section(path, *current))
            current = (header.group(1), lineno, [])
        elif current:
            current[2].append((lineno, text))
        elif stripped and not stripped.startswith("#"):
            raise ModelError(at(path, lineno), "data before the first section header (e.g. '# VERTEX LIST:')")
    if current:
        sections.append(_Section(path, *current))
    return sections


def _read_vertices(sec: _Section) -> Tuple[np.ndarray, List[str]]:
    n = sec.count("vertices")
    rows, where = [], []
    for k in range(n):
        lineno, toks = sec.next_data(f"vertex {k} of {n}")
        w = at(sec.path, lineno)
        if len(toks) != 3:
            raise ModelError(w, f"vertex {k}: needs 3 coordinates x y z, got {len(toks)}")
        rows.append([parse_float(t, w, f"vertex {k} coordinate") for t in toks])
        where.append(w)
    sec.expect_end(f"{n} vertices")
    return np.array(rows, dtype=np.float64).reshape(-1, 3), where


def _read_faces(sec: _Section) -> Tuple[np.ndarray, List[str]]:
    n = sec.count("faces")
    rows, where = [], []
    for k in range(n):
        lineno, toks = sec.next_data(f"face {k} of {n}")
        w = at(sec.path, lineno)
        if len(toks) != 3:
            raise ModelError(w, f"face {k}: needs 3 vertex indices, got {len(toks)}")
        rows.append([parse_index(t, w, f"face {k} vertex index") for t in toks])
        where.append(w)
    sec.expect_end(f"{n} faces")
    return np.array(rows, dtype=np.int64).reshape(-1, 3), where


def _read_units(sec: _Section, kind: str, refs: List[Tuple[str, str, int]]) -> List[dict]:
    """Units: name from the first comment line before the unit's count, further
    comment lines (CANDIDE's FAP units name their FAPU, e.g. 'MNS') kept as notes.
    Each vertex is appended to `refs` as (where, unit name, vertex) for a range
    check once the vertex count is known."""
    n = sec.count(f"{kind}s")
    units = []
    for k in range(n):
        sec.comments = []
        lineno, toks = sec.next_data(f"{kind} {k} of {n}")
        w = at(sec.path, lineno)
        name = sec.comments[0] if sec.comments else f"{kind} {k}"
        if len(toks) != 1:
            raise ModelError(w, f"{kind} '{name}': expected its count of vertex lines, got '{' '.join(toks)}'")
        lines = parse_index(toks[0], w, f"{kind} '{name}' count")
        disp = []
        for j in range(lines):
            ln, t = sec.next_data(f"line {j + 1} of {lines} of {kind} '{name}'")
            wl = at(sec.path, ln)
            if len(t) != 4:
                raise ModelError(wl, f"{kind} '{name}': needs 'vertex dx dy dz', got {len(t)} fields")
            v = parse_index(t[0], wl, f"{kind} '{name}' vertex")
            dx, dy, dz = (parse_float(x, wl, f"{kind} '{name}' displacement") for x in t[1:])
            disp.append((v, dx, dy, dz))
            refs.append((wl, f"{kind} '{name}'", v))
        units.append({"name": name, "displacements": disp, "notes": sec.comments[1:], "where": w})
    sec.expect_end(f"{n} {kind}s")
    return units


def _read_params(sec: _Section) -> List[Tuple[int, float]]:
    n = sec.count("parameters")
    out = []
    for k in range(n):
        lineno, toks = sec.next_data(f"parameter {k} of {n}")
        w = at(sec.path, lineno)
        if len(toks) != 2:
            raise ModelError(w, f"{sec.title}: needs 'index value', got {len(toks)} fields")
        out.append((parse_index(toks[0], w, "parameter index"), parse_float(toks[1], w, "parameter value")))
    sec.expect_end(f"{n} parameters")
    return out


def _read_global_motion(sec: _Section) -> Dict[str, Tuple[float, ...]]:
    out = {}
    for key in ("rotation", "scale", "translation"):
        lineno, toks = sec.next_data(f"the {key} line")
        w = at(sec.path, lineno)
        if len(toks) != 3:
            raise ModelError(w, f"{sec.title}: the {key} line needs 3 numbers, got {len(toks)}")
        out[key] = tuple(parse_float(t, w, f"{key} value") for t in toks)
    sec.expect_end("rotation, scale and translation lines")
    return out


def read_wfm(path: str) -> Model:
    """Read a CANDIDE .wfm file. Units go to model.extras['candide_animation_units']
    and ['candide_shape_units'] as {name, displacements: [(vertex, dx, dy, dz)], notes, where}."""
    vertices = faces = None
    vertex_where: List[str] = []
    face_where: List[str] = []
    extras: Dict[str, object] = {}
    warnings: List[str] = []
    seen: Dict[str, int] = {}
    unit_refs: List[Tuple[str, str, int]] = []
    for sec in _split_sections(path):
        if sec.title in seen:
            raise ModelError(at(path, sec.lineno), f"second '{sec.title}' section (the first is at line {seen[sec.title]})")
        seen[sec.title] = sec.lineno
        if sec.title == "VERTEX LIST":
            vertices, vertex_where = _read_vertices(sec)
        elif sec.title == "FACE LIST":
            faces, face_where = _read_faces(sec)
        elif sec.title == "ANIMATION UNITS LIST":
            extras["candide_animation_units"] = _read_units(sec, "animation unit", unit_refs)
        elif sec.title == "SHAPE UNITS LIST":
            extras["candide_shape_units"] = _read_units(sec, "shape unit", unit_refs)
        elif sec.title == "ANIMATION PARAMETERS":
            extras["candide_animation_parameters"] = _read_params(sec)
        elif sec.title == "SHAPE PARAMETERS":
            extras["candide_shape_parameters"] = _read_params(sec)
        elif sec.title == "GLOBAL MOTION":
            extras["candide_global_motion"] = _read_global_motion(sec)
        elif sec.title == "TEXTURE":
            n = sec.count("texture entries")
            rest = sec.rest()
            if n == 0 and rest:
                raise ModelError(at(path, rest[0][0]), "TEXTURE: data after a count of 0")
            extras["candide_texture"] = [t for _, t in rest]
        else:
            rest = sec.rest()
            warnings.append(f"{at(path, sec.lineno)}: unknown section '{sec.title}': skipped {len(rest)} data line(s)")
    if vertices is None:
        raise ModelError(path, "no '# VERTEX LIST:' section")
    if faces is None:
        raise ModelError(path, f"has {len(vertices)} vertices but no '# FACE LIST:' section")
    n = len(vertices)
    for k, tri in enumerate(faces):
        for i in tri:
            if i >= n:
                raise ModelError(face_where[k], f"face {k} names vertex {i}, there are {n} vertices")
    for where, unit, v in unit_refs:
        if v >= n:
            raise ModelError(where, f"{unit} moves vertex {v}, there are {n} vertices")
    model = Model(name=name_from_path(path), vertices=vertices, triangles=faces, source=path,
                  vertex_where=vertex_where, triangle_where=face_where, extras=extras)
    if warnings:
        model.extras["warnings"] = warnings
    return model
