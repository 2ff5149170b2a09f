#!/usr/bin/env python3
"""make bench: run every benchmark program, count instructions per frame with
callgrind, collect the other figures they print, write build/bench.json (one
flat JSON object) and print a table beside the anchors' figures.

A benchmark program runs its per-frame work in a function named
`bench_frame` (callgrind counts only inside it: --toggle-collect) and prints
`FRAMES n` (frames it rendered) and any number of `BENCH key value` lines.
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import subprocess
import sys
import tempfile
from typing import Dict, List, Optional, Tuple

# Benchmarks: `key` gets Ir per frame (callgrind, inside `toggle`), `frames`
# overrides the program's FRAMES line, `psnr_key` runs the program once more
# without callgrind and reads its "# mean PSNR X dB" line. argv is relative
# to the build directory; {models} and {scene} are expanded.
SCENE_SIZES = {"qcif": "176x144", "qvga": "320x240"}
RUNS: List[Dict] = [
    {"key": "anim.head.ir_per_frame", "argv": ["bench/bench_anim", "{models}/generic_head.mbm"]},
]
for _size, _wh in SCENE_SIZES.items():
    for _filt, _name in (("nearest", "nearest"), ("linear", "bilinear")):
        _h = _wh.split("x")[1]
        RUNS.append({"key": f"render.bench.{_size}.{_name}.ir_per_frame", "frames": 60,
                     "argv": ["tests/bench_render", "{scene}", "--size", _wh, "--filter", _filt,
                              "--band", _h, "--no-ref", "--quiet", "--poses", "60"],
                     "psnr_key": f"render.bench.{_size}.{_name}.psnr_db",
                     "psnr_argv": ["tests/bench_render", "{scene}", "--size", _wh, "--filter", _filt,
                                   "--quiet", "--poses", "60", "--tex", "888", "--out", "888"]})
        RUNS.append({"key": f"render.head.{_size}.{_name}.ir_per_frame",
                     "argv": ["bench/bench_head", "{models}/generic_head.mbm", _wh, _name, "16"]})

# Anchors printed beside our figures: targets of the issues and peers' figures
# from ../shared/bench/README.md (Ir per frame on the shared scene).
ANCHORS: Dict[str, str] = {
    "render.bench.qcif.nearest.ir_per_frame": "target <= 0.35 M; TGX 0.87 M, TinyGL 1.55 M",
    "render.bench.qvga.nearest.ir_per_frame": "target <= 0.6 M; TGX 1.38 M, TinyGL 2.20 M",
    "render.bench.qcif.bilinear.ir_per_frame": "target <= 0.7 M; PortableGL 4.29 M",
    "render.bench.qvga.bilinear.ir_per_frame": "PortableGL 10.15 M",
    "render.bench.qcif.nearest.psnr_db": "target >= 40 dB; TGX 39-41 dB",
    "render.bench.qcif.bilinear.psnr_db": "target >= 45 dB; PortableGL 49-51 dB",
    "bitrate.openface.bits_per_s": "target <= 300 bit/s; MPEG-4 FAP ~2 kbit/s",
    "bitrate.openface.rms_au_err_pct": "target <= 3 %",
    "firmware.m4.flash_core_bytes": "target <= 32 KB",
    "firmware.m4.ram_bytes": "target <= 96 KB",
    "firmware.m4.candide3.ram_bytes": "target <= 96 KB (CANDIDE-3, 104 vertices)",
    "firmware.m4.candide3.instr_per_frame_qcif": "target <= 1.68 M (CANDIDE-3, 184 triangles)",
    "firmware.m4.instr_per_frame_qcif": "target <= 1.68 M",
}


def callgrind_ir(argv: List[str], env: Dict[str, str], toggle: str = "bench_frame") -> Tuple[int, str]:
    """Instructions counted inside bench_frame, and the program's stdout."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "cg.out")
        cmd = ["valgrind", "--tool=callgrind", f"--toggle-collect={toggle}",
               f"--callgrind-out-file={out}"] + argv
        r = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"{' '.join(argv)} failed ({r.returncode}):\n{r.stderr[-2000:]}")
        total = None
        with open(out) as f:
            for line in f:
                if line.startswith(("totals:", "summary:")):
                    total = int(line.split()[1])
        if total is None:
            raise RuntimeError(f"no totals in callgrind output of {argv[0]}")
        return total, r.stdout


def mean_psnr(argv: List[str], env: Dict[str, str]) -> Optional[float]:
    r = subprocess.run(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for line in r.stdout.splitlines():
        if line.startswith("# mean PSNR"):
            return float(line.split()[3])
    return None


def parse_output(stdout: str) -> Tuple[int, Dict[str, float]]:
    frames, figures = 0, {}
    for line in stdout.splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[0] == "FRAMES":
            frames = int(parts[1])
        elif len(parts) == 3 and parts[0] == "BENCH":
            figures[parts[1]] = float(parts[2])
    return frames, figures


def fmt(key: str, v: float) -> str:
    if key.endswith("ir_per_frame") or key.endswith("instr_per_frame_qcif"):
        return f"{v / 1e6:.3f} M"
    if key.endswith("_bytes"):
        return f"{v / 1024:.1f} KB"
    return f"{v:.2f}"


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--extra", action="append", default=[],
                    help="more runs as KEY=PROGRAM[,ARG...] (KEY may be '-')")
    args = ap.parse_args()
    runs = list(RUNS)
    for e in args.extra:
        key, prog = e.split("=", 1)
        runs.append({"key": None if key == "-" else key, "argv": prog.split(",")})
    env = dict(os.environ, LP_NUM_THREADS="1")
    subst = {"{models}": os.path.join(args.build, "models"),
             "{scene}": os.path.join(os.environ.get("MBC_SHARED", "../shared"), "bench", "scene")}
    results: Dict[str, float] = {}
    for run in runs:
        argv = [a.replace("{models}", subst["{models}"]).replace("{scene}", subst["{scene}"]) for a in run["argv"]]
        exe = os.path.join(args.build, argv[0])
        if not os.path.exists(exe):
            print(f"bench: skipping {argv[0]} (not built)", file=sys.stderr)
            continue
        if "{scene}" in run["argv"] and not os.path.isdir(subst["{scene}"]):
            print(f"bench: skipping {run['key']} (no shared bench scene)", file=sys.stderr)
            continue
        ir, stdout = callgrind_ir([exe] + argv[1:], env, run.get("toggle", "bench_frame"))
        frames, figures = parse_output(stdout)
        frames = run.get("frames", frames)
        if run["key"]:
            if frames <= 0:
                raise RuntimeError(f"{argv[0]} printed no FRAMES line")
            results[run["key"]] = round(ir / frames)
        results.update(figures)
        if run.get("psnr_key"):
            pargv = [a.replace("{scene}", subst["{scene}"]) for a in run["psnr_argv"]]
            psnr = mean_psnr([os.path.join(args.build, pargv[0])] + pargv[1:], env)
            if psnr is not None:
                results[run["psnr_key"]] = psnr
    # Figures written by other steps (firmware sizes, bit rates) as JSON files.
    for extra in sorted(glob.glob(os.path.join(args.build, "bench", "*.json"))):
        with open(extra) as f:
            results.update(json.load(f))
    with open(os.path.join(args.build, "bench.json"), "w") as f:
        json.dump(dict(sorted(results.items())), f, indent=1)
        f.write("\n")
    width = max([len(k) for k in results] + [10])
    print(f"{'figure'.ljust(width)}  {'measured':>12}  anchor")
    for k in sorted(results):
        print(f"{k.ljust(width)}  {fmt(k, results[k]):>12}  {ANCHORS.get(k, '')}")
    print(f"\nwritten: {os.path.join(args.build, 'bench.json')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
