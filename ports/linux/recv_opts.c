/* Command line of mbc-recv (recv_opts.h). */
#define _POSIX_C_SOURCE 200809L
#include "recv_opts.h"

#include <stdlib.h>
#include <string.h>

#include "host_util.h"

void recv_usage(FILE *f)
{
    fprintf(f,
        "usage: mbc-recv MODEL.mbm [STREAM|-] [--udp [HOST:]PORT | --usb VID:PID|BUS/ADDR] [outputs] [options]\n"
        "Receives an mbc bitstream, decodes it and shows or stores the frames.\n"
        "Input (one):\n"
        "  STREAM | -          a file, FIFO or stdin: packets back to back (resynchronises on garbage)\n"
        "  --udp [HOST:]PORT   UDP datagrams, one packet each, on this bind address (port 0: any free one)\n"
        "  --usb VID:PID       bulk-IN byte stream of a USB device (hex ids), or --usb BUS/ADDR (lsusb's)\n"
        "    --usb-iface N     interface number (default 0)\n"
        "    --usb-ep EP       bulk-IN endpoint address, e.g. 0x81 (default: the interface's first bulk IN)\n"
        "    --usb-wait        wait for the device (at start and after an unplug) instead of failing\n"
        "Outputs (any number):\n"
        "  --fb DEV            framebuffer, e.g. /dev/fb0 (RGB565 or XRGB8888), frame centred\n"
        "    --fb-geometry WxHxBPP   with a regular file instead of a device (tests): its layout\n"
        "  --sdl               a window (keys 1-6: expressions, 0: neutral, arrows: turn, q/Esc: quit)\n"
        "    --sdl-scale N     window magnification (default 2)\n"
        "  -o OUT.y4m|-        Y4M video    --png-dir DIR  numbered PNGs    --last-png FILE  final frame\n"
        "GPIO (libgpiod; all lines on one chip):\n"
        "  --gpio-chip CHIP    name, path, label or number (default gpiochip0)\n"
        "  --gpio-strobe LINE  output: a pulse per rendered frame (--gpio-strobe-toggle: toggles instead)\n"
        "  --gpio-led LINE     output: on while packets arrive (--link-timeout-ms MS, default 1000)\n"
        "  --gpio-button LINE  input: cycles the model's expressions (active low with pull-up;\n"
        "                      --gpio-button-active-high; --debounce-ms MS, default 30)\n"
        "                      LINE: an offset (17) or a line name (GPIO17)\n"
        "Decoding and timing:\n"
        "  --size WxH          output size (default 176x144)    --band N  lines per band (default 16)\n"
        "  --bilinear          bilinear texture filter    --fovy DEG  vertical field of view (10..90)\n"
        "  --no-pace           as fast as the input allows (tests, conversion); a signal then means\n"
        "                      \"end of input\": packets already received are decoded and the tail rendered\n"
        "  --tail-ms MS        frames after the last packet at the end of the input (default 1000)\n"
        "  --frames N          stop after N frames    --hold  keep showing (fb, window) after the end\n"
        "  --quiet             no live status line (the final summary is still printed)\n"
        "Exit codes: 0 done (also after SIGINT/SIGTERM), 1 runtime error, 2 usage, 3 no such device\n"
        "(USB device, GPIO chip or line, framebuffer), 4 permission denied, 5 device busy.\n");
}

/* ---- options ------------------------------------------------------------ */

static int need(const char *opt, const char *v)
{
    if (!v)
        fprintf(stderr, "mbc-recv: %s needs a value\n", opt);
    return v != NULL;
}

static int num(const char *opt, const char *v, long lo, long hi, long *out)
{
    if (!need(opt, v))
        return 0;
    if (host_parse_long(v, lo, hi, out) != 0) {
        fprintf(stderr, "mbc-recv: %s %s: expected an integer in %ld..%ld\n", opt, v, lo, hi);
        return 0;
    }
    return 1;
}

int recv_parse_args(int argc, char **argv, recv_opts *o)
{
    int i;
    long v;
    recv_err e;
    memset(o, 0, sizeof *o);
    o->w = 176;
    o->h = 144;
    o->band = 16;
    o->sdl_scale = 2;
    o->tail_ms = 1000;
    o->link_timeout_ms = 1000;
    o->pace = 1;
    o->usb_cfg.endpoint = -1;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *n = i + 1 < argc ? argv[i + 1] : NULL;
#define STR(name, field) else if (!strcmp(a, name)) { if (!need(a, n)) return 2; o->field = n; i++; }
#define FLAG(name, field, val) else if (!strcmp(a, name)) { o->field = val; }
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            recv_usage(stdout);
            return 1;
        }
        STR("--udp", udp) STR("--usb", usb) STR("-o", y4m) STR("--png-dir", png_dir) STR("--last-png", last_png)
        STR("--fb", fb) STR("--fb-geometry", fb_geometry)
        STR("--gpio-chip", gpio.chip) STR("--gpio-strobe", gpio.strobe) STR("--gpio-led", gpio.led)
        STR("--gpio-button", gpio.button)
        FLAG("--usb-wait", usb_cfg.wait, 1) FLAG("--sdl", sdl, 1) FLAG("--no-pace", pace, 0) FLAG("--hold", hold, 1)
        FLAG("--quiet", quiet, 1) FLAG("--bilinear", bilinear, 1) FLAG("--gpio-strobe-toggle", gpio.strobe_toggle, 1)
        FLAG("--gpio-button-active-high", gpio.button_active_high, 1)
        else if (!strcmp(a, "--usb-iface")) {
            if (!num(a, n, 0, 255, &v)) return 2;
            o->usb_cfg.interface = (int)v;
            i++;
        } else if (!strcmp(a, "--usb-ep")) {
            char *end;
            if (!need(a, n)) return 2;
            v = strtol(n, &end, 0);
            if (*end || v < 0x81 || v > 0x8F) {
                fprintf(stderr, "mbc-recv: --usb-ep %s: expected an IN endpoint address 0x81..0x8f\n", n);
                return 2;
            }
            o->usb_cfg.endpoint = (int)v;
            i++;
        } else if (!strcmp(a, "--size")) {
            if (!need(a, n)) return 2;
            if (host_parse_size(n, &o->w, &o->h) != 0) {
                fprintf(stderr, "mbc-recv: --size %s: expected WxH, even, 2..4096\n", n);
                return 2;
            }
            i++;
        } else if (!strcmp(a, "--band")) {
            if (!num(a, n, 1, 4096, &v)) return 2;
            o->band = (unsigned)v;
            i++;
        } else if (!strcmp(a, "--sdl-scale")) {
            if (!num(a, n, 1, 16, &v)) return 2;
            o->sdl_scale = (unsigned)v;
            i++;
        } else if (!strcmp(a, "--fovy")) {
            if (!num(a, n, 10, 90, &v)) return 2;
            o->fovy = (int)v;
            i++;
        } else if (!strcmp(a, "--tail-ms")) {
            if (!num(a, n, 0, 600000, &o->tail_ms)) return 2;
            i++;
        } else if (!strcmp(a, "--frames")) {
            if (!num(a, n, 1, 100000000L, &o->frames)) return 2;
            i++;
        } else if (!strcmp(a, "--link-timeout-ms")) {
            if (!num(a, n, 1, 600000, &o->link_timeout_ms)) return 2;
            i++;
        } else if (!strcmp(a, "--debounce-ms")) {
            if (!num(a, n, 1, 1000, &v)) return 2;
            o->gpio.debounce_ms = (unsigned)v;
            i++;
        } else if ((a[0] != '-' || !strcmp(a, "-")) && !o->model) {
            o->model = a;
        } else if ((a[0] != '-' || !strcmp(a, "-")) && !o->stream) {
            o->stream = a;
        } else {
            fprintf(stderr, "mbc-recv: unexpected argument '%s' (--help lists the options)\n", a);
            return 2;
        }
#undef STR
#undef FLAG
    }
    if (!o->model) {
        fprintf(stderr, "mbc-recv: no model given (the first argument: MODEL.mbm)\n");
        return 2;
    }
    if (!!o->stream + !!o->udp + !!o->usb != 1) {
        fprintf(stderr, "mbc-recv: give exactly one input: a STREAM file (or - for stdin), --udp or --usb\n");
        return 2;
    }
    if (o->usb && tp_usb_parse_device(o->usb, &o->usb_cfg, &e) != RECV_OK) {
        fprintf(stderr, "mbc-recv: %s\n", e.msg);
        return 2;
    }
    if (o->fb_geometry && !o->fb) {
        fprintf(stderr, "mbc-recv: --fb-geometry goes with --fb FILE\n");
        return 2;
    }
    if (o->band > o->h)
        o->band = o->h;
    return 0;
}
