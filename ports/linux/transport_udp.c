/* UDP transport (transport.h): one packet per datagram, so boundaries come
 * for free; a datagram larger than any packet is counted and dropped (it
 * cannot be one of ours). The decoder checks the rest. */
#define _POSIX_C_SOURCE 200809L
#include "transport.h"

#include <arpa/inet.h>
#include <errno.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

typedef struct tp_udp {
    transport base;             /* first: the transport is the socket */
    int fd;
} tp_udp;

/* "[HOST:]PORT", "[::1]:PORT" -> host (NULL: any) and port strings. */
static int split_host_port(const char *spec, char *host, size_t hcap, char *port, size_t pcap)
{
    const char *colon;
    size_t hl;
    if (spec[0] == '[') {
        const char *close = strchr(spec, ']');
        if (!close || close[1] != ':')
            return -1;
        hl = (size_t)(close - spec - 1);
        if (hl + 1 > hcap)
            return -1;
        memcpy(host, spec + 1, hl);
        host[hl] = '\0';
        colon = close + 1;
    } else if ((colon = strrchr(spec, ':')) != NULL) {
        hl = (size_t)(colon - spec);
        if (hl + 1 > hcap)
            return -1;
        memcpy(host, spec, hl);
        host[hl] = '\0';
    } else {
        host[0] = '\0';
        colon = spec - 1;       /* just a port */
    }
    if (strlen(colon + 1) + 1 > pcap || !colon[1] || strspn(colon + 1, "0123456789") != strlen(colon + 1) ||
        atol(colon + 1) > 65535)
        return -1;
    strcpy(port, colon + 1);
    return 0;
}

static int udp_read(transport *t, uint8_t *buf, size_t cap, int timeout_ms)
{
    tp_udp *u = (tp_udp *)(void *)t;
    int64_t deadline = timeout_ms >= 0 ? tp_now_ms() + timeout_ms : -1;
    for (;;) {
        struct pollfd pfd;
        int64_t now = tp_now_ms();
        int wait = deadline < 0 ? -1 : deadline > now ? (int)(deadline - now) : 0;
        int rc;
        ssize_t n;
        pfd.fd = u->fd;
        pfd.events = POLLIN;
        pfd.revents = 0;
        rc = poll(&pfd, 1, wait);
        if (rc < 0 && errno == EINTR)
            return TP_TIMEOUT;
        if (rc < 0) {
            recv_err_set(&t->err, RECV_EIO, "%s: poll: %s", t->name, strerror(errno));
            return TP_ERROR;
        }
        if (rc == 0)
            return TP_TIMEOUT;
        /* MSG_TRUNC: the datagram's real length, to spot oversize ones */
        n = recv(u->fd, buf, cap, MSG_TRUNC | MSG_DONTWAIT);
        if (n < 0) {
            if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK || errno == ECONNREFUSED)
                continue;
            recv_err_set(&t->err, RECV_EIO, "%s: recv: %s", t->name, strerror(errno));
            return TP_ERROR;
        }
        t->stats.bytes += (uint64_t)n;
        if ((size_t)n > cap || n > MBC_BS_MAX_PACKET) {
            t->stats.oversize++;
            continue;
        }
        if (n == 0)
            continue;
        t->stats.packets++;
        return (int)n;
    }
}

static void udp_close(transport *t)
{
    tp_udp *u = (tp_udp *)(void *)t;
    close(u->fd);
    free(u);
}

transport *tp_open_udp(const char *spec, recv_err *e)
{
    char host[128], port[16], shost[INET6_ADDRSTRLEN];
    struct addrinfo hints, *res = NULL, *ai;
    struct sockaddr_storage ss;
    socklen_t sl = sizeof ss;
    tp_udp *u;
    int rc, fd = -1, err = 0, rcvbuf = 1 << 20;
    if (split_host_port(spec, host, sizeof host, port, sizeof port) != 0) {
        recv_err_set(e, RECV_EUSAGE, "--udp %s: expected [HOST:]PORT (PORT 0..65535; IPv6: [ADDR]:PORT)", spec);
        return NULL;
    }
    memset(&hints, 0, sizeof hints);
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
    if ((rc = getaddrinfo(host[0] ? host : NULL, port, &hints, &res)) != 0) {
        recv_err_set(e, RECV_EUSAGE, "--udp %s: cannot resolve '%s': %s", spec, host, gai_strerror(rc));
        return NULL;
    }
    for (ai = res; ai; ai = ai->ai_next) {
        fd = socket(ai->ai_family, ai->ai_socktype | SOCK_CLOEXEC, ai->ai_protocol);
        if (fd < 0) {
            err = errno;
            continue;
        }
        if (bind(fd, ai->ai_addr, ai->ai_addrlen) == 0)
            break;
        err = errno;
        close(fd);
        fd = -1;
    }
    freeaddrinfo(res);
    if (fd < 0) {
        recv_err_set(e, err == EACCES ? RECV_EACCESS : err == EADDRINUSE ? RECV_EBUSY : RECV_EIO,
                     "--udp %s: cannot bind: %s%s", spec, strerror(err),
                     err == EADDRINUSE ? " (another receiver on this port? pick another)" : "");
        return NULL;
    }
    /* room for bursts (a sender flushing a texture) while a frame renders */
    (void)setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    if (!(u = calloc(1, sizeof *u))) {
        close(fd);
        recv_err_set(e, RECV_EIO, "--udp %s: out of memory", spec);
        return NULL;
    }
    u->fd = fd;
    strcpy(shost, "?");
    if (getsockname(fd, (struct sockaddr *)&ss, &sl) == 0) {
        unsigned p = 0;
        if (ss.ss_family == AF_INET) {
            struct sockaddr_in *a = (struct sockaddr_in *)(void *)&ss;
            inet_ntop(AF_INET, &a->sin_addr, shost, sizeof shost);
            p = ntohs(a->sin_port);
            snprintf(u->base.name, sizeof u->base.name, "udp %s:%u", shost, p);
        } else {
            struct sockaddr_in6 *a = (struct sockaddr_in6 *)(void *)&ss;
            inet_ntop(AF_INET6, &a->sin6_addr, shost, sizeof shost);
            p = ntohs(a->sin6_port);
            snprintf(u->base.name, sizeof u->base.name, "udp [%s]:%u", shost, p);
        }
    }
    u->base.read = udp_read;
    u->base.close = udp_close;
    return &u->base;
}
