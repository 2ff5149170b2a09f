/* Animation script parser (host only): lines of text -> mbc_face_event and
 * mbc_motion_event arrays. Grammar and units: docs/animation-script.md.
 * Every line is read into a bounded buffer, checked byte by byte, split into
 * at most MAX_TOKENS blank-separated fields, and matched against one record
 * form; the first error stops the parse with "file:line: reason". */
#include "script.h"

#include <stdarg.h>
#include <string.h>

#include "mbc/error.h"

#define MAX_TOKENS 24
#define MAX_DIGITS 15 /* significant digits of a number: exact in a double */

typedef struct reader {
    FILE *f;
    const char *text;
    size_t pos;
} reader;

typedef struct parser {
    mbc_script *s;
    const mbc_model *m;
    const char *name;
    uint32_t line;
    int header_seen, events_seen;
    uint32_t fps_line, model_line;
    uint32_t last_ms;
    uint32_t last_motion_line;
} parser;

/* ---- Errors ---------------------------------------------------------------- */
static int fail(parser *p, int code, const char *fmt, ...)
{
    char reason[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(reason, sizeof reason, fmt, ap);
    va_end(ap);
    p->s->err_line = p->line;
    if (p->line)
        snprintf(p->s->error, sizeof p->s->error, "%s:%lu: %s", p->name, (unsigned long)p->line, reason);
    else
        snprintf(p->s->error, sizeof p->s->error, "%s: %s", p->name, reason);
    return code;
}

/* ---- Lines ----------------------------------------------------------------- */
static int rd_getc(reader *r)
{
    unsigned char c;
    if (r->f)
        return getc(r->f);
    c = (unsigned char)r->text[r->pos];
    if (c == 0)
        return EOF;
    r->pos++;
    return c;
}

/* One line without its line break (and without a CR before it) into buf
 * (MBC_SCRIPT_MAX_LINE + 2 bytes). Returns 1 for a line, 0 at the end of the
 * input, or a negative MBC_E* code with the error set. */
static int read_line(parser *p, reader *r, char *buf, size_t *len)
{
    size_t n = 0, nul_col = 0;
    int c, any = 0;
    while ((c = rd_getc(r)) != EOF) {
        any = 1;
        if (c == '\n')
            break;
        if (n == MBC_SCRIPT_MAX_LINE + 1) {
            p->line++;
            return fail(p, MBC_EVALUE, "line longer than %d characters", MBC_SCRIPT_MAX_LINE);
        }
        if (c == 0 && nul_col == 0)
            nul_col = n + 1;
        buf[n++] = (char)c;
    }
    if (r->f && ferror(r->f)) {
        p->line += any;
        return fail(p, MBC_EVALUE, "read error");
    }
    if (!any)
        return 0;
    p->line++;
    if (n > 0 && buf[n - 1] == '\r')
        n--;
    if (n > MBC_SCRIPT_MAX_LINE)
        return fail(p, MBC_EVALUE, "line longer than %d characters", MBC_SCRIPT_MAX_LINE);
    if (nul_col)
        return fail(p, MBC_EVALUE, "NUL byte in column %lu (not a text file?)", (unsigned long)nul_col);
    buf[n] = 0;
    *len = n;
    return 1;
}

/* Split buf in place into blank-separated fields up to a '#' comment.
 * Returns the field count or a negative MBC_E* code. */
static int tokenize(parser *p, char *buf, size_t len, char **tok)
{
    size_t i;
    int n = 0, in_tok = 0;
    for (i = 0; i < len; i++) {
        unsigned char c = (unsigned char)buf[i];
        if (c == '#') {
            buf[i] = 0;
            break;
        }
        if (c == ' ' || c == '\t') {
            buf[i] = 0;
            in_tok = 0;
            continue;
        }
        if (c < 0x21 || c > 0x7e)
            return fail(p, MBC_EVALUE, "invalid character (byte 0x%02X) in column %lu", (unsigned)c,
                        (unsigned long)(i + 1));
        if (!in_tok) {
            if (n == MAX_TOKENS)
                return fail(p, MBC_EVALUE, "too many fields (at most %d)", MAX_TOKENS);
            tok[n++] = buf + i;
            in_tok = 1;
        }
    }
    return n;
}

/* ---- Numbers --------------------------------------------------------------- */
enum unit_kind { U_NONE, U_TIME, U_PCT, U_DEG };

/* A decimal number: mant / 10^frac, negative or not. */
typedef struct number {
    uint64_t mant;
    int frac, neg;
    int ms_unit; /* the suffix was "ms" */
    double v;
} number;

/* [+-]? (digits [. digits*] | . digits) followed by a unit suffix of `kind`.
 * Leading zeros and trailing zeros after the point are not significant.
 * Returns 0 or an error code (set). */
static int parse_num(parser *p, const char *tok, const char *what, enum unit_kind kind, number *n)
{
    const char *c = tok, *end, *u;
    int digits = 0, sig = 0, dot = 0;
    double scale = 1.0;
    memset(n, 0, sizeof *n);
    if (*c == '+' || *c == '-')
        n->neg = *c++ == '-';
    for (end = c; (*end >= '0' && *end <= '9') || (*end == '.' && !dot); end++)
        dot |= *end == '.';
    u = end; /* the unit suffix */
    if (dot)
        while (end > c && end[-1] == '0')
            end--;
    for (dot = 0; c < end; c++) {
        if (*c == '.') {
            dot = 1;
            continue;
        }
        digits++;
        if (dot)
            n->frac++;
        if (n->mant == 0 && *c == '0')
            continue;
        if (++sig > MAX_DIGITS)
            return fail(p, MBC_EVALUE, "%s '%s': too many digits (at most %d)", what, tok, MAX_DIGITS);
        n->mant = n->mant * 10u + (uint64_t)(*c - '0');
    }
    if (digits == 0 && !(u > tok && u[-1] == '0'))
        return fail(p, MBC_EVALUE, "malformed number '%s' for %s", tok, what);
    if (*u == 0 || (kind == U_TIME && strcmp(u, "s") == 0) || (kind == U_PCT && strcmp(u, "%") == 0) ||
        (kind == U_DEG && strcmp(u, "deg") == 0)) {
        /* a plain number or its documented unit */
    } else if (kind == U_TIME && strcmp(u, "ms") == 0) {
        n->ms_unit = 1;
    } else {
        const char *q;
        for (q = u; *q; q++)
            if (!((*q >= 'a' && *q <= 'z') || (*q >= 'A' && *q <= 'Z') || *q == '%'))
                return fail(p, MBC_EVALUE, "malformed number '%s' for %s", tok, what);
        return fail(p, MBC_EVALUE, "bad unit '%s' in '%s' for %s (expected %s)", u, tok, what,
                    kind == U_TIME ? "s or ms" : kind == U_PCT ? "%" : kind == U_DEG ? "deg" : "no unit");
    }
    for (sig = 0; sig < n->frac; sig++)
        scale *= 10.0;
    n->v = (double)n->mant / scale;
    if (n->neg)
        n->v = -n->v;
    return 0;
}

static int32_t round_i32(double x) { return (int32_t)(x < 0.0 ? x - 0.5 : x + 0.5); }

/* A time (what = "time") or duration in whole milliseconds, rounded half up
 * in integer arithmetic (1.0005 s is 1001 ms). */
static int parse_ms(parser *p, const char *tok, const char *what, uint32_t *ms)
{
    number n;
    uint64_t num, den = 1;
    int r = parse_num(p, tok, what, U_TIME, &n), k;
    if (r)
        return r;
    if (n.neg)
        return fail(p, MBC_EVALUE, "negative %s '%s'", what, tok);
    num = n.mant * (n.ms_unit ? 1u : 1000u); /* < 10^18: fits */
    if (n.frac > 18) {
        num = 0;                             /* below 10^-3 ms: rounds to 0 */
    } else {
        for (k = 0; k < n.frac; k++)
            den *= 10u;
        num = (num + den / 2) / den;
    }
    if (num > MBC_SCRIPT_MAX_MS)
        return fail(p, MBC_EVALUE, "%s '%s' longer than %u s", what, tok, MBC_SCRIPT_MAX_MS / 1000u);
    *ms = (uint32_t)num;
    return 0;
}

static int parse_range(parser *p, const char *tok, const char *what, enum unit_kind kind, double lo,
                       double hi, int lo_open, double *v)
{
    number n;
    int r = parse_num(p, tok, what, kind, &n);
    if (r)
        return r;
    *v = n.v;
    if (*v > hi || *v < lo || (lo_open && *v <= lo))
        return fail(p, MBC_EVALUE, "%s '%s' outside %s%g..%g", what, tok, lo_open ? "(" : "", lo, hi);
    return 0;
}

/* ---- Records --------------------------------------------------------------- */
static int need(parser *p, int ntok, int i, const char *what)
{
    if (i >= ntok)
        return fail(p, MBC_EVALUE, "missing %s", what);
    return 0;
}

static int no_more(parser *p, char **tok, int ntok, int i)
{
    if (i < ntok)
        return fail(p, MBC_EVALUE, "unexpected '%s' at the end of the line", tok[i]);
    return 0;
}

/* "over DURATION" at tok[*i]; advances *i. */
static int parse_over(parser *p, char **tok, int ntok, int *i, uint32_t *ms)
{
    int r;
    if ((r = need(p, ntok, *i, "'over DURATION'")) != 0)
        return r;
    if (strcmp(tok[*i], "over") != 0)
        return fail(p, MBC_EVALUE, "expected 'over DURATION', found '%s'", tok[*i]);
    if ((r = need(p, ntok, *i + 1, "duration after 'over'")) != 0)
        return r;
    r = parse_ms(p, tok[*i + 1], "duration", ms);
    *i += 2;
    return r;
}

static int header(parser *p, char **tok, int ntok)
{
    number v;
    int r;
    if (strcmp(tok[0], "mbc-anim-script") != 0)
        return fail(p, MBC_EVALUE, "missing header: the first line must be 'mbc-anim-script %d'",
                    MBC_SCRIPT_VERSION);
    if ((r = need(p, ntok, 1, "version after 'mbc-anim-script'")) != 0)
        return r;
    if ((r = parse_num(p, tok[1], "version", U_NONE, &v)) != 0)
        return r;
    if (v.v != (double)MBC_SCRIPT_VERSION)
        return fail(p, MBC_EVALUE, "unsupported script version '%s' (this parser reads version %d)", tok[1],
                    MBC_SCRIPT_VERSION);
    p->header_seen = 1;
    return no_more(p, tok, ntok, 2);
}

static int fps_line(parser *p, char **tok, int ntok)
{
    double v;
    int r;
    if (p->fps_line)
        return fail(p, MBC_EVALUE, "fps given twice (first on line %lu)", (unsigned long)p->fps_line);
    if (p->events_seen)
        return fail(p, MBC_EVALUE, "fps must come before the first event");
    if ((r = need(p, ntok, 1, "frame rate after 'fps'")) != 0)
        return r;
    if ((r = parse_range(p, tok[1], "fps", U_NONE, MBC_ANIM_MIN_FPS, MBC_ANIM_MAX_FPS, 0, &v)) != 0)
        return r;
    if (v != (double)(uint32_t)v)
        return fail(p, MBC_EVALUE, "fps '%s' is not a whole number", tok[1]);
    p->s->fps = (uint32_t)v;
    p->fps_line = p->line;
    return no_more(p, tok, ntok, 2);
}

static int model_line(parser *p, char **tok, int ntok)
{
    int r;
    if (p->model_line)
        return fail(p, MBC_EVALUE, "model given twice (first on line %lu)", (unsigned long)p->model_line);
    if (p->events_seen)
        return fail(p, MBC_EVALUE, "model must come before the first event");
    if ((r = need(p, ntok, 1, "name after 'model'")) != 0)
        return r;
    if (strlen(tok[1]) > MBC_SCRIPT_NAME_LEN)
        return fail(p, MBC_EVALUE, "model name '%.40s...' longer than %d characters", tok[1], MBC_SCRIPT_NAME_LEN);
    if (strcmp(tok[1], p->m->name) != 0)
        return fail(p, MBC_EVALUE, "script is for model '%s', the loaded model is '%s'", tok[1], p->m->name);
    strcpy(p->s->model, tok[1]);
    p->model_line = p->line;
    return no_more(p, tok, ntok, 2);
}

static int face_event(parser *p, char **tok, int ntok, int i, uint32_t start, int is_fep)
{
    mbc_face_event e;
    double v;
    int r, idx;
    if ((r = need(p, ntok, i, is_fep ? "FEP name" : "AU name")) != 0)
        return r;
    idx = is_fep ? mbc_model_find_fep(p->m, tok[i]) : mbc_model_find_au(p->m, tok[i]);
    if (idx < 0)
        return fail(p, MBC_EVALUE, "unknown %s '%s' in model '%s'", is_fep ? "FEP" : "AU", tok[i], p->m->name);
    memset(&e, 0, sizeof e);
    e.start_ms = start;
    e.kind = is_fep ? MBC_FACE_FEP : MBC_FACE_AU;
    e.index = (uint16_t)idx;
    if ((r = need(p, ntok, i + 1, is_fep ? "intensity (percent)" : "AU value (percent)")) != 0)
        return r;
    if (is_fep) {
        if ((r = parse_range(p, tok[i + 1], "FEP intensity", U_PCT, 0.0, 100.0, 0, &v)) != 0)
            return r;
    } else {
        mbc_au_info au;
        number n;
        mbc_model_au(p->m, (uint32_t)idx, &au);
        if ((r = parse_num(p, tok[i + 1], "AU value", U_PCT, &n)) != 0)
            return r;
        v = n.v;
        if (v < (double)au.min_pct || v > (double)au.max_pct)
            return fail(p, MBC_EVALUE, "%s value '%s' outside the AU's range %d..%d %%", au.name, tok[i + 1],
                        au.min_pct, au.max_pct);
    }
    e.value_q16 = round_i32(v * 65536.0);
    i += 2;
    if ((r = parse_over(p, tok, ntok, &i, &e.duration_ms)) != 0)
        return r;
    if (i < ntok && strcmp(tok[i], "hold") == 0) {
        if ((r = need(p, ntok, i + 1, "duration after 'hold'")) != 0)
            return r;
        if ((r = parse_ms(p, tok[i + 1], "hold time", &e.hold_ms)) != 0)
            return r;
        i += 2;
    }
    if ((r = no_more(p, tok, ntok, i)) != 0)
        return r;
    if (p->s->face_count >= p->s->face_cap)
        return fail(p, MBC_ESMALL, "more facial events than the %lu the caller can hold",
                    (unsigned long)p->s->face_cap);
    p->s->face[p->s->face_count++] = e;
    if (start + e.duration_ms + e.hold_ms > p->s->end_ms)
        p->s->end_ms = start + e.duration_ms + e.hold_ms;
    return MBC_OK;
}

/* `count` numbers of one motion component kind: rotate (1, degrees),
 * translate (3, units), scale (1, factor), "FROM.. [to] TO.." */
static int motion_values(parser *p, char **tok, int ntok, int *i, const char *what, int count, mbc_pose *from,
                         mbc_pose *to, int axis)
{
    double v[6];
    int k, r;
    for (k = 0; k < 2 * count; k++) {
        if (k == count && *i < ntok && strcmp(tok[*i], "to") == 0)
            (*i)++;
        if ((r = need(p, ntok, *i, k < count ? "start value" : "end value")) != 0)
            return r;
        if (axis >= 0)
            r = parse_range(p, tok[*i], what, U_DEG, -MBC_SCRIPT_MAX_ANGLE_DEG, MBC_SCRIPT_MAX_ANGLE_DEG, 0, &v[k]);
        else if (count == 3)
            r = parse_range(p, tok[*i], what, U_NONE, -MBC_SCRIPT_MAX_TRANSLATE, MBC_SCRIPT_MAX_TRANSLATE, 0, &v[k]);
        else
            r = parse_range(p, tok[*i], what, U_NONE, 0.0, MBC_SCRIPT_MAX_SCALE, 1, &v[k]);
        if (r)
            return r;
        (*i)++;
    }
    if (axis >= 0) {
        from->rot[axis] = round_i32(v[0] * 65536.0 / 360.0);
        to->rot[axis] = round_i32(v[1] * 65536.0 / 360.0);
    } else if (count == 3) {
        for (k = 0; k < 3; k++) {
            from->translate_q16[k] = round_i32(v[k] * 65536.0);
            to->translate_q16[k] = round_i32(v[3 + k] * 65536.0);
        }
    } else {
        from->scale_q16 = round_i32(v[0] * 65536.0);
        to->scale_q16 = round_i32(v[1] * 65536.0);
        if (from->scale_q16 < 1 || to->scale_q16 < 1)
            return fail(p, MBC_EVALUE, "scale rounds to 0 (smallest is 1/65536)");
    }
    return 0;
}

static void pose_identity(mbc_pose *q)
{
    memset(q, 0, sizeof *q);
    q->scale_q16 = MBC_Q16_ONE;
}

static int motion_event(parser *p, char **tok, int ntok, int i, uint32_t start, const char *kind)
{
    mbc_motion_event e;
    mbc_motion_event *last;
    uint32_t bit;
    int r, axis = -1;
    static const char *const axis_names[3] = { "x", "y", "z" };
    memset(&e, 0, sizeof e);
    pose_identity(&e.from);
    pose_identity(&e.to);
    e.start_ms = start;
    if (strcmp(kind, "rotate") == 0) {
        if ((r = need(p, ntok, i, "axis (x, y or z) after 'rotate'")) != 0)
            return r;
        for (axis = 0; axis < 3; axis++)
            if (strcmp(tok[i], axis_names[axis]) == 0)
                break;
        if (axis == 3)
            return fail(p, MBC_EVALUE, "bad rotation axis '%s' (expected x, y or z)", tok[i]);
        i++;
        bit = axis == 0 ? MBC_MOTION_ROT_X : axis == 1 ? MBC_MOTION_ROT_Y : MBC_MOTION_ROT_Z;
        r = motion_values(p, tok, ntok, &i, "angle (degrees)", 1, &e.from, &e.to, axis);
    } else if (strcmp(kind, "translate") == 0) {
        bit = MBC_MOTION_TRANSLATE;
        r = motion_values(p, tok, ntok, &i, "translation", 3, &e.from, &e.to, -1);
    } else {
        bit = MBC_MOTION_SCALE;
        r = motion_values(p, tok, ntok, &i, "scale", 1, &e.from, &e.to, -1);
    }
    if (r)
        return r;
    if ((r = parse_over(p, tok, ntok, &i, &e.duration_ms)) != 0)
        return r;
    if ((r = no_more(p, tok, ntok, i)) != 0)
        return r;
    e.mask = bit;
    /* Lines with the same start and duration form one queue entry. */
    last = p->s->motion_count ? &p->s->motion[p->s->motion_count - 1] : NULL;
    if (last && last->start_ms == start && last->duration_ms == e.duration_ms) {
        if (last->mask & bit)
            return fail(p, MBC_EVALUE, "%s%s%s given twice for the same time and duration (line %lu)", kind,
                        axis >= 0 ? " " : "", axis >= 0 ? axis_names[axis] : "",
                        (unsigned long)p->last_motion_line);
        last->mask |= bit;
        if (axis >= 0) {
            last->from.rot[axis] = e.from.rot[axis];
            last->to.rot[axis] = e.to.rot[axis];
        } else if (bit == MBC_MOTION_TRANSLATE) {
            memcpy(last->from.translate_q16, e.from.translate_q16, sizeof e.from.translate_q16);
            memcpy(last->to.translate_q16, e.to.translate_q16, sizeof e.to.translate_q16);
        } else {
            last->from.scale_q16 = e.from.scale_q16;
            last->to.scale_q16 = e.to.scale_q16;
        }
    } else {
        if (p->s->motion_count >= p->s->motion_cap)
            return fail(p, MBC_ESMALL, "more motion events than the %lu the caller can hold",
                        (unsigned long)p->s->motion_cap);
        p->s->motion[p->s->motion_count++] = e;
    }
    p->last_motion_line = p->line;
    if (start + e.duration_ms > p->s->end_ms)
        p->s->end_ms = start + e.duration_ms;
    return MBC_OK;
}

static int is_number_start(char c) { return (c >= '0' && c <= '9') || c == '.' || c == '+' || c == '-'; }

static int event_line(parser *p, char **tok, int ntok)
{
    uint32_t start;
    int r, i = 0;
    const char *kind;
    if (strcmp(tok[0], "at") == 0) {
        if ((r = need(p, ntok, 1, "time after 'at'")) != 0)
            return r;
        i = 1;
    } else if (!is_number_start(tok[0][0])) {
        return fail(p, MBC_EVALUE, "unknown keyword '%s'", tok[0]);
    }
    if ((r = parse_ms(p, tok[i], "time", &start)) != 0)
        return r;
    if (p->events_seen && start < p->last_ms)
        return fail(p, MBC_EVALUE, "time %s is before the previous event's %lu ms (events must be in time order)",
                    tok[i], (unsigned long)p->last_ms);
    if ((r = need(p, ntok, i + 1, "event (au, fep, rotate, translate or scale) after the time")) != 0)
        return r;
    kind = tok[i + 1];
    if (strcmp(kind, "au") == 0 || strcmp(kind, "fep") == 0)
        r = face_event(p, tok, ntok, i + 2, start, kind[0] == 'f');
    else if (strcmp(kind, "rotate") == 0 || strcmp(kind, "translate") == 0 || strcmp(kind, "scale") == 0)
        r = motion_event(p, tok, ntok, i + 2, start, kind);
    else
        return fail(p, MBC_EVALUE, "unknown event '%s' (expected au, fep, rotate, translate or scale)", kind);
    if (r == MBC_OK) {
        p->events_seen = 1;
        p->last_ms = start;
    }
    return r;
}

static int parse(mbc_script *s, reader *r, const char *name, const mbc_model *m)
{
    parser p;
    char buf[MBC_SCRIPT_MAX_LINE + 2];
    char *tok[MAX_TOKENS];
    size_t len = 0;
    int rc, ntok;
    memset(&p, 0, sizeof p);
    p.s = s;
    p.m = m;
    p.name = name ? name : "<string>";
    s->face_count = s->motion_count = 0;
    s->fps = 0;
    s->model[0] = 0;
    s->end_ms = 0;
    s->lines = 0;
    s->err_line = 0;
    s->error[0] = 0;
    while ((rc = read_line(&p, r, buf, &len)) == 1) {
        s->lines = p.line;
        if ((ntok = tokenize(&p, buf, len, tok)) < 0)
            return ntok;
        if (ntok == 0)
            continue;
        if (!p.header_seen)
            rc = header(&p, tok, ntok);
        else if (strcmp(tok[0], "mbc-anim-script") == 0)
            rc = fail(&p, MBC_EVALUE, "header given twice");
        else if (strcmp(tok[0], "fps") == 0)
            rc = fps_line(&p, tok, ntok);
        else if (strcmp(tok[0], "model") == 0)
            rc = model_line(&p, tok, ntok);
        else
            rc = event_line(&p, tok, ntok);
        if (rc != MBC_OK)
            return rc;
    }
    s->lines = p.line;
    if (rc < 0)
        return rc;
    if (!p.header_seen) {
        p.line = 0;
        return fail(&p, MBC_EVALUE, "empty script: no 'mbc-anim-script %d' header", MBC_SCRIPT_VERSION);
    }
    return MBC_OK;
}

void mbc_script_init(mbc_script *s, mbc_face_event *face, size_t face_cap, mbc_motion_event *motion,
                     size_t motion_cap)
{
    memset(s, 0, sizeof *s);
    s->face = face;
    s->face_cap = face ? face_cap : 0;
    s->motion = motion;
    s->motion_cap = motion ? motion_cap : 0;
}

int mbc_script_parse_file(mbc_script *s, FILE *f, const char *name, const mbc_model *m)
{
    reader r;
    if (!s || !f || !m)
        return MBC_EINVAL;
    r.f = f;
    r.text = NULL;
    r.pos = 0;
    return parse(s, &r, name, m);
}

int mbc_script_parse_string(mbc_script *s, const char *text, const char *name, const mbc_model *m)
{
    reader r;
    if (!s || !text || !m)
        return MBC_EINVAL;
    r.f = NULL;
    r.text = text;
    r.pos = 0;
    return parse(s, &r, name, m);
}
