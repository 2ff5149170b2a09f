# tests/test_render_modes.c: the renderer compiled with the firmware's mode
# flags (FW_RENDER_MODES, ports/cortex-m/cortex-m.mk) on the host; its
# objects come before libmbc.a, so the archive's full renderer is not linked.
RMODES_SRC := $(RENDER_SRC)
RMODES_OBJ := $(RMODES_SRC:src/%.c=$(BUILD)/rmodes/%.o)

$(BUILD)/rmodes/%.o: src/%.c $(wildcard include/mbc/*.h src/*.h)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) $(CORE_NOFLOAT) $(FW_RENDER_MODES) -c -o $@ $<

$(BUILD)/tests/test_render_modes: tests/test_render_modes.c $(RMODES_OBJ) $(LIB) $(TEST_SUPPORT_OBJ) tests/test_render_common.h
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Itests -Isrc -o $@ $< $(RMODES_OBJ) $(TEST_SUPPORT_OBJ) $(LIB) $(TEST_LIBS) $(LDFLAGS)
