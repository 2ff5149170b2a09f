/* Error reports of mbc-recv's modules (recv_error.h). */
#include "recv_error.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

void recv_err_clear(recv_err *e)
{
    e->code = RECV_OK;
    e->msg[0] = '\0';
}

int recv_err_set(recv_err *e, int code, const char *fmt, ...)
{
    va_list ap;
    e->code = code;
    va_start(ap, fmt);
    vsnprintf(e->msg, sizeof e->msg, fmt, ap);
    va_end(ap);
    return code;
}

void recv_err_append(recv_err *e, const char *fmt, ...)
{
    size_t n = strlen(e->msg);
    va_list ap;
    if (n + 1 >= sizeof e->msg)
        return;
    va_start(ap, fmt);
    vsnprintf(e->msg + n, sizeof e->msg - n, fmt, ap);
    va_end(ap);
}
