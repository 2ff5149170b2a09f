/* mbc-recv's outputs (ports/linux/output_fb.c, output_file.c): the
 * framebuffer writer on a regular file of the right size, RGB565 and
 * XRGB8888, fed by the rendering engine's band callback and compared pixel
 * by pixel with the RGB888 frame the decoder renders (and the bytes around
 * the centred frame left alone); the framebuffer's error paths; Y4M and
 * PNG files. */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "host_util.h"
#include "image_io.h"
#include "mbc/decoder.h"
#include "mbc/error.h"
#include "output.h"
#include "support/testutil.h"

#define W 96
#define H 72
#define FILL 0xA5

typedef struct fixture {
    mbc_model m;
    uint8_t *model_buf;
    void *mem;
    mbc_decoder *d;
    uint8_t frame[W * H * 3];
    recv_output *out;
    unsigned bands;
} fixture;

static void to_output(void *user, unsigned buf, const void *px, size_t stride, unsigned y, unsigned lines)
{
    fixture *f = user;
    (void)buf;
    f->bands++;
    if (f->out && f->out->band)
        f->out->band(f->out, px, stride, y, lines);
}

static int setup(void **state)
{
    char path[4096];
    mbc_decoder_config cfg = { W, H, 8, MBC_PIX_RGB888, 0, 256, 128, 0 };
    fixture *f = calloc(1, sizeof *f);
    size_t size;
    if (!f || !tu_model_path("generic_head.mbm", path, sizeof path) || !tu_file_exists(path) ||
        host_load_model(path, &f->m, &f->model_buf) != MBC_OK) {
        free(f);
        *state = NULL;
        return 0;
    }
    size = mbc_decoder_size(&f->m, &cfg);
    f->mem = malloc(size);
    assert_non_null(f->mem);
    assert_int_equal(mbc_decoder_init(&f->d, f->mem, size, &f->m, &cfg), MBC_OK);
    assert_int_equal(mbc_decoder_set_output(f->d, f->frame, NULL, W * 3, 1, to_output, f), MBC_OK);
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fixture *f = *state;
    if (f) {
        free(f->mem);
        free(f->model_buf);
        free(f);
    }
    return 0;
}

static fixture *need_model(void **state)
{
    if (!*state) {
        printf("    generic_head.mbm absent ($MBC_MODELS; make models): skipped\n");
        skip();
    }
    return *state;
}

static char *temp_file(size_t size, char *path)
{
    uint8_t *fill = malloc(size);
    int fd;
    strcpy(path, "/tmp/mbc_recv_fb_XXXXXX");
    fd = mkstemp(path);
    assert_true(fd >= 0);
    memset(fill, FILL, size);
    assert_int_equal(write(fd, fill, size), (ssize_t)size);
    close(fd);
    free(fill);
    return path;
}

static uint8_t *read_back(const char *path, size_t size)
{
    FILE *fp = fopen(path, "rb");
    uint8_t *b = malloc(size);
    assert_non_null(fp);
    assert_int_equal(fread(b, 1, size, fp), size);
    fclose(fp);
    return b;
}

/* The frame has the head (skin-coloured) and the background: a real test. */
static void check_frame_has_content(const uint8_t *rgb)
{
    const uint8_t *c = rgb + ((H / 2) * W + W / 2) * 3, *corner = rgb;
    assert_true(c[0] > c[2] + 30);                  /* skin: red well above blue */
    assert_int_equal(corner[0], 38);                /* the decoder's background */
    assert_int_equal(corner[1], 42);
    assert_int_equal(corner[2], 52);
}

static void fb_case(fixture *f, unsigned bpp)
{
    const unsigned sw = 128, sh = 100, bytes = bpp / 8;
    size_t size = (size_t)sw * sh * bytes;
    char path[64], geom[32];
    out_fb_info info;
    recv_err e;
    uint8_t *b;
    unsigned x, y;
    temp_file(size, path);
    snprintf(geom, sizeof geom, "%ux%ux%u", sw, sh, bpp);
    f->out = out_fb_open(path, geom, W, H, &e);
    assert_non_null(f->out);
    out_fb_get_info(f->out, &info);
    assert_int_equal(info.bpp, bpp);
    assert_int_equal(info.line_length, sw * bytes);
    assert_int_equal(info.x0, (sw - W) / 2);
    assert_int_equal(info.y0, (sh - H) / 2);
    assert_int_equal(info.is_device, 0);
    f->bands = 0;
    mbc_decoder_advance(f->d);
    assert_int_equal(mbc_decoder_render(f->d), MBC_OK);
    assert_int_equal(f->bands, H / 8);
    f->out->close(f->out);                          /* munmap: the file has it */
    f->out = NULL;
    check_frame_has_content(f->frame);
    b = read_back(path, size);
    for (y = 0; y < sh; y++)
        for (x = 0; x < sw; x++) {
            const uint8_t *d = b + ((size_t)y * sw + x) * bytes;
            int inside = x >= info.x0 && x < info.x0 + W && y >= info.y0 && y < info.y0 + H;
            const uint8_t *s = inside ? f->frame + ((size_t)(y - info.y0) * W + (x - info.x0)) * 3 : NULL;
            if (!inside) {
                unsigned k;
                for (k = 0; k < bytes; k++)
                    assert_int_equal(d[k], FILL);
            } else if (bpp == 16) {
                uint16_t v;
                memcpy(&v, d, 2);
                assert_int_equal(v, out_rgb565(s));
                assert_int_equal(v >> 11, s[0] >> 3);
                assert_int_equal((v >> 5) & 63, s[1] >> 2);
                assert_int_equal(v & 31, s[2] >> 3);
            } else {
                uint32_t v;
                memcpy(&v, d, 4);
                assert_int_equal(v, ((uint32_t)s[0] << 16) | ((uint32_t)s[1] << 8) | s[2]);
            }
        }
    free(b);
    unlink(path);
}

static void test_fb_rgb565(void **state)
{
    fb_case(need_model(state), 16);
}

static void test_fb_xrgb8888(void **state)
{
    fb_case(need_model(state), 32);
}

static void test_fb_errors(void **state)
{
    char path[64];
    recv_err e;
    (void)state;
    temp_file(64 * 48 * 2, path);
    assert_null(out_fb_open(path, NULL, 32, 24, &e));                 /* a file needs its geometry */
    assert_int_equal(e.code, RECV_EUSAGE);
    assert_non_null(strstr(e.msg, "--fb-geometry WxHxBPP"));
    assert_null(out_fb_open(path, "64x48x24", 32, 24, &e));           /* 24 bpp: not offered */
    assert_int_equal(e.code, RECV_EUSAGE);
    assert_null(out_fb_open(path, "64x48x32", 32, 24, &e));           /* file too small for 32 bpp */
    assert_int_equal(e.code, RECV_EUSAGE);
    assert_non_null(strstr(e.msg, "needs 12288"));
    assert_null(out_fb_open(path, "64x48x16", 96, 24, &e));           /* frame wider than the screen */
    assert_int_equal(e.code, RECV_EUSAGE);
    assert_non_null(strstr(e.msg, "does not fit the 64x48 screen"));
    unlink(path);
    assert_null(out_fb_open("/dev/fb-mbc-none", NULL, 32, 24, &e));
    assert_int_equal(e.code, RECV_ENODEV);
    assert_non_null(strstr(e.msg, "--fb /dev/fb-mbc-none: no such framebuffer"));
    assert_null(out_fb_open("/dev/null", NULL, 32, 24, &e));          /* a device, not a framebuffer */
    assert_int_equal(e.code, RECV_ENODEV);
    assert_non_null(strstr(e.msg, "--fb /dev/null: not a framebuffer"));
    assert_null(out_fb_open("/dev/null", "64x48x16", 32, 24, &e));
    assert_int_equal(e.code, RECV_EUSAGE);
    assert_non_null(strstr(e.msg, "only for regular files"));
}

static void test_files(void **state)
{
    fixture *f = need_model(state);
    char dir[] = "/tmp/mbc_recv_out_XXXXXX", p[4200];
    recv_output *y4m, *last, *pngs;
    recv_err e;
    struct stat st;
    uint8_t *rgb = NULL;
    int w, h, i;
    assert_non_null(mkdtemp(dir));
    snprintf(p, sizeof p, "%s/v.y4m", dir);
    assert_null(out_y4m_open(p, 95, 72, &e));                         /* 4:2:0 needs even sizes */
    assert_int_equal(e.code, RECV_EUSAGE);
    assert_non_null(y4m = out_y4m_open(p, W, H, &e));
    snprintf(p, sizeof p, "%s/last.png", dir);
    assert_non_null(last = out_png_last_open(p, W, H, &e));
    snprintf(p, sizeof p, "%s/frames", dir);
    assert_non_null(pngs = out_png_dir_open(p, W, H, &e));
    for (i = 0; i < 2; i++) {
        mbc_decoder_advance(f->d);
        assert_int_equal(mbc_decoder_render(f->d), MBC_OK);
        assert_int_equal(y4m->frame(y4m, f->frame, W * 3, 25), 0);
        assert_int_equal(last->frame(last, f->frame, W * 3, 25), 0);
        assert_int_equal(pngs->frame(pngs, f->frame, W * 3, 25), 0);
    }
    y4m->close(y4m);
    last->close(last);
    pngs->close(pngs);
    snprintf(p, sizeof p, "%s/v.y4m", dir);
    assert_int_equal(stat(p, &st), 0);
    /* header + 2 x ("FRAME\n" + Y + U + V) */
    assert_int_equal((size_t)st.st_size,
                     strlen("YUV4MPEG2 W96 H72 F25:1 Ip A1:1 C420jpeg XCOLORRANGE=FULL\n") + 2 * (6 + W * H * 3 / 2));
    unlink(p);
    snprintf(p, sizeof p, "%s/last.png", dir);
    assert_int_equal(img_read_png(p, &rgb, &w, &h), 0);
    assert_int_equal(w, W);
    assert_int_equal(h, H);
    assert_memory_equal(rgb, f->frame, W * H * 3);
    free(rgb);
    unlink(p);
    for (i = 1; i <= 2; i++) {
        snprintf(p, sizeof p, "%s/frames/frame_%05d.png", dir, i);
        assert_int_equal(stat(p, &st), 0);
        unlink(p);
    }
    snprintf(p, sizeof p, "%s/frames", dir);
    rmdir(p);
    rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_fb_rgb565, setup, teardown),
        cmocka_unit_test_setup_teardown(test_fb_xrgb8888, setup, teardown),
        cmocka_unit_test(test_fb_errors),
        cmocka_unit_test_setup_teardown(test_files, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
