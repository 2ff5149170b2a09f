/* File transport (transport.h): a file, FIFO, character device or stdin,
 * read as a byte stream through the framer. poll() gives the timeout; a
 * stream that goes quiet with a partial candidate buffered is flushed
 * after QUIET_MS, so one corrupted length field cannot hold back the
 * next packet until a kilobyte more has arrived. */
#define _POSIX_C_SOURCE 200809L
#include "transport.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* Longer than a sender needs to write one packet (it writes each in one
 * call), far shorter than the time between packets of a quiet stream. */
#define QUIET_MS 200

typedef struct tp_file {
    transport base;             /* first: the transport is the file */
    int fd, own_fd, eof;
    int64_t last_byte_ms;
    tp_framer fr;
    char path[256];
} tp_file;

static int file_fail(tp_file *f, const char *what, int err)
{
    recv_err_set(&f->base.err, RECV_EIO, "%s: %s: %s", f->path, what, strerror(err));
    return TP_ERROR;
}

static int file_read(transport *t, uint8_t *buf, size_t cap, int timeout_ms)
{
    tp_file *f = (tp_file *)(void *)t;
    int64_t deadline = timeout_ms >= 0 ? tp_now_ms() + timeout_ms : -1;
    for (;;) {
        int64_t now = tp_now_ms();
        int quiet = tp_framer_pending(&f->fr) > 0 && now - f->last_byte_ms >= QUIET_MS;
        int n = tp_framer_next(&f->fr, buf, cap, f->eof || quiet);
        int wait, rc, remaining;
        struct pollfd pfd;
        uint8_t *dst;
        size_t room;
        ssize_t got;
        t->stats.skipped = f->fr.skipped;
        if (n > 0) {
            t->stats.packets++;
            return n;
        }
        if (f->eof)
            return TP_EOF;
        /* wait for bytes until the deadline, or until a partial candidate
         * has been quiet for QUIET_MS (the next pass flushes it) */
        remaining = deadline < 0 ? -1 : deadline > now ? (int)(deadline - now) : 0;
        wait = remaining;
        if (tp_framer_pending(&f->fr) > 0) {
            int q = (int)(f->last_byte_ms + QUIET_MS - now);
            q = q < 1 ? 1 : q;
            if (wait < 0 || q < wait)
                wait = q;
        }
        pfd.fd = f->fd;
        pfd.events = POLLIN;
        pfd.revents = 0;
        rc = poll(&pfd, 1, wait);
        if (rc < 0) {
            if (errno == EINTR)
                return TP_TIMEOUT;      /* a signal: let the caller look at its flags */
            return file_fail(f, "poll", errno);
        }
        if (rc == 0) {
            if (remaining == 0)
                return TP_TIMEOUT;
            continue;
        }
        room = tp_framer_room(&f->fr, &dst);
        got = read(f->fd, dst, room);
        if (got < 0) {
            if (errno == EINTR)
                return TP_TIMEOUT;
            if (errno == EAGAIN)
                continue;
            return file_fail(f, "read", errno);
        }
        if (got == 0) {
            f->eof = 1;
            continue;
        }
        tp_framer_commit(&f->fr, (size_t)got);
        t->stats.bytes += (uint64_t)got;
        f->last_byte_ms = tp_now_ms();
    }
}

static void file_close(transport *t)
{
    tp_file *f = (tp_file *)(void *)t;
    if (f->own_fd)
        close(f->fd);
    free(f);
}

transport *tp_open_file(const char *path, recv_err *e)
{
    tp_file *f = calloc(1, sizeof *f);
    if (!f) {
        recv_err_set(e, RECV_EIO, "%s: out of memory", path);
        return NULL;
    }
    snprintf(f->path, sizeof f->path, "%s", strcmp(path, "-") ? path : "stdin");
    if (!strcmp(path, "-")) {
        f->fd = STDIN_FILENO;
    } else {
        /* blocking open: a FIFO waits here for its writer */
        f->fd = open(path, O_RDONLY | O_CLOEXEC);
        if (f->fd < 0) {
            int err = errno;
            recv_err_set(e, err == ENOENT ? RECV_ENODEV : err == EACCES ? RECV_EACCESS : RECV_EIO,
                         "%s: cannot open the input stream: %s", path, strerror(err));
            free(f);
            return NULL;
        }
        f->own_fd = 1;
    }
    tp_framer_reset(&f->fr);
    f->last_byte_ms = tp_now_ms();
    snprintf(f->base.name, sizeof f->base.name, "file %.88s", f->path);
    f->base.holds = 1;
    f->base.read = file_read;
    f->base.close = file_close;
    return &f->base;
}
