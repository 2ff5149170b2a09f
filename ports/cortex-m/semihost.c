/* Semihosting calls: r0 = operation, r1 = parameter block, "bkpt 0xab". */
#include "semihost.h"

static uint32_t sh_call(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void sh_puts(const char *s)
{
    (void)sh_call(0x04, s);
}

void sh_put_u32(uint32_t v)
{
    char buf[11];
    int i = 10;
    buf[i] = 0;
    do {
        buf[--i] = (char)('0' + v % 10u);
        v /= 10u;
    } while (v);
    sh_puts(buf + i);
}

void sh_put_hex32(uint32_t v)
{
    static const char digits[] = "0123456789abcdef";
    char buf[9];
    int i;
    for (i = 7; i >= 0; i--) {
        buf[i] = digits[v & 15u];
        v >>= 4;
    }
    buf[8] = 0;
    sh_puts(buf);
}

void sh_exit(int status)
{
    /* ADP_Stopped_ApplicationExit (0x20026) with an exit code */
    uint32_t block[2] = { 0x20026u, (uint32_t)status };
    (void)sh_call(0x20, block);               /* SYS_EXIT_EXTENDED */
    (void)sh_call(0x18, (const void *)0x20026u); /* older hosts: SYS_EXIT */
    for (;;) {
    }
}
