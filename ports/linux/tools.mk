# Host animation tools: the script parser (ports/linux/script.c), the
# mbc-anim player (ports/linux/mbc_anim_play.c) and the parser's test.
# Included by the top-level Makefile, which provides BUILD, CC, CFLAGS_ALL,
# LDFLAGS, LIB, TEST_SUPPORT_OBJ, TEST_LIBS, MODELS_OUT. Include it AFTER
# those definitions:
#
#   include ports/linux/tools.mk
#
#   make anim-tools    $(BUILD)/linux/mbc-anim
#   make anim-smoke    play docs' example script on the octahedron (needs models)
#   $(BUILD)/tests/test_script   cmocka test (explicit rule: it links script.o,
#                                which the generic $(BUILD)/tests/% rule does not)

# Keep the including Makefile's default goal whatever the include position.
ANIM_TOOLS_SAVED_GOAL := $(.DEFAULT_GOAL)

ANIM_DIR    := ports/linux
ANIM_HDRS   := $(ANIM_DIR)/script.h $(wildcard include/mbc/*.h)
SCRIPT_OBJ  := $(BUILD)/linux/script.o
ANIM_TOOL   := $(BUILD)/linux/mbc-anim

.PHONY: anim-tools anim-smoke
tools: anim-tools
anim-tools: $(ANIM_TOOL)

$(BUILD)/linux/script.o: $(ANIM_DIR)/script.c $(ANIM_HDRS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -I$(ANIM_DIR) -c -o $@ $<

$(BUILD)/linux/mbc_anim_play.o: $(ANIM_DIR)/mbc_anim_play.c $(ANIM_HDRS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -I$(ANIM_DIR) -c -o $@ $<

$(ANIM_TOOL): $(BUILD)/linux/mbc_anim_play.o $(SCRIPT_OBJ) $(BUILD)/linux/host_util.o $(BUILD)/linux/image_io.o $(LIB)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -o $@ $(BUILD)/linux/mbc_anim_play.o $(SCRIPT_OBJ) $(BUILD)/linux/host_util.o \
	    $(BUILD)/linux/image_io.o $(LIB) $(shell pkg-config --libs libpng 2>/dev/null || echo -lpng) -lm $(LDFLAGS)

$(BUILD)/tests/test_script: tests/test_script.c $(SCRIPT_OBJ) $(LIB) $(TEST_SUPPORT_OBJ) $(ANIM_HDRS) $(wildcard tests/support/*.h)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Itests -Isrc -I$(ANIM_DIR) -o $@ $< $(SCRIPT_OBJ) $(TEST_SUPPORT_OBJ) $(LIB) $(TEST_LIBS) $(LDFLAGS)

anim-smoke: $(ANIM_TOOL) $(MODELS_OUT)/octa.mbm
	$(ANIM_TOOL) $(MODELS_OUT)/octa.mbm $(ANIM_DIR)/examples/octa.anim --fps 25 --dump $(BUILD)/linux/octa.dump
	@echo "anim-smoke: wrote $(BUILD)/linux/octa.dump"

.DEFAULT_GOAL := $(ANIM_TOOLS_SAVED_GOAL)
