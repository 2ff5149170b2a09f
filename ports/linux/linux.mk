# Linux host tools (ports/linux): image I/O, shared helpers, and the programs
# that drive the receiver core on a PC.
LINUX_DIR    := ports/linux
PNG_FLAGS    := $(shell pkg-config --cflags libpng 2>/dev/null)
PNG_LINK     := $(shell pkg-config --libs libpng 2>/dev/null || echo -lpng)
HOST_OBJ     := $(BUILD)/linux/image_io.o $(BUILD)/linux/host_util.o $(BUILD)/linux/stream_split.o
IMAGE_IO_OBJ := $(BUILD)/linux/image_io.o

$(BUILD)/linux/image_io.o: $(LINUX_DIR)/image_io.c $(LINUX_DIR)/image_io.h
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) $(PNG_FLAGS) -c -o $@ $<
$(BUILD)/linux/stream_split.o: $(LINUX_DIR)/stream_split.c $(LINUX_DIR)/stream_split.h $(wildcard include/mbc/*.h)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -c -o $@ $<
$(BUILD)/linux/host_util.o: $(LINUX_DIR)/host_util.c $(LINUX_DIR)/host_util.h $(LINUX_DIR)/image_io.h
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -c -o $@ $<

$(BUILD)/linux/mbc-render: $(LINUX_DIR)/mbc_render.c $(HOST_OBJ) $(LIB)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -I$(LINUX_DIR) -o $@ $< $(HOST_OBJ) $(LIB) $(PNG_LINK) -lm $(LDFLAGS)

tools: $(BUILD)/linux/mbc-render

# Script encoder and decoder (the demo's path: script -> .mbc -> frames).
$(BUILD)/linux/mbc-enc: $(LINUX_DIR)/mbc_enc_script.c $(HOST_OBJ) $(BUILD)/linux/script.o $(BUILD)/libmbc_enc.a $(LIB)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -I$(LINUX_DIR) -Isrc -o $@ $< $(HOST_OBJ) $(BUILD)/linux/script.o $(BUILD)/libmbc_enc.a $(LIB) \
	    $(PNG_LINK) -lm $(LDFLAGS)
$(BUILD)/linux/mbc-dec: $(LINUX_DIR)/mbc_dec.c $(HOST_OBJ) $(LIB)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -I$(LINUX_DIR) -o $@ $< $(HOST_OBJ) $(LIB) $(PNG_LINK) -lm $(LDFLAGS)

tools: $(BUILD)/linux/mbc-enc $(BUILD)/linux/mbc-dec
