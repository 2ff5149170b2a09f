/* Band driver (include/mbc/render.h, docs/rendering.md): sorts the frame's
 * triangles by first row once (one counting-sort pass over 256 buckets),
 * then renders the frame band by band: clear the band's pixels and its
 * z-buffer, activate the triangles that start in it, rasterise every active
 * triangle over the band's rows, drop those that end in it, and hand the
 * band to the display. Each pixel sees the same triangles in the same order
 * whatever the band height, so every band height gives the same pixels. */
#include <string.h>

#include "mbc/error.h"
#include "render_internal.h"

/* The counting sort's 256 counters live in the band memory, which nothing
 * holds at the first band: the decoder's positions there are read by
 * add_mesh, the z-buffer and the set-up cache are written later. */
static void sort_triangles(mbc_render *r)
{
    uint16_t *h = r->zbuf;
    uint32_t i, b, sum = 0;

    memset(h, 0, R_SORT_BUCKETS * sizeof(uint16_t));
    for (i = 0; i < r->ntri; i++)
        h[r->bucket[i]]++;
    for (b = 0; b < R_SORT_BUCKETS; b++) {
        uint32_t c = h[b];
        h[b] = (uint16_t)sum;
        sum += c;
    }
    for (i = 0; i < r->ntri; i++)
        r->order[h[r->bucket[i]]++] = (uint16_t)i;
}

/* Store a 64-bit pattern n times from p (8-byte aligned). volatile keeps the
 * compiler from turning the loop into a memset call; it is the loop a
 * Cortex-M memset runs anyway. */
static void fill64(uint8_t *p, size_t n, uint64_t pat)
{
    volatile uint64_t *q = (volatile uint64_t *)(void *)p;
    size_t i = 0;

#if defined(__GNUC__) && defined(__thumb2__) && (defined(__ARM_ARCH_7M__) || defined(__ARM_ARCH_7EM__))
    /* Cortex-M3/M4/M7: 64 bytes a loop pass in four stores of four
     * registers, 6 instructions where the loop below takes 18 (M4 -20 K
     * instructions a QCIF frame: the frame's pixels and depths are 100 KB) */
    if (n >= 8) {
        register uint32_t w0 __asm__("r0") = (uint32_t)pat, w1 __asm__("r1") = (uint32_t)(pat >> 32);
        register uint32_t w2 __asm__("r2") = (uint32_t)pat, w3 __asm__("r3") = (uint32_t)(pat >> 32);
        uint8_t *d = p;
        size_t blocks = n / 8;
        __asm__ volatile("1:\n\t"
                         "stmia %0!, {r0-r3}\n\t"
                         "stmia %0!, {r0-r3}\n\t"
                         "stmia %0!, {r0-r3}\n\t"
                         "stmia %0!, {r0-r3}\n\t"
                         "subs %1, %1, #1\n\t"
                         "bne 1b"
                         : "+r"(d), "+r"(blocks)
                         : "r"(w0), "r"(w1), "r"(w2), "r"(w3)
                         : "cc", "memory");
        i = n & ~(size_t)7;
    }
#endif
    for (; i + 4 <= n; i += 4) {
        q[i] = pat;
        q[i + 1] = pat;
        q[i + 2] = pat;
        q[i + 3] = pat;
    }
    for (; i < n; i++)
        q[i] = pat;
}

/* Fill `bytes` bytes at p with the 8-byte pattern pat (in memory order, a
 * repeat of the pixel), pat3 for RGB888 (24 bytes, 8 pixels). */
static void fill_row(uint8_t *p, size_t bytes, const uint8_t *pat, unsigned period)
{
    size_t i = 0;

    if (((uintptr_t)p & 7u) == 0 && period == 8) {
        uint64_t v;
        memcpy(&v, pat, 8);
        fill64(p, bytes / 8, v);
        i = bytes & ~(size_t)7;
    } else if (EN_O8 && ((uintptr_t)p & 7u) == 0 && period == 24) {
        uint64_t v[3];
        size_t k, n = bytes / 24;
        volatile uint64_t *q = (volatile uint64_t *)(void *)p;
        memcpy(v, pat, 24);
        for (k = 0; k < n; k++) {
            q[3 * k] = v[0];
            q[3 * k + 1] = v[1];
            q[3 * k + 2] = v[2];
        }
        i = n * 24;
    }
    for (; i < bytes; i++)
        p[i] = pat[i % period];
}

static void clear_band(const mbc_render *r, uint8_t *pix, int32_t lines)
{
    const uint8_t *c = r->params.clear_rgb;
    size_t row = (size_t)r->width * r->bpp;
    uint8_t pat[24];
    unsigned k, period;
    int32_t y;

    /* depth: 0xFFFF everywhere (the far plane); the band's z-buffer is one block */
    fill64((uint8_t *)r->zbuf, ((size_t)r->width * (size_t)lines) / 4, ~(uint64_t)0);
    for (k = (unsigned)(((size_t)r->width * (size_t)lines) & ~(size_t)3);
         k < (unsigned)r->width * (unsigned)lines; k++)
        r->zbuf[k] = 0xFFFF;
    if (!EN_O8 || (EN_O5 && r->format == MBC_PIX_RGB565)) {
        uint16_t v = r_888_to_565(c[0], c[1], c[2]);
        for (k = 0; k < 4; k++)
            memcpy(pat + 2 * k, &v, 2);
        period = 8;
    } else {
        for (k = 0; k < 24; k++)
            pat[k] = c[k % 3];
        period = 24;
    }
    if (r->stride == row) {
        fill_row(pix, row * (size_t)lines, pat, period);
    } else {
        for (y = 0; y < lines; y++)
            fill_row(pix + (size_t)y * r->stride, row, pat, period);
    }
}

int mbc_render_band(mbc_render *r)
{
    r_band band;
    unsigned b = 0, s;
    uint32_t i, j, last_bucket, setups = 0;

    if (!r)
        return MBC_EINVAL;
    if (r->state == R_FRAME) {
        if (!r->buf[0])
            return MBC_ESTATE;
        sort_triangles(r);
        r->band_y = 0;
        r->cursor = 0;
        r->nactive = 0;
        r->ncont = 0;
        r->state = R_BANDS;
    } else if (r->state != R_BANDS) {
        if (r->state == R_IDLE && r->aborted) {
            r->aborted = 0;
            return MBC_RENDER_DONE;
        }
        return MBC_ESTATE;
    }
    if (r->band_y >= r->height) {
        r->state = R_IDLE;
        return MBC_RENDER_DONE;
    }
    if (r->whole_frame) {
        band.pix = r->buf[0] + (size_t)r->band_y * r->stride;
    } else {
        b = r->next_buf;
        if (r->busy[b])
            return MBC_RENDER_BUSY;
        band.pix = r->buf[b];
    }
    band.stride = r->stride;
    band.zb = r->zbuf;
    band.y0 = (int32_t)r->band_y;
    band.y1 = band.y0 + r->band_lines;
    if (band.y1 > r->height)
        band.y1 = r->height;
    clear_band(r, band.pix, band.y1 - band.y0);

    /* activate the triangles whose first row's bucket is reached; the
     * active list is order[0..nactive), in the part of order already read
     * (nactive <= cursor), so it needs no array of its own */
    s = r->sort_shift;
    last_bucket = (uint32_t)(band.y1 - 1) >> s;
    while (r->cursor < r->ntri && r->bucket[r->order[r->cursor]] <= last_bucket)
        r->order[r->nactive++] = r->order[r->cursor++];
    /* rasterise in activation order; keep those that continue below. The
     * ones continuing from the band above come first, in their order there,
     * so the i-th of them finds its set-up in cont[i], and the j-th kept one
     * leaves its set-up in cont[j] (j <= i: a slot already read) */
    for (i = j = 0; i < r->nactive; i++) {
        uint16_t t = r->order[i];
        const r_cont *in = i < r->ncont ? &r->cont[i] : NULL;
        r_cont *out = j + 1u <= (uint32_t)MBC_RENDER_SETUP_CACHE ? &r->cont[j] : NULL;
        int rc = r_raster_triangle(r, r->ref[t], &band, in, out);
        setups += (uint32_t)(rc & R_SET_UP) >> 1;
        if (rc & R_KEEP)
            r->order[j++] = t;
    }
    r->nactive = j;
    r->stats.setups += setups;
    r->ncont = j + 1u <= (uint32_t)MBC_RENDER_SETUP_CACHE ? j : (uint32_t)MBC_RENDER_SETUP_CACHE;

    r->band_y = (uint32_t)band.y1;
    r->stats.bands++;
    if (!r->whole_frame) {
        r->busy[b] = 1;
        r->next_buf = (uint8_t)((b + 1) % r->nbufs);
    }
    if (r->band_fn)
        r->band_fn(r->user, b, band.pix, band.stride, (unsigned)band.y0,
                   (unsigned)(band.y1 - band.y0));
    return MBC_OK;
}

void mbc_render_band_done(mbc_render *r, unsigned buf)
{
    if (r && buf < 2)
        r->busy[buf] = 0;
}

int mbc_render_frame(mbc_render *r)
{
    int rc;

    for (;;) {
        rc = mbc_render_band(r);
        if (rc == MBC_RENDER_DONE)
            return MBC_OK;
        if (rc == MBC_RENDER_BUSY)
            return MBC_ESTATE;
        if (rc < 0)
            return rc;
    }
}
