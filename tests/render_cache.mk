# tests/test_render_cache.c: the renderer compiled with a one-entry set-up
# cache (-DMBC_RENDER_SETUP_CACHE=1); like render_modes.mk its objects come
# before libmbc.a, so the archive's renderer is not linked.
RCACHE_SRC := $(RENDER_SRC)
RCACHE_OBJ := $(RCACHE_SRC:src/%.c=$(BUILD)/rcache/%.o)

$(BUILD)/rcache/%.o: src/%.c $(wildcard include/mbc/*.h src/*.h)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) $(CORE_NOFLOAT) -DMBC_RENDER_SETUP_CACHE=1 -c -o $@ $<

$(BUILD)/tests/test_render_cache: tests/test_render_cache.c $(RCACHE_OBJ) $(LIB) $(TEST_SUPPORT_OBJ) tests/test_render_common.h
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -DMBC_RENDER_SETUP_CACHE=1 -Itests -Isrc -o $@ $< $(RCACHE_OBJ) $(TEST_SUPPORT_OBJ) $(LIB) $(TEST_LIBS) $(LDFLAGS)
