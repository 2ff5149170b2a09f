/* Fixed-point division, square roots and angle-unit conversions
 * (include/mbc/fixed.h, docs/fixed-point.md). Integer only. */
#include "mbc/fixed.h"
#include "div64.h"

/* (defined on every target: tests/test_fixed.c checks it on the host too) */
uint64_t mbc_udiv64_32_soft(uint64_t n, uint32_t d)
{
    uint32_t hi = (uint32_t)(n >> 32), qhi = hi / d;
    return ((uint64_t)qhi << 32) | mbc_divlu(hi - qhi * d, (uint32_t)n, d);
}

int32_t mbc_div_qn(int32_t a, int32_t b, unsigned n)
{
    uint32_t ua, ub;
    uint64_t q;
    int neg;

    if (b == 0) return a > 0 ? INT32_MAX : a < 0 ? INT32_MIN : 0;
    if (n > 31) n = 31;
    ua = mbc_uabs32(a);
    ub = mbc_uabs32(b);
    neg = (a < 0) != (b < 0);
    /* (ua * 2^n + floor(ub / 2)) / ub rounds half away from zero. */
    if ((ua >> (31 - n)) == 0) /* ua * 2^n < 2^31 and ub / 2 <= 2^30: fits 32 bits */
        q = ((ua << n) + (ub >> 1)) / ub;
    else
        q = (((uint64_t)ua << n) + (ub >> 1)) / ub;
    if (neg) return q >= 0x80000000u ? INT32_MIN : -(int32_t)q;
    return q > (uint64_t)INT32_MAX ? INT32_MAX : (int32_t)q;
}

/* floor(sqrt(n)): Newton's iteration from above, which decreases to the
 * floor and stops there (Heron; exact in integers), from one step past
 * 2^floor(b/2) for a b-bit n (below): two or three steps of one 32-bit
 * division, where the bit-by-bit loop took sixteen. */
uint32_t mbc_isqrt32(uint32_t n)
{
    uint32_t x, y;

    if (n < 2)
        return n;
    {
        /* the first step from a = 2^floor(b/2), rounded up: (n / a + a) / 2 >=
         * sqrt(n) (the means), within 6.1 % of it; integer Newton from any
         * start >= floor(sqrt(n)) ends there (two steps fewer than from
         * 2^ceil(b/2): M4 -3 K instructions a frame, the normals) */
        const int k = (32 - mbc_clz32(n)) >> 1;
        x = ((n >> k) + 1u + (1u << k)) >> 1;   /* <= 2^16 */
    }
    for (;;) {
        y = (x + n / x) >> 1;                 /* x + n/x < 2^17 */
        if (y >= x)
            return x;
        x = y;
    }
}

uint32_t mbc_isqrt64(uint64_t n)
{
    uint64_t res = 0, bit = (uint64_t)1 << 62;

    if (n <= UINT32_MAX) return mbc_isqrt32((uint32_t)n);
    while (bit > n) bit >>= 2;
    while (bit != 0) {
        if (n >= res + bit) {
            n -= res + bit;
            res = (res >> 1) + bit;
        } else {
            res >>= 1;
        }
        bit >>= 2;
    }
    return (uint32_t)res;
}

mbc_q16_t mbc_q16_sqrt(mbc_q16_t a)
{
    uint64_t n;
    uint32_t r;

    if (a <= 0) return 0;
    n = (uint64_t)(uint32_t)a << 16; /* sqrt(a / 2^16) * 2^16 = sqrt(a * 2^16) */
    r = mbc_isqrt64(n);
    /* round: sqrt(n) >= r + 1/2  <=>  n >= r^2 + r + 1/4  <=>  n - r^2 > r */
    if (n - (uint64_t)r * r > r) r++;
    return (mbc_q16_t)r; /* < 2^24 */
}

mbc_q16_t mbc_q16_rsqrt(mbc_q16_t a)
{
    uint64_t x, r2;
    uint32_t r;

    if (a <= 0) return INT32_MAX;
    /* result = 2^16 / sqrt(a / 2^16) = sqrt(2^48 / a);
     * floor(sqrt(floor(X))) == floor(sqrt(X)) for real X >= 0. */
    x = ((uint64_t)1 << 48) / (uint32_t)a;
    r = mbc_isqrt64(x);
    /* round up iff 2^48 / a >= (r + 1/2)^2  <=>  2^50 >= (4r^2 + 4r + 1) a
     * (no overflow: (2r + 1)^2 a <= 2^50 + 2^42). */
    r2 = 4 * (uint64_t)r * r + 4 * (uint64_t)r + 1;
    if (((uint64_t)1 << 50) >= r2 * (uint32_t)a) r++;
    return (mbc_q16_t)r; /* <= 2^24 */
}

mbc_angle_t mbc_deg_to_angle(mbc_q16_t deg)
{
    /* units = deg_q16 * 65536 / (360 * 65536) = deg_q16 / 360 */
    uint32_t u = (mbc_uabs32(deg) + 180u) / 360u;
    return deg < 0 ? -(mbc_angle_t)u : (mbc_angle_t)u;
}

/* round(2^35 / (2 pi)): |rad| * K fits in 64 bits for |rad| <= 2^31. */
#define RAD_TO_ANGLE_Q35 UINT64_C(5468522205)
/* round(2 pi * 2^32), used for |a| <= 341782637 only. */
#define ANGLE_TO_RAD_Q32 UINT64_C(26986075409)
#define ANGLE_TO_RAD_MAX 341782637u

mbc_angle_t mbc_rad_to_angle(mbc_q16_t rad)
{
    /* units = rad * 65536 / (2 pi) = rad_q16 / (2 pi) */
    uint64_t p = (uint64_t)mbc_uabs32(rad) * RAD_TO_ANGLE_Q35;
    mbc_angle_t u = (mbc_angle_t)((p + ((uint64_t)1 << 34)) >> 35);
    return rad < 0 ? -u : u;
}

mbc_q16_t mbc_angle_to_rad(mbc_angle_t a)
{
    /* rad_q16 = a * 2 pi / 65536 * 65536 = a * 2 pi */
    uint32_t n = mbc_uabs32(a);
    mbc_q16_t r;

    if (n > ANGLE_TO_RAD_MAX) return a < 0 ? INT32_MIN : INT32_MAX;
    r = (mbc_q16_t)(((uint64_t)n * ANGLE_TO_RAD_Q32 + ((uint64_t)1 << 31)) >> 32);
    return a < 0 ? -r : r;
}
