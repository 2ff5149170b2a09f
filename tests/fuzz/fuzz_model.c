/* libFuzzer target for the model loader (docs/fuzzing.md): mbc_model_load
 * on the input with and without MBC_MODEL_SKIP_CRC, then every accessor
 * over every index, the promises of docs/model-format.md, and the
 * animation engine (init, events, one deform) when it loads
 * (tests/fuzz/fuzz_model_harness.h).
 *   make fuzz-model                          -> build/fuzz/fuzz_model
 *   make fuzz-model-run FUZZ_TIME=60         run on a corpus seeded from the packed models
 * A crash leaves build/fuzz/model/crash-*: minimise it, copy it into
 * tests/crashers/ as model-<what>.mbm; test_fuzz_replay replays it. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "fuzz/fuzz_model_harness.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *bad = fuzz_model_one(data, size);
    if (bad) {
        fprintf(stderr, "fuzz_model: a loaded model breaks a promise: %s\n", bad);
        abort();
    }
    return 0;
}
