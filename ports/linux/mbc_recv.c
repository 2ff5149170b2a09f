/* mbc-recv: the Linux receiver. Packets come in from a transport (file,
 * pipe, UDP, USB bulk), go to the decoder when the frame clock reaches
 * their time stamp, and frames go out to the framebuffer, a window, Y4M or
 * PNG files; GPIO lines show "frame ready" and "link up" and a button
 * cycles the expressions. Options: recv_opts.c; set-up: docs/hardware.md.
 *
 * Scheduling (as mbc-dec, so a file gives the same frames): a packet with
 * tick t is fed just before the frame clock advances to frame t (at once
 * if t has passed). Paced, the clock runs at the session's fps on
 * CLOCK_MONOTONIC with absolute deadlines; --no-pace runs it as fast as the
 * input allows (frame t is rendered once a packet with a later tick, or the
 * end of the input, shows that nothing more is due at t). */
#define _POSIX_C_SOURCE 200809L
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "gpio.h"
#include "host_util.h"
#include "mbc/anim.h"
#include "mbc/bitstream.h"
#include "mbc/decoder.h"
#include "mbc/error.h"
#include "output.h"
#include "recv_control.h"
#include "recv_opts.h"
#include "transport.h"

#define QUEUE_CAP 512           /* packets waiting for their frame */
#define MAX_OUTPUTS 8
#define DRAIN_MAX 100000        /* packets read after a signal in --no-pace mode */
#define BEHIND_FRAMES 5         /* paced: further behind than this, restart the clock */

typedef struct pkt { uint32_t tick; uint16_t len; uint8_t data[MBC_BS_MAX_PACKET]; } pkt;

typedef struct recv_state {
    recv_opts o;
    mbc_model model;
    uint8_t *model_buf, *frame;
    void *dmem;
    mbc_decoder *d;
    transport *tp;
    gpio_ctx *gpio;
    recv_output *out[MAX_OUTPUTS], *sdl;
    int nout;
    pkt *q;
    unsigned qhead, qlen;
    int started, eof, in_stream, fatal, fep_cycle, have_seq;
    int signal_seen, quit;      /* the first SIGINT/SIGTERM; q or Esc in the window */
    int holding;                /* --hold: the stream is over, live outputs go on */
    uint16_t last_seq;
    uint32_t last_tick;
    uint64_t rx_packets, rx_bytes, seq_lost, frames_out;
    int64_t t0_ms, last_packet_ms, status_ms;
    uint64_t status_bytes, status_frames;      /* decoder bytes and frames at the last status line */
    int status_shown;
} recv_state;

static volatile sig_atomic_t g_stop;

static void on_signal(int sig)
{
    g_stop = sig;
}

/* ---- frames ------------------------------------------------------------- */

static uint32_t anim_frame(recv_state *s)
{
    return mbc_anim_frame(mbc_decoder_anim(s->d));
}

static void on_band(void *user, unsigned buf, const void *pixels, size_t stride, unsigned y, unsigned lines)
{
    recv_state *s = (recv_state *)user;
    int i;
    (void)buf;                  /* frame mode: bands are never waited for */
    for (i = 0; i < s->nout; i++)
        if (s->out[i]->band && (s->in_stream || s->out[i]->live))
            s->out[i]->band(s->out[i], (const uint8_t *)pixels, stride, y, lines);
}

static void fail(recv_state *s, int code, const char *what, const char *msg)
{
    fprintf(stderr, "mbc-recv: %s%s%s\n", what, *what ? ": " : "", msg);
    if (!s->fatal)
        s->fatal = code ? code : RECV_EIO;
}

/* Render the current state and hand it to the outputs (live ones only
 * outside the stream: the idle picture before the first packet, --hold). */
static void show(recv_state *s)
{
    int i, err;
    if ((err = mbc_decoder_render(s->d)) != MBC_OK) {
        fail(s, RECV_EIO, "render", mbc_strerror(err));
        return;
    }
    for (i = 0; i < s->nout; i++) {
        recv_output *o = s->out[i];
        if (o->frame && (s->in_stream || o->live) &&
            o->frame(o, s->frame, (size_t)s->o.w * 3, mbc_decoder_fps(s->d)) != 0)
            fail(s, o->err.code, "", o->err.msg);
    }
}

static void feed_due(recv_state *s)
{
    while (s->qlen && s->q[s->qhead].tick <= anim_frame(s) + 1) {
        pkt *p = &s->q[s->qhead];
        (void)mbc_decoder_feed(s->d, p->data, p->len);   /* rejections are counted in the stats */
        s->qhead = (s->qhead + 1) % QUEUE_CAP;
        s->qlen--;
    }
}

static void run_frame(recv_state *s)
{
    feed_due(s);
    mbc_decoder_advance(s->d);
    show(s);
    gpio_frame(s->gpio);
    if (s->in_stream)
        s->frames_out++;
}

/* ---- packets ------------------------------------------------------------ */

static void on_packet(recv_state *s, const uint8_t *data, int len)
{
    uint16_t seq;
    uint32_t tick;
    pkt *p;
    s->rx_packets++;
    s->rx_bytes += (uint64_t)len;
    s->last_packet_ms = tp_now_ms();
    if (mbc_bs_packet_peek(data, (size_t)len, &seq, &tick) != MBC_OK) {
        (void)mbc_decoder_feed(s->d, data, (size_t)len);     /* a bad datagram: counted as rejected */
        return;
    }
    /* loss as the sequence numbers show it (serial arithmetic, 16 bits);
     * a late packet (a little behind) counts nothing, a big step back is a
     * restarted sender: count from there */
    if (s->have_seq) {
        uint16_t d = (uint16_t)(seq - s->last_seq);
        if (d >= 1 && d < 32768)
            s->seq_lost += d - 1u;
        if ((d >= 1 && d < 32768) || d < 65536u - 256u)
            s->last_seq = seq;
    } else {
        s->have_seq = 1;
        s->last_seq = seq;
    }
    s->last_tick = tick;
    if (!s->started) {
        s->started = 1;
        if (s->o.pace && tick > 1) {
            /* joining a running stream: apply its first packet and move
             * the clock to its time without rendering the frames between */
            (void)mbc_decoder_feed(s->d, data, (size_t)len);
            while (anim_frame(s) + 1 < tick)
                mbc_anim_step(mbc_decoder_anim(s->d));
            return;
        }
    }
    if (!s->o.pace)
        while (anim_frame(s) + 1 < tick && !s->fatal && !(s->o.frames && s->frames_out >= (uint64_t)s->o.frames))
            run_frame(s);
    if (s->qlen == QUEUE_CAP) {
        /* far ahead of the clock: the oldest goes in early */
        pkt *h = &s->q[s->qhead];
        (void)mbc_decoder_feed(s->d, h->data, h->len);
        s->qhead = (s->qhead + 1) % QUEUE_CAP;
        s->qlen--;
    }
    p = &s->q[(s->qhead + s->qlen) % QUEUE_CAP];
    p->tick = tick;
    p->len = (uint16_t)len;
    memcpy(p->data, data, (size_t)len);
    s->qlen++;
    feed_due(s);
}

/* One read from the transport; returns the tp_read status. */
static int read_once(recv_state *s, int timeout_ms)
{
    static uint8_t buf[MBC_BS_MAX_PACKET];
    int r = tp_read(s->tp, buf, sizeof buf, timeout_ms);
    if (r > 0)
        on_packet(s, buf, r);
    else if (r == TP_EOF)
        s->eof = 1;
    else if (r == TP_ERROR)
        fail(s, s->tp->err.code, "", s->tp->err.msg);
    return r;
}

/* ---- status ------------------------------------------------------------- */

static uint32_t crc32_frame(const uint8_t *p, size_t n)
{
    uint32_t c = 0xFFFFFFFFu;
    size_t i;
    int k;
    for (i = 0; i < n; i++) {
        c ^= p[i];
        for (k = 0; k < 8; k++)
            c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return ~c;
}

static double loss_pct(const recv_state *s)
{
    uint64_t all = s->rx_packets + s->seq_lost;
    return all ? 100.0 * (double)s->seq_lost / (double)all : 0.0;
}

static void status(recv_state *s, int64_t now)
{
    mbc_decoder_stats st;
    double dt = (double)(now - s->status_ms) / 1000.0;
    int tty = isatty(STDERR_FILENO);
    if (s->o.quiet || now - s->status_ms < 1000)
        return;
    mbc_decoder_get_stats(s->d, &st);
    fprintf(stderr, "%smbc-recv: %.1f s | packets %llu (%u rejected) | lost %llu (%.1f %%) | %.0f bit/s | "
            "%.1f fps | frame %llu%s", tty ? "\r" : "", (double)(now - s->t0_ms) / 1000.0,
            (unsigned long long)s->rx_packets, st.rejected, (unsigned long long)s->seq_lost, loss_pct(s),
            (double)(st.bytes - s->status_bytes) * 8.0 / dt, (double)(s->frames_out - s->status_frames) / dt,
            (unsigned long long)s->frames_out, tty ? "\033[K" : "\n");
    s->status_shown = tty;
    s->status_ms = now;
    s->status_bytes = st.bytes;
    s->status_frames = s->frames_out;
}

static void summary(recv_state *s)
{
    mbc_decoder_stats st;
    unsigned fps = mbc_decoder_fps(s->d);
    mbc_decoder_get_stats(s->d, &st);
    if (s->status_shown)
        fputc('\n', stderr);
    fprintf(stderr, "mbc-recv: summary: %s%s%llu frames at %u fps, %llu packets received (%u accepted, %u rejected), "
            "lost %llu (%.1f %%), %llu bytes skipped, %llu bytes: %.0f bit/s, final frame crc32 %08x\n",
            s->signal_seen ? (s->signal_seen == SIGINT ? "stopped by SIGINT, " : "stopped by SIGTERM, ") : "",
            s->fatal ? "failed, " : "", (unsigned long long)s->frames_out, fps, (unsigned long long)s->rx_packets,
            st.packets, st.rejected, (unsigned long long)s->seq_lost, loss_pct(s),
            (unsigned long long)(s->tp ? s->tp->stats.skipped : 0), (unsigned long long)s->rx_bytes,
            st.frames ? (double)st.bytes * 8.0 * fps / st.frames : 0.0,
            crc32_frame(s->frame, (size_t)s->o.w * s->o.h * 3));
}

/* ---- local controls ----------------------------------------------------- */

static void controls(recv_state *s)
{
    int n;
    if (s->sdl) {
        out_sdl_event ev;
        while (out_sdl_poll(s->sdl, &ev) != SDL_ACT_NONE) {
            if (ev.action == SDL_ACT_QUIT)
                s->quit = 1;
            else if (ev.action == SDL_ACT_FEP && ev.arg < (int)s->model.fep_count)
                (void)ctl_fep(s->d, &s->model, ev.arg);
            else if (ev.action == SDL_ACT_NEUTRAL)
                (void)ctl_fep(s->d, &s->model, -1);
            else if (ev.action == SDL_ACT_TURN)
                (void)ctl_turn(s->d, ev.arg);
        }
    }
    for (n = gpio_button_poll(s->gpio, tp_now_ms()); n > 0; n--)
        (void)ctl_cycle(s->d, &s->model, &s->fep_cycle);
    gpio_link(s->gpio, s->last_packet_ms && tp_now_ms() - s->last_packet_ms < s->o.link_timeout_ms);
}

/* ---- set-up and the loop ------------------------------------------------ */

static int add_output(recv_state *s, recv_output *o, recv_err *e)
{
    if (!o) {
        fprintf(stderr, "mbc-recv: %s\n", e->msg);
        return e->code ? e->code : RECV_EIO;
    }
    s->out[s->nout++] = o;
    return 0;
}

static int setup(recv_state *s)
{
    recv_opts *o = &s->o;
    mbc_decoder_config cfg;
    recv_err e;
    size_t size;
    int rc;
    recv_err_clear(&e);
    if (host_load_model(o->model, &s->model, &s->model_buf) != MBC_OK)
        return RECV_EUSAGE;
    memset(&cfg, 0, sizeof cfg);
    cfg.width = (uint16_t)o->w;
    cfg.height = (uint16_t)o->h;
    cfg.band_lines = (uint16_t)o->band;
    cfg.format = MBC_PIX_RGB888;
    cfg.bilinear = (uint8_t)o->bilinear;
    cfg.tex_width = MBC_BS_TEX_MAX_W;
    cfg.tex_height = MBC_BS_TEX_MAX_H;
    cfg.fovy_deg = (uint8_t)o->fovy;
    size = mbc_decoder_size(&s->model, &cfg);
    s->dmem = size ? malloc(size) : NULL;
    s->frame = calloc((size_t)o->w * o->h, 3);
    s->q = malloc(sizeof(pkt) * QUEUE_CAP);
    if (!s->dmem || !s->frame || !s->q) {
        fprintf(stderr, "mbc-recv: %s: no decoder for %ux%u (out of memory or bad size)\n", o->model, o->w, o->h);
        return RECV_EIO;
    }
    if ((rc = mbc_decoder_init(&s->d, s->dmem, size, &s->model, &cfg)) != MBC_OK ||
        (rc = mbc_decoder_set_output(s->d, s->frame, NULL, (size_t)o->w * 3, 1, on_band, s)) != MBC_OK) {
        fprintf(stderr, "mbc-recv: decoder: %s\n", mbc_strerror(rc));
        return RECV_EIO;
    }
    /* outputs first (a window may take a moment), then GPIO, then the input */
    if ((o->fb && (rc = add_output(s, out_fb_open(o->fb, o->fb_geometry, o->w, o->h, &e), &e))) ||
        (o->sdl && (rc = add_output(s, s->sdl = out_sdl_open(o->w, o->h, o->sdl_scale,
                                                               "mbc-recv - 1-6 expressions, 0 neutral, arrows turn, q quits",
                                                               &e), &e))) ||
        (o->y4m && (rc = add_output(s, out_y4m_open(o->y4m, o->w, o->h, &e), &e))) ||
        (o->png_dir && (rc = add_output(s, out_png_dir_open(o->png_dir, o->w, o->h, &e), &e))) ||
        (o->last_png && (rc = add_output(s, out_png_last_open(o->last_png, o->w, o->h, &e), &e))))
        return rc;
    if (gpio_open(&s->gpio, &o->gpio, &e) != RECV_OK) {
        fprintf(stderr, "mbc-recv: %s\n", e.msg);
        return e.code;
    }
    o->usb_cfg.stop = &g_stop;
    s->tp = o->udp ? tp_open_udp(o->udp, &e) : o->usb ? tp_open_usb(&o->usb_cfg, &e) : tp_open_file(o->stream, &e);
    if (!s->tp) {
        fprintf(stderr, "mbc-recv: %s\n", e.msg);
        return e.code ? e.code : RECV_EIO;
    }
    fprintf(stderr, "mbc-recv: reading %s (%s)%s%s\n", s->tp->name, o->pace ? "paced" : "no pacing",
            gpio_button_mode(s->gpio) ? "; button: " : "", gpio_button_mode(s->gpio) ? gpio_button_mode(s->gpio) : "");
    return 0;
}

static void cleanup(recv_state *s)
{
    int i;
    tp_close(s->tp);
    gpio_close(s->gpio);
    for (i = s->nout - 1; i >= 0; i--)
        s->out[i]->close(s->out[i]);
    free(s->q);
    free(s->frame);
    free(s->dmem);
    free(s->model_buf);
}

static int64_t now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static void sleep_until_ns(int64_t t)
{
    struct timespec ts;
    ts.tv_sec = (time_t)(t / 1000000000);
    ts.tv_nsec = (long)(t % 1000000000);
    (void)clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);   /* EINTR: the loop looks at g_stop */
}

/* Frames still due at the end of the input: up to the last packet's tick
 * plus the tail (as mbc-dec), or --frames. */
static int finished(recv_state *s)
{
    uint32_t tail = (uint32_t)((uint64_t)s->o.tail_ms * mbc_decoder_fps(s->d) / 1000u);
    if (s->holding)
        return 0;
    if (s->o.frames)
        return s->frames_out >= (uint64_t)s->o.frames;
    return s->eof && s->qlen == 0 && anim_frame(s) >= s->last_tick + tail + 1;
}

static void loop(recv_state *s)
{
    int64_t deadline = 0;
    s->t0_ms = s->status_ms = tp_now_ms();
    s->in_stream = 0;
    if (s->sdl || s->o.fb)
        show(s);                /* the head at rest until the stream starts */
    s->in_stream = 1;
    while (!s->fatal) {
        int64_t period = 1000000000 / (int64_t)mbc_decoder_fps(s->d);
        controls(s);
        status(s, tp_now_ms());
        if (s->quit)
            break;
        if (g_stop) {
            int first = !s->signal_seen;
            s->signal_seen = s->signal_seen ? s->signal_seen : (int)g_stop;
            g_stop = 0;
            if (s->o.pace || s->eof || !first)
                break;
            /* --no-pace: a signal ends the input; what has arrived is decoded
             * and the tail rendered (a second signal stops at once) */
            while (!s->fatal && s->rx_packets < DRAIN_MAX && read_once(s, 0) > 0)
                ;
            s->eof = 1;
            s->o.hold = 0;
            continue;
        }
        if (finished(s)) {
            if (!s->o.hold)
                break;
            /* --hold: keep the live outputs going, at the frame rate */
            s->holding = 1;
            s->in_stream = 0;
            s->eof = 1;
            s->o.pace = 1;
            fprintf(stderr, "mbc-recv: end of the stream; holding the picture (q in the window, or Ctrl-C, quits)\n");
            continue;
        }
        if (!s->o.pace) {
            if (s->eof)
                run_frame(s);
            else
                (void)read_once(s, 100);
            continue;
        }
        if (!s->started && !s->eof) {
            if (read_once(s, s->sdl ? 20 : 100) > 0)
                deadline = now_ns();
            continue;
        }
        if (deadline == 0)
            deadline = now_ns();
        if (now_ns() >= deadline) {
            run_frame(s);
            deadline += period;
            if (now_ns() - deadline > BEHIND_FRAMES * period)
                deadline = now_ns() + period;   /* far behind (a stall): restart the clock */
            continue;
        }
        /* until the deadline: packets (a file or pipe waits while the queue
         * is full; datagrams and USB do not), then the exact instant */
        {
            int64_t left_ms = (deadline - now_ns()) / 1000000;
            if (!s->eof && (s->qlen < QUEUE_CAP || !s->tp->holds) && left_ms > 0)
                (void)read_once(s, (int)left_ms);
            else
                sleep_until_ns(deadline);
        }
    }
}

int main(int argc, char **argv)
{
    static recv_state s;
    struct sigaction sa;
    int rc = recv_parse_args(argc, argv, &s.o);
    if (rc)
        return rc == 1 ? 0 : RECV_EUSAGE;
    /* no SA_RESTART: a signal interrupts poll() and sleeps, the loop sees g_stop */
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sa.sa_handler = SIG_IGN;
    sigaction(SIGPIPE, &sa, NULL);      /* a closed stdout is a write error, not a kill */
    if ((rc = setup(&s)) == 0) {
        loop(&s);
        summary(&s);
        rc = s.fatal;
    }
    cleanup(&s);
    return rc;
}
