"""mbc-pack: read a model (.mbt, .obj, .gltf/.glb, .wfm), validate it (SPEC 3)
and write the packed .mbm and, optionally, a C source for firmware flash."""
from __future__ import annotations

import argparse
import os
import sys
from typing import List, Optional

from . import __version__
from .model import ModelError
from .readers import read_model
from .validate import validate
from .mbm import PackOptions, pack
from .csource import c_source
from .mbt_writer import to_mbt


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mbc-pack", description=__doc__)
    p.add_argument("input", help="model file: .mbt, .obj, .gltf, .glb or .wfm")
    p.add_argument("-o", "--output", required=True, help="packed model to write (.mbm)")
    p.add_argument("--overlay", help=".mbt file of animation records (au, jaw, jv, fep, fp, centre) "
                   "for a model whose format has none")
    p.add_argument("--c-source", metavar="FILE.c", help="also write the model as a C const array "
                   "(and FILE.h beside it)")
    p.add_argument("--c-name", default="mbc_model", help="C identifier of the array (default mbc_model)")
    p.add_argument("--model-id", type=lambda s: int(s, 0), default=0,
                   help="32-bit model identifier written into the header (default 0)")
    p.add_argument("--au-rings", type=int, default=2,
                   help="how many rings of neighbours an AU's effect vertex moves (default 2)")
    p.add_argument("--write-source", metavar="FILE.mbt",
                   help="also write the validated model as .mbt text (full float precision)")
    p.add_argument("--keep-duplicates", action="store_true",
                   help="keep vertices that share a position (skip the SPEC 3 merge), e.g. to keep "
                   "a model's published vertex numbering")
    p.add_argument("--strict", action="store_true", help="holes and non-manifold edges are errors")
    p.add_argument("-q", "--quiet", action="store_true", help="print errors only")
    p.add_argument("--version", action="version", version=f"mbc-pack {__version__}")
    return p


def _write(path: str, data, mode: str = "wb") -> None:
    tmp = path + ".tmp"
    with open(tmp, mode) as f:
        f.write(data)
    os.replace(tmp, path)            # never leave a half-written output


def main(argv: Optional[List[str]] = None) -> int:
    args = _parser().parse_args(argv)
    if not (0 <= args.model_id <= 0xFFFFFFFF) or not (0 <= args.au_rings <= 8):
        print("mbc-pack: error: --model-id must fit 32 bits and --au-rings be 0..8", file=sys.stderr)
        return 2
    try:
        model = read_model(args.input, overlay=args.overlay)
        report = validate(model, strict=args.strict, keep_duplicates=args.keep_duplicates)
        blob = pack(model, PackOptions(model_id=args.model_id, au_rings=args.au_rings))
        c_header = os.path.splitext(args.c_source)[0] + ".h" if args.c_source else None
        c_pair = (c_source(blob, args.c_name, os.path.basename(args.input), os.path.basename(c_header))
                  if c_header else None)
    except ModelError as e:
        print(f"mbc-pack: error: {e}", file=sys.stderr)
        return 1
    except (OSError, ValueError) as e:
        print(f"mbc-pack: error: {args.input}: {e}", file=sys.stderr)
        return 1
    for w in report.warnings:
        print(f"mbc-pack: warning: {w}", file=sys.stderr)
    _write(args.output, blob)
    if args.write_source:
        _write(args.write_source, to_mbt(model), "w")
    if c_pair:
        _write(c_header, c_pair[0], "w")
        _write(args.c_source, c_pair[1], "w")
    if not args.quiet:
        print(f"{args.output}: {len(model.vertices)} vertices, {len(model.triangles)} triangles, "
              f"{len(model.aus)} AUs, {len(model.feps)} FEPs, {len(model.feature_points)} feature points; "
              f"merged {report.merged_vertices} vertices, dropped {report.dropped_faces} faces, "
              f"{report.holes} holes, {report.non_manifold_edges} non-manifold edges; {len(blob)} bytes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
