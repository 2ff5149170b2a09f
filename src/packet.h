/* Packet layer (docs/bitstream.md "Packets"): fixed header, optional
 * session header, range-coded payload, CRC-16. Every length is checked
 * before it is used. */
#ifndef MBC_PACKET_H
#define MBC_PACKET_H

#include <stddef.h>
#include <stdint.h>
#include "mbc/bitstream.h"

#define BS_MAGIC_NIBBLE 0xB0u
#define BS_FLAG_SESSION 0x01u

typedef struct bs_packet {
    uint8_t flags;
    uint16_t length, seq;
    uint32_t tick;
    const uint8_t *session;     /* MBC_BS_SESSION_SIZE raw bytes, or NULL */
    const uint8_t *payload;
    size_t payload_len;
} bs_packet;

/* Check framing, lengths and CRC of data[0..len) and locate its parts. */
int bs_packet_parse(const uint8_t *data, size_t len, bs_packet *p);
/* Decode and check a raw session header. */
int bs_session_parse(const uint8_t *raw, mbc_bs_session *s);

#endif
