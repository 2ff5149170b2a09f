/* Packet layer: framing, length and CRC checks, session header. */
#include "packet.h"
#include "bytes.h"
#include "mbc/error.h"

static uint32_t rd_u24(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16);
}

/* A byte at a time without a table: the bit loop's eight shifts of the
 * polynomial x^16 + x^12 + x^5 + 1 folded into three shifted XORs (a few
 * instructions a byte instead of ~35, no more code). */
uint16_t mbc_bs_crc16(const uint8_t *p, size_t n)
{
    uint32_t crc = 0xFFFFu;
    size_t i;
    for (i = 0; i < n; i++) {
        crc = ((crc >> 8) | (crc << 8)) & 0xFFFFu;
        crc ^= p[i];
        crc ^= (crc & 0xFFu) >> 4;
        crc ^= (crc << 12) & 0xFFFFu;
        crc ^= (crc & 0xFFu) << 5;
    }
    return (uint16_t)crc;
}

static int check_first_byte(const uint8_t *data, size_t len)
{
    if (!data || len < 1)
        return MBC_ETRUNC;
    if ((data[0] & 0xF0u) != BS_MAGIC_NIBBLE)
        return MBC_EMAGIC;
    if ((data[0] & 0x0Fu) != MBC_BS_VERSION_MAJOR)
        return MBC_EVERSION;
    return MBC_OK;
}

int mbc_bs_packet_length(const uint8_t *data, size_t len)
{
    int rc = check_first_byte(data, len);
    uint32_t plen;
    if (rc < 0)
        return rc;
    if (len < 4)
        return MBC_ETRUNC;
    plen = mbc_rd_u16(data + 2);
    if (plen < MBC_BS_MIN_PACKET || plen > MBC_BS_MAX_PACKET)
        return MBC_EPACKET;
    return (int)plen;
}

int bs_packet_parse(const uint8_t *data, size_t len, bs_packet *p)
{
    int rc = check_first_byte(data, len);
    size_t head = MBC_BS_PACKET_HEADER;
    if (rc < 0)
        return rc;
    if (len < MBC_BS_MIN_PACKET)
        return MBC_ETRUNC;
    p->flags = data[1];
    if (p->flags & ~BS_FLAG_SESSION)
        return MBC_EHEADER;             /* reserved flags must be 0 */
    p->length = mbc_rd_u16(data + 2);
    if (p->length < MBC_BS_MIN_PACKET || p->length > MBC_BS_MAX_PACKET)
        return MBC_EPACKET;
    if ((p->flags & BS_FLAG_SESSION) && p->length < MBC_BS_MIN_PACKET + MBC_BS_SESSION_SIZE)
        return MBC_EPACKET;
    if (len < p->length)
        return MBC_ETRUNC;
    if (len > p->length)
        return MBC_EPACKET;             /* trailing bytes: not what the sender framed */
    if (mbc_bs_crc16(data, len - 2) != mbc_rd_u16(data + len - 2))
        return MBC_ECRC;
    p->seq = mbc_rd_u16(data + 4);
    p->tick = rd_u24(data + 6);
    p->session = NULL;
    if (p->flags & BS_FLAG_SESSION) {
        p->session = data + head;
        head += MBC_BS_SESSION_SIZE;
    }
    p->payload = data + head;
    p->payload_len = len - 2 - head;
    return MBC_OK;
}

int bs_session_parse(const uint8_t *raw, mbc_bs_session *s)
{
    uint32_t tw, th;
    if (mbc_rd_u32(raw) != MBC_TAG('M', 'B', 'C', 'S'))
        return MBC_EMAGIC;
    s->version_minor = raw[4];
    s->fps = raw[5];
    s->session_id = mbc_rd_u16(raw + 6);
    s->model_id = mbc_rd_u32(raw + 8);
    s->model_crc = mbc_rd_u32(raw + 12);
    s->out_width = mbc_rd_u16(raw + 16);
    s->out_height = mbc_rd_u16(raw + 18);
    tw = raw[20] >> 4;
    th = raw[20] & 15u;
    s->au_step_q4 = raw[21];
    s->rot_shift = raw[22] >> 4;
    s->trans_shift = raw[22] & 15u;
    s->scale_shift = raw[23] >> 4;
    if (s->fps < MBC_ANIM_MIN_FPS || s->fps > MBC_ANIM_MAX_FPS || s->out_width < 1 ||
        s->out_width > 4096 || s->out_height < 1 || s->out_height > 4096 || s->au_step_q4 == 0 ||
        (raw[23] & 15u) != 0)
        return MBC_EHEADER;
    if (raw[20] == 0) {
        s->tex_width = s->tex_height = 0;
    } else {
        if (tw < 5 || tw > 9 || th < 5 || th > 8)
            return MBC_EHEADER;
        s->tex_width = (uint16_t)(1u << tw);
        s->tex_height = (uint16_t)(1u << th);
    }
    return MBC_OK;
}
