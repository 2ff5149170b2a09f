# Host image I/O shared by the Linux tools and tests (PNG via libpng, PPM, Y4M).
LINUX_DIR := ports/linux
IMAGE_IO_OBJ := $(BUILD)/linux/image_io.o

$(IMAGE_IO_OBJ): $(LINUX_DIR)/image_io.c $(LINUX_DIR)/image_io.h
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) $(shell pkg-config --cflags libpng 2>/dev/null) -c -o $@ $<
