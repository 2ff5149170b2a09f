"""Packed model (.mbm) writer and reader; docs/model-format.md is the spec.

Little-endian throughout; every section starts on a 4-byte boundary; a
CRC-32 (the zlib polynomial) covers everything after the CRC field.
"""
from __future__ import annotations

import math
import struct
import zlib
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

import numpy as np

from .model import ModelError, Model
from . import weights as W

MAGIC = b"MBCM"
VERSION_MAJOR = 1
VERSION_MINOR = 0
HEADER_SIZE = 32
SECTION_ENTRY = 16
Q16_ONE = 1 << 16
Q15_ONE = 1 << 15
MAX_COORD = 256.0          # |coordinate| limit the receiver accepts (model units)
AU_NAME_LEN = 8
FEP_NAME_LEN = 12
FP_NAME_LEN = 16
MODEL_NAME_LEN = 32

# Record layouts (struct format, little-endian, no implicit padding).
VERT = struct.Struct("<3i")                      # x, y, z Q16.16
TRI = struct.Struct("<3H")                       # a, b, c
NBRO = struct.Struct("<I")                       # first neighbour entry of vertex
PAIR = struct.Struct("<HH")                      # vertex, weight Q1.15 (NBRS, AUIN, JAWV)
AU = struct.Struct("<8sHHhhhHIII")               # 32 bytes
JAW = struct.Struct("<3i3iiHH")                  # pivot Q16.16, axis Q16.16, max angle Q16.16 deg, au, reserved
FEP = struct.Struct("<12sHH")                    # name, first entry, entry count
FEPE = struct.Struct("<BBh")                     # au index, reserved, percent
FPT = struct.Struct("<16sHH")                    # name, vertex, reserved
CNTR = struct.Struct("<3i")

AU_SIDE = {"L": 1, "R": 2, "C": 0}


def q16(x: float) -> int:
    return int(math.floor(x * Q16_ONE + 0.5))


def _name(s: str, n: int, what: str) -> bytes:
    b = s.encode("ascii", "strict")
    if len(b) >= n:
        raise ModelError(what, f"name '{s}' longer than {n - 1} characters")
    return b.ljust(n, b"\0")


def _pad4(b: bytes) -> bytes:
    return b + b"\0" * (-len(b) % 4)


@dataclass
class PackOptions:
    model_id: int = 0
    au_rings: int = W.DEFAULT_AU_RINGS


def au_side_flag(name: str) -> int:
    return AU_SIDE.get(name[-1:], 0) if name[-1:] in "LRC" and not name[-1:].isdigit() else 0


def build_sections(model: Model, opts: PackOptions) -> List[Tuple[bytes, int, bytes]]:
    """(tag, count, payload) for every section, from a validated model."""
    v = np.asarray(model.vertices, dtype=np.float64)
    t = np.asarray(model.triangles, dtype=np.int64)
    nv, nt = len(v), len(t)
    where = model.source or model.name
    if not (3 <= nv <= 65535) or not (1 <= nt <= 65535):
        raise ModelError(where, f"{nv} vertices / {nt} triangles: the format holds 3..65535 / 1..65535")
    if np.abs(v).max() >= MAX_COORD:
        raise ModelError(where, f"a coordinate exceeds +-{MAX_COORD} model units; rescale the model")
    sec: List[Tuple[bytes, int, bytes]] = []
    sec.append((b"NAME", len(model.name.encode()), _name(model.name, MODEL_NAME_LEN, where)))
    sec.append((b"VERT", nv, b"".join(VERT.pack(*(q16(c) for c in p)) for p in v)))
    sec.append((b"TRIS", nt, b"".join(TRI.pack(*map(int, f)) for f in t)))

    nbrs = W.neighbour_lists(nv, t)
    wq = W.eq42_weights(v, nbrs)
    offsets, entries = [0], []
    for lst, ws in zip(nbrs, wq):
        entries += [PAIR.pack(n, w) for n, w in zip(lst, ws)]
        offsets.append(len(entries))
    sec.append((b"NBRO", nv + 1, b"".join(NBRO.pack(o) for o in offsets)))
    sec.append((b"NBRS", len(entries), b"".join(entries)))

    au_index = {au.name: i for i, au in enumerate(model.aus)}
    recs, infl = [], []
    for au in model.aus:
        lst = W.au_influence(v, nbrs, au.effect, au.attach, opts.au_rings if au.rings is None else au.rings)
        recs.append(AU.pack(_name(au.name, AU_NAME_LEN, au.where), au.attach, au.effect,
                            int(round(au.min_pct)), int(round(au.max_pct)),
                            int(round(au.stationary_pct)), au_side_flag(au.name),
                            len(infl), len(lst), 0))
        infl += [PAIR.pack(a, b) for a, b in lst]
    if model.aus:
        sec.append((b"AUS_", len(recs), b"".join(recs)))
        sec.append((b"AUIN", len(infl), b"".join(infl)))

    if model.jaw is not None:
        j = model.jaw
        if "AU26" not in au_index:
            raise ModelError(j.where or where, "a jaw needs an AU26 to drive it")
        axis = np.asarray(j.axis, dtype=np.float64)
        axis = axis / np.linalg.norm(axis)
        sec.append((b"JAW_", 1, JAW.pack(*(q16(c) for c in j.pivot), *(q16(c) for c in axis),
                                          q16(j.max_angle_deg), au_index["AU26"], 0)))
        sec.append((b"JAWV", len(j.vertices),
                    b"".join(PAIR.pack(i, int(round(w * Q15_ONE))) for i, w in j.vertices)))

    if model.feps:
        recs, ents = [], []
        for fep in model.feps:
            recs.append(FEP.pack(_name(fep.name, FEP_NAME_LEN, fep.where), len(ents), len(fep.entries)))
            for au_name, pct in fep.entries:
                au = model.aus[au_index[au_name]]
                p = int(round(pct))
                if not (au.min_pct <= p <= au.max_pct):
                    raise ModelError(fep.where or where,
                                     f"FEP {fep.name}: {au_name} {p} % outside {au.min_pct:g}..{au.max_pct:g} (validate first)")
                ents.append(FEPE.pack(au_index[au_name], 0, p))
        sec.append((b"FEPS", len(recs), b"".join(recs)))
        sec.append((b"FEPE", len(ents), b"".join(ents)))

    if model.feature_points:
        sec.append((b"FPTS", len(model.feature_points),
                    b"".join(FPT.pack(_name(n, FP_NAME_LEN, where), i, 0)
                             for n, i in model.feature_points.items())))
    if any(s < 1.0 for s in model.shades.values()):
        shade = bytearray([255]) * len(v)
        for i, s in model.shades.items():
            shade[i] = int(s * 255 + 0.5)        # halves up
        sec.append((b"SHAD", len(v), bytes(shade)))
    centre = model.centre if model.centre is not None else (v.min(0) + v.max(0)) / 2
    sec.append((b"CNTR", 1, CNTR.pack(*(q16(c) for c in centre))))
    return sec


def pack(model: Model, opts: Optional[PackOptions] = None) -> bytes:
    """The .mbm bytes of a validated model."""
    opts = opts or PackOptions()
    sections = build_sections(model, opts)
    table_end = HEADER_SIZE + SECTION_ENTRY * len(sections)
    table, body, offset = [], [], table_end
    for tag, count, payload in sections:
        table.append(struct.pack("<4sIII", tag, offset, len(payload), count))
        body.append(_pad4(payload))
        offset += len(body[-1])
    rest = b"".join(table) + b"".join(body)
    size = HEADER_SIZE + len(rest)
    tail = struct.pack("<HHIII", HEADER_SIZE, len(sections), opts.model_id, 0, 0) + rest
    crc = zlib.crc32(tail) & 0xFFFFFFFF
    return MAGIC + struct.pack("<HHII", VERSION_MAJOR, VERSION_MINOR, size, crc) + tail


# ---- reader (tests, host tools) ---------------------------------------------

@dataclass
class Packed:
    """A .mbm decoded back into numbers (fixed-point values kept as ints)."""
    version: Tuple[int, int]
    model_id: int
    crc: int
    sections: Dict[bytes, Tuple[int, bytes]] = field(default_factory=dict)

    def records(self, tag: bytes, st: struct.Struct) -> List[tuple]:
        count, data = self.sections[tag]
        return [st.unpack_from(data, i * st.size) for i in range(count)]

    @property
    def vertices_q16(self) -> np.ndarray:
        return np.array(self.records(b"VERT", VERT), dtype=np.int64).reshape(-1, 3)

    @property
    def triangles(self) -> np.ndarray:
        return np.array(self.records(b"TRIS", TRI), dtype=np.int64).reshape(-1, 3)


def unpack(data: bytes) -> Packed:
    """Parse .mbm bytes (checks magic, version, size, CRC and the table)."""
    if len(data) < HEADER_SIZE or data[:4] != MAGIC:
        raise ValueError("not an .mbm file")
    major, minor, size, crc, hsize, nsec, model_id = struct.unpack_from("<HHIIHHI", data, 4)
    if major != VERSION_MAJOR:
        raise ValueError(f"unsupported major version {major}")
    if size > len(data):
        raise ValueError("truncated")
    if zlib.crc32(data[16:size]) & 0xFFFFFFFF != crc:
        raise ValueError("CRC mismatch")
    p = Packed((major, minor), model_id, crc)
    for i in range(nsec):
        tag, off, length, count = struct.unpack_from("<4sIII", data, hsize + i * SECTION_ENTRY)
        p.sections[tag] = (count, data[off:off + length])
    return p
