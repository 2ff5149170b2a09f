/* Animation engine (include/mbc/anim.h, SPEC 6.2 and 6.4) against the
 * double reference of tests/support/anim_ref.c, on the octahedron test model
 * (always built) and the generic head (tests skip when it is absent):
 *   - every AU at its minimum and maximum (and clamped beyond), every FEP at
 *     several intensities, random mixes of AUs and random poses: deformed
 *     vertices, normals and screen coordinates (320x240, fovy 30, head about
 *     6 units in front of the camera) agree with the reference;
 *   - queue timing: an AU event over 0.5 s at 5, 24, 25, 30 and 60 fps
 *     reaches its destination exactly at its finish frame and not before;
 *     the return to rest when the queue runs out;
 *   - L/R symmetry of paired AUs on the mirror-symmetric generic head;
 *   - 100,000 frames of back-to-back random events: no overflow, every
 *     extension and pose component on the reference schedule, exactly on
 *     its destination at each finish frame, and the rest mesh bit for bit
 *     when the queues run out.
 *
 * Tolerances (docs/animation.md, "Tolerances"; LSB = 2^-16 model units):
 *   deformed positions (model space)   <= 32 LSB  (4.9e-4 units)
 *   normals |n - n_ref| (Q2.14 vs ref) <= 0.01 (ref from ref positions),
 *                                      <= 0.004 (ref from the engine's positions)
 *   screen x, y                        <= 1/16 pixel
 *   screen z16                         <= 20 (of 0..65535)
 *   extension during a transition      <= 1 + 0.37 N LSB of percent Q16.16 from
 *                                         the linear schedule (N frames long: eq
 *                                         6.1 with one integer division a frame
 *                                         lags it by at most m ln(N/m) <= N/e LSB,
 *                                         m frames before the end); exact at rest
 *                                         and at every finish frame
 *   pose component during a transition < 1 unit (binary angle or Q16.16)
 *   L/R mirror of displacements        <= 8 LSB */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <cmocka.h>

#include "mbc/anim.h"
#include "mbc/error.h"
#include "mbc/model.h"
#include "mbc/transform.h"
#include "support/anim_ref.h"
#include "support/testutil.h"

#define LSB (1.0 / 65536.0)
#define TOL_POS_LSB 32.0
#define TOL_NRM 0.01
#define TOL_NRM_SELF (1.0 / 256.0)
#define TOL_SCREEN_PX (1.0 / 16.0)
#define TOL_Z16 20.0
#define TOL_EXT_LSB(n) (1.0 + 0.37 * (double)(n))
#define TOL_SYM_LSB 8.0
#define HOLD_FOREVER 100000000u /* ms: keeps the facial queue busy for the whole test */

/* ---- Random numbers --------------------------------------------------------- */
static uint32_t rng = 0x9E3779B9u;
static uint32_t rnd(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 17;
    rng ^= rng << 5;
    return rng;
}
static int32_t rnd_range(int32_t lo, int32_t hi) { return lo + (int32_t)(rnd() % (uint32_t)(hi - lo + 1)); }

/* ---- Fixture: a model, a template engine, reference buffers --------------- */
typedef struct fixture {
    const char *file;
    uint8_t *data;
    size_t len;
    mbc_model m;
    size_t size;
    mbc_anim *a, *tmpl;
    uint32_t fps;
    double *rest, *ref, *refn, *engp, *engn, *ext;
    double *ring_len, *ring_sum;      /* per vertex: sum of face edge lengths, |sum of cross products| */
    mbc_persp persp;
    ar_persp rpersp;
} fixture;

typedef struct stats {
    double pos, nrm, nrm_self, scr, z16;
    long cases, vertices, failures;
} stats;

/* Copies of the fixtures still open (their heap blocks), freed by the
 * teardown when an assertion ends a test early (the fixture itself lived on
 * that test's stack). */
static fixture open_fixtures[4];
static int open_used[4];

static void fixture_close(fixture *f);

/* Per-test scratch memory, freed by the teardown even when a test fails. */
static void *scratch_ptrs[8];

static void *scratch(size_t n)
{
    size_t i;
    for (i = 0; i < sizeof scratch_ptrs / sizeof scratch_ptrs[0] && scratch_ptrs[i]; i++)
        ;
    assert_true(i < sizeof scratch_ptrs / sizeof scratch_ptrs[0]);
    scratch_ptrs[i] = malloc(n ? n : 1);
    assert_non_null(scratch_ptrs[i]);
    return scratch_ptrs[i];
}

static int teardown(void **state)
{
    size_t i;
    (void)state;
    for (i = 0; i < 4; i++)
        if (open_used[i]) {
            fixture copy = open_fixtures[i];
            fixture_close(&copy);
        }
    for (i = 0; i < sizeof scratch_ptrs / sizeof scratch_ptrs[0]; i++) {
        free(scratch_ptrs[i]);
        scratch_ptrs[i] = NULL;
    }
    return 0;
}

static int fixture_open(fixture *f, const char *file, uint32_t fps)
{
    char path[512];
    uint32_t n;
    memset(f, 0, sizeof *f);
    f->file = file;
    f->data = tu_read_file(tu_model_path(file, path, sizeof path), &f->len);
    if (!f->data)
        return 0;
    if (mbc_model_load(&f->m, f->data, f->len, 0) != MBC_OK) {
        free(f->data);
        fail_msg("%s does not load", path);
    }
    n = f->m.vertex_count;
    f->size = mbc_anim_size(n, f->m.triangle_count);
    assert_true(f->size > 0);
    f->a = malloc(f->size);
    f->tmpl = malloc(f->size);
    f->rest = malloc(3 * n * sizeof(double));
    f->ref = malloc(3 * n * sizeof(double));
    f->refn = malloc(3 * n * sizeof(double));
    f->ring_len = malloc(n * sizeof(double));
    f->ring_sum = malloc(n * sizeof(double));
    f->engp = malloc(3 * n * sizeof(double));
    f->engn = malloc(3 * n * sizeof(double));
    f->ext = malloc((f->m.au_count + 1) * sizeof(double));
    {
        size_t i;
        for (i = 0; i < 4 && open_used[i]; i++)
            ;
        assert_true(i < 4);
        open_fixtures[i] = *f; /* all heap blocks are allocated by now */
        open_used[i] = 1;
    }
    assert_true(f->a && f->tmpl && f->rest && f->ref && f->refn && f->engp && f->engn && f->ext);
    f->fps = fps;
    assert_int_equal(mbc_anim_init(f->tmpl, f->size, &f->m, fps), MBC_OK);
    ar_rest_mesh(&f->m, f->rest);
    assert_int_equal(mbc_persp_init_fovy(&f->persp, MBC_Q16(4), MBC_Q16(9), MBC_ANGLE_DEG(30, 1), 320, 240), MBC_OK);
    ar_persp_init_fovy(&f->rpersp, 4.0, 9.0, MBC_ANGLE_DEG(30, 1), 320, 240);
    return 1;
}

static void fixture_close(fixture *f)
{
    size_t i;
    for (i = 0; i < 4; i++)
        if (open_used[i] && open_fixtures[i].data == f->data)
            open_used[i] = 0;
    free(f->data);
    free(f->a);
    free(f->tmpl);
    free(f->rest);
    free(f->ref);
    free(f->refn);
    free(f->ring_len);
    free(f->ring_sum);
    free(f->engp);
    free(f->engn);
    free(f->ext);
    memset(f, 0, sizeof *f);
}

/* A fresh engine: a copy of the template (anim.h: a memcpy is an independent engine). */
static mbc_anim *fresh(fixture *f)
{
    memcpy(f->a, f->tmpl, f->size);
    return f->a;
}

static int open_or_skip(fixture *f, const char *file, uint32_t fps)
{
    if (fixture_open(f, file, fps))
        return 1;
    printf("# %s absent: skipped\n", file);
    return 0;
}

static void random_pose(mbc_pose *p)
{
    p->rot[0] = rnd_range(MBC_ANGLE_DEG(-30, 1), MBC_ANGLE_DEG(30, 1));
    p->rot[1] = rnd_range(MBC_ANGLE_DEG(-45, 1), MBC_ANGLE_DEG(45, 1));
    p->rot[2] = rnd_range(MBC_ANGLE_DEG(-20, 1), MBC_ANGLE_DEG(20, 1));
    p->translate_q16[0] = rnd_range(-MBC_Q16_FRAC(3, 10), MBC_Q16_FRAC(3, 10));
    p->translate_q16[1] = rnd_range(-MBC_Q16_FRAC(3, 10), MBC_Q16_FRAC(3, 10));
    p->translate_q16[2] = rnd_range(-MBC_Q16_FRAC(2, 10), MBC_Q16_FRAC(2, 10));
    p->scale_q16 = rnd_range(MBC_Q16_FRAC(85, 100), MBC_Q16_FRAC(115, 100));
}

static void random_camera(mbc_camera *c)
{
    c->eye_q16[0] = rnd_range(-MBC_Q16_FRAC(2, 10), MBC_Q16_FRAC(2, 10));
    c->eye_q16[1] = rnd_range(-MBC_Q16_FRAC(2, 10), MBC_Q16_FRAC(2, 10));
    c->eye_q16[2] = MBC_Q16(6) + rnd_range(-MBC_Q16_FRAC(2, 10), MBC_Q16_FRAC(2, 10));
    c->yaw = rnd_range(MBC_ANGLE_DEG(-3, 1), MBC_ANGLE_DEG(3, 1));
    c->pitch = rnd_range(MBC_ANGLE_DEG(-3, 1), MBC_ANGLE_DEG(3, 1));
}

static double dist3(const double *a, const double *b)
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

/* Per vertex: the summed edge lengths of its faces and the length of the
 * sum of their cross products (what the normal is made of), from the
 * reference positions; refn is used as scratch for the sums. */
static void ring_condition(const mbc_model *m, const double *p, double *len, double *sum, double *scratch)
{
    uint32_t t, v, k;
    for (v = 0; v < 3u * m->vertex_count; v++)
        scratch[v] = 0.0;
    for (v = 0; v < m->vertex_count; v++)
        len[v] = 0.0;
    for (t = 0; t < m->triangle_count; t++) {
        uint16_t c[3];
        double e1[3], e2[3], cr[3], l;
        mbc_model_triangle(m, t, c);
        for (k = 0; k < 3; k++) {
            e1[k] = p[3 * c[1] + k] - p[3 * c[0] + k];
            e2[k] = p[3 * c[2] + k] - p[3 * c[0] + k];
        }
        cr[0] = e1[1] * e2[2] - e1[2] * e2[1];
        cr[1] = e1[2] * e2[0] - e1[0] * e2[2];
        cr[2] = e1[0] * e2[1] - e1[1] * e2[0];
        l = dist3(p + 3 * c[0], p + 3 * c[1]) + dist3(p + 3 * c[1], p + 3 * c[2]) + dist3(p + 3 * c[2], p + 3 * c[0]);
        for (v = 0; v < 3; v++) {
            len[c[v]] += l;
            for (k = 0; k < 3; k++)
                scratch[3 * c[v] + k] += cr[k];
        }
    }
    for (v = 0; v < m->vertex_count; v++)
        sum[v] = sqrt(scratch[3 * v] * scratch[3 * v] + scratch[3 * v + 1] * scratch[3 * v + 1] +
                      scratch[3 * v + 2] * scratch[3 * v + 2]);
}

/* Deform with the engine, then compare positions, normals and the screen
 * positions under `pose` (the engine's own pose when NULL) and a random
 * camera with the reference fed the engine's extensions. `what` names the
 * case in a failure message. */
static void check_state(fixture *f, mbc_anim *a, const mbc_pose *pose_in, stats *st, const char *what)
{
    const mbc_model *m = &f->m;
    const mbc_q16_t *pos;
    const int16_t *nrm;
    uint32_t i, v, n = m->vertex_count;
    mbc_pose pose;
    mbc_camera cam;
    mbc_mat4 pm, vw, vm;
    ar_mat4 rpm, rvw, rvm;
    double pos_e = 0.0, nrm_e = 0.0, self_e = 0.0, scr_e = 0.0, z_e = 0.0, case_eps = 0.0;
    uint32_t worst_v = 0;

    for (i = 0; i < m->au_count; i++)
        f->ext[i] = ar_q16(mbc_anim_au_extension(a, i));
    ar_deform(m, f->rest, f->ext, f->ref);
    ar_normals(m, f->ref, f->refn);
    mbc_anim_deform(a);
    pos = mbc_anim_positions(a);
    nrm = mbc_anim_normals_q14(a);
    for (i = 0; i < 3 * n; i++)
        f->engp[i] = ar_q16(pos[i]);
    ar_normals(m, f->engp, f->engn);
    ring_condition(m, f->ref, f->ring_len, f->ring_sum, f->refn);
    ar_normals(m, f->ref, f->refn);          /* refn was the scratch above */
    for (v = 0; v < n; v++)
        case_eps = fmax(case_eps, dist3(f->engp + 3 * v, f->ref + 3 * v));
    if (pose_in)
        pose = *pose_in;
    else
        mbc_anim_pose(a, &pose);
    random_camera(&cam);
    mbc_pose_matrix(&pose, &pm);
    mbc_camera_matrix(&cam, &vw);
    mbc_mat4_mul(&vw, &pm, &vm);
    ar_pose_matrix(&pose, &rpm);
    ar_camera_matrix(&cam, &rvw);
    ar_mul(&rvw, &rpm, &rvm);
    for (v = 0; v < n; v++) {
        double e = dist3(f->engp + 3 * v, f->ref + 3 * v) / LSB, en[3], scr[3];
        mbc_q16_t eye[3], x, y;
        uint16_t z;
        int k;
        if (e > pos_e) {
            pos_e = e;
            worst_v = v;
        }
        for (k = 0; k < 3; k++)
            en[k] = (double)nrm[3 * v + k] / 16384.0;
        if (f->refn[3 * v] != 0.0 || f->refn[3 * v + 1] != 0.0 || f->refn[3 * v + 2] != 0.0) {
            /* Against the reference, a normal also carries the position
             * error of its ring, divided by how well the ring defines a
             * normal: to first order |dn| <= 2 |d(sum of face cross
             * products)| / |sum| <= 4 eps (sum of the faces' edge lengths)
             * / |sum| (eps: the worst position error). Folded rings (lips
             * pressed together) have a small |sum|. That is allowed on top
             * of TOL_NRM; the normal computation itself is checked without
             * it against the engine's own positions (self). */
            double cond = 4.0 * case_eps * f->ring_len[v] / fmax(f->ring_sum[v], 1e-300);
            nrm_e = fmax(nrm_e, dist3(en, f->refn + 3 * v) - cond);
            self_e = fmax(self_e, dist3(en, f->engn + 3 * v));
        }
        if (ar_screen(&rvm, &f->rpersp, f->ref + 3 * v, scr) != 0)
            continue; /* nearer than the view plane (not with these poses) */
        mbc_mat4_apply(&vm, pos + 3 * v, eye);
        assert_int_equal(mbc_project(&f->persp, eye, &x, &y, &z), MBC_OK);
        scr_e = fmax(scr_e, fmax(fabs(ar_q16(x) - scr[0]), fabs(ar_q16(y) - scr[1])));
        z_e = fmax(z_e, fabs((double)z - scr[2]));
        st->vertices++;
    }
    st->cases++;
    if ((pos_e > TOL_POS_LSB || nrm_e > TOL_NRM || self_e > TOL_NRM_SELF || scr_e > TOL_SCREEN_PX || z_e > TOL_Z16) &&
        st->failures++ < 5) { /* the first few cases out of bounds, to see which */
        fprintf(stderr,
                "%s, %s: position error %.2f LSB at vertex %u (engine %.6f %.6f %.6f, ref %.6f %.6f %.6f), normal %.5f "
                "(self %.5f), screen %.5f px, z16 %.2f\n",
                f->file, what, pos_e, (unsigned)worst_v, f->engp[3 * worst_v], f->engp[3 * worst_v + 1],
                f->engp[3 * worst_v + 2], f->ref[3 * worst_v], f->ref[3 * worst_v + 1], f->ref[3 * worst_v + 2], nrm_e,
                self_e, scr_e, z_e);
    }
    st->pos = fmax(st->pos, pos_e);
    st->nrm = fmax(st->nrm, nrm_e);
    st->nrm_self = fmax(st->nrm_self, self_e);
    st->scr = fmax(st->scr, scr_e);
    st->z16 = fmax(st->z16, z_e);
}

static void report(const fixture *f, const char *what, const stats *st)
{
    printf("# %s, %s: %ld cases, %ld vertices: max position %.2f LSB (bound %.0f), normal beyond its ring conditioning %.5f (bound %.3f), "
           "normal vs own positions %.5f (bound %.3f), screen %.5f px (bound %.4f), z16 %.2f (bound %.0f)\n",
           f->file, what, st->cases, st->vertices, st->pos, TOL_POS_LSB, st->nrm, TOL_NRM, st->nrm_self, TOL_NRM_SELF,
           st->scr, TOL_SCREEN_PX, st->z16, TOL_Z16);
    assert_true(st->cases > 0);
    assert_true(st->pos <= TOL_POS_LSB);
    assert_true(st->nrm <= TOL_NRM);
    assert_true(st->nrm_self <= TOL_NRM_SELF);
    assert_true(st->scr <= TOL_SCREEN_PX);
    assert_true(st->z16 <= TOL_Z16);
}

static mbc_face_event au_event(uint32_t au, mbc_q16_t value, uint32_t start, uint32_t dur, uint32_t hold)
{
    mbc_face_event e;
    memset(&e, 0, sizeof e);
    e.kind = MBC_FACE_AU;
    e.index = (uint16_t)au;
    e.value_q16 = value;
    e.start_ms = start;
    e.duration_ms = dur;
    e.hold_ms = hold;
    return e;
}

static mbc_face_event fep_event(uint32_t fep, mbc_q16_t intensity, uint32_t start, uint32_t dur, uint32_t hold)
{
    mbc_face_event e = au_event(fep, intensity, start, dur, hold);
    e.kind = MBC_FACE_FEP;
    return e;
}

static mbc_q16_t au_min(const mbc_model *m, uint32_t i)
{
    mbc_au_info au;
    mbc_model_au(m, i, &au);
    return au.min_pct * 65536;
}
static mbc_q16_t au_max(const mbc_model *m, uint32_t i)
{
    mbc_au_info au;
    mbc_model_au(m, i, &au);
    return au.max_pct * 65536;
}
static mbc_q16_t au_stat(const mbc_model *m, uint32_t i)
{
    mbc_au_info au;
    mbc_model_au(m, i, &au);
    return au.stationary_pct * 65536;
}

/* ---- Arguments, queues, rest -------------------------------------------- */
static void test_init_and_queues(void **state)
{
    fixture f;
    mbc_anim *a;
    mbc_face_event e;
    mbc_motion_event me;
    const mbc_q16_t *pos;
    uint32_t i;
    int k;
    (void)state;
    assert_true(fixture_open(&f, "octa.mbm", 25));
    assert_int_equal(mbc_anim_size(MBC_MODEL_MAX_VERTICES + 1u, 10), 0);
    assert_int_equal(mbc_anim_init(NULL, f.size, &f.m, 25), MBC_EINVAL);
    assert_int_equal(mbc_anim_init(f.a, f.size, NULL, 25), MBC_EINVAL);
    assert_int_equal(mbc_anim_init(f.a, f.size, &f.m, 4), MBC_EINVAL);
    assert_int_equal(mbc_anim_init(f.a, f.size, &f.m, 61), MBC_EINVAL);
    /* the exact size for the model, and the bound for any model of its size */
    assert_true(mbc_anim_size_for(&f.m) > 0 && mbc_anim_size_for(&f.m) <= f.size);
    assert_int_equal(mbc_anim_size_for(NULL), 0);
    assert_int_equal(mbc_anim_init(f.a, mbc_anim_size_for(&f.m) - 1, &f.m, 25), MBC_ESMALL);
    assert_int_equal(mbc_anim_init(f.a, mbc_anim_size_for(&f.m), &f.m, 25), MBC_OK);
    assert_int_equal(mbc_anim_init(f.a, f.size, &f.m, 5), MBC_OK);
    assert_int_equal(mbc_anim_init(f.a, f.size, &f.m, 60), MBC_OK);

    a = fresh(&f);
    assert_int_equal(mbc_anim_frame(a), 0);
    assert_true(mbc_anim_at_rest(a));
    for (i = 0; i < f.m.au_count; i++)
        assert_int_equal(mbc_anim_au_extension(a, i), au_stat(&f.m, i));
    mbc_anim_deform(a);
    pos = mbc_anim_positions(a);
    for (i = 0; i < f.m.vertex_count; i++) {
        int32_t p[3];
        mbc_model_vertex(&f.m, i, p);
        assert_memory_equal(pos + 3 * i, p, sizeof p);
    }
    /* bad events are refused */
    e = au_event(f.m.au_count, MBC_Q16(100), 0, 0, 0);
    assert_true(mbc_anim_push_face(a, &e) < 0);
    e = fep_event(f.m.fep_count, MBC_Q16(100), 0, 0, 0);
    assert_true(mbc_anim_push_face(a, &e) < 0);
    /* the queue holds MBC_ANIM_QUEUE_LEN entries in start order */
    for (k = 0; k < MBC_ANIM_QUEUE_LEN - 2; k++) {
        e = au_event(0, MBC_Q16(100), 1000u + 10u * (uint32_t)k, 0, 0);
        assert_int_equal(mbc_anim_push_face(a, &e), MBC_OK);
    }
    e = au_event(0, MBC_Q16(100), 999, 0, 0);      /* earlier: inserted first */
    assert_int_equal(mbc_anim_push_face(a, &e), MBC_OK);
    e = au_event(0, MBC_Q16(100), 1300, 0, 0); /* the same start as the last one is fine */
    assert_int_equal(mbc_anim_push_face(a, &e), MBC_OK);
    e = au_event(0, MBC_Q16(100), 5000, 0, 0);     /* full, and it would be the latest */
    assert_int_equal(mbc_anim_push_face(a, &e), MBC_ESMALL);
    {
        /* a corrupt far-future entry is evicted by an earlier event once the queue is full */
        mbc_anim *b = malloc(f.size);
        memcpy(b, a, f.size);
        e = au_event(1, MBC_Q16(100), 1001, 0, 0);
        assert_int_equal(mbc_anim_push_face(b, &e), MBC_OK);
        free(b);
    }
    memset(&me, 0, sizeof me);
    mbc_pose_identity(&me.from);
    mbc_pose_identity(&me.to);
    me.mask = MBC_MOTION_ROT_Y;
    for (k = 0; k < MBC_ANIM_QUEUE_LEN; k++) {
        me.start_ms = 100u * (uint32_t)k;
        assert_int_equal(mbc_anim_push_motion(a, &me), MBC_OK);
    }
    me.start_ms = 99999;
    assert_int_equal(mbc_anim_push_motion(a, &me), MBC_ESMALL);
    assert_false(mbc_anim_at_rest(a));
    /* cleared queues: nothing starts, the state stays */
    mbc_anim_clear_queues(a);
    assert_true(mbc_anim_at_rest(a));
    for (k = 0; k < 100; k++)
        mbc_anim_step(a);
    assert_int_equal(mbc_anim_frame(a), 100);
    assert_true(mbc_anim_at_rest(a));
    for (i = 0; i < f.m.au_count; i++)
        assert_int_equal(mbc_anim_au_extension(a, i), au_stat(&f.m, i));
    /* set_rest argument checks */
    assert_true(mbc_anim_set_rest(a, NULL, f.m.vertex_count) < 0);
    {
        mbc_q16_t *xyz = scratch(3 * f.m.vertex_count * sizeof *xyz);
        memset(xyz, 0, 3 * f.m.vertex_count * sizeof *xyz);
        assert_true(mbc_anim_set_rest(a, xyz, f.m.vertex_count + 1) < 0);
    }
    fixture_close(&f);
}

static void check_rest(const char *file)
{
    fixture f;
    stats st;
    mbc_pose id;
    if (!open_or_skip(&f, file, 25)) {
        skip();
        return;
    }
    memset(&st, 0, sizeof st);
    mbc_pose_identity(&id);
    check_state(&f, fresh(&f), &id, &st, "rest");
    /* rest positions are the model's, bit for bit */
    assert_true(st.pos == 0.0);
    report(&f, "rest mesh", &st);
    fixture_close(&f);
}
static void test_rest_octa(void **state) { (void)state; check_rest("octa.mbm"); }
static void test_rest_head(void **state) { (void)state; check_rest("generic_head.mbm"); }

/* ---- Every AU at min and max (and clamped), every FEP ---------------------- */
static void check_each_au(const char *file)
{
    fixture f;
    stats st;
    uint32_t i, j;
    int c;
    char what[64];
    if (!open_or_skip(&f, file, 25)) {
        skip();
        return;
    }
    memset(&st, 0, sizeof st);
    for (i = 0; i < f.m.au_count; i++) {
        mbc_au_info au;
        mbc_model_au(&f.m, i, &au);
        for (c = 0; c < 5; c++) {
            /* min, max, mid, and beyond both ends (clamped to the range) */
            mbc_q16_t want = c == 0 ? au_min(&f.m, i) : c == 1 ? au_max(&f.m, i)
                           : c == 2 ? (au_min(&f.m, i) + au_max(&f.m, i)) / 2 + 12345
                           : c == 3 ? au_max(&f.m, i) + MBC_Q16(50) : au_min(&f.m, i) - MBC_Q16(50);
            mbc_q16_t expect = c == 3 ? au_max(&f.m, i) : c == 4 ? au_min(&f.m, i) : want;
            mbc_anim *a = fresh(&f);
            mbc_face_event e = au_event(i, want, 0, 0, HOLD_FOREVER);
            mbc_pose pose;
            assert_int_equal(mbc_anim_push_face(a, &e), MBC_OK);
            mbc_anim_step(a); /* duration 0: there at the next frame */
            assert_int_equal(mbc_anim_au_extension(a, i), expect);
            for (j = 0; j < f.m.au_count; j++)
                if (j != i)
                    assert_int_equal(mbc_anim_au_extension(a, j), au_stat(&f.m, j));
            random_pose(&pose);
            snprintf(what, sizeof what, "%s at %.4f %%", au.name, ar_q16(expect));
            check_state(&f, a, &pose, &st, what);
        }
    }
    report(&f, "every AU at min, max, mid, clamped", &st);
    fixture_close(&f);
}
static void test_each_au_octa(void **state) { (void)state; check_each_au("octa.mbm"); }
static void test_each_au_head(void **state) { (void)state; check_each_au("generic_head.mbm"); }

static void check_each_fep(const char *file)
{
    static const int32_t intensities[] = { 100 * 65536, 50 * 65536, 25 * 65536, 0, 130 * 65536, -20 * 65536,
                                           33 * 65536 + 12345 };
    fixture f;
    stats st;
    uint32_t i, j, c;
    char what[64];
    double dst[MBC_MODEL_MAX_AUS];
    if (!open_or_skip(&f, file, 25)) {
        skip();
        return;
    }
    memset(&st, 0, sizeof st);
    assert_true(f.m.fep_count > 0);
    for (i = 0; i < f.m.fep_count; i++) {
        mbc_fep_info fep;
        mbc_model_fep(&f.m, i, &fep);
        for (c = 0; c < sizeof intensities / sizeof intensities[0]; c++) {
            mbc_anim *a = fresh(&f);
            mbc_face_event e;
            mbc_pose pose;
            /* start from a face that is not at rest: a FEP sets every AU */
            for (j = 0; j < f.m.au_count; j++) {
                e = au_event(j, au_max(&f.m, j), 0, 0, HOLD_FOREVER);
                assert_int_equal(mbc_anim_push_face(a, &e), MBC_OK);
            }
            mbc_anim_step(a);
            e = fep_event(i, intensities[c], 40, 0, HOLD_FOREVER); /* frame 1 */
            assert_int_equal(mbc_anim_push_face(a, &e), MBC_OK);
            mbc_anim_step(a);
            ar_fep_destinations(&f.m, i, ar_q16(intensities[c]), dst);
            for (j = 0; j < f.m.au_count; j++) {
                double got = ar_q16(mbc_anim_au_extension(a, j));
                /* exact for intensities that are multiples of 25 %; within 1 LSB otherwise */
                double tol = (intensities[c] % (25 * 65536)) == 0 ? 0.0 : LSB;
                if (fabs(got - dst[j]) > tol)
                    fprintf(stderr, "%s FEP %s at %.4f %%: AU %u extension %.6f, expected %.6f\n", file, fep.name,
                            ar_q16(intensities[c]), (unsigned)j, got, dst[j]);
                assert_true(fabs(got - dst[j]) <= tol);
            }
            random_pose(&pose);
            snprintf(what, sizeof what, "FEP %s at %.4f %%", fep.name, ar_q16(intensities[c]));
            check_state(&f, a, &pose, &st, what);
        }
    }
    report(&f, "every FEP at 7 intensities", &st);
    fixture_close(&f);
}
static void test_each_fep_octa(void **state) { (void)state; check_each_fep("octa.mbm"); }
static void test_each_fep_head(void **state) { (void)state; check_each_fep("generic_head.mbm"); }

/* ---- Random mixes of AUs, FEPs and motion, at random times --------------- */
static void random_motion(mbc_motion_event *me, uint32_t start)
{
    memset(me, 0, sizeof *me);
    random_pose(&me->from);
    random_pose(&me->to);
    me->mask = 1u + rnd() % 31u;
    me->start_ms = start;
    me->duration_ms = rnd() % 1200u;
}

static void check_random_mixes(const char *file, int cases)
{
    fixture f;
    stats st;
    int c;
    char what[64];
    if (!open_or_skip(&f, file, 30)) {
        skip();
        return;
    }
    memset(&st, 0, sizeof st);
    for (c = 0; c < cases; c++) {
        mbc_anim *a = fresh(&f);
        uint32_t t = 0, k, j, n = 1 + rnd() % 12, steps = 1 + rnd() % 60;
        mbc_motion_event me;
        for (k = 0; k < n; k++) {
            mbc_face_event e;
            t += rnd() % 300u;
            if (f.m.fep_count && rnd() % 5 == 0) {
                e = fep_event(rnd() % f.m.fep_count, rnd_range(-10 * 65536, 110 * 65536), t, rnd() % 900u,
                              rnd() % 400u);
            } else {
                uint32_t au = rnd() % f.m.au_count;
                e = au_event(au, rnd_range(au_min(&f.m, au) - MBC_Q16(10), au_max(&f.m, au) + MBC_Q16(10)), t,
                             rnd() % 900u, rnd() % 400u);
            }
            assert_int_equal(mbc_anim_push_face(a, &e), MBC_OK);
        }
        random_motion(&me, rnd() % 500u);
        assert_int_equal(mbc_anim_push_motion(a, &me), MBC_OK);
        random_motion(&me, me.start_ms + rnd() % 1000u);
        assert_int_equal(mbc_anim_push_motion(a, &me), MBC_OK);
        for (k = 0; k < steps; k++)
            mbc_anim_step(a);
        for (j = 0; j < f.m.au_count; j++) {
            mbc_q16_t e = mbc_anim_au_extension(a, j);
            assert_true(e >= au_min(&f.m, j) && e <= au_max(&f.m, j));
        }
        snprintf(what, sizeof what, "random mix %d (%u events, %u frames)", c, (unsigned)n, (unsigned)steps);
        check_state(&f, a, NULL, &st, what);
    }
    report(&f, "random mixes of AU/FEP events and motion", &st);
    fixture_close(&f);
}
static void test_random_mixes_octa(void **state) { (void)state; check_random_mixes("octa.mbm", 2000); }
static void test_random_mixes_head(void **state)
{
    (void)state;
    check_random_mixes("generic_head.mbm", tu_under_valgrind() ? 100 : 1500);
}

/* ---- Queue timing ---------------------------------------------------------- */
/* One AU event from rest: start, duration and hold in ms. Checks every frame
 * against the linear schedule and the exact arrival at the finish frame, then
 * the return to rest after the hold. Returns the finish frame. */
static uint32_t check_timing(fixture *f, uint32_t au, mbc_q16_t dst, uint32_t start_ms, uint32_t dur_ms,
                             uint32_t hold_ms, uint32_t rest_ms, double *worst)
{
    mbc_anim *a = fresh(f);
    uint32_t fps = f->fps, t;
    uint32_t s = (start_ms * fps + 500u) / 1000u, d = (dur_ms * fps + 500u) / 1000u;
    uint32_t fin = s + (d ? d : 1u), busy = fin + (hold_ms * fps + 500u) / 1000u;
    uint32_t rest_fin = busy + (rest_ms * fps + 500u) / 1000u;
    mbc_q16_t stat = au_stat(&f->m, au), prev = stat;
    mbc_face_event e = au_event(au, dst, start_ms, dur_ms, hold_ms);
    if (rest_ms != MBC_ANIM_DEFAULT_REST_MS)
        mbc_anim_set_rest_return(a, rest_ms);
    assert_int_equal(mbc_anim_push_face(a, &e), MBC_OK);
    for (t = 1; t <= rest_fin + 3; t++) {
        mbc_q16_t x;
        mbc_anim_step(a);
        assert_int_equal(mbc_anim_frame(a), t);
        x = mbc_anim_au_extension(a, au);
        if (t <= s) {
            assert_int_equal(x, stat); /* not before its start */
        } else if (t < fin) {
            double lin = ar_q16(stat) + (ar_q16(dst) - ar_q16(stat)) * (double)(t - s) / (double)(fin - s);
            if (x == dst)
                fprintf(stderr, "%u fps: AU %u reached %.4f at frame %u, before its finish frame %u\n", fps,
                        (unsigned)au, ar_q16(dst), t, fin);
            assert_true(x != dst);
            assert_true(dst > stat ? x >= prev : x <= prev); /* monotonic */
            *worst = fmax(*worst, fabs(ar_q16(x) - lin) / LSB / TOL_EXT_LSB(fin - s));
            if (fabs(ar_q16(x) - lin) > TOL_EXT_LSB(fin - s) * LSB)
                fprintf(stderr, "%u fps: AU %u at frame %u is %.6f, schedule %.6f (start %u, finish %u)\n", fps,
                        (unsigned)au, t, ar_q16(x), lin, s, fin);
            assert_true(fabs(ar_q16(x) - lin) <= TOL_EXT_LSB(fin - s) * LSB);
        } else if (t <= busy) {
            if (x != dst)
                fprintf(stderr, "%u fps: AU %u at frame %u is %.6f, expected exactly %.6f (finish frame %u)\n", fps,
                        (unsigned)au, t, ar_q16(x), ar_q16(dst), fin);
            assert_int_equal(x, dst); /* exactly there at the finish frame, and held */
            assert_false(mbc_anim_at_rest(a));
        } else if (t < rest_fin) {
            double lin = ar_q16(dst) + (ar_q16(stat) - ar_q16(dst)) * (double)(t - busy) / (double)(rest_fin - busy);
            if (x == stat || fabs(ar_q16(x) - lin) > TOL_EXT_LSB(rest_fin - busy) * LSB)
                fprintf(stderr, "%u fps: AU %u at frame %u is %.6f, return-to-rest schedule %.6f (from frame %u to %u)\n",
                        fps, (unsigned)au, t, ar_q16(x), lin, busy, rest_fin);
            assert_true(x != stat);
            *worst = fmax(*worst, fabs(ar_q16(x) - lin) / LSB / TOL_EXT_LSB(rest_fin - busy));
            assert_true(fabs(ar_q16(x) - lin) <= TOL_EXT_LSB(rest_fin - busy) * LSB);
        } else {
            if (x != stat)
                fprintf(stderr, "%u fps: AU %u at frame %u is %.6f, expected rest %.6f at frame %u\n", fps,
                        (unsigned)au, t, ar_q16(x), ar_q16(stat), rest_fin);
            assert_int_equal(x, stat); /* queue ran out: back at rest after rest_ms */
            assert_true(mbc_anim_at_rest(a));
        }
        prev = x;
    }
    return fin;
}

static void test_timing(void **state)
{
    static const uint32_t rates[] = { 5, 24, 25, 30, 60 };
    size_t r;
    double worst = 0.0;
    (void)state;
    for (r = 0; r < sizeof rates / sizeof rates[0]; r++) {
        fixture f;
        uint32_t fps = rates[r], au = 0, fin;
        assert_true(fixture_open(&f, "octa.mbm", fps));
        au = (uint32_t)mbc_model_find_au(&f.m, "AU12L");
        /* 0.5 s from time 0: finish frame round(0.5 fps) (half up: 2.5 -> 3, 12.5 -> 13) */
        fin = check_timing(&f, au, au_max(&f.m, au), 0, 500, 1000, MBC_ANIM_DEFAULT_REST_MS, &worst);
        assert_int_equal(fin, (500u * fps + 500u) / 1000u);
        printf("# %2u fps: 0.5 s event reaches its destination exactly at frame %u\n", (unsigned)fps, (unsigned)fin);
        /* downwards, starting at 1 s, no hold, and a slower return to rest */
        fin = check_timing(&f, au, au_min(&f.m, au), 1000, 500, 0, 1500, &worst);
        assert_int_equal(fin, fps + (500u * fps + 500u) / 1000u);
        /* a fractional value and an odd duration */
        (void)check_timing(&f, au, MBC_Q16(100) + 12345, 200, 730, 330, 260, &worst);
        /* duration 0: there at the next frame after the start */
        fin = check_timing(&f, au, au_max(&f.m, au), 2000, 0, 100, 100, &worst);
        assert_int_equal(fin, 2 * fps + 1);
        /* the jaw AU: 0 -> 100 % */
        au = (uint32_t)mbc_model_find_au(&f.m, "AU26");
        (void)check_timing(&f, au, au_max(&f.m, au), 0, 500, 500, 500, &worst);
        fixture_close(&f);
    }
    printf("# timing: max distance from the linear schedule %.3f of its bound 1 + 0.37 N LSB\n", worst);
}

/* ---- L/R symmetry on the mirror-symmetric generic head -------------------- */
static int find_mirror(const mbc_model *m, uint32_t v)
{
    int32_t p[3], q[3];
    uint32_t u;
    mbc_model_vertex(m, v, p);
    for (u = 0; u < m->vertex_count; u++) {
        mbc_model_vertex(m, u, q);
        if (q[0] == -p[0] && q[1] == p[1] && q[2] == p[2])
            return (int)u;
    }
    return -1;
}

/* Displacement field (engine) of AU i at value x from rest: out[3V] in LSB. */
static void displacement(fixture *f, uint32_t i, mbc_q16_t x, double *out)
{
    mbc_anim *a = fresh(f);
    mbc_face_event e = au_event(i, x, 0, 0, HOLD_FOREVER);
    const mbc_q16_t *pos;
    uint32_t k;
    assert_int_equal(mbc_anim_push_face(a, &e), MBC_OK);
    mbc_anim_step(a);
    mbc_anim_deform(a);
    pos = mbc_anim_positions(a);
    for (k = 0; k < 3u * f->m.vertex_count; k++)
        out[k] = (double)pos[k] - f->rest[k] * 65536.0;
}

static void test_symmetry_head(void **state)
{
    fixture f;
    int *mir;
    double *dl, *dr, worst = 0.0;
    uint32_t v, i, pairs = 0, centre = 0, moved = 0;
    (void)state;
    if (!open_or_skip(&f, "generic_head.mbm", 25)) {
        skip();
        return;
    }
    mir = scratch(f.m.vertex_count * sizeof *mir);
    dl = scratch(3 * f.m.vertex_count * sizeof *dl);
    dr = scratch(3 * f.m.vertex_count * sizeof *dr);
    for (v = 0; v < f.m.vertex_count; v++) {
        mir[v] = find_mirror(&f.m, v);
        if (mir[v] < 0)
            fprintf(stderr, "generic head: vertex %u has no mirror image\n", (unsigned)v);
        assert_true(mir[v] >= 0);
    }
    for (v = 0; v < f.m.vertex_count; v++)
        assert_int_equal(mir[mir[v]], (int)v);
    for (i = 0; i < f.m.au_count; i++) {
        mbc_au_info l, r;
        char rname[MBC_MODEL_AU_NAME_LEN + 1];
        int ri, c;
        size_t n;
        mbc_model_au(&f.m, i, &l);
        n = strlen(l.name);
        if (n < 2 || l.name[n - 1] != 'L')
            continue;
        memcpy(rname, l.name, n + 1);
        rname[n - 1] = 'R';
        ri = mbc_model_find_au(&f.m, rname);
        if (ri < 0)
            fprintf(stderr, "generic head: %s has no %s\n", l.name, rname);
        assert_true(ri >= 0);
        mbc_model_au(&f.m, (uint32_t)ri, &r);
        /* the definitions mirror each other exactly */
        assert_int_equal(mir[l.attach], r.attach);
        assert_int_equal(mir[l.effect], r.effect);
        assert_int_equal(l.min_pct, r.min_pct);
        assert_int_equal(l.max_pct, r.max_pct);
        assert_int_equal(l.stationary_pct, r.stationary_pct);
        assert_int_equal(l.side, MBC_AU_LEFT);
        assert_int_equal(r.side, MBC_AU_RIGHT);
        for (c = 0; c < 2; c++) {
            mbc_q16_t x = c ? au_max(&f.m, i) : au_min(&f.m, i);
            double e = 0.0;
            displacement(&f, i, x, dl);
            displacement(&f, (uint32_t)ri, x, dr);
            for (v = 0; v < f.m.vertex_count; v++) {
                const double *a = dl + 3 * v, *b = dr + 3 * (uint32_t)mir[v];
                e = fmax(e, fmax(fabs(-a[0] - b[0]), fmax(fabs(a[1] - b[1]), fabs(a[2] - b[2]))));
                if (a[0] != 0.0 || a[1] != 0.0 || a[2] != 0.0)
                    moved++;
            }
            if (e > TOL_SYM_LSB)
                fprintf(stderr, "generic head: %s / %s at %d %%: mirror mismatch %.1f LSB\n", l.name, r.name,
                        x / 65536, e);
            worst = fmax(worst, e);
        }
        pairs++;
    }
    /* centre AUs whose attach and effect vertices lie on x = 0 (and the jaw)
     * move the mesh symmetrically */
    for (i = 0; i < f.m.au_count; i++) {
        mbc_au_info au;
        double e = 0.0;
        mbc_model_au(&f.m, i, &au);
        if (au.side != MBC_AU_CENTRE || mir[au.attach] != au.attach || mir[au.effect] != au.effect)
            continue;
        displacement(&f, i, au_min(&f.m, i) == au_stat(&f.m, i) ? au_max(&f.m, i) : au_min(&f.m, i), dl);
        for (v = 0; v < f.m.vertex_count; v++) {
            const double *a = dl + 3 * v, *b = dl + 3 * (uint32_t)mir[v];
            e = fmax(e, fmax(fabs(-a[0] - b[0]), fmax(fabs(a[1] - b[1]), fabs(a[2] - b[2]))));
        }
        if (e > TOL_SYM_LSB)
            fprintf(stderr, "generic head: centre %s: mirror mismatch %.1f LSB\n", au.name, e);
        worst = fmax(worst, e);
        centre++;
    }
    printf("# generic head: %u L/R pairs at min and max, %u centre AUs: max mirror mismatch %.2f LSB (bound %.0f); "
           "%u vertex moves\n",
           (unsigned)pairs, (unsigned)centre, worst, TOL_SYM_LSB, (unsigned)moved);
    assert_true(pairs >= 10);
    assert_true(moved > 0);
    assert_true(worst <= TOL_SYM_LSB);
    fixture_close(&f);
}

/* ---- The state a refresh point carries (mbc_anim_get_state / set_state) --- */
/* A fresh engine with an empty queue, its clock set to the original's and
 * given the original's state, continues exactly as the original does
 * (running AU transitions, FEPs, motions, the return to rest), and so does
 * one that takes the state in two parts. */
static void check_state_transfer(const char *file)
{
    fixture f;
    mbc_anim *a, *b, *c;
    int round, rounds_moving = 0, channels_moving = 0;
    if (!open_or_skip(&f, file, 25)) {
        skip();
        return;
    }
    a = fresh(&f);
    b = scratch(f.size);
    c = scratch(f.size);
    for (round = 0; round < 40; round++) {
        uint32_t t0 = mbc_anim_frame(a) * 40u + 80u, k, frame, moving = 0, handover;
        mbc_anim_state st;
        /* events that all start before the hand-over (queues empty then) */
        for (k = 0; k < 6; k++) {
            uint32_t au = rnd() % f.m.au_count, start = t0 + rnd() % 400u;
            mbc_face_event e = f.m.fep_count && rnd() % 4 == 0
                                   ? fep_event(rnd() % f.m.fep_count, rnd_range(0, 100 << 16), start,
                                               600 + rnd() % 900u, rnd() % 700u)
                                   : au_event(au, rnd_range(au_min(&f.m, au), au_max(&f.m, au)), start,
                                              600 + rnd() % 900u, rnd() % 700u);
            mbc_motion_event me;
            assert_int_equal(mbc_anim_push_face(a, &e), MBC_OK);
            random_motion(&me, start);
            me.duration_ms += 600;
            assert_int_equal(mbc_anim_push_motion(a, &me), MBC_OK);
        }
        handover = t0 + 480u + rnd() % 600u;      /* every event started */
        while (mbc_anim_frame(a) * 40u < handover)
            mbc_anim_step(a);
        frame = mbc_anim_frame(a);
        mbc_anim_get_state(a, &st);
        for (k = 0; k < f.m.au_count; k++)
            moving += st.au_finish[k] > frame;
        for (k = 0; k < MBC_POSE_CHANNELS; k++)
            channels_moving += st.pose_finish[k] > frame;
        rounds_moving += moving > 0;
        memcpy(b, f.tmpl, f.size);
        mbc_anim_set_frame(b, frame);
        assert_int_equal(mbc_anim_set_state(b, &st, 0, f.m.au_count, 1), MBC_OK);
        memcpy(c, f.tmpl, f.size);
        mbc_anim_set_frame(c, frame);
        assert_int_equal(mbc_anim_set_state(c, &st, f.m.au_count / 2, f.m.au_count - f.m.au_count / 2, 0), MBC_OK);
        assert_int_equal(mbc_anim_set_state(c, &st, 0, f.m.au_count / 2, 1), MBC_OK);
        /* 60 frames on: through the ends of the transitions and the return to rest */
        for (k = 0; k < 60; k++) {
            mbc_pose pa, pb, pc;
            uint32_t i;
            mbc_anim_step(a);
            mbc_anim_step(b);
            mbc_anim_step(c);
            for (i = 0; i < f.m.au_count; i++) {
                assert_int_equal(mbc_anim_au_extension(b, i), mbc_anim_au_extension(a, i));
                assert_int_equal(mbc_anim_au_extension(c, i), mbc_anim_au_extension(a, i));
            }
            mbc_anim_pose(a, &pa);
            mbc_anim_pose(b, &pb);
            mbc_anim_pose(c, &pc);
            assert_memory_equal(&pa, &pb, sizeof pa);
            assert_memory_equal(&pa, &pc, sizeof pa);
        }
        mbc_anim_deform(a);
        mbc_anim_deform(b);
        assert_memory_equal(mbc_anim_positions(a), mbc_anim_positions(b), 3 * f.m.vertex_count * sizeof(mbc_q16_t));
    }
    /* the hand-overs caught transitions under way */
    printf("    %s: %d of 40 hand-overs with AUs moving, %d motion channels moving\n", file, rounds_moving,
           channels_moving);
    assert_true(rounds_moving >= 20 && channels_moving >= 40);
    /* bad arguments */
    {
        mbc_anim_state st;
        mbc_anim_get_state(a, &st);
        assert_int_equal(mbc_anim_set_state(NULL, &st, 0, 0, 1), MBC_EINVAL);
        assert_int_equal(mbc_anim_set_state(b, NULL, 0, 0, 1), MBC_EINVAL);
        assert_int_equal(mbc_anim_set_state(b, &st, 1, f.m.au_count, 0), MBC_EINVAL);
        assert_int_equal(mbc_anim_set_state(b, &st, f.m.au_count + 1, 0, 0), MBC_EINVAL);
        st.pose.scale_q16 = 0;
        assert_int_equal(mbc_anim_set_state(b, &st, 0, f.m.au_count, 1), MBC_EINVAL);
        assert_int_equal(mbc_anim_set_state(b, &st, 0, f.m.au_count, 0), MBC_OK);
    }
    fixture_close(&f);
}

static void test_state_transfer_octa(void **state) { (void)state; check_state_transfer("octa.mbm"); }
static void test_state_transfer_head(void **state) { (void)state; check_state_transfer("generic_head.mbm"); }

/* The same random AU event (within the AU's range, held) into two engines. */
static void push_random_au(const mbc_model *m, mbc_anim *a, mbc_anim *b, uint32_t start_ms,
                           uint32_t duration_ms)
{
    uint32_t au = rnd() % m->au_count;
    mbc_face_event e = au_event(au, rnd_range(au_min(m, au), au_max(m, au)), start_ms, duration_ms,
                                HOLD_FOREVER);
    assert_int_equal(mbc_anim_push_face(a, &e), MBC_OK);
    assert_int_equal(mbc_anim_push_face(b, &e), MBC_OK);
}

/* One frame of two engines fed the same events: step and deform both, and
 * require the same positions and normals. */
static void step_both_equal(const fixture *f, mbc_anim *a, mbc_anim *b)
{
    mbc_anim_step(a);
    mbc_anim_step(b);
    mbc_anim_deform(a);
    mbc_anim_deform(b);
    assert_memory_equal(mbc_anim_positions(a), mbc_anim_positions(b), 12u * f->m.vertex_count);
    assert_memory_equal(mbc_anim_normals_q14(a), mbc_anim_normals_q14(b), 6u * f->m.vertex_count);
}

/* The normal sums, and with positions_too the deformed positions, in
 * caller memory (mbc_anim_init_shared): a smaller state, the same
 * positions and normals through a run of events and a person's rest mesh
 * whatever the lender leaves in that memory between deformations; the
 * normals and positions live there (the scratch too); bad memory is
 * refused. */
static void check_shared(int positions_too)
{
    fixture f;
    mbc_anim *a, *b;
    size_t nb, sz;
    int32_t *mem, *pmem, *pos_arg;
    mbc_q16_t *rest;
    uint32_t i;
    int k;
    if (!open_or_skip(&f, "generic_head.mbm", 25)) {
        skip();
        return;
    }
    nb = 12u * f.m.vertex_count;
    sz = mbc_anim_size_shared(&f.m, positions_too);
    assert_int_equal(sz, mbc_anim_size_for(&f.m) - nb * (positions_too ? 2u : 1u));
    assert_int_equal(mbc_anim_size_shared(NULL, positions_too), 0);
    a = fresh(&f);
    b = scratch(sz);
    mem = scratch(nb + 4);
    pmem = scratch(nb + 4);
    pos_arg = positions_too ? pmem : NULL;
    assert_int_equal(mbc_anim_init_shared(b, sz, &f.m, 25, NULL, nb, pos_arg, nb), MBC_EINVAL);
    assert_int_equal(mbc_anim_init_shared(b, sz, &f.m, 25, mem, nb - 1, pos_arg, nb), MBC_EINVAL);
    assert_int_equal(mbc_anim_init_shared(b, sz, &f.m, 25, (uint8_t *)mem + 2, nb, pos_arg, nb), MBC_EINVAL);
    if (positions_too) {
        assert_int_equal(mbc_anim_init_shared(b, sz, &f.m, 25, mem, nb, pmem, nb - 1), MBC_EINVAL);
        assert_int_equal(mbc_anim_init_shared(b, sz, &f.m, 25, mem, nb, (uint8_t *)pmem + 2, nb), MBC_EINVAL);
        /* overlapping the normal memory */
        assert_int_equal(mbc_anim_init_shared(b, sz, &f.m, 25, mem, nb, (uint8_t *)mem + nb - 4, nb),
                         MBC_EINVAL);
        /* the state is sized for the positions outside */
        assert_int_equal(mbc_anim_init_shared(b, sz, &f.m, 25, mem, nb, NULL, 0), MBC_ESMALL);
    }
    assert_int_equal(mbc_anim_init_shared(b, sz - 1, &f.m, 25, mem, nb, pos_arg, nb), MBC_ESMALL);
    assert_int_equal(mbc_anim_init_shared(b, sz, &f.m, 25, mem, nb, pos_arg, nb), MBC_OK);
    assert_ptr_equal(mbc_anim_normals_q14(b), (const int16_t *)(void *)mem);
    if (positions_too) {
        size_t bytes;
        assert_ptr_equal(mbc_anim_positions(b), pmem);
        assert_ptr_equal(mbc_anim_scratch(b, &bytes), pmem);
        assert_true(bytes == nb);
    }
    for (k = 0; k < 80; k++) {
        if (k % 8 == 0)
            push_random_au(&f.m, a, b, (uint32_t)k * 40u, 150);
        if (k == 40) {
            /* a person's rest mesh */
            rest = scratch(nb);
            for (i = 0; i < 3u * f.m.vertex_count; i++)
                rest[i] = mbc_anim_rest(a)[i] + (mbc_q16_t)((i * 37u) % 1500u) - 750;
            assert_int_equal(mbc_anim_set_rest(a, rest, f.m.vertex_count), MBC_OK);
            assert_int_equal(mbc_anim_set_rest(b, rest, f.m.vertex_count), MBC_OK);
        }
        mbc_anim_step(a);
        mbc_anim_step(b);
        mbc_anim_deform(a);
        memset(mem, 0xA5, nb);        /* whatever the lenders left there */
        memset(pmem, 0x5A + k, nb);
        mbc_anim_deform(b);
        if (positions_too)
            assert_memory_equal(mbc_anim_positions(a), pmem, nb);
        assert_memory_equal(mbc_anim_positions(a), mbc_anim_positions(b), nb);
        assert_memory_equal(mbc_anim_normals_q14(a), mbc_anim_normals_q14(b), 6u * f.m.vertex_count);
        assert_memory_equal(mbc_anim_rest(a), mbc_anim_rest(b), nb);
    }
    fixture_close(&f);
}

/* The normals of a model whose triangle table cannot be read in place (the
 * file one byte further on: anim_normals.c copies it a triangle at a time)
 * equal those read in place, through a run of random AU events. */
static void check_triangles_copied(const char *file)
{
    fixture f;
    uint8_t *shifted;
    mbc_model m2;
    mbc_anim *a, *b;
    uint32_t k;
    if (!open_or_skip(&f, file, 25))
        return;
    {
        static const uint16_t one = 1;
        if (*(const uint8_t *)&one == 1)  /* little-endian: the file's own table is read in place */
            assert_non_null(mbc_model_triangles_in_place(&f.m));
    }
    shifted = scratch(f.len + 1);
    memcpy(shifted + 1, f.data, f.len);
    assert_int_equal(mbc_model_load(&m2, shifted + 1, f.len, 0), MBC_OK);
    assert_null(mbc_model_triangles_in_place(&m2));
    a = fresh(&f);
    b = scratch(f.size);
    assert_int_equal(mbc_anim_init(b, f.size, &m2, 25), MBC_OK);
    for (k = 0; k < 40; k++) {
        if (k % 5 == 0)
            push_random_au(&f.m, a, b, k * 40u, 120);
        step_both_equal(&f, a, b);
    }
    fixture_close(&f);
}

static void test_triangles_copied(void **state)
{
    (void)state;
    check_triangles_copied("octa.mbm");
    check_triangles_copied("generic_head.mbm");
}

static void test_shared_normals(void **state)
{
    (void)state;
    check_shared(0);
}

static void test_shared_positions(void **state)
{
    (void)state;
    check_shared(1);
}

/* The scratch the engine lends for building a rest mesh (the decoder builds
 * the person's there): big enough, aligned, inside the state; anything
 * written into it changes nothing the next deformation computes, and a
 * rest mesh built in it is taken as from anywhere else. */
static void test_scratch(void **state)
{
    fixture f;
    mbc_anim *a, *b;
    uint8_t *sb;
    size_t bytes;
    int k;
    (void)state;
    if (!open_or_skip(&f, "generic_head.mbm", 25)) {
        skip();
        return;
    }
    a = fresh(&f);
    b = scratch(f.size);
    memcpy(b, a, f.size);
    sb = mbc_anim_scratch(b, &bytes);
    assert_true(bytes >= 12u * f.m.vertex_count);
    assert_true(((uintptr_t)sb & 7u) == 0);
    assert_true(sb >= (uint8_t *)b && sb + bytes <= (uint8_t *)b + f.size);
    for (k = 0; k < 60; k++) {
        if (k % 10 == 0)
            push_random_au(&f.m, a, b, (uint32_t)k * 40u, 200);
        step_both_equal(&f, a, b);
        memset(sb, 0xA5 + k, bytes);
        /* the rest mesh, the normals and the AU states lie outside it */
        assert_memory_equal(mbc_anim_normals_q14(a), mbc_anim_normals_q14(b), 6u * f.m.vertex_count);
        assert_memory_equal(mbc_anim_rest(a), mbc_anim_rest(b), 12u * f.m.vertex_count);
    }
    /* a rest mesh built in the scratch: the same as one given from outside */
    {
        mbc_q16_t *out = (mbc_q16_t *)(void *)sb;
        mbc_q16_t *copy = scratch(12u * f.m.vertex_count);
        uint32_t i;
        for (i = 0; i < 3u * f.m.vertex_count; i++)
            copy[i] = out[i] = mbc_anim_rest(a)[i] + (mbc_q16_t)(i % 7u) * 97;
        assert_int_equal(mbc_anim_set_rest(b, out, f.m.vertex_count), MBC_OK);
        assert_int_equal(mbc_anim_set_rest(a, copy, f.m.vertex_count), MBC_OK);
        assert_memory_equal(mbc_anim_rest(a), mbc_anim_rest(b), 12u * f.m.vertex_count);
        assert_memory_equal(mbc_anim_positions(a), mbc_anim_positions(b), 12u * f.m.vertex_count);
        assert_memory_equal(mbc_anim_normals_q14(a), mbc_anim_normals_q14(b), 6u * f.m.vertex_count);
    }
    fixture_close(&f);
}

/* ---- A person's rest mesh (mbc_anim_set_rest) ----------------------------- */
static void check_set_rest(const char *file)
{
    fixture f;
    stats st;
    mbc_q16_t *xyz;
    uint32_t i, c;
    mbc_anim *a;
    if (!open_or_skip(&f, file, 25)) {
        skip();
        return;
    }
    memset(&st, 0, sizeof st);
    xyz = scratch(3 * f.m.vertex_count * sizeof *xyz);
    for (i = 0; i < f.m.vertex_count; i++) {
        int32_t p[3];
        int k;
        mbc_model_vertex(&f.m, i, p);
        for (k = 0; k < 3; k++)
            xyz[3 * i + k] = (mbc_q16_t)((int64_t)p[k] * (k == 1 ? 70000 : 68000) / 65536) + rnd_range(-600, 600);
    }
    for (c = 0; c < 50; c++) {
        uint32_t k, n = 1 + rnd() % 8;
        mbc_pose pose;
        a = fresh(&f);
        /* move the face first: set_rest keeps every AU where it is (a model
         * update that completes mid-expression does not reset the face) */
        for (k = 0; k < f.m.au_count; k++) {
            mbc_face_event e = au_event(k, au_max(&f.m, k), 0, 0, HOLD_FOREVER);
            assert_int_equal(mbc_anim_push_face(a, &e), MBC_OK);
        }
        mbc_anim_step(a);
        assert_int_equal(mbc_anim_set_rest(a, xyz, f.m.vertex_count), MBC_OK);
        for (k = 0; k < f.m.au_count; k++)
            assert_int_equal(mbc_anim_au_extension(a, k), au_max(&f.m, k));
        for (k = 0; k < n; k++) {
            uint32_t au = rnd() % f.m.au_count;
            mbc_face_event e = au_event(au, rnd_range(au_min(&f.m, au), au_max(&f.m, au)), 80, 0, HOLD_FOREVER);
            assert_int_equal(mbc_anim_push_face(a, &e), MBC_OK);
        }
        mbc_anim_step(a);
        mbc_anim_step(a);
        mbc_anim_step(a);
        for (i = 0; i < 3 * f.m.vertex_count; i++)
            f.rest[i] = ar_q16(xyz[i]);
        random_pose(&pose);
        check_state(&f, a, &pose, &st, "person's rest mesh");
    }
    /* back at stationary the person's mesh comes back bit for bit */
    a = fresh(&f);
    assert_int_equal(mbc_anim_set_rest(a, xyz, f.m.vertex_count), MBC_OK);
    mbc_anim_deform(a);
    assert_memory_equal(mbc_anim_positions(a), xyz, 3 * f.m.vertex_count * sizeof *xyz);
    /* out-of-range coordinates are refused */
    xyz[0] = (mbc_q16_t)MBC_MODEL_MAX_COORD_Q16;
    assert_true(mbc_anim_set_rest(a, xyz, f.m.vertex_count) < 0);
    report(&f, "person's rest mesh (set_rest)", &st);
    fixture_close(&f);
}
static void test_set_rest_octa(void **state) { (void)state; check_set_rest("octa.mbm"); }
static void test_set_rest_head(void **state) { (void)state; check_set_rest("generic_head.mbm"); }

/* ---- 100,000 frames of back-to-back random events -------------------------- */
typedef struct ref_face {           /* one facial event as the reference sees it */
    uint32_t s, fin, busy;          /* start, finish and end-of-hold frames */
    mbc_face_event e;
} ref_face;

typedef struct ref_motion {
    uint32_t s, fin;
    mbc_motion_event e;
} ref_motion;

#define FIFO 64

static int32_t pose_get(const mbc_pose *p, int c)
{
    return c < 3 ? p->rot[c] : c < 6 ? p->translate_q16[c - 3] : p->scale_q16;
}
static void pose_set(mbc_pose *p, int c, int32_t v)
{
    if (c < 3)
        p->rot[c] = v;
    else if (c < 6)
        p->translate_q16[c - 3] = v;
    else
        p->scale_q16 = v;
}
static uint32_t chan_mask(int c)
{
    static const uint32_t mk[7] = { MBC_MOTION_ROT_X, MBC_MOTION_ROT_Y, MBC_MOTION_ROT_Z, MBC_MOTION_TRANSLATE,
                                    MBC_MOTION_TRANSLATE, MBC_MOTION_TRANSLATE, MBC_MOTION_SCALE };
    return mk[c];
}

static void long_run(const char *file, long frames)
{
    const uint32_t fps = 25, ms = 40; /* whole milliseconds per frame: times convert exactly */
    fixture f;
    stats st;
    mbc_anim *a;
    ref_face fq[FIFO];
    ref_motion mq[FIFO];
    unsigned fh = 0, fl = 0, mh = 0, ml = 0, fpend = 0, mpend = 0; /* fifo head/len; first not yet pushed */
    mbc_q16_t cur[MBC_MODEL_MAX_AUS], base[MBC_MODEL_MAX_AUS], dst[MBC_MODEL_MAX_AUS];
    int active = 0, ractive = 0;
    uint32_t act_s = 0, act_fin = 0, busy = 0, next_face = 1, next_motion = 1, t, i, rest_fin = 0;
    mbc_pose rpose, mbase;
    int32_t mto[7];
    uint32_t m_s = 0, m_fin = 0, m_active = 0, last_motion_end = 0;
    double worst_ext = 0.0, worst_ext_rel = 0.0, worst_pose = 0.0;
    long finishes = 0, fep_events = 0, au_events = 0, motion_events = 0;
    int16_t *rest_normals;
    uint32_t end_frame;

    if (!open_or_skip(&f, file, fps)) {
        skip();
        return;
    }
    memset(&st, 0, sizeof st);
    a = fresh(&f);
    mbc_anim_deform(a);
    rest_normals = scratch(3 * f.m.vertex_count * sizeof *rest_normals);
    memcpy(rest_normals, mbc_anim_normals_q14(a), 3 * f.m.vertex_count * sizeof *rest_normals);
    for (i = 0; i < f.m.au_count; i++)
        cur[i] = base[i] = dst[i] = au_stat(&f.m, i);
    mbc_pose_identity(&rpose);
    mbase = rpose;

    for (t = 1;; t++) {
        int generating = (long)t <= frames;
        /* generate back-to-back events into the reference fifos */
        while (generating && fl < FIFO && fl - fpend < 40) {
            ref_face *r = &fq[(fh + fl) % FIFO];
            uint32_t d = 1 + rnd() % 25, h = rnd() % 4 == 0 ? rnd() % 10 : 0;
            if (f.m.fep_count && rnd() % 4 == 0) {
                static const int32_t lv[] = { 0, 25, 50, 75, 100 };
                r->e = fep_event(rnd() % f.m.fep_count, lv[rnd() % 5] * 65536, next_face * ms, d * ms, h * ms);
            } else {
                uint32_t au = rnd() % f.m.au_count;
                mbc_q16_t v = rnd() % 8 == 0 ? (rnd() & 1 ? au_max(&f.m, au) + MBC_Q16(5) : au_min(&f.m, au) - MBC_Q16(5))
                                              : rnd_range(au_min(&f.m, au), au_max(&f.m, au));
                r->e = au_event(au, v, next_face * ms, d * ms, h * ms);
            }
            r->s = next_face;
            r->fin = next_face + d;
            r->busy = r->fin + h;
            next_face = r->busy;
            fl++;
        }
        while (generating && ml < FIFO && ml - mpend < 40) {
            ref_motion *r = &mq[(mh + ml) % FIFO];
            uint32_t d = 1 + rnd() % 50, gap = rnd() % 6;
            int c;
            random_motion(&r->e, next_motion * ms);
            r->e.duration_ms = d * ms;
            r->s = next_motion;
            r->fin = next_motion + d;
            next_motion = r->fin + gap;
            /* continuous: each masked component starts where the previous event left it */
            for (c = 0; c < 7; c++)
                if (r->e.mask & chan_mask(c)) {
                    int32_t prev = pose_get(&mbase, c);
                    pose_set(&r->e.from, c, prev);
                    pose_set(&mbase, c, pose_get(&r->e.to, c));
                }
            ml++;
        }
        /* feed the engine what fits */
        while (fpend < fl) {
            int rc = mbc_anim_push_face(a, &fq[(fh + fpend) % FIFO].e);
            if (rc == MBC_ESMALL)
                break;
            assert_int_equal(rc, MBC_OK);
            fpend++;
        }
        while (mpend < ml) {
            int rc = mbc_anim_push_motion(a, &mq[(mh + mpend) % FIFO].e);
            if (rc == MBC_ESMALL)
                break;
            assert_int_equal(rc, MBC_OK);
            mpend++;
        }

        mbc_anim_step(a);

        /* reference: start the due facial event (start frame s <= t - 1) */
        if (fl && fq[fh].s <= t - 1) {
            const ref_face *r = &fq[fh];
            assert_true(fpend > 0); /* the engine must have had it */
            assert_true(!active && r->s == t - 1);
            for (i = 0; i < f.m.au_count; i++)
                base[i] = dst[i] = cur[i];
            if (r->e.kind == MBC_FACE_AU) {
                dst[r->e.index] = mbc_clamp32(r->e.value_q16, au_min(&f.m, r->e.index), au_max(&f.m, r->e.index));
                au_events++;
            } else {
                double d[MBC_MODEL_MAX_AUS];
                ar_fep_destinations(&f.m, r->e.index, ar_q16(r->e.value_q16), d);
                for (i = 0; i < f.m.au_count; i++)
                    dst[i] = (mbc_q16_t)lround(d[i] * 65536.0); /* exact for 0, 25 .. 100 % */
                fep_events++;
            }
            act_s = r->s;
            act_fin = r->fin;
            busy = r->busy;
            active = 1;
            fh = (fh + 1) % FIFO;
            fl--;
            fpend--;
        }
        /* the queue ran out: return to rest (MBC_ANIM_DEFAULT_REST_MS) */
        if (!active && !ractive && !generating && fl == 0 && t - 1 >= busy && rest_fin == 0) {
            for (i = 0; i < f.m.au_count; i++) {
                base[i] = cur[i];
                dst[i] = au_stat(&f.m, i);
            }
            act_s = t - 1;
            act_fin = t - 1 + (MBC_ANIM_DEFAULT_REST_MS * fps + 500u) / 1000u;
            rest_fin = act_fin;
            ractive = 1;
        }
        for (i = 0; i < f.m.au_count; i++) {
            mbc_q16_t x = mbc_anim_au_extension(a, i);
            if ((active || ractive) && t < act_fin && base[i] != dst[i]) {
                double lin = ar_q16(base[i]) + (ar_q16(dst[i]) - ar_q16(base[i])) * (double)(t - act_s) /
                                                   (double)(act_fin - act_s);
                double e = fabs(ar_q16(x) - lin) / LSB;
                if (e > TOL_EXT_LSB(act_fin - act_s))
                    fprintf(stderr, "%s frame %u: AU %u extension %.6f, schedule %.6f\n", file, t, (unsigned)i,
                            ar_q16(x), lin);
                assert_true(e <= TOL_EXT_LSB(act_fin - act_s));
                worst_ext = fmax(worst_ext, e);
                worst_ext_rel = fmax(worst_ext_rel, e / TOL_EXT_LSB(act_fin - act_s));
            } else {
                mbc_q16_t want = (active || ractive) && t >= act_fin ? dst[i] : cur[i];
                if (x != want)
                    fprintf(stderr, "%s frame %u: AU %u extension %.6f, expected exactly %.6f (finish frame %u)\n",
                            file, t, (unsigned)i, ar_q16(x), ar_q16(want), act_fin);
                assert_int_equal(x, want);
                cur[i] = x;
            }
        }
        if ((active || ractive) && t >= act_fin) {
            for (i = 0; i < f.m.au_count; i++)
                cur[i] = dst[i];
            active = ractive = 0;
            finishes++;
        }

        /* reference motion: due events start, components go linearly */
        if (ml && mq[mh].s <= t - 1) {
            const ref_motion *r = &mq[mh];
            int c;
            assert_true(mpend > 0);
            assert_true(!m_active && r->s == t - 1);
            for (c = 0; c < 7; c++)
                mto[c] = pose_get(&rpose, c);
            for (c = 0; c < 7; c++)
                if (r->e.mask & chan_mask(c)) {
                    assert_int_equal(pose_get(&r->e.from, c), pose_get(&rpose, c)); /* continuous */
                    mto[c] = pose_get(&r->e.to, c);
                }
            m_s = r->s;
            m_fin = r->fin;
            m_active = 1;
            last_motion_end = r->fin;
            motion_events++;
            mh = (mh + 1) % FIFO;
            ml--;
            mpend--;
        }
        {
            mbc_pose ep;
            int c;
            mbc_anim_pose(a, &ep);
            for (c = 0; c < 7; c++) {
                int32_t x = pose_get(&ep, c), from = pose_get(&rpose, c);
                if (m_active && t < m_fin && mto[c] != from) {
                    double lin = (double)from + ((double)mto[c] - (double)from) * (double)(t - m_s) / (double)(m_fin - m_s);
                    double e = fabs((double)x - lin);
                    if (e >= 1.0)
                        fprintf(stderr, "%s frame %u: pose component %d is %ld, schedule %.3f\n", file, t, c, (long)x,
                                lin);
                    assert_true(e < 1.0);
                    worst_pose = fmax(worst_pose, e);
                } else {
                    int32_t want = m_active && t >= m_fin ? mto[c] : from;
                    if (x != want)
                        fprintf(stderr, "%s frame %u: pose component %d is %ld, expected exactly %ld\n", file, t, c,
                                (long)x, (long)want);
                    assert_int_equal(x, want);
                }
            }
            if (m_active && t >= m_fin) {
                for (c = 0; c < 7; c++)
                    pose_set(&rpose, c, mto[c]);
                m_active = 0;
            }
        }

        if (t % 10 == 0 || t < 50) {
            char what[48];
            snprintf(what, sizeof what, "frame %u", t);
            check_state(&f, a, NULL, &st, what);
        }
        if (!generating && fl == 0 && ml == 0 && !active && !m_active && rest_fin && t >= rest_fin)
            break;
        assert_true(t < (uint32_t)frames + 100000u);
    }
    end_frame = t;
    /* both queues ran out and the face returned to rest: the rest mesh, bit for bit */
    assert_true(mbc_anim_at_rest(a));
    for (i = 0; i < f.m.au_count; i++)
        assert_int_equal(mbc_anim_au_extension(a, i), au_stat(&f.m, i));
    mbc_anim_deform(a);
    {
        const mbc_q16_t *pos = mbc_anim_positions(a);
        for (i = 0; i < f.m.vertex_count; i++) {
            int32_t p[3];
            mbc_model_vertex(&f.m, i, p);
            if (memcmp(pos + 3 * i, p, sizeof p) != 0)
                fprintf(stderr, "%s: vertex %u not back at rest: %ld %ld %ld vs %ld %ld %ld\n", file, (unsigned)i,
                        (long)pos[3 * i], (long)pos[3 * i + 1], (long)pos[3 * i + 2], (long)p[0], (long)p[1],
                        (long)p[2]);
            assert_memory_equal(pos + 3 * i, p, sizeof p);
        }
        assert_memory_equal(mbc_anim_normals_q14(a), rest_normals, 3 * f.m.vertex_count * sizeof *rest_normals);
    }
    printf("# %s: %u frames at %u fps, %ld AU + %ld FEP events (%ld arrivals, each exact), %ld motion events "
           "(last ends at frame %u): max extension off schedule %.3f LSB (%.2f of its bound 1 + 0.37 N), pose %.3f units (bound < 1); "
           "rest mesh and normals restored bit for bit at frame %u\n",
           file, (unsigned)end_frame, (unsigned)fps, au_events, fep_events, finishes, motion_events,
           (unsigned)last_motion_end, worst_ext, worst_ext_rel, worst_pose, (unsigned)rest_fin);
    report(&f, "long run (every 10th frame)", &st);
    fixture_close(&f);
}
static void test_long_run_octa(void **state)
{
    (void)state;
    long_run("octa.mbm", tu_under_valgrind() ? 5000 : 100000);
}
static void test_long_run_head(void **state)
{
    (void)state;
    long_run("generic_head.mbm", tu_under_valgrind() ? 3000 : 100000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_teardown(test_init_and_queues, teardown),
        cmocka_unit_test_teardown(test_rest_octa, teardown),
        cmocka_unit_test_teardown(test_rest_head, teardown),
        cmocka_unit_test_teardown(test_each_au_octa, teardown),
        cmocka_unit_test_teardown(test_each_au_head, teardown),
        cmocka_unit_test_teardown(test_each_fep_octa, teardown),
        cmocka_unit_test_teardown(test_each_fep_head, teardown),
        cmocka_unit_test_teardown(test_random_mixes_octa, teardown),
        cmocka_unit_test_teardown(test_random_mixes_head, teardown),
        cmocka_unit_test_teardown(test_timing, teardown),
        cmocka_unit_test_teardown(test_symmetry_head, teardown),
        cmocka_unit_test_teardown(test_scratch, teardown),
        cmocka_unit_test_teardown(test_shared_normals, teardown),
        cmocka_unit_test_teardown(test_triangles_copied, teardown),
        cmocka_unit_test_teardown(test_shared_positions, teardown),
        cmocka_unit_test_teardown(test_state_transfer_octa, teardown),
        cmocka_unit_test_teardown(test_state_transfer_head, teardown),
        cmocka_unit_test_teardown(test_set_rest_octa, teardown),
        cmocka_unit_test_teardown(test_set_rest_head, teardown),
        cmocka_unit_test_teardown(test_long_run_octa, teardown),
        cmocka_unit_test_teardown(test_long_run_head, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
