/* File outputs (output.h): Y4M video, numbered PNGs, the last frame as a
 * PNG; all through image_io.h. Frames come whole (mbc-recv keeps one). */
#define _POSIX_C_SOURCE 200809L
#include "output.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "image_io.h"

typedef struct out_file {
    recv_output base;           /* first: the output is the file */
    FILE *f;                    /* Y4M */
    int header_done;
    unsigned w, h, count;
    uint8_t *last;              /* last frame (PNG at close) */
    char path[4096];
} out_file;

static out_file *file_new(const char *kind, const char *path, unsigned w, unsigned h, recv_err *e)
{
    out_file *o = calloc(1, sizeof *o);
    if (!o) {
        recv_err_set(e, RECV_EIO, "%s: out of memory", path);
        return NULL;
    }
    o->base.kind = kind;
    o->w = w;
    o->h = h;
    snprintf(o->path, sizeof o->path, "%s", path);
    return o;
}

static int y4m_frame(recv_output *out, const uint8_t *rgb, size_t stride, unsigned fps)
{
    out_file *o = (out_file *)(void *)out;
    (void)stride;               /* whole frames are packed: stride = 3 w */
    if (!o->header_done) {
        if (y4m_write_header(o->f, (int)o->w, (int)o->h, (int)fps) != 0) {
            recv_err_set(&out->err, RECV_EIO, "%s: cannot write the Y4M header", o->path);
            return -1;
        }
        o->header_done = 1;
    }
    if (y4m_write_frame(o->f, rgb, (int)o->w, (int)o->h) != 0 || fflush(o->f) != 0) {
        recv_err_set(&out->err, RECV_EIO, "%s: write failed: %s", o->path, strerror(errno));
        return -1;
    }
    return 0;
}

static void y4m_close(recv_output *out)
{
    out_file *o = (out_file *)(void *)out;
    if (o->f && o->f != stdout)
        fclose(o->f);
    else if (o->f)
        fflush(o->f);
    free(o);
}

recv_output *out_y4m_open(const char *path, unsigned w, unsigned h, recv_err *e)
{
    out_file *o;
    if ((w & 1) || (h & 1)) {
        recv_err_set(e, RECV_EUSAGE, "-o %s: Y4M (4:2:0) needs an even width and height, not %ux%u", path, w, h);
        return NULL;
    }
    if (!(o = file_new("y4m", path, w, h, e)))
        return NULL;
    o->f = strcmp(path, "-") ? fopen(path, "wb") : stdout;
    if (!o->f) {
        recv_err_set(e, errno == EACCES ? RECV_EACCESS : RECV_EIO, "-o %s: cannot create: %s", path, strerror(errno));
        free(o);
        return NULL;
    }
    o->base.frame = y4m_frame;
    o->base.close = y4m_close;
    return &o->base;
}

static int png_dir_frame(recv_output *out, const uint8_t *rgb, size_t stride, unsigned fps)
{
    out_file *o = (out_file *)(void *)out;
    char p[4200];
    (void)stride;
    (void)fps;
    snprintf(p, sizeof p, "%s/frame_%05u.png", o->path, ++o->count);
    if (img_write_png(p, rgb, (int)o->w, (int)o->h) != 0) {
        recv_err_set(&out->err, RECV_EIO, "%s: cannot write the PNG", p);
        return -1;
    }
    return 0;
}

static void plain_close(recv_output *out)
{
    free(out);
}

recv_output *out_png_dir_open(const char *dir, unsigned w, unsigned h, recv_err *e)
{
    out_file *o;
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        recv_err_set(e, errno == EACCES ? RECV_EACCESS : RECV_EIO, "--png-dir %s: cannot create: %s", dir,
                     strerror(errno));
        return NULL;
    }
    if (!(o = file_new("png", dir, w, h, e)))
        return NULL;
    o->base.frame = png_dir_frame;
    o->base.close = plain_close;
    return &o->base;
}

static int png_last_frame(recv_output *out, const uint8_t *rgb, size_t stride, unsigned fps)
{
    out_file *o = (out_file *)(void *)out;
    (void)stride;
    (void)fps;
    memcpy(o->last, rgb, (size_t)o->w * o->h * 3);
    o->count++;
    return 0;
}

static void png_last_close(recv_output *out)
{
    out_file *o = (out_file *)(void *)out;
    if (o->count && img_write_png(o->path, o->last, (int)o->w, (int)o->h) != 0)
        fprintf(stderr, "--last-png %s: cannot write the last frame\n", o->path);
    free(o->last);
    free(o);
}

recv_output *out_png_last_open(const char *path, unsigned w, unsigned h, recv_err *e)
{
    out_file *o = file_new("png", path, w, h, e);
    if (!o)
        return NULL;
    if (!(o->last = malloc((size_t)w * h * 3))) {
        recv_err_set(e, RECV_EIO, "--last-png %s: out of memory", path);
        free(o);
        return NULL;
    }
    o->base.frame = png_last_frame;
    o->base.close = png_last_close;
    return &o->base;
}
