/* One fuzz input through the receiver's parser; shared by the libFuzzer
 * target (fuzz_packet.c) and the crashers replay in test_bitstream.c.
 * Host only.
 *
 * Input: one mode byte, then a byte stream of packets.
 *   mode bit 0: repair each packet's first byte, length field and CRC, so
 *               that mutations reach the payload decoder (without it
 *               nearly every mutation dies at the CRC check)
 *   mode bit 1: start with a valid session packet for the model (so that
 *               packets without a session header are not all MBC_ESTATE)
 *   mode bit 2: that session has a 256 x 128 texture (else none)
 *   mode bit 3: build the model update from the shape arrays at the end
 * Every packet is copied into a heap buffer of exactly its length, so an
 * overread is seen by ASan / valgrind. */
#ifndef MBC_FUZZ_HARNESS_H
#define MBC_FUZZ_HARNESS_H

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "mbc/bitstream.h"
#include "mbc/error.h"
#include "mbc/model.h"

#define FUZZ_MAX_PACKETS 64

static volatile uint32_t fuzz_sink_sum;

static void fuzz_emit(void *user, const mbc_bs_item *it)
{
    const uint8_t *p = (const uint8_t *)it;
    size_t i;
    uint32_t s = 0;
    (void)user;
    /* touch every byte of the item (uninitialised bytes show in valgrind) */
    for (i = 0; i < sizeof(*it); i++)
        s += p[i];
    fuzz_sink_sum += s + (uint32_t)it->kind;
}

static void fuzz_put16(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}

static void fuzz_session_packet(const mbc_model *m, int tex, uint8_t pkt[MBC_BS_MIN_PACKET + MBC_BS_SESSION_SIZE])
{
    uint8_t *s = pkt + MBC_BS_PACKET_HEADER;
    size_t len = MBC_BS_MIN_PACKET + MBC_BS_SESSION_SIZE;
    memset(pkt, 0, len);
    pkt[0] = 0xB1;
    pkt[1] = 1;
    fuzz_put16(pkt + 2, (uint32_t)len);
    memcpy(s, "MBCS", 4);
    s[5] = 25;
    fuzz_put16(s + 6, 7);
    fuzz_put16(s + 8, m->model_id);
    fuzz_put16(s + 10, m->model_id >> 16);
    fuzz_put16(s + 12, m->crc);
    fuzz_put16(s + 14, m->crc >> 16);
    fuzz_put16(s + 16, 176);
    fuzz_put16(s + 18, 144);
    s[20] = tex ? 0x87 : 0;
    s[21] = 16;
    s[22] = 0x6A;
    s[23] = 0x80;
    fuzz_put16(pkt + len - 2, mbc_bs_crc16(pkt, len - 2));
}

/* Returns the number of packets accepted. */
static int fuzz_one(const mbc_model *m, const uint8_t *data, size_t size)
{
    static uint16_t texture[256 * 128];
    mbc_bs_parser *p;
    mbc_bs_sink sink;
    int16_t *ctrl;
    mbc_q16_t *out;
    uint8_t *mask, *shift;
    size_t pos = 1, n;
    unsigned mode;
    int accepted = 0, count = 0;
    if (size < 1)
        return 0;
    mode = data[0];
    p = malloc(mbc_bs_parser_size());
    ctrl = calloc(3u * m->vertex_count, sizeof(*ctrl));
    out = calloc(3u * m->vertex_count, sizeof(*out));
    mask = calloc((m->vertex_count + 7u) / 8u, 1);
    shift = calloc((m->vertex_count + 1u) / 2u, 1);
    if (!p || !ctrl || !out || !mask || !shift || mbc_bs_parser_init(p, mbc_bs_parser_size(), m) != MBC_OK)
        goto done;
    memset(&sink, 0, sizeof(sink));
    sink.emit = fuzz_emit;
    sink.texture = texture;
    sink.tex_width = 256;
    sink.tex_height = 128;
    sink.shape_ctrl_q = ctrl;
    sink.shape_shift = shift;
    sink.shape_mask = mask;
    if (mode & 2) {
        uint8_t sp[MBC_BS_MIN_PACKET + MBC_BS_SESSION_SIZE];
        fuzz_session_packet(m, (mode & 4) != 0, sp);
        accepted += mbc_bs_parse_packet(p, sp, sizeof sp, &sink) == MBC_OK;
    }
    while (pos < size && count++ < FUZZ_MAX_PACKETS) {
        size_t rem = size - pos;
        uint8_t *pkt;
        if (mode & 1) {
            n = rem;
            if (rem >= 4) {
                n = (size_t)data[pos + 2] | ((size_t)data[pos + 3] << 8);
                n = n < MBC_BS_MIN_PACKET ? MBC_BS_MIN_PACKET : n;
                n = n > rem ? rem : n;
                n = n > MBC_BS_MAX_PACKET ? MBC_BS_MAX_PACKET : n;
            }
        } else {
            int l = mbc_bs_packet_length(data + pos, rem);
            n = l < 0 || (size_t)l > rem ? rem : (size_t)l;
        }
        pkt = malloc(n ? n : 1);
        if (!pkt)
            break;
        memcpy(pkt, data + pos, n);
        if ((mode & 1) && n >= MBC_BS_MIN_PACKET) {
            pkt[0] = 0xB1;
            pkt[1] &= 1;
            if (n < MBC_BS_MIN_PACKET + MBC_BS_SESSION_SIZE)
                pkt[1] = 0;
            fuzz_put16(pkt + 2, (uint32_t)n);
            fuzz_put16(pkt + n - 2, mbc_bs_crc16(pkt, n - 2));
        }
        accepted += mbc_bs_parse_packet(p, n ? pkt : data + pos, n, &sink) == MBC_OK;
        free(pkt);
        pos += n ? n : 1;
    }
    if (mode & 8)
        (void)mbc_bs_shape_build(m, ctrl, shift, mask, 3, out);
done:
    free(p);
    free(ctrl);
    free(out);
    free(mask);
    free(shift);
    return accepted;
}

#endif
