/* Byte-stream framer (transport.h): packets back to back, found by their
 * own first byte, length field and CRC-16; one byte skipped per bad
 * candidate (docs/hardware.md "Framing"). An incomplete candidate waits for
 * its bytes unless a complete good packet already follows it. */
#define _POSIX_C_SOURCE 200809L
#include "transport.h"

#include <string.h>
#include <time.h>

#include "mbc/error.h"

void tp_framer_reset(tp_framer *f)
{
    f->start = f->end = 0;
    f->skipped = 0;
}

size_t tp_framer_room(tp_framer *f, uint8_t **dst)
{
    if (f->start > 0) {
        memmove(f->buf, f->buf + f->start, f->end - f->start);
        f->end -= f->start;
        f->start = 0;
    }
    *dst = f->buf + f->end;
    return sizeof f->buf - f->end;
}

void tp_framer_commit(tp_framer *f, size_t n)
{
    f->end += n;
}

/* A complete packet that checks out somewhere after the first byte: then
 * the incomplete candidate at the start cannot be real (a real one would
 * not contain a valid packet) and need not hold the stream back. */
static int later_packet(const uint8_t *p, size_t avail)
{
    size_t k;
    for (k = 1; k + MBC_BS_MIN_PACKET <= avail; k++) {
        int len = mbc_bs_packet_length(p + k, avail - k);
        uint16_t seq;
        uint32_t tick;
        if (len > 0 && (size_t)len <= avail - k && mbc_bs_packet_peek(p + k, (size_t)len, &seq, &tick) == MBC_OK)
            return 1;
    }
    return 0;
}

int tp_framer_next(tp_framer *f, uint8_t *out, size_t cap, int flush)
{
    while (f->end > f->start) {
        const uint8_t *p = f->buf + f->start;
        size_t avail = f->end - f->start;
        int len = mbc_bs_packet_length(p, avail);
        uint16_t seq;
        uint32_t tick;
        if (len == MBC_ETRUNC || (len > 0 && (size_t)len > avail)) {
            /* a plausible start whose bytes have not all arrived: wait,
             * unless nothing more is coming or a good packet follows */
            if (!flush && !later_packet(p, avail))
                return 0;
        } else if (len > 0 && (size_t)len <= cap &&
                   mbc_bs_packet_peek(p, (size_t)len, &seq, &tick) == MBC_OK) {
            memcpy(out, p, (size_t)len);
            f->start += (size_t)len;
            return len;
        }
        f->start++;
        f->skipped++;
    }
    return 0;
}

int64_t tp_now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}
