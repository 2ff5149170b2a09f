/* mbc_strerror(): text for the codes of include/mbc/error.h. */
#include "mbc/error.h"

const char *mbc_strerror(int err)
{
    switch (err) {
    case MBC_OK: return "success";
    case MBC_EINVAL: return "invalid argument";
    case MBC_ESMALL: return "buffer too small";
    case MBC_ETRUNC: return "input truncated";
    case MBC_EMAGIC: return "bad magic: not an mbc file";
    case MBC_EVERSION: return "unsupported major version";
    case MBC_ECRC: return "CRC mismatch: data corrupted";
    case MBC_EALIGN: return "buffer not 4-byte aligned";
    case MBC_EENDIAN: return "host is not little-endian";
    case MBC_EHEADER: return "malformed header";
    case MBC_ESECTION: return "malformed section table";
    case MBC_EMISSING: return "required section missing";
    case MBC_ECOUNT: return "count out of range";
    case MBC_EINDEX: return "index out of range";
    case MBC_EVALUE: return "value out of range";
    case MBC_ELIMIT: return "exceeds a limit of this build";
    case MBC_EOVERFLOW: return "arithmetic overflow";
    case MBC_EPACKET: return "malformed packet";
    case MBC_ESTATE: return "invalid call in this state";
    case MBC_EUNSUPPORTED: return "unsupported feature";
    case MBC_EMODEL: return "model not loaded or not matching";
    case MBC_ESEQ: return "packet out of sequence (older than the last accepted)";
    case MBC_EDUP: return "duplicate packet";
    default: return "unknown error";
    }
}
