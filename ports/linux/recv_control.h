/* Local control of the receiver's animation, without the bitstream: the
 * demo button (GPIO) and the window's keys queue FEPs and head turns
 * straight into the decoder's animation engine (mbc_decoder_anim(),
 * mbc_anim_push_face / mbc_anim_push_motion), starting now. */
#ifndef MBC_RECV_CONTROL_H
#define MBC_RECV_CONTROL_H

#include "mbc/decoder.h"
#include "mbc/model.h"

#define CTL_FEP_MS 400          /* transition to the expression */
#define CTL_HOLD_MS 1500        /* then held, then back to rest */
#define CTL_TURN_MS 250
#define CTL_TURN_DEG 10
#define CTL_TURN_MAX_DEG 40

/* Expression `fep` (model index) at full intensity; fep < 0: neutral.
 * A local event replaces pending stream events when they would start
 * later (the queues take events in time order only). MBC_OK or an error. */
int ctl_fep(mbc_decoder *d, const mbc_model *m, int fep);
/* Turn the head: dir 0 left, 1 right, 2 up, 3 down (CTL_TURN_DEG a step). */
int ctl_turn(mbc_decoder *d, int dir);
/* The button's cycle: FEP 0, 1, ..., n-1, neutral, FEP 0, ...; *state
 * starts at 0. Returns the FEP pushed (-1: neutral). */
int ctl_cycle(mbc_decoder *d, const mbc_model *m, int *state);

#endif
