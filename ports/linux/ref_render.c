/* mbc reference renderer on OSMesa: see ref_render.h for the GL state contract. */
#define _POSIX_C_SOURCE 200112L /* setenv */

#include "ref_render.h"

#include <GL/osmesa.h>
#include <GL/gl.h>

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Under AddressSanitizer, LeakSanitizer would report Mesa's own one-time
 * allocations that it orphans at exit (see osmesa.supp for the valgrind
 * view). Any program linking this file gets this default suppression: only
 * blocks allocated inside libOSMesa are ignored; blocks allocated by our code
 * are still reported. LSAN_OPTIONS=suppressions=... still applies on top. */
#if defined(__SANITIZE_ADDRESS__)
#define MBC_REF_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MBC_REF_ASAN 1
#endif
#endif
#ifdef MBC_REF_ASAN
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void)
{
    return "leak:libOSMesa.so\n";
}
#endif

struct mbc_ref_ctx {
    OSMesaContext osm;
    int max_w, max_h;
    uint8_t *buf;           /* max_w * max_h * 4, RGBA, bottom row first */
    GLuint tex_name;
    int tex_valid;          /* texture object holds an upload */
    unsigned tex_key;       /* cache_key of that upload (0: never reused) */
    int tex_w, tex_h;
    uint8_t *tex_rows;      /* flip buffer for uploads */
    size_t tex_rows_size;
    char renderer[128];
    int depth_bits;
};

static void ref_log(const char *what)
{
    fprintf(stderr, "mbc_ref: %s\n", what);
}

const char *mbc_ref_strerror(int err)
{
    switch (err) {
    case MBC_REF_OK: return "success";
    case MBC_REF_EINVAL: return "invalid argument";
    case MBC_REF_ESIZE: return "size out of range";
    case MBC_REF_ENOMEM: return "out of memory";
    case MBC_REF_EOSMESA: return "OSMesa failure";
    case MBC_REF_EGL: return "OpenGL error";
    default: return "unknown error";
    }
}

static int make_current(mbc_ref_ctx *c, int w, int h)
{
    if (!OSMesaMakeCurrent(c->osm, c->buf, GL_UNSIGNED_BYTE, w, h)) {
        ref_log("OSMesaMakeCurrent failed");
        return MBC_REF_EOSMESA;
    }
    /* Default Y_UP = 1 (row 0 of the buffer is the bottom); the read-back
     * flips. Row length = width. Set explicitly so the contract holds. */
    OSMesaPixelStore(OSMESA_Y_UP, 1);
    OSMesaPixelStore(OSMESA_ROW_LENGTH, w);
    return MBC_REF_OK;
}

int mbc_ref_init(mbc_ref_ctx **ctx, int max_w, int max_h)
{
    mbc_ref_ctx *c;
    const GLubyte *name;
    GLint bits = 0;
    int err;

    if (!ctx) {
        ref_log("mbc_ref_init: ctx is NULL");
        return MBC_REF_EINVAL;
    }
    *ctx = NULL;
    if (max_w <= 0 || max_h <= 0 || max_w > 16384 || max_h > 16384) {
        ref_log("mbc_ref_init: max size out of range (1..16384)");
        return MBC_REF_ESIZE;
    }
    /* Repeatability: one llvmpipe thread, no on-disk shader cache, unless the
     * caller chose otherwise. GALLIUM_DRIVER is never touched. */
    if (setenv("LP_NUM_THREADS", "1", 0) != 0 ||
        setenv("MESA_SHADER_CACHE_DISABLE", "true", 0) != 0) {
        ref_log("mbc_ref_init: setenv failed");
        return MBC_REF_ENOMEM;
    }
    c = calloc(1, sizeof(*c));
    if (!c) {
        ref_log("mbc_ref_init: out of memory");
        return MBC_REF_ENOMEM;
    }
    c->max_w = max_w;
    c->max_h = max_h;
    c->buf = malloc((size_t)max_w * (size_t)max_h * 4u);
    if (!c->buf) {
        ref_log("mbc_ref_init: out of memory (colour buffer)");
        free(c);
        return MBC_REF_ENOMEM;
    }
    c->osm = OSMesaCreateContextExt(OSMESA_RGBA, 16, 0, 0, NULL);
    if (!c->osm) {
        ref_log("OSMesaCreateContextExt(OSMESA_RGBA, 16, 0, 0) failed");
        free(c->buf);
        free(c);
        return MBC_REF_EOSMESA;
    }
    err = make_current(c, max_w, max_h);
    if (err) {
        mbc_ref_free(c);
        return err;
    }
    name = glGetString(GL_RENDERER);
    snprintf(c->renderer, sizeof(c->renderer), "%s", name ? (const char *)name : "?");
    glGetIntegerv(GL_DEPTH_BITS, &bits);
    c->depth_bits = (int)bits;
    glGenTextures(1, &c->tex_name);
    if (glGetError() != GL_NO_ERROR) {
        ref_log("mbc_ref_init: GL error during setup");
        mbc_ref_free(c);
        return MBC_REF_EGL;
    }
    *ctx = c;
    return MBC_REF_OK;
}

void mbc_ref_free(mbc_ref_ctx *c)
{
    if (!c)
        return;
    /* Destroying the (unshared) context frees its texture object. */
    if (c->osm)
        OSMesaDestroyContext(c->osm);
    free(c->tex_rows);
    free(c->buf);
    free(c);
}

const char *mbc_ref_renderer_name(const mbc_ref_ctx *c)
{
    return c ? c->renderer : "";
}

int mbc_ref_depth_bits(const mbc_ref_ctx *c)
{
    return c ? c->depth_bits : -1;
}

static int upload_texture(mbc_ref_ctx *c, const mbc_ref_texture *t)
{
    size_t row = (size_t)t->width * 3u;
    size_t need = row * (size_t)t->height;
    GLint max_size = 0;
    int y;

    if (t->cache_key != 0 && c->tex_valid && c->tex_key == t->cache_key &&
        c->tex_w == t->width && c->tex_h == t->height)
        return MBC_REF_OK;
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
    if (t->width > max_size || t->height > max_size) {
        ref_log("mbc_ref_render: texture larger than GL_MAX_TEXTURE_SIZE");
        return MBC_REF_ESIZE;
    }
    if (need > c->tex_rows_size) {
        uint8_t *p = realloc(c->tex_rows, need);
        if (!p) {
            ref_log("mbc_ref_render: out of memory (texture)");
            return MBC_REF_ENOMEM;
        }
        c->tex_rows = p;
        c->tex_rows_size = need;
    }
    /* GL's first row is t = 0 (bottom): upload the image bottom row first. */
    for (y = 0; y < t->height; y++)
        memcpy(c->tex_rows + (size_t)y * row, t->rgb + (size_t)(t->height - 1 - y) * row, row);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    glPixelStorei(GL_UNPACK_SKIP_ROWS, 0);
    glPixelStorei(GL_UNPACK_SKIP_PIXELS, 0);
    glBindTexture(GL_TEXTURE_2D, c->tex_name);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, 0);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, t->width, t->height, 0, GL_RGB, GL_UNSIGNED_BYTE,
                 c->tex_rows);
    c->tex_valid = 1;
    c->tex_key = t->cache_key;
    c->tex_w = t->width;
    c->tex_h = t->height;
    return MBC_REF_OK;
}

static void set_fixed_state(const mbc_ref_view *v)
{
    static const GLenum off[] = {
        GL_LIGHTING, GL_BLEND, GL_ALPHA_TEST, GL_FOG, GL_DITHER, GL_STENCIL_TEST,
        GL_SCISSOR_TEST, GL_POLYGON_OFFSET_FILL, GL_COLOR_MATERIAL, GL_NORMALIZE,
        GL_MULTISAMPLE
    };
    size_t i;

    for (i = 0; i < sizeof(off) / sizeof(off[0]); i++)
        glDisable(off[i]);
    glViewport(0, 0, v->width, v->height);
    glDepthRange(0.0, 1.0);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glFrontFace(GL_CCW);
    glCullFace(GL_BACK);
    if (v->cull_back)
        glEnable(GL_CULL_FACE);
    else
        glDisable(GL_CULL_FACE);
    glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
    glShadeModel(GL_SMOOTH);
    glHint(GL_PERSPECTIVE_CORRECTION_HINT, GL_NICEST);
    glMatrixMode(GL_TEXTURE);
    glLoadIdentity();
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixf(v->projection);
    glMatrixMode(GL_MODELVIEW);
    glLoadMatrixf(v->modelview);
    glClearColor(v->clear_rgb[0] / 255.0f, v->clear_rgb[1] / 255.0f, v->clear_rgb[2] / 255.0f,
                 1.0f);
    glClearDepth(1.0);
}

static void set_texture_state(const mbc_ref_ctx *c, const mbc_ref_view *v)
{
    GLint filt = v->filter_linear ? GL_LINEAR : GL_NEAREST;

    glEnable(GL_TEXTURE_2D);
    glBindTexture(GL_TEXTURE_2D, c->tex_name);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filt);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filt);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, v->wrap_s_repeat ? GL_REPEAT : GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, v->wrap_t_repeat ? GL_REPEAT : GL_CLAMP_TO_EDGE);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, v->texture_modulate ? GL_MODULATE : GL_REPLACE);
}

int mbc_ref_render(mbc_ref_ctx *c, const mbc_ref_view *v, const mbc_ref_mesh *m,
                   const mbc_ref_texture *t, uint8_t *rgb_out)
{
    int err, y;
    GLenum gl_err;

    if (!c || !v || !m) {
        ref_log("mbc_ref_render: NULL ctx, view or mesh");
        return MBC_REF_EINVAL;
    }
    if (v->width <= 0 || v->height <= 0 || v->width > c->max_w || v->height > c->max_h) {
        ref_log("mbc_ref_render: frame size outside 1..max_w x 1..max_h");
        return MBC_REF_ESIZE;
    }
    if (m->tri_count < 0 || m->tri_count > INT_MAX / 3 || (m->tri_count > 0 && !m->pos)) {
        ref_log("mbc_ref_render: bad mesh (negative count or no positions)");
        return MBC_REF_EINVAL;
    }
    if (t && (!t->rgb || t->width <= 0 || t->height <= 0 || (m->tri_count > 0 && !m->uv))) {
        ref_log("mbc_ref_render: bad texture (no pixels, size <= 0, or mesh without uv)");
        return MBC_REF_EINVAL;
    }
    err = make_current(c, v->width, v->height);
    if (err)
        return err;
    while (glGetError() != GL_NO_ERROR) {
    }

    set_fixed_state(v);
    if (t) {
        err = upload_texture(c, t);
        if (err)
            return err;
        set_texture_state(c, v);
    } else {
        glDisable(GL_TEXTURE_2D);
    }

    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

    if (m->tri_count > 0) {
        glEnableClientState(GL_VERTEX_ARRAY);
        glVertexPointer(3, GL_FLOAT, 0, m->pos);
        if (t) {
            glEnableClientState(GL_TEXTURE_COORD_ARRAY);
            glTexCoordPointer(2, GL_FLOAT, 0, m->uv);
        } else {
            glDisableClientState(GL_TEXTURE_COORD_ARRAY);
        }
        if (m->rgb) {
            glEnableClientState(GL_COLOR_ARRAY);
            glColorPointer(3, GL_FLOAT, 0, m->rgb);
        } else {
            glDisableClientState(GL_COLOR_ARRAY);
            glColor4f(1.0f, 1.0f, 1.0f, 1.0f);
        }
        glDisableClientState(GL_NORMAL_ARRAY);
        glDrawArrays(GL_TRIANGLES, 0, 3 * m->tri_count);
        glDisableClientState(GL_VERTEX_ARRAY);
        glDisableClientState(GL_TEXTURE_COORD_ARRAY);
        glDisableClientState(GL_COLOR_ARRAY);
    }
    glFinish();
    gl_err = glGetError();
    if (gl_err != GL_NO_ERROR) {
        fprintf(stderr, "mbc_ref: mbc_ref_render: glGetError() = 0x%04x\n", (unsigned)gl_err);
        c->tex_valid = 0;
        return MBC_REF_EGL;
    }

    if (rgb_out) {
        size_t w = (size_t)v->width;
        for (y = 0; y < v->height; y++) {
            const uint8_t *src = c->buf + (size_t)(v->height - 1 - y) * w * 4u;
            uint8_t *dst = rgb_out + (size_t)y * w * 3u;
            size_t x;
            for (x = 0; x < w; x++) {
                dst[3 * x + 0] = src[4 * x + 0];
                dst[3 * x + 1] = src[4 * x + 1];
                dst[3 * x + 2] = src[4 * x + 2];
            }
        }
    }
    return MBC_REF_OK;
}

void mbc_ref_identity(float m[16])
{
    int i;
    for (i = 0; i < 16; i++)
        m[i] = (i % 5 == 0) ? 1.0f : 0.0f;
}

void mbc_ref_frustum(float m[16], double l, double r, double b, double t, double n, double f)
{
    int i;
    for (i = 0; i < 16; i++)
        m[i] = 0.0f;
    m[0] = (float)(2.0 * n / (r - l));
    m[5] = (float)(2.0 * n / (t - b));
    m[8] = (float)((r + l) / (r - l));
    m[9] = (float)((t + b) / (t - b));
    m[10] = (float)(-(f + n) / (f - n));
    m[11] = -1.0f;
    m[14] = (float)(-2.0 * f * n / (f - n));
}

void mbc_ref_ortho(float m[16], double l, double r, double b, double t, double n, double f)
{
    int i;
    for (i = 0; i < 16; i++)
        m[i] = 0.0f;
    m[0] = (float)(2.0 / (r - l));
    m[5] = (float)(2.0 / (t - b));
    m[10] = (float)(-2.0 / (f - n));
    m[12] = (float)(-(r + l) / (r - l));
    m[13] = (float)(-(t + b) / (t - b));
    m[14] = (float)(-(f + n) / (f - n));
    m[15] = 1.0f;
}

long mbc_ref_count_covered(const uint8_t *rgb, int width, int height, const uint8_t clear_rgb[3])
{
    long n = 0;
    size_t i, count;

    if (!rgb || !clear_rgb || width <= 0 || height <= 0)
        return 0;
    count = (size_t)width * (size_t)height;
    for (i = 0; i < count; i++) {
        const uint8_t *p = rgb + 3 * i;
        if (p[0] != clear_rgb[0] || p[1] != clear_rgb[1] || p[2] != clear_rgb[2])
            n++;
    }
    return n;
}
