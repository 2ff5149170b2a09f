/* Spherical texture coordinates (SPEC 5, include/mbc/render.h), computed
 * once per model from the rest positions.
 *
 * The direction d = p - centre is ER(gamma, beta) = (cos g sin b, sin g,
 * cos g cos b) up to length, so beta = atan2(d_x, d_z) and gamma =
 * atan2(d_y, |(d_x, d_z)|). In binary angles (65536 a turn):
 *   u = beta + 32768             (= (beta + pi) / (2 pi) in Q0.16)
 *   v = 2 (16384 - gamma)        (= (pi/2 - gamma) / pi in Q0.16, clamped to 65535)
 * Row 0 of the texture (v = 0) is the top of the head (gamma -> +pi/2);
 * u = 0 is the back of the head (beta = -pi), u = 32768 the front (+z).
 *
 * Seam: a triangle whose corners straddle beta = +-pi would interpolate u
 * across the whole texture. When its corners' u span more than half a turn,
 * the corners below half a turn get MBC_UV_SEAM(k): the renderer adds one
 * texture width, and the texture's repeat addressing wraps the values back.
 * Poles: at gamma = +-pi/2 the angle beta is undefined, and any single u
 * would crack the fan of triangles around the pole into a smeared band; a
 * pole corner gets MBC_UV_POLE(k) and takes the mean u of its triangle's
 * other two corners, so each triangle of the fan samples its own column.
 * Memory: 4 bytes a vertex (u, v) and 1 byte a triangle. */
#include "mbc/error.h"
#include "mbc/render.h"

/* d = p - c, halved until every component fits in 31 bits (squares and
 * their sums then fit in 62 bits; angles do not change). */
static void direction(const mbc_q16_t *p, const mbc_q16_t c[3], int64_t d[3])
{
    uint64_t m;
    int k;
    for (k = 0; k < 3; k++)
        d[k] = (int64_t)p[k] - c[k];
    for (;;) {
        /* the OR of the magnitudes is <= 2^30 - 1 exactly when each is */
        m = 0;
        for (k = 0; k < 3; k++)
            m |= d[k] < 0 ? 0u - (uint64_t)d[k] : (uint64_t)d[k];
        if (m <= INT32_MAX / 2)
            return;
        for (k = 0; k < 3; k++)
            d[k] /= 2;
    }
}

/* Horizontal distance below 1/1024 of the vertical one: the vertex is a pole
 * (within 0.056 degrees of the axis). The centre itself counts as a pole. */
static int is_pole(const mbc_q16_t *p, const mbc_q16_t c[3])
{
    int64_t d[3];
    uint64_t h2, y2;

    direction(p, c, d);
    h2 = (uint64_t)(d[0] * d[0] + d[2] * d[2]);
    y2 = (uint64_t)(d[1] * d[1]);
    return h2 < (y2 >> 20) || (h2 == 0 && y2 == 0);
}

int mbc_sphere_uv(const mbc_q16_t *rest_q16, uint32_t vertex_count, const mbc_q16_t centre_q16[3],
                  const uint16_t *tris, uint32_t triangle_count, uint16_t *uv,
                  uint8_t *tri_flags)
{
    uint32_t i;

    if (!centre_q16 || (vertex_count > 0 && (!rest_q16 || !uv)) ||
        (triangle_count > 0 && (!tris || !tri_flags)))
        return MBC_EINVAL;
    for (i = 0; i < 3 * triangle_count; i++)
        if (tris[i] >= vertex_count)
            return MBC_EINDEX;
    for (i = 0; i < vertex_count; i++) {
        int64_t d[3];
        uint32_t h;
        mbc_angle_t beta, gamma;
        int32_t v;

        direction(rest_q16 + 3 * i, centre_q16, d);
        h = mbc_isqrt64((uint64_t)(d[0] * d[0] + d[2] * d[2]));
        beta = mbc_atan2((int32_t)d[0], (int32_t)d[2]);
        gamma = mbc_atan2((int32_t)d[1], (int32_t)h); /* [-16384, 16384] */
        v = 2 * (16384 - gamma);
        uv[2 * i] = (uint16_t)((beta + 32768) & 0xFFFF);
        uv[2 * i + 1] = (uint16_t)(v < 0 ? 0 : v > 65535 ? 65535 : v);
    }
    for (i = 0; i < triangle_count; i++) {
        const uint16_t *t = tris + 3 * i;
        int pole[3], npole = 0, k;
        int32_t umin = 65536, umax = -1;
        uint8_t f = 0;

        for (k = 0; k < 3; k++) {
            pole[k] = is_pole(rest_q16 + 3 * (uint32_t)t[k], centre_q16);
            npole += pole[k];
            if (!pole[k]) {
                int32_t u = uv[2 * t[k]];
                if (u < umin) umin = u;
                if (u > umax) umax = u;
            }
        }
        if (npole < 3 && umax - umin > 32768) {
            for (k = 0; k < 3; k++)
                if (!pole[k] && uv[2 * t[k]] < 32768)
                    f |= (uint8_t)MBC_UV_SEAM(k);
        }
        if (npole == 1) {
            for (k = 0; k < 3; k++)
                if (pole[k])
                    f |= (uint8_t)MBC_UV_POLE(k);
        }
        tri_flags[i] = f;
    }
    return MBC_OK;
}
