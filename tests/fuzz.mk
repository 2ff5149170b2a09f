# libFuzzer targets beside tests/fuzz/fuzz_packet.c (tests/bitstream.mk):
#   fuzz_decoder  the whole decoder: packets fed, time advanced, frames rendered (built
#                 receiver-only, -DMBC_BS_DECODE_ONLY, as the firmware; tests/test_fuzz_replay.c
#                 replays the same harness through the full host library)
#   fuzz_model    the model loader, every accessor, the animation engine
# clang with -fsanitize=fuzzer,address,undefined (FUZZ_FLAGS of tests/bitstream.mk,
# which is read before this file). docs/fuzzing.md has the long runs.
#
#   make fuzz-all                             build all three targets
#   make fuzz-decoder-run FUZZ_TIME=60        run one (also fuzz-model-run) on its seed corpus
#   make fuzz-smoke-all                       short deterministic runs (part of test-c-clang):
#                                             FUZZ_DEC_RUNS decoder inputs, FUZZ_RUNS model inputs

FUZZ_DEC_DIR   := $(FUZZ_BUILD)/decoder
FUZZ_MODEL_DIR := $(FUZZ_BUILD)/model
# the decoder is every core module; the loader and the engine need only these
FUZZ_DEC_CORE   := $(sort $(wildcard src/*.c))
FUZZ_MODEL_CORE := src/model.c src/crc32.c src/error.c src/fixed.c src/fixed_trig.c src/transform.c \
                   src/anim.c src/anim_deform.c src/anim_normals.c
FUZZ_RUNS      ?= 3000
# the decoder animates and renders every input: about 150 runs a second
FUZZ_DEC_RUNS  ?= 1000
FUZZ_CMD        = clang -std=c99 $(FUZZ_FLAGS) -fsanitize=fuzzer $(WARN) -Iinclude -Isrc -Itests

.PHONY: fuzz-all fuzz-decoder fuzz-model fuzz-decoder-corpus fuzz-model-corpus fuzz-decoder-run \
        fuzz-model-run fuzz-smoke-all fuzz-smoke-decoder fuzz-smoke-model
fuzz-all: fuzz fuzz-decoder fuzz-model
fuzz-decoder: $(FUZZ_BUILD)/fuzz_decoder
fuzz-model: $(FUZZ_BUILD)/fuzz_model

$(FUZZ_BUILD)/fuzz_decoder: tests/fuzz/fuzz_decoder.c tests/fuzz/fuzz_decoder_harness.h $(FUZZ_DEC_CORE) \
                            $(wildcard src/*.h include/mbc/*.h)
	@mkdir -p $(@D)
	$(FUZZ_CMD) -DMBC_BS_DECODE_ONLY -o $@ $< $(FUZZ_DEC_CORE)
$(FUZZ_BUILD)/fuzz_model: tests/fuzz/fuzz_model.c tests/fuzz/fuzz_model_harness.h $(FUZZ_MODEL_CORE) \
                          $(wildcard src/*.h include/mbc/*.h)
	@mkdir -p $(@D)
	$(FUZZ_CMD) -o $@ $< $(FUZZ_MODEL_CORE)

# Seeds: the golden vectors (octa) and the demo clip without texture (generic
# head) as length-prefixed packets; the packed models for the loader.
$(FUZZ_DEC_DIR)/demo.mbc: $(BUILD)/linux/mbc-enc $(MODELS_OUT)/generic_head.mbm models/demo_10s.anim
	@mkdir -p $(@D)
	$(BUILD)/linux/mbc-enc $(MODELS_OUT)/generic_head.mbm models/demo_10s.anim -o $@ 2>/dev/null
fuzz-decoder-corpus: $(FUZZ_DEC_DIR)/demo.mbc tests/fuzz/mkseeds.py
	@mkdir -p $(FUZZ_DEC_DIR)/corpus
	@$(PYTHON) tests/fuzz/mkseeds.py $(FUZZ_DEC_DIR)/corpus 0 tests/vectors/*.mbs
	@$(PYTHON) tests/fuzz/mkseeds.py $(FUZZ_DEC_DIR)/corpus 1 $(FUZZ_DEC_DIR)/demo.mbc
fuzz-model-corpus: models
	@mkdir -p $(FUZZ_MODEL_DIR)/corpus
	@cp $(MODEL_FILES) $(FUZZ_MODEL_DIR)/corpus/

FUZZ_DEC_OPTS   = -max_len=8192 -artifact_prefix=$(FUZZ_DEC_DIR)/ $(FUZZ_DEC_DIR)/corpus tests/crashers
FUZZ_MODEL_OPTS = -max_len=32768 -artifact_prefix=$(FUZZ_MODEL_DIR)/ $(FUZZ_MODEL_DIR)/corpus tests/crashers
FUZZ_ENV        = MBC_MODELS=$(abspath $(MODELS_OUT))

fuzz-decoder-run: models $(FUZZ_BUILD)/fuzz_decoder fuzz-decoder-corpus
	$(FUZZ_ENV) $(FUZZ_BUILD)/fuzz_decoder -max_total_time=$(FUZZ_TIME) $(FUZZ_DEC_OPTS)
fuzz-model-run: models $(FUZZ_BUILD)/fuzz_model fuzz-model-corpus
	$(FUZZ_ENV) $(FUZZ_BUILD)/fuzz_model -max_total_time=$(FUZZ_TIME) $(FUZZ_MODEL_OPTS)

# A short deterministic run of each with the clang tests (as fuzz-smoke does for
# fuzz_packet): the targets keep building, and the seeds' neighbourhood stays clean.
fuzz-smoke-decoder: models $(FUZZ_BUILD)/fuzz_decoder fuzz-decoder-corpus
	$(FUZZ_ENV) $(FUZZ_BUILD)/fuzz_decoder -seed=1 -runs=$(FUZZ_DEC_RUNS) $(FUZZ_DEC_OPTS)
fuzz-smoke-model: models $(FUZZ_BUILD)/fuzz_model fuzz-model-corpus
	$(FUZZ_ENV) $(FUZZ_BUILD)/fuzz_model -seed=1 -runs=$(FUZZ_RUNS) $(FUZZ_MODEL_OPTS)
fuzz-smoke-all: fuzz-smoke fuzz-smoke-decoder fuzz-smoke-model
test-c-clang: fuzz-smoke-all

# tests/test_fuzz_replay.c (built by the top Makefile's pattern rule) replays
# tests/crashers through both harnesses: rebuild it when they change.
$(BUILD)/tests/test_fuzz_replay: tests/fuzz/fuzz_decoder_harness.h tests/fuzz/fuzz_model_harness.h
