"""Model validation and repair (SPEC 3, design 3.4.1), run on every model
before it is packed, whatever format it came from.

validate(model) repairs the model IN PLACE and returns a Report:
  * refuses what cannot be repaired (ModelError naming the file and element):
    NaN/inf, out-of-range indices, broken AU / jaw / FEP / feature-point
    definitions, and anything beyond the receiver's limits (include/mbc/model.h);
  * merges duplicated vertices (equal positions, or within 1e-9 of the bounding
    box diagonal) into the first of them, rewriting faces and every reference,
    because a displacement at one copy would not reach faces using the other
    (SPEC 3). Coincident vertices with different jaw weights are kept apart:
    they are a seam the jaw opens (CANDIDE's lips);
  * drops degenerate and duplicate faces, and vertices nothing uses;
  * re-winds faces to a consistent orientation, each connected surface facing
    away from the centre (a face wound the other way is culled: a hole);
  * clamps FEP destinations to their AU's range (docs/model-format.md);
  * reports holes and non-manifold edges (errors with strict=True);
  * fills in a default centre (the bounding-box centre).
Warnings name the file and element too; the CLI prints them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np

from .mesh import bbox_diagonal, count_loops, edge_report, merge_map, orient_faces, triangle_areas
from .model import Model, ModelError
from .readers._common import NAME_RE, NAME_RULE

# Receiver limits (include/mbc/model.h, docs/model-format.md).
MAX_VERTICES = 65535
MAX_TRIANGLES = 65535
MAX_AUS = 64
MAX_FEPS = 32
MAX_FEATURE_POINTS = 64
MAX_COORD = 256.0                 # |coordinate| < 256 model units (Q16.16 < 2^24)
MAX_AU_NAME, MAX_FEP_NAME, MAX_FP_NAME = 7, 11, 15
MAX_PCT = 1000.0
MAX_JAW_DEG = 90.0
JAW_AU = "AU26"

MERGE_TOL = 1e-9                  # x bounding-box diagonal
AREA_TOL = 1e-12                  # x diagonal^2
EXAMPLES = 5                      # elements quoted in a summary warning


@dataclass
class Report:
    """What validate() found and changed. vertex_map[i] is the new index of
    input vertex i (-1: dropped), for tools holding their own vertex indices."""
    warnings: List[str] = field(default_factory=list)
    merged_vertices: int = 0
    dropped_vertices: int = 0
    dropped_faces: int = 0
    holes: int = 0
    non_manifold_edges: int = 0
    rewound_faces: int = 0
    vertex_map: Optional[np.ndarray] = None


class _Validator:
    def __init__(self, model: Model, strict: bool, keep_duplicates: bool = False):
        self.m = model
        self.strict = strict
        self.keep_duplicates = keep_duplicates
        self.src = model.source or model.name or "model"
        self.report = Report(warnings=list(model.extras.get("warnings", [])))
        # Input index of each current vertex / face: messages keep citing the input's numbers.
        self.vertex_ids = np.arange(len(model.vertices))
        self.face_ids = np.arange(len(model.triangles))

    # ---- naming elements in messages ---------------------------------------
    def vertex(self, i: int) -> str:
        w = self.m.vertex_where
        return f"{w[i] if i < len(w) and w[i] else self.src}: vertex {self.vertex_ids[i]}"

    def face(self, i: int) -> str:
        w = self.m.triangle_where
        return f"{w[i] if i < len(w) and w[i] else self.src}: face {self.face_ids[i]}"

    def edge(self, a: int, b: int) -> str:
        return f"edge {self.vertex_ids[a]}-{self.vertex_ids[b]}"

    def au_where(self, au) -> str:
        return f"{au.where or self.src}: au {au.name}"

    def warn(self, text: str) -> None:
        self.report.warnings.append(text)

    def problem(self, text: str) -> None:
        """A topology finding: a warning, or an error in strict mode."""
        if self.strict:
            raise ModelError("", text)
        self.warn(text)

    @staticmethod
    def examples(items: List[str]) -> str:
        more = f", ... ({len(items) - EXAMPLES} more)" if len(items) > EXAMPLES else ""
        return "; ".join(items[:EXAMPLES]) + more

    # ---- values --------------------------------------------------------------
    def check_counts(self) -> None:
        m = self.m
        for what, n, limit in (("AUs", len(m.aus), MAX_AUS), ("FEPs", len(m.feps), MAX_FEPS),
                               ("feature points", len(m.feature_points), MAX_FEATURE_POINTS)):
            if n > limit:
                raise ModelError(self.src, f"{n} {what}; the receiver takes at most {limit}")
        if not NAME_RE.fullmatch(m.name or ""):
            raise ModelError(self.src, f"bad model name '{m.name}': {NAME_RULE}")

    def check_geometry(self) -> None:
        m = self.m
        v = np.asarray(m.vertices, dtype=np.float64)
        t = np.asarray(m.triangles)
        if v.ndim != 2 or v.shape[1] != 3:
            raise ModelError(self.src, f"vertices must be an (N, 3) array, got shape {v.shape}")
        if t.size == 0:
            raise ModelError(self.src, "no triangles")
        if t.ndim != 2 or t.shape[1] != 3 or not np.issubdtype(t.dtype, np.integer):
            raise ModelError(self.src, f"triangles must be an (M, 3) integer array, got {t.dtype} {t.shape}")
        bad = np.flatnonzero(~np.all(np.isfinite(v), axis=1))
        if bad.size:
            i = int(bad[0])
            raise ModelError(self.vertex(i), f"position {v[i].tolist()} is not finite ({bad.size} such vertices)")
        big = np.flatnonzero(np.any(np.abs(v) >= MAX_COORD, axis=1))
        if big.size:
            i = int(big[0])
            raise ModelError(self.vertex(i), f"position {v[i].tolist()} is beyond the packed format's "
                                             f"|coordinate| < {MAX_COORD:g} model units; scale the model")
        out = np.flatnonzero(np.any((t < 0) | (t >= len(v)), axis=1))
        if out.size:
            i = int(out[0])
            raise ModelError(self.face(i), f"names vertex {int(t[i][(t[i] < 0) | (t[i] >= len(v))][0])}, "
                                           f"the model has {len(v)} vertices")
        m.vertices, m.triangles = v, t.astype(np.int64)

    def check_index(self, i, where: str, what: str) -> int:
        n = len(self.m.vertices)
        if isinstance(i, (bool, np.bool_)) or not isinstance(i, (int, np.integer)) or not 0 <= i < n:
            raise ModelError(where, f"{what} {i} does not exist (the model has {n} vertices)")
        return int(i)

    def check_aus(self) -> None:
        seen: Dict[str, str] = {}
        for au in self.m.aus:
            where = self.au_where(au)
            if not NAME_RE.fullmatch(au.name) or len(au.name) > MAX_AU_NAME:
                raise ModelError(where, f"bad AU name: {NAME_RULE}, and the packed format holds at most "
                                        f"{MAX_AU_NAME} characters")
            if au.name in seen:
                raise ModelError(where, f"duplicate AU name (also at {seen[au.name]})")
            seen[au.name] = au.where or self.src
            au.attach = self.check_index(au.attach, where, "attach vertex")
            au.effect = self.check_index(au.effect, where, "effect vertex")
            if au.attach == au.effect:
                raise ModelError(where, f"attach and effect are the same vertex {au.attach}")
            pcts = (au.min_pct, au.stationary_pct, au.max_pct)
            if not all(math.isfinite(p) for p in pcts):
                raise ModelError(where, f"amplitudes {pcts} must be finite")
            if not au.min_pct <= au.stationary_pct <= au.max_pct:
                raise ModelError(where, f"needs min <= stationary <= max, got min {au.min_pct:g}, "
                                        f"stationary {au.stationary_pct:g}, max {au.max_pct:g}")
            if max(abs(p) for p in pcts) > MAX_PCT:
                raise ModelError(where, f"amplitudes must lie within -{MAX_PCT:g}..{MAX_PCT:g} %")

    def check_jaw(self) -> None:
        jaw = self.m.jaw
        has_jaw_au = any(a.name == JAW_AU for a in self.m.aus)
        if jaw is None:
            if has_jaw_au:
                self.warn(f"{self.src}: au {JAW_AU} has no jaw record: the jaw AU is not applied as a vector, "
                          f"so it will do nothing")
            return
        where = f"{jaw.where or self.src}: jaw"
        pivot = np.asarray(jaw.pivot, dtype=np.float64).reshape(-1)
        axis = np.asarray(jaw.axis, dtype=np.float64).reshape(-1)
        if pivot.shape != (3,) or axis.shape != (3,):
            raise ModelError(where, "pivot and axis need 3 coordinates each")
        if not (np.all(np.isfinite(pivot)) and np.all(np.isfinite(axis)) and math.isfinite(jaw.max_angle_deg)):
            raise ModelError(where, "pivot, axis and angle must be finite")
        length = float(np.linalg.norm(axis))
        if length < 1e-12:
            raise ModelError(where, f"axis {axis.tolist()} has no direction")
        jaw.pivot, jaw.axis = pivot, axis / length
        if not 0.0 <= jaw.max_angle_deg <= MAX_JAW_DEG:
            raise ModelError(where, f"maximum angle {jaw.max_angle_deg:g} degrees is outside 0..{MAX_JAW_DEG:g}")
        if not has_jaw_au:
            raise ModelError(where, f"no au {JAW_AU} drives it (add an 'au {JAW_AU} ...' record)")
        seen = set()
        checked = []
        for k, (index, weight) in enumerate(jaw.vertices):
            index = self.check_index(index, where, f"jaw vertex entry {k}: vertex")
            if not (math.isfinite(weight) and 0.0 <= weight <= 1.0):
                raise ModelError(where, f"jaw vertex {index} weight {weight} is outside 0..1")
            if index in seen:
                raise ModelError(where, f"jaw vertex {index} is listed twice")
            seen.add(index)
            checked.append((index, float(weight)))
        jaw.vertices = checked
        if not checked:
            self.warn(f"{where}: moves no vertex (no 'jv' records)")

    def check_feature_points(self) -> None:
        for name, index in self.m.feature_points.items():
            where = f"{self.src}: fp {name}"
            if not NAME_RE.fullmatch(name) or len(name) > MAX_FP_NAME:
                raise ModelError(where, f"bad feature point name: {NAME_RULE}, and the packed format holds at "
                                        f"most {MAX_FP_NAME} characters")
            self.m.feature_points[name] = self.check_index(index, where, "vertex")

    def check_feps(self) -> None:
        aus = {a.name: a for a in self.m.aus}
        seen = set()
        for fep in self.m.feps:
            where = f"{fep.where or self.src}: fep {fep.name}"
            if not NAME_RE.fullmatch(fep.name) or len(fep.name) > MAX_FEP_NAME:
                raise ModelError(where, f"bad FEP name: {NAME_RULE}, and the packed format holds at most "
                                        f"{MAX_FEP_NAME} characters")
            if fep.name in seen:
                raise ModelError(where, "duplicate FEP name")
            seen.add(fep.name)
            if not fep.entries:
                self.warn(f"{where}: has no entries")
            names = set()
            clamped = []
            for au_name, pct in fep.entries:
                if au_name not in aus:
                    raise ModelError(where, f"names AU {au_name}, which the model does not define")
                if au_name in names:
                    raise ModelError(where, f"names AU {au_name} twice")
                names.add(au_name)
                if not math.isfinite(pct):
                    raise ModelError(where, f"{au_name} destination {pct} is not finite")
                au = aus[au_name]
                value = min(max(pct, au.min_pct), au.max_pct)
                if value != pct:
                    self.warn(f"{where}: {au_name} {pct:g} % is outside {au_name}'s range "
                              f"{au.min_pct:g}..{au.max_pct:g}: clamped to {value:g}")
                clamped.append((au_name, float(value)))
            fep.entries = clamped

    # ---- repair --------------------------------------------------------------
    def referenced(self) -> Dict[int, str]:
        """Vertex -> the first animation element that names it."""
        m = self.m
        refs: Dict[int, str] = {}
        for au in m.aus:
            refs.setdefault(au.attach, f"au {au.name}")
            refs.setdefault(au.effect, f"au {au.name}")
        if m.jaw is not None:
            for index, _ in m.jaw.vertices:
                refs.setdefault(index, "the jaw")
        for name, index in m.feature_points.items():
            refs.setdefault(index, f"fp {name}")
        return refs

    def remap(self, mapping: np.ndarray) -> None:
        """Rewrite every vertex reference through mapping (old -> new)."""
        m = self.m
        m.triangles = mapping[m.triangles]
        for au in m.aus:
            au.attach, au.effect = int(mapping[au.attach]), int(mapping[au.effect])
        if m.jaw is not None:
            out, seen = [], set()
            for index, weight in m.jaw.vertices:
                new = int(mapping[index])
                if new not in seen:                # merged copies had the same weight
                    seen.add(new)
                    out.append((new, weight))
            m.jaw.vertices = out
        for name in m.feature_points:
            m.feature_points[name] = int(mapping[m.feature_points[name]])
        shades: Dict[int, float] = {}
        for index, value in m.shades.items():
            new = int(mapping[index])
            if new >= 0:                       # merged copies: the darker one
                shades[new] = min(value, shades.get(new, 1.0))
        m.shades = shades
        _remap_extras(m.extras, mapping)
        self.report.vertex_map = mapping if self.report.vertex_map is None else mapping[self.report.vertex_map]

    def merge(self, diag: float) -> List[tuple]:
        m = self.m
        tol = MERGE_TOL * diag
        group = None
        if m.jaw is not None and m.jaw.vertices:
            group = np.zeros(len(m.vertices))
            for index, weight in m.jaw.vertices:
                group[index] = weight
        rep = merge_map(m.vertices, tol, group)
        kept_apart = []
        if group is not None:
            plain = merge_map(m.vertices, tol)
            for i in np.flatnonzero((rep == np.arange(len(rep))) & (plain != np.arange(len(rep)))):
                kept_apart.append((int(rep[plain[i]]), int(i)))
        self.report.merged_vertices = int(np.count_nonzero(rep != np.arange(len(rep))))
        self.remap(rep)
        return kept_apart

    def drop_faces(self, diag: float) -> None:
        m = self.m
        t = m.triangles
        area = triangle_areas(m.vertices, t)
        repeated = (t[:, 0] == t[:, 1]) | (t[:, 1] == t[:, 2]) | (t[:, 0] == t[:, 2])
        flat = ~repeated & (area < AREA_TOL * diag * diag)
        degenerate = repeated | flat
        keep = ~degenerate
        first_of: Dict[tuple, int] = {}
        duplicate: List[str] = []
        for i in np.flatnonzero(keep):
            key = tuple(sorted(t[i].tolist()))
            if key in first_of:
                keep[i] = False
                j = first_of[key]
                same = "same winding" if _same_cycle(t[i], t[j]) else "opposite winding"
                duplicate.append(f"{self.face(int(i))} repeats face {self.face_ids[j]} ({same})")
            else:
                first_of[key] = int(i)
        if degenerate.any():
            items = [f"{self.face(int(i))} " + (f"repeats a vertex {t[i].tolist()}" if repeated[i]
                                               else f"has area {area[i]:.3g}") for i in np.flatnonzero(degenerate)]
            self.warn(f"{self.src}: dropped {len(items)} degenerate face(s): {self.examples(items)}")
        if duplicate:
            self.warn(f"{self.src}: dropped {len(duplicate)} duplicate face(s): {self.examples(duplicate)}")
        self.report.dropped_faces = int(np.count_nonzero(~keep))
        m.triangles = t[keep]
        self.face_ids = self.face_ids[keep]
        if m.triangle_where:
            m.triangle_where = [w for w, k in zip(m.triangle_where, keep) if k]
        if len(m.triangles) == 0:
            raise ModelError(self.src, "no triangles left after dropping degenerate faces")

    def compact(self, kept_apart: List[tuple]) -> None:
        m = self.m
        n = len(m.vertices)
        rep_self = self.report.vertex_map == np.arange(n)   # not merged into another vertex
        used = np.zeros(n, dtype=bool)
        used[m.triangles.reshape(-1)] = True
        refs = self.referenced()
        alive = used.copy()
        lonely = []
        for index, what in sorted(refs.items()):
            if not used[index]:
                alive[index] = True
                lonely.append(f"{self.vertex(index)} ({what})")
        if lonely:
            self.warn(f"{self.src}: {len(lonely)} vertex(es) used by no face are kept because the animation "
                      f"names them: {self.examples(lonely)}")
        unused = [self.vertex(int(i)) for i in np.flatnonzero(~alive & rep_self)]
        if unused:
            self.warn(f"{self.src}: dropped {len(unused)} vertex(es) used by no face and named by nothing: "
                      f"{self.examples(unused)}")
        apart = [f"{self.vertex(a)} and vertex {b}" for a, b in kept_apart if alive[a] and alive[b]]
        if apart:
            self.warn(f"{self.src}: {len(apart)} pair(s) of vertices share a position but have different jaw "
                      f"weights: kept apart (a seam the jaw opens): {self.examples(apart)}")
        self.report.dropped_vertices = int(np.count_nonzero(~alive & rep_self))
        new_index = np.full(n, -1, dtype=np.int64)
        new_index[alive] = np.arange(int(np.count_nonzero(alive)))
        m.vertices = m.vertices[alive]
        self.vertex_ids = self.vertex_ids[alive]
        if m.vertex_where:
            m.vertex_where = [w for w, k in zip(m.vertex_where, alive) if k]
        self.remap(new_index)

    # ---- checks on the repaired mesh ------------------------------------------
    def check_rest_lengths(self, diag: float) -> None:
        v = self.m.vertices
        for au in self.m.aus:
            if au.attach == au.effect or np.linalg.norm(v[au.effect] - v[au.attach]) <= MERGE_TOL * diag:
                raise ModelError(self.au_where(au), "attach and effect vertices are at the same position "
                                                    "(rest length 0)")

    def orient(self) -> None:
        """Re-wind faces to a consistent orientation facing away from the
        centre (mesh.orient_faces): a face wound the other way would be culled
        as a back face and leave a hole."""
        m = self.m
        m.triangles, flipped, bad = orient_faces(m.vertices, m.triangles, m.centre)
        self.report.rewound_faces = int(np.count_nonzero(flipped))
        if flipped.any():
            items = [self.face(int(i)) for i in np.flatnonzero(flipped)]
            self.warn(f"{self.src}: re-wound {len(items)} face(s) so that neighbours agree and each "
                      f"surface faces away from the centre: {self.examples(items)}")
        if bad:
            self.problem(f"{self.src}: {bad} surface(s) cannot be oriented consistently "
                         f"(a Moebius-like strip): left as they are")

    def check_topology(self) -> None:
        t = self.m.triangles
        edges, uses, inconsistent, face_of = edge_report(t)
        boundary = edges[uses == 1]
        self.report.holes = count_loops(boundary)
        if self.report.holes:
            items = [f"{self.edge(a, b)} of {self.face(int(f))}" for (a, b), f in zip(boundary.tolist(), face_of[uses == 1])]
            self.problem(f"{self.src}: {self.report.holes} boundary loop(s) (holes) with {len(boundary)} "
                         f"boundary edges: {self.examples(items)}")
        over = uses > 2
        self.report.non_manifold_edges = int(np.count_nonzero(over) + np.count_nonzero(inconsistent))
        if over.any():
            items = [f"{self.edge(a, b)} used by {u} faces" for (a, b), u in zip(edges[over].tolist(), uses[over])]
            self.problem(f"{self.src}: {len(items)} non-manifold edge(s): {self.examples(items)}")
        if inconsistent.any():
            items = [f"{self.edge(a, b)} at {self.face(int(f))}" for (a, b), f in zip(edges[inconsistent].tolist(),
                                                                                face_of[inconsistent])]
            self.problem(f"{self.src}: {len(items)} edge(s) where the two faces disagree on orientation "
                         f"(one is wound the other way): {self.examples(items)}")

    def check_limits(self) -> None:
        n, t = len(self.m.vertices), len(self.m.triangles)
        if n < 3:
            raise ModelError(self.src, f"{n} vertices after repair; a model needs at least 3")
        if n > MAX_VERTICES:
            raise ModelError(self.src, f"{n} vertices after repair; the receiver takes at most {MAX_VERTICES:,}")
        if t > MAX_TRIANGLES:
            raise ModelError(self.src, f"{t} triangles after repair; the receiver takes at most {MAX_TRIANGLES:,}")

    def centre(self) -> None:
        m = self.m
        if m.centre is None:
            m.centre = (m.vertices.min(axis=0) + m.vertices.max(axis=0)) / 2
            self.warn(f"{self.src}: no centre given: using the bounding-box centre "
                      f"({m.centre[0]:.6g}, {m.centre[1]:.6g}, {m.centre[2]:.6g})")
            return
        c = np.asarray(m.centre, dtype=np.float64).reshape(-1)
        if c.shape != (3,) or not np.all(np.isfinite(c)) or np.any(np.abs(c) >= MAX_COORD):
            raise ModelError(f"{self.src}: centre", f"{c.tolist()} must be 3 finite coordinates below {MAX_COORD:g}")
        m.centre = c

    def run(self) -> Report:
        self.check_counts()
        self.check_geometry()
        self.check_aus()
        self.check_jaw()
        self.check_feature_points()
        self.check_feps()
        diag = bbox_diagonal(self.m.vertices)
        if self.keep_duplicates:
            # The input's own vertex numbering, e.g. to compare with its
            # documentation; SPEC 3 merging is skipped, so say what it would do.
            n = len(self.m.vertices)
            dup = int(np.count_nonzero(merge_map(self.m.vertices, MERGE_TOL * diag) != np.arange(n)))
            if dup:
                self.warn(f"{self.src}: {dup} vertex(es) duplicate another's position: kept "
                          "(--keep-duplicates; SPEC 3 would merge them)")
            self.report.vertex_map = np.arange(n)
            self.drop_faces(diag)
        else:
            kept_apart = self.merge(diag)
            self.drop_faces(diag)
            self.compact(kept_apart)
        self.check_rest_lengths(diag)
        self.centre()                    # (the orientation faces away from it)
        self.orient()
        self.check_topology()
        self.check_limits()
        return self.report


def _same_cycle(a: np.ndarray, b: np.ndarray) -> bool:
    a, b = a.tolist(), b.tolist()
    return any(a == b[k:] + b[:k] for k in range(3))


def _remap_extras(extras: Dict[str, object], mapping: np.ndarray) -> None:
    """Reader extras that name vertices (lists of units with 'displacements' of
    (vertex, dx, dy, dz), e.g. CANDIDE's) follow the new indices; entries of
    dropped vertices go, and of merged copies the first is kept."""
    for value in extras.values():
        if not isinstance(value, list):
            continue
        for unit in value:
            if isinstance(unit, dict) and isinstance(unit.get("displacements"), list):
                out, seen = [], set()
                for v, *rest in unit["displacements"]:
                    new = int(mapping[v]) if 0 <= v < len(mapping) else -1
                    if new >= 0 and new not in seen:
                        seen.add(new)
                        out.append((new, *rest))
                unit["displacements"] = out


def validate(model: Model, strict: bool = False, keep_duplicates: bool = False) -> Report:
    """Check and repair `model` in place (see the module comment); returns the
    Report. Raises ModelError for what cannot be repaired, and with strict=True
    also for holes and non-manifold edges. keep_duplicates=True keeps the
    input's vertices as they are (no SPEC 3 merge, no compaction)."""
    return _Validator(model, strict, keep_duplicates).run()
