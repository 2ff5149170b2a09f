/* Fixed-point arithmetic of the receiver core (docs/fixed-point.md): named
 * Q formats, saturating helpers, division, square roots, binary-angle sin,
 * cos and atan2. Integer only (no float, no heap, no stdio); bit-exact on
 * every target with <stdint.h> (x86-64, 32-bit ARM).
 *
 * Formats (all stored in int32_t; a value v of format Qm.n means v / 2^n):
 *   mbc_q16_t    Q16.16  1.0 = 65536        general values, coordinates
 *   mbc_q14_t    Q2.14   1.0 = 16384        unit values: sin/cos, normals
 *                        (held in an int32_t, so products need no casts)
 *   mbc_q30_t    Q2.30   1.0 = 2^30         high-precision unit values
 *   mbc_angle_t  binary angle: one turn = 65536 units (1 unit = 360/65536
 *                degrees); sin/cos use the low 16 bits only, so angles wrap
 *                for free; atan2 returns [-32768, 32767] (-32768 is pi).
 *
 * Rounding: "half up" means round to nearest, ties towards +infinity (one
 * add and an arithmetic shift); "half away" means ties away from zero, used
 * where odd symmetry f(-x) == -f(x) must hold exactly.
 * Error bounds are in units of the last place (LSB) of the result format and
 * are measured by tests/test_fixed.c against exact integer references or
 * libm in double; docs/fixed-point.md has the method and the figures.
 *
 * Target assumptions, checked at compile time below: right shift of a
 * negative signed integer is arithmetic (C99 6.5.7p5 leaves it
 * implementation-defined; gcc, clang and arm-none-eabi-gcc all do it), and
 * conversion of an out-of-range uint32_t to int32_t wraps modulo 2^32.
 * Left shifts of negative values (undefined in C99) are never used: negative
 * values are scaled by multiplication. */
#ifndef MBC_FIXED_H
#define MBC_FIXED_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef int32_t mbc_q16_t;
typedef int32_t mbc_q14_t;
typedef int32_t mbc_q30_t;
typedef int32_t mbc_angle_t;

/* Compile-time checks of the target assumptions (negative array size on failure). */
typedef char mbc_fixed_check_asr32_[(((int32_t)-1 >> 1) == -1 && (INT32_MIN >> 31) == -1) ? 1 : -1];
typedef char mbc_fixed_check_asr64_[(((int64_t)-1 >> 1) == -1 && (INT64_MIN >> 63) == -1) ? 1 : -1];
typedef char mbc_fixed_check_wrap_[((int32_t)(uint32_t)0x80000000u == INT32_MIN) ? 1 : -1];

/* ---- Constants and compile-time constructors (integer only) ----------- */
#define MBC_Q16_ONE ((mbc_q16_t)65536)
#define MBC_Q16_HALF ((mbc_q16_t)32768)
#define MBC_Q16_MAX ((mbc_q16_t)INT32_MAX)
#define MBC_Q16_MIN ((mbc_q16_t)INT32_MIN)
#define MBC_Q14_ONE ((mbc_q14_t)16384)
#define MBC_Q30_ONE ((mbc_q30_t)1073741824)
#define MBC_ANGLE_TURN 65536
#define MBC_ANGLE_HALF 32768
#define MBC_ANGLE_QUARTER 16384
#define MBC_Q16_PI ((mbc_q16_t)205887)     /* pi in Q16.16, rounded */
#define MBC_Q16_TWO_PI ((mbc_q16_t)411775) /* 2 pi in Q16.16, rounded */

/* Integer n as a Qx.bits value; n * 2^bits must fit in int32_t (the
 * compiler reports an overflow in a constant expression). */
#define MBC_QN_INT(n, bits) ((int32_t)((n) * ((int32_t)1 << (bits))))
#define MBC_Q16(n) MBC_QN_INT(n, 16)
#define MBC_Q14(n) MBC_QN_INT(n, 14)
/* num/den as a Qx.bits value, rounded half away from zero; den > 0, integer
 * arguments, usable in static initialisers: MBC_Q16_FRAC(-3, 4) == -49152.
 * (No double-literal macro is offered: gcc folds (int)(0.5 * 65536.0) even
 * with -mgeneral-regs-only, but the same macro given a variable compiles
 * silently at -O2 and fails only at -O0, and on a soft-float ARM build it
 * would pull in __aeabi_d* calls: see docs/fixed-point.md.) */
#define MBC_QN_FRAC(num, den, bits) \
    ((int32_t)(((int64_t)(num) * ((int64_t)1 << (bits)) + \
                ((num) < 0 ? -((int64_t)(den) / 2) : (int64_t)(den) / 2)) / (int64_t)(den)))
#define MBC_Q16_FRAC(num, den) MBC_QN_FRAC(num, den, 16)
#define MBC_Q14_FRAC(num, den) MBC_QN_FRAC(num, den, 14)
#define MBC_Q30_FRAC(num, den) MBC_QN_FRAC(num, den, 30)
/* Binary angle of num/den degrees, rounded half away: MBC_ANGLE_DEG(-10, 1). */
#define MBC_ANGLE_DEG(num, den) ((mbc_angle_t)MBC_QN_FRAC((int64_t)(num) * 65536, (int64_t)(den) * 360, 0))

/* ---- Saturation and shifts (exact) ------------------------------------- */
/* Clamp to the int32_t / int16_t range. */
static inline int32_t mbc_sat32(int64_t v)
{
#if UINTPTR_MAX <= 0xFFFFFFFFu
    /* 32-bit cores: "fits" first, one compare of the high word with the low
     * one's sign (the two range tests were six Thumb-2 instructions) */
    const int32_t lo = (int32_t)(uint32_t)(uint64_t)v;
    return (int64_t)lo == v ? lo : v < 0 ? INT32_MIN : INT32_MAX;
#else
    return v > INT32_MAX ? INT32_MAX : v < INT32_MIN ? INT32_MIN : (int32_t)v;
#endif
}
static inline int16_t mbc_sat16(int32_t v)
{
    return (int16_t)(v > INT16_MAX ? INT16_MAX : v < INT16_MIN ? INT16_MIN : v);
}
static inline int32_t mbc_clamp32(int32_t v, int32_t lo, int32_t hi)
{
    return v < lo ? lo : v > hi ? hi : v;
}
/* v / 2^n rounded half up, for every v (no overflow); n is clamped to 31 / 63. */
static inline int32_t mbc_shr_round32(int32_t v, unsigned n)
{
    if (n == 0) return v;
    if (n > 31) n = 31;
    return (v >> n) + ((v >> (n - 1)) & 1);
}
static inline int64_t mbc_shr_round64(int64_t v, unsigned n)
{
    if (n == 0) return v;
    if (n > 63) n = 63;
    return (v >> n) + ((v >> (n - 1)) & 1);
}
/* v * 2^n saturated to int32_t (n is clamped to 32, which saturates any v != 0). */
static inline int32_t mbc_shl_sat32(int32_t v, unsigned n)
{
    if (n > 32) n = 32;
    return mbc_sat32((int64_t)v * (int64_t)((uint64_t)1 << n));
}
/* Saturating add, subtract, negate, absolute value. */
static inline int32_t mbc_add_sat32(int32_t a, int32_t b) { return mbc_sat32((int64_t)a + b); }
static inline int32_t mbc_sub_sat32(int32_t a, int32_t b) { return mbc_sat32((int64_t)a - b); }
static inline int32_t mbc_neg_sat32(int32_t a) { return a == INT32_MIN ? INT32_MAX : -a; }
static inline int32_t mbc_abs_sat32(int32_t a) { return a == INT32_MIN ? INT32_MAX : a < 0 ? -a : a; }
/* |a| as uint32_t, exact for INT32_MIN. */
static inline uint32_t mbc_uabs32(int32_t a) { return a < 0 ? 0u - (uint32_t)a : (uint32_t)a; }

/* ---- Multiplication ---------------------------------------------------- */
/* Full 64-bit product (one SMULL on Cortex-M3/M4). */
static inline int64_t mbc_mul64(int32_t a, int32_t b) { return (int64_t)a * b; }
/* a * b / 2^n, rounded half up, saturated to int32_t. Error <= 0.5 LSB
 * (exactly the correctly rounded value) unless saturated. */
static inline int32_t mbc_mul_qn(int32_t a, int32_t b, unsigned n)
{
    return mbc_sat32(mbc_shr_round64((int64_t)a * b, n));
}
static inline mbc_q16_t mbc_q16_mul(mbc_q16_t a, mbc_q16_t b) { return mbc_mul_qn(a, b, 16); }
static inline mbc_q14_t mbc_q14_mul(mbc_q14_t a, mbc_q14_t b) { return mbc_mul_qn(a, b, 14); }
static inline mbc_q30_t mbc_q30_mul(mbc_q30_t a, mbc_q30_t b) { return mbc_mul_qn(a, b, 30); }
/* Q16.16 scaled by a unit value: a * u, result Q16.16 (<= 0.5 LSB, saturating). */
static inline mbc_q16_t mbc_q16_mul_q14(mbc_q16_t a, mbc_q14_t u) { return mbc_mul_qn(a, u, 14); }
static inline mbc_q16_t mbc_q16_mul_q30(mbc_q16_t a, mbc_q30_t u) { return mbc_mul_qn(a, u, 30); }

/* ---- Conversions (half up where bits are dropped; saturating) ---------- */
static inline mbc_q16_t mbc_q16_from_int(int32_t n) { return mbc_shl_sat32(n, 16); }
static inline int32_t mbc_q16_floor(mbc_q16_t a) { return a >> 16; }
static inline int32_t mbc_q16_round(mbc_q16_t a) { return mbc_shr_round32(a, 16); }
static inline mbc_q16_t mbc_q14_to_q16(mbc_q14_t a) { return mbc_shl_sat32(a, 2); }
static inline mbc_q14_t mbc_q16_to_q14(mbc_q16_t a) { return mbc_shr_round32(a, 2); }
static inline mbc_q16_t mbc_q30_to_q16(mbc_q30_t a) { return mbc_shr_round32(a, 14); }
static inline mbc_q14_t mbc_q30_to_q14(mbc_q30_t a) { return mbc_shr_round32(a, 16); }
static inline mbc_q30_t mbc_q14_to_q30(mbc_q14_t a) { return mbc_shl_sat32(a, 16); }

/* ---- Division and roots (src/fixed.c) ---------------------------------- */
/* a * 2^n / b (n = 0..31), rounded half away from zero, saturated.
 * Error <= 0.5 LSB (correctly rounded) unless saturated. b == 0 gives
 * INT32_MAX for a > 0, INT32_MIN for a < 0 and 0 for a == 0. One 32-bit
 * UDIV when |a| < 2^(31-n), else a 64-bit division (a library call on
 * Cortex-M): keep it out of per-pixel loops. */
int32_t mbc_div_qn(int32_t a, int32_t b, unsigned n);
/* a / b in Q16.16, as mbc_div_qn(a, b, 16): <= 0.5 LSB, saturating. */
static inline mbc_q16_t mbc_q16_div(mbc_q16_t a, mbc_q16_t b) { return mbc_div_qn(a, b, 16); }
/* 1 / a in Q16.16: <= 0.5 LSB; saturates for |a| <= 2 (a == -2 gives
 * exactly INT32_MIN); 1/0 = INT32_MAX. */
static inline mbc_q16_t mbc_q16_recip(mbc_q16_t a) { return mbc_div_qn(MBC_Q16_ONE, a, 16); }
/* floor(sqrt(n)), exact. Bit-by-bit, no division, at most 16 / 32 steps. */
uint32_t mbc_isqrt32(uint32_t n);
uint32_t mbc_isqrt64(uint64_t n);
/* sqrt(a) of a Q16.16, rounded half up: <= 0.5 LSB. a <= 0 gives 0. */
mbc_q16_t mbc_q16_sqrt(mbc_q16_t a);
/* 1 / sqrt(a) of a Q16.16, rounded half up: <= 0.5 LSB. a <= 0 gives
 * INT32_MAX; the largest result is 2^24 (a = 1 LSB). One 64-bit division. */
mbc_q16_t mbc_q16_rsqrt(mbc_q16_t a);

/* ---- Angles (src/fixed.c, src/fixed_trig.c) ---------------------------- */
/* a reduced to [-32768, 32767] (same direction). */
static inline mbc_angle_t mbc_angle_wrap(mbc_angle_t a)
{
    return (mbc_angle_t)(((uint32_t)a + 0x8000u) & 0xFFFFu) - 0x8000;
}
/* Degrees (Q16.16) to a binary angle: deg * 65536 / 360 rounded half away,
 * exact (<= 0.5 unit). No wrap: +-32768 degrees gives +-5965232 units. */
mbc_angle_t mbc_deg_to_angle(mbc_q16_t deg);
/* Binary angle to degrees (Q16.16): a * 360, exact; saturates for
 * |a| > 5965232 (more than 91 turns). */
static inline mbc_q16_t mbc_angle_to_deg(mbc_angle_t a) { return mbc_sat32((int64_t)a * 360); }
/* Radians (Q16.16) to a binary angle, half away: <= 0.53 unit. No wrap. */
mbc_angle_t mbc_rad_to_angle(mbc_q16_t rad);
/* Binary angle to radians (Q16.16), half away: <= 0.51 LSB; saturates for
 * |a| > 341782637 (5215 turns). */
mbc_q16_t mbc_angle_to_rad(mbc_angle_t a);

/* sin / cos of a binary angle (low 16 bits used), from a 257-entry
 * quarter-wave table (1 KiB of flash) and the angle-addition formula with a
 * short polynomial for the remaining 6 bits; two 32x32->64 multiplies.
 * Q2.30 results: <= 1.0 LSB (2^-30), |result| <= 2^30.
 * Q2.14 results: the Q2.30 value rounded half away: <= 0.5 + 2^-16 LSB.
 * Exact identities (both formats): sin(-a) == -sin(a), sin(a + 32768) ==
 * -sin(a), sin(32768 - a) == sin(a), cos(a) == sin(a + 16384),
 * cos(-a) == cos(a); sin is non-decreasing on [-16384, 16384];
 * sin(0) = 0, sin(16384) = 1.0 exactly. */
mbc_q30_t mbc_sin_q30(mbc_angle_t a);
mbc_q30_t mbc_cos_q30(mbc_angle_t a);
mbc_q14_t mbc_sin(mbc_angle_t a);
mbc_q14_t mbc_cos(mbc_angle_t a);
/* Angle of the vector (x, y) in [-32768, 32767] (-32768 is pi), any int32_t
 * inputs on the same scale: <= 0.52 unit (0.0029 degrees) from the exact
 * angle. atan2(0, 0) = 0; atan2(0, x < 0) = -32768. Octant reduction, a
 * 257-entry atan table with linear interpolation, one 64-bit division.
 * Exact identities (mod 65536): atan2(-y, x) == -atan2(y, x),
 * atan2(y, -x) == 32768 - atan2(y, x), atan2(x, y) == 16384 - atan2(y, x);
 * atan2(mbc_sin_q30(a), mbc_cos_q30(a)) == mbc_angle_wrap(a) and
 * atan2(mbc_sin(a), mbc_cos(a)) == mbc_angle_wrap(a) for every a.
 * (y == INT32_MIN or x == INT32_MIN cannot be negated; the others hold.) */
mbc_angle_t mbc_atan2(int32_t y, int32_t x);

#ifdef __cplusplus
}
#endif
#endif
