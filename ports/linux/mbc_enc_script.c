/* mbc-enc: animation script (docs/animation-script.md) -> bitstream
 * (docs/bitstream.md), packets back to back in a .mbc file.
 *
 *   mbc-enc MODEL.mbm SCRIPT.txt -o OUT.mbc [--texture TEX.png] [--fps N]
 *           [--max-packet BYTES] [--size WxH] [--au-step Q4] [--refresh-ms MS]
 *           [--session-id N]
 *
 * The texture (if any) goes first, as pieces at time 0, then the script's
 * events in time order. A summary goes to stderr. The session id (docs/
 * bitstream.md §3: a sender picks a new one per session) defaults to a
 * checksum of what is sent, so different clips are different sessions and
 * the same clip encodes to the same bytes. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "host_util.h"
#include "image_io.h"
#include "script.h"
#include "crc32.h"
#include "mbc/encoder/writer.h"
#include "mbc/error.h"

#define MAX_EVENTS 4096

typedef struct out_file { FILE *f; int failed; } out_file;

static void write_packet(void *user, const uint8_t *p, size_t len)
{
    out_file *o = (out_file *)user;
    if (fwrite(p, 1, len, o->f) != len)
        o->failed = 1;
}

static void usage(FILE *f)
{
    fprintf(f, "usage: mbc-enc MODEL.mbm SCRIPT.txt -o OUT.mbc [--texture TEX.png] [--fps N]\n"
               "               [--max-packet BYTES] [--size WxH] [--au-step Q4] [--refresh-ms MS]\n"
               "               [--session-id N]\n"
               "Encodes an animation script (and a spherical texture) as an mbc bitstream.\n"
               "  --au-step Q4    AU value step in 1/16 percent (default 16 = 1 %%)\n"
               "  --session-id N  0..65535 (default: a checksum of the model, script and texture)\n");
}

static int option_long(const char *name, const char *v, long lo, long hi, long *out)
{
    if (!v || host_parse_long(v, lo, hi, out) != 0) {
        fprintf(stderr, "mbc-enc: %s needs an integer in %ld..%ld\n", name, lo, hi);
        return -1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    const char *model_path = NULL, *script_path = NULL, *out_path = NULL, *tex_path = NULL;
    static mbc_face_event faces[MAX_EVENTS];
    static mbc_motion_event motions[MAX_EVENTS];
    mbc_script s;
    mbc_bsw_config cfg;
    mbc_bsw_stats st;
    mbc_bsw *w = NULL;
    mbc_model m;
    uint8_t *model_buf = NULL, *tex = NULL;
    out_file out = { NULL, 0 };
    long fps = 0, max_packet = 100, au_step = 16, refresh = 2000, session_id = -1;
    unsigned ow = 176, oh = 144;
    int tw = 0, th = 0, i, err = 1;
    size_t fi = 0, mi = 0;
    FILE *sf;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "-o") && v) {
            out_path = argv[++i];
        } else if (!strcmp(a, "--texture") && v) {
            tex_path = argv[++i];
        } else if (!strcmp(a, "--fps")) {
            if (option_long(a, v, 5, 60, &fps)) return 2;
            i++;
        } else if (!strcmp(a, "--max-packet")) {
            if (option_long(a, v, 50, MBC_BS_MAX_PACKET, &max_packet)) return 2;
            i++;
        } else if (!strcmp(a, "--au-step")) {
            if (option_long(a, v, 1, 255, &au_step)) return 2;
            i++;
        } else if (!strcmp(a, "--refresh-ms")) {
            if (option_long(a, v, 0, 3600000, &refresh)) return 2;
            i++;
        } else if (!strcmp(a, "--session-id")) {
            if (option_long(a, v, 0, 65535, &session_id)) return 2;
            i++;
        } else if (!strcmp(a, "--size") && v) {
            if (host_parse_size(argv[++i], &ow, &oh) != 0) {
                fprintf(stderr, "mbc-enc: --size %s: expected WxH, even, 2..4096\n", argv[i]);
                return 2;
            }
        } else if (a[0] != '-' && !model_path) {
            model_path = a;
        } else if (a[0] != '-' && !script_path) {
            script_path = a;
        } else {
            fprintf(stderr, "mbc-enc: unexpected argument '%s'\n", a);
            usage(stderr);
            return 2;
        }
    }
    if (!model_path || !script_path || !out_path) {
        usage(stderr);
        return 2;
    }
    if (host_load_model(model_path, &m, &model_buf) != MBC_OK)
        return 1;
    mbc_script_init(&s, faces, MAX_EVENTS, motions, MAX_EVENTS);
    if (!(sf = fopen(script_path, "r"))) {
        perror(script_path);
        goto done;
    }
    err = mbc_script_parse_file(&s, sf, script_path, &m);
    fclose(sf);
    if (err != MBC_OK) {
        fprintf(stderr, "mbc-enc: %s\n", s.error[0] ? s.error : mbc_strerror(err));
        err = 1;
        goto done;
    }
    err = 1;
    mbc_bsw_default_config(&cfg, &m);
    cfg.fps = (uint8_t)(fps ? fps : s.fps ? (long)s.fps : 25);
    cfg.out_width = (uint16_t)ow;
    cfg.out_height = (uint16_t)oh;
    cfg.max_packet = (uint32_t)max_packet;
    cfg.au_step_q4 = (uint8_t)au_step;
    cfg.refresh_ms = (uint32_t)refresh;
    if (tex_path) {
        if (img_read_png(tex_path, &tex, &tw, &th) != 0)
            goto done;
        cfg.tex_width = (uint16_t)tw;
        cfg.tex_height = (uint16_t)th;
    }
    if (session_id < 0) {
        /* what is sent decides the session: the events (static arrays, so
         * their padding is zero), the model, the texture */
        uint32_t c = mbc_crc32(m.crc, (const uint8_t *)faces, s.face_count * sizeof faces[0]);
        c = mbc_crc32(c, (const uint8_t *)motions, s.motion_count * sizeof motions[0]);
        if (tex)
            c = mbc_crc32(c, tex, (size_t)tw * (size_t)th * 3u);
        session_id = (long)((c ^ (c >> 16)) & 0xFFFFu);
    }
    cfg.session_id = (uint16_t)session_id;
    if (!(out.f = fopen(out_path, "wb"))) {
        perror(out_path);
        goto done;
    }
    if (!(w = mbc_bsw_new(&cfg, write_packet, &out))) {
        fprintf(stderr, "mbc-enc: invalid writer configuration (texture %dx%d, packet %ld bytes)\n", tw, th,
                max_packet);
        goto done;
    }
    /* every texture piece once, at time 0 (send_pieces returns how many
     * packets it wrote; with the carousel, pending drops to 0 after one round) */
    if (tex && (err = mbc_bsw_set_texture(w, tex, 4, 8, NULL)) != MBC_OK) {
        fprintf(stderr, "mbc-enc: texture: %s\n", mbc_strerror(err));
        err = 1;
        goto done;
    }
    while (tex && mbc_bsw_pieces_pending(w) > 0) {
        if ((err = mbc_bsw_send_pieces(w, 0, 1)) < 0) {
            fprintf(stderr, "mbc-enc: texture pieces: %s\n", mbc_strerror(err));
            err = 1;
            goto done;
        }
    }
    /* one timeline: faces and motions merged by start time */
    while (fi < s.face_count || mi < s.motion_count) {
        int take_face = mi >= s.motion_count || (fi < s.face_count && faces[fi].start_ms <= motions[mi].start_ms);
        err = take_face ? mbc_bsw_face(w, &faces[fi++]) : mbc_bsw_motion(w, &motions[mi++]);
        if (err != MBC_OK) {
            fprintf(stderr, "mbc-enc: event %zu: %s\n", fi + mi, mbc_strerror(err));
            err = 1;
            goto done;
        }
    }
    mbc_bsw_flush(w);
    mbc_bsw_get_stats(w, &st);
    if (out.failed || fclose(out.f) != 0) {
        out.f = NULL;
        fprintf(stderr, "mbc-enc: %s: write failed\n", out_path);
        err = 1;
        goto done;
    }
    out.f = NULL;
    fprintf(stderr, "mbc-enc: %s: %u packets, %u bytes (%u overhead), %u events, %u texture pieces, "
                    "%u refresh points; script %.2f s: %.0f bit/s\n",
            out_path, st.packets, st.bytes, st.overhead_bytes, st.events, st.tex_pieces, st.refreshes,
            s.end_ms / 1000.0, s.end_ms ? st.bytes * 8000.0 / s.end_ms : 0.0);
    err = 0;
done:
    if (out.f)
        fclose(out.f);
    mbc_bsw_free(w);
    free(tex);
    free(model_buf);
    return err;
}
