#!/usr/bin/env python3
"""Seed corpus of fuzz_decoder (tests/fuzz/fuzz_decoder_harness.h): each
stream of packets back to back (.mbs / .mbc) becomes inputs of one mode
byte and records of a 2-byte little-endian length and the packet.

  mkseeds.py OUTDIR MODEL_BIT STREAM...     MODEL_BIT 0: octa.mbm, 1: generic_head.mbm
"""
import os
import sys


def packets(data):
    off = 0
    while off + 4 <= len(data):
        n = data[off + 2] | (data[off + 3] << 8)
        if data[off] != 0xB1 or n < 11 or off + n > len(data):
            break
        yield data[off:off + n]
        off += n


def main():
    out, model_bit, streams = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
    os.makedirs(out, exist_ok=True)
    # 1 frame a packet; 3 frames, bands; 2 frames, RGB888 bilinear; repaired CRCs
    modes = [0x10, 0x70, 0xA0, 0x18]
    for path in streams:
        with open(path, "rb") as f:
            pk = list(packets(f.read()))
        body = b"".join(bytes((len(p) & 255, len(p) >> 8)) + p for p in pk)
        base = os.path.splitext(os.path.basename(path))[0]
        for mode in modes:
            name = os.path.join(out, "seed_%s_%02x" % (base, mode | model_bit))
            with open(name, "wb") as f:
                f.write(bytes((mode | model_bit,)) + body)


if __name__ == "__main__":
    main()
