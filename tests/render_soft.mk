# The renderer with the 32-bit-core arithmetic on the host: src/div64.h's
# MBC_DIV64_SOFT selects the digit divisions and the 32-bit-word edge and
# gradient code that ARM builds take. tests/test_render_stress.c, built with
# it, must print the same frame hash as the native build over its 20,000
# random frames (cameras to the limits, every mode, meshes from tiny to far
# beyond the guard band): make test-render-soft (part of make test).
RSOFT_SRC := $(RENDER_SRC) src/fixed.c src/texture.c
RSOFT_OBJ := $(RSOFT_SRC:src/%.c=$(BUILD)/rsoft/%.o)

$(BUILD)/rsoft/%.o: src/%.c $(wildcard include/mbc/*.h src/*.h)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) $(CORE_NOFLOAT) -DMBC_DIV64_SOFT -c -o $@ $<

$(BUILD)/tests/soft/test_render_stress: tests/test_render_stress.c $(RSOFT_OBJ) $(LIB) $(TEST_SUPPORT_OBJ) tests/test_render_common.h
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Itests -Isrc -o $@ $< $(RSOFT_OBJ) $(TEST_SUPPORT_OBJ) $(LIB) $(TEST_LIBS) $(LDFLAGS)

.PHONY: test-render-soft
test-render-soft: $(BUILD)/tests/test_render_stress $(BUILD)/tests/soft/test_render_stress
	@native=$$($(BUILD)/tests/test_render_stress | sed -n 's/^frame hash //p'); \
	soft=$$($(BUILD)/tests/soft/test_render_stress | sed -n 's/^frame hash //p'); \
	echo "test-render-soft: native $$native, 32-bit-core arithmetic $$soft"; \
	test -n "$$native" && test "$$native" = "$$soft"
