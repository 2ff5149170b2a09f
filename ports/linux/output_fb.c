/* Framebuffer output (output.h): the screen is mapped once and every band
 * the renderer finishes is converted (RGB888 -> RGB565 or XRGB8888) and
 * written straight into it, centred. A regular file of the right size
 * stands in for the device in tests: the geometry then comes from the
 * command line instead of FBIOGET_VSCREENINFO / FBIOGET_FSCREENINFO. */
#define _DEFAULT_SOURCE
#include "output.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/fb.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

typedef struct out_fb {
    recv_output base;           /* first: the output is the screen */
    int fd;
    uint8_t *map, *origin;      /* mapping, and the frame's top-left pixel in it */
    out_fb_info info;
    unsigned w, h;
} out_fb;

static void fb_band(recv_output *o, const uint8_t *rgb, size_t stride, unsigned y, unsigned lines)
{
    out_fb *f = (out_fb *)(void *)o;
    unsigned r, x;
    for (r = 0; r < lines; r++) {
        const uint8_t *s = rgb + (size_t)r * stride;
        uint8_t *d = f->origin + (size_t)(y + r) * f->info.line_length;
        if (f->info.bpp == 16) {
            for (x = 0; x < f->w; x++, s += 3, d += 2) {
                uint16_t v = out_rgb565(s);
                memcpy(d, &v, 2);       /* native-endian pixel, any alignment */
            }
        } else {
            for (x = 0; x < f->w; x++, s += 3, d += 4) {
                uint32_t v = ((uint32_t)s[0] << f->info.r_off) | ((uint32_t)s[1] << f->info.g_off) |
                             ((uint32_t)s[2] << f->info.b_off);
                memcpy(d, &v, 4);
            }
        }
    }
}

static void fb_close(recv_output *o)
{
    out_fb *f = (out_fb *)(void *)o;
    if (f->map)
        munmap(f->map, f->info.map_size);
    if (f->fd >= 0)
        close(f->fd);
    free(f);
}

void out_fb_get_info(const recv_output *o, out_fb_info *info)
{
    *info = ((const out_fb *)(const void *)o)->info;
}

static int parse_geometry(const char *g, unsigned *w, unsigned *h, unsigned *bpp)
{
    char tail;
    if (!g || sscanf(g, "%ux%ux%u%c", w, h, bpp, &tail) != 3 || *w < 1 || *h < 1 || *w > 8192 || *h > 8192 ||
        (*bpp != 16 && *bpp != 32))
        return -1;
    return 0;
}

/* Mode of a real framebuffer; RECV_OK or an error naming what it is. */
static int query_device(out_fb *f, const char *path, recv_err *e)
{
    struct fb_var_screeninfo v;
    struct fb_fix_screeninfo x;
    if (ioctl(f->fd, FBIOGET_VSCREENINFO, &v) != 0 || ioctl(f->fd, FBIOGET_FSCREENINFO, &x) != 0)
        return recv_err_set(e, RECV_ENODEV, "--fb %s: not a framebuffer (FBIOGET_VSCREENINFO: %s)", path,
                            strerror(errno));
    if (x.type != FB_TYPE_PACKED_PIXELS || (x.visual != FB_VISUAL_TRUECOLOR && x.visual != FB_VISUAL_DIRECTCOLOR))
        return recv_err_set(e, RECV_ENODEV, "--fb %s: not a packed true-colour framebuffer (type %u, visual %u)", path,
                            x.type, x.visual);
    f->info.xres = v.xres;
    f->info.yres = v.yres;
    f->info.bpp = v.bits_per_pixel;
    f->info.line_length = x.line_length;
    f->info.map_size = x.smem_len;
    if (v.bits_per_pixel == 16) {
        if (v.red.offset != 11 || v.red.length != 5 || v.green.offset != 5 || v.green.length != 6 ||
            v.blue.offset != 0 || v.blue.length != 5)
            return recv_err_set(e, RECV_ENODEV,
                                "--fb %s: 16 bpp but not RGB565 (red %u/%u, green %u/%u, blue %u/%u offset/length)",
                                path, v.red.offset, v.red.length, v.green.offset, v.green.length, v.blue.offset,
                                v.blue.length);
    } else if (v.bits_per_pixel == 32) {
        if (v.red.length != 8 || v.green.length != 8 || v.blue.length != 8 || v.red.offset % 8 ||
            v.green.offset % 8 || v.blue.offset % 8 || v.red.offset > 24 || v.green.offset > 24 || v.blue.offset > 24)
            return recv_err_set(e, RECV_ENODEV, "--fb %s: 32 bpp but not 8 bits a channel (red %u/%u, green %u/%u, "
                                "blue %u/%u)", path, v.red.offset, v.red.length, v.green.offset, v.green.length,
                                v.blue.offset, v.blue.length);
        f->info.r_off = (uint8_t)v.red.offset;
        f->info.g_off = (uint8_t)v.green.offset;
        f->info.b_off = (uint8_t)v.blue.offset;
    } else {
        return recv_err_set(e, RECV_ENODEV, "--fb %s: %u bits per pixel not supported (RGB565 or XRGB8888; "
                            "fbset -depth 16 or 32 changes the mode)", path, v.bits_per_pixel);
    }
    /* the visible part starts at the panning offset */
    f->info.x0 = v.xoffset;
    f->info.y0 = v.yoffset;
    return RECV_OK;
}

recv_output *out_fb_open(const char *path, const char *geometry, unsigned w, unsigned h, recv_err *e)
{
    out_fb *f = calloc(1, sizeof *f);
    struct stat st;
    unsigned gw, gh, gbpp;
    if (!f) {
        recv_err_set(e, RECV_EIO, "--fb %s: out of memory", path);
        return NULL;
    }
    f->fd = -1;
    f->w = w;
    f->h = h;
    f->base.kind = "fb";
    f->base.live = 1;
    f->base.band = fb_band;
    f->base.close = fb_close;
    f->fd = open(path, O_RDWR | O_CLOEXEC);
    if (f->fd < 0) {
        int err = errno;
        if (err == EACCES)
            recv_err_set(e, RECV_EACCESS, "--fb %s: permission denied: framebuffers belong to the video group "
                         "(sudo usermod -aG video $USER, then log in again)", path);
        else if (err == ENOENT)
            recv_err_set(e, RECV_ENODEV, "--fb %s: no such framebuffer or file (ls /dev/fb*; fbset -i shows the mode; "
                         "is a display driver loaded?)", path);
        else
            recv_err_set(e, RECV_EIO, "--fb %s: cannot open: %s", path, strerror(err));
        goto fail;
    }
    if (fstat(f->fd, &st) != 0) {
        recv_err_set(e, RECV_EIO, "--fb %s: fstat: %s", path, strerror(errno));
        goto fail;
    }
    if (S_ISCHR(st.st_mode)) {
        if (geometry) {
            recv_err_set(e, RECV_EUSAGE, "--fb-geometry %s: only for regular files; %s reports its own mode", geometry,
                         path);
            goto fail;
        }
        if (query_device(f, path, e) != RECV_OK)
            goto fail;
        f->info.is_device = 1;
    } else if (S_ISREG(st.st_mode)) {
        if (parse_geometry(geometry, &gw, &gh, &gbpp) != 0) {
            recv_err_set(e, RECV_EUSAGE, "--fb %s is a regular file: give its layout with --fb-geometry WxHxBPP "
                         "(BPP 16 = RGB565, 32 = XRGB8888), e.g. 320x240x16%s%s", path,
                         geometry ? "; got " : "", geometry ? geometry : "");
            goto fail;
        }
        f->info.xres = gw;
        f->info.yres = gh;
        f->info.bpp = gbpp;
        f->info.line_length = (size_t)gw * gbpp / 8;
        f->info.map_size = f->info.line_length * gh;
        f->info.r_off = 16;
        f->info.g_off = 8;
        f->info.b_off = 0;
        if ((uint64_t)st.st_size < f->info.map_size) {
            recv_err_set(e, RECV_EUSAGE, "--fb %s: the file has %lld bytes, %ux%ux%u needs %zu "
                         "(truncate -s %zu %s)", path, (long long)st.st_size, gw, gh, gbpp, f->info.map_size,
                         f->info.map_size, path);
            goto fail;
        }
    } else {
        recv_err_set(e, RECV_ENODEV, "--fb %s: neither a framebuffer device nor a regular file", path);
        goto fail;
    }
    if (w > f->info.xres || h > f->info.yres) {
        recv_err_set(e, RECV_EUSAGE, "--fb %s: the %ux%u frame does not fit the %ux%u screen (pick a smaller --size)",
                     path, w, h, f->info.xres, f->info.yres);
        goto fail;
    }
    f->info.x0 += (f->info.xres - w) / 2;
    f->info.y0 += (f->info.yres - h) / 2;
    if ((size_t)(f->info.y0 + h - 1) * f->info.line_length + (size_t)(f->info.x0 + w) * f->info.bpp / 8 >
        f->info.map_size) {
        recv_err_set(e, RECV_EIO, "--fb %s: the visible area lies outside the %zu-byte framebuffer memory", path,
                     f->info.map_size);
        goto fail;
    }
    f->map = mmap(NULL, f->info.map_size, PROT_READ | PROT_WRITE, MAP_SHARED, f->fd, 0);
    if (f->map == MAP_FAILED) {
        f->map = NULL;
        recv_err_set(e, RECV_EIO, "--fb %s: mmap of %zu bytes: %s", path, f->info.map_size, strerror(errno));
        goto fail;
    }
    f->origin = f->map + (size_t)f->info.y0 * f->info.line_length + (size_t)f->info.x0 * f->info.bpp / 8;
    return &f->base;
fail:
    fb_close(&f->base);
    return NULL;
}
