/* Vertex projection (eq 3.4), lighting, back-face culling, clipping and the
 * per-frame triangle store (include/mbc/render.h, docs/rendering.md).
 *
 * Every vertex gets an outcode against six planes of eye space: near z = D,
 * far z = F and the guard band |x_E| <= gx z_E, |y_E| <= gy z_E (the screen
 * plus MBC_RENDER_GUARD_PX pixels on each side). A triangle inside all of
 * them is projected once per vertex; one with all corners outside one plane
 * is dropped; the rest are clipped (Sutherland-Hodgman, in eye space where
 * attributes are linear) into a polygon of up to 9 corners, drawn as a fan
 * of pool vertices. Screen coordinates are Q8 (1/256 pixel) and never exceed
 * the guard band, so the rasteriser's products fit in 64 bits. */
#include "mbc/error.h"
#include "render_internal.h"
#include "transform_apply.h"


/* ---- Projection -------------------------------------------------------------- */

static uint8_t outcode(const mbc_render *r, int64_t x, int64_t y, int64_t z)
{
    uint8_t oc = 0;
    int64_t gxz = (int64_t)r->gx_q16 * z, gyz = (int64_t)r->gy_q16 * z; /* Q32 */
    int64_t xs = x * 65536, ys = y * 65536;

    if (z < r->cam.near_q16) oc |= R_OUT_NEAR;
    if (z > r->cam.far_q16) oc |= R_OUT_FAR;
    if (xs < -gxz) oc |= R_OUT_LEFT;
    if (xs > gxz) oc |= R_OUT_RIGHT;
    if (ys > gyz) oc |= R_OUT_TOP;
    if (ys < -gyz) oc |= R_OUT_BOTTOM;
    return oc;
}

/* Eq 3.4 for a point inside all planes (D <= z <= F, inside the guard band). */
static void project(const mbc_render *r, r_vert *v, int64_t x, int64_t y, int64_t z)
{
    int64_t w = mbc_sdiv64(((int64_t)r->cam.near_q16 << 30) + z / 2, z);  /* D / z_E, Q30 */
    int64_t a = (x * w) >> 22;                                     /* x_E w, Q24 */
    int64_t b = (y * w) >> 22;

    v->w_q30 = (uint32_t)w;
    v->x_q8 = (int32_t)((int64_t)r->width * 128 + ((a * r->mx_q16 + ((int64_t)1 << 31)) >> 32));
    v->y_q8 = (int32_t)((int64_t)r->height * 128 - ((b * r->my_q16 + ((int64_t)1 << 31)) >> 32));
}

/* A vertex the fast projection of mbc_render_add_mesh did not take (outside
 * the near/far planes, or outside the guard band there): its outcode, and
 * its projection if it is inside all planes after all (a rounding). */
static void project_slow(mbc_render *r, uint32_t slot, const mbc_q16_t p[3])
{
    r->vclip[slot] = outcode(r, p[0], p[1], p[2]);
    if (r->vclip[slot] == 0)
        project(r, &r->vert[slot], p[0], p[1], p[2]);
}

static uint8_t light_vertex(const mbc_render_params *p, const int16_t n[3])
{
    int32_t d = ((int32_t)n[0] * p->light_dir_q14[0] + (int32_t)n[1] * p->light_dir_q14[1] +
                 (int32_t)n[2] * p->light_dir_q14[2]) >> 14; /* Q14 */
    int32_t i = p->ambient;

    if (d > 0)
        i += (p->diffuse * d + 8192) >> 14;
    return (uint8_t)(i > 255 ? 255 : i);
}

/* ---- Triangle store ---------------------------------------------------------- */

/* Keep triangle `ref` (front-facing: screen rows go down, so counter-
 * clockwise as the viewer sees it, OpenGL's GL_CCW front face, has a
 * negative signed area) of projected vertices a, b, c when it has pixel
 * rows on screen. */
R_ALWAYS_INLINE void store_front(mbc_render *r, uint32_t a, uint32_t b, uint32_t c, uint32_t ref)
{
    const r_vert *va = &r->vert[a], *vb = &r->vert[b], *vc = &r->vert[c];
    int32_t ymin = va->y_q8, ymax = va->y_q8, xmin = va->x_q8, xmax = va->x_q8, top, bot, cl;

    if (vb->y_q8 < ymin) ymin = vb->y_q8;
    if (vb->y_q8 > ymax) ymax = vb->y_q8;
    if (vc->y_q8 < ymin) ymin = vc->y_q8;
    if (vc->y_q8 > ymax) ymax = vc->y_q8;
    if (vb->x_q8 < xmin) xmin = vb->x_q8;
    if (vb->x_q8 > xmax) xmax = vb->x_q8;
    if (vc->x_q8 < xmin) xmin = vc->x_q8;
    if (vc->x_q8 > xmax) xmax = vc->x_q8;
    /* rows whose centre lies in (ymin, ymax]; on the screen, a column whose
     * centre lies in [xmin, xmax) (a centre at xmax is on right edges
     * only, never covered): cl, the first with a centre at or right of
     * xmin (or column 0), must be one. Triangles between two columns'
     * centres cover nothing and take no set-up. */
    top = ((ymin - R_HALF) >> R_SUB) + 1;
    bot = (ymax - R_HALF) >> R_SUB;
    cl = (xmin + R_HALF - 1) >> R_SUB;
    if (cl < 0)
        cl = 0;
    if (top > bot || bot < 0 || top >= r->height || cl >= (int32_t)r->width || cl * R_ONE + R_HALF >= xmax) {
        r->stats.rejected++;
        return;
    }
    if (r->ntri >= r->max_triangles) {
        r->stats.dropped++;
        return;
    }
    r->ref[r->ntri] = (uint16_t)ref;
    r->bucket[r->ntri] = (uint8_t)((uint32_t)(top < 0 ? 0 : top) >> r->sort_shift);
    r->ntri++;
    r->stats.kept++;
}

/* A fan triangle of clip pool vertices (slots a, b, c). */
static void store_pool_triangle(mbc_render *r, uint16_t a, uint16_t b, uint16_t c)
{
    const r_vert *va = &r->vert[a], *vb = &r->vert[b], *vc = &r->vert[c];
    int64_t area2 = (int64_t)(vb->x_q8 - va->x_q8) * (vc->y_q8 - va->y_q8) -
                    (int64_t)(vc->x_q8 - va->x_q8) * (vb->y_q8 - va->y_q8);
    uint16_t *t;

    if (area2 == 0 || (area2 > 0 && !(r->params.flags & MBC_RENDER_NO_CULL))) {
        r->stats.culled++;
        return;
    }
    if (r->nptri >= MBC_RENDER_CLIP_POOL) {   /* cannot happen: a fan of n pool vertices has n - 2 */
        r->stats.dropped++;
        return;
    }
    t = r->ptri[r->nptri];
    t[0] = a;
    t[1] = b;
    t[2] = c;
    store_front(r, a, b, c, R_REF_POOL + r->nptri++);
}

/* ---- Clipping ------------------------------------------------------------------ */

typedef struct cvert {
    int64_t p[3];           /* eye space Q16.16 */
    int32_t u, v, l;        /* u Q0.16 (seam applied, < 2^17), v Q0.16, light 0..255 */
} cvert;

#define MAXPOLY 9

/* Signed distance to plane k (>= 0 inside), Q32. */
static int64_t plane_dist(const mbc_render *r, int k, const cvert *c)
{
    switch (k) {
    case 0: return (c->p[2] - r->cam.near_q16) * 65536;
    case 1: return (r->cam.far_q16 - c->p[2]) * 65536;
    case 2: return (int64_t)r->gx_q16 * c->p[2] + c->p[0] * 65536;
    case 3: return (int64_t)r->gx_q16 * c->p[2] - c->p[0] * 65536;
    case 4: return (int64_t)r->gy_q16 * c->p[2] - c->p[1] * 65536;
    default: return (int64_t)r->gy_q16 * c->p[2] + c->p[1] * 65536;
    }
}

static int32_t lerp32(int32_t a, int32_t b, int64_t t_q30)
{
    return (int32_t)(a + (((int64_t)b - a) * t_q30 >> 30));
}

/* The point where the segment a (inside, da >= 0) - b (outside, db < 0) meets the plane. */
static void intersect(const mbc_render *r, int k, const cvert *a, int64_t da, const cvert *b,
                      int64_t db, cvert *o)
{
    int64_t num = da, den = da - db, t;
    int i;

    while (den >= ((int64_t)1 << 32)) {
        num >>= 1;
        den >>= 1;
    }
    t = den > 0 ? (num << 30) / den : 0; /* Q30, 0 <= t < 1 */
    for (i = 0; i < 3; i++)
        o->p[i] = a->p[i] + ((b->p[i] - a->p[i]) * t >> 30);
    o->u = lerp32(a->u, b->u, t);
    o->v = lerp32(a->v, b->v, t);
    o->l = lerp32(a->l, b->l, t);
    if (k == 0 || o->p[2] < r->cam.near_q16) o->p[2] = r->cam.near_q16;
    if (k == 1 || o->p[2] > r->cam.far_q16) o->p[2] = r->cam.far_q16;
}

void r_clip_triangle(mbc_render *r, const mbc_q16_t eye[3][3], const int32_t u[3],
                     const int32_t v[3], const int32_t l[3])
{
    cvert buf[2][MAXPOLY];
    int n = 3, k, i, cur = 0;
    uint32_t base;

    for (i = 0; i < 3; i++) {
        buf[0][i].p[0] = eye[i][0];
        buf[0][i].p[1] = eye[i][1];
        buf[0][i].p[2] = eye[i][2];
        buf[0][i].u = u[i];
        buf[0][i].v = v[i];
        buf[0][i].l = l[i];
    }
    for (k = 0; k < 6 && n >= 3; k++) {
        const cvert *in = buf[cur];
        cvert *out = buf[cur ^ 1];
        int64_t d[MAXPOLY];
        int m = 0, any_out = 0;

        for (i = 0; i < n; i++) {
            d[i] = plane_dist(r, k, &in[i]);
            any_out |= d[i] < 0;
        }
        if (!any_out)
            continue;
        for (i = 0; i < n; i++) {
            int j = i + 1 == n ? 0 : i + 1;
            if (d[i] >= 0)
                out[m++] = in[i];
            if ((d[i] >= 0) != (d[j] >= 0) && m < MAXPOLY) {
                if (d[i] >= 0)
                    intersect(r, k, &in[i], d[i], &in[j], d[j], &out[m++]);
                else
                    intersect(r, k, &in[j], d[j], &in[i], d[i], &out[m++]);
            }
        }
        n = m;
        cur ^= 1;
    }
    if (n < 3) {
        r->stats.rejected++;
        return;
    }
    if (r->npool + (uint32_t)n > MBC_RENDER_CLIP_POOL) {
        r->stats.dropped++;
        return;
    }
    base = r->max_vertices + r->npool;
    r->npool += (uint32_t)n;
    for (i = 0; i < n; i++) {
        const cvert *c = &buf[cur][i];
        r_vert *pv = &r->vert[base + (uint32_t)i];
        project(r, pv, c->p[0], c->p[1], c->p[2]);
        r->puv[base - r->max_vertices + (uint32_t)i][0] = (uint16_t)(c->u & 0xFFFF);
        r->puv[base - r->max_vertices + (uint32_t)i][1] = (uint16_t)(c->v < 0 ? 0 : c->v > 65535 ? 65535 : c->v);
        r->vclip[base + (uint32_t)i] = (uint8_t)((c->u >> 16) & 1 ? R_U_HI : 0);
        r->vlight[base + (uint32_t)i] = (uint8_t)(c->l < 0 ? 0 : c->l > 255 ? 255 : c->l);
    }
    r->stats.clipped++;
    for (i = 1; i + 1 < n; i++)
        store_pool_triangle(r, (uint16_t)base, (uint16_t)(base + (uint32_t)i),
                            (uint16_t)(base + (uint32_t)i + 1));
}

/* ---- Meshes --------------------------------------------------------------------- */

int mbc_render_add_mesh(mbc_render *r, const mbc_render_mesh *m)
{
    uint32_t i, nv, base, ntri0, npool0, nptri0, culled = 0, rejected = 0;
    r_mesh *mesh;
    mbc_render_stats st0;
    int lit_normals, lit_given, cull;

    if (!r || !m)
        return MBC_EINVAL;
    if (r->state != R_FRAME)
        return MBC_ESTATE;
    if ((m->vertex_count > 0 && !m->pos_q16) || (m->triangle_count > 0 && !m->tris) ||
        (r->textured && m->vertex_count > 0 && !m->uv))
        return MBC_EINVAL;
    nv = m->vertex_count;
    if (nv > r->max_vertices - r->nvert || r->nmesh >= R_MAX_MESHES ||
        m->triangle_count > R_REF_POOL - r->nref) {
        r->stats.dropped += m->triangle_count;
        return MBC_ELIMIT;
    }
    base = r->nvert;
    mesh = &r->mesh[r->nmesh];
    mesh->tris = m->tris;
    mesh->tri_flags = m->tri_flags;
    mesh->uv = r->textured ? m->uv : NULL;
    mesh->vbase = base;
    mesh->vcount = nv;
    mesh->tbase = r->nref;
    lit_normals = r->lit && m->normal_q14 != NULL;
    lit_given = r->lit && !lit_normals && m->intensity != NULL;
    /* the light first: a mesh's normals may lie in the vertex cache the
     * projection then writes (mbc_render_vertex_memory) */
    {
        /* the light's parameters in locals: the byte stores below may alias
         * r (so -Os reloaded them for every vertex: M4 -1.4 K a frame) */
        const mbc_render_params lp = r->params;
        const int16_t *nrm = m->normal_q14;
        const uint8_t *shade = m->shade, *given = m->intensity;
        uint8_t *vl = r->vlight + base;
        for (i = 0; i < nv; i++) {
            uint32_t l = lit_normals ? light_vertex(&lp, nrm + 3 * i) : lit_given ? given[i] : 255u;
            /* the vertex's shade scales its light: (l s + 127) / 255, exact for s = 255 */
            if (lit_normals && shade)
                l = (l * shade[i] + 127u) / 255u;
            vl[i] = (uint8_t)l;
        }
    }
    {
        /* eq 3.4 (project()) for the vertices inside the near and far planes and
         * the guard band, with the constants in locals; project_slow the rest */
        const int64_t dq = (int64_t)r->cam.near_q16 << 30, zn = r->cam.near_q16, zf = r->cam.far_q16;
        const int64_t mx = r->mx_q16, my = r->my_q16, gxo = r->gxo_q8, gyo = r->gyo_q8;
        const int32_t cx = (int32_t)r->width * 128, cy = (int32_t)r->height * 128;
        const mbc_mat4 *mv = m->model_view;
        r_vert *v = r->vert + base;
        uint8_t *vc = r->vclip + base;
        for (i = 0; i < nv; i++, v++, vc++) {
            mbc_q16_t e[3];
            const mbc_q16_t *p = m->pos_q16 + 3u * i;
            int64_t z;
            if (mv) {
                mbc_apply(mv, p, e, 1);
                p = e;
            }
            z = p[2];
            if (z >= zn && z <= zf) {
                int64_t w = mbc_sdiv64(dq + z / 2, z); /* D / z_E, Q30 */
                int64_t xo = ((((int64_t)p[0] * w) >> 22) * mx + ((int64_t)1 << 31)) >> 32;
                int64_t yo = ((((int64_t)p[1] * w) >> 22) * my + ((int64_t)1 << 31)) >> 32;
                if (xo <= gxo && xo >= -gxo && yo <= gyo && yo >= -gyo) {
                    v->w_q30 = (uint32_t)w;
                    v->x_q8 = cx + (int32_t)xo;
                    v->y_q8 = cy - (int32_t)yo;
                    *vc = 0;
                    continue;
                }
            }
            project_slow(r, base + i, p);
        }
    }
    ntri0 = r->ntri;
    npool0 = r->npool;
    nptri0 = r->nptri;
    st0 = r->stats;
    cull = !(r->params.flags & MBC_RENDER_NO_CULL);
    {
        const uint16_t *t = m->tris;
        const r_vert *vt = r->vert;
        const uint8_t *vcl = r->vclip;
        for (i = 0; i < m->triangle_count; i++, t += 3) {
            uint32_t a = t[0], b = t[1], c = t[2];
            uint8_t oa, ob, oc;

            if (a >= nv || b >= nv || c >= nv) {
                r->ntri = ntri0; /* the mesh is not drawn at all */
                r->npool = npool0;
                r->nptri = nptri0;
                r->stats = st0;
                return MBC_EINDEX;
            }
            a += base;
            b += base;
            c += base;
            oa = vcl[a];
            ob = vcl[b];
            oc = vcl[c];
            if ((oa | ob | oc) == 0) {
                /* back faces and zero areas go before anything else is looked at */
                int64_t area2 = (int64_t)(vt[b].x_q8 - vt[a].x_q8) * (vt[c].y_q8 - vt[a].y_q8) -
                                (int64_t)(vt[c].x_q8 - vt[a].x_q8) * (vt[b].y_q8 - vt[a].y_q8);
                if (area2 == 0 || (area2 > 0 && cull))
                    culled++;
                else
                    store_front(r, a, b, c, mesh->tbase + i);
            } else if (oa & ob & oc) {
                rejected++;
            } else {
                mbc_q16_t eye[3][3];
                int32_t u[3], v[3], l[3];
                int k, j;
                for (k = 0; k < 3; k++) {
                    const mbc_q16_t *p = m->pos_q16 + 3u * t[k];
                    if (m->model_view)
                        mbc_mat4_apply(m->model_view, p, eye[k]);
                    else
                        for (j = 0; j < 3; j++)
                            eye[k][j] = p[j];
                }
                if (m->uv)
                    r_corner_uv(m->uv, t, m->tri_flags ? m->tri_flags[i] : 0u, u, v);
                else
                    u[0] = u[1] = u[2] = v[0] = v[1] = v[2] = 0;   /* untextured */
                l[0] = r->vlight[a];
                l[1] = r->vlight[b];
                l[2] = r->vlight[c];
                r_clip_triangle(r, (const mbc_q16_t(*)[3])eye, u, v, l);
            }
        }
    }
    r->nmesh++;
    r->nref += m->triangle_count;
    r->stats.vertices += nv;
    r->stats.triangles += m->triangle_count;
    r->stats.culled += culled;
    r->stats.rejected += rejected;
    r->nvert += nv;
    if (r->stats.dropped != st0.dropped)
        return MBC_ELIMIT;
    return MBC_OK;
}
