/* mbc-recv's window and local controls (ports/linux/output_sdl.c,
 * recv_control.c): SDL2 on its "dummy" video driver (no display needed; the
 * real window is tested under Xvfb by tests/recv/sdl_window.sh): a window
 * opens, takes frames, and turns key presses into actions (1-6 FEPs, 0
 * neutral, arrows, q, Esc, closing the window); the actions move the
 * decoder's animation: an FEP moves AUs away from rest and neutral brings
 * them back, a turn changes the pose, the button's cycle goes through
 * every FEP and then neutral. */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <SDL.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "host_util.h"
#include "mbc/anim.h"
#include "mbc/decoder.h"
#include "mbc/error.h"
#include "output.h"
#include "recv_control.h"
#include "support/testutil.h"

#define W 64
#define H 48

static void push_key(SDL_Keycode k)
{
    SDL_Event e;
    memset(&e, 0, sizeof e);
    e.type = SDL_KEYDOWN;
    e.key.state = SDL_PRESSED;
    e.key.keysym.sym = k;
    assert_int_equal(SDL_PushEvent(&e), 1);
}

static void expect(recv_output *o, int action, int arg)
{
    out_sdl_event ev;
    assert_int_equal(out_sdl_poll(o, &ev), action);
    assert_int_equal(ev.action, action);
    if (action == SDL_ACT_FEP || action == SDL_ACT_TURN)
        assert_int_equal(ev.arg, arg);
}

static void test_window_keys(void **state)
{
    static uint8_t frame[W * H * 3];
    recv_output *o;
    recv_err e;
    SDL_Event q;
    (void)state;
    setenv("SDL_VIDEODRIVER", "dummy", 1);
    o = out_sdl_open(W, H, 2, "test", &e);
    if (!o) {
        printf("    SDL2 has no dummy video driver here (%s): skipped\n", e.msg);
        skip();
    }
    assert_string_equal(o->kind, "sdl");
    assert_int_equal(o->live, 1);
    memset(frame, 200, sizeof frame);
    assert_int_equal(o->frame(o, frame, W * 3, 25), 0);
    expect(o, SDL_ACT_NONE, 0);
    push_key(SDLK_1);
    push_key(SDLK_6);
    push_key(SDLK_0);
    push_key(SDLK_LEFT);
    push_key(SDLK_RIGHT);
    push_key(SDLK_UP);
    push_key(SDLK_DOWN);
    push_key(SDLK_x);                   /* not a control: ignored */
    push_key(SDLK_q);
    push_key(SDLK_ESCAPE);
    expect(o, SDL_ACT_FEP, 0);
    expect(o, SDL_ACT_FEP, 5);
    expect(o, SDL_ACT_NEUTRAL, 0);
    expect(o, SDL_ACT_TURN, 0);
    expect(o, SDL_ACT_TURN, 1);
    expect(o, SDL_ACT_TURN, 2);
    expect(o, SDL_ACT_TURN, 3);
    expect(o, SDL_ACT_QUIT, 0);
    expect(o, SDL_ACT_QUIT, 0);
    expect(o, SDL_ACT_NONE, 0);
    memset(&q, 0, sizeof q);
    q.type = SDL_QUIT;
    assert_int_equal(SDL_PushEvent(&q), 1);
    expect(o, SDL_ACT_QUIT, 0);
    assert_int_equal(o->frame(o, frame, W * 3, 25), 0);
    o->close(o);
}

typedef struct dec { mbc_model m; uint8_t *buf; void *mem; mbc_decoder *d; } dec;

static int dec_open(dec *x)
{
    char path[4096];
    mbc_decoder_config cfg = { W, H, H, MBC_PIX_RGB888, 0, 256, 128, 0 };
    size_t size;
    memset(x, 0, sizeof *x);
    if (!tu_model_path("generic_head.mbm", path, sizeof path) || !tu_file_exists(path) ||
        host_load_model(path, &x->m, &x->buf) != MBC_OK)
        return -1;
    size = mbc_decoder_size(&x->m, &cfg);
    x->mem = malloc(size);
    assert_non_null(x->mem);
    assert_int_equal(mbc_decoder_init(&x->d, x->mem, size, &x->m, &cfg), MBC_OK);
    return 0;
}

static void dec_close(dec *x)
{
    free(x->mem);
    free(x->buf);
}

static void frames(mbc_decoder *d, int n)
{
    while (n-- > 0)
        mbc_decoder_advance(d);
}

static void test_controls(void **state)
{
    dec x;
    mbc_anim *a;
    mbc_pose p0, p1;
    int cycle = 0, i;
    (void)state;
    if (dec_open(&x) != 0) {
        printf("    generic_head.mbm absent ($MBC_MODELS; make models): skipped\n");
        skip();
    }
    a = mbc_decoder_anim(x.d);
    assert_true(x.m.fep_count >= 6);
    frames(x.d, 2);
    assert_true(mbc_anim_at_rest(a));
    /* an expression moves the face away from rest ... */
    assert_int_equal(ctl_fep(x.d, &x.m, 2), MBC_OK);
    frames(x.d, 15);
    assert_false(mbc_anim_at_rest(a));
    /* ... and neutral brings it back (within transition + rest return) */
    assert_int_equal(ctl_fep(x.d, &x.m, -1), MBC_OK);
    frames(x.d, 100);
    assert_true(mbc_anim_at_rest(a));
    assert_int_equal(ctl_fep(x.d, &x.m, (int)x.m.fep_count), MBC_EINDEX);
    /* arrows turn the head: left raises the yaw, down lowers the pitch */
    mbc_anim_pose(a, &p0);
    assert_int_equal(ctl_turn(x.d, 0), MBC_OK);
    frames(x.d, 10);
    mbc_anim_pose(a, &p1);
    assert_true(p1.rot[1] > p0.rot[1]);
    assert_int_equal(ctl_turn(x.d, 3), MBC_OK);
    frames(x.d, 10);
    mbc_anim_pose(a, &p0);
    assert_true(p0.rot[0] < p1.rot[0]);
    assert_int_equal(ctl_turn(x.d, 4), MBC_EINVAL);
    /* the turns stop at CTL_TURN_MAX_DEG */
    for (i = 0; i < 10; i++) {
        assert_int_equal(ctl_turn(x.d, 1), MBC_OK);
        frames(x.d, 8);
    }
    mbc_anim_pose(a, &p1);
    assert_int_equal(p1.rot[1], -MBC_ANGLE_DEG(CTL_TURN_MAX_DEG, 1));
    /* the button's cycle: every FEP in order, then neutral, then again */
    for (i = 0; i < (int)x.m.fep_count; i++)
        assert_int_equal(ctl_cycle(x.d, &x.m, &cycle), i);
    assert_int_equal(ctl_cycle(x.d, &x.m, &cycle), -1);
    assert_int_equal(ctl_cycle(x.d, &x.m, &cycle), 0);
    dec_close(&x);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_window_keys),
        cmocka_unit_test(test_controls),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
