/* The renderer as the firmware builds it (FW_RENDER_MODES of
 * ports/cortex-m/cortex-m.mk: RGB565 texture and output, nearest, lit,
 * no test modes; tests/render_modes.mk compiles the renderer's files so):
 * the mode the decoder uses renders, every mode compiled out answers
 * MBC_EUNSUPPORTED at mbc_render_begin and draws nothing. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "test_render_common.h"

#define W 48
#define H 40

static void frame_with(uint32_t flags, int textured, int out_fmt, int expect)
{
    static uint16_t texels[64 * 32];
    tr_ctx c;
    mbc_render_params p;
    mbc_render_camera cam = tr_camera(W, H, 4.0, 9.0, 30.0);
    mbc_texture tex;
    tr_mesh m = tr_cube(2);
    tr_pose ps = tr_pose_make(30, 20, 0, 0, 0, 6.2);
    int32_t *eye = tr_eye_q16(&m, &ps);
    mbc_render_mesh mesh;
    uint16_t *uv = calloc(2u * (size_t)m.nv, sizeof *uv);
    uint8_t *shade = malloc((size_t)m.nv);
    int i, lit = 0;
    for (i = 0; i < 64 * 32; i++)
        texels[i] = (uint16_t)(0x8410u | (i * 2654435761u >> 16));   /* never black */
    for (i = 0; i < m.nv; i++) {
        shade[i] = 255;
        uv[2 * i] = (uint16_t)(i * 977u);
        uv[2 * i + 1] = (uint16_t)(16384 + i * 331u % 32768u);
    }
    assert_int_equal(tr_open(&c, W, H, 8, out_fmt, m.nv, m.nt), MBC_OK);
    assert_int_equal(mbc_render_set_camera(c.r, &cam), MBC_OK);
    assert_int_equal(mbc_texture_init(&tex, texels, 64, 32, MBC_PIX_RGB565), MBC_OK);
    memset(&p, 0, sizeof p);
    p.texture = textured ? &tex : NULL;
    p.flags = flags;
    p.colour_rgb[0] = 200;
    p.colour_rgb[1] = 150;
    p.colour_rgb[2] = 120;
    assert_int_equal(mbc_render_begin(c.r, &p), expect);
    if (expect == MBC_OK) {
        memset(&mesh, 0, sizeof mesh);
        mesh.vertex_count = (uint32_t)m.nv;
        mesh.triangle_count = (uint32_t)m.nt;
        mesh.pos_q16 = eye;
        mesh.uv = uv;
        mesh.intensity = shade;
        mesh.tris = m.tris;
        assert_int_equal(mbc_render_add_mesh(c.r, &mesh), MBC_OK);
        assert_int_equal(mbc_render_frame(c.r), MBC_OK);
        for (i = 0; i < W * H; i++)
            lit += tr_px(&c, i % W, i / W) != 0;
        assert_true(lit > 60);      /* the cube covers about a tenth of the frame */
    }
    tr_close(&c);
    free(eye);
    free(uv);
    free(shade);
    tr_mesh_free(&m);
}

static void test_firmware_modes(void **state)
{
    (void)state;
    /* what the decoder draws: lit, nearest, RGB565 in and out; untextured lit */
    frame_with(MBC_RENDER_LIGHT, 1, MBC_PIX_RGB565, MBC_OK);
    frame_with(MBC_RENDER_LIGHT, 0, MBC_PIX_RGB565, MBC_OK);
    /* compiled out */
    frame_with(0, 1, MBC_PIX_RGB565, MBC_EUNSUPPORTED);
    frame_with(MBC_RENDER_LIGHT | MBC_RENDER_BILINEAR, 1, MBC_PIX_RGB565, MBC_EUNSUPPORTED);
    frame_with(MBC_RENDER_LIGHT, 1, MBC_PIX_RGB888, MBC_EUNSUPPORTED);
    frame_with(MBC_RENDER_LIGHT, 0, MBC_PIX_RGB888, MBC_EUNSUPPORTED);
    frame_with(MBC_RENDER_LIGHT | MBC_RENDER_NO_DEPTH, 1, MBC_PIX_RGB565, MBC_EUNSUPPORTED);
    frame_with(MBC_RENDER_LIGHT | MBC_RENDER_NO_DEPTH, 0, MBC_PIX_RGB565, MBC_EUNSUPPORTED);
    frame_with(MBC_RENDER_COUNT, 0, MBC_PIX_RGB565, MBC_EUNSUPPORTED);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_firmware_modes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
