# Bit rate on real facial motion: tests/bench/bench_bitrate.c (OpenFace track
# -> model AUs -> event extractor -> writer -> decoder; docs/openface-mapping.md).
# Included at the end of the top Makefile (include tests/*.mk). This file is
# read before tests/bitstream.mk, so it names the writer library by its path.
#
#   make bitrate-bench      print the bit-rate / AU-error table
#   make bench              also writes $(BUILD)/bench/bitrate.json (merged by scripts/bench.py)
#
# The explicit rule overrides the top Makefile's $(BUILD)/bench/% pattern rule:
# this bench needs the writer (libmbc_enc.a) and the script parser.

BITRATE_BIN := $(BUILD)/bench/bench_bitrate

$(BITRATE_BIN): tests/bench/bench_bitrate.c $(BUILD)/libmbc_enc.a $(LIB) $(TEST_SUPPORT_OBJ) \
                $(BUILD)/linux/script.o tests/bs_testlib.h ports/linux/script.h
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Itests -Isrc -Isrc/encoder -Iports/linux -o $@ $< $(BUILD)/linux/script.o \
	    $(TEST_SUPPORT_OBJ) $(BUILD)/libmbc_enc.a $(LIB) -lm $(LDFLAGS)

.PHONY: bitrate-bench bitrate-bench-json
bitrate-bench: models $(BITRATE_BIN)
	$(TEST_ENV) $(BITRATE_BIN)

# make bench: run it natively (not under callgrind: it has no bench_frame)
# and leave its BENCH figures where scripts/bench.py merges extra JSON files.
bitrate-bench-json: models $(BITRATE_BIN)
	$(TEST_ENV) $(BITRATE_BIN) --quiet --json $(BUILD)/bench/bitrate.json
bench: bitrate-bench-json
