/* mbc-render: render the generic head through the decoder without a
 * bitstream, for previews and the demo's contact sheet.
 *
 *   mbc-render MODEL.mbm --sheet OUT.png [--texture TEX.png] [--size WxH] [--bilinear]
 *
 * The sheet has one row per expression (neutral, then the model's FEPs in
 * order) and one column per head orientation of SPEC 6.4: frontal,
 * (-10, -20, 5), (-10, 0, 0), (10, 0, 0), (5, -5, 5) degrees about X, Y, Z. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "host_util.h"
#include "image_io.h"
#include "mbc/anim.h"
#include "mbc/decoder.h"
#include "mbc/error.h"

#define MAX_TEX_W 512
#define MAX_TEX_H 256

static const int orientations[5][3] = { { 0, 0, 0 }, { -10, -20, 5 }, { -10, 0, 0 }, { 10, 0, 0 }, { 5, -5, 5 } };

static void usage(FILE *f)
{
    fprintf(f, "usage: mbc-render MODEL.mbm --sheet OUT.png [--texture TEX.png] [--size WxH] [--bilinear] [--fovy DEG]\n"
               "Renders neutral plus every expression of the model, each at the five head\n"
               "orientations of SPEC 6.4, into one PNG contact sheet.\n");
}

/* One cell: a fresh decoder, the expression at 100 % and the pose, held. */
static int render_cell(const mbc_model *m, const mbc_decoder_config *cfg, const uint16_t *tex, unsigned tw,
                       unsigned th, int fep, const int deg[3], uint8_t *rgb)
{
    size_t size = mbc_decoder_size(m, cfg);
    void *mem = malloc(size);
    mbc_decoder *d;
    mbc_anim *a;
    mbc_motion_event mo;
    int err, k;
    if (!mem)
        return MBC_ESMALL;
    if ((err = mbc_decoder_init(&d, mem, size, m, cfg)) != MBC_OK)
        goto out;
    if (tex && (err = mbc_decoder_set_texture(d, tex, tw, th)) != MBC_OK)
        goto out;
    a = mbc_decoder_anim(d);
    if (fep >= 0) {
        mbc_face_event e = { 0, 0, 60000, MBC_FACE_FEP, 0, 0, 100 * 65536 };
        e.index = (uint16_t)fep;
        if ((err = mbc_anim_push_face(a, &e)) != MBC_OK)
            goto out;
    }
    memset(&mo, 0, sizeof mo);
    mbc_pose_identity(&mo.from);
    mo.mask = MBC_MOTION_ROT_X | MBC_MOTION_ROT_Y | MBC_MOTION_ROT_Z;
    for (k = 0; k < 3; k++)
        mo.from.rot[k] = mbc_deg_to_angle(deg[k] * 65536);
    mo.to = mo.from;
    if ((err = mbc_anim_push_motion(a, &mo)) != MBC_OK)
        goto out;
    mbc_decoder_advance(d);
    mbc_decoder_advance(d);
    if ((err = mbc_decoder_set_output(d, rgb, NULL, (size_t)cfg->width * 3, 1, NULL, NULL)) == MBC_OK)
        err = mbc_decoder_render(d);
out:
    free(mem);
    return err;
}

int main(int argc, char **argv)
{
    const char *model_path = NULL, *sheet = NULL, *tex_path = NULL;
    mbc_decoder_config cfg = { 176, 144, 144, MBC_PIX_RGB888, 0, MAX_TEX_W, MAX_TEX_H, 0 };
    unsigned w = 176, h = 144, tw = 0, th = 0, rows, r, c, y;
    uint16_t *tex = NULL;
    uint8_t *model_buf = NULL, *cell = NULL, *out = NULL;
    mbc_model m;
    int i, err = 1;
    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(argv[i], "--sheet") && i + 1 < argc) {
            sheet = argv[++i];
        } else if (!strcmp(argv[i], "--texture") && i + 1 < argc) {
            tex_path = argv[++i];
        } else if (!strcmp(argv[i], "--size") && i + 1 < argc) {
            if (host_parse_size(argv[++i], &w, &h) != 0) {
                fprintf(stderr, "mbc-render: --size %s: expected WxH, even, 2..4096\n", argv[i]);
                return 2;
            }
        } else if (!strcmp(argv[i], "--bilinear")) {
            cfg.bilinear = 1;
        } else if (!strcmp(argv[i], "--fovy") && i + 1 < argc) {
            long v;
            if (host_parse_long(argv[++i], 10, 90, &v) != 0) {
                fprintf(stderr, "--fovy needs 10..90 degrees\n");
                return 2;
            }
            cfg.fovy_deg = (uint8_t)v;
        } else if (argv[i][0] != '-' && !model_path) {
            model_path = argv[i];
        } else {
            fprintf(stderr, "mbc-render: unexpected argument '%s'\n", argv[i]);
            usage(stderr);
            return 2;
        }
    }
    if (!model_path || !sheet) {
        usage(stderr);
        return 2;
    }
    cfg.width = (uint16_t)w;
    cfg.height = cfg.band_lines = (uint16_t)h;
    if (host_load_model(model_path, &m, &model_buf) != MBC_OK)
        return 1;
    if (tex_path && !(tex = host_load_texture565(tex_path, MAX_TEX_W, MAX_TEX_H, &tw, &th)))
        goto done;
    rows = 1u + m.fep_count;
    cell = malloc((size_t)w * h * 3);
    out = malloc((size_t)w * h * 3 * rows * 5);
    if (!cell || !out)
        goto done;
    for (r = 0; r < rows; r++)
        for (c = 0; c < 5; c++) {
            int e = render_cell(&m, &cfg, tex, tw, th, (int)r - 1, orientations[c], cell);
            if (e != MBC_OK) {
                fprintf(stderr, "mbc-render: rendering failed: %s\n", mbc_strerror(e));
                goto done;
            }
            for (y = 0; y < h; y++)
                memcpy(out + (((size_t)r * h + y) * w * 5 + (size_t)c * w) * 3, cell + (size_t)y * w * 3,
                       (size_t)w * 3);
        }
    if (img_write_png(sheet, out, (int)(w * 5), (int)(h * rows)) == 0) {
        printf("%s: %u x %u cells: rows neutral", sheet, 5u, rows);
        for (r = 0; r + 1 < rows; r++) {
            mbc_fep_info f;
            mbc_model_fep(&m, r, &f);
            printf(", %s", f.name);
        }
        printf("; columns frontal, (-10,-20,5), (-10,0,0), (10,0,0), (5,-5,5) degrees\n");
        err = 0;
    }
done:
    free(out);
    free(cell);
    free(tex);
    free(model_buf);
    return err;
}
