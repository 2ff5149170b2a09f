/* Quantisation of the bitstream's values (docs/bitstream.md
 * "Quantisation"): one rounding rule for the writer, dequantisation with
 * range checks for the parser, and the session -> limits setup. */
#ifndef MBC_BS_QUANT_H
#define MBC_BS_QUANT_H

#include <stdint.h>
#include "bs_syntax.h"
#include "mbc/bitstream.h"
#include "mbc/model.h"

#define BS_MAX_PCT_Q16 (1000 * 65536)     /* |AU value| <= 1000 % */
#define BS_MAX_ROT (1 << 24)              /* |rotation| <= 256 turns */
#define BS_MAX_TRANS (1 << 30)            /* |translation| < 16384 units */
#define BS_MAX_SCALE (1 << 24)            /* 0 < scale <= 256 */

/* round(v / step), halves away from zero; step > 0. */
static inline int64_t bs_round_div(int64_t v, int64_t step)
{
    return v >= 0 ? (v + step / 2) / step : -((-v + step / 2) / step);
}
static inline int32_t bs_au_step_q16(const mbc_bs_session *s) { return (int32_t)s->au_step_q4 * 4096; }
/* Quantisation step of motion channel c in its own units. */
int32_t bs_channel_step(const mbc_bs_session *s, unsigned c);
/* Ticks <-> milliseconds at the session rate (both round half up; the
 * round trip ticks -> ms -> ticks is exact for 5..60 fps). */
uint32_t bs_ticks_to_ms(uint32_t tick, uint32_t fps);
uint32_t bs_ms_to_ticks(uint32_t ms, uint32_t fps);

/* Limits of the syntax for a session on a model. */
void bs_limits_init(bs_limits *lim, const mbc_model *m, const mbc_bs_session *s);
/* Texture pieces of a w x h map (0 when there is no texture). */
uint32_t bs_tex_piece_total(uint32_t w, uint32_t h);

/* Dequantise with the documented range checks (MBC_EVALUE outside). */
int bs_deq_au(const mbc_bs_session *s, int32_t q, mbc_q16_t *v);
int bs_deq_fep(const mbc_bs_session *s, int32_t q, mbc_q16_t *v); /* clamped to 0..100 % */
int bs_deq_channel(const mbc_bs_session *s, unsigned c, int32_t q, int32_t *v);
void bs_pose_set(mbc_pose *p, unsigned c, int32_t v);
/* A REFRESH segment (its AUs; with au_first 0 also the pose and the queue
 * timers) into the animation state of frame max(tick - 1, 0): the parser's
 * item and the writer's own receiver model both use this one. */
int bs_deq_refresh(const mbc_bs_session *s, const bs_refresh_q *q, mbc_anim_state *st);
int32_t bs_pose_get(const mbc_pose *p, unsigned c);

#endif
