/* Binary-angle sin, cos and atan2 (include/mbc/fixed.h, docs/fixed-point.md).
 * Integer only. The tables were generated with mpmath at 50 digits
 * (docs/fixed-point.md gives the script); tests/test_fixed.c checks every
 * entry against libm. */
#include "mbc/fixed.h"

/* sin(i * pi / 128) in Q32, i = 0..64 (a quarter wave, nodes every 256
 * angle units): the nearest Q32 value s whose Q30 rounding (s + 2) >> 2 is
 * the correctly rounded Q30 sine (at most one Q32 unit from the value), so
 * nodes come out exact; entry 64 is 2^32 - 1 (cos 0 for the corrections;
 * the node itself returns 2^30). mpmath, docs/fixed-point.md. */
static const uint32_t sin_q32n[65] = {
    0u, 105403773u, 210744057u, 315957395u, 420980412u, 525749847u,
    630202589u, 734275721u, 837906553u, 941032661u, 1043591926u, 1145522571u,
    1246763195u, 1347252816u, 1446930903u, 1545737412u, 1643612827u, 1740498191u,
    1836335144u, 1931065957u, 2024633568u, 2116981616u, 2208054473u, 2297797281u,
    2386155981u, 2473077351u, 2558509031u, 2642399561u, 2724698408u, 2805355999u,
    2884323748u, 2961554089u, 3037000500u, 3110617535u, 3182360851u, 3252187232u,
    3320054617u, 3385922125u, 3449750080u, 3511500034u, 3571134792u, 3628618433u,
    3683916329u, 3736995171u, 3787822988u, 3836369161u, 3882604449u, 3926501002u,
    3968032377u, 4007173558u, 4043900968u, 4078192482u, 4110027446u, 4139386683u,
    4166252509u, 4190608739u, 4212440704u, 4231735252u, 4248480760u, 4262667143u,
    4274285855u, 4283329896u, 4289793820u, 4293673732u, 4294967295u
};

/* Cubic Hermite nodes of atan on [0, 1] in 2^32-per-turn units, i = 0..16:
 * atan(i / 16) * 2^32 / (2 pi) and its slope times the node spacing,
 * (1 / (1 + (i / 16)^2)) / 16 * 2^32 / (2 pi), rounded (mpmath,
 * docs/fixed-point.md). Interpolation error below 0.002 output unit. */
static const uint32_t atan_p_q32[17] = {
    0u, 42667331u, 85004756u, 126697423u, 167458907u, 207041579u, 245243172u, 281909457u,
    316933406u, 350251643u, 381839095u, 411702716u, 439875013u, 466407904u, 491367227u,
    514828063u, 536870912u
};
static const int32_t atan_hm_q32[17] = {
    42722830, 42556593, 42065555, 41271866, 40209722, 38921866, 37455632, 35859162, 34178264,
    32454138, 30722035, 29010728, 27342611, 25734222, 24197001, 22738138, 21361415
};

/* The remaining angle b = f * beta, f = 0..255, beta = 2 pi / 65536 rad, as
 * integer polynomials in f (mpmath, rounded):
 *   beta * 2^56, beta^3 / 6 * 2^80, beta^5 / 120 * 2^96 (sin b, to Q36),
 *   beta^2 / 2 * 2^72, beta^4 / 24 * 2^88 (1 - cos b, to Q40).
 * Each product with f^k stays below 2^63. */
#define BETA_Q56 UINT64_C(6908435304715)
#define BETA3_6_Q80 UINT64_C(177561259083)
#define BETA5_120_Q96 UINT64_C(5348082)
#define BETA2_2_Q72 UINT64_C(21703489601094)
#define BETA4_24_Q88 UINT64_C(1089502240)

/* sin(r * 2 pi / 65536) * 2^30 for r = 0..16384 (first quadrant, >= 0):
 * sin(x + b) = sin x + (cos x sin b - sin x (1 - cos b)), x a table node,
 * b < 0.0245 rad. sin b = b - b^3/6 + b^5/120 (next term < 2^-49),
 * 1 - cos b = b^2/2 - b^4/24 (next < 2^-41 of a sine 2^-30 apart), the
 * correction in Q68 (c sin b < 2^62.7), the sum in Q35, one rounding to Q30:
 * error <= 0.23 (node) + 0.04 (polynomials) + 0.5 (rounding) LSB. */
#if defined(__GNUC__)
__attribute__((noinline)) /* inlined into sin_mag_q30, -Os spills more: +56 bytes */
#endif
static uint32_t sin_quadrant_q30(uint32_t r)
{
    uint32_t i = r >> 8, f = r & 255u;
    int64_t s = sin_q32n[i], c, corr;
    uint64_t f2, sinb, omc;

    if (f == 0)
        return r == 16384u ? (uint32_t)1 << 30 : (uint32_t)((s + 2) >> 2);
    c = sin_q32n[64 - i];
    f2 = (uint64_t)f * f;
    sinb = ((f * BETA_Q56 + ((uint64_t)1 << 19)) >> 20) -
           ((f2 * f * BETA3_6_Q80 + ((uint64_t)1 << 43)) >> 44) +
           ((f2 * f2 * f * BETA5_120_Q96 + ((uint64_t)1 << 59)) >> 60);
    omc = ((f2 * BETA2_2_Q72 + ((uint64_t)1 << 31)) >> 32) -
          ((f2 * f2 * BETA4_24_Q88 + ((uint64_t)1 << 47)) >> 48);
    corr = c * (int64_t)sinb - ((s * (int64_t)omc + 8) >> 4);
    return (uint32_t)((s * 8 + mbc_shr_round64(corr, 33) + 16) >> 5);
}

/* |sin(a)| in Q30 and its sign, from quarter-wave symmetry. */
static uint32_t sin_mag_q30(uint32_t a, int *neg)
{
    uint32_t r = a & 0x3FFFu;

    a &= 0xFFFFu;
    *neg = (a & 0x8000u) != 0;
    if (a & 0x4000u) r = 0x4000u - r;
    return sin_quadrant_q30(r);
}

mbc_q30_t mbc_sin_q30(mbc_angle_t a)
{
    int neg;
    mbc_q30_t m = (mbc_q30_t)sin_mag_q30((uint32_t)a, &neg);
    return neg ? -m : m;
}

mbc_q30_t mbc_cos_q30(mbc_angle_t a)
{
    return mbc_sin_q30((mbc_angle_t)(((uint32_t)a + 0x4000u) & 0xFFFFu));
}

mbc_q14_t mbc_sin(mbc_angle_t a)
{
    int neg;
    mbc_q14_t m = (mbc_q14_t)((sin_mag_q30((uint32_t)a, &neg) + 0x8000u) >> 16);
    return neg ? -m : m;
}

mbc_q14_t mbc_cos(mbc_angle_t a)
{
    return mbc_sin((mbc_angle_t)(((uint32_t)a + 0x4000u) & 0xFFFFu));
}

mbc_angle_t mbc_atan2(int32_t y, int32_t x)
{
    uint32_t ax = mbc_uabs32(x), ay = mbc_uabs32(y);
    uint32_t lo = ay, hi = ax, t, i, fr, phi, u;
    int swap = ay > ax;
    mbc_angle_t r;

    if (swap) {
        lo = ax;
        hi = ay;
    }
    if (hi == 0) return 0;
    /* t = lo / hi in [0, 1], Q24 (truncated: < 0.0007 unit of angle) */
    t = (uint32_t)(((uint64_t)lo << 24) / hi);
    i = t >> 20;
    fr = t & 0xFFFFFu;
    phi = atan_p_q32[i];
    if (fr != 0) {
        /* then i < 16: H(s) = p0 + s (m0 + s (a2 + s a3)), s = fr / 2^20,
         * a2 = 3 (p1 - p0) - 2 m0 - m1, a3 = 2 (p0 - p1) + m0 + m1 */
        const int64_t dp = (int64_t)atan_p_q32[i + 1] - atan_p_q32[i];
        const int64_t m0 = atan_hm_q32[i], m1 = atan_hm_q32[i + 1];
        const int64_t a2 = 3 * dp - 2 * m0 - m1, a3 = m0 + m1 - 2 * dp, f = fr;
        phi += (uint32_t)((f * (m0 + ((f * (a2 + ((f * a3) >> 20))) >> 20))) >> 20);
    }
    /* Round to units in the first octant, then fold exactly, so that the
     * symmetries of fixed.h hold bit for bit. */
    u = (phi + 0x8000u) >> 16; /* 0..8192 */
    if (swap) u = 0x4000u - u;
    if (x < 0) u = 0x8000u - u;
    r = (mbc_angle_t)u;
    if (y < 0) r = -r;
    return mbc_angle_wrap(r);
}
