#!/bin/sh
# The framebuffer output of mbc-recv on a regular file standing in for
# /dev/fb0 (--fb FILE --fb-geometry WxHxBPP): after a stream, the file holds
# the final frame, centred, as RGB565 or XRGB8888 pixels converted from the
# RGB888 frame the decoder rendered (written as --last-png), and the bytes
# around it are untouched.
. "$(dirname "$0")/_common.sh"
command -v python3 >/dev/null || skip "python3 absent"
command -v convert >/dev/null || skip "ImageMagick's convert absent"
make_streams

for bpp in 16 32; do
    fb=$W/fb$bpp.raw
    python3 -c "import sys; open(sys.argv[1], 'wb').write(b'\xa5' * (200 * 160 * $bpp // 8))" "$fb"
    "$RECV" "$MODEL" "$W/short.mbc" --no-pace --quiet --fb "$fb" --fb-geometry "200x160x$bpp" \
        --last-png "$W/last$bpp.png" 2>"$W/log" || { cat "$W/log"; fail "mbc-recv --fb ($bpp bpp)"; }
    convert "$W/last$bpp.png" -depth 8 "rgb:$W/last$bpp.rgb" || fail "convert"
    python3 - "$fb" "$W/last$bpp.rgb" "$bpp" <<'PY' || fail "$bpp bpp: framebuffer pixels differ from the decoder's frame"
import struct, sys
fb, rgb, bpp = open(sys.argv[1], 'rb').read(), open(sys.argv[2], 'rb').read(), int(sys.argv[3])
SW, SH, w, h, n = 200, 160, 176, 144, bpp // 8
x0, y0 = (SW - w) // 2, (SH - h) // 2
skin = 0
for y in range(SH):
    for x in range(SW):
        px = fb[(y * SW + x) * n:(y * SW + x + 1) * n]
        if not (x0 <= x < x0 + w and y0 <= y < y0 + h):
            assert px == b'\xa5' * n, (x, y, px)
            continue
        r, g, b = rgb[((y - y0) * w + x - x0) * 3:((y - y0) * w + x - x0) * 3 + 3]
        if bpp == 16:
            v, = struct.unpack('<H', px)
            assert v == (r >> 3) << 11 | (g >> 2) << 5 | b >> 3, (x, y, hex(v), r, g, b)
        else:
            v, = struct.unpack('<I', px)
            assert v == r << 16 | g << 8 | b, (x, y, hex(v), r, g, b)
        skin += r > b + 30
assert skin > 1000, skin      # the head is there
PY
    ok "$bpp bpp: the framebuffer file holds the final frame, centred, pixel for pixel"
done
