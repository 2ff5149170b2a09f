# Rendering engine: benchmark harness and golden-frame helpers. Included by
# the top-level Makefile after its variables (BUILD, CC, CFLAGS_ALL, LIB,
# LDFLAGS, TEST_ENV, SHARED):   include tests/render.mk
# (or, without editing the Makefile: make -f Makefile -f tests/render.mk <target>).
#
#   make render-bench        Ir/frame (callgrind) and PSNR vs OSMesa, QCIF and
#                            QVGA, nearest and bilinear (needs valgrind, OSMesa)
#   make render-bench-bin    just build $(BUILD)/tests/bench_render
#   make render-golden-regen rewrite tests/golden/render/*.ppm on purpose
#   make test-scene          conformance on the shared scene (part of make test;
#                            skipped without ../shared/bench/scene)
#
# The cmocka tests tests/test_render*.c need nothing here: the generic
# $(BUILD)/tests/% rule builds them.

RENDER_SAVED_GOAL := $(.DEFAULT_GOAL)

RB_DIR      := $(BUILD)/render-bench
RB_BIN      := $(BUILD)/tests/bench_render
RB_SCENE    ?= $(SHARED)/bench/scene
RB_POSES    ?= 60
RB_OSMESA_CFLAGS := $(shell pkg-config --cflags osmesa 2>/dev/null)
RB_OSMESA_LIBS   := $(or $(shell pkg-config --libs osmesa 2>/dev/null),-lOSMesa)

.PHONY: render-bench render-bench-bin render-golden-regen test-scene

$(RB_DIR)/ref_render.o: ports/linux/ref_render.c ports/linux/ref_render.h
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) $(RB_OSMESA_CFLAGS) -Iports/linux -c -o $@ $<

$(RB_DIR)/bench_scene.o: ports/linux/bench_scene.c ports/linux/bench_scene.h
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Iports/linux -c -o $@ $<

$(RB_BIN): tests/bench_render.c $(RB_DIR)/ref_render.o $(RB_DIR)/bench_scene.o $(LIB)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Iports/linux -o $@ $< $(RB_DIR)/ref_render.o $(RB_DIR)/bench_scene.o \
	    $(LIB) $(RB_OSMESA_LIBS) -lm $(LDFLAGS)

render-bench-bin: $(RB_BIN)

# Conformance on the shared benchmark scene (issue 4): every pose's frame against
# OSMesa with the same filter, >= 40 dB nearest and >= 45 dB bilinear, at QCIF and
# QVGA, RGB888 and RGB565 (texture and output; the oracle quantised to RGB565).
TEST_SCENE_CASES := nearest:40 linear:45
test-scene: $(RB_BIN)
	@if [ ! -f $(RB_SCENE)/head.obj ]; then echo "test-scene: no $(RB_SCENE): skipped"; exit 0; fi; \
	for s in 176x144 320x240; do for c in $(TEST_SCENE_CASES); do for p in 888 565; do \
	  f=$${c%%:*}; m=$${c##*:}; \
	  out=$$($(RB_BIN) $(RB_SCENE) --size $$s --filter $$f --tex $$p --out $$p --quiet \
	         --poses $(RB_POSES) --min-psnr $$m) || { echo "test-scene: $$s $$f RGB$$p FAILED"; exit 1; }; \
	  echo "test-scene: $$s $$f RGB$$p (bound $$m dB):$$(echo "$$out" | sed -n 's/^# mean PSNR/ mean PSNR/p')"; \
	done; done; done

# Ir per frame: callgrind counts bench_frame (transform + render) and
# bench_render_only (render); PSNR against OSMesa with an RGB888 texture and
# output, and with RGB565 texture and output (oracle quantised to RGB565).
RB_CG = valgrind --tool=callgrind --callgrind-out-file=$(RB_DIR)/cg.out
render-bench: $(RB_BIN)
	@set -e; for s in 176x144 320x240; do for f in nearest linear; do for b in $$(echo $$s | cut -dx -f2) 16; do \
	  $(RB_CG) --toggle-collect=bench_frame $(RB_BIN) $(RB_SCENE) --size $$s --filter $$f \
	    --band $$b --no-ref --quiet --poses $(RB_POSES) >/dev/null 2>&1; \
	  ir=$$(sed -n 's/^summary: *//p' $(RB_DIR)/cg.out); \
	  $(RB_CG) --toggle-collect=bench_render_only $(RB_BIN) $(RB_SCENE) --size $$s --filter $$f \
	    --band $$b --no-ref --quiet --poses $(RB_POSES) >/dev/null 2>&1; \
	  irr=$$(sed -n 's/^summary: *//p' $(RB_DIR)/cg.out); \
	  printf '%s %-7s band %3s  Ir/frame %7d (render only %7d)\n' $$s $$f $$b \
	    $$((ir / $(RB_POSES))) $$((irr / $(RB_POSES))); \
	done; \
	  printf '%s %-7s PSNR 888: %s\n' $$s $$f "$$($(RB_BIN) $(RB_SCENE) --size $$s --filter $$f \
	    --quiet --poses $(RB_POSES) --tex 888 --out 888 | sed -n 's/^# mean PSNR //p')"; \
	  printf '%s %-7s PSNR 565: %s\n' $$s $$f "$$($(RB_BIN) $(RB_SCENE) --size $$s --filter $$f \
	    --quiet --poses $(RB_POSES) | sed -n 's/^# mean PSNR //p')"; \
	done; done

render-golden-regen: $(BUILD)/tests/test_render
	MBC_REGEN_GOLDEN=1 $(TEST_ENV) $(BUILD)/tests/test_render

.DEFAULT_GOAL := $(RENDER_SAVED_GOAL)
