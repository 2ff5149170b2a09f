/* Replays for the libFuzzer targets fuzz_decoder and fuzz_model
 * (docs/fuzzing.md): every file in tests/crashers goes through the whole
 * decoder (tests/fuzz/fuzz_decoder_harness.h) and through the model
 * loader (tests/fuzz/fuzz_model_harness.h) on every test run, under
 * valgrind and ASan / UBSan, so a fixed bug stays fixed; the seeds of both
 * corpora and a few thousand mutations of octa.mbm must pass too, which
 * keeps the harnesses honest. Host only. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <cmocka.h>

#include "fuzz/fuzz_decoder_harness.h"
#include "fuzz/fuzz_model_harness.h"
#include "support/testutil.h"

typedef struct blob {
    uint8_t *data;
    size_t len;
} blob;

static blob model_file(const char *file)
{
    char path[512];
    blob b;
    b.len = 0;
    b.data = tu_read_file(tu_model_path(file, path, sizeof path), &b.len);
    return b;
}

typedef struct two_models {
    blob b[2];
    mbc_model m[2];
    const mbc_model *p[2];
} two_models;

static void models_open(two_models *t)
{
    int i;
    t->b[0] = model_file("octa.mbm");
    t->b[1] = model_file("generic_head.mbm");
    for (i = 0; i < 2; i++) {
        assert_non_null(t->b[i].data);
        assert_int_equal(mbc_model_load(&t->m[i], t->b[i].data, t->b[i].len, 0), MBC_OK);
        t->p[i] = &t->m[i];
    }
}

static void models_close(two_models *t)
{
    free(t->b[0].data);
    free(t->b[1].data);
}

static void test_crashers_replay(void **state)
{
    const char *root = getenv("MBC_ROOT");
    char dir[1024];
    DIR *d;
    struct dirent *e;
    two_models t;
    int n = 0;
    (void)state;
    models_open(&t);
    snprintf(dir, sizeof dir, "%s/tests/crashers", root ? root : ".");
    d = opendir(dir);
    assert_non_null(d);
    while ((e = readdir(d)) != NULL) {
        char path[2048];
        const char *bad;
        uint8_t *data;
        size_t len = 0;
        int rc;
        if (e->d_name[0] == '.' || strcmp(e->d_name, "README.md") == 0)
            continue;
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        if (!(data = tu_read_file(path, &len)))
            continue;
        rc = fuzz_decoder_one(t.p, data, len);
        if (rc < 0)
            printf("    %s: the decoder failed: %s\n", e->d_name, mbc_strerror(rc));
        assert_true(rc >= 0);
        bad = fuzz_model_one(data, len);
        if (bad)
            printf("    %s: the model loader broke a promise: %s\n", e->d_name, bad);
        assert_null(bad);
        free(data);
        n++;
    }
    closedir(d);
    printf("    %d crasher inputs replayed through the decoder and the model loader\n", n);
    models_close(&t);
}

/* The seeds of fuzz_decoder (golden vectors as length-prefixed packets)
 * decode, and those of fuzz_model (the packed models) load and check out. */
static void test_seeds(void **state)
{
    static const char *const vec[3] = { "octa_events.mbs", "octa_shape.mbs", "octa_texture.mbs" };
    static const unsigned modes[4] = { 0x10, 0x70, 0xA0, 0x1A };
    static const char *const mbm[4] = { "octa.mbm", "generic_head.mbm", "candide3.mbm", "candide3_raw.mbm" };
    const char *root = getenv("MBC_ROOT");
    two_models t;
    int i, k;
    (void)state;
    models_open(&t);
    for (i = 0; i < 3; i++) {
        char path[1024];
        uint8_t *s, *in;
        size_t len = 0, off = 0, o = 1;
        int packets = 0;
        snprintf(path, sizeof path, "%s/tests/vectors/%s", root ? root : ".", vec[i]);
        s = tu_read_file(path, &len);
        assert_non_null(s);
        in = malloc(len + 2 * (len / MBC_BS_MIN_PACKET + 1) + 1);
        assert_non_null(in);
        while (off < len) {
            int n = mbc_bs_packet_length(s + off, len - off);
            assert_true(n > 0 && (size_t)n <= len - off);
            in[o] = (uint8_t)n;
            in[o + 1] = (uint8_t)(n >> 8);
            memcpy(in + o + 2, s + off, (size_t)n);
            o += 2 + (size_t)n;
            off += (size_t)n;
            packets++;
        }
        for (k = 0; k < 4; k++) {
            int rc;
            in[0] = (uint8_t)modes[k];
            rc = fuzz_decoder_one(t.p, in, o);
            /* every packet of a golden vector is accepted (the repair mode
             * rewrites nothing in them); the session one too in mode 0x1A */
            assert_int_equal(rc, packets + (modes[k] & 2 ? 1 : 0));
        }
        free(in);
        free(s);
    }
    for (i = 0; i < 4; i++) {
        blob b = model_file(mbm[i]);
        if (!b.data) {
            assert_true(i >= 2);                 /* CANDIDE-3 needs the shared data */
            continue;
        }
        assert_null(fuzz_model_one(b.data, b.len));
        free(b.data);
    }
    models_close(&t);
}

/* A few thousand byte changes of octa.mbm (loaded without its CRC check,
 * so that they reach the section checks): a load that succeeds keeps every
 * promise and the engine runs on it. */
static void test_model_mutations(void **state)
{
    blob b = model_file("octa.mbm");
    uint8_t *m;
    uint32_t rng = 12345;
    int it, iters = tu_under_valgrind() ? 300 : 4000, loaded = 0;
    (void)state;
    assert_non_null(b.data);
    m = malloc(b.len);
    assert_non_null(m);
    for (it = 0; it < iters; it++) {
        int k, changes;
        const char *bad;
        mbc_model x;
        memcpy(m, b.data, b.len);
        rng ^= rng << 13;
        rng ^= rng >> 17;
        rng ^= rng << 5;
        changes = 1 + (int)(rng % 3);
        for (k = 0; k < changes; k++) {
            rng ^= rng << 13;
            rng ^= rng >> 17;
            rng ^= rng << 5;
            m[32 + rng % (b.len - 32)] ^= (uint8_t)(1 + (rng >> 16) % 255);
        }
        bad = fuzz_model_one(m, b.len);
        if (bad)
            printf("    mutation %d: %s\n", it, bad);
        assert_null(bad);
        loaded += mbc_model_load(&x, m, b.len, MBC_MODEL_SKIP_CRC) == MBC_OK;
    }
    printf("    %d mutations of octa.mbm, %d loaded (without CRC) and kept every promise\n", iters, loaded);
    assert_true(loaded > 0);
    free(m);
    free(b.data);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_seeds),
        cmocka_unit_test(test_model_mutations),
        cmocka_unit_test(test_crashers_replay),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
