/* The decoder: bitstream parser -> animation engine -> transformation ->
 * rendering engine, all in one caller-provided block (include/mbc/decoder.h). */
#include <string.h>

#include "mbc/decoder.h"
#include "mbc/anim.h"
#include "mbc/bitstream.h"
#include "mbc/error.h"
#include "mbc/transform.h"

/* Fixed viewing set-up (the shared benchmark's): camera 6.2 units in front
 * of the head's centre, 30 degrees vertical field of view, D = 4, F = 9. */
#define VIEW_DISTANCE_Q16 406323      /* 6.2 */
#define VIEW_NEAR_Q16 (4 * 65536)
#define VIEW_FAR_Q16 (9 * 65536)
#define VIEW_FOVY_DEG 30

struct mbc_decoder {
    mbc_model model;
    mbc_decoder_config cfg;
    uint32_t fps;
    mbc_anim *anim;
    mbc_render *render;
    mbc_bs_parser *parser;
    mbc_bs_sink sink;
    mbc_texture texture;
    uint8_t has_texture;
    uint8_t new_session;              /* the packet being parsed starts a new session */
    uint8_t shape_generation;
    uint8_t normals_valid;            /* the animation engine's normals and positions are in the
                                         vertex cache and band memory (no frame has used them) */
    uint32_t shape_have[2];           /* pieces of the current model update received */
    uint32_t shape_count;
    uint32_t shape_iterations;
    mbc_decoder_stats stats;
    uint16_t *texels;                 /* cfg.tex_width x cfg.tex_height RGB565 */
    uint16_t *uv;                     /* 2 a vertex (spherical coordinates, SPEC 5) */
    uint8_t *tri_flags;               /* 1 a triangle (seam / pole corrections) */
    const uint16_t *tris;             /* 3 a triangle: the model's in place, or a copy */
    int16_t *shape_ctrl_q;            /* 3 a vertex: model-update control displacements q */
    uint8_t *shape_shift;             /* their shifts, 4 bits a vertex (mbc_bs_sink) */
    uint8_t *shape_mask;              /* 1 bit a vertex */
    mbc_q16_t *shape_out_q16;         /* the person's rest mesh while it is rebuilt: the
                                         animation engine's scratch (its positions) */
};

static size_t align8(size_t n) { return (n + 7u) & ~(size_t)7u; }

/* The renderer for a config: its band memory (the z-buffer of a band and
 * the set-up cache) also holds the deformed mesh, dead from the end of each
 * frame's mesh addition until the next deformation, as the band memory is
 * outside the bands (made at least that big: band_memory_min). */
static void render_config(const mbc_model *m, const mbc_decoder_config *c, mbc_render_config *rc)
{
    memset(rc, 0, sizeof(*rc));
    rc->width = c->width;
    rc->height = c->height;
    rc->band_lines = c->band_lines;
    rc->max_vertices = m->vertex_count;
    rc->max_triangles = m->triangle_count;
    rc->format = c->format;
    rc->band_memory_min = (uint32_t)m->vertex_count * 12u;
}

static int config_ok(const mbc_model *m, const mbc_decoder_config *c)
{
    return m && c && m->base && c->width >= 2 && c->height >= 2 && c->width <= MBC_RENDER_MAX_SIZE &&
           c->height <= MBC_RENDER_MAX_SIZE && c->band_lines >= 1 && c->band_lines <= c->height &&
           c->format <= MBC_PIX_RGB888 && c->tex_width <= MBC_BS_TEX_MAX_W &&
           (c->fovy_deg == 0 || (c->fovy_deg >= 10 && c->fovy_deg <= 90)) &&
           c->tex_height <= MBC_BS_TEX_MAX_H && !(c->tex_width & (c->tex_width - 1u)) &&
           !(c->tex_height & (c->tex_height - 1u));
}

/* Sizes of the sub-blocks, in layout order. */
static void layout(const mbc_model *m, const mbc_decoder_config *c, size_t part[12])
{
    size_t nv = m->vertex_count, nt = m->triangle_count;
    mbc_render_config rc;
    render_config(m, c, &rc);
    part[0] = align8(sizeof(mbc_decoder));
    /* normal sums in the renderer's vertex cache, positions in its band memory */
    part[1] = align8(mbc_anim_size_shared(m, 1));
    part[2] = align8(mbc_render_size_config(&rc));
    part[3] = align8(mbc_bs_parser_size_tex(c->tex_width, c->tex_height));
    part[4] = align8((size_t)c->tex_width * c->tex_height * 2u);
    part[5] = align8(nv * 2u * 2u);
    part[6] = align8(nt);
    part[7] = mbc_model_triangles_in_place(m) ? 0 : align8(nt * 3u * 2u);
    part[8] = 0;                      /* (eye positions: none, the renderer transforms) */
    part[9] = 0;                      /* (normals stay in model space) */
    /* model-update controls: q, shift, mask */
    part[10] = align8(nv * 3u * 2u) + align8((nv + 1u) / 2u) + align8((nv + 7u) / 8u);
    part[11] = 0;
}

size_t mbc_decoder_size(const mbc_model *m, const mbc_decoder_config *cfg)
{
    size_t part[12], total = 0;
    int i;
    if (!config_ok(m, cfg))
        return 0;
    layout(m, cfg, part);
    if (part[1] == 0 || part[2] == 0)
        return 0;
    for (i = 0; i < 12; i++)
        total += part[i];
    return total;
}

static int update_uv(mbc_decoder *d, const mbc_q16_t *rest)
{
    mbc_q16_t centre[3];
    mbc_model_centre(&d->model, centre);
    return mbc_sphere_uv(rest, d->model.vertex_count, centre, d->tris, d->model.triangle_count,
                         d->uv, d->tri_flags);
}

/* The animation engine deforms into the renderer's vertex cache (its
 * normal sums) and band memory (its positions, when they fit): a frame
 * begun and not yet rendered to its last band ends before that. */
static void end_pending_frame(mbc_decoder *d)
{
    if (mbc_render_busy(d->render))
        mbc_render_abort(d->render);
}

/* Nothing of a person yet: the generic model at rest, empty queues, no
 * model update, at the decoder's frame rate. */
static int reset_person(mbc_decoder *d)
{
    uint32_t i;
    size_t scratch;
    int err;
    void *normal_mem, *position_mem;
    size_t normal_bytes, position_bytes;
    end_pending_frame(d);
    normal_mem = mbc_render_vertex_memory(d->render, &normal_bytes);
    position_mem = mbc_render_band_memory(d->render, &position_bytes);
    if ((err = mbc_anim_init_shared(d->anim, mbc_anim_size_shared(&d->model, 1), &d->model,
                                    d->fps, normal_mem, normal_bytes, position_mem,
                                    position_bytes)) != MBC_OK)
        return err;
    d->normals_valid = 1;
    d->shape_out_q16 = (mbc_q16_t *)mbc_anim_scratch(d->anim, &scratch);
    for (i = 0; i < 3u * d->model.vertex_count; i++)
        d->shape_ctrl_q[i] = 0;
    for (i = 0; i < (d->model.vertex_count + 1u) / 2u; i++)
        d->shape_shift[i] = 0;
    for (i = 0; i < (d->model.vertex_count + 7u) / 8u; i++)
        d->shape_mask[i] = 0;
    d->shape_generation = 0;
    d->shape_have[0] = d->shape_have[1] = 0;
    d->shape_count = d->shape_iterations = 0;
    return update_uv(d, mbc_anim_rest(d->anim));
}

/* A session header that starts a session (the first, another sender, or
 * the same one restarted): everything of the old one goes; the animation
 * clock runs in session ticks and is set to T - 1, where a receiver fed
 * from the start is when it takes packet T (docs/bitstream.md §4); the
 * texture is used when its size fits this decoder's buffer. */
static void start_session(mbc_decoder *d, const mbc_bs_session *s, uint32_t tick)
{
    if (s->fps >= MBC_ANIM_MIN_FPS && s->fps <= MBC_ANIM_MAX_FPS)
        d->fps = s->fps;
    (void)reset_person(d);
    mbc_anim_set_frame(d->anim, tick ? tick - 1u : 0u);
    d->has_texture = 0;
    d->sink.texture = 0;
    d->sink.tex_width = d->sink.tex_height = 0;
    if (s->tex_width && s->tex_height && s->tex_width <= d->cfg.tex_width &&
        s->tex_height <= d->cfg.tex_height &&
        mbc_texture_init(&d->texture, d->texels, s->tex_width, s->tex_height, MBC_PIX_RGB565) == MBC_OK) {
        uint32_t i, n = (uint32_t)s->tex_width * s->tex_height;
        for (i = 0; i < n; i++)
            d->texels[i] = 0xC618;    /* neutral grey until the first pieces arrive */
        d->sink.texture = d->texels;
        d->sink.tex_width = s->tex_width;
        d->sink.tex_height = s->tex_height;
    }
}

/* The person's rest mesh (eq 4.1) from the model update's controls, and its
 * texture coordinates. */
static void shape_rebuild(mbc_decoder *d)
{
    if (mbc_bs_shape_build(&d->model, d->shape_ctrl_q, d->shape_shift, d->shape_mask,
                           d->shape_iterations, d->shape_out_q16) == MBC_OK &&
        mbc_anim_set_rest(d->anim, d->shape_out_q16, d->model.vertex_count) == MBC_OK)
        (void)update_uv(d, mbc_anim_rest(d->anim));
    else
        mbc_anim_deform(d->anim);     /* the positions again (the build's scratch) */
    d->normals_valid = 1;
}

/* A piece of a model update: once every piece of its generation is in,
 * rebuild the person's rest mesh (eq 4.1) and its texture coordinates. */
static void shape_piece(mbc_decoder *d, const mbc_bs_shape_piece *p)
{
    uint32_t i;
    if (!p->applied || p->count == 0 || p->count > 64 || p->piece >= p->count)
        return;
    if (p->generation != d->shape_generation || p->count != d->shape_count) {
        d->shape_generation = p->generation;
        d->shape_count = p->count;
        d->shape_have[0] = d->shape_have[1] = 0;
    }
    d->shape_iterations = p->iterations;
    d->shape_have[p->piece / 32u] |= 1u << (p->piece % 32u);
    for (i = 0; i < d->shape_count; i++)
        if (!(d->shape_have[i / 32u] & (1u << (i % 32u))))
            return;
    /* now: the controls are only good until the parser writes the next
     * generation's pieces into them, which may be later in this very packet */
    end_pending_frame(d);
    shape_rebuild(d);
}

static void on_item(void *user, const mbc_bs_item *it)
{
    mbc_decoder *d = (mbc_decoder *)user;
    switch (it->kind) {
    case MBC_BS_PACKET:
        d->stats.lost += it->u.packet.lost;
        d->new_session = it->u.packet.new_session;
        break;
    case MBC_BS_SESSION:
        if (d->new_session || !d->stats.has_session) {
            start_session(d, &it->u.session, it->tick);
        } else {
            /* a repeated header (a refresh point) keeps the session; only a
             * clock more than a frame off the schedule (a receiver that fell
             * behind, or one that took an old packet for a restart) is set
             * to T - 1 again (docs/bitstream.md §4) */
            uint32_t now = mbc_anim_frame(d->anim);
            if (now + 1u < it->tick || now > it->tick)
                mbc_anim_set_frame(d->anim, it->tick ? it->tick - 1u : 0u);
        }
        d->stats.has_session = 1;
        break;
    case MBC_BS_FACE:
        if (mbc_anim_push_face(d->anim, &it->u.face) != MBC_OK)
            d->stats.events_dropped++;
        break;
    case MBC_BS_MOTION:
        if (mbc_anim_push_motion(d->anim, &it->u.motion) != MBC_OK)
            d->stats.events_dropped++;
        break;
    case MBC_BS_REFRESH:
        (void)mbc_anim_set_state(d->anim, &it->u.refresh.state, it->u.refresh.au_first, it->u.refresh.au_n,
                                 it->u.refresh.has_pose);
        d->normals_valid = 0;         /* the next render deforms: it shows this state */
        break;
    case MBC_BS_SHAPE:
        shape_piece(d, &it->u.shape);
        break;
    case MBC_BS_TEXTURE:
        if (it->u.texture.applied && d->sink.texture)
            d->has_texture = 1;
        break;
    default:
        break;
    }
}

int mbc_decoder_init(mbc_decoder **out, void *mem, size_t size, const mbc_model *m,
                     const mbc_decoder_config *cfg)
{
    size_t part[12], off;
    uint8_t *at[12];                  /* where each sub-block starts */
    mbc_decoder *d;
    mbc_render_config rc;
    mbc_render_camera cam;
    uint32_t i;
    int err;
    if (!out || !mem)
        return MBC_EINVAL;
    *out = 0;
    if (!config_ok(m, cfg))
        return MBC_EINVAL;
    if (((uintptr_t)mem & 7u) != 0)
        return MBC_EALIGN;
    if (size < mbc_decoder_size(m, cfg))
        return MBC_ESMALL;
    layout(m, cfg, part);
    for (i = 0, off = 0; i < 12; off += part[i++])
        at[i] = (uint8_t *)mem + off;
    d = (mbc_decoder *)mem;
    d->model = *m;
    d->cfg = *cfg;
    d->fps = 25;
    d->anim = (mbc_anim *)(void *)at[1];
    render_config(m, cfg, &rc);
    if ((err = mbc_render_init(&d->render, at[2], part[2], &rc)) != MBC_OK)
        return err;
    d->parser = (mbc_bs_parser *)(void *)at[3];
    d->texels = (uint16_t *)(void *)at[4];
    d->uv = (uint16_t *)(void *)at[5];
    d->tri_flags = at[6];
    d->tris = mbc_model_triangles_in_place(m);
    if (!d->tris) {
        uint16_t *copy = (uint16_t *)(void *)at[7];
        for (i = 0; i < m->triangle_count; i++)
            mbc_model_triangle(m, i, copy + 3u * i);
        d->tris = copy;
    }
    d->shape_ctrl_q = (int16_t *)(void *)at[10];
    d->shape_shift = at[10] + align8((size_t)m->vertex_count * 6u);
    d->shape_mask = d->shape_shift + align8(((size_t)m->vertex_count + 1u) / 2u);
    if ((err = mbc_bs_parser_init(d->parser, part[3], m)) != MBC_OK)
        return err;
    if ((err = mbc_render_camera_fovy(&cam, VIEW_NEAR_Q16, VIEW_FAR_Q16,
                                      mbc_deg_to_angle((cfg->fovy_deg ? cfg->fovy_deg : VIEW_FOVY_DEG) * 65536),
                                      cfg->width, cfg->height)) != MBC_OK ||
        (err = mbc_render_set_camera(d->render, &cam)) != MBC_OK)
        return err;
    d->sink.emit = on_item;
    d->sink.user = d;
    d->sink.texture = 0;
    d->sink.tex_width = d->sink.tex_height = 0;
    d->sink.shape_ctrl_q = d->shape_ctrl_q;
    d->sink.shape_shift = d->shape_shift;
    d->sink.shape_mask = d->shape_mask;
    d->has_texture = 0;
    d->new_session = 0;
    {
        mbc_decoder_stats zero = { 0, 0, 0, 0, 0, 0, 0, 0, 0 };
        d->stats = zero;
    }
    if ((err = reset_person(d)) != MBC_OK)
        return err;
    *out = d;
    return MBC_OK;
}

int mbc_decoder_set_texture(mbc_decoder *d, const uint16_t *rgb565, unsigned w, unsigned h)
{
    uint32_t i;
    if (!d || !rgb565 || w > d->cfg.tex_width || h > d->cfg.tex_height ||
        mbc_texture_init(&d->texture, d->texels, w, h, MBC_PIX_RGB565) != MBC_OK)
        return MBC_EINVAL;
    for (i = 0; i < (uint32_t)w * h; i++)
        d->texels[i] = rgb565[i];
    d->has_texture = 1;
    return MBC_OK;
}

mbc_anim *mbc_decoder_anim(mbc_decoder *d) { return d ? d->anim : 0; }

int mbc_decoder_feed(mbc_decoder *d, const uint8_t *packet, size_t len)
{
    int err;
    if (!d || !packet)
        return MBC_EINVAL;
    err = mbc_bs_parse_packet(d->parser, packet, len, &d->sink);
    if (err == MBC_OK) {
        d->stats.packets++;
        d->stats.bytes += (uint32_t)len;
        d->stats.tex_pieces = (uint16_t)mbc_bs_parser_tex_pieces(d->parser);
    } else {
        d->stats.rejected++;
        d->stats.last_error = err;
    }
    return err;
}

void mbc_decoder_advance(mbc_decoder *d)
{
    end_pending_frame(d);
    mbc_anim_step(d->anim);
    mbc_anim_deform(d->anim);
    d->normals_valid = 1;
    d->stats.frames++;
}

int mbc_decoder_set_output(mbc_decoder *d, void *buf0, void *buf1, size_t stride, int whole_frame,
                           mbc_render_band_fn fn, void *user)
{
    if (!d)
        return MBC_EINVAL;
    return mbc_render_set_output(d->render, buf0, buf1, stride, whole_frame, fn, user);
}

/* Light from the upper left, in front of the face: the unit vector towards
 * it in eye space (the camera looks along +z), Q2.14. */
static const int16_t light_eye_q14[3] = { -4681, 7022, -13652 };

/* Model -> world (the head's global motion) -> eye space: the renderer
 * applies `mv` to the positions as it projects them. The normals stay in
 * model space: the light goes the other way instead, through the transpose
 * of the rotation (n . l is the same in both spaces), which saves a normal
 * array and a transform per vertex. */
static void view_transform(const mbc_decoder *d, mbc_mat4 *mv, int16_t light_model_q14[3])
{
    static const mbc_camera camera = { { 0, 0, VIEW_DISTANCE_Q16 }, 0, 0 };
    mbc_mat4 view, model, rot;
    mbc_pose pose;
    uint32_t k;
    mbc_anim_pose(d->anim, &pose);
    mbc_camera_matrix(&camera, &view);
    mbc_pose_matrices(&pose, &model, &rot);
    mbc_mat4_mul(&view, &model, mv);
    mbc_mat4_mul(&view, &rot, &rot);
    for (k = 0; k < 3; k++) {
        int64_t acc = (int64_t)rot.m[0][k] * light_eye_q14[0] + (int64_t)rot.m[1][k] * light_eye_q14[1] +
                      (int64_t)rot.m[2][k] * light_eye_q14[2];
        light_model_q14[k] = (int16_t)mbc_clamp32(mbc_sat32(mbc_shr_round64(acc, 16)), -16384, 16384);
    }
}

int mbc_decoder_render_begin(mbc_decoder *d)
{
    mbc_render_params p;
    mbc_render_mesh mesh;
    mbc_mat4 mv;
    int err;
    if (!d)
        return MBC_EINVAL;
    view_transform(d, &mv, p.light_dir_q14);
    p.texture = d->has_texture ? &d->texture : 0;
    p.flags = MBC_RENDER_LIGHT | (d->cfg.bilinear ? MBC_RENDER_BILINEAR : 0u);
    p.clear_rgb[0] = 38;
    p.clear_rgb[1] = 42;
    p.clear_rgb[2] = 52;
    p.colour_rgb[0] = 224;            /* the untextured head: a skin tone */
    p.colour_rgb[1] = 178;
    p.colour_rgb[2] = 150;
    p.ambient = 96;
    p.diffuse = 176;
    if ((err = mbc_render_begin(d->render, &p)) != MBC_OK)
        return err;
    /* the normals of the current state: gone into the vertex cache if this
     * frame was rendered before (the same positions, computed again) */
    if (!d->normals_valid)
        mbc_anim_deform(d->anim);
    mesh.vertex_count = d->model.vertex_count;
    mesh.triangle_count = d->model.triangle_count;
    mesh.pos_q16 = mbc_anim_positions(d->anim);
    mesh.model_view = &mv;
    mesh.normal_q14 = mbc_anim_normals_q14(d->anim);   /* model space, like the light */
    mesh.intensity = 0;
    mesh.uv = d->uv;
    mesh.tris = d->tris;
    mesh.tri_flags = d->tri_flags;
    mesh.shade = mbc_model_shades(&d->model);           /* the mouth pocket's shadow */
    err = mbc_render_add_mesh(d->render, &mesh);
    d->normals_valid = 0;
    return err == MBC_ELIMIT ? MBC_OK : err;
}

int mbc_decoder_render(mbc_decoder *d)
{
    int err = mbc_decoder_render_begin(d);
    return err != MBC_OK ? err : mbc_render_frame(d->render);
}

mbc_render *mbc_decoder_renderer(mbc_decoder *d) { return d ? d->render : 0; }

void mbc_decoder_get_stats(const mbc_decoder *d, mbc_decoder_stats *s) { *s = d->stats; }

uint32_t mbc_decoder_fps(const mbc_decoder *d) { return d->fps; }
