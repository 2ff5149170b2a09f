/* Helpers of the bitstream tests (host only: heap and stdio): models,
 * capturing a writer's packets, recording a parser's items, crafting
 * packets by hand through the shared segment syntax. */
#ifndef MBC_BS_TESTLIB_H
#define MBC_BS_TESTLIB_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mbc/bitstream.h"
#include "mbc/encoder/writer.h"
#include "mbc/error.h"
#include "mbc/model.h"
#include "bs_quant.h"
#include "bs_syntax.h"
#include "packet.h"
#include "rangeenc.h"
#include "support/testutil.h"

typedef struct tmodel {
    uint8_t *data;
    size_t len;
    mbc_model m;
} tmodel;

/* 0 and a loaded model, or -1 when the file is absent. */
static inline int tmodel_load(tmodel *t, const char *file)
{
    char path[512];
    memset(t, 0, sizeof(*t));
    t->data = tu_read_file(tu_model_path(file, path, sizeof path), &t->len);
    if (!t->data)
        return -1;
    if (mbc_model_load(&t->m, t->data, t->len, 0) != MBC_OK) {
        free(t->data);
        t->data = NULL;
        return -1;
    }
    return 0;
}

static inline void tmodel_free(tmodel *t)
{
    free(t->data);
    t->data = NULL;
}

/* ---- a captured stream of packets ---------------------------------------- */
#define TS_MAX_PACKETS 8192
typedef struct tstream {
    uint8_t *buf;
    size_t len, cap;
    size_t off[TS_MAX_PACKETS], plen[TS_MAX_PACKETS];
    int n;
} tstream;

static inline void ts_out(void *user, const uint8_t *pkt, size_t len)
{
    tstream *s = user;
    if (s->len + len > s->cap) {
        s->cap = (s->len + len) * 2 + 4096;
        s->buf = realloc(s->buf, s->cap);
    }
    if (!s->buf || s->n >= TS_MAX_PACKETS)
        abort();
    memcpy(s->buf + s->len, pkt, len);
    s->off[s->n] = s->len;
    s->plen[s->n] = len;
    s->n++;
    s->len += len;
}

static inline tstream *ts_new(void)
{
    return calloc(1, sizeof(tstream));
}

static inline void ts_free(tstream *s)
{
    if (s)
        free(s->buf);
    free(s);
}

/* ---- recorded items ------------------------------------------------------- */
typedef struct trec {
    mbc_bs_item *it;
    int n, cap;
} trec;

static inline void trec_emit(void *user, const mbc_bs_item *item)
{
    trec *r = user;
    if (r->n == r->cap) {
        r->cap = r->cap ? 2 * r->cap : 256;
        r->it = realloc(r->it, (size_t)r->cap * sizeof(*r->it));
        if (!r->it)
            abort();
    }
    r->it[r->n++] = *item;
}

static inline void trec_clear(trec *r)
{
    free(r->it);
    memset(r, 0, sizeof(*r));
}

static inline int trec_count(const trec *r, int kind)
{
    int i, c = 0;
    for (i = 0; i < r->n; i++)
        c += r->it[i].kind == kind;
    return c;
}

/* A parser for model m in a heap block. */
static inline mbc_bs_parser *tparser_new(const mbc_model *m)
{
    mbc_bs_parser *p = malloc(mbc_bs_parser_size());
    if (!p || mbc_bs_parser_init(p, mbc_bs_parser_size(), m) != MBC_OK)
        abort();
    return p;
}

/* Parse packet i of s from an exact-size heap copy. */
static inline int tparse(mbc_bs_parser *p, const tstream *s, int i, const mbc_bs_sink *sink)
{
    uint8_t *c = malloc(s->plen[i]);
    int rc;
    if (!c)
        abort();
    memcpy(c, s->buf + s->off[i], s->plen[i]);
    rc = mbc_bs_parse_packet(p, c, s->plen[i], sink);
    free(c);
    return rc;
}

/* ---- crafting packets by hand ----------------------------------------------- */
typedef struct tcraft {
    uint8_t pkt[MBC_BS_MAX_PACKET + 64];
    size_t head;
    bs_reio io;
    bs_coder coder;
    bs_limits lim;
    mbc_bs_session sess;
} tcraft;

static inline void tc_put16(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}

/* Default session of the crafted packets: 25 fps, 1 % AU step, no texture. */
static inline void tc_session_raw(const mbc_model *m, uint8_t raw[MBC_BS_SESSION_SIZE], int tex)
{
    memset(raw, 0, MBC_BS_SESSION_SIZE);
    memcpy(raw, "MBCS", 4);
    raw[5] = 25;
    tc_put16(raw + 6, 42);
    tc_put16(raw + 8, m->model_id);
    tc_put16(raw + 10, m->model_id >> 16);
    tc_put16(raw + 12, m->crc);
    tc_put16(raw + 14, m->crc >> 16);
    tc_put16(raw + 16, 176);
    tc_put16(raw + 18, 144);
    raw[20] = tex ? 0x65 : 0;   /* 64 x 32 */
    raw[21] = 16;
    raw[22] = 0x6A;
    raw[23] = 0x80;
}

static inline void tc_begin(tcraft *c, const mbc_model *m, int with_session, uint32_t tick)
{
    uint8_t raw[MBC_BS_SESSION_SIZE];
    memset(c, 0, sizeof(*c));
    tc_session_raw(m, raw, 0);
    if (bs_session_parse(raw, &c->sess) != MBC_OK)
        abort();
    c->head = MBC_BS_PACKET_HEADER;
    c->pkt[0] = 0xB1;
    c->pkt[6] = (uint8_t)tick;
    c->pkt[7] = (uint8_t)(tick >> 8);
    c->pkt[8] = (uint8_t)(tick >> 16);
    if (with_session) {
        c->pkt[1] = 1;
        memcpy(c->pkt + c->head, raw, MBC_BS_SESSION_SIZE);
        c->head += MBC_BS_SESSION_SIZE;
    }
    bs_limits_init(&c->lim, m, &c->sess);
    bs_reio_init(&c->io, c->pkt + c->head, MBC_BS_MAX_PACKET - c->head - 2);
    bs_coder_init(&c->coder, tick, &c->lim);
}

static inline void tc_type(tcraft *c, uint32_t t)
{
    bs_seg_type(&c->io.io, &c->coder, &t);
}

/* END, finish, header fields and CRC; returns the packet length. */
static inline size_t tc_end(tcraft *c, uint16_t seq)
{
    size_t n, len;
    tc_type(c, BS_SEG_END);
    n = mbc_re_finish(&c->io.re);
    if (n == (size_t)-1)
        abort();
    len = c->head + n + 2;
    tc_put16(c->pkt + 2, (uint32_t)len);
    tc_put16(c->pkt + 4, seq);
    tc_put16(c->pkt + len - 2, mbc_bs_crc16(c->pkt, len - 2));
    return len;
}

/* Re-seal a modified packet: new CRC over its first len - 2 bytes. */
static inline void tc_reseal(uint8_t *pkt, size_t len)
{
    tc_put16(pkt + len - 2, mbc_bs_crc16(pkt, len - 2));
}

#endif
