#!/usr/bin/env python3
"""Firmware checks (issue 6): run the Cortex-M4 and -M7 images under QEMU,
compare every frame's CRC with the host build of the same scenario, check
the flash/RAM budgets from the linker map and the stack high-water mark,
and write the figures to build/bench/firmware.json for make bench."""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
from typing import Dict, List, Tuple

BOARDS = {"m4": "mps2-an386", "m7": "mps2-an500"}
LINE = re.compile(r"^frame (\d+) crc ([0-9a-f]{8})(?: instr (\d+))?$")


def parse(out: str) -> Tuple[List[Tuple[int, str, int]], Dict[str, str]]:
    frames, extra = [], {}
    for line in out.splitlines():
        m = LINE.match(line.strip())
        if m:
            frames.append((int(m.group(1)), m.group(2), int(m.group(3) or 0)))
        elif " " in line:
            k, v = line.strip().split(" ", 1)
            extra[k] = v
    return frames, extra


def run_qemu(board: str, elf: str) -> str:
    cmd = ["qemu-system-arm", "-M", board, "-nographic", "-semihosting", "-icount", "shift=0",
           "-monitor", "none", "-serial", "none", "-kernel", elf]
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=600)
    if r.returncode != 0:
        raise SystemExit(f"fw_check: {elf} on {board} exited {r.returncode}:\n{r.stdout[-1500:]}{r.stderr[-1500:]}")
    return r.stdout + r.stderr          # QEMU writes semihosting output to stderr


def core_flash_bytes(map_path: str) -> int:
    """Bytes of .text/.rodata the receiver core contributes (objects under core/) to the
    image: input sections the link kept (the map's "Discarded input sections", which
    --gc-sections removed, come before "Linker script and memory map" and do not count)."""
    total, section = 0, None
    pending = None
    in_map = False
    with open(map_path) as f:
        for line in f:
            s = line.rstrip("\n")
            if not in_map:
                in_map = s.startswith("Linker script and memory map")
                continue
            m = re.match(r"^ (\.(?:text|rodata)[^\s]*)(?:\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S+))?$", s)
            if m:
                if m.group(2):
                    if "/core/" in m.group(4):
                        total += int(m.group(3), 16)
                    pending = None
                else:
                    pending = m.group(1)
                continue
            if pending:
                m2 = re.match(r"^\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S+)$", s)
                if m2 and "/core/" in m2.group(3):
                    total += int(m2.group(2), 16)
                pending = None
    return total


def static_ram_bytes(elf: str) -> int:
    out = subprocess.run(["arm-none-eabi-size", "-A", elf], stdout=subprocess.PIPE, text=True, check=True).stdout
    sizes = {p[0]: int(p[1]) for p in (l.split() for l in out.splitlines()) if len(p) >= 2 and p[1].isdigit()}
    return sizes.get(".data", 0) + sizes.get(".bss", 0)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--ram-budget", type=int, default=262144, help="declared RAM budget: exceeding it fails")
    ap.add_argument("--flash-budget", type=int, default=65536, help="declared core flash budget: exceeding it fails")
    ap.add_argument("--flash-target", type=int, default=32768, help="the issue's target (reported)")
    ap.add_argument("--ram-target", type=int, default=98304, help="the issue's target (reported)")
    ap.add_argument("--variant", action="append", default=[], metavar="NAME:HOST:ELF",
                    help="another model's scenario: its host build and M4 image, compared frame by "
                         "frame; its RAM reported as firmware.m4.NAME.ram_bytes")
    args = ap.parse_args()
    host = subprocess.run([os.path.join(args.build, "fw-host", "fw-host")], stdout=subprocess.PIPE,
                          text=True, check=True).stdout
    host_frames, _ = parse(host)
    if not host_frames:
        raise SystemExit("fw_check: the host scenario printed no frames")
    figures: Dict[str, int] = {}
    failed = False
    for cpu, board in BOARDS.items():
        elf = os.path.join(args.build, f"fw-{cpu}", "fw.elf")
        frames, extra = parse(run_qemu(board, elf))
        if extra.get("result") != "ok":
            raise SystemExit(f"fw_check: {cpu}: scenario failed: {extra.get('result')}")
        mismatch = [(h, t) for h, t in zip(host_frames, frames) if h[:2] != t[:2]]
        if len(frames) != len(host_frames) or mismatch:
            print(f"fw_check: {cpu}: {len(frames)} frames vs host {len(host_frames)}; "
                  f"first mismatch {mismatch[:1]}", file=sys.stderr)
            failed = True
        else:
            print(f"fw_check: {cpu} ({board}): {len(frames)} frames bit-exact with the host")
        scenario = extra.get("scenario", "anim")
        instr = [t[2] for t in frames]
        figures[f"firmware.{cpu}.instr_per_frame_{scenario}"] = round(sum(instr) / max(len(instr), 1))
        if cpu == "m4":
            flash = core_flash_bytes(elf.replace(".elf", ".map"))
            ram = static_ram_bytes(elf) + int(extra.get("stack", "0"))
            figures["firmware.m4.flash_core_bytes"] = flash
            figures["firmware.m4.ram_bytes"] = ram
            print(f"fw_check: m4 core flash {flash} B (declared budget {args.flash_budget}, target "
                  f"{args.flash_target}: {'met' if flash <= args.flash_target else 'NOT met'}), "
                  f"RAM {ram} B = static + stack {extra.get('stack')} (declared budget {args.ram_budget}, "
                  f"target {args.ram_target}: {'met' if ram <= args.ram_target else 'NOT met'})")
            if flash > args.flash_budget or ram > args.ram_budget:
                print("fw_check: the firmware outgrew its declared budget", file=sys.stderr)
                failed = True
    for v in args.variant:
        name, host_bin, elf = v.split(":", 2)
        vhost, _ = parse(subprocess.run([host_bin], stdout=subprocess.PIPE, text=True, check=True).stdout)
        frames, extra = parse(run_qemu(BOARDS["m4"], elf))
        if extra.get("result") != "ok" or not vhost:
            raise SystemExit(f"fw_check: {name}: scenario failed: {extra.get('result')}")
        if [h[:2] for h in vhost] != [t[:2] for t in frames]:
            print(f"fw_check: {name}: frames differ from its host build", file=sys.stderr)
            failed = True
        else:
            print(f"fw_check: m4 {name}: {len(frames)} frames bit-exact with the host")
        ram = static_ram_bytes(elf) + int(extra.get("stack", "0"))
        instr = round(sum(t[2] for t in frames) / max(len(frames), 1))
        figures[f"firmware.m4.{name}.ram_bytes"] = ram
        figures[f"firmware.m4.{name}.instr_per_frame_{extra.get('scenario', 'anim')}"] = instr
        print(f"fw_check: m4 {name}: RAM {ram} B = static + stack {extra.get('stack')} (target "
              f"{args.ram_target}: {'met' if ram <= args.ram_target else 'NOT met'}), "
              f"{instr / 1e6:.3f} M instructions a frame")
        if ram > args.ram_budget:
            print(f"fw_check: {name}: the firmware outgrew its declared budget", file=sys.stderr)
            failed = True
    os.makedirs(os.path.join(args.build, "bench"), exist_ok=True)
    with open(os.path.join(args.build, "bench", "firmware.json"), "w") as f:
        json.dump(figures, f, indent=1)
    for k, v in sorted(figures.items()):
        print(f"  {k} = {v}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
