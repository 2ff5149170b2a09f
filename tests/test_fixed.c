/* Tests of include/mbc/fixed.h against exact integer references and libm in
 * double: every documented error bound is asserted on the measured maximum
 * error, which is printed (docs/fixed-point.md quotes it). The exact
 * references use the portable 128-bit integers of tests/support/int128.h
 * (no __int128, which 32-bit targets lack), checked first by
 * test_int128_reference, so every check runs unchanged on armhf.
 * 16-bit angle inputs are swept exhaustively; 32-bit inputs densely near 0,
 * at edges and at random (fixed seed, so runs are reproducible). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <math.h>
#include <cmocka.h>

#include "mbc/fixed.h"
#include "support/int128.h"
/* the 32-bit-division version of the core's 64-bit divisions, on any host */
#define MBC_DIV64_SOFT 1
#include "div64.h"
#include "render_internal.h" /* r_rcp_q23 */

/* ---- Documented bounds (include/mbc/fixed.h), in LSB of the result ---- */
#define BOUND_MUL 0.5
#define BOUND_DIV 0.5
#define BOUND_SQRT 0.5
#define BOUND_RSQRT 0.5
#define BOUND_SIN_Q30 1.0
#define BOUND_SIN_Q14 (0.5 + 1.0 / 65536.0)
#define BOUND_ATAN2 0.52           /* angle units */
#define BOUND_DEG_TO_ANGLE 0.5
#define BOUND_RAD_TO_ANGLE 0.53
#define BOUND_ANGLE_TO_RAD 0.51
/* Derived: sin^2 + cos^2 - 1, in LSB of the format (2 (|s| + |c|) e + 2 e^2). */
#define BOUND_PYTH_Q30 2.9
#define BOUND_PYTH_Q14 1.42

#define TEST_PI 3.14159265358979323846264338327950
#define TWO_PI (2.0 * TEST_PI)

static const int32_t edges[] = {
    0, 1, -1, 2, -2, 3, -3, 255, -255, 32767, -32767, 32768, -32768, 65535, -65535,
    65536, -65536, 65537, -65537, 0x7FFFFF, -0x7FFFFF, 0x1000000, -0x1000000,
    0x3FFFFFFF, -0x3FFFFFFF, 0x40000000, -0x40000000, INT32_MAX - 1, INT32_MIN + 1,
    INT32_MAX, INT32_MIN
};
#define N_EDGES ((int)(sizeof edges / sizeof edges[0]))

/* xorshift64*: deterministic samples. */
static uint64_t rng_state = UINT64_C(0x9E3779B97F4A7C15);
static uint64_t rng64(void)
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return rng_state * UINT64_C(2685821657736338717);
}
/* Random int32 with a random magnitude (2^0 .. 2^31), so small values are sampled too. */
static int32_t rnd32(void)
{
    uint64_t r = rng64();
    int32_t v = (int32_t)(uint32_t)(r >> 32);
    return v >> (r & 31u);
}

static void report(const char *what, double measured, double bound)
{
    printf("    %-34s max error %.6f (bound %.6f)\n", what, measured, bound);
    fflush(stdout);
}

/* Exact 128-bit references: i128(v) is the int64_t v as a 128-bit value. */
static ti128 i128(int64_t v) { return ti128_from_i64(v); }
/* v as int32_t; only used where v is in range. */
static int32_t to_i32(ti128 v) { return (int32_t)ti128_to_i64(v); }

static int32_t sat_i128(ti128 v)
{
    return ti128_cmp_i64(v, INT32_MAX) > 0 ? INT32_MAX : ti128_cmp_i64(v, INT32_MIN) < 0 ? INT32_MIN : to_i32(v);
}
/* floor(v / 2^n) for any sign (independent of the shift assumption). */
static ti128 floor_div_pow2(ti128 v, unsigned n)
{
    ti128 q, rem;
    ti128_divmod(v, ti128_pow2(n), &q, &rem); /* truncating, as C's / and % */
    if (!ti128_is_zero(rem) && ti128_is_neg(v)) q = ti128_sub(q, i128(1));
    return q;
}
/* num / den rounded half away from zero, den != 0. */
static ti128 div_round_away(ti128 num, ti128 den)
{
    ti128 q = ti128_div(num, den), rem = ti128_sub(num, ti128_mul(q, den));
    ti128 arem = ti128_abs(rem), aden = ti128_abs(den);
    if (ti128_cmp(ti128_add(arem, arem), aden) >= 0)
        q = ti128_add(q, i128((ti128_is_neg(num) != ti128_is_neg(den)) ? -1 : 1));
    return q;
}
/* d wrapped into [-32768, 32768) (angle-unit differences). */
static double wrap_units(double d)
{
    d = fmod(d, 65536.0);
    if (d >= 32768.0) d -= 65536.0;
    if (d < -32768.0) d += 65536.0;
    return d;
}

/* ---- The 128-bit reference itself -------------------------------------- */
static ti128 s128(uint64_t hi, uint64_t lo)
{
    ti128 v;
    v.hi = hi;
    v.lo = lo;
    return v;
}
static tu128 u128(uint64_t hi, uint64_t lo)
{
    tu128 v;
    v.hi = hi;
    v.lo = lo;
    return v;
}
static int s_eq(ti128 a, ti128 b) { return ti128_cmp(a, b) == 0; }
static int u_eq(tu128 a, tu128 b) { return tu128_cmp(a, b) == 0; }

/* Known answers (computed with Python integers) and, on pseudo-random
 * operands, the identities of truncating division and floor shifts: so the
 * references below are themselves checked on every target. A private
 * generator keeps rng64()'s sequence, hence every later sample, unchanged. */
static void test_int128_reference(void **state)
{
    const ti128 s_min = s128(UINT64_C(1) << 63, 0), s_max = s128(~(UINT64_C(1) << 63), UINT64_MAX);
    const uint64_t m64 = UINT64_MAX;
    uint64_t g = UINT64_C(0x2545F4914F6CDD1D);
    ti128 q, r;
    tu128 uq, ur;
    int i;
    (void)state;
    /* Products. */
    assert_true(s_eq(ti128_mul_i64(INT64_MIN, INT64_MIN), s128(UINT64_C(0x4000000000000000), 0)));
    assert_true(s_eq(ti128_mul_i64(INT64_MIN, INT64_MAX), s128(UINT64_C(0xC000000000000000), UINT64_C(0x8000000000000000))));
    assert_true(s_eq(ti128_mul_i64(-3, 5), i128(-15)));
    assert_true(s_eq(ti128_mul(i128(-3), i128(-5)), i128(15)));
    assert_true(u_eq(tu128_mul_u64(m64, m64), u128(UINT64_C(0xFFFFFFFFFFFFFFFE), 1)));
    assert_true(u_eq(tu128_mul_u64(UINT64_C(0x123456789ABCDEF0), UINT64_C(0x0FEDCBA987654321)),
                     u128(UINT64_C(0x0121FA00AD77D742), UINT64_C(0x2236D88FE5618CF0))));
    assert_true(s_eq(ti128_mul(s128(0, UINT64_C(1) << 63), i128(-2)), s128(m64, 0)));
    /* Sums, shifts, comparisons, conversions. */
    assert_true(s_eq(ti128_add(i128(INT64_MAX), i128(1)), s128(0, UINT64_C(1) << 63)));
    assert_true(s_eq(ti128_sub(i128(INT64_MIN), i128(1)), s128(m64, ~(UINT64_C(1) << 63))));
    assert_true(u_eq(tu128_add(u128(0, m64), tu128_from_u64(1)), u128(1, 0)));
    assert_true(u_eq(tu128_sub(u128(1, 0), tu128_from_u64(1)), u128(0, m64)));
    assert_true(s_eq(ti128_pow2(126), s128(UINT64_C(1) << 62, 0)));
    assert_true(s_eq(ti128_shl(i128(1), 127), s_min));
    assert_true(s_eq(ti128_shl(i128(-3), 64), s128(m64 - 2, 0)));
    assert_true(u_eq(tu128_shr(u128(m64, 0), 65), u128(0, m64 >> 1)));
    assert_true(s_eq(ti128_sar(s128(UINT64_C(0xFFFFFFEFFFFFFFFF), m64), 100), i128(-2))); /* -(2^100) - 1 */
    assert_true(s_eq(ti128_sar(i128(-1), 127), i128(-1)));
    assert_true(s_eq(ti128_sar(s_min, 127), i128(-1)));
    assert_true(s_eq(ti128_sar(s_max, 126), i128(1)));
    assert_true(ti128_cmp(s_min, i128(-1)) < 0 && ti128_cmp(i128(-1), i128(0)) < 0);
    assert_true(ti128_cmp(i128(1), s_max) < 0 && ti128_cmp(s_max, s_min) > 0);
    assert_true(ti128_cmp_i64(s128(0, UINT64_C(1) << 63), INT64_MAX) > 0);
    assert_true(ti128_cmp_i64(s128(m64, 0), INT64_MIN) < 0);
    assert_true(tu128_cmp(u128(UINT64_C(1) << 63, 0), u128(~(UINT64_C(1) << 63), m64)) > 0);
    assert_true(tu128_cmp_u64(u128(1, 0), m64) > 0 && tu128_cmp_u64(u128(0, 5), 5) == 0);
    assert_true(ti128_fits_i64(i128(INT64_MIN)) && ti128_fits_i64(i128(INT64_MAX)));
    assert_true(!ti128_fits_i64(ti128_sub(i128(INT64_MIN), i128(1))));
    assert_true(!ti128_fits_i64(ti128_add(i128(INT64_MAX), i128(1))));
    assert_true(ti128_to_i64(i128(INT64_MIN)) == INT64_MIN && ti128_to_i64(i128(-1)) == -1);
    assert_true(ti128_is_neg(s_min) && !ti128_is_neg(s_max) && ti128_is_zero(i128(0)));
    assert_true(s_eq(ti128_abs(i128(-7)), i128(7)) && s_eq(ti128_neg(i128(7)), i128(-7)));
    /* Division: truncating, remainder with the dividend's sign. */
    ti128_divmod(s128(UINT64_C(0xFFFFFFEFFFFFFFFF), UINT64_C(0xFFFFFFFFFFFFCFC7)), i128(7), &q, &r);
    assert_true(s_eq(q, s128(UINT64_C(0xFFFFFFFDB6DB6DB6), UINT64_C(0xDB6DB6DB6DB6D48B))) && s_eq(r, i128(-6)));
    ti128_divmod(s_max, s128(m64 - 1, m64 - 2), &q, &r); /* (2^127 - 1) / -(2^64 + 3) */
    assert_true(s_eq(q, s128(m64, UINT64_C(0x8000000000000002))) && s_eq(r, s128(0, UINT64_C(0x8000000000000005))));
    assert_true(s_eq(ti128_div(i128(-7), i128(2)), i128(-3)) && s_eq(ti128_rem(i128(-7), i128(2)), i128(-1)));
    assert_true(s_eq(ti128_div(i128(7), i128(-2)), i128(-3)) && s_eq(ti128_rem(i128(7), i128(-2)), i128(1)));
    tu128_divmod(u128(m64, m64), u128(1, 1), &uq, &ur);
    assert_true(u_eq(uq, u128(0, m64)) && u_eq(ur, u128(0, 0)));
    tu128_divmod(u128(m64, m64), tu128_from_u64(m64), &uq, &ur);
    assert_true(u_eq(uq, u128(1, 1)) && u_eq(ur, u128(0, 0)));
    tu128_divmod(u128(m64, m64), tu128_from_u64(UINT64_C(10000000000000000000)), &uq, &ur);
    assert_true(u_eq(uq, u128(1, UINT64_C(0xD83C94FB6D2AC34A))) && u_eq(ur, u128(0, UINT64_C(0x2ED503946AEFFFFF))));
    /* To double: round to nearest, ties to even (an ULP of 2^12 at 2^64). */
    assert_true(tu128_to_double(u128(1, UINT64_C(1) << 11)) == 18446744073709551616.0);
    assert_true(tu128_to_double(u128(1, (UINT64_C(1) << 11) + 1)) == 18446744073709555712.0);
    assert_true(tu128_to_double(u128(1, UINT64_C(3) << 11)) == 18446744073709559808.0);
    assert_true(tu128_to_double(u128(m64, m64)) == ldexp(1.0, 128));
    assert_true(ti128_to_double(ti128_neg(s128(1, (UINT64_C(1) << 11) + 1))) == -18446744073709555712.0);
    assert_true(ti128_to_double(s_min) == -ldexp(1.0, 127));
    assert_true(ti128_to_double(i128(-(INT64_C(1) << 53) - 1)) == -9007199254740992.0);
    assert_true(ti128_to_double(i128(-12345)) == -12345.0);
    /* Identities on pseudo-random operands of every size. */
    for (i = 0; i < 100000; i++) {
        uint64_t w[4];
        ti128 a, b, p;
        tu128 ua, ub, up;
        int64_t x, y;
        unsigned n;
        int k;
        for (k = 0; k < 4; k++) {
            g ^= g >> 12;
            g ^= g << 25;
            g ^= g >> 27;
            w[k] = g * UINT64_C(2685821657736338717);
        }
        n = (unsigned)(w[3] & 127u);
        a = ti128_sar(s128(w[0], w[1]), (unsigned)(w[2] & 127u));
        b = ti128_sar(s128(w[2], w[3]), (unsigned)((w[0] >> 7) & 127u));
        if (!ti128_is_zero(b) && !(s_eq(a, s_min) && s_eq(b, i128(-1)))) {
            ti128_divmod(a, b, &q, &r);
            assert_true(s_eq(ti128_add(ti128_mul(q, b), r), a));
            assert_true(ti128_cmp(ti128_abs(r), ti128_abs(b)) < 0 || s_eq(b, s_min));
            assert_true(ti128_is_zero(r) || ti128_is_neg(r) == ti128_is_neg(a));
        }
        ua = tu128_shr(u128(w[1], w[0]), (unsigned)(w[3] >> 57));
        ub = tu128_shr(u128(w[3], w[2]), (unsigned)(w[1] >> 57));
        if (!u_eq(ub, u128(0, 0))) {
            tu128_divmod(ua, ub, &uq, &ur);
            assert_true(u_eq(tu128_add(tu128_mul(uq, ub), ur), ua) && tu128_cmp(ur, ub) < 0);
        }
        if (n < 127) { /* floor shift == floor division by 2^n */
            ti128_divmod(a, ti128_pow2(n), &q, &r);
            if (!ti128_is_zero(r) && ti128_is_neg(a)) q = ti128_sub(q, i128(1));
            assert_true(s_eq(ti128_sar(a, n), q));
            assert_true(s_eq(ti128_shl(a, n), ti128_mul(a, ti128_pow2(n))));
        }
        assert_true(u_eq(tu128_shl(ua, n), tu128_mul(ua, tu128_shl(tu128_from_u64(1), n))));
        x = ti128_to_i64(s128(0, w[0]));
        y = ti128_to_i64(s128(0, w[1]));
        p = ti128_mul_i64(x, y);
        assert_true(s_eq(p, ti128_mul(i128(x), i128(y))) && ti128_to_i64(p) == ti128_to_i64(s128(0, w[0] * w[1])));
        up = tu128_mul_u64(w[0], w[1]);
        assert_true(u_eq(tu128_mul(tu128_from_u64(w[0]), tu128_from_u64(w[1])), up) && up.lo == w[0] * w[1]);
        assert_true(s_eq(ti128_sub(ti128_add(a, b), b), a) && s_eq(ti128_add(a, ti128_neg(a)), i128(0)));
        assert_true(ti128_cmp(a, b) == -ti128_cmp(b, a) && (ti128_cmp(a, b) == 0) == s_eq(a, b));
    }
}

/* ---- Constants and macros ---------------------------------------------- */
static const int32_t static_consts[] = {
    MBC_Q16_FRAC(1, 3), MBC_Q16_FRAC(-1, 3), MBC_Q16_FRAC(1, 2), MBC_Q16_FRAC(-1, 2),
    MBC_Q16_FRAC(1, 131072), MBC_Q16_FRAC(-1, 131072), MBC_Q16_FRAC(1, 131073),
    MBC_Q14_FRAC(7071, 10000), MBC_Q30_FRAC(-1, 1), MBC_Q16(-3), MBC_Q14(1),
    MBC_ANGLE_DEG(90, 1), MBC_ANGLE_DEG(-10, 1), MBC_ANGLE_DEG(1, 2), MBC_ANGLE_DEG(-180, 1),
    MBC_ANGLE_DEG(360, 1)
};

static void test_constants(void **state)
{
    static const int32_t expect[] = {
        21845, -21845, 32768, -32768, 1, -1, 0, 11585, -1073741824, -196608, 16384,
        16384, -1820, 91, -32768, 65536
    };
    int num, den;
    (void)state;
    assert_int_equal(sizeof static_consts, sizeof expect);
    for (size_t i = 0; i < sizeof expect / sizeof expect[0]; i++)
        assert_int_equal(static_consts[i], expect[i]);
    assert_int_equal(MBC_Q16_ONE, 65536);
    assert_int_equal(MBC_Q14_ONE, 16384);
    assert_int_equal(MBC_Q30_ONE, 1073741824);
    assert_int_equal(MBC_Q16_PI, (int32_t)lround(TEST_PI * 65536.0));
    assert_int_equal(MBC_Q16_TWO_PI, (int32_t)lround(TWO_PI * 65536.0));
    /* The macros against an independent rounding, at run time. */
    for (num = -3000; num <= 3000; num++)
        for (den = 1; den <= 40; den++) {
            assert_int_equal(MBC_Q16_FRAC(num, den), to_i32(div_round_away(ti128_mul_i64(num, 65536), i128(den))));
            assert_int_equal(MBC_ANGLE_DEG(num, den),
                             to_i32(div_round_away(ti128_mul_i64(num, 65536), ti128_mul_i64(den, 360))));
        }
}

/* ---- Saturation, shifts, conversions ----------------------------------- */
static void test_saturation(void **state)
{
    int i, j;
    (void)state;
    assert_int_equal(mbc_sat32(INT64_MAX), INT32_MAX);
    assert_int_equal(mbc_sat32(INT64_MIN), INT32_MIN);
    assert_int_equal(mbc_sat32((int64_t)INT32_MAX + 1), INT32_MAX);
    assert_int_equal(mbc_sat32((int64_t)INT32_MIN - 1), INT32_MIN);
    assert_int_equal(mbc_sat32(INT32_MAX), INT32_MAX);
    assert_int_equal(mbc_sat32(INT32_MIN), INT32_MIN);
    assert_int_equal(mbc_sat32(-5), -5);
    assert_int_equal(mbc_sat16(32767), 32767);
    assert_int_equal(mbc_sat16(32768), 32767);
    assert_int_equal(mbc_sat16(-32768), -32768);
    assert_int_equal(mbc_sat16(-32769), -32768);
    assert_int_equal(mbc_sat16(INT32_MIN), -32768);
    assert_int_equal(mbc_sat16(INT32_MAX), 32767);
    assert_int_equal(mbc_sat16(-7), -7);
    assert_int_equal(mbc_clamp32(5, -2, 3), 3);
    assert_int_equal(mbc_clamp32(-5, -2, 3), -2);
    assert_int_equal(mbc_clamp32(1, -2, 3), 1);
    assert_int_equal(mbc_neg_sat32(INT32_MIN), INT32_MAX);
    assert_int_equal(mbc_neg_sat32(INT32_MAX), -INT32_MAX);
    assert_int_equal(mbc_abs_sat32(INT32_MIN), INT32_MAX);
    assert_int_equal(mbc_abs_sat32(-3), 3);
    assert_true(mbc_uabs32(INT32_MIN) == 0x80000000u);
    for (i = 0; i < N_EDGES; i++)
        for (j = 0; j < N_EDGES; j++) {
            int64_t a = edges[i], b = edges[j];
            assert_int_equal(mbc_add_sat32(edges[i], edges[j]), sat_i128(ti128_add(i128(a), i128(b))));
            assert_int_equal(mbc_sub_sat32(edges[i], edges[j]), sat_i128(ti128_sub(i128(a), i128(b))));
        }
}

static void test_shifts(void **state)
{
    int i, k;
    unsigned n;
    (void)state;
    for (k = 0; k < 50000 + N_EDGES; k++) {
        int32_t v = k < N_EDGES ? edges[k] : rnd32();
        int64_t w = k < N_EDGES ? (int64_t)edges[k] * 0x7FFFFFFF : (int64_t)rng64() >> (rng64() & 63u);
        for (n = 0; n <= 33; n++) {
            unsigned nc = n > 31 ? 31 : n;
            int32_t expect = n == 0 ? v : to_i32(floor_div_pow2(ti128_add(i128(v), ti128_pow2(nc - 1)), nc));
            assert_int_equal(mbc_shr_round32(v, n), expect);
            assert_int_equal(mbc_shl_sat32(v, n), sat_i128(ti128_mul(i128(v), ti128_pow2(n > 32 ? 32 : n))));
        }
        for (n = 0; n <= 64; n++) {
            unsigned nc = n > 63 ? 63 : n;
            ti128 expect = n == 0 ? i128(w) : floor_div_pow2(ti128_add(i128(w), ti128_pow2(nc - 1)), nc);
            assert_true(mbc_shr_round64(w, n) == ti128_to_i64(expect));
        }
    }
    /* Format conversions. */
    for (i = 0; i < N_EDGES; i++) {
        int32_t v = edges[i];
        assert_int_equal(mbc_q16_from_int(v), sat_i128(ti128_mul_i64(v, 65536)));
        assert_int_equal(mbc_q16_floor(v), to_i32(floor_div_pow2(i128(v), 16)));
        assert_int_equal(mbc_q16_round(v), to_i32(floor_div_pow2(ti128_add(i128(v), i128(32768)), 16)));
        assert_int_equal(mbc_q14_to_q16(v), sat_i128(ti128_mul_i64(v, 4)));
        assert_int_equal(mbc_q16_to_q14(v), to_i32(floor_div_pow2(ti128_add(i128(v), i128(2)), 2)));
        assert_int_equal(mbc_q30_to_q16(v), to_i32(floor_div_pow2(ti128_add(i128(v), i128(8192)), 14)));
        assert_int_equal(mbc_q30_to_q14(v), to_i32(floor_div_pow2(ti128_add(i128(v), i128(32768)), 16)));
        assert_int_equal(mbc_q14_to_q30(v), sat_i128(ti128_mul_i64(v, 65536)));
    }
    assert_int_equal(mbc_q16_round(-32768), 0);  /* -0.5 rounds half up */
    assert_int_equal(mbc_q16_round(32768), 1);
    assert_int_equal(mbc_q16_floor(-1), -1);
}

/* ---- Multiplication ---------------------------------------------------- */
static void check_mul(int32_t a, int32_t b, unsigned n, double *maxerr)
{
    ti128 p = ti128_mul_i64(a, b);
    int32_t expect = sat_i128(floor_div_pow2(ti128_add(p, ti128_pow2(n - 1)), n));
    int32_t r = mbc_mul_qn(a, b, n);
    assert_int_equal(r, expect);
    if (r != INT32_MAX && r != INT32_MIN) {
        double err = fabs(ti128_to_double(ti128_sub(ti128_mul(i128(r), ti128_pow2(n)), p)) / ldexp(1.0, (int)n));
        if (err > *maxerr) *maxerr = err;
    }
}

static void test_mul(void **state)
{
    double e16 = 0, e14 = 0, e30 = 0, en = 0;
    int i, j, k;
    (void)state;
    for (i = 0; i < N_EDGES; i++)
        for (j = 0; j < N_EDGES; j++) {
            check_mul(edges[i], edges[j], 16, &e16);
            check_mul(edges[i], edges[j], 14, &e14);
            check_mul(edges[i], edges[j], 30, &e30);
            assert_int_equal(mbc_q16_mul(edges[i], edges[j]), mbc_mul_qn(edges[i], edges[j], 16));
        }
    for (k = 0; k < 400000; k++) {
        int32_t a = rnd32(), b = rnd32();
        check_mul(a, b, 16, &e16);
        check_mul(a, b, 14, &e14);
        check_mul(a, b, 30, &e30);
        check_mul(a, b, 1 + (unsigned)(rng64() % 62u), &en);
        assert_int_equal(mbc_q16_mul(a, b), mbc_mul_qn(a, b, 16));
        assert_int_equal(mbc_q14_mul(a, b), mbc_mul_qn(a, b, 14));
        assert_int_equal(mbc_q30_mul(a, b), mbc_mul_qn(a, b, 30));
        assert_int_equal(mbc_q16_mul_q14(a, b), mbc_mul_qn(a, b, 14));
        assert_int_equal(mbc_q16_mul_q30(a, b), mbc_mul_qn(a, b, 30));
    }
    assert_int_equal(mbc_mul_qn(5, 7, 0), 35);
    assert_true(mbc_mul64(INT32_MIN, INT32_MIN) == (int64_t)1 << 62);
    assert_int_equal(mbc_q16_mul(MBC_Q16_MAX, MBC_Q16(2)), INT32_MAX);
    assert_int_equal(mbc_q16_mul(MBC_Q16_MIN, MBC_Q16(2)), INT32_MIN);
    assert_int_equal(mbc_q16_mul(MBC_Q16_MIN, MBC_Q16_MIN), INT32_MAX);
    assert_int_equal(mbc_q16_mul(MBC_Q16(3), MBC_Q16_FRAC(-1, 2)), MBC_Q16_FRAC(-3, 2));
    report("mbc_q16_mul (LSB)", e16, BOUND_MUL);
    report("mbc_q14_mul (LSB)", e14, BOUND_MUL);
    report("mbc_q30_mul (LSB)", e30, BOUND_MUL);
    report("mbc_mul_qn, n = 1..62 (LSB)", en, BOUND_MUL);
    assert_true(e16 <= BOUND_MUL && e14 <= BOUND_MUL && e30 <= BOUND_MUL && en <= BOUND_MUL);
}

/* ---- Division ---------------------------------------------------------- */
static void check_div(int32_t a, int32_t b, unsigned n, double *maxerr)
{
    int32_t r = mbc_div_qn(a, b, n);
    if (b == 0) {
        assert_int_equal(r, a > 0 ? INT32_MAX : a < 0 ? INT32_MIN : 0);
        return;
    }
    {
        ti128 num = ti128_mul(i128(a), ti128_pow2(n));
        int32_t expect = sat_i128(div_round_away(num, i128(b)));
        assert_int_equal(r, expect);
        if (r != INT32_MAX && r != INT32_MIN) {
            double err = fabs(ti128_to_double(ti128_sub(ti128_mul_i64(r, b), num)) / (double)b);
            if (err > *maxerr) *maxerr = err;
        }
    }
}

static void test_div(void **state)
{
    double e16 = 0, en = 0, er = 0;
    int i, j, k;
    (void)state;
    for (i = 0; i < N_EDGES; i++)
        for (j = 0; j < N_EDGES; j++) {
            check_div(edges[i], edges[j], 16, &e16);
            check_div(edges[i], edges[j], 0, &en);
            check_div(edges[i], edges[j], 31, &en);
        }
    for (k = 0; k < 400000; k++) {
        int32_t a = rnd32(), b = rnd32();
        check_div(a, b, 16, &e16);
        check_div(a, b, (unsigned)(rng64() % 32u), &en);
        assert_int_equal(mbc_q16_div(a, b), mbc_div_qn(a, b, 16));
    }
    assert_int_equal(mbc_div_qn(5, 3, 40), mbc_div_qn(5, 3, 31)); /* n clamped */
    /* Reciprocal: dense near 0 (where it saturates), random elsewhere. */
    for (k = -(1 << 18); k <= (1 << 18); k++) check_div(65536, k, 16, &er);
    for (k = 0; k < 200000; k++) check_div(65536, rnd32(), 16, &er);
    for (k = -(1 << 18); k <= (1 << 18); k += 7) assert_int_equal(mbc_q16_recip(k), mbc_div_qn(65536, k, 16));
    assert_int_equal(mbc_q16_recip(0), INT32_MAX);
    assert_int_equal(mbc_q16_recip(1), INT32_MAX);
    assert_int_equal(mbc_q16_recip(-1), INT32_MIN);
    assert_int_equal(mbc_q16_recip(2), INT32_MAX);
    assert_int_equal(mbc_q16_recip(-2), INT32_MIN); /* exactly -2^31, not saturated */
    assert_int_equal(mbc_q16_recip(3), 1431655765);
    assert_int_equal(mbc_q16_recip(MBC_Q16(2)), MBC_Q16_HALF);
    assert_int_equal(mbc_q16_div(0, 0), 0);
    assert_int_equal(mbc_q16_div(MBC_Q16(-1), 0), INT32_MIN);
    assert_int_equal(mbc_q16_div(MBC_Q16(3), MBC_Q16(-2)), MBC_Q16_FRAC(-3, 2));
    assert_int_equal(mbc_q16_div(1, 131072 * 2), 0);        /* 2^-18: rounds to 0 */
    assert_int_equal(mbc_q16_div(1, 131072), 1);            /* 2^-17 = half: away */
    assert_int_equal(mbc_q16_div(-1, 131072), -1);
    report("mbc_q16_div (LSB)", e16, BOUND_DIV);
    report("mbc_div_qn, n = 0..31 (LSB)", en, BOUND_DIV);
    report("mbc_q16_recip (LSB)", er, BOUND_DIV);
    assert_true(e16 <= BOUND_DIV && en <= BOUND_DIV && er <= BOUND_DIV);
}

/* ---- Square roots ------------------------------------------------------ */
static void check_isqrt32(uint32_t n)
{
    uint64_t r = mbc_isqrt32(n);
    assert_true(r * r <= n && (r + 1) * (r + 1) > n);
}
static void check_isqrt64(uint64_t n)
{
    uint64_t r = mbc_isqrt64(n); /* < 2^32, so r + 1 cannot wrap; the squares may need 65 bits */
    assert_true(tu128_cmp_u64(tu128_mul_u64(r, r), n) <= 0 && tu128_cmp_u64(tu128_mul_u64(r + 1, r + 1), n) > 0);
}

static void test_isqrt(void **state)
{
    uint32_t n, k;
    int i;
    (void)state;
    for (n = 0; n < (1u << 20); n++) check_isqrt32(n);
    for (k = 1; k <= 65535; k++) { /* every step of the floor: k^2 - 1, k^2, (k+1)^2 - 1 */
        check_isqrt32(k * k - 1);
        check_isqrt32(k * k);
        check_isqrt32(k * k + 2 * k);
    }
    check_isqrt32(UINT32_MAX);
    assert_int_equal(mbc_isqrt32(UINT32_MAX), 65535);
    for (i = 0; i < 300000; i++) {
        uint64_t v = rng64() >> (rng64() & 63u);
        uint64_t r = rng64() >> 32; /* a random root in [0, 2^32) */
        check_isqrt32((uint32_t)v);
        check_isqrt64(v);
        check_isqrt64(r * r);
        if (r > 0) check_isqrt64(r * r - 1);
        check_isqrt64(r * r + 2 * r); /* (r + 1)^2 - 1, < 2^64 */
    }
    check_isqrt64(UINT64_MAX);
    assert_true(mbc_isqrt64(UINT64_MAX) == UINT32_MAX);
    assert_true(mbc_isqrt64(0) == 0);
    for (n = 0; n < 64; n++) {
        check_isqrt64((uint64_t)1 << n);
        check_isqrt64(((uint64_t)1 << n) - 1);
        check_isqrt64(((uint64_t)1 << n) + 1);
    }
}

/* round-half-up square root: (2r - 1)^2 <= 4x < (2r + 1)^2 for x = num / den */
static void check_sqrt(int32_t a, double *maxerr)
{
    int32_t r = mbc_q16_sqrt(a);
    if (a <= 0) {
        assert_int_equal(r, 0);
        return;
    }
    {
        tu128 x4 = tu128_shl(tu128_from_u64((uint32_t)a), 18); /* 4 a 2^16 */
        tu128 lo = tu128_mul_u64(2 * (uint64_t)r - 1, 2 * (uint64_t)r - 1);
        tu128 hi = tu128_mul_u64(2 * (uint64_t)r + 1, 2 * (uint64_t)r + 1);
        double err = fabs((double)r - sqrt((double)a * 65536.0));
        assert_true(r >= 1 && tu128_cmp(lo, x4) <= 0 && tu128_cmp(x4, hi) < 0);
        if (err > *maxerr) *maxerr = err;
    }
}

static void check_rsqrt(int32_t a, double *maxerr)
{
    int32_t r = mbc_q16_rsqrt(a);
    if (a <= 0) {
        assert_int_equal(r, INT32_MAX);
        return;
    }
    {
        /* (2r - 1)^2 a <= 2^50 < (2r + 1)^2 a */
        tu128 ua = tu128_from_u64((uint32_t)a);
        tu128 lo = tu128_mul(tu128_mul_u64(2 * (uint64_t)r - 1, 2 * (uint64_t)r - 1), ua);
        tu128 hi = tu128_mul(tu128_mul_u64(2 * (uint64_t)r + 1, 2 * (uint64_t)r + 1), ua);
        tu128 x = tu128_shl(tu128_from_u64(1), 50);
        double err = fabs((double)r - 16777216.0 / sqrt((double)a));
        assert_true(r >= 1 && tu128_cmp(lo, x) <= 0 && tu128_cmp(x, hi) < 0);
        if (err > *maxerr) *maxerr = err;
    }
}

static void test_sqrt(void **state)
{
    double es = 0, er = 0;
    int32_t a;
    int i;
    (void)state;
    for (a = -1000; a < (1 << 21); a++) check_sqrt(a, &es);
    for (a = 1; a < (1 << 20); a++) check_rsqrt(a, &er);
    for (i = 0; i < N_EDGES; i++) {
        check_sqrt(edges[i], &es);
        check_rsqrt(edges[i], &er);
    }
    for (i = 0; i < 500000; i++) {
        int32_t v = rnd32();
        check_sqrt(v, &es);
        check_rsqrt(v, &er);
    }
    for (i = 1; i < 46341; i += 3) { /* perfect squares of Q16 values and neighbours */
        check_sqrt(i * i, &es);
        check_sqrt(i * i - 1, &es);
        check_rsqrt(i * i, &er);
        check_rsqrt(i * i + 1, &er);
    }
    assert_int_equal(mbc_q16_sqrt(MBC_Q16(4)), MBC_Q16(2));
    assert_int_equal(mbc_q16_sqrt(MBC_Q16_FRAC(1, 4)), MBC_Q16_HALF);
    assert_int_equal(mbc_q16_sqrt(INT32_MAX), 11863283);
    assert_int_equal(mbc_q16_sqrt(INT32_MIN), 0);
    assert_int_equal(mbc_q16_rsqrt(MBC_Q16(4)), MBC_Q16_HALF);
    assert_int_equal(mbc_q16_rsqrt(1), 1 << 24);
    assert_int_equal(mbc_q16_rsqrt(0), INT32_MAX);
    assert_int_equal(mbc_q16_rsqrt(INT32_MIN), INT32_MAX);
    report("mbc_q16_sqrt (LSB)", es, BOUND_SQRT);
    report("mbc_q16_rsqrt (LSB)", er, BOUND_RSQRT);
    assert_true(es <= BOUND_SQRT && er <= BOUND_RSQRT);
}

/* ---- sin / cos --------------------------------------------------------- */
static void test_sin_cos(void **state)
{
    double es30 = 0, ec30 = 0, es14 = 0, ec14 = 0, enode = 0, ep30 = 0, ep14 = 0;
    int32_t a;
    (void)state;
    for (a = 0; a < 65536; a++) {
        double x = (double)a * (TWO_PI / 65536.0);
        double s = sin(x), c = cos(x);
        int32_t s30 = mbc_sin_q30(a), c30 = mbc_cos_q30(a), s14 = mbc_sin(a), c14 = mbc_cos(a);
        double e;
        e = fabs((double)s30 - s * 1073741824.0); if (e > es30) es30 = e;
        e = fabs((double)c30 - c * 1073741824.0); if (e > ec30) ec30 = e;
        e = fabs((double)s14 - s * 16384.0); if (e > es14) es14 = e;
        e = fabs((double)c14 - c * 16384.0); if (e > ec14) ec14 = e;
        if ((a & 255) == 0) { /* table nodes (every 256 units): the entry itself, rounded */
            e = fabs((double)s30 - s * 1073741824.0); if (e > enode) enode = e;
        }
        e = fabs((double)((int64_t)s30 * s30 + (int64_t)c30 * c30 - ((int64_t)1 << 60)) / 1073741824.0);
        if (e > ep30) ep30 = e;
        e = fabs((double)(s14 * s14 + c14 * c14 - (1 << 28)) / 16384.0);
        if (e > ep14) ep14 = e;
        /* Exact identities. */
        assert_int_equal(mbc_sin_q30(-a), -s30);
        assert_int_equal(mbc_sin(-a), -s14);
        assert_int_equal(mbc_cos_q30(-a), c30);
        assert_int_equal(mbc_cos(-a), c14);
        assert_int_equal(mbc_sin_q30(a + 32768), -s30);
        assert_int_equal(mbc_sin(a + 32768), -s14);
        assert_int_equal(mbc_sin_q30(32768 - a), s30);
        assert_int_equal(mbc_sin(32768 - a), s14);
        assert_int_equal(mbc_sin_q30(a + 16384), c30);
        assert_int_equal(mbc_sin(a + 16384), c14);
        assert_int_equal(mbc_sin(a), mbc_q30_to_q14(s30 < 0 ? -s30 : s30) * (s30 < 0 ? -1 : 1));
        /* Only the low 16 bits matter. */
        assert_int_equal(mbc_sin_q30(a + 65536 * 1000), s30);
        assert_int_equal(mbc_sin_q30(a - 65536 * 1000), s30);
        assert_int_equal(mbc_cos(a - 65536 * 32767), c14);
        assert_true(s30 <= (1 << 30) && s30 >= -(1 << 30) && s14 <= 16384 && s14 >= -16384);
    }
    for (a = -16384; a < 16384; a++) { /* monotone on [-pi/2, pi/2] */
        assert_true(mbc_sin_q30(a) <= mbc_sin_q30(a + 1));
        assert_true(mbc_sin(a) <= mbc_sin(a + 1));
    }
    assert_int_equal(mbc_sin_q30(0), 0);
    assert_int_equal(mbc_sin_q30(16384), 1 << 30);
    assert_int_equal(mbc_sin_q30(-16384), -(1 << 30));
    assert_int_equal(mbc_cos_q30(0), 1 << 30);
    assert_int_equal(mbc_cos_q30(32768), -(1 << 30));
    assert_int_equal(mbc_sin(16384), 16384);
    assert_int_equal(mbc_cos(0), 16384);
    assert_int_equal(mbc_sin(8192), 11585);
    assert_int_equal(mbc_sin_q30(INT32_MAX), mbc_sin_q30(-1));
    assert_int_equal(mbc_sin_q30(INT32_MIN), 0);
    assert_int_equal(mbc_cos(INT32_MIN), 16384);
    assert_int_equal(mbc_sin(mbc_deg_to_angle(MBC_Q16(30))), 8192);
    report("mbc_sin_q30 (LSB 2^-30)", es30, BOUND_SIN_Q30);
    report("mbc_cos_q30 (LSB 2^-30)", ec30, BOUND_SIN_Q30);
    report("mbc_sin_q30 at table nodes", enode, 0.5);
    report("mbc_sin (LSB 2^-14)", es14, BOUND_SIN_Q14);
    report("mbc_cos (LSB 2^-14)", ec14, BOUND_SIN_Q14);
    report("sin^2 + cos^2 - 1, Q30 (LSB)", ep30, BOUND_PYTH_Q30);
    report("sin^2 + cos^2 - 1, Q14 (LSB)", ep14, BOUND_PYTH_Q14);
    assert_true(es30 <= BOUND_SIN_Q30 && ec30 <= BOUND_SIN_Q30);
    assert_true(enode <= 0.5);
    assert_true(es14 <= BOUND_SIN_Q14 && ec14 <= BOUND_SIN_Q14);
    assert_true(ep30 <= BOUND_PYTH_Q30 && ep14 <= BOUND_PYTH_Q14);
}

/* ---- atan2 ------------------------------------------------------------- */
static void check_atan2(int32_t y, int32_t x, double *maxerr)
{
    int32_t r = mbc_atan2(y, x);
    assert_true(r >= -32768 && r <= 32767);
    if (x == 0 && y == 0) {
        assert_int_equal(r, 0);
        return;
    }
    {
        double e = fabs(wrap_units((double)r - atan2((double)y, (double)x) * (32768.0 / TEST_PI)));
        if (e > *maxerr) *maxerr = e;
    }
    /* Exact identities, mod one turn. */
    if (y != INT32_MIN) assert_int_equal(mbc_angle_wrap(mbc_atan2(-y, x)), mbc_angle_wrap(-r));
    if (x != INT32_MIN) assert_int_equal(mbc_atan2(y, -x), mbc_angle_wrap(32768 - r));
    assert_int_equal(mbc_atan2(x, y), mbc_angle_wrap(16384 - r));
}

static void test_atan2(void **state)
{
    static const double radii[] = { 1000.0, 65536.0, 1e6, 16777216.0, 1073741824.0, 2147483647.0 };
    double e = 0;
    int32_t a, x, y;
    size_t k;
    int i, j;
    (void)state;
    for (k = 0; k < sizeof radii / sizeof radii[0]; k++)
        for (a = 0; a < 65536; a++) {
            double t = (double)a * (TWO_PI / 65536.0);
            double xr = floor(radii[k] * cos(t) + 0.5), yr = floor(radii[k] * sin(t) + 0.5);
            x = xr > INT32_MAX ? INT32_MAX : (int32_t)xr;
            y = yr > INT32_MAX ? INT32_MAX : (int32_t)yr;
            check_atan2(y, x, &e);
        }
    for (y = -64; y <= 64; y++)
        for (x = -64; x <= 64; x++) check_atan2(y, x, &e);
    for (i = 0; i < N_EDGES; i++)
        for (j = 0; j < N_EDGES; j++) check_atan2(edges[i], edges[j], &e);
    for (i = 0; i < 500000; i++) check_atan2(rnd32(), rnd32(), &e);
    /* Round trip through sin/cos: exact in both formats (exhaustive). */
    for (a = -32768; a < 32768; a++) {
        assert_int_equal(mbc_atan2(mbc_sin_q30(a), mbc_cos_q30(a)), a);
        assert_int_equal(mbc_atan2(mbc_sin(a), mbc_cos(a)), a);
    }
    assert_int_equal(mbc_atan2(0, 0), 0);
    assert_int_equal(mbc_atan2(0, 5), 0);
    assert_int_equal(mbc_atan2(0, -5), -32768);
    assert_int_equal(mbc_atan2(5, 0), 16384);
    assert_int_equal(mbc_atan2(-5, 0), -16384);
    assert_int_equal(mbc_atan2(7, 7), 8192);
    assert_int_equal(mbc_atan2(-7, -7), -24576);
    assert_int_equal(mbc_atan2(INT32_MIN, INT32_MIN), -24576);
    assert_int_equal(mbc_atan2(INT32_MAX, INT32_MIN), 24576);
    assert_int_equal(mbc_atan2(0, INT32_MIN), -32768);
    report("mbc_atan2 (angle units)", e, BOUND_ATAN2);
    assert_true(e <= BOUND_ATAN2);
}

/* ---- Angle unit conversions -------------------------------------------- */
static void check_deg(int32_t deg, double *maxerr)
{
    int32_t r = mbc_deg_to_angle(deg);
    double err = fabs((double)r - (double)deg / 360.0);
    assert_int_equal(r, to_i32(div_round_away(i128(deg), i128(360))));
    if (err > *maxerr) *maxerr = err;
}
static void check_rad(int32_t rad, double *maxerr)
{
    int32_t r = mbc_rad_to_angle(rad);
    double err = fabs((double)r - (double)rad / TWO_PI);
    if (err > *maxerr) *maxerr = err;
    if (rad != INT32_MIN) assert_int_equal(mbc_rad_to_angle(-rad), -r);
}
static void check_a2r(int32_t a, double *maxerr)
{
    int32_t r = mbc_angle_to_rad(a);
    double exact = (double)a * TWO_PI;
    if (exact >= 2147483647.5) {
        assert_int_equal(r, INT32_MAX);
    } else if (exact <= -2147483648.5) {
        assert_int_equal(r, INT32_MIN);
    } else {
        double err = fabs((double)r - exact);
        if (err > *maxerr) *maxerr = err;
    }
}

static void test_angle_conv(void **state)
{
    double ed = 0, er = 0, ea = 0;
    int32_t v;
    int i;
    (void)state;
    for (v = -(1 << 20); v <= (1 << 20); v++) {
        check_deg(v, &ed);
        check_rad(v, &er);
        check_a2r(v, &ea);
        assert_int_equal(mbc_deg_to_angle(mbc_angle_to_deg(v)), v); /* exact round trip */
    }
    for (i = 0; i < N_EDGES; i++) {
        check_deg(edges[i], &ed);
        check_rad(edges[i], &er);
        check_a2r(edges[i], &ea);
        assert_int_equal(mbc_angle_to_deg(edges[i]), sat_i128(ti128_mul_i64(edges[i], 360)));
    }
    for (i = 0; i < 1000000; i++) {
        int32_t r = rnd32();
        check_deg(r, &ed);
        check_rad(r, &er);
        check_a2r(r, &ea);
        check_a2r(r >> 2, &ea); /* more samples below the saturation threshold */
        assert_int_equal(mbc_angle_to_deg(r), sat_i128(ti128_mul_i64(r, 360)));
    }
    for (v = 341782637 - 1000; v <= 341782637 + 1000; v++) { /* saturation threshold */
        check_a2r(v, &ea);
        check_a2r(-v, &ea);
    }
    assert_int_equal(mbc_angle_to_rad(341782637), 2147483643);
    assert_int_equal(mbc_angle_to_rad(341782638), INT32_MAX);
    assert_int_equal(mbc_angle_to_rad(-341782638), INT32_MIN);
    assert_int_equal(mbc_deg_to_angle(MBC_Q16(90)), 16384);
    assert_int_equal(mbc_deg_to_angle(MBC_Q16(-180)), -32768);
    assert_int_equal(mbc_deg_to_angle(MBC_Q16(-10)), MBC_ANGLE_DEG(-10, 1));
    assert_int_equal(mbc_deg_to_angle(INT32_MIN), -5965232);
    assert_int_equal(mbc_angle_to_deg(16384), MBC_Q16(90));
    assert_int_equal(mbc_angle_to_deg(5965232), 2147483520);
    assert_int_equal(mbc_angle_to_deg(5965233), INT32_MAX);
    assert_int_equal(mbc_angle_to_deg(-5965233), INT32_MIN);
    assert_int_equal(mbc_rad_to_angle(MBC_Q16_PI), 32768);
    assert_int_equal(mbc_angle_to_rad(32768), MBC_Q16_PI);
    assert_int_equal(mbc_angle_to_rad(65536), MBC_Q16_TWO_PI);
    assert_int_equal(mbc_angle_wrap(32768), -32768);
    assert_int_equal(mbc_angle_wrap(-32769), 32767);
    assert_int_equal(mbc_angle_wrap(65536 * 3 + 5), 5);
    assert_int_equal(mbc_angle_wrap(INT32_MIN), 0);
    assert_int_equal(mbc_angle_wrap(INT32_MAX), -1);
    report("mbc_deg_to_angle (units)", ed, BOUND_DEG_TO_ANGLE);
    report("mbc_rad_to_angle (units)", er, BOUND_RAD_TO_ANGLE);
    report("mbc_angle_to_rad (LSB)", ea, BOUND_ANGLE_TO_RAD);
    assert_true(ed <= BOUND_DEG_TO_ANGLE && er <= BOUND_RAD_TO_ANGLE && ea <= BOUND_ANGLE_TO_RAD);
}

/* ---- Golden checksum: bit-exactness across compilers and targets -------
 * FNV-1a over the outputs of every non-trivial function on a fixed input
 * set. Change GOLDEN only on purpose (a deliberate change of tables or
 * rounding), and say so in docs/fixed-point.md: anything mirroring these
 * functions (encoder-side simulation, on-target tests) must change too. */
#define GOLDEN UINT64_C(0x9a15f7a34c67a398)

static uint64_t fnv_u32(uint64_t h, int32_t v)
{
    uint32_t u = (uint32_t)v;
    int i;
    for (i = 0; i < 4; i++) {
        h ^= (u >> (8 * i)) & 0xFFu;
        h *= UINT64_C(0x100000001B3);
    }
    return h;
}

static void test_golden(void **state)
{
    uint64_t h = UINT64_C(0xCBF29CE484222325), s = 12345;
    int32_t a;
    int i;
    (void)state;
    for (a = 0; a < 65536; a++) {
        h = fnv_u32(h, mbc_sin_q30(a));
        h = fnv_u32(h, mbc_sin(a));
    }
    for (i = 0; i < 100000; i++) {
        int32_t x, y;
        s = s * UINT64_C(6364136223846793005) + UINT64_C(1442695040888963407);
        x = (int32_t)(uint32_t)(s >> 32) >> ((s >> 8) & 31u);
        s = s * UINT64_C(6364136223846793005) + UINT64_C(1442695040888963407);
        y = (int32_t)(uint32_t)(s >> 32) >> ((s >> 8) & 31u);
        h = fnv_u32(h, mbc_atan2(y, x));
        h = fnv_u32(h, mbc_q16_mul(x, y));
        h = fnv_u32(h, mbc_q16_div(x, y));
        h = fnv_u32(h, mbc_q16_sqrt(x));
        h = fnv_u32(h, mbc_q16_rsqrt(y));
        h = fnv_u32(h, (int32_t)mbc_isqrt64((uint64_t)(uint32_t)x * (uint32_t)y));
        h = fnv_u32(h, mbc_deg_to_angle(x));
        h = fnv_u32(h, mbc_rad_to_angle(y));
        h = fnv_u32(h, mbc_angle_to_rad(x >> 3));
    }
    printf("    golden checksum 0x%016llx\n", (unsigned long long)h);
    assert_true(h == GOLDEN);
}

/* src/div64.h: the two-UDIV quotients equal C's 64-bit `/` (edges of the
 * divisor and dividend ranges, random magnitudes of every size). */
static void test_div64(void **state)
{
    static const uint32_t dedge[] = { 1, 2, 3, 255, 256, 65535, 65536, 65537, 0x7FFFFFFFu, 0x80000000u,
                                      0x80000001u, 0xFFFFFFFEu, 0xFFFFFFFFu };
    static const uint64_t nedge[] = { 0, 1, 0xFFFFFFFFu, UINT64_C(0x100000000), UINT64_C(0x7FFFFFFFFFFFFFFF),
                                      UINT64_C(0x8000000000000000), UINT64_C(0xFFFFFFFFFFFFFFFF),
                                      UINT64_C(1) << 53 };
    unsigned i, j;
    long k;
    (void)state;
    for (i = 0; i < sizeof dedge / sizeof dedge[0]; i++)
        for (j = 0; j < sizeof nedge / sizeof nedge[0]; j++) {
            assert_true(mbc_udiv64_32(nedge[j], dedge[i]) == nedge[j] / dedge[i]);
            assert_true(mbc_udiv64_32(nedge[j] - (nedge[j] % dedge[i]), dedge[i]) == nedge[j] / dedge[i]);
        }
    for (k = 0; k < 2000000; k++) {
        uint64_t n = rng64() >> (rng64() % 64);
        uint32_t d = (uint32_t)(rng64() >> (32 + rng64() % 32));
        int64_t sn = (int64_t)rng64() >> (rng64() % 64);
        int64_t sd = (int64_t)(rng64() >> (33 + rng64() % 31));
        if (d == 0)
            d = 1;
        if (sd == 0)
            sd = 1;
        assert_true(mbc_udiv64_32(n, d) == n / d);
        assert_true(mbc_sdiv64(sn, sd) == sn / sd);
    }
    /* divisors of 32 bits and more take C's `/` */
    assert_true(mbc_sdiv64(INT64_MIN, 1) == INT64_MIN);
    assert_true(mbc_sdiv64(-7, INT64_C(1) << 40) == 0);
    assert_true(mbc_sdiv64(INT64_MAX, INT64_C(1) << 40) == INT64_MAX / (INT64_C(1) << 40));
    /* the renderer's per-pixel reciprocal (render_internal.h) over all of
     * w in [2^22, 2^30]: r depends on w only through s (its leading zeros,
     * 2..9, and 1 for w = 2^30) and vh (its normalised top 16 bits), so the
     * ends of each (s, vh) run of w, w_lo = vh 2^(16 - s) and w_hi = w_lo +
     * 2^(16 - s) - 1, prove the bounds 2^53 (1 - 2^-16) < r w < 2^53 (1 +
     * 2^-15) for every w (r w grows with w inside a run), and consecutive runs
     * that r never increases with w; r is checked against its definition
     * with s found by a loop, and below 2^31 (the spans take it as an int32) */
    {
        const uint64_t one = UINT64_C(1) << 53;
        uint32_t prev = 0xFFFFFFFFu, vh;
        int s, k2;
        for (s = 9; s >= 1; s--)
            for (vh = 1u << 15; vh < (1u << 16); vh++) {
                const uint32_t w_lo = vh << (16 - s), w_hi = w_lo + (1u << (16 - s)) - 1u;
                const uint32_t r = r_rcp_q23(w_lo);
                int z = 0;
                if (s == 1 && w_lo != (1u << 30))
                    break;                          /* beyond the domain */
                while (!((w_lo << z) & 0x80000000u))
                    z++;
                assert_int_equal(z, s);
                assert_true((uint64_t)r == (UINT64_C(0xFFFFFFFF) / vh) << (5 + s));
                if (s > 1)
                    assert_true(r_rcp_q23(w_hi) == r);
                assert_true((uint64_t)r * w_lo > one - (one >> 16));
                assert_true((uint64_t)r * (s > 1 ? w_hi : w_lo) < one + (one >> 15));
                assert_true(r < UINT32_C(0x80000000));
                assert_true(r <= prev);             /* w increases along the loops */
                prev = r;
            }
        /* and a few million w at random against the same bounds */
        for (k2 = 0; k2 < 2000000; k2++) {
            uint32_t w = ((uint32_t)1 << 22) + (uint32_t)(rng64() % (((uint64_t)1 << 30) - ((uint64_t)1 << 22) + 1));
            uint64_t rw = (uint64_t)r_rcp_q23(w) * w;
            assert_true(rw > one - (one >> 16) && rw < one + (one >> 15));
        }
    }
    /* the set-up's area reciprocal (raster_setup.c: area_rcp) from two
     * digits: floor((2^63 - 1) / m) / 2^8 for normalised m */
    for (k = -2; k < 2000000; k++) {
        uint32_t m = k == -2 ? 0x80000000u : k == -1 ? 0xFFFFFFFFu : (uint32_t)rng64() | 0x80000000u;
        assert_true(mbc_divlu(1u << 23, 0, m) - (m == 0x80000000u) ==
                    (uint32_t)((UINT64_C(0x7FFFFFFFFFFFFFFF) / m) >> 8));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_int128_reference),
        cmocka_unit_test(test_constants),
        cmocka_unit_test(test_saturation),
        cmocka_unit_test(test_shifts),
        cmocka_unit_test(test_mul),
        cmocka_unit_test(test_div),
        cmocka_unit_test(test_isqrt),
        cmocka_unit_test(test_sqrt),
        cmocka_unit_test(test_sin_cos),
        cmocka_unit_test(test_atan2),
        cmocka_unit_test(test_angle_conv),
        cmocka_unit_test(test_golden),
        cmocka_unit_test(test_div64),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
