/* Packet header peek for receivers that schedule packets by time (a file
 * player feeds each packet when the clock reaches its tick). */
#include "packet.h"
#include "mbc/error.h"

int mbc_bs_packet_peek(const uint8_t *data, size_t len, uint16_t *seq, uint32_t *tick)
{
    bs_packet p;
    int err;
    if (!seq || !tick)
        return MBC_EINVAL;
    if ((err = bs_packet_parse(data, len, &p)) != MBC_OK)
        return err;
    *seq = p.seq;
    *tick = p.tick;
    return MBC_OK;
}
