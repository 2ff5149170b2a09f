/* Packed generic model (.mbm, docs/model-format.md): zero-copy loader and
 * accessors. mbc_model_load() checks every count, index, offset and range of
 * a caller's buffer (a file read into RAM, or the const array mbc-pack emits
 * for flash) once; afterwards the accessors read the buffer without checks,
 * so the buffer must stay unchanged while the model is in use.
 * No heap, no float, no stdio; any byte alignment, any host endianness. */
#ifndef MBC_MODEL_H
#define MBC_MODEL_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define MBC_MODEL_VERSION_MAJOR 1
#define MBC_MODEL_VERSION_MINOR 0
#define MBC_MODEL_MAX_VERTICES 65535u
#define MBC_MODEL_MAX_TRIANGLES 65535u
/* AUs a model may define (the packed format's limit). A receiver built for a
 * known model library may lower it (-DMBC_MODEL_MAX_AUS=32, 1..64; the
 * Cortex-M firmware does): every AU-indexed array of the parser and the
 * animation state shrinks, and models with more AUs are refused
 * (MBC_ELIMIT). The whole build must use one value. */
#ifndef MBC_MODEL_MAX_AUS
#define MBC_MODEL_MAX_AUS 64u
#endif
#define MBC_MODEL_MAX_FEPS 32u
#define MBC_MODEL_MAX_FEATURE_POINTS 64u
#define MBC_MODEL_MAX_SECTIONS 64u
/* |coordinate| < 256 model units (Q16.16 < 2^24): keeps animation sums far from overflow. */
#define MBC_MODEL_MAX_COORD_Q16 (256L * 65536L)
#define MBC_MODEL_AU_NAME_LEN 8
#define MBC_MODEL_FEP_NAME_LEN 12
#define MBC_MODEL_FP_NAME_LEN 16
#define MBC_Q15_ONE 32768

/* mbc_model_load() flags */
#define MBC_MODEL_SKIP_CRC 1u  /* trust the bytes (e.g. flash checked at build); all other checks stay */

/* Where the AU sits: from the last letter of its name. */
enum mbc_au_side { MBC_AU_CENTRE = 0, MBC_AU_LEFT = 1, MBC_AU_RIGHT = 2 };

typedef struct mbc_au_info {
    char name[MBC_MODEL_AU_NAME_LEN + 1]; /* NUL-terminated, e.g. "AU12L" */
    uint16_t attach;                      /* static end of the AU vector (SPEC 6.2) */
    uint16_t effect;                      /* vertex the AU moves */
    int16_t min_pct, max_pct, stationary_pct; /* percent of the rest length */
    uint16_t side;                        /* enum mbc_au_side */
    uint32_t influence_first;             /* entries in the AU influence list */
    uint32_t influence_count;             /* >= 1: the effect vertex itself comes first */
} mbc_au_info;

typedef struct mbc_jaw_info {
    int32_t pivot_q16[3];     /* a point on the jaw axis, model units Q16.16 */
    int32_t axis_q16[3];      /* unit axis direction, Q16.16 */
    int32_t max_angle_deg_q16; /* rotation at AU26 = 100 %, degrees Q16.16, 0..90 */
    uint16_t au;              /* index of the AU that drives the jaw (AU26) */
    uint16_t vertex_count;    /* entries of mbc_model_jaw_vertex() */
} mbc_jaw_info;

typedef struct mbc_fep_info {
    char name[MBC_MODEL_FEP_NAME_LEN + 1];
    uint16_t first, count;    /* entries of mbc_model_fep_entry() */
} mbc_fep_info;

/* A loaded model: counts plus byte offsets of each section in `base`.
 * Plain data; a shallow copy is another valid handle on the same buffer. */
typedef struct mbc_model {
    const uint8_t *base;
    uint32_t size;
    uint32_t model_id;
    uint32_t crc;             /* the file's CRC-32: with model_id, identifies the model */
    uint16_t version_minor;
    uint16_t vertex_count, triangle_count;
    uint16_t au_count, fep_count, feature_point_count;
    uint32_t neighbour_entry_count, influence_entry_count, fep_entry_count;
    uint16_t jaw_vertex_count;
    uint8_t has_jaw;
    char name[32];
    uint32_t off_vert, off_tris, off_nbro, off_nbrs, off_aus, off_auin,
             off_jaw, off_jawv, off_feps, off_fepe, off_fpts, off_cntr, off_shad;
} mbc_model;

/* Check and index a packed model held in buf[0..len). Returns MBC_OK or a
 * negative MBC_E* code; on error *m is zeroed. Work is linear in len. */
int mbc_model_load(mbc_model *m, const void *buf, size_t len, unsigned flags);

/* Accessors: indices must be below the counts in *m (checked by the loader
 * for the data, by the caller for its own arguments). */
void mbc_model_vertex(const mbc_model *m, uint32_t i, int32_t xyz_q16[3]);
void mbc_model_triangle(const mbc_model *m, uint32_t i, uint16_t abc[3]);
/* The triangle table in place (3 uint16_t a triangle), when this machine can
 * read it so: little-endian and the table 2-byte aligned in the buffer; else
 * NULL (then copy it with mbc_model_triangle). Saves 6 bytes a triangle of
 * RAM on microcontrollers, whose model sits in flash. */
const uint16_t *mbc_model_triangles_in_place(const mbc_model *m);
/* The per-vertex shades (SHAD: 0..255 scale a vertex's lighting, 255 = fully
 * lit; a mouth pocket is dark), in place, or NULL when the model has none. */
const uint8_t *mbc_model_shades(const mbc_model *m);
/* Neighbours of vertex v: entries [*first, *first + *count) of mbc_model_neighbour(). */
void mbc_model_neighbours(const mbc_model *m, uint32_t v, uint32_t *first, uint32_t *count);
/* Entry k: the neighbour vertex and its normalised eq 4.2 weight w_mn/w_m in Q1.15;
 * the weights of one vertex sum to exactly MBC_Q15_ONE. */
void mbc_model_neighbour(const mbc_model *m, uint32_t k, uint16_t *vertex, uint16_t *weight_q15);
void mbc_model_au(const mbc_model *m, uint32_t i, mbc_au_info *au);
/* AU influence entry k: the fraction (Q1.15, <= 1.0) of the effect vertex's
 * displacement that `vertex` takes (eq 4.1 solved by the packer). */
void mbc_model_au_influence(const mbc_model *m, uint32_t k, uint16_t *vertex, uint16_t *weight_q15);
/* MBC_OK, or MBC_EMISSING when the model has no jaw. */
int mbc_model_jaw(const mbc_model *m, mbc_jaw_info *jaw);
void mbc_model_jaw_vertex(const mbc_model *m, uint32_t k, uint16_t *vertex, uint16_t *weight_q15);
void mbc_model_fep(const mbc_model *m, uint32_t i, mbc_fep_info *fep);
/* FEP entry k: which AU and its destination percent (inside that AU's range). */
void mbc_model_fep_entry(const mbc_model *m, uint32_t k, uint16_t *au, int16_t *pct);
/* Feature point i: NUL-terminated name (up to 15 characters) and vertex. */
void mbc_model_feature_point(const mbc_model *m, uint32_t i, char name[MBC_MODEL_FP_NAME_LEN], uint16_t *vertex);
void mbc_model_centre(const mbc_model *m, int32_t xyz_q16[3]);
/* Index of the AU / FEP / feature point called `name`, or MBC_EMISSING. */
int mbc_model_find_au(const mbc_model *m, const char *name);
int mbc_model_find_fep(const mbc_model *m, const char *name);
int mbc_model_find_feature_point(const mbc_model *m, const char *name);

#ifdef __cplusplus
}
#endif
#endif
