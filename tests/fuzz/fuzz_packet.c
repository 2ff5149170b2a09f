/* libFuzzer target for the receiver's bitstream parser (docs/bitstream.md
 * "Fuzzing"). Build and run:
 *   make fuzz                                  -> build/fuzz/fuzz_packet
 *   make fuzz-run FUZZ_TIME=60                 short run (CI-sized), corpus in build/fuzz/corpus
 *   make fuzz-run FUZZ_TIME=3600               long run
 * The model comes from $MBC_MODELS/octa.mbm (make models), or
 * $MBC_FUZZ_MODEL. A crash leaves build/fuzz/crash-*: copy it into
 * tests/crashers/ and test_bitstream replays it from then on. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "fuzz/fuzz_harness.h"

static mbc_model model;
static uint8_t *model_buf;

static int load_model(void)
{
    char path[1024];
    const char *env = getenv("MBC_FUZZ_MODEL");
    const char *dir = getenv("MBC_MODELS");
    FILE *f;
    long n;
    if (!env) {
        snprintf(path, sizeof path, "%s/octa.mbm", dir ? dir : "build/models");
        env = path;
    }
    f = fopen(env, "rb");
    if (!f || fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) <= 0 || fseek(f, 0, SEEK_SET) != 0)
        return -1;
    model_buf = malloc((size_t)n);
    if (!model_buf || fread(model_buf, 1, (size_t)n, f) != (size_t)n)
        return -1;
    fclose(f);
    return mbc_model_load(&model, model_buf, (size_t)n, 0);
}

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    if (load_model() != MBC_OK) {
        fprintf(stderr, "fuzz_packet: cannot load the model (make models; MBC_MODELS or MBC_FUZZ_MODEL)\n");
        exit(1);
    }
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    (void)fuzz_one(&model, data, size);
    return 0;
}
