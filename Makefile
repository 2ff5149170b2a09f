# mbc top-level Makefile: builds the receiver core, the Linux tools, runs the tests.
#   make            core library + host tools            make test   all tests (installs deps)
#   make demo       pack the head, render a result        make bench  measured figures
#   make install    PREFIX=/usr/local DESTDIR=            make clean
.SUFFIXES:

PREFIX   ?= /usr/local
DESTDIR  ?=
BUILD    ?= build
CROSS_COMPILE ?=
CC       := $(if $(filter default,$(origin CC)),$(CROSS_COMPILE)gcc,$(CC))
AR       := $(CROSS_COMPILE)ar
PYTHON   ?= python3
VENV     ?= $(BUILD)/venv
VPY      := $(VENV)/bin/python
VERSION  := 0.1.0
SHARED   ?= ../shared
MODELS_OUT ?= $(BUILD)/models

WARN     := -Wall -Wextra -Wpedantic -Werror -Wshadow -Wundef -Wstrict-prototypes \
            -Wmissing-prototypes -Wmissing-declarations -Wdouble-promotion -Wcast-align
OPT      ?= -O3 -g
CFLAGS_ALL = -std=c99 $(OPT) $(WARN) -Iinclude $(CFLAGS)
# The receiver core must not use floating point: gcc refuses any float code
# in it on x86 with -mgeneral-regs-only (clang, cross builds: see tests/nofloat).
CORE_NOFLOAT := $(shell $(CC) -mgeneral-regs-only -x c -c -o /dev/null /dev/null 2>/dev/null && echo -mgeneral-regs-only)
ifneq ($(findstring clang,$(shell $(CC) --version 2>/dev/null)),)
CORE_NOFLOAT :=
endif

CORE_SRC := $(sort $(wildcard src/*.c))
CORE_OBJ := $(CORE_SRC:src/%.c=$(BUILD)/core/%.o)
# the renderer's own files, which tests/render_*.mk rebuild with other flags
RENDER_SRC := src/render.c src/render_band.c src/render_clip.c src/raster_setup.c src/raster_span.c \
              src/raster_span_std.c src/raster_flat.c
LIB      := $(BUILD)/libmbc.a

TEST_SRC := $(sort $(wildcard tests/test_*.c))
# TEST_EXCLUDE: tests a build cannot run (e.g. the OSMesa oracle in cross builds)
TEST_EXCLUDE ?=
TEST_BIN := $(filter-out $(TEST_EXCLUDE:%=$(BUILD)/tests/%),$(TEST_SRC:tests/%.c=$(BUILD)/tests/%))
TEST_SUPPORT_SRC := $(sort $(wildcard tests/support/*.c))
TEST_SUPPORT_OBJ := $(TEST_SUPPORT_SRC:tests/support/%.c=$(BUILD)/tests/support/%.o)
TEST_LIBS := -lcmocka -lm

.PHONY: all lib tools test test-c test-c-valgrind test-c-sanitize test-c-clang test-py test-armhf \
        deps venv demo bench install uninstall clean models

all: lib

lib: $(LIB)

$(BUILD)/core/%.o: src/%.c $(wildcard include/mbc/*.h src/*.h)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) $(CORE_NOFLOAT) -c -o $@ $<

$(LIB): $(CORE_OBJ)
	@mkdir -p $(@D)
	rm -f $@
	$(AR) rcs $@ $(CORE_OBJ)

$(BUILD)/tests/support/%.o: tests/support/%.c $(wildcard tests/support/*.h include/mbc/*.h)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Itests -c -o $@ $<

$(BUILD)/tests/%: tests/%.c $(LIB) $(TEST_SUPPORT_OBJ) $(wildcard tests/support/*.h)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Itests -Isrc -o $@ $< $(TEST_SUPPORT_OBJ) $(LIB) $(TEST_LIBS) $(LDFLAGS)

# Tests that link generated sources get explicit rules.
$(BUILD)/tests/test_model: tests/test_model.c $(MODELS_OUT)/generic_head_model.c $(LIB) $(TEST_SUPPORT_OBJ)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Itests -Isrc -I$(MODELS_OUT) -o $@ $< $(MODELS_OUT)/generic_head_model.c \
	    $(TEST_SUPPORT_OBJ) $(LIB) $(TEST_LIBS) $(LDFLAGS)

# ---- Python tooling (packer) in a private virtual environment -------------
$(VENV)/.stamp: tools/pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install -q --upgrade pip
	$(VPY) -m pip install -q -e 'tools[test]'
	touch $@
venv: $(VENV)/.stamp

# ---- Packed models ---------------------------------------------------------
PACK_DEPS  := $(VENV)/.stamp $(wildcard tools/mbc_pack/*.py tools/mbc_pack/readers/*.py)
PACK       := $(VENV)/bin/mbc-pack -q
MODEL_FILES := $(MODELS_OUT)/generic_head.mbm $(MODELS_OUT)/octa.mbm
ifneq ($(wildcard $(SHARED)/data/candide3.wfm),)
MODEL_FILES += $(MODELS_OUT)/candide3.mbm $(MODELS_OUT)/candide3_raw.mbm
endif

$(MODELS_OUT)/generic_head.mbm $(MODELS_OUT)/generic_head_model.c: models/generic_head.mbt $(PACK_DEPS)
	@mkdir -p $(@D)
	$(PACK) models/generic_head.mbt -o $(MODELS_OUT)/generic_head.mbm --model-id 1 \
	    --c-source $(MODELS_OUT)/generic_head_model.c --c-name mbc_model_generic_head \
	    --write-source $(MODELS_OUT)/generic_head.validated.mbt
$(MODELS_OUT)/octa.mbm: tests/data/octa.mbt $(PACK_DEPS)
	@mkdir -p $(@D)
	$(PACK) $< -o $@
$(MODELS_OUT)/candide3.mbm: $(SHARED)/data/candide3.wfm models/candide3.anim.mbt $(PACK_DEPS)
	@mkdir -p $(@D)
	$(PACK) $< --overlay models/candide3.anim.mbt -o $@ --model-id 3
# The same with CANDIDE's own numbering (no SPEC 3 merge of its 9 duplicates).
$(MODELS_OUT)/candide3_raw.mbm: $(SHARED)/data/candide3.wfm models/candide3.anim.mbt $(PACK_DEPS)
	@mkdir -p $(@D)
	$(PACK) $< --overlay models/candide3.anim.mbt -o $@ --model-id 3 --keep-duplicates
models: $(MODEL_FILES)

# ---- Demo: the README's first command --------------------------------------
# Texture painted from the head's feature points (until the encoder exists),
# a contact sheet rendered through the decoder, and a 10-second clip that
# goes script -> bitstream (.mbc) -> decoder -> Y4M.
DEMO      := $(BUILD)/demo
DEMO_FOVY := 22
$(DEMO)/head_texture.png: models/generic_head.mbt $(PACK_DEPS)
	@mkdir -p $(@D)
	cd tools && ../$(VPY) -m mbc_pack.texture ../models/generic_head.mbt -o $(abspath $@) --size 256x128
$(DEMO)/contact_sheet.png: $(BUILD)/linux/mbc-render $(MODELS_OUT)/generic_head.mbm $(DEMO)/head_texture.png
	$(BUILD)/linux/mbc-render $(MODELS_OUT)/generic_head.mbm --texture $(DEMO)/head_texture.png \
	    --bilinear --fovy $(DEMO_FOVY) --sheet $@
$(DEMO)/demo.mbc: $(BUILD)/linux/mbc-enc $(MODELS_OUT)/generic_head.mbm models/demo_10s.anim $(DEMO)/head_texture.png
	$(BUILD)/linux/mbc-enc $(MODELS_OUT)/generic_head.mbm models/demo_10s.anim --texture $(DEMO)/head_texture.png -o $@
$(DEMO)/demo.y4m: $(BUILD)/linux/mbc-dec $(MODELS_OUT)/generic_head.mbm $(DEMO)/demo.mbc
	$(BUILD)/linux/mbc-dec $(MODELS_OUT)/generic_head.mbm $(DEMO)/demo.mbc --size 320x240 --bilinear \
	    --fovy $(DEMO_FOVY) -o $@
demo: deps
	$(MAKE) lib models
	$(MAKE) $(DEMO)/contact_sheet.png $(DEMO)/demo.y4m
	@echo
	@echo "demo: contact sheet (neutral + six expressions x SPEC 6.4 head orientations): $(abspath $(DEMO)/contact_sheet.png)"
	@echo "demo: 10-second clip, decoded from the bitstream $(abspath $(DEMO)/demo.mbc): $(abspath $(DEMO)/demo.y4m)"
	@echo "demo: play it with:  mpv $(abspath $(DEMO)/demo.y4m)   (or ffplay)"

# ---- Tests -----------------------------------------------------------------
deps:
	@scripts/install-deps.sh

test: deps
	$(MAKE) test-py
	$(MAKE) test-c-valgrind
	$(MAKE) test-render-soft
	$(MAKE) test-scene
	$(MAKE) test-c-sanitize
	$(MAKE) test-c-clang
	$(MAKE) test-firmware
	$(MAKE) test-armhf
	$(MAKE) test-recv

# Tests find packed models and shared data through these variables.
TEST_ENV = MBC_MODELS=$(abspath $(MODELS_OUT)) MBC_SHARED=$(abspath $(SHARED)) MBC_TOOLS_PY=$(abspath $(VPY)) MBC_ROOT=$(abspath .)

# TEST_RUNNER runs foreign binaries, e.g. "qemu-arm -L /usr/arm-linux-gnueabihf".
TEST_RUNNER ?=
test-c: models $(TEST_BIN)
	@set -e; for t in $(TEST_BIN); do echo "== $$t"; $(TEST_ENV) $(TEST_RUNNER) $$t; done

VALGRIND := valgrind --error-exitcode=99 --leak-check=full --show-leak-kinds=all --errors-for-leak-kinds=all -q
test-c-valgrind: models $(TEST_BIN)
	@set -e; for t in $(TEST_BIN); do echo "== valgrind $$t"; $(TEST_ENV) MBC_UNDER_VALGRIND=1 $(VALGRIND) $$t; done

SAN_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
test-c-sanitize:
	$(MAKE) BUILD=$(BUILD)/asan OPT="-O1 -g $(SAN_FLAGS)" LDFLAGS="$(SAN_FLAGS)" MODELS_OUT=$(abspath $(MODELS_OUT)) VENV=$(abspath $(VENV)) test-c

test-c-clang:
	$(MAKE) BUILD=$(BUILD)/clang CC=clang MODELS_OUT=$(abspath $(MODELS_OUT)) VENV=$(abspath $(VENV)) test-c

# 32-bit ARM Linux: the same C tests under qemu-arm (user mode), and the
# firmware scenario's frame CRCs compared with the x86-64 build.
ARMHF_PREFIX := arm-linux-gnueabihf-
ARMHF_RUN    := qemu-arm -L /usr/arm-linux-gnueabihf
test-armhf: models $(BUILD)/fw-host/fw-host $(BUILD)/tests/test_render_stress
	$(MAKE) BUILD=$(BUILD)/armhf CROSS_COMPILE=$(ARMHF_PREFIX) MODELS_OUT=$(abspath $(MODELS_OUT)) \
	    VENV=$(abspath $(VENV)) TEST_RUNNER="$(ARMHF_RUN)" TEST_EXCLUDE="test_ref_render test_conformance" \
	    FW_GEN=$(abspath $(BUILD)/fw-gen) FW_GEN_PREBUILT=1 test-c $(BUILD)/armhf/fw-host/fw-host
	$(BUILD)/fw-host/fw-host > $(BUILD)/fw-host/frames.txt
	$(ARMHF_RUN) $(BUILD)/armhf/fw-host/fw-host > $(BUILD)/armhf/fw-host/frames.txt
	cmp $(BUILD)/fw-host/frames.txt $(BUILD)/armhf/fw-host/frames.txt && echo "armhf: frame CRCs identical to x86-64"
	$(BUILD)/tests/test_render_stress | sed -n 's/^frame hash //p' > $(BUILD)/tests/stress_hash.txt
	$(ARMHF_RUN) $(BUILD)/armhf/tests/test_render_stress | sed -n 's/^frame hash //p' > $(BUILD)/armhf/tests/stress_hash.txt
	test -s $(BUILD)/tests/stress_hash.txt && cmp $(BUILD)/tests/stress_hash.txt $(BUILD)/armhf/tests/stress_hash.txt && \
	    echo "armhf: the render stress test's $$(cat $(BUILD)/tests/stress_hash.txt) frame hash identical to x86-64"

test-py: $(VENV)/.stamp
	cd tools && ../$(VPY) -m pytest -q tests

# ---- Benchmarks (figures, not tests): make bench -> build/bench.json ------
BENCH_SRC := $(sort $(wildcard tests/bench/bench_*.c))
BENCH_BIN := $(BENCH_SRC:tests/bench/%.c=$(BUILD)/bench/%)
$(BUILD)/bench/%: tests/bench/%.c $(LIB) $(TEST_SUPPORT_OBJ)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Itests -Isrc -o $@ $< $(TEST_SUPPORT_OBJ) $(LIB) -lm $(LDFLAGS)
# The firmware figures come from test-firmware (QEMU), the bit rates from
# the bitrate benchmark's JSON (tests/bitrate.mk); both land in build/bench/.
bench: deps models $(BENCH_BIN) $(BUILD)/tests/bench_render
	$(MAKE) test-firmware
	$(TEST_ENV) $(PYTHON) scripts/bench.py --build $(BUILD)

# ---- Install ---------------------------------------------------------------
install: $(LIB)
	install -d $(DESTDIR)$(PREFIX)/lib $(DESTDIR)$(PREFIX)/include/mbc $(DESTDIR)$(PREFIX)/lib/pkgconfig
	install -m 644 $(LIB) $(DESTDIR)$(PREFIX)/lib/
	install -m 644 include/mbc/*.h $(DESTDIR)$(PREFIX)/include/mbc/
	sed -e 's|@PREFIX@|$(PREFIX)|g' -e 's|@VERSION@|$(VERSION)|g' mbc.pc.in > $(DESTDIR)$(PREFIX)/lib/pkgconfig/mbc.pc

uninstall:
	rm -f $(DESTDIR)$(PREFIX)/lib/libmbc.a $(DESTDIR)$(PREFIX)/lib/pkgconfig/mbc.pc
	rm -rf $(DESTDIR)$(PREFIX)/include/mbc

clean:
	rm -rf $(BUILD)

# ---- Fragments: ports and test groups add their own rules ---------------------
include $(sort $(wildcard ports/*/*.mk tests/*.mk))
