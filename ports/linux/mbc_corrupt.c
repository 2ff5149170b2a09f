/* mbc-corrupt: damage an mbc bitstream the way a lossy link does, and
 * (with --model) measure how soon a receiver shows the right picture again.
 *
 *   mbc-corrupt IN.mbc -o OUT.mbc [--ber 1e-3] [--drop PCT] [--truncate BYTES]
 *               [--seed N] [--window FROM:TO] [--model MODEL.mbm [--size WxH]] [--quiet]
 *
 * IN is a clean stream of packets back to back (mbc-enc's output). Inside
 * the byte window (default: all of it) each packet is dropped with
 * probability PCT % and every bit of the others flipped with probability
 * BER; then the result is cut after BYTES bytes. Deterministic for a seed.
 * With --model, both streams are decoded frame by frame (as mbc-dec does,
 * small frames) and compared: animation state and the rendered picture.
 * The report goes to stderr. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "corrupt.h"
#include "host_util.h"
#include "mbc/bitstream.h"
#include "mbc/error.h"

static void usage(FILE *f)
{
    fprintf(f, "usage: mbc-corrupt IN.mbc -o OUT.mbc [--ber RATE] [--drop PCT] [--truncate BYTES] [--seed N]\n"
               "                   [--window FROM:TO] [--model MODEL.mbm [--size WxH]] [--quiet]\n"
               "Damages an mbc bitstream: bit errors, lost packets, a cut; with --model, reports when\n"
               "the decoded picture is correct again.\n"
               "  --ber RATE       probability that a bit is flipped, 0..1 (e.g. 1e-3)\n"
               "  --drop PCT       probability (percent) that a packet is lost, 0..100\n"
               "  --truncate N     keep only the first N bytes of the result\n"
               "  --window A:B     damage only packets starting at byte offsets A <= off < B\n"
               "  --model M.mbm    decode original and damaged streams and compare them\n"
               "  --size WxH       picture size of that comparison (default 64x48)\n");
}

static int parse_double(const char *s, double lo, double hi, double *out)
{
    char *e;
    double v;
    if (!s)
        return -1;
    v = strtod(s, &e);
    if (e == s || *e || !(v >= lo && v <= hi))
        return -1;
    *out = v;
    return 0;
}

static int parse_window(const char *s, size_t *from, size_t *to)
{
    char *e;
    unsigned long long a, b = 0;
    if (!s)
        return -1;
    a = strtoull(s, &e, 10);
    if (e == s || *e != ':')
        return -1;
    s = e + 1;
    if (*s) {
        b = strtoull(s, &e, 10);
        if (e == s || *e || b <= a)
            return -1;
    }
    *from = (size_t)a;
    *to = (size_t)b;
    return 0;
}

int main(int argc, char **argv)
{
    const char *in_path = NULL, *out_path = NULL, *model_path = NULL;
    mbc_corrupt_params p;
    mbc_corrupt_stats st;
    unsigned w = 64, h = 48;
    uint8_t *in = NULL, *out = NULL, *model_buf = NULL;
    mbc_pkt_ref *pk = NULL;
    size_t len = 0, n = 0, out_len = 0;
    int quiet = 0, i, err = 1;
    mbc_model m;
    FILE *f;
    memset(&p, 0, sizeof p);
    p.truncate = -1;
    p.seed = 1;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "-o") && v) {
            out_path = argv[++i];
        } else if (!strcmp(a, "--ber")) {
            if (parse_double(v, 0, 1, &p.ber)) {
                fprintf(stderr, "mbc-corrupt: --ber needs a rate in 0..1\n");
                return 2;
            }
            i++;
        } else if (!strcmp(a, "--drop")) {
            if (parse_double(v, 0, 100, &p.drop_pct)) {
                fprintf(stderr, "mbc-corrupt: --drop needs a percentage in 0..100\n");
                return 2;
            }
            i++;
        } else if (!strcmp(a, "--truncate")) {
            long t;
            if (!v || host_parse_long(v, 0, 2147483647L, &t)) {
                fprintf(stderr, "mbc-corrupt: --truncate needs a byte count\n");
                return 2;
            }
            p.truncate = t;
            i++;
        } else if (!strcmp(a, "--seed")) {
            long s;
            if (!v || host_parse_long(v, 0, 2147483647L, &s)) {
                fprintf(stderr, "mbc-corrupt: --seed needs 0..2147483647\n");
                return 2;
            }
            p.seed = (uint64_t)s;
            i++;
        } else if (!strcmp(a, "--window")) {
            if (parse_window(v, &p.win_from, &p.win_to)) {
                fprintf(stderr, "mbc-corrupt: --window needs FROM:TO byte offsets (TO > FROM, or empty)\n");
                return 2;
            }
            i++;
        } else if (!strcmp(a, "--model") && v) {
            model_path = argv[++i];
        } else if (!strcmp(a, "--size") && v) {
            if (host_parse_size(argv[++i], &w, &h) != 0) {
                fprintf(stderr, "mbc-corrupt: --size %s: expected WxH, even, 2..4096\n", argv[i]);
                return 2;
            }
        } else if (!strcmp(a, "--quiet")) {
            quiet = 1;
        } else if (a[0] != '-' && !in_path) {
            in_path = a;
        } else {
            fprintf(stderr, "mbc-corrupt: unexpected argument '%s'\n", a);
            usage(stderr);
            return 2;
        }
    }
    if (!in_path || !out_path) {
        usage(stderr);
        return 2;
    }
    if (!(in = host_read_file(in_path, &len)))
        return 1;
    pk = (mbc_pkt_ref *)malloc((len / MBC_BS_MIN_PACKET + 1) * sizeof *pk);
    out = (uint8_t *)malloc(len ? len : 1);
    if (!pk || !out) {
        fprintf(stderr, "mbc-corrupt: out of memory\n");
        goto done;
    }
    if (model_path && host_load_model(model_path, &m, &model_buf) != MBC_OK)
        goto done;
    if (mbc_stream_packets(in, len, model_path ? &m : NULL, pk, len / MBC_BS_MIN_PACKET + 1, &n) != 0) {
        fprintf(stderr, "mbc-corrupt: %s: not a clean stream of mbc packets (no packet at byte %zu); give the "
                        "original stream and combine --ber, --drop and --truncate in one run\n",
                in_path, n ? pk[n - 1].off + pk[n - 1].len : (size_t)0);
        goto done;
    }
    if (mbc_corrupt(in, len, pk, n, &p, out, &out_len, &st) != 0)
        goto done;
    if (!(f = fopen(out_path, "wb")) || fwrite(out, 1, out_len, f) != out_len || fclose(f) != 0) {
        perror(out_path);
        goto done;
    }
    if (!quiet) {
        fprintf(stderr, "mbc-corrupt: %s: %zu packets, %zu bytes; damaged: %zu dropped, %zu with bit errors "
                        "(%zu bits flipped), %zu cut off; %s: %zu bytes\n",
                in_path, st.packets, st.bytes_in, st.dropped, st.damaged, st.bits_flipped, st.cut, out_path,
                st.bytes_out);
    }
    if (model_path) {
        mbc_recovery r;
        uint32_t fps = 25;
        if (mbc_compare_decode(&m, in, len, out, out_len, pk, n, w, h, 50, &r) != 0) {
            fprintf(stderr, "mbc-corrupt: cannot set up the decoders for %s\n", model_path);
            goto done;
        }
        {
            mbc_bs_session s;
            mbc_bs_parser *bp = (mbc_bs_parser *)malloc(mbc_bs_parser_size());
            if (bp && n && mbc_bs_parser_init(bp, mbc_bs_parser_size(), &m) == MBC_OK &&
                mbc_bs_parse_packet(bp, in + pk[0].off, pk[0].len, NULL) == MBC_OK &&
                mbc_bs_parser_session(bp, &s) == MBC_OK)
                fps = s.fps;
            free(bp);
        }
        fprintf(stderr, "mbc-corrupt: decoded %u frames at %u fps (%ux%u): damaged stream %u packets accepted, "
                        "%u rejected, %u bytes skipped (original %u accepted)\n",
                r.frames, fps, w, h, r.accepted, r.rejected, r.skipped_bytes, r.ref_accepted);
        if (r.render_error)
            fprintf(stderr, "mbc-corrupt: rendering failed: %s\n", mbc_strerror(r.render_error));
        if (st.first_damaged < 0) {
            fprintf(stderr, "mbc-corrupt: nothing damaged; picture %s\n",
                    r.bad_frames ? "DIFFERENT (unexpected)" : "identical all along");
        } else if (r.bad_frames == 0) {
            fprintf(stderr, "mbc-corrupt: picture correct all along (the damage changed nothing visible)\n");
        } else {
            fprintf(stderr, "mbc-corrupt: first wrong frame %ld (%.2f s), %u wrong frames; damage ends with packet "
                            "%ld (tick %u, its events up to tick %ld)\n",
                    r.first_bad, r.first_bad / (double)fps, r.bad_frames, st.last_damaged,
                    pk[st.last_damaged].tick, r.damage_end_tick);
            if (r.recovered_frame >= 0) {
                char rf[64] = "none in the stream";
                if (r.refresh_tick >= 0)
                    snprintf(rf, sizeof rf, "tick %ld", r.refresh_tick);
                fprintf(stderr, "mbc-corrupt: picture correct again after %ld packets (%ld frames, %.2f s) at frame "
                                "%ld; first refresh point after the damage: %s\n",
                        r.packets_to_recover, r.frames_to_recover, r.frames_to_recover / (double)fps,
                        r.recovered_frame, rf);
            } else
                fprintf(stderr, "mbc-corrupt: picture NOT correct again by the end of the stream (frame %u)%s\n",
                        r.frames, st.cut ? " (the stream was cut)" : "");
        }
    }
    err = 0;
done:
    free(in);
    free(out);
    free(pk);
    free(model_buf);
    return err;
}
