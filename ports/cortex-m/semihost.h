/* ARM semihosting (the debugger/QEMU channel): the firmware's only output.
 * Our own three calls instead of newlib's stdio, which would link malloc. */
#ifndef MBC_SEMIHOST_H
#define MBC_SEMIHOST_H

#include <stdint.h>

void sh_puts(const char *s);                 /* SYS_WRITE0 */
void sh_put_u32(uint32_t v);                 /* decimal */
void sh_put_hex32(uint32_t v);               /* 8 hex digits */
void sh_exit(int status);                    /* SYS_EXIT_EXTENDED: QEMU exits with status */

#endif
