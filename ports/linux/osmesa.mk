# OSMesa reference renderer ("oracle"), benchmark-scene loader, mbc-ref-render
# tool and its test. Included by the top-level Makefile (its closing
# "include $(sort $(wildcard ports/linux/*.mk ...))"), which provides BUILD, CC,
# CFLAGS_ALL, LDFLAGS, TEST_LIBS, SHARED and VALGRIND. Include it AFTER those
# definitions: it appends --suppressions=ports/linux/osmesa.supp to VALGRIND.
#
#   make ref-tools     $(BUILD)/linux/mbc-ref-render (+ the two objects)
#   make ref-coverage  covered-pixel means, QCIF/QVGA x nearest/linear
#   $(BUILD)/tests/test_ref_render   cmocka test (explicit rule: wins over the
#                                    generic $(BUILD)/tests/% pattern rule)
#
# Host-only: needs libosmesa6-dev (pkg-config name "osmesa") and libpng-dev.

# Keep the including Makefile's default goal whatever the include position.
OSMESA_SAVED_GOAL := $(.DEFAULT_GOAL)

OSMESA_PKG    := $(shell pkg-config --exists osmesa 2>/dev/null && echo osmesa)
OSMESA_CFLAGS := $(if $(OSMESA_PKG),$(shell pkg-config --cflags osmesa))
OSMESA_LIBS   := $(if $(OSMESA_PKG),$(shell pkg-config --libs osmesa),-lOSMesa)
PNG_PKG       := $(shell pkg-config --exists libpng 2>/dev/null && echo libpng)
PNG_CFLAGS    := $(if $(PNG_PKG),$(shell pkg-config --cflags libpng))
PNG_LIBS      := $(if $(PNG_PKG),$(shell pkg-config --libs libpng),-lpng)

OSMESA_DIR    := ports/linux
OSMESA_HDRS   := $(OSMESA_DIR)/ref_render.h $(OSMESA_DIR)/bench_scene.h
OSMESA_SUPP   := $(OSMESA_DIR)/osmesa.supp
REF_OBJ       := $(BUILD)/linux/ref_render.o $(BUILD)/linux/bench_scene.o
REF_TOOL      := $(BUILD)/linux/mbc-ref-render
REF_LINK_LIBS := $(OSMESA_LIBS) $(PNG_LIBS) -lm
REF_SCENE     ?= $(or $(SHARED),../shared)/bench/scene

# Mesa-internal allocations that live until exit (see osmesa.supp).
ifdef VALGRIND
VALGRIND += --suppressions=$(OSMESA_SUPP)
endif

.PHONY: ref-tools ref-coverage
tools: ref-tools
ref-tools: $(REF_TOOL)

$(BUILD)/linux/ref_render.o: $(OSMESA_DIR)/ref_render.c $(OSMESA_HDRS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) $(OSMESA_CFLAGS) -I$(OSMESA_DIR) -c -o $@ $<

$(BUILD)/linux/bench_scene.o: $(OSMESA_DIR)/bench_scene.c $(OSMESA_HDRS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -I$(OSMESA_DIR) -c -o $@ $<

$(BUILD)/linux/mbc_ref_bench.o: $(OSMESA_DIR)/mbc_ref_bench.c $(OSMESA_HDRS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) $(PNG_CFLAGS) -I$(OSMESA_DIR) -c -o $@ $<

$(REF_TOOL): $(BUILD)/linux/mbc_ref_bench.o $(REF_OBJ) $(BUILD)/linux/image_io.o
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -o $@ $^ $(REF_LINK_LIBS) $(LDFLAGS)

# Explicit rule (wins over the generic $(BUILD)/tests/% one): the test needs
# only the oracle objects, cmocka and OSMesa -- not libmbc.a or tests/support.
$(BUILD)/tests/test_ref_render: tests/test_ref_render.c $(REF_OBJ) $(OSMESA_HDRS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Itests -I$(OSMESA_DIR) -o $@ $< $(REF_OBJ) $(TEST_LIBS) $(REF_LINK_LIBS) $(LDFLAGS)

ref-coverage: $(REF_TOOL)
	@for s in 176x144 320x240; do for f in nearest linear; do \
	  printf '%s %-7s ' $$s $$f; $(REF_TOOL) $(REF_SCENE) --size $$s --filter $$f --pose all | tail -n 1; \
	done; done

.DEFAULT_GOAL := $(OSMESA_SAVED_GOAL)

# Conformance of the receiver's renderer against the oracle on the generic head.
$(BUILD)/tests/test_conformance: tests/test_conformance.c $(REF_OBJ) $(LIB) $(TEST_SUPPORT_OBJ) $(OSMESA_HDRS) $(wildcard tests/support/*.h)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Itests -Isrc -I$(OSMESA_DIR) -o $@ $< $(REF_OBJ) $(TEST_SUPPORT_OBJ) $(LIB) $(TEST_LIBS) $(REF_LINK_LIBS) $(LDFLAGS)
