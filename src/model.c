/* Packed model loader (docs/model-format.md): validates everything once so
 * that the accessors below can read the caller's buffer without checks. */
#include "mbc/model.h"
#include "mbc/error.h"
#include "bytes.h"
#include "crc32.h"

#define HEADER_SIZE 32u
#define ENTRY_SIZE 16u

/* Record sizes in bytes (the file's layout, docs/model-format.md). */
enum {
    SZ_VERT = 12, SZ_TRIS = 6, SZ_NBRO = 4, SZ_PAIR = 4, SZ_AU = 32,
    SZ_JAW = 32, SZ_FEP = 16, SZ_FEPE = 4, SZ_FPT = 20, SZ_CNTR = 12, SZ_NAME = 32, SZ_SHAD = 1
};

/* Where a known section is, and its record count; `present` has a bit per
 * known tag found. */
enum { S_NAME, S_VERT, S_TRIS, S_NBRO, S_NBRS, S_AUS, S_AUIN, S_JAW, S_JAWV,
       S_FEPS, S_FEPE, S_FPTS, S_CNTR, S_SHAD, S_KNOWN };
typedef struct section { uint32_t off, count; } section;
typedef struct tables { section s[S_KNOWN]; uint32_t present; } tables;
#define HAS(t, i) (((t)->present >> (i)) & 1u)
#define REQUIRED ((1u << S_VERT) | (1u << S_TRIS) | (1u << S_NBRO) | (1u << S_NBRS) | (1u << S_CNTR))

/* The tags as little-endian words (one compare a tag). */
static const uint32_t section_tags[S_KNOWN] = {
    MBC_TAG('N', 'A', 'M', 'E'), MBC_TAG('V', 'E', 'R', 'T'), MBC_TAG('T', 'R', 'I', 'S'),
    MBC_TAG('N', 'B', 'R', 'O'), MBC_TAG('N', 'B', 'R', 'S'), MBC_TAG('A', 'U', 'S', '_'),
    MBC_TAG('A', 'U', 'I', 'N'), MBC_TAG('J', 'A', 'W', '_'), MBC_TAG('J', 'A', 'W', 'V'),
    MBC_TAG('F', 'E', 'P', 'S'), MBC_TAG('F', 'E', 'P', 'E'), MBC_TAG('F', 'P', 'T', 'S'),
    MBC_TAG('C', 'N', 'T', 'R'), MBC_TAG('S', 'H', 'A', 'D')
};
static const uint8_t section_record_size[S_KNOWN] = {
    0, SZ_VERT, SZ_TRIS, SZ_NBRO, SZ_PAIR, SZ_AU, SZ_PAIR, SZ_JAW, SZ_PAIR,
    SZ_FEP, SZ_FEPE, SZ_FPT, SZ_CNTR, SZ_SHAD
};

static int tag_index(const uint8_t *p)
{
    uint32_t tag = mbc_rd_u32(p);
    int i;
    for (i = 0; i < S_KNOWN; i++)
        if (tag == section_tags[i])
            return i;
    return -1;
}

static int coord_ok(int32_t c)
{
    return c > -MBC_MODEL_MAX_COORD_Q16 && c < MBC_MODEL_MAX_COORD_Q16;
}

/* A name field: printable ASCII, at least one character, NUL-padded, and a
 * NUL before the end of the field. Two such fields hold the same name
 * exactly when their bytes are the same. */
static int name_ok(const uint8_t *p, uint32_t field)
{
    uint32_t i, n = 0;
    while (n < field && p[n] != 0) {
        if (p[n] < 0x21 || p[n] > 0x7e)
            return 0;
        n++;
    }
    if (n == 0 || n == field)
        return 0;
    for (i = n; i < field; i++)
        if (p[i] != 0)
            return 0;
    return 1;
}

/* Is the name field at p (checked by name_ok) the same as one of the
 * `count` fields before it, `stride` bytes apart? */
static int name_seen(const uint8_t *p, uint32_t count, uint32_t stride, uint32_t field)
{
    const uint8_t *q;
    uint32_t k;
    for (q = p - stride * count; q < p; q += stride) {
        for (k = 0; k < field && q[k] == p[k]; k++)
            ;
        if (k == field)
            return 1;
    }
    return 0;
}

static int str_eq(const char *a, const char *b)
{
    while (*a && *a == *b) {
        a++;
        b++;
    }
    return *a == *b;
}

/* Header and section table: every offset and size inside the file, on a
 * 4-byte boundary, no two sections overlapping, no known tag twice. */
static int read_table(const uint8_t *b, uint32_t size, unsigned flags, tables *t)
{
    uint32_t hsize = mbc_rd_u16(b + 16), nsec = mbc_rd_u16(b + 18), table_end, i, j;
    if (hsize < HEADER_SIZE || (hsize & 3u) || hsize > size)
        return MBC_EHEADER;
    if (mbc_rd_u32(b + 24) != 0)       /* required-feature bits this reader lacks */
        return MBC_EUNSUPPORTED;
    if (nsec > MBC_MODEL_MAX_SECTIONS)
        return MBC_ELIMIT;
    table_end = hsize + nsec * ENTRY_SIZE;
    if (table_end > size)
        return MBC_ESECTION;
    if (!(flags & MBC_MODEL_SKIP_CRC) && mbc_crc32(0, b + 16, size - 16) != mbc_rd_u32(b + 12))
        return MBC_ECRC;
    for (i = 0; i < nsec; i++) {
        const uint8_t *e = b + hsize + i * ENTRY_SIZE;
        uint32_t off = mbc_rd_u32(e + 4), len = mbc_rd_u32(e + 8), count = mbc_rd_u32(e + 12), rs;
        int k = tag_index(e);
        if ((off & 3u) || off < table_end || off > size || len > size - off)
            return MBC_ESECTION;
        for (j = 0; j < i; j++) {       /* overlap with an earlier section? */
            const uint8_t *o = b + hsize + j * ENTRY_SIZE;
            uint32_t ooff = mbc_rd_u32(o + 4), olen = mbc_rd_u32(o + 8);
            if (len && olen && off < ooff + olen && ooff < off + len)
                return MBC_ESECTION;
        }
        if (k < 0)
            continue;                   /* newer minor version: skip what we don't know */
        if (HAS(t, k))
            return MBC_ESECTION;
        t->present |= 1u << k;
        t->s[k].off = off;
        t->s[k].count = count;
        /* count records of rs bytes fill the section exactly (NAME: one field) */
        rs = section_record_size[k];
        if (k == S_NAME ? len != SZ_NAME : (len % rs != 0 || count != len / rs))
            return MBC_ESECTION;
    }
    return MBC_OK;
}

/* Sections a and b come together: 1 when both are there, 0 when neither,
 * MBC_EMISSING for one without the other. */
static int pair(const tables *t, int a, int b)
{
    return HAS(t, a) != HAS(t, b) ? MBC_EMISSING : (int)HAS(t, a);
}

static int check_geometry(mbc_model *m, const section *s)
{
    uint32_t i, k;
    const uint8_t *b = m->base;
    if (s[S_VERT].count < 3 || s[S_TRIS].count < 1)
        return MBC_ECOUNT;
    if (s[S_VERT].count > MBC_MODEL_MAX_VERTICES || s[S_TRIS].count > MBC_MODEL_MAX_TRIANGLES)
        return MBC_ELIMIT;
    m->vertex_count = (uint16_t)s[S_VERT].count;
    m->triangle_count = (uint16_t)s[S_TRIS].count;
    for (i = 0; i < 3u * m->vertex_count; i++)
        if (!coord_ok(mbc_rd_i32(b + m->off_vert + 4u * i)))
            return MBC_EVALUE;
    for (i = 0; i < m->triangle_count; i++) {
        const uint8_t *t = b + m->off_tris + SZ_TRIS * i;
        uint16_t a = mbc_rd_u16(t), c = mbc_rd_u16(t + 2), d = mbc_rd_u16(t + 4);
        if (a >= m->vertex_count || c >= m->vertex_count || d >= m->vertex_count)
            return MBC_EINDEX;
        if (a == c || c == d || a == d)
            return MBC_EVALUE;
    }
    /* Neighbour lists: offsets start at 0, never decrease, end at the entry count. */
    if (s[S_NBRO].count != m->vertex_count + 1u)
        return MBC_ECOUNT;
    m->neighbour_entry_count = s[S_NBRS].count;
    if (mbc_rd_u32(b + m->off_nbro) != 0 ||
        mbc_rd_u32(b + m->off_nbro + 4u * m->vertex_count) != m->neighbour_entry_count)
        return MBC_EINDEX;
    for (i = 0; i < m->vertex_count; i++) {
        uint32_t first = mbc_rd_u32(b + m->off_nbro + 4u * i);
        uint32_t end = mbc_rd_u32(b + m->off_nbro + 4u * i + 4u), sum = 0;
        if (end < first || end > m->neighbour_entry_count)
            return MBC_EINDEX;
        for (k = first; k < end; k++) {
            const uint8_t *e = b + m->off_nbrs + SZ_PAIR * k;
            uint16_t v = mbc_rd_u16(e);
            if (v >= m->vertex_count || v == i)
                return MBC_EINDEX;
            sum += mbc_rd_u16(e + 2);
        }
        if (end > first && sum != MBC_Q15_ONE)  /* eq 4.1 must reproduce a uniform move */
            return MBC_EVALUE;
    }
    return MBC_OK;
}

static int check_pairs(const mbc_model *m, uint32_t off, uint32_t count)
{
    uint32_t k;
    for (k = 0; k < count; k++) {
        const uint8_t *e = m->base + off + SZ_PAIR * k;
        if (mbc_rd_u16(e) >= m->vertex_count)
            return MBC_EINDEX;
        if (mbc_rd_u16(e + 2) > MBC_Q15_ONE)
            return MBC_EVALUE;
    }
    return MBC_OK;
}

static int check_aus(mbc_model *m, const tables *t)
{
    const section *s = t->s;
    uint32_t i;
    int err;
    if ((err = pair(t, S_AUS, S_AUIN)) <= 0)
        return err;
    if (s[S_AUS].count > MBC_MODEL_MAX_AUS)
        return MBC_ELIMIT;
    m->au_count = (uint16_t)s[S_AUS].count;
    m->influence_entry_count = s[S_AUIN].count;
    if ((err = check_pairs(m, m->off_auin, m->influence_entry_count)) != MBC_OK)
        return err;
    for (i = 0; i < m->au_count; i++) {
        const uint8_t *r = m->base + m->off_aus + SZ_AU * i;
        mbc_au_info au;
        int32_t pa[3], pe[3];
        uint16_t v0, w0;
        if (!name_ok(r, MBC_MODEL_AU_NAME_LEN))
            return MBC_EVALUE;
        mbc_model_au(m, i, &au);
        if (au.attach >= m->vertex_count || au.effect >= m->vertex_count)
            return MBC_EINDEX;
        if (au.attach == au.effect || au.side > MBC_AU_RIGHT)
            return MBC_EVALUE;
        if (au.min_pct < -1000 || au.max_pct > 1000 || au.min_pct > au.stationary_pct ||
            au.stationary_pct > au.max_pct)
            return MBC_EVALUE;
        if (au.influence_count < 1 || au.influence_first > m->influence_entry_count ||
            au.influence_count > m->influence_entry_count - au.influence_first)
            return MBC_EINDEX;
        mbc_model_au_influence(m, au.influence_first, &v0, &w0);
        if (v0 != au.effect || w0 != MBC_Q15_ONE)   /* the effect vertex moves fully, first */
            return MBC_EVALUE;
        mbc_model_vertex(m, au.attach, pa);
        mbc_model_vertex(m, au.effect, pe);
        if (pa[0] == pe[0] && pa[1] == pe[1] && pa[2] == pe[2])  /* rest length 0 */
            return MBC_EVALUE;
        if (name_seen(r, i, SZ_AU, MBC_MODEL_AU_NAME_LEN))
            return MBC_EVALUE;
    }
    return MBC_OK;
}

static int check_jaw(mbc_model *m, const tables *t)
{
    const section *s = t->s;
    mbc_jaw_info jaw;
    int64_t len2 = 0;
    int i;
    if ((i = pair(t, S_JAW, S_JAWV)) <= 0)
        return i;
    if (s[S_JAW].count != 1 || s[S_JAWV].count > 0xffffu)
        return MBC_ECOUNT;
    m->has_jaw = 1;
    m->jaw_vertex_count = (uint16_t)s[S_JAWV].count;
    (void)mbc_model_jaw(m, &jaw);
    if (jaw.au >= m->au_count)
        return MBC_EINDEX;
    for (i = 0; i < 3; i++) {
        if (!coord_ok(jaw.pivot_q16[i]) || jaw.axis_q16[i] < -65536 || jaw.axis_q16[i] > 65536)
            return MBC_EVALUE;
        len2 += (int64_t)jaw.axis_q16[i] * jaw.axis_q16[i];
    }
    /* unit axis within 1 %: |a|^2 in Q32 */
    if (len2 < (int64_t)4252017623LL || len2 > (int64_t)4337916969LL)
        return MBC_EVALUE;
    if (jaw.max_angle_deg_q16 < 0 || jaw.max_angle_deg_q16 > 90 * 65536)
        return MBC_EVALUE;
    return check_pairs(m, m->off_jawv, m->jaw_vertex_count);
}

static int check_feps(mbc_model *m, const tables *t)
{
    const section *s = t->s;
    uint32_t i, k;
    int err;
    if ((err = pair(t, S_FEPS, S_FEPE)) <= 0)
        return err;
    if (s[S_FEPS].count > MBC_MODEL_MAX_FEPS)
        return MBC_ELIMIT;
    if (m->au_count == 0)
        return MBC_EMISSING;
    m->fep_count = (uint16_t)s[S_FEPS].count;
    m->fep_entry_count = s[S_FEPE].count;
    for (k = 0; k < m->fep_entry_count; k++) {
        uint16_t au;
        int16_t pct;
        mbc_au_info a;
        mbc_model_fep_entry(m, k, &au, &pct);
        if (au >= m->au_count)
            return MBC_EINDEX;
        mbc_model_au(m, au, &a);
        if (pct < a.min_pct || pct > a.max_pct)
            return MBC_EVALUE;
    }
    for (i = 0; i < m->fep_count; i++) {
        const uint8_t *r = m->base + m->off_feps + SZ_FEP * i;
        mbc_fep_info f;
        if (!name_ok(r, MBC_MODEL_FEP_NAME_LEN))
            return MBC_EVALUE;
        mbc_model_fep(m, i, &f);
        if (f.first > m->fep_entry_count || f.count > m->fep_entry_count - f.first)
            return MBC_EINDEX;
        if (name_seen(r, i, SZ_FEP, MBC_MODEL_FEP_NAME_LEN))
            return MBC_EVALUE;
    }
    return MBC_OK;
}

static int check_points(mbc_model *m, const tables *t)
{
    const section *s = t->s;
    uint32_t i;
    int32_t c[3];
    if (HAS(t, S_FPTS)) {
        if (s[S_FPTS].count > MBC_MODEL_MAX_FEATURE_POINTS)
            return MBC_ELIMIT;
        m->feature_point_count = (uint16_t)s[S_FPTS].count;
        for (i = 0; i < m->feature_point_count; i++) {
            const uint8_t *r = m->base + m->off_fpts + SZ_FPT * i;
            if (!name_ok(r, MBC_MODEL_FP_NAME_LEN))
                return MBC_EVALUE;
            if (mbc_rd_u16(r + 16) >= m->vertex_count)
                return MBC_EINDEX;
        }
    }
    if (HAS(t, S_SHAD) && s[S_SHAD].count != m->vertex_count)
        return MBC_ECOUNT;               /* one shade a vertex */
    if (s[S_CNTR].count != 1)
        return MBC_ECOUNT;
    mbc_model_centre(m, c);
    for (i = 0; i < 3; i++)
        if (!coord_ok(c[i]))
            return MBC_EVALUE;
    if (HAS(t, S_NAME)) {
        const uint8_t *p = m->base + s[S_NAME].off;
        if (!name_ok(p, SZ_NAME))
            return MBC_EVALUE;
        for (i = 0; i < SZ_NAME; i++)    /* the name and its NUL padding */
            m->name[i] = (char)p[i];
    }
    return MBC_OK;
}

static int load(mbc_model *m, const uint8_t *b, size_t len, unsigned flags)
{
    tables t;
    uint32_t size;
    int i, err;
    t.present = 0;
    for (i = 0; i < S_KNOWN; i++)       /* absent sections: offset 0 (off_shad says none) */
        t.s[i].off = t.s[i].count = 0;
    if (len < HEADER_SIZE)
        return MBC_ETRUNC;
    if (mbc_rd_u32(b) != MBC_TAG('M', 'B', 'C', 'M'))
        return MBC_EMAGIC;
    if (mbc_rd_u16(b + 4) != MBC_MODEL_VERSION_MAJOR)
        return MBC_EVERSION;
    size = mbc_rd_u32(b + 8);
    if (size < HEADER_SIZE || (size & 3u))
        return MBC_EHEADER;
    if (size > len)
        return MBC_ETRUNC;
    if ((err = read_table(b, size, flags, &t)) != MBC_OK)
        return err;
    if ((t.present & REQUIRED) != REQUIRED)
        return MBC_EMISSING;
    m->base = b;
    m->size = size;
    m->crc = mbc_rd_u32(b + 12);
    m->version_minor = mbc_rd_u16(b + 6);
    m->model_id = mbc_rd_u32(b + 20);
    m->off_vert = t.s[S_VERT].off; m->off_tris = t.s[S_TRIS].off;
    m->off_nbro = t.s[S_NBRO].off; m->off_nbrs = t.s[S_NBRS].off;
    m->off_aus = t.s[S_AUS].off;   m->off_auin = t.s[S_AUIN].off;
    m->off_jaw = t.s[S_JAW].off;   m->off_jawv = t.s[S_JAWV].off;
    m->off_feps = t.s[S_FEPS].off; m->off_fepe = t.s[S_FEPE].off;
    m->off_fpts = t.s[S_FPTS].off; m->off_cntr = t.s[S_CNTR].off;
    m->off_shad = t.s[S_SHAD].off;
    if ((err = check_geometry(m, t.s)) != MBC_OK || (err = check_aus(m, &t)) != MBC_OK ||
        (err = check_jaw(m, &t)) != MBC_OK || (err = check_feps(m, &t)) != MBC_OK)
        return err;
    return check_points(m, &t);
}

static void zero_model(mbc_model *m)
{
    uint32_t i;
    for (i = 0; i < sizeof *m; i++)
        ((uint8_t *)m)[i] = 0;
}

int mbc_model_load(mbc_model *m, const void *buf, size_t len, unsigned flags)
{
    int err;
    if (!m)
        return MBC_EINVAL;
    zero_model(m);
    if (!buf)
        return MBC_EINVAL;
    err = load(m, (const uint8_t *)buf, len, flags);
    if (err != MBC_OK)
        zero_model(m);
    return err;
}

/* ---- accessors ----------------------------------------------------------- */

void mbc_model_vertex(const mbc_model *m, uint32_t i, int32_t xyz_q16[3])
{
    const uint8_t *p = m->base + m->off_vert + SZ_VERT * i;
    xyz_q16[0] = mbc_rd_i32(p);
    xyz_q16[1] = mbc_rd_i32(p + 4);
    xyz_q16[2] = mbc_rd_i32(p + 8);
}

void mbc_model_triangle(const mbc_model *m, uint32_t i, uint16_t abc[3])
{
    const uint8_t *p = m->base + m->off_tris + SZ_TRIS * i;
    abc[0] = mbc_rd_u16(p);
    abc[1] = mbc_rd_u16(p + 2);
    abc[2] = mbc_rd_u16(p + 4);
}

const uint8_t *mbc_model_shades(const mbc_model *m)
{
    return m->off_shad ? m->base + m->off_shad : 0;
}

const uint16_t *mbc_model_triangles_in_place(const mbc_model *m)
{
    static const uint16_t one = 1;
    const uint8_t *p = m->base + m->off_tris;
    if (*(const uint8_t *)&one != 1 || ((uintptr_t)p & 1u) != 0)
        return 0;
    return (const uint16_t *)(const void *)p;
}

void mbc_model_neighbours(const mbc_model *m, uint32_t v, uint32_t *first, uint32_t *count)
{
    const uint8_t *p = m->base + m->off_nbro + SZ_NBRO * v;
    *first = mbc_rd_u32(p);
    *count = mbc_rd_u32(p + 4) - *first;
}

static void read_pair(const uint8_t *p, uint16_t *vertex, uint16_t *weight_q15)
{
    *vertex = mbc_rd_u16(p);
    *weight_q15 = mbc_rd_u16(p + 2);
}

void mbc_model_neighbour(const mbc_model *m, uint32_t k, uint16_t *vertex, uint16_t *weight_q15)
{
    read_pair(m->base + m->off_nbrs + SZ_PAIR * k, vertex, weight_q15);
}

void mbc_model_au(const mbc_model *m, uint32_t i, mbc_au_info *au)
{
    const uint8_t *p = m->base + m->off_aus + SZ_AU * i;
    int k;
    for (k = 0; k < MBC_MODEL_AU_NAME_LEN; k++)
        au->name[k] = (char)p[k];
    au->name[MBC_MODEL_AU_NAME_LEN] = 0;
    au->attach = mbc_rd_u16(p + 8);
    au->effect = mbc_rd_u16(p + 10);
    au->min_pct = mbc_rd_i16(p + 12);
    au->max_pct = mbc_rd_i16(p + 14);
    au->stationary_pct = mbc_rd_i16(p + 16);
    au->side = mbc_rd_u16(p + 18);
    au->influence_first = mbc_rd_u32(p + 20);
    au->influence_count = mbc_rd_u32(p + 24);
}

void mbc_model_au_influence(const mbc_model *m, uint32_t k, uint16_t *vertex, uint16_t *weight_q15)
{
    read_pair(m->base + m->off_auin + SZ_PAIR * k, vertex, weight_q15);
}

int mbc_model_jaw(const mbc_model *m, mbc_jaw_info *jaw)
{
    const uint8_t *p = m->base + m->off_jaw;
    int i;
    if (!m->has_jaw)
        return MBC_EMISSING;
    for (i = 0; i < 3; i++) {
        jaw->pivot_q16[i] = mbc_rd_i32(p + 4 * i);
        jaw->axis_q16[i] = mbc_rd_i32(p + 12 + 4 * i);
    }
    jaw->max_angle_deg_q16 = mbc_rd_i32(p + 24);
    jaw->au = mbc_rd_u16(p + 28);
    jaw->vertex_count = m->jaw_vertex_count;
    return MBC_OK;
}

void mbc_model_jaw_vertex(const mbc_model *m, uint32_t k, uint16_t *vertex, uint16_t *weight_q15)
{
    read_pair(m->base + m->off_jawv + SZ_PAIR * k, vertex, weight_q15);
}

void mbc_model_fep(const mbc_model *m, uint32_t i, mbc_fep_info *fep)
{
    const uint8_t *p = m->base + m->off_feps + SZ_FEP * i;
    int k;
    for (k = 0; k < MBC_MODEL_FEP_NAME_LEN; k++)
        fep->name[k] = (char)p[k];
    fep->name[MBC_MODEL_FEP_NAME_LEN] = 0;
    fep->first = mbc_rd_u16(p + 12);
    fep->count = mbc_rd_u16(p + 14);
}

void mbc_model_fep_entry(const mbc_model *m, uint32_t k, uint16_t *au, int16_t *pct)
{
    const uint8_t *p = m->base + m->off_fepe + SZ_FEPE * k;
    *au = p[0];
    *pct = mbc_rd_i16(p + 2);
}

void mbc_model_feature_point(const mbc_model *m, uint32_t i, char name[MBC_MODEL_FP_NAME_LEN], uint16_t *vertex)
{
    const uint8_t *p = m->base + m->off_fpts + SZ_FPT * i;
    int k;
    for (k = 0; k < MBC_MODEL_FP_NAME_LEN; k++)
        name[k] = (char)p[k];
    *vertex = mbc_rd_u16(p + 16);
}

void mbc_model_centre(const mbc_model *m, int32_t xyz_q16[3])
{
    const uint8_t *p = m->base + m->off_cntr;
    xyz_q16[0] = mbc_rd_i32(p);
    xyz_q16[1] = mbc_rd_i32(p + 4);
    xyz_q16[2] = mbc_rd_i32(p + 8);
}

int mbc_model_find_au(const mbc_model *m, const char *name)
{
    uint32_t i;
    mbc_au_info au;
    if (!m || !name)
        return MBC_EINVAL;
    for (i = 0; i < m->au_count; i++) {
        mbc_model_au(m, i, &au);
        if (str_eq(au.name, name))
            return (int)i;
    }
    return MBC_EMISSING;
}

int mbc_model_find_fep(const mbc_model *m, const char *name)
{
    uint32_t i;
    mbc_fep_info f;
    if (!m || !name)
        return MBC_EINVAL;
    for (i = 0; i < m->fep_count; i++) {
        mbc_model_fep(m, i, &f);
        if (str_eq(f.name, name))
            return (int)i;
    }
    return MBC_EMISSING;
}

int mbc_model_find_feature_point(const mbc_model *m, const char *name)
{
    uint32_t i;
    char n[MBC_MODEL_FP_NAME_LEN];
    uint16_t v;
    if (!m || !name)
        return MBC_EINVAL;
    for (i = 0; i < m->feature_point_count; i++) {
        mbc_model_feature_point(m, i, n, &v);
        if (str_eq(n, name))
            return (int)i;
    }
    return MBC_EMISSING;
}
