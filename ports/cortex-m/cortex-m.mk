# Cortex-M firmware (issue 6): the receiver core + the scenario for QEMU's
# MPS2 AN386 (Cortex-M4) and AN500 (Cortex-M7), Thumb-2, -Os, soft-float.
#   make firmware        $(BUILD)/fw-m4/fw.elf and $(BUILD)/fw-m7/fw.elf
#   make test-firmware   host vs QEMU frame CRCs, budgets, instruction counts
ARM_CC      ?= arm-none-eabi-gcc
ARM_NM      ?= arm-none-eabi-nm
FW_DIR      := ports/cortex-m
FW_SRC      := $(FW_DIR)/startup.c $(FW_DIR)/semihost.c $(FW_DIR)/scenario.c $(FW_DIR)/main.c
# Declared budgets (the linker enforces them; the check script reports them
# beside the issue's targets: core flash <= 32 KB, RAM <= 96 KB).
FW_FLASH_BUDGET := 524288
FW_RAM_BUDGET   := 262144
FW_STACK_SIZE   := 8192
FW_RAM_TARGET   := 98304
FW_CORE_FLASH_TARGET := 32768
# The bitstream in flash: the demo script with the painted texture.
FW_GEN      ?= $(BUILD)/fw-gen
FW_STREAM_C := $(FW_GEN)/fw_stream.c
# A cross build of the host scenario (test-armhf) takes the stream the
# native build generated (FW_GEN_PREBUILT=1): mbc-enc runs on the host.
ifndef FW_GEN_PREBUILT
$(FW_GEN)/stream.mbc: $(BUILD)/linux/mbc-enc $(MODELS_OUT)/generic_head.mbm models/demo_10s.anim $(BUILD)/demo/head_texture.png
	@mkdir -p $(@D)
	$(BUILD)/linux/mbc-enc $(MODELS_OUT)/generic_head.mbm models/demo_10s.anim --texture $(BUILD)/demo/head_texture.png -o $@
$(FW_STREAM_C): $(FW_GEN)/stream.mbc $(VENV)/.stamp
	cd tools && ../$(VPY) -m mbc_pack.csource $(abspath $<) --name fw_stream -o $(abspath $@)
endif
# The firmware renders RGB565 textures to RGB565 bands with nearest sampling:
# the other rasteriser variants are compiled out (docs/rendering.md).
FW_RENDER_MODES := -DMBC_RENDER_NO_TEX888 -DMBC_RENDER_NO_OUT888 -DMBC_RENDER_NO_BILINEAR -DMBC_RENDER_NO_UNLIT -DMBC_RENDER_NO_TEST_MODES
# A receiver has no bitstream writer: the syntax shared with the encoder
# calls the range decoder directly, its encoding branches fold away
# (src/bs_code.h; -0.5 KB). The host build, which has both, gives the same
# frames: the bit-exactness test compares them.
FW_RECEIVER_ONLY := -DMBC_BS_DECODE_ONLY
# The firmware's models define at most 32 AUs (the generic head and CANDIDE-3
# have 27): the parser's and the animation state's AU-indexed arrays are sized
# for 32, not the format's 64 (-0.8 KB RAM); a model with more is refused.
FW_MAX_AUS := -DMBC_MODEL_MAX_AUS=32u
# -Os everywhere but four files at -O2. The fast rows and pixel loops for the
# codec's 256 x 128 texture (raster_span_std.c): its register allocation spills
# less in the span and pixel loops (-1.5 % instructions a frame, +0.3 KB; the
# copies for other texture sizes, raster_span.c, and the untextured rows,
# raster_flat.c, stay -Os: session 10, -136 B). Session 9 measured every
# other core file at -O2 (M4, QCIF): the band loop (render_band.c: -7 K instructions a frame for +220 B)
# and the matrix transform (transform.c: -3.6 K for +78 B) gain; the set-up
# (raster_setup.c: +5.6 KB and slower, session 7), render_clip.c (+0.7 KB),
# fixed.c, decoder.c, rangedec.c, anim.c, render.c and anim_deform.c (+0.9 KB)
# do not. Session 10 moved the vertex normals out of anim_deform.c into
# anim_normals.c: at -O2 its face loop keeps the cross products' multiply-
# accumulate chains in registers (-27 K instructions a frame for +144 B).
FW_OPT_anim_normals ?= -O2
FW_OPT_raster_span_std ?= -O2
FW_OPT_render_band ?= -O2
FW_OPT_transform ?= -O2
FW_CFLAGS    = -std=c99 -Os -g -mthumb -mfloat-abi=soft -ffunction-sections -fdata-sections $(FW_RENDER_MODES) $(FW_RECEIVER_ONLY) $(FW_MAX_AUS) \
               -fno-unwind-tables -fno-asynchronous-unwind-tables $(WARN) -Iinclude -Isrc -I$(FW_DIR) -I$(MODELS_OUT) -I$(FW_GEN)
FW_LDFLAGS   = -nostartfiles -T $(FW_DIR)/mps2.ld -Wl,--gc-sections \
               -Wl,--defsym=FLASH_BUDGET=$(FW_FLASH_BUDGET) -Wl,--defsym=RAM_BUDGET=$(FW_RAM_BUDGET) \
               -Wl,--defsym=STACK_SIZE=$(FW_STACK_SIZE)

.PHONY: firmware test-firmware
firmware: $(BUILD)/fw-m4/fw.elf $(BUILD)/fw-m7/fw.elf

define FW_TARGET
$(BUILD)/fw-$(1)/core/%.o: src/%.c $(wildcard include/mbc/*.h src/*.h)
	@mkdir -p $$(@D)
	$(ARM_CC) -mcpu=$(2) $(FW_CFLAGS) $$(FW_OPT_$$*) -c -o $$@ $$<
$(BUILD)/fw-$(1)/port/%.o: $(FW_DIR)/%.c $(wildcard $(FW_DIR)/*.h) $(MODELS_OUT)/generic_head_model.c $(FW_STREAM_C)
	@mkdir -p $$(@D)
	$(ARM_CC) -mcpu=$(2) $(FW_CFLAGS) -c -o $$@ $$<
$(BUILD)/fw-$(1)/model.o: $(MODELS_OUT)/generic_head_model.c
	@mkdir -p $$(@D)
	$(ARM_CC) -mcpu=$(2) $(FW_CFLAGS) -c -o $$@ $$<
$(BUILD)/fw-$(1)/stream.o: $(FW_STREAM_C)
	@mkdir -p $$(@D)
	$(ARM_CC) -mcpu=$(2) $(FW_CFLAGS) -c -o $$@ $$<
$(BUILD)/fw-$(1)/fw.elf: $(CORE_SRC:src/%.c=$(BUILD)/fw-$(1)/core/%.o) $(FW_SRC:$(FW_DIR)/%.c=$(BUILD)/fw-$(1)/port/%.o) $(BUILD)/fw-$(1)/model.o $(BUILD)/fw-$(1)/stream.o $(FW_DIR)/mps2.ld
	$(ARM_CC) -mcpu=$(2) $(FW_CFLAGS) $(FW_LDFLAGS) -Wl,-Map=$$(@:.elf=.map) -o $$@ \
	    $$(filter %.o,$$^) -lc -lgcc
	@# no heap and no floating point in the receiver: refuse the image otherwise
	@if $(ARM_NM) $$@ | grep -E ' (malloc|_malloc_r|free|calloc|realloc|__aeabi_[fd][a-z0-9]*|__aeabi_[ui]?[fd]2[a-z]*)$$$$'; then \
	    echo "$$@: heap or floating-point routines linked into the receiver" >&2; rm -f $$@; exit 1; fi
endef
$(eval $(call FW_TARGET,m4,cortex-m4))
$(eval $(call FW_TARGET,m7,cortex-m7))

# Sampling profile of the M4 firmware under QEMU (ports/cortex-m/profile.c):
# where its instructions go, per function (docs/porting.md).
FW_PROF_DIR := $(BUILD)/fw-m4-profile
$(FW_PROF_DIR)/main.o: $(FW_DIR)/main.c $(wildcard $(FW_DIR)/*.h)
	@mkdir -p $(@D)
	$(ARM_CC) -mcpu=cortex-m4 $(FW_CFLAGS) -DFW_PROFILE -c -o $@ $<
$(FW_PROF_DIR)/profile.o: $(FW_DIR)/profile.c $(FW_DIR)/semihost.h
	@mkdir -p $(@D)
	$(ARM_CC) -mcpu=cortex-m4 $(FW_CFLAGS) -c -o $@ $<
$(FW_PROF_DIR)/fw-profile.elf: $(CORE_SRC:src/%.c=$(BUILD)/fw-m4/core/%.o) $(BUILD)/fw-m4/port/startup.o \
    $(BUILD)/fw-m4/port/semihost.o $(BUILD)/fw-m4/port/scenario.o $(FW_PROF_DIR)/main.o $(FW_PROF_DIR)/profile.o \
    $(BUILD)/fw-m4/model.o $(BUILD)/fw-m4/stream.o $(FW_DIR)/mps2.ld
	$(ARM_CC) -mcpu=cortex-m4 $(FW_CFLAGS) $(FW_LDFLAGS) -o $@ $(filter %.o,$^) -lc -lgcc
fw-profile: models $(FW_PROF_DIR)/fw-profile.elf
	$(PYTHON) scripts/fw_profile.py --elf $(FW_PROF_DIR)/fw-profile.elf --nm $(ARM_NM) $(FW_PROFILE_ARGS)
.PHONY: fw-profile

$(BUILD)/fw-host/fw-host: $(FW_DIR)/host_main.c $(FW_DIR)/scenario.c $(MODELS_OUT)/generic_head_model.c $(FW_STREAM_C) $(LIB)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Isrc -I$(FW_DIR) -I$(MODELS_OUT) -I$(FW_GEN) -o $@ $(FW_DIR)/host_main.c $(FW_DIR)/scenario.c \
	    $(MODELS_OUT)/generic_head_model.c $(FW_STREAM_C) $(LIB) $(LDFLAGS)

# The same scenario with CANDIDE-3 (104 vertices, the demo script retargeted
# to it): the RAM of a smaller model, measured the same way (M4 only).
FW_C3_GEN := $(BUILD)/fw-gen-c3
FW_C3_DIR := $(BUILD)/fw-m4-c3
ifndef FW_GEN_PREBUILT
$(FW_C3_GEN)/demo.anim: models/demo_10s.anim
	@mkdir -p $(@D)
	sed 's/^model generic_head$$/model candide3/' $< > $@
$(FW_C3_GEN)/stream.mbc: $(BUILD)/linux/mbc-enc $(MODELS_OUT)/candide3.mbm $(FW_C3_GEN)/demo.anim $(BUILD)/demo/head_texture.png
	$(BUILD)/linux/mbc-enc $(MODELS_OUT)/candide3.mbm $(FW_C3_GEN)/demo.anim --texture $(BUILD)/demo/head_texture.png -o $@
$(FW_C3_GEN)/fw_stream.c: $(FW_C3_GEN)/stream.mbc $(VENV)/.stamp
	cd tools && ../$(VPY) -m mbc_pack.csource $(abspath $<) --name fw_stream -o $(abspath $@)
$(FW_C3_GEN)/fw_model.c: $(MODELS_OUT)/candide3.mbm $(VENV)/.stamp
	@mkdir -p $(@D)
	cd tools && ../$(VPY) -m mbc_pack.csource $(abspath $<) --name fw_model -o $(abspath $@)
endif
# (its generated headers first: they shadow the generic head's stream)
FW_C3_CFLAGS = -DFW_MODEL_C3 -I$(FW_C3_GEN)
$(FW_C3_DIR)/scenario.o: $(FW_DIR)/scenario.c $(wildcard $(FW_DIR)/*.h) $(FW_C3_GEN)/fw_model.c $(FW_C3_GEN)/fw_stream.c
	@mkdir -p $(@D)
	$(ARM_CC) -mcpu=cortex-m4 $(FW_C3_CFLAGS) $(FW_CFLAGS) -c -o $@ $<
$(FW_C3_DIR)/%.o: $(FW_C3_GEN)/%.c
	@mkdir -p $(@D)
	$(ARM_CC) -mcpu=cortex-m4 $(FW_CFLAGS) -c -o $@ $<
$(FW_C3_DIR)/fw.elf: $(CORE_SRC:src/%.c=$(BUILD)/fw-m4/core/%.o) $(BUILD)/fw-m4/port/startup.o \
    $(BUILD)/fw-m4/port/semihost.o $(BUILD)/fw-m4/port/main.o $(FW_C3_DIR)/scenario.o \
    $(FW_C3_DIR)/fw_model.o $(FW_C3_DIR)/fw_stream.o $(FW_DIR)/mps2.ld
	$(ARM_CC) -mcpu=cortex-m4 $(FW_CFLAGS) $(FW_LDFLAGS) -Wl,-Map=$(@:.elf=.map) -o $@ $(filter %.o,$^) -lc -lgcc
$(BUILD)/fw-host-c3/fw-host: $(FW_DIR)/host_main.c $(FW_DIR)/scenario.c $(FW_C3_GEN)/fw_model.c $(FW_C3_GEN)/fw_stream.c $(LIB)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) $(FW_C3_CFLAGS) -Isrc -I$(FW_DIR) -o $@ $(FW_DIR)/host_main.c $(FW_DIR)/scenario.c \
	    $(FW_C3_GEN)/fw_model.c $(FW_C3_GEN)/fw_stream.c $(LIB) $(LDFLAGS)

# (CANDIDE-3 comes from ../shared/data: that variant only where it is)
ifneq ($(wildcard $(SHARED)/data/candide3.wfm),)
FW_VARIANTS      := $(FW_C3_DIR)/fw.elf $(BUILD)/fw-host-c3/fw-host
FW_VARIANT_ARGS  := --variant candide3:$(BUILD)/fw-host-c3/fw-host:$(FW_C3_DIR)/fw.elf
endif

# (the profiling build is only linked here, so that it keeps building)
test-firmware: models $(BUILD)/fw-m4/fw.elf $(BUILD)/fw-m7/fw.elf $(BUILD)/fw-host/fw-host $(FW_PROF_DIR)/fw-profile.elf \
               $(FW_VARIANTS)
	$(PYTHON) scripts/fw_check.py --build $(BUILD) --ram-budget $(FW_RAM_BUDGET) \
	    --flash-target $(FW_CORE_FLASH_TARGET) --ram-target $(FW_RAM_TARGET) $(FW_VARIANT_ARGS)
