/* Bits per event of AU streams through the writer (`make bitstream-bench`):
 * a synthetic 60 s track of smoothly moving AUs on the generic head, and
 * the shared OpenFace track (shared/data/openface_AU_AMHUSE_10_3.txt, AU
 * intensities 0..5 at 20 fps) mapped onto the model's AUs by name. A
 * simple sender emits an event when an AU moved by at least the threshold
 * since it was last sent, with a duration up to that instant. Host only. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bs_testlib.h"

#define MAX_FRAMES 2000

typedef struct track {
    uint32_t frames, frame_ms;
    uint32_t au_count;
    double v[MAX_FRAMES][MBC_MODEL_MAX_AUS];   /* extension, percent */
} track;

static void null_out(void *user, const uint8_t *p, size_t n)
{
    (void)user;
    (void)p;
    (void)n;
}

static void synthetic(const mbc_model *m, track *t)
{
    uint32_t a, f;
    srand(7);
    t->frames = 60 * 25;
    t->frame_ms = 40;
    t->au_count = m->au_count;
    for (a = 0; a < m->au_count; a++) {
        mbc_au_info au;
        double period = 1.0 + 3.0 * rand() / RAND_MAX, phase = 6.28 * rand() / RAND_MAX;
        double amp = (0.2 + 0.6 * rand() / RAND_MAX) * (au.max_pct - au.stationary_pct);
        mbc_model_au(m, a, &au);
        amp = (0.2 + 0.6 * rand() / RAND_MAX) * (au.max_pct - au.stationary_pct);
        for (f = 0; f < t->frames; f++) {
            double s = sin(6.283 * f * 0.04 / period + phase);
            t->v[f][a] = au.stationary_pct + (s > 0 ? amp * s * s : 0);
        }
    }
}

/* OpenFace AUxx_r columns -> the model's AUxx[LRC] (both sides of a pair). */
static int openface(const mbc_model *m, track *t)
{
    char path[512], line[4096], *tok;
    const char *p = tu_shared_path("data/openface_AU_AMHUSE_10_3.txt", path, sizeof path);
    FILE *fp = p ? fopen(p, "r") : NULL;
    int col_au[64], ncol = 0, c;
    uint32_t a;
    if (!fp)
        return -1;
    if (!fgets(line, sizeof line, fp))
        return -1;
    for (tok = strtok(line, ","); tok; tok = strtok(NULL, ",")) {
        while (*tok == ' ')
            tok++;
        col_au[ncol] = -1;
        if (strncmp(tok, "AU", 2) == 0 && strstr(tok, "_r"))
            col_au[ncol] = atoi(tok + 2);
        ncol++;
    }
    t->frames = 0;
    t->frame_ms = 50;
    t->au_count = m->au_count;
    while (t->frames < MAX_FRAMES && fgets(line, sizeof line, fp)) {
        double vals[64];
        for (c = 0, tok = strtok(line, ","); tok && c < 64; tok = strtok(NULL, ","), c++)
            vals[c] = atof(tok);
        for (a = 0; a < m->au_count; a++) {
            mbc_au_info au;
            double v = 0;
            mbc_model_au(m, a, &au);
            for (c = 0; c < ncol; c++) {
                char want[8];
                size_t n;
                if (col_au[c] < 0)
                    continue;
                n = (size_t)snprintf(want, sizeof want, "AU%d", col_au[c]);
                if (strncmp(au.name, want, n) == 0 &&
                    (au.name[n] == 0 || au.name[n] == 'L' || au.name[n] == 'R' || au.name[n] == 'C'))
                    v = vals[c] / 5.0;
            }
            t->v[t->frames][a] = au.stationary_pct + v * (au.max_pct - au.stationary_pct);
        }
        t->frames++;
    }
    fclose(fp);
    return 0;
}

static void run(const char *name, const mbc_model *m, const track *t, uint32_t max_packet, uint8_t step_q4,
                double thr_pct)
{
    mbc_bsw_config c;
    mbc_bsw *w;
    mbc_bsw_stats st;
    double last[MBC_MODEL_MAX_AUS];
    uint32_t last_f[MBC_MODEL_MAX_AUS], f, a;
    double secs = t->frames * t->frame_ms / 1000.0;
    mbc_bsw_default_config(&c, m);
    c.fps = (uint8_t)(1000 / t->frame_ms);
    c.max_packet = max_packet;
    c.au_step_q4 = step_q4;
    w = mbc_bsw_new(&c, null_out, NULL);
    for (a = 0; a < t->au_count; a++) {
        mbc_au_info au;
        mbc_model_au(m, a, &au);
        last[a] = au.stationary_pct;
        last_f[a] = 0;
    }
    for (f = 0; f < t->frames; f++)
        for (a = 0; a < t->au_count; a++)
            if (fabs(t->v[f][a] - last[a]) >= thr_pct) {
                mbc_face_event e;
                uint32_t d = f - last_f[a] > 12 ? 12 : f - last_f[a];
                memset(&e, 0, sizeof e);
                e.start_ms = (f - d) * t->frame_ms;
                e.duration_ms = d * t->frame_ms;
                e.kind = MBC_FACE_AU;
                e.index = (uint16_t)a;
                e.value_q16 = (mbc_q16_t)lround(t->v[f][a] * 65536);
                /* starts must not go backwards: start at the last event's */
                if (mbc_bsw_face(w, &e) == MBC_EVALUE) {
                    e.start_ms = f * t->frame_ms;
                    e.duration_ms = t->frame_ms;
                    if (mbc_bsw_face(w, &e) != MBC_OK)
                        continue;
                }
                last[a] = t->v[f][a];
                last_f[a] = f;
            }
    mbc_bsw_flush(w);
    mbc_bsw_get_stats(w, &st);
    printf("%-10s %4u B  step %4.2f%%  thr %3.1f%%  %6u ev %6.1f ev/s  %5.2f payload bits/ev  %5.2f bits/ev "
           "total  %6.0f bit/s  (%u packets, %u refreshes)\n",
           name, max_packet, step_q4 / 16.0, thr_pct, st.events, st.events / secs,
           8.0 * (st.bytes - st.overhead_bytes) / (st.events ? st.events : 1),
           8.0 * st.bytes / (st.events ? st.events : 1), 8.0 * st.bytes / secs, st.packets, st.refreshes);
    mbc_bsw_free(w);
}

int main(void)
{
    static track t;
    tmodel tm;
    const uint32_t sizes[] = { 50, 100, 200 };
    const uint8_t steps[] = { 16, 32, 64 };
    unsigned i, k;
    if (tmodel_load(&tm, "generic_head.mbm") != 0) {
        fprintf(stderr, "bitstream_bench: generic_head.mbm not found (make models)\n");
        return 1;
    }
    synthetic(&tm.m, &t);
    for (i = 0; i < 3; i++)
        for (k = 0; k < 3; k++)
            run("synthetic", &tm.m, &t, sizes[i], steps[k], 2.0 * steps[k] / 16.0);
    if (openface(&tm.m, &t) == 0) {
        for (i = 0; i < 3; i++)
            for (k = 0; k < 3; k++)
                run("openface", &tm.m, &t, sizes[i], steps[k], 2.0 * steps[k] / 16.0);
    } else {
        printf("openface track not found in $MBC_SHARED: skipped\n");
    }
    tmodel_free(&tm);
    return 0;
}
