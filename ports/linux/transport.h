/* Packet transports of mbc-recv: where the decoder loop reads packets from.
 * One small interface, three kinds:
 *
 *   file  a file, a FIFO or stdin ("-"): a byte stream, packets back to back
 *   udp   datagrams on a bound socket: one packet per datagram
 *   usb   a USB device's bulk-IN endpoint (libusb-1.0): a byte stream
 *
 * Every transport hands out whole packets, one per tp_read(). Datagrams
 * keep their boundaries by themselves; on byte streams the framer below
 * finds them with the bitstream's own framing (docs/hardware.md "Framing"):
 * a candidate at the current byte is taken when its first byte and length
 * field (mbc_bs_packet_length) and its CRC-16 (mbc_bs_packet_peek) check
 * out; otherwise ONE byte is skipped and the next byte is tried, so the
 * reader resynchronises after garbage, a lost byte or a corrupted packet.
 * Nothing is decoded here: the decoder checks the payload. */
#ifndef MBC_TRANSPORT_H
#define MBC_TRANSPORT_H

#include <stddef.h>
#include <stdint.h>

#include "mbc/bitstream.h"
#include <signal.h>

#include "recv_error.h"

/* tp_read() results other than a packet length (> 0). */
enum tp_status {
    TP_TIMEOUT = 0,     /* no packet within the timeout (not an error) */
    TP_EOF = -1,        /* end of the stream (file, pipe closed) */
    TP_ERROR = -2       /* transport failed; the message is in t->err */
};

typedef struct tp_stats {
    uint64_t bytes;             /* bytes read from the medium */
    uint64_t packets;           /* packets handed out */
    uint64_t skipped;           /* stream bytes skipped by the framer */
    uint64_t oversize;          /* datagrams larger than MBC_BS_MAX_PACKET, dropped */
    uint32_t reconnects;        /* USB: re-plugs survived (--usb-wait) */
} tp_stats;

typedef struct transport transport;
struct transport {
    char name[96];              /* "file demo.mbc", "udp 127.0.0.1:5000", "usb 1234:5678" */
    int holds;                  /* 1: the source waits while we do not read (file, pipe): a reader
                                   may stop reading when it has enough; 0: it does not wait
                                   (datagrams, a device): read on, or lose data */
    tp_stats stats;
    recv_err err;               /* why the last TP_ERROR happened */
    /* One packet into buf (cap >= MBC_BS_MAX_PACKET): its length, or a
     * tp_status. timeout_ms: 0 = do not wait, < 0 = wait without limit
     * (a signal interrupts the wait: TP_TIMEOUT). */
    int (*read)(transport *t, uint8_t *buf, size_t cap, int timeout_ms);
    void (*close)(transport *t);        /* frees t */
};

static inline int tp_read(transport *t, uint8_t *buf, size_t cap, int timeout_ms)
{
    return t->read(t, buf, cap, timeout_ms);
}
static inline void tp_close(transport *t)
{
    if (t)
        t->close(t);
}

/* ---- openers: NULL on failure, with e filled (code = exit class) ---- */

/* path: a file, a FIFO, a character device, or "-" for stdin. */
transport *tp_open_file(const char *path, recv_err *e);
/* spec "[HOST:]PORT" (IPv6: "[::1]:PORT"): the address to bind; port 0
 * picks a free one, the bound address is in t->name. */
transport *tp_open_udp(const char *spec, recv_err *e);

typedef struct tp_usb_config {
    int by_bus;                 /* 1: bus/address, 0: VID:PID */
    uint16_t vid, pid;
    uint8_t bus, address;
    int interface;              /* bInterfaceNumber (default 0) */
    int endpoint;               /* bulk-IN address (0x81..0x8F), -1: the first bulk-IN */
    int wait;                   /* wait for the device (and for a re-plug) instead of failing */
    volatile const sig_atomic_t *stop; /* optional: waiting gives up when *stop becomes non-zero */
} tp_usb_config;
/* "VID:PID" (hex, e.g. 1234:5678) or "BUS/ADDRESS" (decimal, as lsusb
 * prints them: 001/004). Fills the device part of c. */
int tp_usb_parse_device(const char *spec, tp_usb_config *c, recv_err *e);
transport *tp_open_usb(const tp_usb_config *c, recv_err *e);
/* The endpoint check of tp_open_usb (exposed for tests): in configuration
 * cd, interface `interface` (alternate setting 0) and bulk-IN endpoint
 * `endpoint` (-1: the first one) -> *ep_out and the transfer size. Errors
 * name the device (`want`) and list the interfaces or endpoints there are:
 * RECV_ENODEV (absent), RECV_EUSAGE (not bulk, not IN). */
struct libusb_config_descriptor;
int tp_usb_pick_endpoint(const struct libusb_config_descriptor *cd, int interface, int endpoint, const char *want,
                         uint8_t *ep_out, size_t *xfer_len, recv_err *e);

/* ---- byte-stream framer (file and USB transports, mbc-send) ---- */

#define TP_FRAMER_BUF (4 * MBC_BS_MAX_PACKET)

typedef struct tp_framer {
    uint8_t buf[TP_FRAMER_BUF];
    size_t start, end;          /* unread bytes: buf[start..end) */
    uint64_t skipped;
} tp_framer;

void tp_framer_reset(tp_framer *f);
/* Room for new bytes (compacts the buffer first): write up to the returned
 * count at *dst, then tp_framer_commit() what was written. */
size_t tp_framer_room(tp_framer *f, uint8_t **dst);
void tp_framer_commit(tp_framer *f, size_t n);
/* Next packet into out (cap >= MBC_BS_MAX_PACKET): its length, or 0 when
 * more bytes are needed. A candidate whose bytes have not all arrived waits
 * for them, unless a complete good packet already follows it (then it was
 * garbage). flush != 0 (end of stream, or the source has gone quiet): a
 * candidate that would need more bytes counts as bad and is skipped, so
 * everything buffered is resolved. */
int tp_framer_next(tp_framer *f, uint8_t *out, size_t cap, int flush);
static inline size_t tp_framer_pending(const tp_framer *f) { return f->end - f->start; }

/* Monotonic clock in milliseconds (timeouts of the transports). */
int64_t tp_now_ms(void);

#endif
