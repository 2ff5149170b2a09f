/* Model update (SPEC 4): spread the control displacements sent in SHAPE
 * segments over the mesh with eq 4.1 and the model's eq 4.2-4.3 weights,
 * with a fixed number of sweeps so that every receiver computes the same
 * person mesh bit for bit (docs/bitstream.md "Model update"). */
#include "mbc/bitstream.h"
#include "mbc/error.h"

static int is_ctrl(const uint8_t *mask, uint32_t v)
{
    return (mask[v >> 3] >> (v & 7u)) & 1;
}

int mbc_bs_shape_build(const mbc_model *m, const int16_t *ctrl_q, const uint8_t *shift,
                       const uint8_t *mask, uint32_t iterations, mbc_q16_t *out)
{
    uint32_t v, k, it, n = m ? m->vertex_count : 0;
    const int32_t lim = MBC_MODEL_MAX_COORD_Q16 - 1;
    if (!m || !m->base || !ctrl_q || !shift || !mask || !out)
        return MBC_EINVAL;
    /* r: controls hold their displacement q 2^shift (|q| < 2^15, shift <
     * 16: below 2^31), the others start at 0 */
    for (v = 0; v < n; v++) {
        const unsigned sh = (shift[v >> 1] >> (4u * (v & 1u))) & 15u;
        for (k = 0; k < 3; k++)
            out[3 * v + k] = is_ctrl(mask, v)
                                 ? mbc_clamp32((int32_t)ctrl_q[3 * v + k] * (1 << sh), -lim, lim)
                                 : 0;
    }
    /* eq 4.1, Gauss-Seidel: vertices one by one in ascending order, each
     * using its neighbours' latest values; R_m = sum r_n w_mn / w_m with the
     * normalised weights (sum 32768), rounded half up. */
    for (it = 0; it < iterations; it++) {
        for (v = 0; v < n; v++) {
            uint32_t first, count, e;
            int64_t acc[3] = { 0, 0, 0 };
            if (is_ctrl(mask, v))
                continue;
            mbc_model_neighbours(m, v, &first, &count);
            if (count == 0)
                continue;
            for (e = first; e < first + count; e++) {
                uint16_t nb, w;
                mbc_model_neighbour(m, e, &nb, &w);
                for (k = 0; k < 3; k++)
                    acc[k] += (int64_t)out[3u * nb + k] * w;
            }
            for (k = 0; k < 3; k++)
                out[3 * v + k] = (int32_t)mbc_shr_round64(acc[k], 15);
        }
    }
    /* person = generic + r, kept inside the model coordinate range */
    for (v = 0; v < n; v++) {
        int32_t p[3];
        mbc_model_vertex(m, v, p);
        for (k = 0; k < 3; k++)
            out[3 * v + k] = mbc_clamp32(mbc_sat32((int64_t)p[k] + out[3 * v + k]), -lim, lim);
    }
    return MBC_OK;
}
