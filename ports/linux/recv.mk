# Linux receiver (issue 7): mbc-recv (transports file/UDP/USB, GPIO, outputs
# framebuffer/window/files), the test sender mbc-send, their cmocka tests and
# the end-to-end shell tests. Included by the top-level Makefile (its closing
# "include $(sort $(wildcard ports/linux/*.mk ...))"), which provides BUILD,
# CC, CFLAGS_ALL, LDFLAGS, LIB, TEST_SUPPORT_OBJ, TEST_LIBS, TEST_ENV, VALGRIND,
# MODELS_OUT. Include it AFTER those definitions: it appends
# --suppressions=ports/linux/sdl.supp to VALGRIND.
#
#   make recv-tools   $(BUILD)/linux/mbc-recv and $(BUILD)/linux/mbc-send
#   make test-recv    the end-to-end tests (tests/recv/*.sh: pipe and UDP with
#                     loss, USB/GPIO failure paths, framebuffer file, SDL under
#                     Xvfb, SIGINT); exit 77 of a script counts as a skip
#   $(BUILD)/tests/test_recv_*   cmocka tests (explicit rules: they link the
#                     receiver's objects and libusb/libgpiod/SDL2)
#
# Needs libusb-1.0-0-dev, libgpiod-dev (v1 API) and libsdl2-dev
# (scripts/install-deps.sh installs them): without one the build stops with a
# message naming the package.

RECV_SAVED_GOAL := $(.DEFAULT_GOAL)

RECV_DIR  := ports/linux
RECV_PKGS := libusb-1.0 libgpiod sdl2
RECV_SUPP := $(RECV_DIR)/sdl.supp

# pkg-config for the target: the host's, or in a cross build (test-armhf)
# the target's multiarch directory.
ifeq ($(CROSS_COMPILE),)
RECV_PC := pkg-config
else
RECV_PC := PKG_CONFIG_LIBDIR=/usr/lib/$(patsubst %-,%,$(CROSS_COMPILE))/pkgconfig:/usr/share/pkgconfig pkg-config
endif
RECV_MISSING := $(strip $(foreach p,$(RECV_PKGS) libpng,$(if $(shell $(RECV_PC) --exists $(p) 2>/dev/null && echo y),,$(p))))
RECV_PKG_DEB := $(subst libusb-1.0,libusb-1.0-0-dev,$(subst libgpiod,libgpiod-dev,$(subst sdl2,libsdl2-dev,$(subst \
                libpng,libpng-dev,$(RECV_MISSING)))))
# Checked when a receiver target is built, not at parse time: other targets
# (make lib, make test-py) must not need these packages.
RECV_CHECK = $(if $(RECV_MISSING),$(error mbc-recv needs the pkg-config packages '$(RECV_MISSING)'$(if \
    $(CROSS_COMPILE), for $(CROSS_COMPILE)gcc,): install $(RECV_PKG_DEB)$(if $(CROSS_COMPILE), for that \
    architecture,) (scripts/install-deps.sh installs them for the host)))
RECV_CFLAGS := $(if $(RECV_MISSING),,$(shell $(RECV_PC) --cflags $(RECV_PKGS)))
RECV_LIBS   := $(if $(RECV_MISSING),,$(shell $(RECV_PC) --libs $(RECV_PKGS)))
# A cross build without the target's libraries (test-armhf today: only the
# host's are installed) turns each receiver test into one cmocka skip that
# says why, instead of failing the whole cross test run.
RECV_STUB := $(if $(CROSS_COMPILE),$(if $(RECV_MISSING),yes))

RECV_PNG_LINK := $(shell $(RECV_PC) --libs libpng 2>/dev/null || echo -lpng)
RECV_HDRS := $(addprefix $(RECV_DIR)/,transport.h recv_error.h gpio.h output.h recv_control.h recv_opts.h \
                host_util.h image_io.h) \
             $(wildcard include/mbc/*.h)
RECV_MODS := recv_error transport_stream transport_file transport_udp transport_usb gpio \
             output_fb output_file output_sdl recv_control
RECV_OBJ  := $(RECV_MODS:%=$(BUILD)/linux/recv/%.o)
RECV_TOOL := $(BUILD)/linux/mbc-recv
SEND_TOOL := $(BUILD)/linux/mbc-send

.PHONY: recv-tools test-recv
tools: recv-tools
recv-tools: $(RECV_TOOL) $(SEND_TOOL)

ifdef VALGRIND
VALGRIND += --suppressions=$(RECV_SUPP)
endif

$(BUILD)/linux/recv/%.o: $(RECV_DIR)/%.c $(RECV_HDRS)
	$(RECV_CHECK)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) $(RECV_CFLAGS) -I$(RECV_DIR) -c -o $@ $<

$(RECV_TOOL): $(RECV_DIR)/mbc_recv.c $(BUILD)/linux/recv/recv_opts.o $(RECV_OBJ) $(HOST_OBJ) $(LIB) $(RECV_HDRS)
	$(RECV_CHECK)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) $(RECV_CFLAGS) -I$(RECV_DIR) -o $@ $< $(BUILD)/linux/recv/recv_opts.o $(RECV_OBJ) $(HOST_OBJ) $(LIB) \
	    $(RECV_LIBS) $(RECV_PNG_LINK) -lm $(LDFLAGS)

# The sender needs only the framer (and none of the device libraries).
$(SEND_TOOL): $(RECV_DIR)/mbc_send.c $(BUILD)/linux/recv/transport_stream.o $(HOST_OBJ) $(LIB) $(RECV_HDRS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -I$(RECV_DIR) -o $@ $< $(BUILD)/linux/recv/transport_stream.o $(HOST_OBJ) $(LIB) \
	    $(RECV_PNG_LINK) -lm $(LDFLAGS)

# cmocka tests: every receiver object, the libraries, tests/support.
ifneq ($(RECV_STUB),yes)
$(BUILD)/tests/test_recv_%: tests/test_recv_%.c $(RECV_OBJ) $(HOST_OBJ) $(LIB) $(TEST_SUPPORT_OBJ) $(RECV_HDRS) \
                            $(wildcard tests/support/*.h)
	$(RECV_CHECK)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) $(RECV_CFLAGS) -Itests -I$(RECV_DIR) -o $@ $< $(RECV_OBJ) $(HOST_OBJ) $(TEST_SUPPORT_OBJ) \
	    $(LIB) $(RECV_LIBS) $(RECV_PNG_LINK) $(TEST_LIBS) $(LDFLAGS)
else
$(BUILD)/tests/test_recv_%: tests/test_recv_%.c
	@mkdir -p $(@D)
	printf '%s\n' '#include <stdarg.h>' '#include <stddef.h>' '#include <setjmp.h>' '#include <stdint.h>' \
	    '#include <stdio.h>' '#include <cmocka.h>' \
	    'static void host_only(void **s) { (void)s; printf("    no $(RECV_MISSING) for $(CROSS_COMPILE)gcc: skipped\n"); skip(); }' \
	    'int main(void) { const struct CMUnitTest t[] = { cmocka_unit_test(host_only) }; return cmocka_run_group_tests(t, NULL, NULL); }' \
	    > $@.c
	$(CC) $(CFLAGS_ALL) -o $@ $@.c $(TEST_LIBS) $(LDFLAGS)
endif

# End-to-end tests (shell): each script exits 0 (pass), 77 (skip: a tool is
# absent) or anything else (fail).
# Files starting with "_" are sourced helpers. The textured stream uses the
# demo's painted texture ($(DEMO)/head_texture.png, from the Makefile).
RECV_SCRIPTS := $(sort $(filter-out tests/recv/_%,$(wildcard tests/recv/*.sh)))
test-recv: $(RECV_TOOL) $(SEND_TOOL) $(BUILD)/linux/mbc-dec $(BUILD)/linux/mbc-enc $(MODELS_OUT)/generic_head.mbm \
           $(DEMO)/head_texture.png
	@pass=0; skip=0; fail=0; \
	for t in $(RECV_SCRIPTS); do \
	  echo "== $$t"; \
	  $(TEST_ENV) MBC_BUILD=$(abspath $(BUILD)) sh $$t; rc=$$?; \
	  if [ $$rc -eq 0 ]; then pass=$$((pass+1)); \
	  elif [ $$rc -eq 77 ]; then skip=$$((skip+1)); echo "   (skipped)"; \
	  else fail=$$((fail+1)); echo "   FAILED (exit $$rc)"; fi; \
	done; \
	echo "test-recv: $$pass passed, $$skip skipped, $$fail failed"; \
	[ $$fail -eq 0 ]

.DEFAULT_GOAL := $(RECV_SAVED_GOAL)
