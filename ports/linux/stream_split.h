/* Streams of packets back to back (.mbc / .mbs files, pipes, sockets read
 * whole): where the packets are. One rule for every host tool: a candidate
 * whose framing and CRC check out is a packet, otherwise one byte is
 * skipped (docs/bitstream.md §2). Host only. */
#ifndef MBC_PORTS_STREAM_SPLIT_H
#define MBC_PORTS_STREAM_SPLIT_H

#include <stddef.h>
#include <stdint.h>

typedef struct mbc_stream_packet {
    size_t off, len;
    uint32_t tick;               /* packet time (session ticks) */
} mbc_stream_packet;

/* The packet that starts at s[off] of s[0..n): its length (> 0) and *tick
 * when its framing and CRC check out, else 0. */
size_t mbc_stream_packet_at(const uint8_t *s, size_t n, size_t off, uint32_t *tick);

/* Every packet of s[0..n) in order, at most cap of them; bytes that start no
 * packet are skipped one by one (*skipped counts them; it may be NULL).
 * Returns the count. */
size_t mbc_stream_split(const uint8_t *s, size_t n, mbc_stream_packet *out, size_t cap, size_t *skipped);

#endif
