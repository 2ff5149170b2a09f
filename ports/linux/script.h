/* Animation script parser (host only, docs/animation-script.md): a text
 * file, one event per line, turned into the facial action queue and global
 * motion queue entries of include/mbc/anim.h. Names of AUs and FEPs are
 * resolved against a loaded model.
 *
 *   mbc-anim-script 1
 *   fps 25
 *   model generic_head
 *   0s      rotate y -20 20 over 2s
 *   1.0s    fep joy 80% over 0.5s hold 2s
 *   at 2.0  au AU12L 130 over 0.3
 *
 * The parser stops at the first error and reports it as "file:line: reason"
 * (line 0 for errors that are not about one line). Any byte sequence is
 * handled without undefined behaviour; lines longer than MBC_SCRIPT_MAX_LINE
 * characters are an error. C99 with stdio; no heap: events go into arrays
 * the caller provides. */
#ifndef MBC_PORTS_SCRIPT_H
#define MBC_PORTS_SCRIPT_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "mbc/anim.h"
#include "mbc/model.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MBC_SCRIPT_VERSION 1
#define MBC_SCRIPT_MAX_LINE 256          /* characters per line, without the line break */
#define MBC_SCRIPT_MAX_MS 86400000u      /* times and durations: at most 24 hours */
#define MBC_SCRIPT_MAX_ANGLE_DEG 3600    /* |rotation angle| in degrees */
#define MBC_SCRIPT_MAX_TRANSLATE 256     /* |translation| in model units */
#define MBC_SCRIPT_MAX_SCALE 16          /* scale factor in (0, 16] */
#define MBC_SCRIPT_ERR_LEN 320
#define MBC_SCRIPT_NAME_LEN 31

typedef struct mbc_script {
    /* Set by the caller (mbc_script_init): where the events go. */
    mbc_face_event *face;
    size_t face_cap;
    mbc_motion_event *motion;
    size_t motion_cap;
    /* Results. */
    size_t face_count, motion_count;
    uint32_t fps;                        /* "fps N", or 0 when the script has none */
    char model[MBC_SCRIPT_NAME_LEN + 1]; /* "model NAME", or "" */
    uint32_t end_ms;                     /* latest start + duration (+ hold) of any event */
    uint32_t lines;                      /* lines read */
    /* Error: line number (0 = not about a line) and "file:line: reason". */
    uint32_t err_line;
    char error[MBC_SCRIPT_ERR_LEN];
} mbc_script;

/* Empty result with the caller's arrays (either capacity may be 0). */
void mbc_script_init(mbc_script *s, mbc_face_event *face, size_t face_cap,
                     mbc_motion_event *motion, size_t motion_cap);
/* Parse a whole script from f (read to its end or to the first error) or
 * from the NUL-terminated text; `name` is used in messages ("<string>" when
 * NULL). Returns MBC_OK, MBC_EVALUE (bad script: s->error says where and
 * why), MBC_ESMALL (more events than the arrays hold), or MBC_EINVAL (NULL
 * arguments, a model without AUs is fine). Counts are reset first. */
int mbc_script_parse_file(mbc_script *s, FILE *f, const char *name, const mbc_model *m);
int mbc_script_parse_string(mbc_script *s, const char *text, const char *name, const mbc_model *m);

#ifdef __cplusplus
}
#endif
#endif
