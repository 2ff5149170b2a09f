# Bitstream (docs/bitstream.md): the host writer library, its tests, the
# golden vectors and the libFuzzer target. Included at the end of the top
# Makefile with:   include tests/bitstream.mk
#
#   make $(BUILD)/libmbc_enc.a          host writer (src/encoder/, never in the receiver)
#   make vectors                        regenerate tests/vectors/ (on purpose only)
#   make fuzz                           build/fuzz/fuzz_packet (clang, libFuzzer + ASan + UBSan)
#   make fuzz-run FUZZ_TIME=60          run it for FUZZ_TIME seconds on a corpus seeded from the vectors

ENC_SRC := $(sort $(wildcard src/encoder/*.c))
ENC_OBJ := $(ENC_SRC:src/encoder/%.c=$(BUILD)/encoder/%.o)
ENC_LIB := $(BUILD)/libmbc_enc.a
ENC_HDR := $(wildcard src/encoder/*.h src/*.h include/mbc/*.h include/mbc/encoder/*.h)

$(BUILD)/encoder/%.o: src/encoder/%.c $(ENC_HDR)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Isrc -Isrc/encoder -c -o $@ $<

$(ENC_LIB): $(ENC_OBJ)
	@mkdir -p $(@D)
	rm -f $@
	$(AR) rcs $@ $(ENC_OBJ)

lib: $(ENC_LIB)

# Tests that need the writer link it before the core library.
BS_TEST_DEPS := $(ENC_LIB) $(LIB) $(TEST_SUPPORT_OBJ) $(wildcard tests/support/*.h tests/fuzz/*.h src/encoder/*.h)
$(BUILD)/tests/test_rangecoder: tests/test_rangecoder.c $(BS_TEST_DEPS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Itests -Isrc -Isrc/encoder -o $@ $< $(TEST_SUPPORT_OBJ) $(ENC_LIB) $(LIB) $(TEST_LIBS) $(LDFLAGS)
$(BUILD)/tests/test_bitstream: tests/test_bitstream.c $(BS_TEST_DEPS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Itests -Isrc -Isrc/encoder -o $@ $< $(TEST_SUPPORT_OBJ) $(ENC_LIB) $(LIB) $(TEST_LIBS) $(LDFLAGS)

# Golden vectors: written by the test binary itself in regeneration mode.
.PHONY: vectors fuzz fuzz-run fuzz-smoke fuzz-corpus bitstream-bench
vectors: models $(BUILD)/tests/test_bitstream
	$(TEST_ENV) MBC_REGEN_VECTORS=1 $(BUILD)/tests/test_bitstream

# Bits per event on synthetic AU streams and the shared OpenFace track.
$(BUILD)/tests/bitstream_bench: tests/bitstream_bench.c $(BS_TEST_DEPS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Itests -Isrc -Isrc/encoder -o $@ $< $(TEST_SUPPORT_OBJ) $(ENC_LIB) $(LIB) $(TEST_LIBS) $(LDFLAGS)
bitstream-bench: models $(BUILD)/tests/bitstream_bench
	$(TEST_ENV) $(BUILD)/tests/bitstream_bench

# libFuzzer target: the parser's part of the core, rebuilt with clang and
# the sanitizers (only these sources, so other modules cannot break it).
FUZZ_BUILD := build/fuzz
FUZZ_FLAGS := -g -O1 -fsanitize=address,undefined -fno-sanitize-recover=all
FUZZ_TIME ?= 60
FUZZ_CORE := src/bitstream.c src/bs_code.c src/bs_quant.c src/bs_shape.c src/bs_syntax.c src/bs_texture.c \
             src/packet.c src/rangedec.c src/model.c src/crc32.c src/error.c src/fixed.c src/fixed_trig.c \
             src/transform.c
fuzz: $(FUZZ_BUILD)/fuzz_packet
$(FUZZ_BUILD)/fuzz_packet: tests/fuzz/fuzz_packet.c tests/fuzz/fuzz_harness.h $(FUZZ_CORE) $(wildcard src/*.h include/mbc/*.h)
	@mkdir -p $(@D)
	clang -std=c99 $(FUZZ_FLAGS) -fsanitize=fuzzer $(WARN) -Iinclude -Isrc -Itests -o $@ $< $(FUZZ_CORE)
fuzz-corpus: $(wildcard tests/vectors/*.mbs tests/crashers/*)
	@mkdir -p $(FUZZ_BUILD)/corpus
	@for f in tests/vectors/*.mbs; do printf '\003' | cat - "$$f" > $(FUZZ_BUILD)/corpus/seed_$$(basename $$f); done
# A short deterministic run with the clang tests, so the target keeps building and
# a regression the vectors' neighbourhood reaches shows in CI.
fuzz-smoke: models $(FUZZ_BUILD)/fuzz_packet fuzz-corpus
	MBC_MODELS=$(abspath $(MODELS_OUT)) $(FUZZ_BUILD)/fuzz_packet -seed=1 -runs=4000 -max_len=4096 \
	    -artifact_prefix=$(FUZZ_BUILD)/ $(FUZZ_BUILD)/corpus tests/crashers
test-c-clang: fuzz-smoke
fuzz-run: models $(FUZZ_BUILD)/fuzz_packet fuzz-corpus
	MBC_MODELS=$(abspath $(MODELS_OUT)) $(FUZZ_BUILD)/fuzz_packet -max_total_time=$(FUZZ_TIME) -max_len=4096 \
	    -artifact_prefix=$(FUZZ_BUILD)/ $(FUZZ_BUILD)/corpus tests/crashers
$(BUILD)/tests/test_bitstream_errors: tests/test_bitstream_errors.c $(BS_TEST_DEPS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Itests -Isrc -Isrc/encoder -o $@ $< $(TEST_SUPPORT_OBJ) $(ENC_LIB) $(LIB) $(TEST_LIBS) $(LDFLAGS)
