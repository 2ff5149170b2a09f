/* Command line of mbc-recv: the options (usage() lists them) and their
 * checks; every complaint names the option and what it expects. */
#ifndef MBC_RECV_OPTS_H
#define MBC_RECV_OPTS_H

#include <stdio.h>

#include "gpio.h"
#include "transport.h"

typedef struct recv_opts {
    const char *model, *stream;         /* MODEL.mbm; STREAM file or "-" (else NULL) */
    const char *udp, *usb;              /* --udp spec, --usb spec (parsed into usb_cfg) */
    const char *y4m, *png_dir, *last_png, *fb, *fb_geometry;
    tp_usb_config usb_cfg;              /* --usb-iface, --usb-ep, --usb-wait */
    gpio_config gpio;                   /* --gpio-* */
    unsigned w, h, band, sdl_scale;     /* --size, --band, --sdl-scale */
    long tail_ms, frames, link_timeout_ms;  /* frames 0: no --frames */
    int sdl, pace, hold, quiet, bilinear, fovy;
} recv_opts;

void recv_usage(FILE *f);
/* 0: run; 1: --help was printed; 2: a usage error (message printed). */
int recv_parse_args(int argc, char **argv, recv_opts *o);

#endif
