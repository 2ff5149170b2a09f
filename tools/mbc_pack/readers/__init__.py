"""Model readers: one module per input format, all producing a Model (model.py).

read_model() picks the reader from the file extension and, with `overlay`,
adds the animation records of an .mbt overlay whose indices refer to the
base file's vertices (e.g. CANDIDE-3 + models/candide3.anim.mbt).
"""
from __future__ import annotations

import os
from typing import Callable, Dict, Optional

from ..model import Model, ModelError
from .gltf import read_gltf
from .mbt import read_mbt
from .obj import read_obj
from .wfm import read_wfm

READERS: Dict[str, Callable[[str], Model]] = {
    ".mbt": read_mbt,
    ".obj": read_obj,
    ".gltf": read_gltf,
    ".glb": read_gltf,
    ".wfm": read_wfm,
}


def read_model(path: str, overlay: Optional[str] = None) -> Model:
    """Read `path` with the reader for its extension; then, if given, the .mbt
    `overlay` of animation records on top of it. Raises ModelError."""
    ext = os.path.splitext(path)[1].lower()
    reader = READERS.get(ext)
    if reader is None:
        known = ", ".join(sorted(READERS))
        raise ModelError(path, f"unknown model file extension '{ext}' (known: {known})")
    model = reader(path)
    if overlay is not None:
        if os.path.splitext(overlay)[1].lower() != ".mbt":
            raise ModelError(overlay, "an overlay must be an .mbt model source")
        model = read_mbt(overlay, base=model)
    return model


__all__ = ["READERS", "read_model", "read_mbt", "read_obj", "read_gltf", "read_wfm"]
