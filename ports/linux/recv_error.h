/* Error reports of mbc-recv's modules (transports, GPIO, outputs): a class
 * that doubles as the program's exit code, and a message that names the
 * device, file or option and the reason (several lines when it helps: the
 * devices that ARE there, the udev rule to add). Modules fill one; main
 * prints it; tests read it. */
#ifndef MBC_RECV_ERROR_H
#define MBC_RECV_ERROR_H

#include <stddef.h>

/* Classes = exit codes of mbc-recv (documented in its --help). */
enum recv_err_class {
    RECV_OK = 0,
    RECV_EIO = 1,       /* runtime failure: read/write/transfer error */
    RECV_EUSAGE = 2,    /* bad option or value */
    RECV_ENODEV = 3,    /* no such device: USB device, GPIO chip or line, framebuffer */
    RECV_EACCESS = 4,   /* permission denied (udev rule, group membership) */
    RECV_EBUSY = 5      /* device or line used by another program */
};

#define RECV_ERR_LEN 4096

typedef struct recv_err {
    int code;                   /* enum recv_err_class */
    char msg[RECV_ERR_LEN];     /* no trailing newline */
} recv_err;

void recv_err_clear(recv_err *e);
/* Set code and message (printf format); returns code, to write
 * "return recv_err_set(e, RECV_ENODEV, ...)". */
#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
int recv_err_set(recv_err *e, int code, const char *fmt, ...);
/* Append to the message (a further line, a list entry). */
#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
void recv_err_append(recv_err *e, const char *fmt, ...);

#endif
