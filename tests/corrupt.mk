# Corrupted streams: the mbc-corrupt tool (ports/linux/mbc_corrupt.c), the
# damage / recovery module it shares with the test (ports/linux/corrupt.c),
# and tests/test_corruption.c (cmocka; it writes its streams with the
# writer, so it links libmbc_enc.a: this explicit rule overrides the top
# Makefile's $(BUILD)/tests/% pattern rule). Included at the end of the top
# Makefile, before tests/bitstream.mk: the writer library is named by path.
#
#   make $(BUILD)/linux/mbc-corrupt     (also part of `make tools`)
#   make $(BUILD)/tests/test_corruption (part of every test-c* run)

CORRUPT_OBJ := $(BUILD)/linux/corrupt.o $(BUILD)/linux/stream_split.o

$(BUILD)/linux/corrupt.o: ports/linux/corrupt.c ports/linux/corrupt.h $(wildcard include/mbc/*.h)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Isrc -Iports/linux -c -o $@ $<

$(BUILD)/linux/mbc-corrupt: ports/linux/mbc_corrupt.c $(CORRUPT_OBJ) $(BUILD)/linux/host_util.o \
                            $(BUILD)/linux/image_io.o $(LIB)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Iports/linux -o $@ $< $(CORRUPT_OBJ) $(BUILD)/linux/host_util.o \
	    $(BUILD)/linux/image_io.o $(LIB) $(PNG_LINK) -lm $(LDFLAGS)

tools: $(BUILD)/linux/mbc-corrupt

$(BUILD)/tests/test_corruption: tests/test_corruption.c $(CORRUPT_OBJ) $(BUILD)/libmbc_enc.a $(LIB) \
                                $(TEST_SUPPORT_OBJ) tests/bs_testlib.h ports/linux/corrupt.h
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Itests -Isrc -Isrc/encoder -Iports/linux -o $@ $< $(CORRUPT_OBJ) $(TEST_SUPPORT_OBJ) \
	    $(BUILD)/libmbc_enc.a $(LIB) $(TEST_LIBS) $(LDFLAGS)
