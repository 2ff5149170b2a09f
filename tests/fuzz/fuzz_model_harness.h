/* One fuzz input through the model loader (mbc_model_load) and, when it
 * loads, every accessor over every index and the animation engine; shared
 * by the libFuzzer target fuzz_model.c and the crashers replay in
 * test_fuzz_replay.c. Host only.
 *
 * The input is the .mbm file itself, copied into a heap buffer of exactly
 * its size (an overread is seen by ASan / valgrind), loaded with and
 * without MBC_MODEL_SKIP_CRC. A model that loads must keep every promise
 * of docs/model-format.md (the checks of test_model.c's deep_check and a
 * few more); a broken promise is reported as a finding (the target aborts),
 * as is an animation engine that refuses a model the loader accepted for
 * any reason other than a documented limit. */
#ifndef MBC_FUZZ_MODEL_HARNESS_H
#define MBC_FUZZ_MODEL_HARNESS_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mbc/anim.h"
#include "mbc/error.h"
#include "mbc/model.h"

static volatile uint32_t fuzz_model_sum;

/* NULL when every promise holds, else what broke. */
static const char *fuzz_model_check(const mbc_model *m)
{
    uint32_t i, k, first, count, sum;
    uint16_t t[3], v, w;
    int32_t p[3];
    if (m->vertex_count < 3 || m->triangle_count < 1)
        return "counts";
    for (i = 0; i < m->vertex_count; i++) {
        mbc_model_vertex(m, i, p);
        for (k = 0; k < 3; k++)
            if (!(p[k] > -MBC_MODEL_MAX_COORD_Q16 && p[k] < MBC_MODEL_MAX_COORD_Q16))
                return "vertex coordinate range";
        mbc_model_neighbours(m, i, &first, &count);
        if (first + count > m->neighbour_entry_count || first + count < first)
            return "neighbour range";
        for (sum = 0, k = first; k < first + count; k++) {
            mbc_model_neighbour(m, k, &v, &w);
            if (v >= m->vertex_count || v == i)
                return "neighbour index";
            sum += w;
        }
        if (count && sum != MBC_Q15_ONE)
            return "neighbour weights do not sum to 1";
    }
    for (i = 0; i < m->triangle_count; i++) {
        mbc_model_triangle(m, i, t);
        if (t[0] >= m->vertex_count || t[1] >= m->vertex_count || t[2] >= m->vertex_count)
            return "triangle index";
    }
    for (i = 0; i < m->au_count; i++) {
        mbc_au_info au;
        mbc_model_au(m, i, &au);
        if (au.attach >= m->vertex_count || au.effect >= m->vertex_count || au.attach == au.effect)
            return "AU attach / effect";
        if (!(au.min_pct <= au.stationary_pct && au.stationary_pct <= au.max_pct) || au.min_pct < -1000 ||
            au.max_pct > 1000)
            return "AU amplitudes";
        if (au.influence_count < 1 || au.influence_first + au.influence_count > m->influence_entry_count ||
            au.influence_first + au.influence_count < au.influence_first)
            return "AU influence range";
        if (memchr(au.name, 0, sizeof au.name) == NULL)
            return "AU name not terminated";
        for (k = 0; k < au.influence_count; k++) {
            mbc_model_au_influence(m, au.influence_first + k, &v, &w);
            if (v >= m->vertex_count || w > MBC_Q15_ONE)
                return "AU influence entry";
            if (k == 0 && (v != au.effect || w != MBC_Q15_ONE))
                return "AU influence list does not start with the effect vertex at weight 1";
        }
        if (mbc_model_find_au(m, au.name) != (int)i)
            return "AU names not unique";
        fuzz_model_sum += au.side;
    }
    if (m->has_jaw) {
        mbc_jaw_info jaw;
        if (mbc_model_jaw(m, &jaw) != MBC_OK)
            return "jaw flag without jaw";
        if (jaw.au >= m->au_count || jaw.max_angle_deg_q16 < 0 || jaw.max_angle_deg_q16 > 90 * 65536)
            return "jaw record";
        for (k = 0; k < jaw.vertex_count; k++) {
            mbc_model_jaw_vertex(m, k, &v, &w);
            if (v >= m->vertex_count || w > MBC_Q15_ONE)
                return "jaw vertex";
        }
    } else {
        mbc_jaw_info jaw;
        if (mbc_model_jaw(m, &jaw) != MBC_EMISSING)
            return "jaw without flag";
    }
    for (i = 0; i < m->fep_count; i++) {
        mbc_fep_info f;
        mbc_model_fep(m, i, &f);
        if ((uint32_t)f.first + f.count > m->fep_entry_count)
            return "FEP range";
        if (memchr(f.name, 0, sizeof f.name) == NULL)
            return "FEP name not terminated";
        if (mbc_model_find_fep(m, f.name) != (int)i)
            return "FEP names not unique";
        for (k = f.first; k < (uint32_t)f.first + f.count; k++) {
            mbc_au_info au;
            int16_t pct;
            mbc_model_fep_entry(m, k, &v, &pct);
            if (v >= m->au_count)
                return "FEP entry AU";
            mbc_model_au(m, v, &au);
            if (pct < au.min_pct || pct > au.max_pct)
                return "FEP entry outside its AU's range";
        }
    }
    for (i = 0; i < m->feature_point_count; i++) {
        char name[MBC_MODEL_FP_NAME_LEN];
        mbc_model_feature_point(m, i, name, &v);
        if (v >= m->vertex_count)
            return "feature point vertex";
        if (memchr(name, 0, sizeof name) == NULL)
            return "feature point name not terminated";
        fuzz_model_sum += (uint32_t)mbc_model_find_feature_point(m, name);
    }
    mbc_model_centre(m, p);
    fuzz_model_sum += (uint32_t)(p[0] ^ p[1] ^ p[2]);
    if (memchr(m->name, 0, sizeof m->name) == NULL)
        return "model name not terminated";
    return NULL;
}

/* The engine on a model that loaded: init, every AU and FEP pushed, a few
 * steps, one deform (positions and normals read back). */
static const char *fuzz_model_anim(const mbc_model *m)
{
    size_t size = mbc_anim_size(m->vertex_count, m->triangle_count);
    mbc_anim *a;
    const mbc_q16_t *pos;
    const int16_t *nrm;
    uint32_t i, s = 0;
    int rc;
    if (!size)
        return "anim size 0 for a loadable model";
    a = (mbc_anim *)malloc(size);
    if (!a)
        return NULL;
    rc = mbc_anim_init(a, size, m, 25);
    if (rc == MBC_ELIMIT) {
        free(a);                         /* documented: valence above the engine's limit */
        return NULL;
    }
    if (rc != MBC_OK) {
        free(a);
        return "mbc_anim_init refused a loaded model";
    }
    for (i = 0; i < m->au_count && i < MBC_ANIM_QUEUE_LEN / 2; i++) {
        mbc_au_info au;
        mbc_face_event e;
        mbc_model_au(m, i, &au);
        memset(&e, 0, sizeof e);
        e.kind = MBC_FACE_AU;
        e.index = (uint16_t)i;
        e.duration_ms = 40;
        e.value_q16 = (i & 1 ? au.max_pct : au.min_pct) * 65536;
        (void)mbc_anim_push_face(a, &e);
    }
    for (i = 0; i < m->fep_count && i < MBC_ANIM_QUEUE_LEN / 2; i++) {
        mbc_face_event e;
        memset(&e, 0, sizeof e);
        e.kind = MBC_FACE_FEP;
        e.index = (uint16_t)i;
        e.start_ms = 40;
        e.value_q16 = 100 * 65536;
        (void)mbc_anim_push_face(a, &e);
    }
    for (i = 0; i < 3; i++)
        mbc_anim_step(a);
    mbc_anim_deform(a);
    pos = mbc_anim_positions(a);
    nrm = mbc_anim_normals_q14(a);
    for (i = 0; i < 3u * m->vertex_count; i++)
        s += (uint32_t)pos[i] + (uint32_t)nrm[i];
    fuzz_model_sum += s;
    free(a);
    return NULL;
}

/* NULL, or the broken promise (a finding). */
static const char *fuzz_model_one(const uint8_t *data, size_t size)
{
    static const unsigned flags[2] = { 0, MBC_MODEL_SKIP_CRC };
    uint8_t *buf = (uint8_t *)malloc(size ? size : 1);
    const char *bad = NULL;
    int k;
    if (!buf)
        return NULL;
    memcpy(buf, data, size);
    for (k = 0; k < 2 && !bad; k++) {
        mbc_model m;
        int rc;
        memset(&m, 0xA5, sizeof m);
        rc = mbc_model_load(&m, buf, size, flags[k]);
        if (rc != MBC_OK) {
            size_t i;
            const uint8_t *z = (const uint8_t *)&m;
            if (rc > 0 || rc < MBC_ERROR_MIN)
                bad = "mbc_model_load returned an unknown code";
            for (i = 0; i < sizeof m && !bad; i++)
                if (z[i])
                    bad = "handle not zeroed on error";
            continue;
        }
        if (!(bad = fuzz_model_check(&m)))
            bad = fuzz_model_anim(&m);
    }
    free(buf);
    return bad;
}

#endif
