/* SDL2 window output (output.h) for the host simulation: the decoded head,
 * scaled up, and the local controls of the seed's control panel: keys 1-6
 * trigger the six FEPs, 0 returns to neutral, arrows turn the head, q or
 * Esc (or closing the window) quits. The actions go back to mbc-recv,
 * which applies them through mbc_decoder_anim() (recv_control.h). */
#define _POSIX_C_SOURCE 200809L
#include "output.h"

#include <SDL.h>
#include <stdlib.h>

typedef struct out_sdl {
    recv_output base;           /* first: the output is the window */
    SDL_Window *win;
    SDL_Renderer *ren;
    SDL_Texture *tex;
    unsigned w, h;
    int have_frame;
} out_sdl;

static void present(out_sdl *s)
{
    SDL_RenderClear(s->ren);
    if (s->have_frame)
        SDL_RenderCopy(s->ren, s->tex, NULL, NULL);
    SDL_RenderPresent(s->ren);
}

static int sdl_frame(recv_output *o, const uint8_t *rgb, size_t stride, unsigned fps)
{
    out_sdl *s = (out_sdl *)(void *)o;
    (void)fps;
    if (SDL_UpdateTexture(s->tex, NULL, rgb, (int)stride) != 0) {
        recv_err_set(&o->err, RECV_EIO, "--sdl: cannot update the window's texture: %s", SDL_GetError());
        return -1;
    }
    s->have_frame = 1;
    present(s);
    return 0;
}

int out_sdl_poll(recv_output *o, out_sdl_event *ev)
{
    out_sdl *s = (out_sdl *)(void *)o;
    SDL_Event e;
    ev->action = SDL_ACT_NONE;
    ev->arg = 0;
    while (SDL_PollEvent(&e)) {
        if (e.type == SDL_QUIT) {
            ev->action = SDL_ACT_QUIT;
        } else if (e.type == SDL_WINDOWEVENT && (e.window.event == SDL_WINDOWEVENT_EXPOSED ||
                                                 e.window.event == SDL_WINDOWEVENT_SIZE_CHANGED)) {
            present(s);
        } else if (e.type == SDL_KEYDOWN) {
            static const SDL_Keycode arrows[4] = { SDLK_LEFT, SDLK_RIGHT, SDLK_UP, SDLK_DOWN };
            SDL_Keycode k = e.key.keysym.sym;
            int i;
            if (k == SDLK_q || k == SDLK_ESCAPE) {
                ev->action = SDL_ACT_QUIT;
            } else if (k >= SDLK_1 && k <= SDLK_6 && !e.key.repeat) {   /* held keys do not repeat FEPs */
                ev->action = SDL_ACT_FEP;
                ev->arg = (int)(k - SDLK_1);
            } else if (k == SDLK_0 && !e.key.repeat) {
                ev->action = SDL_ACT_NEUTRAL;
            }
            for (i = 0; i < 4; i++)
                if (k == arrows[i]) {
                    ev->action = SDL_ACT_TURN;          /* held arrows keep turning */
                    ev->arg = i;
                }
        }
        if (ev->action != SDL_ACT_NONE)
            return ev->action;
    }
    return SDL_ACT_NONE;
}

static void sdl_close(recv_output *o)
{
    out_sdl *s = (out_sdl *)(void *)o;
    if (s->tex)
        SDL_DestroyTexture(s->tex);
    if (s->ren)
        SDL_DestroyRenderer(s->ren);
    if (s->win)
        SDL_DestroyWindow(s->win);
    SDL_Quit();
    free(s);
}

recv_output *out_sdl_open(unsigned w, unsigned h, unsigned scale, const char *title, recv_err *e)
{
    out_sdl *s = calloc(1, sizeof *s);
    if (!s) {
        recv_err_set(e, RECV_EIO, "--sdl: out of memory");
        return NULL;
    }
    s->w = w;
    s->h = h;
    s->base.kind = "sdl";
    s->base.live = 1;
    s->base.frame = sdl_frame;
    s->base.close = sdl_close;
    /* mbc-recv handles SIGINT / SIGTERM itself (clean shutdown) */
    SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
    SDL_SetHint(SDL_HINT_RENDER_SCALE_QUALITY, "0");   /* crisp pixels when scaled */
    /* the software renderer draws into the window system's own framebuffer
     * (X11: shared memory), not through a GL texture */
    SDL_SetHint(SDL_HINT_FRAMEBUFFER_ACCELERATION, "0");
    if (SDL_Init(SDL_INIT_VIDEO) != 0) {
        recv_err_set(e, RECV_ENODEV, "--sdl: cannot open a window: %s (is DISPLAY set? over ssh use -X; "
                     "headless: xvfb-run mbc-recv ...)", SDL_GetError());
        free(s);
        SDL_Quit();
        return NULL;
    }
    s->win = SDL_CreateWindow(title, SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, (int)(w * scale),
                              (int)(h * scale), 0);
    if (!s->win)
        goto fail;
    /* the software renderer: a QCIF-sized picture needs no GPU, and it
     * keeps the GL stack (and its driver's quirks) out of the receiver */
    s->ren = SDL_CreateRenderer(s->win, -1, SDL_RENDERER_SOFTWARE);
    if (!s->ren)
        s->ren = SDL_CreateRenderer(s->win, -1, 0);
    if (!s->ren)
        goto fail;
    SDL_SetRenderDrawColor(s->ren, 38, 42, 52, 255);   /* the decoder's background */
    s->tex = SDL_CreateTexture(s->ren, SDL_PIXELFORMAT_RGB24, SDL_TEXTUREACCESS_STREAMING, (int)w, (int)h);
    if (!s->tex)
        goto fail;
    present(s);
    return &s->base;
fail:
    recv_err_set(e, RECV_EIO, "--sdl: cannot create the %ux%u window: %s", w * scale, h * scale, SDL_GetError());
    sdl_close(&s->base);
    return NULL;
}
