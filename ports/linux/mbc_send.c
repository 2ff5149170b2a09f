/* mbc-send: a small sender for tests and demos. Splits a .mbc stream into
 * its packets (the framer of transport.h) and sends them as UDP datagrams,
 * or writes them as a byte stream, dropping some on purpose:
 *
 *   mbc-send STREAM.mbc (--udp HOST:PORT | --out FILE|-) [--loss PCT] [--seed N]
 *            [--rate-fps N] [--garbage PCT] [--list FILE] [--quiet]
 *
 * --loss drops each packet with probability PCT % (a seeded generator: the
 * same seed drops the same packets); --garbage puts 1..16 random bytes
 * before a packet with probability PCT % (byte streams: the receiver must
 * resynchronise); --rate-fps sends each packet at its tick / N seconds
 * (default: as fast as possible). The summary on stderr lists the dropped
 * sequence numbers and how many of them a receiver can see as gaps;
 * --list writes one line a packet ("seq S tick T session 0|1 bytes N
 * sent|dropped") for tests that reason about which packets got through. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <netdb.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "host_util.h"
#include "mbc/bitstream.h"
#include "mbc/error.h"
#include "transport.h"

#define MAX_LIST 64             /* dropped sequence numbers listed in the summary */

/* xorshift32: small, seeded, the same sequence everywhere. Loss and
 * garbage draw from separate generators, so a seed drops the same packets
 * with or without --garbage. */
static uint32_t rng_loss, rng_junk;

static uint32_t rng(uint32_t *state)
{
    uint32_t x = *state;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return *state = x;
}

static int chance(uint32_t *state, double pct)
{
    return (double)(rng(state) % 1000000u) < pct * 10000.0;
}

static void usage(FILE *f)
{
    fprintf(f, "usage: mbc-send STREAM.mbc (--udp HOST:PORT | --out FILE|-) [--loss PCT] [--seed N]\n"
               "                [--rate-fps N] [--garbage PCT] [--list FILE] [--quiet]\n"
               "Sends the packets of an mbc stream over UDP (one datagram each) or as a byte stream,\n"
               "dropping PCT %% of them (seeded), optionally with garbage bytes between packets.\n");
}

static int parse_pct(const char *opt, const char *v, double *out)
{
    char *end;
    double d;
    if (!v || ((d = strtod(v, &end)), *end) || d < 0.0 || d > 100.0) {
        fprintf(stderr, "mbc-send: %s needs a percentage 0..100\n", opt);
        return -1;
    }
    *out = d;
    return 0;
}

static int open_udp(const char *spec)
{
    char host[256];
    const char *colon = strrchr(spec, ':');
    struct addrinfo hints, *res = NULL, *ai;
    int fd = -1, rc;
    size_t hl;
    if (!colon || colon == spec || !colon[1]) {
        fprintf(stderr, "mbc-send: --udp %s: expected HOST:PORT\n", spec);
        return -1;
    }
    hl = (size_t)(colon - spec);
    if (spec[0] == '[' && colon[-1] == ']')
        spec++, hl -= 2;
    if (hl >= sizeof host) {
        fprintf(stderr, "mbc-send: --udp: host name too long\n");
        return -1;
    }
    memcpy(host, spec, hl);
    host[hl] = '\0';
    memset(&hints, 0, sizeof hints);
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    if ((rc = getaddrinfo(host, colon + 1, &hints, &res)) != 0) {
        fprintf(stderr, "mbc-send: --udp %s: %s\n", spec, gai_strerror(rc));
        return -1;
    }
    for (ai = res; ai && fd < 0; ai = ai->ai_next) {
        fd = socket(ai->ai_family, ai->ai_socktype, ai->ai_protocol);
        if (fd >= 0 && connect(fd, ai->ai_addr, ai->ai_addrlen) != 0) {
            close(fd);
            fd = -1;
        }
    }
    freeaddrinfo(res);
    if (fd < 0)
        fprintf(stderr, "mbc-send: --udp %s: cannot reach: %s\n", spec, strerror(errno));
    return fd;
}

static int write_all(FILE *f, const uint8_t *p, size_t n)
{
    return fwrite(p, 1, n, f) == n && fflush(f) == 0 ? 0 : -1;
}

int main(int argc, char **argv)
{
    const char *stream = NULL, *udp = NULL, *out = NULL, *list_path = NULL;
    double loss = 0.0, garbage = 0.0;
    long seed = 1, rate = 0;
    int quiet = 0, fd = -1, i, err = 1, first_sent = -1, last_sent = -1;
    uint8_t *data = NULL;
    size_t len = 0, pos = 0, nlist = 0;
    static tp_framer fr;
    static uint8_t pk[MBC_BS_MAX_PACKET];
    static int dropped_seq[1 << 16];
    unsigned long packets = 0, sent = 0, dropped = 0, inside = 0, junk = 0, send_errors = 0;
    long idx = 0;
    FILE *of = NULL, *lf = NULL;
    struct timespec t0;
    char list[MAX_LIST * 8 + 8] = "";
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "--udp") && v) {
            udp = argv[++i];
        } else if (!strcmp(a, "--list") && v) {
            list_path = argv[++i];
        } else if (!strcmp(a, "--out") && v) {
            out = argv[++i];
        } else if (!strcmp(a, "--loss")) {
            if (parse_pct(a, v, &loss)) return 2;
            i++;
        } else if (!strcmp(a, "--garbage")) {
            if (parse_pct(a, v, &garbage)) return 2;
            i++;
        } else if (!strcmp(a, "--seed")) {
            if (!v || host_parse_long(v, 1, 0x7FFFFFFF, &seed)) {
                fprintf(stderr, "mbc-send: --seed needs 1..2147483647\n");
                return 2;
            }
            i++;
        } else if (!strcmp(a, "--rate-fps")) {
            if (!v || host_parse_long(v, 1, 1000, &rate)) {
                fprintf(stderr, "mbc-send: --rate-fps needs 1..1000\n");
                return 2;
            }
            i++;
        } else if (!strcmp(a, "--quiet")) {
            quiet = 1;
        } else if ((a[0] != '-' || !strcmp(a, "-")) && !stream) {
            stream = a;
        } else {
            fprintf(stderr, "mbc-send: unexpected argument '%s'\n", a);
            usage(stderr);
            return 2;
        }
    }
    if (!stream || !!udp + !!out != 1) {
        usage(stderr);
        return 2;
    }
    if (udp && garbage > 0.0) {
        fprintf(stderr, "mbc-send: --garbage is for byte streams (--out); datagrams keep their boundaries\n");
        return 2;
    }
    rng_loss = (uint32_t)seed * 2654435761u + 1u;
    rng_junk = (uint32_t)seed * 2246822519u + 7u;
    signal(SIGPIPE, SIG_IGN);
    if (!(data = host_read_file(stream, &len)))
        return 1;
    if (udp && (fd = open_udp(udp)) < 0)
        goto done;
    if (out && !(of = strcmp(out, "-") ? fopen(out, "wb") : stdout)) {
        fprintf(stderr, "mbc-send: --out %s: %s\n", out, strerror(errno));
        goto done;
    }
    if (list_path && !(lf = fopen(list_path, "w"))) {
        fprintf(stderr, "mbc-send: --list %s: %s\n", list_path, strerror(errno));
        goto done;
    }
    clock_gettime(CLOCK_MONOTONIC, &t0);
    tp_framer_reset(&fr);
    for (;;) {
        uint8_t *dst;
        size_t room = tp_framer_room(&fr, &dst), n = len - pos < room ? len - pos : room;
        int plen;
        uint16_t seq;
        uint32_t tick;
        memcpy(dst, data + pos, n);
        tp_framer_commit(&fr, n);
        pos += n;
        plen = tp_framer_next(&fr, pk, sizeof pk, pos == len);
        if (plen == 0) {
            if (pos == len && tp_framer_pending(&fr) == 0)
                break;
            continue;
        }
        packets++;
        (void)mbc_bs_packet_peek(pk, (size_t)plen, &seq, &tick);
        if (rate) {
            /* each packet at its time: tick / rate seconds after the start */
            struct timespec at = t0;
            int64_t ns = (int64_t)tick * 1000000000 / rate;
            at.tv_sec += (time_t)(ns / 1000000000);
            at.tv_nsec += (long)(ns % 1000000000);
            if (at.tv_nsec >= 1000000000L)
                at.tv_sec++, at.tv_nsec -= 1000000000L;
            while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, NULL) == EINTR)
                ;
        }
        if (loss > 0.0 && chance(&rng_loss, loss)) {
            if (lf)
                fprintf(lf, "seq %u tick %u session %d bytes %d dropped\n", seq, tick, pk[1] & 1, plen);
            dropped++;
            dropped_seq[idx++ & 0xFFFF] = seq;
            if (nlist < MAX_LIST)
                snprintf(list + strlen(list), sizeof list - strlen(list), " %u", seq), nlist++;
            continue;
        }
        if (first_sent < 0)
            first_sent = (int)(idx);
        last_sent = (int)idx;
        if (lf)
            fprintf(lf, "seq %u tick %u session %d bytes %d sent\n", seq, tick, pk[1] & 1, plen);
        dropped_seq[idx++ & 0xFFFF] = -1;
        if (of && garbage > 0.0 && chance(&rng_junk, garbage)) {
            uint8_t g[16];
            unsigned k, gn = 1 + rng(&rng_junk) % 16u;
            for (k = 0; k < gn; k++)
                g[k] = (uint8_t)rng(&rng_junk);
            if (write_all(of, g, gn) != 0)
                goto write_fail;
            junk += gn;
        }
        if (of && write_all(of, pk, (size_t)plen) != 0)
            goto write_fail;
        if (fd >= 0 && send(fd, pk, (size_t)plen, 0) != plen)
            send_errors++;      /* e.g. ECONNREFUSED: nobody listening yet */
        sent++;
    }
    /* a receiver sees a drop only between two packets it got */
    for (i = first_sent; i >= 0 && i < last_sent && i < 65536; i++)
        inside += dropped_seq[i] >= 0;
    if (!quiet)
        fprintf(stderr, "mbc-send: %lu packets, %lu sent, %lu dropped (%lu between sent packets)%s%s%s, "
                        "%lu garbage bytes%s\n",
                packets, sent, dropped, inside, nlist ? "; dropped seq:" : "", list,
                dropped > nlist ? " ..." : "", junk, send_errors ? "; some datagrams were refused" : "");
    err = 0;
    goto done;
write_fail:
    fprintf(stderr, "mbc-send: --out %s: write failed: %s\n", out, strerror(errno));
done:
    if (of && of != stdout)
        fclose(of);
    if (lf)
        fclose(lf);
    if (fd >= 0)
        close(fd);
    free(data);
    return err;
}
