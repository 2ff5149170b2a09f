/* mbc_strerror(): text for the codes of include/mbc/error.h. */
#include "mbc/error.h"

/* The texts of codes 0, -1, ... MBC_ERROR_MIN, then the unknown code's,
 * one after another: a walk over them instead of a table of pointers. */
static const char texts[] =
    "success\0"
    "invalid argument\0"
    "buffer too small\0"
    "input truncated\0"
    "bad magic: not an mbc file\0"
    "unsupported major version\0"
    "CRC mismatch: data corrupted\0"
    "buffer not 4-byte aligned\0"
    "host is not little-endian\0"
    "malformed header\0"
    "malformed section table\0"
    "required section missing\0"
    "count out of range\0"
    "index out of range\0"
    "value out of range\0"
    "exceeds a limit of this build\0"
    "arithmetic overflow\0"
    "malformed packet\0"
    "invalid call in this state\0"
    "unsupported feature\0"
    "model not loaded or not matching\0"
    "packet out of sequence (older than the last accepted)\0"
    "duplicate packet\0"
    "unknown error";

const char *mbc_strerror(int err)
{
    const char *p = texts;
    int n = err > 0 || err < MBC_ERROR_MIN ? 1 - MBC_ERROR_MIN : -err;
    while (n-- > 0)
        while (*p++ != 0)
            ;
    return p;
}
