/* Little-endian reads of unaligned bytes: portable, alignment-free, no
 * strict-aliasing games; compilers turn them into single loads. */
#ifndef MBC_BYTES_H
#define MBC_BYTES_H

#include <stdint.h>

/* gcc -Os rates the byte-wise reads below dearer than a call, and called
 * what is one load instruction */
#if defined(__GNUC__)
#define MBC_BYTES_INLINE static inline __attribute__((always_inline))
#else
#define MBC_BYTES_INLINE static inline
#endif

/* Four characters as the little-endian word mbc_rd_u32 reads (file tags). */
#define MBC_TAG(a, b, c, d) ((uint32_t)(a) | (uint32_t)(b) << 8 | (uint32_t)(c) << 16 | (uint32_t)(d) << 24)

MBC_BYTES_INLINE uint16_t mbc_rd_u16(const uint8_t *p)
{
    return (uint16_t)(p[0] | (p[1] << 8));
}

MBC_BYTES_INLINE int16_t mbc_rd_i16(const uint8_t *p)
{
    uint16_t u = mbc_rd_u16(p);
    return (int16_t)(u >= 0x8000u ? (int32_t)u - 65536 : (int32_t)u);
}

MBC_BYTES_INLINE uint32_t mbc_rd_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

MBC_BYTES_INLINE int32_t mbc_rd_i32(const uint8_t *p)
{
    uint32_t u = mbc_rd_u32(p);
    return u >= 0x80000000u ? (int32_t)(u - 0x80000000u) - (int32_t)0x7fffffff - 1 : (int32_t)u;
}

#endif
