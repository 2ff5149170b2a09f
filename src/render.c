/* Rendering engine state (include/mbc/render.h, docs/rendering.md): memory
 * layout, camera constants of eq 3.4, frame parameters. The pipeline itself
 * is in render_clip.c (projection, clipping, triangle store), render_band.c
 * (band driver), raster_setup.c (edges, attribute planes), raster_rows.h
 * with raster_span*.c (span perspective, pixel loops) and texture.c (texels). */
#include <string.h>

#include "mbc/error.h"
#include "render_internal.h"

/* Each block starts on an 8-byte boundary. */
#define ALIGN8(n) (((n) + 7u) & ~(size_t)7u)

typedef struct layout {
    size_t zbuf, vert, vlight, vclip, ref, bucket, order, cont, total;
} layout;

static int make_layout(layout *l, unsigned width, unsigned band_lines, unsigned max_vertices,
                       unsigned max_triangles, uint32_t band_memory_min)
{
    size_t nv = (size_t)max_vertices + MBC_RENDER_CLIP_POOL, nt = max_triangles;
    size_t off = ALIGN8(sizeof(mbc_render));

    if (width < 1 || width > MBC_RENDER_MAX_SIZE || band_lines < 1 ||
        band_lines > MBC_RENDER_MAX_SIZE || max_vertices > 65535u - MBC_RENDER_CLIP_POOL ||
        max_triangles > 65535u || band_memory_min > MBC_RENDER_BAND_MEMORY_MAX)
        return 0;
    /* the band memory first: the z-buffer and the set-up cache, adjacent */
    l->zbuf = off;
    off = ALIGN8(off + (size_t)width * band_lines * sizeof(uint16_t));
    l->cont = off;
    off = ALIGN8(off + (size_t)MBC_RENDER_SETUP_CACHE * sizeof(r_cont));
    if (off - l->zbuf < R_SORT_BUCKETS * sizeof(uint16_t))
        off = ALIGN8(l->zbuf + R_SORT_BUCKETS * sizeof(uint16_t)); /* the sort's counters */
    if (off - l->zbuf < band_memory_min)
        off = ALIGN8(l->zbuf + band_memory_min); /* room the caller keeps there between frames */
    l->vert = off;
    off = ALIGN8(off + nv * sizeof(r_vert));
    l->vlight = off;
    off = ALIGN8(off + nv);
    l->vclip = off;
    off = ALIGN8(off + nv);
    l->ref = off;
    off = ALIGN8(off + nt * sizeof(uint16_t));
    l->bucket = off;
    off = ALIGN8(off + nt);
    l->order = off;
    off = ALIGN8(off + nt * sizeof(uint16_t));
    l->total = off;
    return 1;
}

size_t mbc_render_size(unsigned width, unsigned band_lines, unsigned max_vertices,
                       unsigned max_triangles)
{
    layout l;
    return make_layout(&l, width, band_lines, max_vertices, max_triangles, 0) ? l.total : 0;
}

size_t mbc_render_size_config(const mbc_render_config *cfg)
{
    layout l;
    return cfg && make_layout(&l, cfg->width, cfg->band_lines, cfg->max_vertices, cfg->max_triangles,
                              cfg->band_memory_min)
               ? l.total
               : 0;
}

int mbc_render_camera_fovy(mbc_render_camera *cam, mbc_q16_t near_q16, mbc_q16_t far_q16,
                           mbc_angle_t fovy, unsigned width, unsigned height)
{
    mbc_q30_t s, c;
    int64_t hy;

    if (!cam || fovy <= 0 || fovy >= MBC_ANGLE_HALF || width < 1 || height < 1 ||
        width > MBC_RENDER_MAX_SIZE || height > MBC_RENDER_MAX_SIZE || near_q16 <= 0)
        return MBC_EINVAL;
    /* tan(f / 2) = sin f / (1 + cos f): no half angle to round */
    s = mbc_sin_q30(fovy);
    c = mbc_cos_q30(fovy);
    if ((int64_t)c + MBC_Q30_ONE <= 0)
        return MBC_EINVAL;
    hy = ((int64_t)near_q16 * s + ((int64_t)c + MBC_Q30_ONE) / 2) / ((int64_t)c + MBC_Q30_ONE);
    if (hy < 1 || hy > INT32_MAX)
        return MBC_EINVAL;
    cam->near_q16 = near_q16;
    cam->far_q16 = far_q16;
    cam->hy_q16 = (mbc_q16_t)hy;
    hy = (hy * (int64_t)width + height / 2) / height;
    if (hy < 1 || hy > INT32_MAX)
        return MBC_EINVAL;
    cam->hx_q16 = (mbc_q16_t)hy;
    return MBC_OK;
}

static int camera_constants(mbc_render *r, const mbc_render_camera *c)
{
    int64_t mx, my, gx, gy, ff;
    int64_t d = c->near_q16, f = c->far_q16;

    if (d <= 0 || f <= d || f > 256 * d || c->hx_q16 <= 0 || c->hy_q16 <= 0)
        return MBC_EINVAL;
    /* F / (F - D) <= 1024 keeps zk in range (F >= 1.001 D) */
    if ((f - d) * 1024 < f)
        return MBC_EINVAL;
    /* pixels per eye unit at z_E = D: (W/2) / h_x, Q16 */
    mx = ((int64_t)r->width * 32768 * 65536 + c->hx_q16 / 2) / c->hx_q16;
    my = ((int64_t)r->height * 32768 * 65536 + c->hy_q16 / 2) / c->hy_q16;
    if (mx < 1 || my < 1 || mx > ((int64_t)32767 << 16) || my > ((int64_t)32767 << 16))
        return MBC_EINVAL;
    /* guard planes: |x_E / z_E| <= (W/2 + guard) / (mx D) (Q16) */
    gx = (mx * d) >> 16; /* mx D, Q16 */
    gy = (my * d) >> 16;
    if (gx < 1 || gy < 1)
        return MBC_EINVAL;
    gx = (((int64_t)r->width / 2 + MBC_RENDER_GUARD_PX) << 32) / gx;
    gy = (((int64_t)r->height / 2 + MBC_RENDER_GUARD_PX) << 32) / gy;
    if (gx > INT32_MAX || gy > INT32_MAX || gx < 1 || gy < 1)
        return MBC_EINVAL;
    ff = (f * 65536 + (f - d) / 2) / (f - d); /* F / (F - D), Q16 */
    r->cam = *c;
    r->mx_q16 = (int32_t)mx;
    r->my_q16 = (int32_t)my;
    r->gx_q16 = (int32_t)gx;
    r->gy_q16 = (int32_t)gy;
    r->gxo_q8 = (r->width / 2 + MBC_RENDER_GUARD_PX) * R_ONE;
    r->gyo_q8 = (r->height / 2 + MBC_RENDER_GUARD_PX) * R_ONE;
    r->zk = ff * 65535;
    /* ~2^64 / zk, the inverse of zk: below 2^32, as F <= 256 D makes zk >= 65793 * 65535 */
    r->zc = (uint32_t)(UINT64_MAX / (uint64_t)r->zk);
    return MBC_OK;
}

int mbc_render_init(mbc_render **out, void *mem, size_t size, const mbc_render_config *cfg)
{
    layout l;
    mbc_render *r;
    uint8_t *base = mem;
    mbc_render_camera cam;
    int err;

    if (!out)
        return MBC_EINVAL;
    *out = NULL;
    if (!mem || !cfg || cfg->height < 1 || cfg->height > MBC_RENDER_MAX_SIZE ||
        cfg->band_lines > cfg->height || cfg->format > MBC_PIX_RGB888 ||
        !make_layout(&l, cfg->width, cfg->band_lines, cfg->max_vertices, cfg->max_triangles,
                     cfg->band_memory_min))
        return MBC_EINVAL;
    if (((uintptr_t)mem & 7u) != 0)
        return MBC_EALIGN;
    if (size < l.total)
        return MBC_ESMALL;
    r = (mbc_render *)mem;
    memset(r, 0, sizeof(*r));
    r->width = cfg->width;
    r->height = cfg->height;
    r->band_lines = cfg->band_lines;
    r->format = cfg->format;
    r->bpp = cfg->format == MBC_PIX_RGB565 ? 2 : 3;
    r->max_vertices = cfg->max_vertices;
    r->max_triangles = cfg->max_triangles;
    r->zbuf = (uint16_t *)(void *)(base + l.zbuf);
    r->vert = (r_vert *)(void *)(base + l.vert);
    r->vlight = base + l.vlight;
    r->vclip = base + l.vclip;
    r->ref = (uint16_t *)(void *)(base + l.ref);
    r->bucket = base + l.bucket;
    r->order = (uint16_t *)(void *)(base + l.order);
    r->cont = (r_cont *)(void *)(base + l.cont);  /* (no entries if MBC_RENDER_SETUP_CACHE is 0) */
    /* bucket = first row >> sort_shift < R_SORT_BUCKETS */
    while (((unsigned)(r->height - 1) >> r->sort_shift) >= R_SORT_BUCKETS)
        r->sort_shift++;
    /* the shared benchmark's camera: fovy 30 degrees, D = 4, F = 9 */
    err = mbc_render_camera_fovy(&cam, MBC_Q16(4), MBC_Q16(9), MBC_ANGLE_DEG(30, 1), r->width,
                                 r->height);
    if (err == MBC_OK)
        err = camera_constants(r, &cam);
    if (err != MBC_OK)
        return err;
    *out = r;
    return MBC_OK;
}

int mbc_render_set_camera(mbc_render *r, const mbc_render_camera *cam)
{
    if (!r || !cam)
        return MBC_EINVAL;
    if (r->state != R_IDLE)
        return MBC_ESTATE;
    return camera_constants(r, cam);
}

int mbc_render_set_output(mbc_render *r, void *buf0, void *buf1, size_t stride, int whole_frame,
                          mbc_render_band_fn fn, void *user)
{
    if (!r || !buf0 || (whole_frame && buf1) || stride < (size_t)r->width * r->bpp)
        return MBC_EINVAL;
    if (r->state == R_BANDS)
        return MBC_ESTATE;
    if (r->format == MBC_PIX_RGB565 &&
        ((((uintptr_t)buf0 | (uintptr_t)buf1 | (uintptr_t)stride) & 1u) != 0))
        return MBC_EALIGN;
    r->buf[0] = buf0;
    r->buf[1] = buf1;
    r->nbufs = buf1 ? 2 : 1;
    r->stride = stride;
    r->whole_frame = whole_frame ? 1 : 0;
    r->band_fn = fn;
    r->user = user;
    r->busy[0] = r->busy[1] = 0;
    r->next_buf = 0;
    return MBC_OK;
}

int mbc_render_begin(mbc_render *r, const mbc_render_params *p)
{
    if (!r || !p)
        return MBC_EINVAL;
    if (r->state == R_BANDS)
        return MBC_ESTATE;
    if (p->texture) {
        const mbc_texture *t = p->texture;
        if (!t->texels || t->format > MBC_PIX_RGB888 || t->width < 1 ||
            t->width > MBC_RENDER_MAX_TEX || t->height < 1 || t->height > MBC_RENDER_MAX_TEX ||
            (1u << t->log2_width) != t->width || (1u << t->log2_height) != t->height)
            return MBC_EINVAL;
        r->tex = *t;
        r->tk.wm = t->width - 1u;
        r->tk.hmax = (int32_t)t->height - 1;
        r->tk.lw = t->log2_width;
        r->tk.shu = (uint8_t)(21 - t->log2_width);
        r->tk.shv = (uint8_t)(21 - t->log2_height);
        r->tk.bsh[0] = (uint8_t)(33 - t->log2_width);
        r->tk.bsh[1] = (uint8_t)(33 - t->log2_height);
    } else {
        memset(&r->tex, 0, sizeof(r->tex));
    }
    r->params = *p;
    r->params.texture = NULL;  /* use r->tex */
    r->textured = p->texture != NULL;
    r->lit = !r->textured || (p->flags & MBC_RENDER_LIGHT) != 0;
    r_pick_rows(r, 1);
    if (!r->rows)
        return MBC_EUNSUPPORTED; /* a mode compiled out (raster_span.c) */
    r->nvert = r->npool = r->ntri = 0;
    r->nmesh = r->nref = r->nptri = 0;
    r->aborted = 0;
    memset(&r->stats, 0, sizeof(r->stats));
    r->state = R_FRAME;
    return MBC_OK;
}

void *mbc_render_vertex_memory(mbc_render *r, size_t *bytes)
{
    if (!r || !bytes)
        return NULL;
    *bytes = ((size_t)r->max_vertices + MBC_RENDER_CLIP_POOL) * sizeof(r_vert);
    return r->vert;
}

size_t mbc_render_band_memory_size(unsigned width, unsigned band_lines)
{
    layout l;
    return make_layout(&l, width, band_lines, 0, 0, 0) ? l.vert - l.zbuf : 0;
}

void *mbc_render_band_memory(mbc_render *r, size_t *bytes)
{
    if (!r || !bytes)
        return NULL;
    /* the band memory runs up to the vertex cache (make_layout) */
    *bytes = (size_t)((const uint8_t *)r->vert - (const uint8_t *)r->zbuf);
    return r->zbuf;
}

int mbc_render_busy(const mbc_render *r)
{
    return r && ((r->state == R_BANDS && r->band_y < r->height) || r->state == R_FRAME);
}

void mbc_render_abort(mbc_render *r)
{
    if (r && r->state != R_IDLE) {
        r->state = R_IDLE;
        r->aborted = 1;
    }
}

void mbc_render_get_stats(const mbc_render *r, mbc_render_stats *s)
{
    if (!r || !s)
        return;
    *s = r->stats;
}
