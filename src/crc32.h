/* CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, as zlib's crc32()). */
#ifndef MBC_CRC32_H
#define MBC_CRC32_H

#include <stddef.h>
#include <stdint.h>

/* Continue a CRC: start with crc = 0; mbc_crc32(0, "123456789", 9) == 0xCBF43926. */
uint32_t mbc_crc32(uint32_t crc, const uint8_t *p, size_t n);

#endif
