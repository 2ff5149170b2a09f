/* Local control of the animation (recv_control.h). */
#include "recv_control.h"

#include "mbc/anim.h"
#include "mbc/error.h"

static uint32_t now_ms(mbc_decoder *d)
{
    return (uint32_t)((uint64_t)mbc_anim_frame(mbc_decoder_anim(d)) * 1000u / mbc_decoder_fps(d));
}

int ctl_fep(mbc_decoder *d, const mbc_model *m, int fep)
{
    mbc_anim *a = mbc_decoder_anim(d);
    mbc_face_event e;
    int rc;
    if (!a || fep >= (int)m->fep_count || m->fep_count == 0)
        return MBC_EINDEX;
    e.start_ms = now_ms(d);
    e.duration_ms = CTL_FEP_MS;
    e.hold_ms = CTL_HOLD_MS;
    e.kind = MBC_FACE_FEP;
    e.reserved = 0;
    /* neutral: any FEP at intensity 0 sends every AU to its stationary value */
    e.index = (uint16_t)(fep < 0 ? 0 : fep);
    e.value_q16 = fep < 0 ? 0 : 100 * MBC_Q16_ONE;
    rc = mbc_anim_push_face(a, &e);
    if (rc == MBC_EVALUE || rc == MBC_ESMALL) {
        mbc_anim_clear_queues(a);
        rc = mbc_anim_push_face(a, &e);
    }
    return rc;
}

static mbc_angle_t clamp_angle(mbc_angle_t v, mbc_angle_t lim)
{
    return v > lim ? lim : v < -lim ? -lim : v;
}

int ctl_turn(mbc_decoder *d, int dir)
{
    mbc_anim *a = mbc_decoder_anim(d);
    mbc_motion_event e;
    mbc_angle_t step = MBC_ANGLE_DEG(CTL_TURN_DEG, 1), lim = MBC_ANGLE_DEG(CTL_TURN_MAX_DEG, 1);
    int axis = dir < 2 ? 1 : 0, rc;
    if (!a || dir < 0 || dir > 3)
        return MBC_EINVAL;
    mbc_anim_pose(a, &e.from);
    e.to = e.from;
    /* left / up: positive yaw / pitch turn the face to the viewer's left / upwards */
    e.to.rot[axis] = clamp_angle(mbc_angle_wrap(e.from.rot[axis]) + (dir == 0 || dir == 2 ? step : -step), lim);
    e.start_ms = now_ms(d);
    e.duration_ms = CTL_TURN_MS;
    e.mask = axis == 1 ? MBC_MOTION_ROT_Y : MBC_MOTION_ROT_X;
    rc = mbc_anim_push_motion(a, &e);
    if (rc == MBC_EVALUE || rc == MBC_ESMALL) {
        mbc_anim_clear_queues(a);
        rc = mbc_anim_push_motion(a, &e);
    }
    return rc;
}

int ctl_cycle(mbc_decoder *d, const mbc_model *m, int *state)
{
    int fep = *state < (int)m->fep_count ? *state : -1;
    *state = *state >= (int)m->fep_count ? 0 : *state + 1;
    (void)ctl_fep(d, m, fep);
    return fep;
}
