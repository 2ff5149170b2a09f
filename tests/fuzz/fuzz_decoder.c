/* libFuzzer target for the whole decoder (docs/fuzzing.md): packets from
 * the input (2-byte length prefixes, tests/fuzz/fuzz_decoder_harness.h) fed
 * to mbc_decoder_feed, time advanced and small frames rendered, on
 * octa.mbm or generic_head.mbm (mode bit 0).
 *   make fuzz-decoder                        -> build/fuzz/fuzz_decoder
 *   make fuzz-decoder-run FUZZ_TIME=60       run on a corpus seeded from the writer's streams
 * The models come from $MBC_MODELS (make models). A crash leaves
 * build/fuzz/decoder/crash-*: minimise it, copy it into tests/crashers/
 * as decoder-<what>.bin; test_fuzz_replay replays it on every test run. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "fuzz/fuzz_decoder_harness.h"

static mbc_model models[2];
static const mbc_model *model_ptr[2];
static uint8_t *model_buf[2];

static int load_model(const char *file, mbc_model *m, uint8_t **buf)
{
    char path[1024];
    const char *dir = getenv("MBC_MODELS");
    FILE *f;
    long n;
    snprintf(path, sizeof path, "%s/%s", dir ? dir : "build/models", file);
    f = fopen(path, "rb");
    if (!f || fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) <= 0 || fseek(f, 0, SEEK_SET) != 0)
        return -1;
    *buf = malloc((size_t)n);
    if (!*buf || fread(*buf, 1, (size_t)n, f) != (size_t)n)
        return -1;
    fclose(f);
    return mbc_model_load(m, *buf, (size_t)n, 0);
}

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    if (load_model("octa.mbm", &models[0], &model_buf[0]) != MBC_OK ||
        load_model("generic_head.mbm", &models[1], &model_buf[1]) != MBC_OK) {
        fprintf(stderr, "fuzz_decoder: cannot load octa.mbm and generic_head.mbm (make models; MBC_MODELS)\n");
        exit(1);
    }
    model_ptr[0] = &models[0];
    model_ptr[1] = &models[1];
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    int rc = fuzz_decoder_one(model_ptr, data, size);
    if (rc < 0) {
        fprintf(stderr, "fuzz_decoder: a call that must succeed failed: %s\n", mbc_strerror(rc));
        abort();
    }
    return 0;
}
