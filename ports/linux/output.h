/* Frame outputs of mbc-recv. The decoder renders RGB888 (whole frames in
 * mbc-recv's frame buffer, band by band); each band goes to every output's
 * band() as soon as it is drawn (the framebuffer writes it straight into
 * the mapped screen), and each finished frame to frame() (files, window).
 *
 *   output_fb.c    Linux framebuffer (/dev/fbN), RGB565 or XRGB8888, mmap;
 *                  also a regular file of the right size, for tests
 *   output_file.c  Y4M video (a file or stdout), numbered PNGs, last frame PNG
 *   output_sdl.c   SDL2 window with local controls (keys 1-6, 0, arrows, q) */
#ifndef MBC_OUTPUT_H
#define MBC_OUTPUT_H

#include <stddef.h>
#include <stdint.h>

#include "recv_error.h"

typedef struct recv_output recv_output;
struct recv_output {
    const char *kind;           /* "fb", "y4m", "png", "sdl" */
    int live;                   /* shows the picture while idle (fb, window) */
    /* rows [y, y + lines) of the frame, RGB888, `stride` bytes a row; may be NULL */
    void (*band)(recv_output *o, const uint8_t *rgb, size_t stride, unsigned y, unsigned lines);
    /* the whole frame; 0, or -1 with the reason in o->err; may be NULL */
    int (*frame)(recv_output *o, const uint8_t *rgb, size_t stride, unsigned fps);
    void (*close)(recv_output *o);  /* releases everything, frees o */
    recv_err err;
};

/* ---- framebuffer ---------------------------------------------------------- */
typedef struct out_fb_info {
    unsigned xres, yres, bpp;       /* visible mode */
    size_t line_length, map_size;
    unsigned x0, y0;                /* where the frame's top-left pixel goes */
    int is_device;
    uint8_t r_off, g_off, b_off;    /* channel bit offsets (32 bpp) */
} out_fb_info;

/* path: a framebuffer device (geometry from FBIOGET_VSCREENINFO /
 * FBIOGET_FSCREENINFO) or, with geometry "WxHxBPP" (BPP 16 = RGB565,
 * 32 = XRGB8888), a regular file of at least W*H*BPP/8 bytes. The w x h
 * frame is centred on the screen. */
recv_output *out_fb_open(const char *path, const char *geometry, unsigned w, unsigned h, recv_err *e);
void out_fb_get_info(const recv_output *o, out_fb_info *info);
/* The conversions used (exposed for tests): RGB888 -> RGB565 by truncation. */
static inline uint16_t out_rgb565(const uint8_t *p)
{
    return (uint16_t)(((p[0] >> 3) << 11) | ((p[1] >> 2) << 5) | (p[2] >> 3));
}

/* ---- files ------------------------------------------------------------------ */
/* Y4M video to path ("-": stdout); the header is written with the first
 * frame, at the session's frame rate. */
recv_output *out_y4m_open(const char *path, unsigned w, unsigned h, recv_err *e);
/* dir/frame_00001.png, ... (numbered from 1, as mbc-dec --png-dir). */
recv_output *out_png_dir_open(const char *dir, unsigned w, unsigned h, recv_err *e);
/* The last frame, written as a PNG at close. */
recv_output *out_png_last_open(const char *path, unsigned w, unsigned h, recv_err *e);

/* ---- SDL2 window ---------------------------------------------------------- */
enum out_sdl_action {
    SDL_ACT_NONE = 0,
    SDL_ACT_QUIT,               /* q, Esc, window closed */
    SDL_ACT_FEP,                /* keys 1-6: arg = FEP index 0..5 */
    SDL_ACT_NEUTRAL,            /* key 0 */
    SDL_ACT_TURN                /* arrows: arg = 0 left, 1 right, 2 up, 3 down */
};
typedef struct out_sdl_event { int action, arg; } out_sdl_event;

recv_output *out_sdl_open(unsigned w, unsigned h, unsigned scale, const char *title, recv_err *e);
/* Next pending user action (SDL_ACT_NONE when none); also redraws on expose. */
int out_sdl_poll(recv_output *o, out_sdl_event *ev);

#endif
