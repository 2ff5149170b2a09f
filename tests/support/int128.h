/* Exact 128-bit integers for test references, portable C99 (no __int128,
 * which 32-bit targets such as armhf lack). Host tests only.
 *
 * A value is two 64-bit words, two's complement: ti128 is signed, tu128 is
 * unsigned (separate types, so they cannot be mixed by accident). Every
 * operation is computed on uint64_t words only, so none depends on
 * implementation-defined signed shifts or conversions. Add, sub, neg, mul and
 * shl wrap modulo 2^128 like unsigned C arithmetic; the tests keep every true
 * result far inside the range, so the results are exact. Division truncates
 * towards zero and the remainder takes the sign of the dividend, as C's / and
 * %; the divisor must be non-zero. Shift counts are 0..127. */
#ifndef MBC_TEST_INT128_H
#define MBC_TEST_INT128_H

#include <stdint.h>

typedef struct { uint64_t lo, hi; } ti128;
typedef struct { uint64_t lo, hi; } tu128;

/* ---- Signed ------------------------------------------------------------ */
ti128 ti128_from_i64(int64_t v);
ti128 ti128_pow2(unsigned n);                  /* 2^n, n = 0..126 */
ti128 ti128_add(ti128 a, ti128 b);
ti128 ti128_sub(ti128 a, ti128 b);
ti128 ti128_neg(ti128 a);
ti128 ti128_abs(ti128 a);
ti128 ti128_mul(ti128 a, ti128 b);             /* low 128 bits of the product */
ti128 ti128_mul_i64(int64_t a, int64_t b);     /* exact 64 x 64 -> 128 */
ti128 ti128_shl(ti128 a, unsigned n);
ti128 ti128_sar(ti128 a, unsigned n);          /* floor(a / 2^n) */
ti128 ti128_div(ti128 a, ti128 b);             /* truncating, like C */
ti128 ti128_rem(ti128 a, ti128 b);             /* a - ti128_div(a, b) * b */
void ti128_divmod(ti128 a, ti128 b, ti128 *q, ti128 *r);
int ti128_cmp(ti128 a, ti128 b);               /* -1, 0 or 1 */
int ti128_cmp_i64(ti128 a, int64_t b);
int ti128_is_neg(ti128 a);
int ti128_is_zero(ti128 a);
int ti128_fits_i64(ti128 a);
int64_t ti128_to_i64(ti128 a);                 /* the low 64 bits, modulo 2^64 */
double ti128_to_double(ti128 a);               /* rounded to nearest, ties even */

/* ---- Unsigned ---------------------------------------------------------- */
tu128 tu128_from_u64(uint64_t v);
tu128 tu128_add(tu128 a, tu128 b);
tu128 tu128_sub(tu128 a, tu128 b);
tu128 tu128_mul(tu128 a, tu128 b);             /* low 128 bits of the product */
tu128 tu128_mul_u64(uint64_t a, uint64_t b);   /* exact 64 x 64 -> 128 */
tu128 tu128_shl(tu128 a, unsigned n);
tu128 tu128_shr(tu128 a, unsigned n);
void tu128_divmod(tu128 a, tu128 b, tu128 *q, tu128 *r);
int tu128_cmp(tu128 a, tu128 b);               /* -1, 0 or 1 */
int tu128_cmp_u64(tu128 a, uint64_t b);
double tu128_to_double(tu128 a);               /* rounded to nearest, ties even */

#endif
