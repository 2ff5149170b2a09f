/* mbc error codes: every fallible core function returns 0 (MBC_OK) or one of
 * these negative values; mbc_strerror() gives a short English text. Codes are
 * part of the ABI: never renumber, only append. */
#ifndef MBC_ERROR_H
#define MBC_ERROR_H

#ifdef __cplusplus
extern "C" {
#endif

enum mbc_error {
    MBC_OK = 0,
    MBC_EINVAL = -1,          /* bad argument (NULL pointer, out-of-range value) */
    MBC_ESMALL = -2,          /* caller's buffer too small */
    MBC_ETRUNC = -3,          /* input shorter than its header says */
    MBC_EMAGIC = -4,          /* not an mbc file (wrong magic) */
    MBC_EVERSION = -5,        /* incompatible major version */
    MBC_ECRC = -6,            /* CRC mismatch: input corrupted */
    MBC_EALIGN = -7,          /* buffer not 4-byte aligned */
    MBC_EENDIAN = -8,         /* host is not little-endian (zero-copy views need it) */
    MBC_EHEADER = -9,         /* malformed header (sizes, reserved fields) */
    MBC_ESECTION = -10,       /* section table: bad offset/size, overlap, duplicate */
    MBC_EMISSING = -11,       /* a required section is absent */
    MBC_ECOUNT = -12,         /* a count is zero, too large or inconsistent */
    MBC_EINDEX = -13,         /* an index points outside its array */
    MBC_EVALUE = -14,         /* a value is outside its documented range */
    MBC_ELIMIT = -15,         /* exceeds a compile-time limit of this build */
    MBC_EOVERFLOW = -16,      /* arithmetic would overflow */
    MBC_EPACKET = -17,        /* malformed packet */
    MBC_ESTATE = -18,         /* call not valid in the current state */
    MBC_EUNSUPPORTED = -19,   /* valid input using a feature this build lacks */
    MBC_EMODEL = -20,         /* stream refers to a model that is not loaded */
    MBC_ESEQ = -21,           /* packet older than the last one accepted */
    MBC_EDUP = -22            /* packet already accepted (same sequence number) */
};
/* The most negative code defined (for tests that walk every code). */
#define MBC_ERROR_MIN MBC_EDUP

/* Short, static, English description of an error code (never NULL). */
const char *mbc_strerror(int err);

#ifdef __cplusplus
}
#endif
#endif
