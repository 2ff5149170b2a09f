/* Rendering engine of the receiver (SPEC 2, 5, 6.3; docs/rendering.md):
 * a fixed-point scanline rasteriser with a 16-bit z-buffer, perspective-
 * correct texture mapping (nearest or bilinear), Gouraud shading and banded
 * output for displays fed by DMA. No float, no heap, no stdio: all memory
 * comes from the caller (mbc_render_size() + mbc_render_init()).
 *
 * Spaces (SPEC 2). Input vertices are in EYE space: left-handed, x right,
 * y up, the camera at the origin looking along +z; positions Q16.16 model
 * units. Screen: pixels, x right, row 0 at the top, pixel centres at +0.5.
 * Perspective (eq 3.4), with D the near plane, F the far plane and h_x, h_y
 * the window half-sizes at distance D (glFrustum(-h_x, h_x, -h_y, h_y, D, F)):
 *   x_S = D x_E / (h_x z_E),  y_S = D y_E / (h_y z_E),
 *   z_S = F (1 - D / z_E) / (F - D)          (OpenGL's window depth)
 *   column = (1 + x_S) width / 2,  row = (1 - y_S) height / 2
 * and the z-buffer holds z_S * 65535 (cleared to 0xFFFF, test "less").
 *
 * A frame:
 *   mbc_render_begin(r, &params);           clear the triangle list
 *   mbc_render_add_mesh(r, &mesh) ...        project, cull, clip, store
 *   while ((rc = mbc_render_band(r)) != MBC_RENDER_DONE) ...   bands
 * Each band is rendered into one of the caller's band buffers and handed to
 * the band callback; the buffer is the display's until the caller calls
 * mbc_render_band_done() (from the callback for a synchronous display, or
 * from the DMA-complete interrupt). With two buffers the next band renders
 * while the previous one is transferred.
 *
 * Triangles are drawn in order of their first pixel row (stable; for frames
 * taller than 256 rows, of rows grouped into 256 buckets), not in
 * submission order: with the depth test on this only decides which of two
 * triangles at exactly the same depth wins a pixel. The pixels do not
 * depend on the band height. */
#ifndef MBC_RENDER_H
#define MBC_RENDER_H

#include <stddef.h>
#include <stdint.h>
#include "mbc/fixed.h"
#include "mbc/transform.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- Limits --------------------------------------------------------------- */
#define MBC_RENDER_MAX_SIZE 4096     /* width, height: 1..4096 pixels */
#define MBC_RENDER_MAX_TEX 1024      /* texture width, height: powers of two, 1..1024 */
#define MBC_RENDER_CLIP_POOL 64      /* extra vertex slots for clipped triangles */
#define MBC_RENDER_MAX_MESHES 8      /* meshes a frame */
#ifndef MBC_RENDER_SETUP_CACHE
#define MBC_RENDER_SETUP_CACHE 32    /* build option: triangles whose set-up a band boundary
                                        keeps for the next band (104 bytes each on 32-bit
                                        targets; 0: none, every band sets them up again) */
#endif
#define MBC_RENDER_GUARD_PX 2048     /* guard band beyond each screen edge (pixels) */

/* Pixel formats of textures and of the output. RGB565: one native-endian
 * uint16_t, red in bits 15..11. RGB888: three bytes R, G, B. */
enum mbc_pixel_format { MBC_PIX_RGB565 = 0, MBC_PIX_RGB888 = 1 };

/* ---- Camera (eq 3.4) ------------------------------------------------------ */
typedef struct mbc_render_camera {
    mbc_q16_t near_q16;    /* D > 0 (eye units) */
    mbc_q16_t far_q16;     /* F, D < F <= 256 D */
    mbc_q16_t hx_q16;      /* h_x > 0: half-width of the window at distance D */
    mbc_q16_t hy_q16;      /* h_y > 0: half-height of the window at distance D */
} mbc_render_camera;

/* h_y = D tan(fovy / 2), h_x = h_y width / height (camera.txt of the shared
 * benchmark: glFrustum(-r, r, -t, t, D, F), t = D tan(fovy / 2), r = t * aspect).
 * fovy: binary angle (mbc/fixed.h), 0 < fovy < half a turn. */
int mbc_render_camera_fovy(mbc_render_camera *cam, mbc_q16_t near_q16, mbc_q16_t far_q16,
                           mbc_angle_t fovy, unsigned width, unsigned height);

/* ---- Texture ------------------------------------------------------------------ */
/* Row 0 of the texels is the top of the image. For a spherical texture
 * (SPEC 5) row 0 is gamma near +pi/2 (the top of the head), column 0 is
 * beta near -pi (the back of the head, seen from behind on its left). */
typedef struct mbc_texture {
    const void *texels;      /* width * height pixels, rows packed */
    uint16_t width, height;  /* powers of two, 1..MBC_RENDER_MAX_TEX */
    uint8_t format;          /* enum mbc_pixel_format */
    uint8_t log2_width, log2_height; /* set by mbc_texture_init() */
} mbc_texture;

/* Describe texels (not copied: they must stay valid while rendering).
 * MBC_EINVAL: NULL, bad format, size not a power of two in range;
 * MBC_EALIGN: RGB565 texels not 2-byte aligned. */
int mbc_texture_init(mbc_texture *t, const void *texels, unsigned width, unsigned height,
                     unsigned format);

/* ---- Spherical texture coordinates (SPEC 5) ----------------------------------- */
/* Texture coordinates are per vertex: u, v in Q0.16 of the texture size
 * (u = 65536 is one full width, v = 65536 the full height):
 *   u = (beta + pi) / (2 pi),  v = (pi/2 - gamma) / pi   (v = 0: top row)
 * of the direction from the model centre, ER(gamma, beta) =
 * (cos g sin b, sin g, cos g cos b). Per triangle one byte of corrections:
 *   bits 0..2  corner k (bit k) adds one texture width to its u (the seam at
 *              beta = +-pi: the triangle's u values stay within half a turn,
 *              repeat addressing wraps them back);
 *   bits 3..4  0: no pole corner; k + 1: corner k lies on a pole and takes
 *              the mean u of the two other corners (after their seam bits). */
#define MBC_UV_SEAM(k) (1u << (k))
#define MBC_UV_POLE(k) ((unsigned)((k) + 1) << 3)
#define MBC_UV_POLE_MASK 0x18u

/* Compute uv (2 values a vertex) and tri_flags (1 byte a triangle) once per
 * model from the REST positions (3 Q16.16 values a vertex) and the centre.
 * A vertex is a pole when its horizontal distance from the axis through the
 * centre is below 1/1024 of its vertical distance. Work: one atan2 pair per
 * vertex, a few compares per triangle; no other memory.
 * MBC_EINVAL: NULL pointer; MBC_EINDEX: a triangle index >= vertex_count. */
int mbc_sphere_uv(const mbc_q16_t *rest_q16, uint32_t vertex_count, const mbc_q16_t centre_q16[3],
                  const uint16_t *tris, uint32_t triangle_count, uint16_t *uv,
                  uint8_t *tri_flags);

/* ---- Frame parameters ------------------------------------------------------ */
enum {
    MBC_RENDER_BILINEAR = 1u << 0,  /* bilinear texture filter (else nearest) */
    MBC_RENDER_LIGHT = 1u << 1,     /* modulate texels by the vertex intensity
                                       (else GL_REPLACE: the texel as is) */
    MBC_RENDER_NO_CULL = 1u << 2,   /* draw back faces too */
    MBC_RENDER_NO_DEPTH = 1u << 3,  /* no depth test, no depth write */
    MBC_RENDER_COUNT = 1u << 4      /* test mode: each pixel write adds 1 to the
                                       pixel (RGB565: the uint16; RGB888: byte R),
                                       nothing else is drawn, no depth test */
};

typedef struct mbc_render_params {
    const mbc_texture *texture;  /* NULL: untextured, pixel = colour * intensity */
    uint32_t flags;              /* MBC_RENDER_* */
    uint8_t clear_rgb[3];        /* every band is cleared to this colour */
    uint8_t colour_rgb[3];       /* surface colour without texture */
    /* Lighting of meshes that give normals: intensity = ambient + diffuse *
     * max(0, n . l), clamped to 255 (255 = full brightness). */
    int16_t light_dir_q14[3];    /* unit vector towards the light, eye space, Q2.14 */
    uint8_t ambient, diffuse;    /* 0..255 */
} mbc_render_params;

/* ---- Meshes ------------------------------------------------------------------ */
typedef struct mbc_render_mesh {
    uint32_t vertex_count, triangle_count;
    const mbc_q16_t *pos_q16;    /* 3 a vertex, Q16.16: eye space, or model space with */
    const mbc_mat4 *model_view;  /* this model -> eye matrix (mbc_mat4_apply, vertex by
                                    vertex as they are projected: no eye-space copy of the
                                    mesh), or NULL */
    const int16_t *normal_q14;   /* 3 a vertex: unit eye-space normals (Q2.14), or NULL */
    const uint8_t *intensity;    /* 1 a vertex (0..255), or NULL; used without normals */
    const uint16_t *uv;          /* 2 a vertex (Q0.16, see mbc_sphere_uv), or NULL */
    const uint16_t *tris;        /* 3 a triangle: vertex indices, CCW seen from the
                                    front (as OpenGL's GL_CCW front faces) */
    const uint8_t *tri_flags;    /* 1 a triangle (MBC_UV_SEAM/POLE), or NULL */
    const uint8_t *shade;        /* 1 a vertex (0..255, 255: as lit), scales the light from
                                    the normals (mbc_model_shades), or NULL */
} mbc_render_mesh;

/* ---- Renderer state ------------------------------------------------------- */
typedef struct mbc_render mbc_render;   /* opaque, in caller memory */

typedef struct mbc_render_config {
    uint16_t width, height;      /* output size, 1..MBC_RENDER_MAX_SIZE */
    uint16_t band_lines;         /* lines per band, 1..height (height: whole frame) */
    uint16_t max_vertices;       /* vertices of all meshes of one frame */
    uint16_t max_triangles;      /* triangles kept per frame (front-facing, on
                                    screen, after clipping) */
    uint8_t format;              /* output pixels: enum mbc_pixel_format */
    uint32_t band_memory_min;    /* the band memory (mbc_render_band_memory) holds at least
                                    this many bytes, up to MBC_RENDER_BAND_MEMORY_MAX; 0:
                                    what the bands need. Set every field (memset first). */
} mbc_render_config;

#define MBC_RENDER_BAND_MEMORY_MAX ((uint32_t)1 << 24)

/* Bytes of caller memory for a renderer (0 when out of range): the state,
 * a z-buffer of one band (2 bytes a pixel), 12 + 2 bytes per vertex
 * (max_vertices + MBC_RENDER_CLIP_POOL), 5 bytes per triangle and the
 * set-up cache (MBC_RENDER_SETUP_CACHE entries). The
 * band pixel buffers are extra (mbc_render_set_output). Independent of the
 * height: bands are sorted, not binned. mbc_render_size() is the size for
 * band_memory_min = 0; mbc_render_size_config() that of a whole config. */
size_t mbc_render_size(unsigned width, unsigned band_lines, unsigned max_vertices,
                       unsigned max_triangles);
size_t mbc_render_size_config(const mbc_render_config *cfg);

/* Set up a renderer in mem (size >= mbc_render_size_config(cfg), 8-byte aligned).
 * *out points into mem. The camera defaults to the shared benchmark's
 * (fovy 30 degrees, D = 4, F = 9). MBC_EINVAL, MBC_ESMALL, MBC_EALIGN. */
int mbc_render_init(mbc_render **out, void *mem, size_t size, const mbc_render_config *cfg);

/* MBC_EINVAL unless 0 < D, 1.001 D <= F <= 256 D and the window gives at
 * most 32767 pixels per eye unit at distance D. Not during a frame
 * (MBC_ESTATE). */
int mbc_render_set_camera(mbc_render *r, const mbc_render_camera *cam);

/* Band callback: rows [y, y + lines) are ready in `pixels` (`stride` bytes a
 * row, width pixels of the output format). `buf` is 0 or 1: the caller
 * calls mbc_render_band_done(r, buf) once the pixels are no longer needed
 * (a synchronous display may call it before returning). */
typedef void (*mbc_render_band_fn)(void *user, unsigned buf, const void *pixels, size_t stride,
                                   unsigned y, unsigned lines);

/* Where bands go. Band mode: buf0 (and optionally buf1 for double
 * buffering) hold band_lines rows of `stride` bytes each. Frame mode
 * (whole_frame = 1): buf0 is a full frame of height rows; band k is drawn
 * at its place in it and is never waited for (buf1 must be NULL). `fn` may
 * be NULL. Buffers: 2-byte aligned for RGB565. */
int mbc_render_set_output(mbc_render *r, void *buf0, void *buf1, size_t stride, int whole_frame,
                          mbc_render_band_fn fn, void *user);

/* Start a frame with these parameters (copied; the texture and its texels
 * must stay valid until the frame's last band). MBC_ESTATE while a frame's
 * bands are being rendered; MBC_EINVAL for a bad texture; MBC_EUNSUPPORTED
 * for a mode compiled out (MBC_RENDER_NO_* build switches, docs/rendering.md). */
int mbc_render_begin(mbc_render *r, const mbc_render_params *p);

/* Add a mesh to the frame: projects and classifies every vertex, culls back
 * faces, clips at the near and far planes and the guard band, and keeps the
 * remaining triangles. The kept triangles refer to the mesh's tris,
 * tri_flags and uv arrays: these must stay valid and unchanged until the
 * frame's last band (their indices are checked here, once); pos_q16,
 * normal_q14, intensity and shade may be reused as soon as it returns.
 * Work: linear in the mesh. MBC_EINVAL (NULL arrays, counts),
 * MBC_EINDEX (index >= vertex_count), MBC_ESTATE (no frame begun, or bands
 * started), MBC_ELIMIT (out of vertex or triangle slots, more than
 * MBC_RENDER_MAX_MESHES meshes or 65471 submitted triangles in the frame:
 * what fitted is kept). */
int mbc_render_add_mesh(mbc_render *r, const mbc_render_mesh *m);
/* Statuses of mbc_render_band (errors are negative). */
#define MBC_RENDER_DONE 1   /* the frame is complete; nothing was rendered */
#define MBC_RENDER_BUSY 2   /* no free band buffer: call again after band_done */

/* Render the next band and hand it to the callback: MBC_OK, MBC_RENDER_DONE,
 * MBC_RENDER_BUSY, MBC_ESTATE (no frame or no output). Work: the triangles
 * overlapping this band. */
int mbc_render_band(mbc_render *r);
/* Buffer `buf` may be reused (safe from an interrupt handler). */
void mbc_render_band_done(mbc_render *r, unsigned buf);
/* All remaining bands: MBC_OK, or MBC_ESTATE if a buffer stays busy (use
 * mbc_render_band() with an asynchronous display). */
int mbc_render_frame(mbc_render *r);

/* The vertex cache (*bytes: 12 a vertex slot). It holds nothing while
 * mbc_render_busy() is 0: from a frame's last band (or mbc_render_abort)
 * until the next mbc_render_add_mesh, which reads the mesh's normals
 * before it writes the cache, so the first mesh's normals may lie in it.
 * A caller may keep such per-frame data there (the decoder the animation
 * engine's normal sums: mbc_anim_init_shared). */
void *mbc_render_vertex_memory(mbc_render *r, size_t *bytes);
/* The band memory: the z-buffer of one band and the set-up cache, one block
 * of mbc_render_band_memory_size(width, band_lines) bytes, or the config's
 * band_memory_min if that is more (8-byte aligned; *bytes says which).
 * Only mbc_render_band uses it, and each frame's first band starts it
 * afresh: from a frame's last band (or mbc_render_abort) until the next
 * frame's first band, mesh additions included, it holds nothing. A caller
 * may keep the positions of the meshes it adds there (the decoder the
 * animation engine's deformed mesh: mbc_anim_init_shared). */
void *mbc_render_band_memory(mbc_render *r, size_t *bytes);
size_t mbc_render_band_memory_size(unsigned width, unsigned band_lines);
/* 1 from mbc_render_begin until the frame's last band (or mbc_render_abort):
 * the vertex cache or the band memory may be in use. */
int mbc_render_busy(const mbc_render *r);
/* End the frame being built or rendered: its remaining bands are not drawn
 * (the next mbc_render_band returns MBC_RENDER_DONE), the band buffers the
 * display holds stay its own until mbc_render_band_done. */
void mbc_render_abort(mbc_render *r);

/* Counters of the current frame. */
typedef struct mbc_render_stats {
    uint32_t vertices;        /* vertices projected */
    uint32_t triangles;       /* triangles submitted */
    uint32_t culled;          /* back faces and zero-area triangles */
    uint32_t rejected;        /* outside the view volume or the screen, or
                                 whose bounding box holds no on-screen pixel
                                 centre row or column */
    uint32_t clipped;         /* triangles that needed clipping */
    uint32_t kept;            /* triangles stored for rasterisation */
    uint32_t dropped;         /* lost for lack of vertex or triangle slots */
    uint32_t setups;          /* triangle set-ups: one a triangle, plus one a band it
                                 continues into that the set-up cache did not hold */
    uint32_t bands;           /* bands rendered so far */
} mbc_render_stats;
void mbc_render_get_stats(const mbc_render *r, mbc_render_stats *s);

#ifdef __cplusplus
}
#endif
#endif
