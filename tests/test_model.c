/* Packed model loader: real models (generic head, CANDIDE-3), Python->C
 * round trip, the flash C array, every error class, and every single-byte
 * change and every truncation of a small model. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <cmocka.h>

#include "mbc/error.h"
#include "mbc/model.h"
#include "support/testutil.h"
#include "crc32.h"

#include "generic_head_model.h"   /* const array written by mbc-pack --c-source */

typedef struct blob { uint8_t *data; size_t len; } blob;

static blob load_packed(const char *file)
{
    char path[512];
    blob b = { NULL, 0 };
    b.data = tu_read_file(tu_model_path(file, path, sizeof path), &b.len);
    return b;
}

/* Every accessor on every index, asserting what a consumer relies on. Run
 * on each model that loads, including mutated ones: an out-of-bounds read
 * here is caught by valgrind / ASan because blobs are malloc'd to size. */
static void deep_check(const mbc_model *m)
{
    uint32_t i, k, first, count, sum;
    uint16_t t[3], v, w;
    int32_t p[3];
    assert_true(m->vertex_count >= 3 && m->triangle_count >= 1);
    for (i = 0; i < m->vertex_count; i++) {
        mbc_model_vertex(m, i, p);
        for (k = 0; k < 3; k++)
            assert_true(p[k] > -MBC_MODEL_MAX_COORD_Q16 && p[k] < MBC_MODEL_MAX_COORD_Q16);
        mbc_model_neighbours(m, i, &first, &count);
        assert_true(first + count <= m->neighbour_entry_count);
        for (sum = 0, k = first; k < first + count; k++) {
            mbc_model_neighbour(m, k, &v, &w);
            assert_true(v < m->vertex_count && v != i);
            sum += w;
        }
        assert_true(count == 0 || sum == MBC_Q15_ONE);
    }
    for (i = 0; i < m->triangle_count; i++) {
        const uint16_t *in_place = mbc_model_triangles_in_place(m);
        mbc_model_triangle(m, i, t);
        assert_true(t[0] < m->vertex_count && t[1] < m->vertex_count && t[2] < m->vertex_count);
        /* the table in place (when there is one) is the accessor's */
        if (in_place)
            assert_memory_equal(in_place + 3u * i, t, sizeof t);
    }
    for (i = 0; i < m->au_count; i++) {
        mbc_au_info au;
        mbc_model_au(m, i, &au);
        assert_true(au.attach < m->vertex_count && au.effect < m->vertex_count);
        assert_true(au.min_pct <= au.stationary_pct && au.stationary_pct <= au.max_pct);
        assert_true(au.influence_count >= 1);
        assert_true(au.influence_first + au.influence_count <= m->influence_entry_count);
        for (k = 0; k < au.influence_count; k++) {
            mbc_model_au_influence(m, au.influence_first + k, &v, &w);
            assert_true(v < m->vertex_count && w <= MBC_Q15_ONE);
        }
        assert_int_equal(mbc_model_find_au(m, au.name), (int)i);
    }
    if (m->has_jaw) {
        mbc_jaw_info jaw;
        assert_int_equal(mbc_model_jaw(m, &jaw), MBC_OK);
        assert_true(jaw.au < m->au_count);
        for (k = 0; k < jaw.vertex_count; k++) {
            mbc_model_jaw_vertex(m, k, &v, &w);
            assert_true(v < m->vertex_count && w <= MBC_Q15_ONE);
        }
    }
    for (i = 0; i < m->fep_count; i++) {
        mbc_fep_info f;
        mbc_model_fep(m, i, &f);
        assert_true(f.first + f.count <= m->fep_entry_count);
        for (k = f.first; k < f.first + f.count; k++) {
            mbc_au_info au;
            int16_t pct;
            mbc_model_fep_entry(m, k, &v, &pct);
            assert_true(v < m->au_count);
            mbc_model_au(m, v, &au);
            assert_true(pct >= au.min_pct && pct <= au.max_pct);
        }
    }
    for (i = 0; i < m->feature_point_count; i++) {
        char name[MBC_MODEL_FP_NAME_LEN];
        mbc_model_feature_point(m, i, name, &v);
        assert_true(v < m->vertex_count);
        assert_true(memchr(name, 0, sizeof name) != NULL);
    }
}

/* ---- real models --------------------------------------------------------- */

static const char *const au_table[27] = {
    "AU1L", "AU1R", "AU2L", "AU2R", "AU3L", "AU3R", "AU4L", "AU4R", "AU9L", "AU9R",
    "AU10C", "AU10L", "AU10R", "AU12L", "AU12R", "AU16L", "AU16R", "AU17C", "AU18L",
    "AU18R", "AU20", "AU25", "AU26", "AU27L", "AU27R", "AU45L", "AU45R"
};

static void check_all_27_aus(const mbc_model *m)
{
    int i;
    assert_int_equal(m->au_count, 27);
    for (i = 0; i < 27; i++)
        assert_true(mbc_model_find_au(m, au_table[i]) >= 0);
}

static void test_generic_head(void **state)
{
    blob b = load_packed("generic_head.mbm");
    mbc_model m;
    mbc_jaw_info jaw;
    (void)state;
    assert_non_null(b.data);
    assert_int_equal(mbc_model_load(&m, b.data, b.len, 0), MBC_OK);
    assert_string_equal(m.name, "generic_head");
    assert_in_range(m.vertex_count, 400, 600);
    assert_in_range(m.triangle_count, 800, 1200);
    /* closed genus-0 surface: F = 2V - 4 */
    assert_int_equal(m.triangle_count, 2 * m.vertex_count - 4);
    check_all_27_aus(&m);
    assert_int_equal(m.fep_count, 6);
    assert_true(mbc_model_find_fep(&m, "surprise") >= 0);
    assert_int_equal(mbc_model_jaw(&m, &jaw), MBC_OK);
    assert_int_equal(jaw.au, mbc_model_find_au(&m, "AU26"));
    assert_true(jaw.vertex_count > 10);
    assert_true(mbc_model_find_feature_point(&m, "nose_tip") >= 0);
    assert_true(mbc_model_find_feature_point(&m, "mouth_l") >= 0);
    deep_check(&m);
    /* the mouth pocket is shaded (models/gen_generic_head.py: walls 0.3, back 0.12) */
    {
        const uint8_t *sh = mbc_model_shades(&m);
        uint32_t i, dark = 0;
        assert_non_null(sh);
        for (i = 0; i < m.vertex_count; i++) {
            assert_true(sh[i] == 255 || sh[i] == 77 || sh[i] == 31);
            dark += sh[i] != 255;
        }
        assert_in_range(dark, 9, 40);
        assert_int_equal(sh[mbc_model_find_feature_point(&m, "nose_tip")], 255);
    }
    /* in place on a little-endian host when the table is 2-byte aligned; a
     * copy of the file one byte further on must not be read so */
    {
        static const uint16_t one = 1;
        uint8_t *shifted = malloc(b.len + 1);
        mbc_model m2;
        assert_non_null(shifted);
        memcpy(shifted + 1, b.data, b.len);
        assert_int_equal(mbc_model_load(&m2, shifted + 1, b.len, 0), MBC_OK);
        if (*(const uint8_t *)&one == 1) {
            assert_true(((m.off_tris & 1u) == 0) == (mbc_model_triangles_in_place(&m) != NULL));
            assert_true(((m.off_tris & 1u) == 0) == (mbc_model_triangles_in_place(&m2) == NULL));
        } else {
            assert_null(mbc_model_triangles_in_place(&m));
        }
        deep_check(&m2);
        free(shifted);
    }
    free(b.data);
}

static void test_flash_array_equals_file(void **state)
{
    blob b = load_packed("generic_head.mbm");
    mbc_model a, f;
    (void)state;
    assert_non_null(b.data);
    assert_int_equal((size_t)mbc_model_generic_head_size, b.len);
    assert_memory_equal(mbc_model_generic_head, b.data, b.len);
    assert_int_equal(mbc_model_load(&f, mbc_model_generic_head, mbc_model_generic_head_size, 0), MBC_OK);
    assert_int_equal(mbc_model_load(&a, b.data, b.len, 0), MBC_OK);
    assert_int_equal(a.crc, f.crc);
    free(b.data);
}

/* CANDIDE-3 as published: 113 vertices, 184 triangles (packed with
 * --keep-duplicates). Packed by default, SPEC 3 merges the vertices that
 * duplicate another's position on the midline and drops the ones no face
 * uses (the lip seams the jaw opens stay apart): 104 vertices. */
static void test_candide3(void **state)
{
    char path[512];
    const char *file[2] = { "candide3_raw.mbm", "candide3.mbm" };
    const unsigned vertices[2] = { 113, 104 };
    int k;
    (void)state;
    if (!tu_file_exists(tu_shared_path("data/candide3.wfm", path, sizeof path)))
        skip();
    for (k = 0; k < 2; k++) {
        blob b = load_packed(file[k]);
        mbc_model m;
        assert_non_null(b.data);
        assert_int_equal(mbc_model_load(&m, b.data, b.len, 0), MBC_OK);
        assert_int_equal(m.vertex_count, vertices[k]);
        assert_int_equal(m.triangle_count, 184);
        assert_int_equal(m.model_id, 3);
        check_all_27_aus(&m);
        assert_int_equal(m.fep_count, 6);
        assert_true(m.has_jaw);
        deep_check(&m);
        free(b.data);
    }
}

/* Python (float64 source, written by mbc-pack --write-source) against the
 * C loader: positions within half a Q16.16 step, identical topology. */
static void test_round_trip_python_c(void **state)
{
    char path[512], line[256];
    blob b = load_packed("generic_head.mbm");
    FILE *f = fopen(tu_model_path("generic_head.validated.mbt", path, sizeof path), "r");
    mbc_model m;
    uint32_t nv = 0, nt = 0;
    double worst = 0;
    (void)state;
    assert_non_null(b.data);
    assert_non_null(f);
    assert_int_equal(mbc_model_load(&m, b.data, b.len, 0), MBC_OK);
    while (fgets(line, sizeof line, f)) {
        double x[3];
        unsigned t[3];
        if (sscanf(line, "v %lf %lf %lf", &x[0], &x[1], &x[2]) == 3) {
            int32_t q[3];
            int k;
            assert_true(nv < m.vertex_count);
            mbc_model_vertex(&m, nv++, q);
            for (k = 0; k < 3; k++) {
                double e = fabs(q[k] / 65536.0 - x[k]);
                worst = e > worst ? e : worst;
            }
        } else if (sscanf(line, "f %u %u %u", &t[0], &t[1], &t[2]) == 3) {
            uint16_t c[3];
            assert_true(nt < m.triangle_count);
            mbc_model_triangle(&m, nt++, c);
            assert_int_equal(c[0], t[0]);
            assert_int_equal(c[1], t[1]);
            assert_int_equal(c[2], t[2]);
        }
    }
    fclose(f);
    assert_int_equal(nv, m.vertex_count);
    assert_int_equal(nt, m.triangle_count);
    printf("round trip: worst |C - Python| = %.3g units (Q16.16 half step %.3g)\n", worst, 0.5 / 65536);
    assert_true(worst <= 0.5 / 65536 + 1e-12);
    free(b.data);
}

/* ---- crafted errors ------------------------------------------------------ */

static void put_u16(uint8_t *p, uint32_t v) { p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); }
static void put_u32(uint8_t *p, uint32_t v) { put_u16(p, v & 0xffffu); put_u16(p + 2, v >> 16); }
static uint32_t get_u32(const uint8_t *p) { return p[0] | (p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24); }

static void fix_crc(blob *b)
{
    put_u32(b->data + 12, mbc_crc32(0, b->data + 16, get_u32(b->data + 8) - 16));
}

/* Byte offset of a section's payload, and its table entry. */
static uint8_t *section(blob *b, const char *tag, uint8_t **entry)
{
    uint32_t hs = b->data[16] | (b->data[17] << 8), n = b->data[18] | (b->data[19] << 8), i;
    for (i = 0; i < n; i++) {
        uint8_t *e = b->data + hs + 16 * i;
        if (memcmp(e, tag, 4) == 0) {
            if (entry)
                *entry = e;
            return b->data + get_u32(e + 4);
        }
    }
    fail_msg("no section %s", tag);
    return NULL;
}

static int reload(blob *b)
{
    mbc_model m;
    fix_crc(b);
    return mbc_model_load(&m, b->data, b->len, 0);
}

static void test_crafted_errors(void **state)
{
    blob b = load_packed("octa.mbm");
    uint8_t *orig, *p, *e;
    mbc_model m;
    (void)state;
    assert_non_null(b.data);
    orig = malloc(b.len);
    memcpy(orig, b.data, b.len);
#define RESET() memcpy(b.data, orig, b.len)
    assert_int_equal(mbc_model_load(&m, b.data, b.len, 0), MBC_OK);
    deep_check(&m);
    assert_int_equal(mbc_model_load(NULL, b.data, b.len, 0), MBC_EINVAL);
    assert_int_equal(mbc_model_load(&m, NULL, b.len, 0), MBC_EINVAL);
    /* any alignment works: load from an odd address */
    {
        uint8_t *odd = malloc(b.len + 1);
        memcpy(odd + 1, b.data, b.len);
        assert_int_equal(mbc_model_load(&m, odd + 1, b.len, 0), MBC_OK);
        free(odd);
    }
    b.data[0] = 'X';
    assert_int_equal(mbc_model_load(&m, b.data, b.len, 0), MBC_EMAGIC);
    assert_null(m.base);                              /* zeroed on error */
    RESET(); put_u16(b.data + 4, 2);
    assert_int_equal(mbc_model_load(&m, b.data, b.len, 0), MBC_EVERSION);
    RESET(); put_u16(b.data + 6, 7);                  /* newer minor: still loads */
    assert_int_equal(reload(&b), MBC_OK);
    RESET(); section(&b, "VERT", NULL)[0] ^= 1;        /* a coordinate's lowest bit */
    assert_int_equal(mbc_model_load(&m, b.data, b.len, 0), MBC_ECRC);
    assert_int_equal(mbc_model_load(&m, b.data, b.len, MBC_MODEL_SKIP_CRC), MBC_OK);
    RESET(); put_u32(b.data + 8, (uint32_t)b.len + 4);
    assert_int_equal(mbc_model_load(&m, b.data, b.len, 0), MBC_ETRUNC);
    RESET(); put_u32(b.data + 8, 30);
    assert_int_equal(mbc_model_load(&m, b.data, b.len, 0), MBC_EHEADER);
    RESET(); put_u32(b.data + 24, 1);                 /* a required feature we lack */
    assert_int_equal(reload(&b), MBC_EUNSUPPORTED);
    RESET(); put_u16(b.data + 18, 200);
    assert_int_equal(reload(&b), MBC_ELIMIT);
    /* triangle index out of range */
    RESET(); p = section(&b, "TRIS", NULL); put_u16(p + 2, 6);
    assert_int_equal(reload(&b), MBC_EINDEX);
    RESET(); p = section(&b, "TRIS", NULL); put_u16(p + 2, p[0]);
    assert_int_equal(reload(&b), MBC_EVALUE);          /* degenerate */
    /* coordinate beyond +-256 units */
    RESET(); p = section(&b, "VERT", NULL); put_u32(p + 4, 0x7fffffffu);
    assert_int_equal(reload(&b), MBC_EVALUE);
    /* section sizes and offsets */
    RESET(); section(&b, "VERT", &e); put_u32(e + 12, get_u32(e + 12) + 1);
    assert_int_equal(reload(&b), MBC_ESECTION);
    RESET(); section(&b, "VERT", &e); put_u32(e + 4, get_u32(e + 4) + 2);
    assert_int_equal(reload(&b), MBC_ESECTION);        /* misaligned */
    RESET(); section(&b, "VERT", &e); put_u32(e + 8, 0xfffffff0u);
    assert_int_equal(reload(&b), MBC_ESECTION);        /* runs past the end */
    RESET(); section(&b, "TRIS", &e); put_u32(e + 4, get_u32(b.data + 32 + 4));
    assert_int_equal(reload(&b), MBC_ESECTION);        /* overlaps another */
    RESET(); section(&b, "TRIS", &e); memcpy(e, "VERT", 4);
    assert_int_equal(reload(&b), MBC_ESECTION);        /* duplicate tag */
    RESET(); section(&b, "CNTR", &e); memcpy(e, "XTRA", 4);
    assert_int_equal(reload(&b), MBC_EMISSING);        /* unknown tag skipped; centre missing */
    RESET(); section(&b, "AUIN", &e); memcpy(e, "XTRA", 4);
    assert_int_equal(reload(&b), MBC_EMISSING);
    /* neighbour weights no longer sum to 1.0 */
    RESET(); p = section(&b, "NBRS", NULL); put_u16(p + 2, p[2] + 1u);
    assert_int_equal(reload(&b), MBC_EVALUE);
    RESET(); p = section(&b, "NBRO", NULL); put_u32(p + 4, 1000);
    assert_int_equal(reload(&b), MBC_EINDEX);
    /* AU: effect vertex out of range, attach == effect, min > stationary */
    RESET(); p = section(&b, "AUS_", NULL); put_u16(p + 10, 99);
    assert_int_equal(reload(&b), MBC_EINDEX);
    RESET(); p = section(&b, "AUS_", NULL); put_u16(p + 10, p[8]);
    assert_int_equal(reload(&b), MBC_EVALUE);
    RESET(); p = section(&b, "AUS_", NULL); put_u16(p + 12, 120);
    assert_int_equal(reload(&b), MBC_EVALUE);
    RESET(); p = section(&b, "AUS_", NULL); put_u32(p + 24, 1000);
    assert_int_equal(reload(&b), MBC_EINDEX);
    RESET(); p = section(&b, "AUS_", NULL); p[0] = 0x01;  /* unprintable name */
    assert_int_equal(reload(&b), MBC_EVALUE);
    RESET(); p = section(&b, "AUS_", NULL); memcpy(p + 32, p, 8);  /* duplicate name */
    assert_int_equal(reload(&b), MBC_EVALUE);
    /* jaw: axis not unit, driving AU out of range */
    RESET(); p = section(&b, "JAW_", NULL); put_u32(p + 12, 30000);
    assert_int_equal(reload(&b), MBC_EVALUE);
    RESET(); p = section(&b, "JAW_", NULL); put_u16(p + 28, 5);
    assert_int_equal(reload(&b), MBC_EINDEX);
    RESET(); p = section(&b, "JAWV", NULL); put_u16(p + 2, 40000);
    assert_int_equal(reload(&b), MBC_EVALUE);
    /* FEP entry beyond its AU's range; FEP naming a missing AU */
    RESET(); p = section(&b, "FEPE", NULL); put_u16(p + 2, 200);
    assert_int_equal(reload(&b), MBC_EVALUE);
    RESET(); p = section(&b, "FEPE", NULL); p[0] = 9;
    assert_int_equal(reload(&b), MBC_EINDEX);
    RESET(); p = section(&b, "FPTS", NULL); put_u16(p + 16, 6);
    assert_int_equal(reload(&b), MBC_EINDEX);
#undef RESET
    free(orig);
    free(b.data);
}

/* Every single-byte change (all 255 other values at every offset) and every
 * truncation: a clean error code or a load that passes deep_check. */
static void test_every_byte_change_and_truncation(void **state)
{
    blob b = load_packed("octa.mbm");
    uint8_t *copy;
    size_t i, n;
    unsigned v, flags, loaded[2] = { 0, 0 }, step = tu_under_valgrind() ? 17 : 1;
    mbc_model m;
    (void)state;
    assert_non_null(b.data);
    printf("octa.mbm: %zu bytes\n", b.len);
    for (n = 0; n < b.len; n++) {
        copy = malloc(n ? n : 1);
        memcpy(copy, b.data, n);
        assert_true(mbc_model_load(&m, copy, n, 0) < 0);
        assert_true(mbc_model_load(&m, copy, n, MBC_MODEL_SKIP_CRC) < 0);
        free(copy);
    }
    copy = malloc(b.len);
    for (flags = 0; flags < 2; flags++) {
        for (i = 0; i < b.len; i++) {
            for (v = 1 + (unsigned)(i % step); v < 256; v += step) {
                int err;
                memcpy(copy, b.data, b.len);
                copy[i] ^= (uint8_t)v;
                err = mbc_model_load(&m, copy, b.len, flags ? MBC_MODEL_SKIP_CRC : 0);
                if (err == MBC_OK) {
                    loaded[flags]++;
                    deep_check(&m);
                } else {
                    assert_true(err < 0 && err >= MBC_ERROR_MIN);
                    assert_string_not_equal(mbc_strerror(err), "unknown error");
                }
            }
        }
    }
    /* With the CRC on, only the minor version (2 bytes) may change and load. */
    printf("mutations that loaded: %u with CRC, %u without\n", loaded[0], loaded[1]);
    assert_true(loaded[0] <= 2 * 255);
    assert_true(loaded[1] > loaded[0]);
    free(copy);
    free(b.data);
}

static void test_strerror(void **state)
{
    int e, f;
    (void)state;
    assert_string_equal(mbc_strerror(MBC_OK), "success");
    assert_string_equal(mbc_strerror(1), "unknown error");
    assert_string_equal(mbc_strerror(-1000), "unknown error");
    for (e = MBC_ERROR_MIN; e < 0; e++) {
        assert_string_not_equal(mbc_strerror(e), "unknown error");
        for (f = e + 1; f < 0; f++)
            assert_string_not_equal(mbc_strerror(e), mbc_strerror(f));
    }
}

static void test_crc32_reference(void **state)
{
    (void)state;
    assert_int_equal(mbc_crc32(0, (const uint8_t *)"123456789", 9), 0xCBF43926u);
    assert_int_equal(mbc_crc32(mbc_crc32(0, (const uint8_t *)"1234", 4), (const uint8_t *)"56789", 5),
                     0xCBF43926u);
    assert_int_equal(mbc_crc32(0, NULL, 0), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc32_reference),
        cmocka_unit_test(test_strerror),
        cmocka_unit_test(test_generic_head),
        cmocka_unit_test(test_flash_array_equals_file),
        cmocka_unit_test(test_candide3),
        cmocka_unit_test(test_round_trip_python_c),
        cmocka_unit_test(test_crafted_errors),
        cmocka_unit_test(test_every_byte_change_and_truncation),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
