#!/usr/bin/env python3
"""Where the Cortex-M4 firmware's instructions go (make fw-profile).

Runs build/fw-m4-profile/fw-profile.elf (the firmware scenario with the
sampling profiler of ports/cortex-m/profile.c: one program-counter sample
every 1,000 instructions under QEMU -icount shift=0), maps the sampled
16-byte code slots to functions with the ELF's symbol table (nm), and prints
each function's share and its instructions per frame (samples x 1,000 /
frames). Functions that the compiler inlined count for their caller.

    fw_profile.py --elf FILE [--nm arm-none-eabi-nm] [--top N] [--lines N]

--lines N also lists the N hottest 16-byte code slots with the source line
they start in (addr2line), e.g. make fw-profile FW_PROFILE_ARGS="--lines 30".
"""
import argparse
import bisect
import re
import subprocess
import sys

SAMPLE_INSTR = 1000     # FW_PROF_PERIOD (25 ticks) x 40 instructions a tick


def symbols(nm: str, elf: str):
    out = subprocess.run([nm, "-S", "--defined-only", elf], capture_output=True, text=True, check=True).stdout
    syms = []
    for line in out.splitlines():
        parts = line.split()            # address [size] type name
        if len(parts) == 4 and parts[2] in "tTwW":
            syms.append((int(parts[0], 16) & ~1, int(parts[1], 16), parts[3]))
        elif len(parts) == 3 and parts[1] in "tTwW":
            syms.append((int(parts[0], 16) & ~1, 0, parts[2]))
    syms.sort()
    return syms


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--elf", required=True)
    ap.add_argument("--nm", default="arm-none-eabi-nm")
    ap.add_argument("--board", default="mps2-an386")
    ap.add_argument("--top", type=int, default=25)
    ap.add_argument("--lines", type=int, default=0)
    ap.add_argument("--addr2line", default="arm-none-eabi-addr2line")
    a = ap.parse_args()
    cmd = ["qemu-system-arm", "-M", a.board, "-nographic", "-semihosting", "-icount", "shift=0",
           "-monitor", "none", "-serial", "none", "-kernel", a.elf]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=1200)
    text = r.stdout + r.stderr
    if r.returncode != 0 or "result ok" not in text:
        sys.stderr.write(text[-2000:])
        return 1
    frames = len(re.findall(r"^frame \d+ ", text, re.M))
    slots = [(int(m.group(1), 16), int(m.group(2))) for m in re.finditer(r"^prof ([0-9a-f]{8}) (\d+)$", text, re.M)]
    outside = int(re.search(r"^prof-outside (\d+)$", text, re.M).group(1))
    syms = symbols(a.nm, a.elf)
    starts = [s[0] for s in syms]
    per_fn = {}
    for addr, n in slots:
        # a 16-byte slot may straddle two functions: it goes to the one it
        # starts in; symbols without a size (assembly) reach the next symbol
        i = bisect.bisect_right(starts, addr) - 1
        end = syms[i][0] + syms[i][1] if i >= 0 and syms[i][1] else (starts[i + 1] if 0 <= i < len(starts) - 1 else 0)
        name = syms[i][2] if i >= 0 and addr < end else f"?{addr:08x}"
        per_fn[name] = per_fn.get(name, 0) + n
    total = sum(per_fn.values()) + outside
    print(f"{frames} frames, {total} samples ({total * SAMPLE_INSTR / max(frames, 1) / 1e6:.2f} M instructions a frame"
          f" incl. the set-up before frame 1)")
    print(f"{'function':40s} {'share':>7s} {'instr/frame':>12s}")
    for name, n in sorted(per_fn.items(), key=lambda kv: -kv[1])[:a.top]:
        print(f"{name:40s} {100.0 * n / total:6.1f}% {n * SAMPLE_INSTR / max(frames, 1):12,.0f}")
    if outside:
        print(f"{'(outside the histogram)':40s} {100.0 * outside / total:6.1f}%")
    if a.lines:
        hot = sorted(slots, key=lambda kv: -kv[1])[:a.lines]
        lines = subprocess.run([a.addr2line, "-e", a.elf] + [f"{addr:x}" for addr, _ in hot],
                               capture_output=True, text=True).stdout.splitlines()
        print(f"\n{'slot':>10s} {'instr/frame':>12s}  source line")
        for (addr, n), line in zip(hot, lines):
            print(f"{addr:10x} {n * SAMPLE_INSTR / max(frames, 1):12,.0f}  {line.split('/work/')[-1]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
