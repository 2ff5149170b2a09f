/* Finding the packets of a stream: see stream_split.h. */
#include "stream_split.h"

#include "mbc/bitstream.h"
#include "mbc/error.h"

size_t mbc_stream_packet_at(const uint8_t *s, size_t n, size_t off, uint32_t *tick)
{
    int len;
    uint16_t seq;
    if (off >= n)
        return 0;
    len = mbc_bs_packet_length(s + off, n - off);
    if (len <= 0 || (size_t)len > n - off || mbc_bs_packet_peek(s + off, (size_t)len, &seq, tick) != MBC_OK)
        return 0;
    return (size_t)len;
}

size_t mbc_stream_split(const uint8_t *s, size_t n, mbc_stream_packet *out, size_t cap, size_t *skipped)
{
    size_t off = 0, k = 0, skip = 0;
    while (off < n && k < cap) {
        uint32_t tick;
        size_t len = mbc_stream_packet_at(s, n, off, &tick);
        if (len) {
            out[k].off = off;
            out[k].len = len;
            out[k].tick = tick;
            k++;
            off += len;
        } else {
            off++;
            skip++;
        }
    }
    if (skipped)
        *skipped = skip;
    return k;
}
