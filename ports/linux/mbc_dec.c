/* mbc-dec: bitstream (a file or stdin, packets back to back) -> frames.
 *
 *   mbc-dec MODEL.mbm STREAM.mbc|- [-o OUT.y4m | --png-dir DIR] [--size WxH]
 *           [--band N] [--bilinear] [--tail-ms MS] [--quiet]
 *
 * Each packet is fed when the frame clock reaches its time stamp; frames go
 * to a Y4M file (stdout with "-o -") or numbered PNGs. A summary (frames,
 * bits per second, packets accepted / rejected / lost) goes to stderr.
 * Bytes that do not start a valid packet are skipped one by one until the
 * next packet that checks out (resynchronisation on a corrupted stream). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "host_util.h"
#include "image_io.h"
#include "stream_split.h"
#include "mbc/bitstream.h"
#include "mbc/decoder.h"
#include "mbc/error.h"


static void usage(FILE *f)
{
    fprintf(f, "usage: mbc-dec MODEL.mbm STREAM.mbc|- [-o OUT.y4m|-] [--png-dir DIR] [--size WxH]\n"
               "               [--band N] [--bilinear] [--fovy DEG] [--tail-ms MS] [--quiet]\n"
               "Decodes an mbc bitstream and renders its frames (Y4M or PNG).\n"
               "  --band N      render in bands of N lines (default: whole frames)\n"
               "  --tail-ms MS  keep rendering MS after the last packet (default 1000)\n");
}

int main(int argc, char **argv)
{
    const char *model_path = NULL, *stream_path = NULL, *out_path = NULL, *png_dir = NULL;
    mbc_decoder_config cfg = { 176, 144, 144, MBC_PIX_RGB888, 0, 512, 256, 0 };
    unsigned w = 176, h = 144;
    long band = 0, tail_ms = 1000;
    int quiet = 0, i, err = 1;
    uint8_t *model_buf = NULL, *stream = NULL, *frame = NULL;
    void *mem = NULL;
    mbc_stream_packet *pk = NULL;
    size_t slen = 0, np = 0, next = 0, skipped = 0;
    mbc_model m;
    mbc_decoder *d;
    mbc_decoder_stats st;
    FILE *y4m = NULL;
    uint32_t f, last_tick, end_frame, fps;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "-o") && v) {
            out_path = argv[++i];
        } else if (!strcmp(a, "--png-dir") && v) {
            png_dir = argv[++i];
        } else if (!strcmp(a, "--size") && v) {
            if (host_parse_size(argv[++i], &w, &h) != 0) {
                fprintf(stderr, "mbc-dec: --size %s: expected WxH, even, 2..4096\n", argv[i]);
                return 2;
            }
        } else if (!strcmp(a, "--band") && v) {
            if (host_parse_long(argv[++i], 1, 4096, &band) != 0) {
                fprintf(stderr, "mbc-dec: --band needs 1..4096 lines\n");
                return 2;
            }
        } else if (!strcmp(a, "--tail-ms") && v) {
            if (host_parse_long(argv[++i], 0, 600000, &tail_ms) != 0) {
                fprintf(stderr, "mbc-dec: --tail-ms needs 0..600000\n");
                return 2;
            }
        } else if (!strcmp(a, "--bilinear")) {
            cfg.bilinear = 1;
        } else if (!strcmp(a, "--fovy") && v) {
            long fv;
            if (host_parse_long(argv[++i], 10, 90, &fv) != 0) {
                fprintf(stderr, "mbc-dec: --fovy needs 10..90 degrees\n");
                return 2;
            }
            cfg.fovy_deg = (uint8_t)fv;
        } else if (!strcmp(a, "--quiet")) {
            quiet = 1;
        } else if ((a[0] != '-' || !strcmp(a, "-")) && !model_path) {
            model_path = a;
        } else if ((a[0] != '-' || !strcmp(a, "-")) && !stream_path) {
            stream_path = a;
        } else {
            fprintf(stderr, "mbc-dec: unexpected argument '%s'\n", a);
            usage(stderr);
            return 2;
        }
    }
    if (!model_path || !stream_path || (!out_path && !png_dir)) {
        usage(stderr);
        return 2;
    }
    cfg.width = (uint16_t)w;
    cfg.height = (uint16_t)h;
    cfg.band_lines = (uint16_t)(band && (unsigned)band < h ? (unsigned)band : h);
    if (host_load_model(model_path, &m, &model_buf) != MBC_OK)
        return 1;
    if (!(stream = host_read_file(stream_path, &slen)))
        goto done;
    pk = malloc((slen / MBC_BS_MIN_PACKET + 1) * sizeof *pk);
    frame = malloc((size_t)w * h * 3);
    mem = malloc(mbc_decoder_size(&m, &cfg) + 8);
    if (!pk || !frame || !mem || !mbc_decoder_size(&m, &cfg))
        goto done;
    np = mbc_stream_split(stream, slen, pk, slen / MBC_BS_MIN_PACKET + 1, &skipped);
    if ((err = mbc_decoder_init(&d, mem, mbc_decoder_size(&m, &cfg), &m, &cfg)) != MBC_OK ||
        (err = mbc_decoder_set_output(d, frame, NULL, (size_t)w * 3, 1, NULL, NULL)) != MBC_OK) {
        fprintf(stderr, "mbc-dec: decoder: %s\n", mbc_strerror(err));
        err = 1;
        goto done;
    }
    err = 1;
    if (png_dir && mkdir(png_dir, 0777) != 0 && errno != EEXIST) {
        perror(png_dir);
        goto done;
    }
    if (out_path) {
        y4m = strcmp(out_path, "-") ? fopen(out_path, "wb") : stdout;
        if (!y4m) {
            perror(out_path);
            goto done;
        }
    }
    last_tick = np ? pk[np - 1].tick : 0;
    /* packets before the first frame set up the session (and its fps) */
    while (next < np && pk[next].tick == 0)
        mbc_decoder_feed(d, stream + pk[next].off, pk[next].len), next++;
    fps = mbc_decoder_fps(d);
    end_frame = last_tick + (uint32_t)((uint64_t)tail_ms * fps / 1000u);
    if (y4m && y4m_write_header(y4m, (int)w, (int)h, (int)fps) != 0)
        goto done;
    for (f = 1; f <= end_frame + 1; f++) {
        while (next < np && pk[next].tick <= f)
            mbc_decoder_feed(d, stream + pk[next].off, pk[next].len), next++;
        mbc_decoder_advance(d);
        if ((err = mbc_decoder_render(d)) != MBC_OK) {
            fprintf(stderr, "mbc-dec: frame %u: %s\n", f, mbc_strerror(err));
            err = 1;
            goto done;
        }
        if (y4m && y4m_write_frame(y4m, frame, (int)w, (int)h) != 0) {
            fprintf(stderr, "mbc-dec: %s: write failed\n", out_path);
            goto done;
        }
        if (png_dir) {
            char path[4096];
            snprintf(path, sizeof path, "%s/frame_%05u.png", png_dir, f);
            if (img_write_png(path, frame, (int)w, (int)h) != 0)
                goto done;
        }
    }
    mbc_decoder_get_stats(d, &st);
    if (!quiet)
        fprintf(stderr, "mbc-dec: %u frames at %u fps (%.2f s), %u packets accepted, %u rejected, %u lost, "
                        "%zu bytes skipped; %u bytes: %.0f bit/s\n",
                st.frames, fps, st.frames / (double)fps, st.packets, st.rejected, st.lost, skipped, st.bytes,
                st.frames ? st.bytes * 8.0 * fps / st.frames : 0.0);
    err = 0;
done:
    if (y4m && y4m != stdout && fclose(y4m) != 0)
        err = 1;
    free(mem);
    free(frame);
    free(pk);
    free(stream);
    free(model_buf);
    return err;
}
