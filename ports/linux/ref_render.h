/* mbc reference renderer ("oracle"): OpenGL 1.x fixed function on OSMesa.
 *
 * Host-only (Linux, float). It draws an unindexed, textured triangle list
 * with exactly the GL state listed below and hands back the RGB frame; the
 * project's fixed-point rasteriser mimics this state and is scored by PSNR
 * against it.
 *
 * ---- Environment (set in mbc_ref_init() before the first context, only if
 *      the caller has not set them already: setenv(..., 0)) -------------------
 *   LP_NUM_THREADS=1              llvmpipe: one rasteriser thread, repeatable
 *                                 instruction counts (callgrind).
 *   MESA_SHADER_CACHE_DISABLE=true  no on-disk shader cache: every process
 *                                 JIT-compiles the same way, nothing is
 *                                 written under $HOME/.cache.
 *   GALLIUM_DRIVER is left to the caller (default llvmpipe; "softpipe" selects
 *   the interpreted driver). mbc_ref_renderer_name() reports what is used.
 *
 * ---- Context ------------------------------------------------------------------
 *   OSMesaCreateContextExt(OSMESA_RGBA, depthBits 16, stencil 0, accum 0,
 *   no sharing): compatibility profile, 8-bit RGBA colour buffer (alpha is
 *   dropped on read-back), 16-bit depth buffer, no multisampling.
 *   The colour buffer is the context's own max_w*max_h*4 byte buffer; each
 *   render binds it with OSMesaMakeCurrent(..., GL_UNSIGNED_BYTE, w, h).
 *
 * ---- GL state set on every mbc_ref_render() ---------------------------------
 *   Framebuffer   glViewport(0, 0, w, h); glDepthRange(0, 1); scissor off.
 *                 glClearColor(clear_rgb / 255, alpha 1); glClearDepth(1.0);
 *                 glClear(COLOR | DEPTH) at the start of every frame.
 *   Transform     glMatrixMode(GL_PROJECTION); glLoadMatrixf(projection);
 *                 glMatrixMode(GL_MODELVIEW);  glLoadMatrixf(modelview);
 *                 texture matrix identity. Both matrices column-major (GL).
 *   Depth         glEnable(GL_DEPTH_TEST); glDepthFunc(GL_LESS);
 *                 glDepthMask(GL_TRUE).
 *   Culling       glFrontFace(GL_CCW); glCullFace(GL_BACK);
 *                 GL_CULL_FACE enabled iff view->cull_back.
 *   Rasterise     glPolygonMode(FRONT_AND_BACK, GL_FILL); glShadeModel(GL_SMOOTH);
 *                 GL_PERSPECTIVE_CORRECTION_HINT = GL_NICEST; GL rasterisation
 *                 rules: a pixel is covered if its centre (x+0.5, y+0.5) in
 *                 window coordinates (y up: output row 0 is window y = h-1) is
 *                 inside the triangle, ties by Mesa's top-left-style rule.
 *   Off           GL_LIGHTING, GL_BLEND, GL_ALPHA_TEST, GL_FOG, GL_DITHER,
 *                 GL_STENCIL_TEST, GL_SCISSOR_TEST, GL_POLYGON_OFFSET_FILL,
 *                 GL_COLOR_MATERIAL, GL_NORMALIZE, GL_MULTISAMPLE.
 *   Texture       (only if tex != NULL) GL_TEXTURE_2D enabled, one texture
 *                 object, glPixelStorei(GL_UNPACK_ALIGNMENT, 1),
 *                 glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, w, h, 0, GL_RGB,
 *                 GL_UNSIGNED_BYTE, rows) with the image rows uploaded bottom
 *                 row first, so texture coordinate t = 1 is image row 0 (top)
 *                 and t = 0 the bottom edge; s = 0 is the left edge.
 *                 No mipmaps: GL_TEXTURE_BASE_LEVEL 0, GL_TEXTURE_MAX_LEVEL 0.
 *                 MIN and MAG filter both GL_NEAREST, or both GL_LINEAR
 *                 (view->filter_linear). Texel centres at (i + 0.5) / w.
 *                 GL_TEXTURE_WRAP_S / _T = GL_REPEAT if wrap_*_repeat, else
 *                 GL_CLAMP_TO_EDGE (never GL_CLAMP: no border colour blend).
 *                 GL_TEXTURE_ENV_MODE = GL_REPLACE (texture_modulate == 0:
 *                 pixel = texel) or GL_MODULATE (pixel = texel * vertex colour,
 *                 per channel, colour interpolated perspective-correctly).
 *                 Without a texture: GL_TEXTURE_2D disabled, pixel = the
 *                 interpolated vertex colour.
 *   Vertices      glVertexPointer(3, GL_FLOAT, 0, pos),
 *                 glTexCoordPointer(2, GL_FLOAT, 0, uv) (if tex and uv),
 *                 glColorPointer(3, GL_FLOAT, 0, rgb) if rgb != NULL, else
 *                 glColor4f(1, 1, 1, 1); glDrawArrays(GL_TRIANGLES, 0, 3*n).
 *   Read-back     glFinish(); the RGBA buffer (bottom-up) is copied to
 *                 rgb_out top row first, alpha dropped.
 *
 * Notes (Mesa 22.3.6 as in Debian 12):
 *   - OSMESA_RGB is not used on purpose: with llvmpipe it returns corrupted
 *     rows (alpha bytes leak into the 3-byte pixels); RGBA + our own
 *     conversion is exact on llvmpipe and softpipe.
 *   - Mesa keeps ~180 bytes per context created until exit, and orphans a
 *     few hundred bytes at exit: ports/linux/osmesa.supp (valgrind) and a
 *     built-in __lsan_default_suppressions (ASan builds, "leak:libOSMesa.so")
 *     hide exactly those.
 *   - Per-frame cost (callgrind, 1 thread, mean of the 60 bench poses,
 *     clear + draw + glFinish, without our RGBA->RGB conversion): about
 *     1.83 M instructions at 176x144 and 3.30 M at 320x240; the conversion
 *     adds about 10 instructions a pixel.
 *
 * All functions return 0 on success or a negative MBC_REF_E* code; failures
 * also print one line to stderr. Nothing here aborts the process.
 * A context is not thread-safe; it is made current on the calling thread.
 */
#ifndef MBC_REF_RENDER_H
#define MBC_REF_RENDER_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

enum mbc_ref_error {
    MBC_REF_OK = 0,
    MBC_REF_EINVAL = -1,    /* NULL pointer, bad count, negative size */
    MBC_REF_ESIZE = -2,     /* frame larger than max_w x max_h, or texture too large */
    MBC_REF_ENOMEM = -3,    /* allocation failed */
    MBC_REF_EOSMESA = -4,   /* OSMesa context creation / MakeCurrent failed */
    MBC_REF_EGL = -5        /* glGetError() reported an error */
};

typedef struct mbc_ref_ctx mbc_ref_ctx;

typedef struct {
    int width, height;          /* output size, 1..max_w / 1..max_h */
    float modelview[16];        /* column-major (GL order) */
    float projection[16];       /* column-major (GL order) */
    int cull_back;              /* 1: glEnable(GL_CULL_FACE), back = CW in window */
    int filter_linear;          /* 0: GL_NEAREST, 1: GL_LINEAR (min and mag) */
    int wrap_s_repeat;          /* 1: GL_REPEAT, 0: GL_CLAMP_TO_EDGE */
    int wrap_t_repeat;          /* 1: GL_REPEAT, 0: GL_CLAMP_TO_EDGE */
    int texture_modulate;       /* 0: GL_REPLACE, 1: GL_MODULATE with vertex colour */
    uint8_t clear_rgb[3];       /* clear colour, 0..255 */
} mbc_ref_view;

typedef struct {
    int tri_count;              /* >= 0 (0 draws nothing: a cleared frame) */
    const float *pos;           /* 9 floats a triangle: 3 unindexed corners x,y,z, object space */
    const float *uv;            /* 6 a triangle: s,t (GL: t = 1 is the image's top row);
                                   may be NULL only when no texture is given */
    const float *rgb;           /* 9 a triangle: per-corner colour 0..1, or NULL = white */
} mbc_ref_mesh;

typedef struct {
    int width, height;          /* 1..GL_MAX_TEXTURE_SIZE (any size, NPOT allowed) */
    const uint8_t *rgb;         /* width*height*3 bytes, row 0 = top of the image */
    unsigned cache_key;         /* 0: upload on every render. Nonzero: the upload is
                                   skipped when the previous render on this context
                                   used the same key, width and height (the caller
                                   promises the pixels are unchanged). */
} mbc_ref_texture;

/* Create a context able to render frames up to max_w x max_h. *ctx is set to
 * NULL on failure. Several contexts may exist; each call makes its context
 * current on the calling thread. */
int mbc_ref_init(mbc_ref_ctx **ctx, int max_w, int max_h);

/* Render one frame: clear, draw mesh with view's state and tex (NULL: vertex
 * colours only), glFinish, write width*height*3 bytes (row 0 = top) to
 * rgb_out (may be NULL to render without read-back). */
int mbc_ref_render(mbc_ref_ctx *ctx, const mbc_ref_view *view, const mbc_ref_mesh *mesh,
                   const mbc_ref_texture *tex, uint8_t *rgb_out);

/* GL_RENDERER string of the context (e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"),
 * or "" for NULL. Valid until mbc_ref_free(). */
const char *mbc_ref_renderer_name(const mbc_ref_ctx *ctx);

/* Depth bits of the context's framebuffer (16 expected), or -1 for NULL. */
int mbc_ref_depth_bits(const mbc_ref_ctx *ctx);

/* Destroy the context; NULL is allowed. */
void mbc_ref_free(mbc_ref_ctx *ctx);

/* Short static text for an MBC_REF_E* code. */
const char *mbc_ref_strerror(int err);

/* Helpers for building view matrices (column-major, GL semantics). */
void mbc_ref_identity(float m[16]);
/* glFrustum(l, r, b, t, n, f), computed in double, stored as float. */
void mbc_ref_frustum(float m[16], double l, double r, double b, double t, double n, double f);
/* glOrtho(l, r, b, t, n, f). */
void mbc_ref_ortho(float m[16], double l, double r, double b, double t, double n, double f);

/* Number of pixels of a w*h RGB frame differing from clear_rgb. */
long mbc_ref_count_covered(const uint8_t *rgb, int width, int height, const uint8_t clear_rgb[3]);

#ifdef __cplusplus
}
#endif
#endif
