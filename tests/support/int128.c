/* Exact 128-bit integers for test references (see int128.h). Everything is
 * computed on uint64_t words, whose arithmetic C99 defines exactly (modulo
 * 2^64) on every target; signed values are only ever converted to or from
 * uint64_t in the well-defined direction or by explicit formulas. */
#include "support/int128.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define TOP64 (UINT64_C(1) << 63)
#define LO32 UINT64_C(0xFFFFFFFF)

static tu128 u_make(uint64_t hi, uint64_t lo)
{
    tu128 r;
    r.lo = lo;
    r.hi = hi;
    return r;
}
static ti128 s_make(uint64_t hi, uint64_t lo)
{
    ti128 r;
    r.lo = lo;
    r.hi = hi;
    return r;
}
static tu128 s_bits(ti128 a) { return u_make(a.hi, a.lo); }
static ti128 u_bits(tu128 a) { return s_make(a.hi, a.lo); }

/* Number of significant bits (0 for 0). */
static unsigned u_bitlen(tu128 a)
{
    uint64_t w = a.hi ? a.hi : a.lo;
    unsigned n = a.hi ? 64u : 0u;
    while (w) {
        n++;
        w >>= 1;
    }
    return n;
}

/* ---- Unsigned ---------------------------------------------------------- */
tu128 tu128_from_u64(uint64_t v) { return u_make(0, v); }

tu128 tu128_add(tu128 a, tu128 b)
{
    uint64_t lo = a.lo + b.lo;
    return u_make(a.hi + b.hi + (lo < a.lo), lo);
}

tu128 tu128_sub(tu128 a, tu128 b)
{
    return u_make(a.hi - b.hi - (a.lo < b.lo), a.lo - b.lo);
}

tu128 tu128_mul_u64(uint64_t a, uint64_t b)
{
    uint64_t a0 = a & LO32, a1 = a >> 32, b0 = b & LO32, b1 = b >> 32;
    uint64_t p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
    uint64_t mid = (p00 >> 32) + (p01 & LO32) + (p10 & LO32); /* < 3 * 2^32 */
    return u_make(p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32), (mid << 32) | (p00 & LO32));
}

tu128 tu128_mul(tu128 a, tu128 b)
{
    tu128 r = tu128_mul_u64(a.lo, b.lo);
    r.hi += a.lo * b.hi + a.hi * b.lo;
    return r;
}

tu128 tu128_shl(tu128 a, unsigned n)
{
    if (n == 0) return a;
    if (n >= 128) return u_make(0, 0);
    if (n >= 64) return u_make(a.lo << (n - 64), 0);
    return u_make((a.hi << n) | (a.lo >> (64 - n)), a.lo << n);
}

tu128 tu128_shr(tu128 a, unsigned n)
{
    if (n == 0) return a;
    if (n >= 128) return u_make(0, 0);
    if (n >= 64) return u_make(0, a.hi >> (n - 64));
    return u_make(a.hi >> n, (a.lo >> n) | (a.hi << (64 - n)));
}

int tu128_cmp(tu128 a, tu128 b)
{
    if (a.hi != b.hi) return a.hi < b.hi ? -1 : 1;
    if (a.lo != b.lo) return a.lo < b.lo ? -1 : 1;
    return 0;
}

int tu128_cmp_u64(tu128 a, uint64_t b) { return tu128_cmp(a, tu128_from_u64(b)); }

void tu128_divmod(tu128 a, tu128 b, tu128 *q, tu128 *r)
{
    tu128 quo = u_make(0, 0), rem = a;
    if (b.hi == 0 && b.lo == 0) {
        fprintf(stderr, "tu128_divmod: division by zero\n");
        abort();
    }
    if (a.hi == 0 && b.hi == 0) { /* the common case: one native division */
        quo.lo = a.lo / b.lo;
        rem.lo = a.lo % b.lo;
    } else if (tu128_cmp(a, b) >= 0) { /* restoring long division, one bit a step */
        int shift = (int)u_bitlen(a) - (int)u_bitlen(b);
        tu128 d = tu128_shl(b, (unsigned)shift);
        for (; shift >= 0; shift--) {
            quo = tu128_shl(quo, 1);
            if (tu128_cmp(rem, d) >= 0) {
                rem = tu128_sub(rem, d);
                quo.lo |= 1u;
            }
            d = tu128_shr(d, 1);
        }
    }
    if (q) *q = quo;
    if (r) *r = rem;
}

double tu128_to_double(tu128 a)
{
    unsigned len = u_bitlen(a), drop;
    uint64_t top, sticky;
    if (len <= 64) return (double)a.lo; /* one correctly rounded conversion */
    /* Keep the top 64 bits and OR a sticky bit for the dropped ones into bit
     * 0: the conversion rounds at bit 11 of those 64, so the sticky bit only
     * tells "above half" from "exactly half", and rounding happens once. */
    drop = len - 64;
    top = tu128_shr(a, drop).lo;
    sticky = tu128_cmp(tu128_shl(tu128_shr(a, drop), drop), a) != 0;
    return ldexp((double)(top | sticky), (int)drop);
}

/* ---- Signed ------------------------------------------------------------ */
ti128 ti128_from_i64(int64_t v)
{
    return s_make(v < 0 ? UINT64_MAX : 0, (uint64_t)v); /* conversion modulo 2^64: defined */
}

ti128 ti128_pow2(unsigned n) { return ti128_shl(ti128_from_i64(1), n); }

ti128 ti128_add(ti128 a, ti128 b) { return u_bits(tu128_add(s_bits(a), s_bits(b))); }
ti128 ti128_sub(ti128 a, ti128 b) { return u_bits(tu128_sub(s_bits(a), s_bits(b))); }
ti128 ti128_neg(ti128 a) { return u_bits(tu128_sub(u_make(0, 0), s_bits(a))); }
int ti128_is_neg(ti128 a) { return (a.hi & TOP64) != 0; }
int ti128_is_zero(ti128 a) { return a.hi == 0 && a.lo == 0; }
ti128 ti128_abs(ti128 a) { return ti128_is_neg(a) ? ti128_neg(a) : a; }

/* Two's complement: the low 128 bits of a signed product are those of the
 * unsigned product of the same bit patterns. */
ti128 ti128_mul(ti128 a, ti128 b) { return u_bits(tu128_mul(s_bits(a), s_bits(b))); }

ti128 ti128_mul_i64(int64_t a, int64_t b)
{
    uint64_t ua = a < 0 ? 0u - (uint64_t)a : (uint64_t)a; /* |INT64_MIN| = 2^63 fits */
    uint64_t ub = b < 0 ? 0u - (uint64_t)b : (uint64_t)b;
    ti128 m = u_bits(tu128_mul_u64(ua, ub));
    return (a < 0) != (b < 0) ? ti128_neg(m) : m;
}

ti128 ti128_shl(ti128 a, unsigned n) { return u_bits(tu128_shl(s_bits(a), n)); }

/* floor(a / 2^n): for a < 0, ~a = -a - 1 >= 0 and ~(~a >> n) = floor(a / 2^n). */
ti128 ti128_sar(ti128 a, unsigned n)
{
    if (!ti128_is_neg(a)) return u_bits(tu128_shr(s_bits(a), n));
    return u_bits(tu128_sub(u_make(UINT64_MAX, UINT64_MAX),
                            tu128_shr(tu128_sub(u_make(UINT64_MAX, UINT64_MAX), s_bits(a)), n)));
}

void ti128_divmod(ti128 a, ti128 b, ti128 *q, ti128 *r)
{
    tu128 uq, ur;
    ti128 sq, sr;
    tu128_divmod(s_bits(ti128_abs(a)), s_bits(ti128_abs(b)), &uq, &ur);
    sq = u_bits(uq);
    sr = u_bits(ur);
    if (ti128_is_neg(a) != ti128_is_neg(b)) sq = ti128_neg(sq);
    if (ti128_is_neg(a)) sr = ti128_neg(sr);
    if (q) *q = sq;
    if (r) *r = sr;
}

ti128 ti128_div(ti128 a, ti128 b)
{
    ti128 q;
    ti128_divmod(a, b, &q, NULL);
    return q;
}

ti128 ti128_rem(ti128 a, ti128 b)
{
    ti128 r;
    ti128_divmod(a, b, NULL, &r);
    return r;
}

int ti128_cmp(ti128 a, ti128 b)
{
    /* Flipping the sign bit maps signed order onto unsigned order. */
    return tu128_cmp(u_make(a.hi ^ TOP64, a.lo), u_make(b.hi ^ TOP64, b.lo));
}

int ti128_cmp_i64(ti128 a, int64_t b) { return ti128_cmp(a, ti128_from_i64(b)); }

int ti128_fits_i64(ti128 a) { return a.hi == ((a.lo & TOP64) ? UINT64_MAX : 0); }

int64_t ti128_to_i64(ti128 a)
{
    /* The low word read as two's complement, without an implementation-
     * defined conversion of an out-of-range uint64_t. */
    if (a.lo < TOP64) return (int64_t)a.lo;
    return -(int64_t)(UINT64_MAX - a.lo) - 1;
}

double ti128_to_double(ti128 a)
{
    /* Round to nearest, ties even, is symmetric: round |a| and restore the sign. */
    if (ti128_fits_i64(a)) return (double)ti128_to_i64(a);
    return ti128_is_neg(a) ? -tu128_to_double(s_bits(ti128_neg(a))) : tu128_to_double(s_bits(a));
}
