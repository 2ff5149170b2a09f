"""In-memory model shared by every reader, the validator and the writers.

Readers build a `Model` in float64 model units; the validator repairs and
checks it; the writers quantise it. Coordinates: +y up, +z out of the face
(the nose points to +z), +x to the head's own left (the viewer's right when
facing it). Triangles are counter-clockwise seen from outside.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

import numpy as np


@dataclass
class ActionUnit:
    """One muscle-like AU vector (SPEC 6.2): attach (static) -> effect vertex.

    Amplitudes are percent of the rest length |V_effect - V_attach|.
    """
    name: str
    attach: int
    effect: int
    min_pct: float
    max_pct: float
    stationary_pct: float
    where: str = ""          # "file:line" or element path, for messages
    rings: Optional[int] = None  # neighbour rings its effect spreads over (None: packer default)


@dataclass
class Jaw:
    """Jaw rotation driven by AU26 (SPEC 6.2): the listed vertices rotate
    about the axis through `pivot` by weight * max_angle_deg * AU26/100."""
    pivot: np.ndarray                 # (3,) float64
    axis: np.ndarray                  # (3,) float64, unit after validation
    max_angle_deg: float
    vertices: List[Tuple[int, float]] = field(default_factory=list)  # (index, weight 0..1)
    where: str = ""


@dataclass
class Expression:
    """A FEP: named set of (AU name, destination percent), SPEC 6.2."""
    name: str
    entries: List[Tuple[str, float]] = field(default_factory=list)
    where: str = ""


@dataclass
class Model:
    name: str
    vertices: np.ndarray              # (N, 3) float64
    triangles: np.ndarray             # (M, 3) int64, CCW outward
    aus: List[ActionUnit] = field(default_factory=list)
    jaw: Optional[Jaw] = None
    feps: List[Expression] = field(default_factory=list)
    feature_points: Dict[str, int] = field(default_factory=dict)
    centre: Optional[np.ndarray] = None   # (3,) sphere-texture centre (SPEC 5)
    # Vertex -> shade 0..1 that scales its lighting (the receiver renders a
    # mouth pocket dark); vertices not listed are fully lit (1).
    shades: Dict[int, float] = field(default_factory=dict)
    source: str = ""                  # path the model was read from
    # Readers may keep extra data (e.g. CANDIDE shape units) here; writers ignore it.
    extras: Dict[str, object] = field(default_factory=dict)
    # Where each vertex / triangle came from ("file:line"), for messages; optional.
    vertex_where: List[str] = field(default_factory=list)
    triangle_where: List[str] = field(default_factory=list)


class ModelError(Exception):
    """A problem with an input model. str() names the file, the line or
    element, and the reason: "head.obj:12: face 7 names vertex 99, there are 40"."""

    def __init__(self, where: str, reason: str):
        self.where = where
        self.reason = reason
        super().__init__(f"{where}: {reason}" if where else reason)
