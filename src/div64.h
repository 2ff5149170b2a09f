/* Exact 64-bit by 32-bit division for the hot paths of the receiver.
 *
 * 32-bit ARM has no 64-bit divide instruction: `/` on uint64_t calls
 * __aeabi_uldivmod (libgcc), 60-80 instructions on a Cortex-M4, which was
 * the largest single cost of a frame there (measured with make fw-profile).
 * These helpers compute the same exact quotients with two 32-bit divisions
 * (UDIV on ARMv7-M; __aeabi_uidiv elsewhere): Hacker's Delight divlu (Knuth's
 * algorithm D on 16-bit digits). Results are identical to C's `/` by
 * construction, so the host and the firmware still decode bit-exactly; on
 * targets with a native 64-bit divider (x86-64, AArch64) they are `/`.
 * MBC_DIV64_SOFT forces the 32-bit version anywhere (tests/test_fixed.c
 * compares the two on the host). */
#ifndef MBC_DIV64_H
#define MBC_DIV64_H

#include <stdint.h>

#if defined(MBC_DIV64_SOFT) || (defined(__arm__) && !defined(__aarch64__))
#define MBC_DIV64_USE_SOFT 1
#else
#define MBC_DIV64_USE_SOFT 0
#endif

/* Leading zero bits of v > 0. */
static inline int mbc_clz32(uint32_t v)
{
#if defined(__GNUC__)
    return __builtin_clz(v);
#else
    int n = 0;
    while (!(v & 0x80000000u)) {
        v <<= 1;
        n++;
    }
    return n;
#endif
}

/* Leading zero bits of v > 0 (64 bits). */
static inline int mbc_clz64(uint64_t v)
{
    return (v >> 32) ? mbc_clz32((uint32_t)(v >> 32)) : 32 + mbc_clz32((uint32_t)v);
}

/* One 16-bit digit of the quotient of (hi 2^16 + lo) by the normalised
 * divisor vn1 2^16 + vn0 (hi below it times 2^16): Knuth D's estimate from
 * the top digits, corrected at most twice. */
#if defined(__GNUC__)
__attribute__((always_inline)) /* -Os would call it: 2-4 calls a division */
#endif
static inline uint32_t mbc_divlu_digit(uint32_t hi, uint32_t lo, uint32_t vn1, uint32_t vn0)
{
    uint32_t q = hi / vn1, rhat = hi - q * vn1;
    while (q >= 65536u || q * vn0 > (rhat << 16) + lo) {
        q--;
        rhat += vn1;
        if (rhat >= 65536u)
            break;
    }
    return q;
}

/* floor((u1 2^32 + u0) / v) for u1 < v (the quotient fits 32 bits):
 * Hacker's Delight divlu, two digits. */
static inline uint32_t mbc_divlu(uint32_t u1, uint32_t u0, uint32_t v)
{
    int s = mbc_clz32(v);
    uint32_t un32, un10, q1, q0, un21;
    v <<= s;                                  /* normalise: top bit set */
    un32 = s ? (u1 << s) | (u0 >> (32 - s)) : u1;
    un10 = u0 << s;
    q1 = mbc_divlu_digit(un32, un10 >> 16, v >> 16, v & 0xFFFFu);
    un21 = (un32 << 16) + (un10 >> 16) - q1 * v;   /* modulo 2^32: the true value fits */
    q0 = mbc_divlu_digit(un21, un10 & 0xFFFFu, v >> 16, v & 0xFFFFu);
    return (q1 << 16) + q0;
}

/* floor(n / d), d > 0: exactly n / d. The 32-bit version has one
 * out-of-line copy (fixed.c): built for size, each file would keep its own. */
uint64_t mbc_udiv64_32_soft(uint64_t n, uint32_t d);
static inline uint64_t mbc_udiv64_32(uint64_t n, uint32_t d)
{
#if MBC_DIV64_USE_SOFT
    return mbc_udiv64_32_soft(n, d);
#else
    return n / d;
#endif
}

/* n / d truncated toward zero (C's `/`), d > 0, d < 2^32 or any d with a
 * native divider. */
static inline int64_t mbc_sdiv64(int64_t n, int64_t d)
{
#if MBC_DIV64_USE_SOFT
    if (d < ((int64_t)1 << 32)) {
        uint64_t q = mbc_udiv64_32(n < 0 ? 0u - (uint64_t)n : (uint64_t)n, (uint32_t)d);
        return n < 0 ? (int64_t)(0u - q) : (int64_t)q;
    }
#endif
    return n / d;
}

#endif
