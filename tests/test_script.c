/* Animation script parser (ports/linux/script.c, docs/animation-script.md):
 * every record form and unit, the example scripts, one "file:line: reason"
 * message per class of bad input, the line-length bound, the FILE* and
 * string entry points, and random mutations of a valid script (no crash, a
 * clean error or valid events). Uses build/models/octa.mbm (always built)
 * and generic_head.mbm (tests needing it skip when it is absent). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "mbc/error.h"
#include "mbc/model.h"
#include "script.h"
#include "support/testutil.h"

#define CAP 64

typedef struct loaded { uint8_t *data; size_t len; mbc_model m; } loaded;

static int load_model(const char *file, loaded *l)
{
    char path[512];
    memset(l, 0, sizeof *l);
    l->data = tu_read_file(tu_model_path(file, path, sizeof path), &l->len);
    if (!l->data)
        return 0;
    assert_int_equal(mbc_model_load(&l->m, l->data, l->len, 0), MBC_OK);
    return 1;
}

static loaded octa;
static mbc_face_event face[CAP];
static mbc_motion_event motion[CAP];
static mbc_script sc;

static int setup(void **state)
{
    (void)state;
    if (!load_model("octa.mbm", &octa)) {
        fprintf(stderr, "test_script: build/models/octa.mbm missing (run make models)\n");
        return -1;
    }
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    free(octa.data);
    return 0;
}

static int parse(const char *text)
{
    mbc_script_init(&sc, face, CAP, motion, CAP);
    return mbc_script_parse_string(&sc, text, "t.anim", &octa.m);
}

#define HDR "mbc-anim-script 1\n"

/* ---- Valid scripts ------------------------------------------------------- */
static void test_example(void **state)
{
    static const char *text =
        HDR
        "# comment line\n"
        "fps 30\n"
        "model octa\n"
        "\n"
        "0s      rotate y -20 20 over 2s   # trailing comment\n"
        "0s      rotate x 0 to 10deg over 2s\n"
        "0.2s    au AU12L 130% over 0.3s hold 0.5s\n"
        "1.0s    fep joy 80% over 0.5s hold 2s\n"
        "at 2.0  au AU26 60 over 300ms\n"
        "2.5     translate 0 0 0 to 0.25 -0.5 1 over 1\n"
        "3000ms  scale 1 1.5 over 0.5s\n";
    int au12 = mbc_model_find_au(&octa.m, "AU12L"), au26 = mbc_model_find_au(&octa.m, "AU26");
    int joy = mbc_model_find_fep(&octa.m, "joy");
    (void)state;
    assert_true(au12 >= 0 && au26 >= 0 && joy >= 0);
    assert_int_equal(parse(text), MBC_OK);
    assert_string_equal(sc.error, "");
    assert_int_equal(sc.fps, 30);
    assert_string_equal(sc.model, "octa");
    assert_int_equal(sc.lines, 12);
    assert_int_equal(sc.face_count, 3);
    assert_int_equal(sc.motion_count, 3);

    assert_int_equal(face[0].kind, MBC_FACE_AU);
    assert_int_equal(face[0].index, au12);
    assert_int_equal(face[0].start_ms, 200);
    assert_int_equal(face[0].duration_ms, 300);
    assert_int_equal(face[0].hold_ms, 500);
    assert_int_equal(face[0].value_q16, 130 * 65536);
    assert_int_equal(face[1].kind, MBC_FACE_FEP);
    assert_int_equal(face[1].index, joy);
    assert_int_equal(face[1].start_ms, 1000);
    assert_int_equal(face[1].duration_ms, 500);
    assert_int_equal(face[1].hold_ms, 2000);
    assert_int_equal(face[1].value_q16, 80 * 65536);
    assert_int_equal(face[2].index, au26);
    assert_int_equal(face[2].start_ms, 2000);
    assert_int_equal(face[2].duration_ms, 300);
    assert_int_equal(face[2].hold_ms, 0);
    assert_int_equal(face[2].value_q16, 60 * 65536);

    /* the two rotations (same time, same duration) are one entry */
    assert_int_equal(motion[0].start_ms, 0);
    assert_int_equal(motion[0].duration_ms, 2000);
    assert_int_equal(motion[0].mask, MBC_MOTION_ROT_X | MBC_MOTION_ROT_Y);
    assert_int_equal(motion[0].from.rot[1], MBC_ANGLE_DEG(-20, 1));
    assert_int_equal(motion[0].to.rot[1], MBC_ANGLE_DEG(20, 1));
    assert_int_equal(motion[0].from.rot[0], 0);
    assert_int_equal(motion[0].to.rot[0], MBC_ANGLE_DEG(10, 1));
    assert_int_equal(motion[1].start_ms, 2500);
    assert_int_equal(motion[1].duration_ms, 1000);
    assert_int_equal(motion[1].mask, MBC_MOTION_TRANSLATE);
    assert_int_equal(motion[1].from.translate_q16[0], 0);
    assert_int_equal(motion[1].to.translate_q16[0], 16384);
    assert_int_equal(motion[1].to.translate_q16[1], -32768);
    assert_int_equal(motion[1].to.translate_q16[2], 65536);
    assert_int_equal(motion[1].from.scale_q16, 65536); /* unmasked components: identity */
    assert_int_equal(motion[2].start_ms, 3000);
    assert_int_equal(motion[2].mask, MBC_MOTION_SCALE);
    assert_int_equal(motion[2].from.scale_q16, 65536);
    assert_int_equal(motion[2].to.scale_q16, 98304);
    assert_int_equal(sc.end_ms, 3500); /* fep: 1000 + 500 + 2000; translate 2500 + 1000; scale 3500 */
}

static void test_units_and_rounding(void **state)
{
    (void)state;
    /* seconds are the default; ms rounds half up; a duration may be 0 */
    assert_int_equal(parse(HDR "1.0005 au AU12L 100.5 over 0.0004\n"), MBC_OK);
    assert_int_equal(face[0].start_ms, 1001);
    assert_int_equal(face[0].duration_ms, 0);
    assert_int_equal(face[0].value_q16, 100 * 65536 + 32768);
    assert_int_equal(parse(HDR "+2.5ms au AU12L 60 over .5s\n"), MBC_OK);
    assert_int_equal(face[0].start_ms, 3);
    assert_int_equal(face[0].duration_ms, 500);
    assert_int_equal(face[0].value_q16, 60 * 65536);
    assert_int_equal(parse(HDR "0 rotate z -0.0054931640625deg 359.99450683594 over 0\n"), MBC_OK);
    assert_int_equal(motion[0].from.rot[2], -1);
    assert_int_equal(motion[0].to.rot[2], 65535);
    assert_int_equal(parse(HDR "0 rotate y -3600 3600 over 86400s\n"), MBC_OK);
    assert_int_equal(motion[0].to.rot[1], 10 * 65536);
    assert_int_equal(motion[0].duration_ms, MBC_SCRIPT_MAX_MS);
    /* same time, different durations: two entries; later lines may share a time */
    assert_int_equal(parse(HDR "0 rotate y 0 1 over 1\n0 rotate x 0 1 over 2\n0 fep joy 0 over 1\n"
                               "0 au AU26 0 over 0\n"),
                     MBC_OK);
    assert_int_equal(sc.motion_count, 2);
    assert_int_equal(sc.face_count, 2);
    assert_int_equal(face[0].value_q16, 0);
    /* CRLF line ends, tabs, no final newline, a comment glued to a field */
    assert_int_equal(parse("mbc-anim-script 1\r\n\t1s\tau\tAU12L\t150%\tover\t1s#x\r\n2s scale 2 to 0.5 over 1"),
                     MBC_OK);
    assert_int_equal(sc.face_count, 1);
    assert_int_equal(face[0].value_q16, 150 * 65536);
    assert_int_equal(motion[0].from.scale_q16, 131072);
    assert_int_equal(motion[0].to.scale_q16, 32768);
    assert_int_equal(sc.lines, 3);
    /* leading zeros are not significant digits */
    assert_int_equal(parse(HDR "0000000000000000000001.000000000000000000 au AU12L 100 over 0\n"), MBC_OK);
    assert_int_equal(face[0].start_ms, 1000);
}

/* ---- One message per class of bad input ---------------------------------- */
typedef struct bad_case {
    const char *text;
    int rc;
    unsigned line;
    const char *reason; /* substring of the message after "t.anim:LINE: " */
} bad_case;

static const bad_case bad_cases[] = {
    /* header */
    { "", MBC_EVALUE, 0, "empty script" },
    { "# only a comment\n\n", MBC_EVALUE, 0, "empty script" },
    { "fps 25\n", MBC_EVALUE, 1, "missing header" },
    { "\n# c\nmbc-anim-script 2\n", MBC_EVALUE, 3, "unsupported script version '2'" },
    { "mbc-anim-script\n", MBC_EVALUE, 1, "missing version" },
    { "mbc-anim-script 1 x\n", MBC_EVALUE, 1, "unexpected 'x'" },
    { HDR "mbc-anim-script 1\n", MBC_EVALUE, 2, "header given twice" },
    /* fps and model */
    { HDR "fps 4\n", MBC_EVALUE, 2, "fps '4' outside 5..60" },
    { HDR "fps 61\n", MBC_EVALUE, 2, "outside 5..60" },
    { HDR "fps 25.5\n", MBC_EVALUE, 2, "not a whole number" },
    { HDR "fps\n", MBC_EVALUE, 2, "missing frame rate" },
    { HDR "fps 25\nfps 30\n", MBC_EVALUE, 3, "fps given twice (first on line 2)" },
    { HDR "0 au AU12L 100 over 1\nfps 25\n", MBC_EVALUE, 3, "fps must come before the first event" },
    { HDR "model generic_head\n", MBC_EVALUE, 2, "script is for model 'generic_head', the loaded model is 'octa'" },
    { HDR "model octa\nmodel octa\n", MBC_EVALUE, 3, "model given twice" },
    { HDR "model\n", MBC_EVALUE, 2, "missing name" },
    /* unknown keyword / event */
    { HDR "wait 1s\n", MBC_EVALUE, 2, "unknown keyword 'wait'" },
    { HDR "1s blink over 1s\n", MBC_EVALUE, 2, "unknown event 'blink'" },
    { HDR "at\n", MBC_EVALUE, 2, "missing time after 'at'" },
    { HDR "1s\n", MBC_EVALUE, 2, "missing event" },
    /* names and ranges */
    { HDR "0 au AU99 100 over 1\n", MBC_EVALUE, 2, "unknown AU 'AU99'" },
    { HDR "0 au au12l 100 over 1\n", MBC_EVALUE, 2, "unknown AU 'au12l'" },
    { HDR "0 fep anger 50% over 1\n", MBC_EVALUE, 2, "unknown FEP 'anger'" },
    { HDR "0 au AU12L 151 over 1\n", MBC_EVALUE, 2, "AU12L value '151' outside the AU's range 60..150 %" },
    { HDR "0 au AU12L 59.99% over 1\n", MBC_EVALUE, 2, "outside the AU's range 60..150" },
    { HDR "0 au AU26 -1 over 1\n", MBC_EVALUE, 2, "AU26 value '-1' outside the AU's range 0..100" },
    { HDR "0 fep joy 101% over 1\n", MBC_EVALUE, 2, "FEP intensity '101%' outside 0..100" },
    { HDR "0 fep joy -5 over 1\n", MBC_EVALUE, 2, "outside 0..100" },
    { HDR "0 rotate y 0 3601 over 1\n", MBC_EVALUE, 2, "outside -3600..3600" },
    { HDR "0 translate 0 0 0 257 0 0 over 1\n", MBC_EVALUE, 2, "translation '257' outside -256..256" },
    { HDR "0 scale 1 0 over 1\n", MBC_EVALUE, 2, "scale '0' outside (0..16" },
    { HDR "0 scale 1 0.000001 over 1\n", MBC_EVALUE, 2, "scale rounds to 0" },
    { HDR "0 rotate w 0 1 over 1\n", MBC_EVALUE, 2, "bad rotation axis 'w'" },
    /* durations and times */
    { HDR "0 au AU12L 100 over -1s\n", MBC_EVALUE, 2, "negative duration '-1s'" },
    { HDR "0 au AU12L 100 over -0\n", MBC_EVALUE, 2, "negative duration" },
    { HDR "0 fep joy 50 over 1 hold -2\n", MBC_EVALUE, 2, "negative hold time '-2'" },
    { HDR "-1 au AU12L 100 over 1\n", MBC_EVALUE, 2, "negative time '-1'" },
    { HDR "0 rotate y 0 1 over 86400.001s\n", MBC_EVALUE, 2, "duration '86400.001s' longer than 86400 s" },
    { HDR "2s au AU12L 100 over 1\n\n1.5s fep joy 10 over 1\n", MBC_EVALUE, 4,
      "time 1.5s is before the previous event's 2000 ms" },
    { HDR "2s rotate y 0 1 over 1\n1999ms au AU12L 100 over 1\n", MBC_EVALUE, 3, "before the previous event" },
    /* malformed numbers and units */
    { HDR "1.2.3 au AU12L 100 over 1\n", MBC_EVALUE, 2, "malformed number '1.2.3' for time" },
    { HDR "x1 au AU12L 100 over 1\n", MBC_EVALUE, 2, "unknown keyword 'x1'" },
    { HDR "- au AU12L 100 over 1\n", MBC_EVALUE, 2, "malformed number '-' for time" },
    { HDR "1e3 au AU12L 100 over 1\n", MBC_EVALUE, 2, "malformed number '1e3'" },
    { HDR "0 au AU12L 1oo over 1\n", MBC_EVALUE, 2, "bad unit 'oo' in '1oo' for AU value (expected %)" },
    { HDR "0 au AU12L abc over 1\n", MBC_EVALUE, 2, "malformed number 'abc' for AU value" },
    { HDR "0 au AU12L 1%% over 1\n", MBC_EVALUE, 2, "bad unit '%%'" },
    { HDR "0 au AU12L . over 1\n", MBC_EVALUE, 2, "malformed number '.'" },
    { HDR "0 au AU12L 100 over 1min\n", MBC_EVALUE, 2, "bad unit 'min' in '1min' for duration (expected s or ms)" },
    { HDR "0 au AU12L 100s over 1\n", MBC_EVALUE, 2, "bad unit 's' in '100s' for AU value (expected %)" },
    { HDR "0 rotate y 0 1rad over 1\n", MBC_EVALUE, 2, "bad unit 'rad'" },
    { HDR "0 translate 0 0 0 1m 0 0 over 1\n", MBC_EVALUE, 2, "(expected no unit)" },
    { HDR "0 au AU12L 1234567890123456 over 1\n", MBC_EVALUE, 2, "too many digits" },
    /* missing and extra fields */
    { HDR "0 au\n", MBC_EVALUE, 2, "missing AU name" },
    { HDR "0 au AU12L\n", MBC_EVALUE, 2, "missing AU value" },
    { HDR "0 au AU12L 100\n", MBC_EVALUE, 2, "missing 'over DURATION'" },
    { HDR "0 au AU12L 100 in 1\n", MBC_EVALUE, 2, "expected 'over DURATION', found 'in'" },
    { HDR "0 au AU12L 100 over\n", MBC_EVALUE, 2, "missing duration after 'over'" },
    { HDR "0 fep joy 10 over 1 hold\n", MBC_EVALUE, 2, "missing duration after 'hold'" },
    { HDR "0 fep joy\n", MBC_EVALUE, 2, "missing intensity" },
    { HDR "0 fep\n", MBC_EVALUE, 2, "missing FEP name" },
    { HDR "0 rotate\n", MBC_EVALUE, 2, "missing axis" },
    { HDR "0 rotate y 10\n", MBC_EVALUE, 2, "missing end value" },
    { HDR "0 rotate y 10 to\n", MBC_EVALUE, 2, "missing end value" },
    { HDR "0 translate 1 2 over 1\n", MBC_EVALUE, 2, "malformed number 'over' for translation" },
    { HDR "0 scale\n", MBC_EVALUE, 2, "missing start value" },
    { HDR "0 au AU12L 100 over 1 hold 1 x\n", MBC_EVALUE, 2, "unexpected 'x' at the end of the line" },
    { HDR "0 rotate y 0 1 over 1 hold 1\n", MBC_EVALUE, 2, "unexpected 'hold'" },
    { HDR "0 rotate y 0 1 over 1\n0 rotate y 1 2 over 1\n", MBC_EVALUE, 3,
      "rotate y given twice for the same time and duration (line 2)" },
    { HDR "0 scale 1 2 over 1\n0 scale 1 2 over 1\n", MBC_EVALUE, 3, "scale given twice" },
    /* characters */
    { HDR "0 au AU12L 100 over 1\x01\n", MBC_EVALUE, 2, "invalid character (byte 0x01) in column 22" },
    { HDR "0 au AU12L 100 over 1 \xc3\xa9\n", MBC_EVALUE, 2, "invalid character (byte 0xC3) in column 23" },
    { HDR "0 au AU12L 100 over 1\r\r\n", MBC_EVALUE, 2, "invalid character (byte 0x0D)" },
    { HDR "0 a b c d e f g h i j k l m n o p q r s t u v w x y z\n", MBC_EVALUE, 2, "too many fields (at most 24)" },
};

static void check_error(const char *text, int rc_expect, unsigned line, const char *reason, const char *name)
{
    char prefix[64];
    int rc = parse(text);
    if (rc != rc_expect || sc.err_line != line || !strstr(sc.error, reason))
        fprintf(stderr, "script:\n%s\n-> rc %d, line %u, message '%s'; expected rc %d, line %u, '%s'\n", text, rc,
                (unsigned)sc.err_line, sc.error, rc_expect, line, reason);
    assert_int_equal(rc, rc_expect);
    assert_int_equal(sc.err_line, line);
    if (line)
        snprintf(prefix, sizeof prefix, "%s:%u: ", name, line);
    else
        snprintf(prefix, sizeof prefix, "%s: ", name);
    assert_memory_equal(sc.error, prefix, strlen(prefix));
    assert_non_null(strstr(sc.error, reason));
}

static void test_errors(void **state)
{
    size_t i;
    (void)state;
    for (i = 0; i < sizeof bad_cases / sizeof bad_cases[0]; i++)
        check_error(bad_cases[i].text, bad_cases[i].rc, bad_cases[i].line, bad_cases[i].reason, "t.anim");
    printf("# %lu bad-input cases give their file:line: reason\n", (unsigned long)i);
}

static void test_capacity(void **state)
{
    mbc_face_event f1[1];
    mbc_motion_event m1[1];
    (void)state;
    mbc_script_init(&sc, f1, 1, m1, 1);
    assert_int_equal(mbc_script_parse_string(&sc, HDR "0 au AU12L 100 over 1\n0 au AU26 5 over 1\n", "c", &octa.m),
                     MBC_ESMALL);
    assert_int_equal(sc.err_line, 3);
    assert_non_null(strstr(sc.error, "c:3: more facial events than the 1 the caller can hold"));
    /* a merged motion line needs no new entry */
    assert_int_equal(mbc_script_parse_string(&sc, HDR "0 rotate x 0 1 over 1\n0 scale 1 2 over 1\n1 rotate x 0 1 over 1\n",
                                             "c", &octa.m),
                     MBC_ESMALL);
    assert_int_equal(sc.err_line, 4);
    assert_non_null(strstr(sc.error, "more motion events than the 1"));
    assert_int_equal(sc.motion_count, 1);
    /* no arrays at all: any event is too many */
    mbc_script_init(&sc, NULL, 5, NULL, 5);
    assert_int_equal(mbc_script_parse_string(&sc, HDR "fps 5\n", "c", &octa.m), MBC_OK);
    assert_int_equal(mbc_script_parse_string(&sc, HDR "0 fep joy 1 over 1\n", "c", &octa.m), MBC_ESMALL);
    /* bad arguments */
    assert_int_equal(mbc_script_parse_string(NULL, HDR, "c", &octa.m), MBC_EINVAL);
    assert_int_equal(mbc_script_parse_string(&sc, NULL, "c", &octa.m), MBC_EINVAL);
    assert_int_equal(mbc_script_parse_string(&sc, HDR, "c", NULL), MBC_EINVAL);
    assert_int_equal(mbc_script_parse_file(&sc, NULL, "c", &octa.m), MBC_EINVAL);
    /* no name: "<string>" */
    mbc_script_init(&sc, face, CAP, motion, CAP);
    assert_int_equal(mbc_script_parse_string(&sc, "x\n", NULL, &octa.m), MBC_EVALUE);
    assert_non_null(strstr(sc.error, "<string>:1: missing header"));
}

/* ---- Line length and the FILE* entry point -------------------------------- */
/* A line of exactly n characters: head, then blanks. */
static char *line_of(size_t n, const char *head)
{
    size_t hl = strlen(head);
    char *s = malloc(n + 1);
    assert_non_null(s);
    assert_true(n >= hl);
    memcpy(s, head, hl);
    memset(s + hl, ' ', n - hl);
    s[n] = 0;
    return s;
}

static FILE *file_with(const char *bytes, size_t len)
{
    FILE *f = tmpfile();
    assert_non_null(f);
    assert_int_equal(fwrite(bytes, 1, len, f), len);
    rewind(f);
    return f;
}

static void test_line_length_and_files(void **state)
{
    char *buf, *line;
    size_t n;
    FILE *f;
    (void)state;
    buf = malloc(4 * MBC_SCRIPT_MAX_LINE + 64);
    assert_non_null(buf);
    /* exactly MBC_SCRIPT_MAX_LINE characters (plus CRLF) is fine, one more is not */
    line = line_of(MBC_SCRIPT_MAX_LINE, "0 au AU12L 100 over 1");
    sprintf(buf, HDR "%s\r\n", line);
    assert_int_equal(parse(buf), MBC_OK);
    sprintf(buf, HDR "%s\n", line);
    assert_int_equal(parse(buf), MBC_OK);
    sprintf(buf, HDR "%s", line);
    assert_int_equal(parse(buf), MBC_OK);
    free(line);
    line = line_of(MBC_SCRIPT_MAX_LINE + 1, "0 au AU12L 100 over 1");
    sprintf(buf, HDR "%s\n", line);
    check_error(buf, MBC_EVALUE, 2, "line longer than 256 characters", "t.anim");
    sprintf(buf, HDR "%s", line);
    check_error(buf, MBC_EVALUE, 2, "line longer than 256 characters", "t.anim");
    free(line);
    /* a comment does not make a long line acceptable */
    line = line_of(3 * MBC_SCRIPT_MAX_LINE, "# long comment");
    sprintf(buf, HDR "\n%s\n", line);
    check_error(buf, MBC_EVALUE, 3, "line longer than", "t.anim");
    free(line);

    /* the same through FILE*, with the file's name in the message */
    n = (size_t)sprintf(buf, HDR "fps 25\n0 au AU12L 100 over 1\n1 au AU12L 200 over 1\n");
    f = file_with(buf, n);
    mbc_script_init(&sc, face, CAP, motion, CAP);
    assert_int_equal(mbc_script_parse_file(&sc, f, "dir/play.anim", &octa.m), MBC_EVALUE);
    assert_string_equal(sc.error, "dir/play.anim:4: AU12L value '200' outside the AU's range 60..150 %");
    fclose(f);
    /* a NUL byte is an error (files only: a C string ends there) */
    memcpy(buf, HDR "0 au AU12L\0 100 over 1\n", sizeof HDR + 23);
    f = file_with(buf, sizeof HDR - 1 + 23);
    assert_int_equal(mbc_script_parse_file(&sc, f, "nul.anim", &octa.m), MBC_EVALUE);
    assert_string_equal(sc.error, "nul.anim:2: NUL byte in column 11 (not a text file?)");
    fclose(f);
    /* a valid file, no final newline */
    n = (size_t)sprintf(buf, HDR "0 au AU12L 100 over 1\n1 fep joy 100 over 1 hold 1");
    f = file_with(buf, n);
    assert_int_equal(mbc_script_parse_file(&sc, f, "ok.anim", &octa.m), MBC_OK);
    assert_int_equal(sc.face_count, 2);
    assert_int_equal(sc.end_ms, 3000);
    fclose(f);
    /* a long line in a file */
    line = line_of(4 * MBC_SCRIPT_MAX_LINE, "0");
    n = (size_t)sprintf(buf, HDR "%s\n", line);
    f = file_with(buf, n);
    assert_int_equal(mbc_script_parse_file(&sc, f, "long.anim", &octa.m), MBC_EVALUE);
    assert_string_equal(sc.error, "long.anim:2: line longer than 256 characters");
    fclose(f);
    free(line);
    free(buf);
}

/* ---- The example scripts shipped with the tool ---------------------------- */
static void parse_example(const char *file, const mbc_model *m, size_t want_face, size_t want_motion)
{
    char path[512];
    const char *root = getenv("MBC_ROOT");
    FILE *f;
    snprintf(path, sizeof path, "%s/ports/linux/examples/%s", root ? root : ".", file);
    f = fopen(path, "r");
    if (!f)
        fprintf(stderr, "cannot open %s (run from the repository root or set MBC_ROOT)\n", path);
    assert_non_null(f);
    mbc_script_init(&sc, face, CAP, motion, CAP);
    if (mbc_script_parse_file(&sc, f, path, m) != MBC_OK)
        fprintf(stderr, "%s\n", sc.error);
    fclose(f);
    assert_string_equal(sc.error, "");
    assert_int_equal(sc.face_count, want_face);
    assert_int_equal(sc.motion_count, want_motion);
}

static void test_example_octa(void **state)
{
    (void)state;
    parse_example("octa.anim", &octa.m, 3, 3);
    assert_int_equal(sc.fps, 25);
    assert_string_equal(sc.model, "octa");
    assert_int_equal(motion[0].mask, MBC_MOTION_ROT_X | MBC_MOTION_ROT_Y);
}

static void test_example_head(void **state)
{
    loaded head;
    (void)state;
    if (!load_model("generic_head.mbm", &head)) {
        printf("# generic_head.mbm absent: skipped\n");
        skip();
        return;
    }
    parse_example("generic_head.anim", &head.m, 9, 4);
    assert_int_equal(motion[0].mask, MBC_MOTION_ROT_X | MBC_MOTION_ROT_Y | MBC_MOTION_ROT_Z);
    free(head.data);
}

/* ---- Random mutations: never crash; errors name a line; events valid ----- */
static uint32_t rng_state = 12345u;
static uint32_t rnd(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 17;
    rng_state ^= rng_state << 5;
    return rng_state;
}

static void check_events(const mbc_model *m)
{
    size_t i;
    uint32_t last = 0;
    for (i = 0; i < sc.face_count; i++) {
        const mbc_face_event *e = &face[i];
        assert_true(e->start_ms >= last);
        last = e->start_ms;
        assert_true(e->duration_ms <= MBC_SCRIPT_MAX_MS && e->hold_ms <= MBC_SCRIPT_MAX_MS);
        if (e->kind == MBC_FACE_AU) {
            mbc_au_info au;
            assert_true(e->index < m->au_count);
            mbc_model_au(m, e->index, &au);
            assert_true(e->value_q16 >= au.min_pct * 65536 && e->value_q16 <= au.max_pct * 65536);
        } else {
            assert_int_equal(e->kind, MBC_FACE_FEP);
            assert_true(e->index < m->fep_count);
            assert_true(e->value_q16 >= 0 && e->value_q16 <= 100 * 65536);
        }
    }
    for (last = 0, i = 0; i < sc.motion_count; i++) {
        const mbc_motion_event *e = &motion[i];
        assert_true(e->start_ms >= last);
        last = e->start_ms;
        assert_true(e->mask != 0 && e->mask < 2 * MBC_MOTION_SCALE);
        assert_true(e->from.scale_q16 > 0 && e->to.scale_q16 > 0);
    }
}

static void test_fuzz(void **state)
{
    static const char *seed =
        HDR "fps 25\nmodel octa\n0s rotate y -20 20 over 2s\n0s rotate x 0 to 10 over 2s\n"
            "0.2s au AU12L 130% over 0.3s hold 0.5s\n1.0s fep joy 80% over 0.5s hold 1s\n"
            "at 2.0 au AU26 60 over 300ms\n2.5s translate 0 0 0 to 0.2 0 0 over 1s\n3.0s scale 1 1.2 over 0.5s\n";
    static const char alphabet[] = "0123456789.-+%#smdegatoverholdAU12L26joy \t\n\r\x01\xff";
    char buf[1024];
    int iter, n = tu_under_valgrind() ? 3000 : 60000, ok = 0, errs = 0;
    (void)state;
    for (iter = 0; iter < n; iter++) {
        size_t len = strlen(seed), k, edits = 1 + rnd() % 6;
        int rc;
        memcpy(buf, seed, len + 1);
        for (k = 0; k < edits; k++) {
            size_t pos = len ? rnd() % len : 0;
            char c = (rnd() & 1) ? alphabet[rnd() % (sizeof alphabet - 1)] : (char)(1 + rnd() % 255);
            switch (rnd() % 3) {
            case 0: /* replace */
                if (len)
                    buf[pos] = c;
                break;
            case 1: /* insert */
                if (len + 2 < sizeof buf) {
                    memmove(buf + pos + 1, buf + pos, len - pos + 1);
                    buf[pos] = c;
                    len++;
                }
                break;
            default: /* delete */
                if (len) {
                    memmove(buf + pos, buf + pos + 1, len - pos);
                    len--;
                }
            }
        }
        rc = parse(buf);
        assert_true(rc == MBC_OK || rc == MBC_EVALUE || rc == MBC_ESMALL);
        if (rc == MBC_OK) {
            ok++;
            assert_string_equal(sc.error, "");
            check_events(&octa.m);
        } else {
            char prefix[32];
            errs++;
            assert_true(sc.err_line <= sc.lines);
            snprintf(prefix, sizeof prefix, sc.err_line ? "t.anim:%u: " : "t.anim: ", (unsigned)sc.err_line);
            assert_memory_equal(sc.error, prefix, strlen(prefix));
        }
    }
    /* and pure noise */
    for (iter = 0; iter < n / 4; iter++) {
        size_t len = rnd() % (sizeof buf - 1), k;
        for (k = 0; k < len; k++)
            buf[k] = (char)(1 + rnd() % 255);
        buf[len] = 0;
        if (rnd() & 1)
            memcpy(buf, HDR, sizeof HDR - 1 < len ? sizeof HDR - 1 : len);
        (void)parse(buf);
        assert_true(sc.error[0] == 0 || strncmp(sc.error, "t.anim:", 7) == 0);
    }
    printf("# fuzz: %d mutated scripts, %d parsed, %d clean errors\n", n, ok, errs);
    assert_true(ok > 0 && errs > 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_example),
        cmocka_unit_test(test_units_and_rounding),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_capacity),
        cmocka_unit_test(test_line_length_and_files),
        cmocka_unit_test(test_example_octa),
        cmocka_unit_test(test_example_head),
        cmocka_unit_test(test_fuzz),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
