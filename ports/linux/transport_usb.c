/* USB transport (transport.h): a device's bulk-IN endpoint through
 * libusb-1.0, read as a byte stream (the framer reassembles packets across
 * transfers). The device is chosen by VID:PID or bus/address; the interface
 * is claimed (a kernel driver detached first); unplugging either ends the
 * stream with a message or, with wait set, waits for the device to come
 * back (hotplug events where libusb has them, else a rescan a second).
 * Every failure names the device and says what to do (docs/hardware.md). */
#define _DEFAULT_SOURCE
#include "transport.h"

#include <libusb.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define QUIET_MS 200            /* as transport_file.c: flush a stalled partial candidate */
#define SLICE_MS 100            /* longest blocking libusb call: the stop flag is checked between */
#define RESCAN_MS 1000          /* device scan period while waiting without hotplug */
#define XFER_MAX 2048           /* bytes per bulk transfer (fits the framer's free room) */

typedef struct tp_usb {
    transport base;             /* first: the transport is the device */
    tp_usb_config cfg;
    libusb_context *ctx;
    libusb_device_handle *h;
    int claimed, hotplug, hp_registered;
    libusb_hotplug_callback_handle hp;
    volatile int arrived;       /* set by the hotplug callback */
    int64_t next_scan_ms, last_byte_ms;
    uint8_t ep;
    size_t xfer_len;
    tp_framer fr;
    char want[48];              /* "1234:5678" or "bus 001 address 004" */
} tp_usb;

int tp_usb_parse_device(const char *spec, tp_usb_config *c, recv_err *e)
{
    char *end;
    unsigned long a, b;
    const char *sep = strpbrk(spec, ":/");
    if (!sep || !sep[1] || sep == spec)
        goto bad;
    if (*sep == ':') {
        if (strspn(spec, "0123456789abcdefABCDEF") != (size_t)(sep - spec) || sep - spec > 4)
            goto bad;
        a = strtoul(spec, &end, 16);
        b = strtoul(sep + 1, &end, 16);
        if (*end || strlen(sep + 1) > 4 || strspn(sep + 1, "0123456789abcdefABCDEF") != strlen(sep + 1))
            goto bad;
        c->by_bus = 0;
        c->vid = (uint16_t)a;
        c->pid = (uint16_t)b;
        return 0;
    }
    if (strspn(spec, "0123456789") != (size_t)(sep - spec) || strspn(sep + 1, "0123456789") != strlen(sep + 1))
        goto bad;
    a = strtoul(spec, &end, 10);
    b = strtoul(sep + 1, &end, 10);
    if (a < 1 || a > 255 || b < 1 || b > 127)
        goto bad;
    c->by_bus = 1;
    c->bus = (uint8_t)a;
    c->address = (uint8_t)b;
    return 0;
bad:
    return recv_err_set(e, RECV_EUSAGE,
                        "--usb %s: expected VID:PID in hex (e.g. 1234:5678) or BUS/ADDRESS in decimal "
                        "as lsusb prints them (e.g. 001/004)", spec);
}

static int dev_matches(const tp_usb *u, libusb_device *dev)
{
    struct libusb_device_descriptor dd;
    if (u->cfg.by_bus)
        return libusb_get_bus_number(dev) == u->cfg.bus && libusb_get_device_address(dev) == u->cfg.address;
    return libusb_get_device_descriptor(dev, &dd) == 0 && dd.idVendor == u->cfg.vid && dd.idProduct == u->cfg.pid;
}

/* What IS there: one line a device, as lsusb would show it. */
static void list_devices(libusb_device **list, ssize_t n, recv_err *e)
{
    ssize_t i;
    if (n <= 0) {
        recv_err_append(e, "\n  (libusb sees no USB devices at all: is /dev/bus/usb there? "
                           "in a container, pass the bus through)");
        return;
    }
    recv_err_append(e, "\n  devices present:");
    for (i = 0; i < n; i++) {
        struct libusb_device_descriptor dd;
        if (libusb_get_device_descriptor(list[i], &dd) != 0)
            continue;
        recv_err_append(e, "\n    bus %03u address %03u  %04x:%04x", libusb_get_bus_number(list[i]),
                        libusb_get_device_address(list[i]), dd.idVendor, dd.idProduct);
    }
}

static void udev_rule(recv_err *e, uint16_t vid, uint16_t pid)
{
    recv_err_append(e,
                    "\n  Give your user access with a udev rule, e.g. in /etc/udev/rules.d/70-mbc-recv.rules:"
                    "\n    SUBSYSTEM==\"usb\", ATTR{idVendor}==\"%04x\", ATTR{idProduct}==\"%04x\", "
                    "MODE=\"0660\", GROUP=\"plugdev\""
                    "\n  then run: sudo udevadm control --reload-rules && sudo udevadm trigger, re-plug the"
                    "\n  device, and check that you are in the plugdev group (id -nG; sudo usermod -aG plugdev"
                    " $USER, log in again).", vid, pid);
}

static const char *ep_type_name(uint8_t attr)
{
    switch (attr & LIBUSB_TRANSFER_TYPE_MASK) {
    case LIBUSB_TRANSFER_TYPE_CONTROL: return "control";
    case LIBUSB_TRANSFER_TYPE_ISOCHRONOUS: return "isochronous";
    case LIBUSB_TRANSFER_TYPE_BULK: return "bulk";
    default: return "interrupt";
    }
}

static void list_endpoints(const struct libusb_interface_descriptor *id, recv_err *e)
{
    int k;
    recv_err_append(e, "\n  endpoints of interface %u:", id->bInterfaceNumber);
    if (id->bNumEndpoints == 0)
        recv_err_append(e, " none");
    for (k = 0; k < id->bNumEndpoints; k++) {
        const struct libusb_endpoint_descriptor *ed = &id->endpoint[k];
        recv_err_append(e, "\n    0x%02x  %s %s, %u bytes", ed->bEndpointAddress, ep_type_name(ed->bmAttributes),
                        (ed->bEndpointAddress & LIBUSB_ENDPOINT_IN) ? "IN" : "OUT",
                        ed->wMaxPacketSize & 0x7FFu);
    }
}

/* The interface (alternate setting 0) and the bulk-IN endpoint to read. */
int tp_usb_pick_endpoint(const struct libusb_config_descriptor *cd, int interface, int endpoint, const char *want,
                         uint8_t *ep_out, size_t *xfer_len, recv_err *e)
{
    const struct libusb_interface_descriptor *id = NULL;
    int i;
    for (i = 0; i < cd->bNumInterfaces; i++)
        if (cd->interface[i].num_altsetting > 0 && cd->interface[i].altsetting[0].bInterfaceNumber == interface)
            id = &cd->interface[i].altsetting[0];
    if (!id) {
        recv_err_set(e, RECV_ENODEV, "usb %s: no interface %d (--usb-iface); the device has:", want, interface);
        for (i = 0; i < cd->bNumInterfaces; i++)
            if (cd->interface[i].num_altsetting > 0)
                recv_err_append(e, " %u", cd->interface[i].altsetting[0].bInterfaceNumber);
        return RECV_ENODEV;
    }
    for (i = 0; i < id->bNumEndpoints; i++) {
        const struct libusb_endpoint_descriptor *ed = &id->endpoint[i];
        int bulk_in = (ed->bmAttributes & LIBUSB_TRANSFER_TYPE_MASK) == LIBUSB_TRANSFER_TYPE_BULK &&
                      (ed->bEndpointAddress & LIBUSB_ENDPOINT_IN);
        if (endpoint < 0 ? bulk_in : ed->bEndpointAddress == endpoint) {
            size_t mps = ed->wMaxPacketSize & 0x7FFu;
            if (!bulk_in) {
                recv_err_set(e, RECV_EUSAGE, "usb %s: endpoint 0x%02x (--usb-ep) is %s %s, not bulk IN", want,
                             ed->bEndpointAddress, ep_type_name(ed->bmAttributes),
                             (ed->bEndpointAddress & LIBUSB_ENDPOINT_IN) ? "IN" : "OUT");
                list_endpoints(id, e);
                return RECV_EUSAGE;
            }
            *ep_out = ed->bEndpointAddress;
            /* a whole number of max-size packets: no LIBUSB_ERROR_OVERFLOW */
            mps = mps ? mps : 64;
            *xfer_len = mps >= XFER_MAX ? mps : XFER_MAX / mps * mps;
            return RECV_OK;
        }
    }
    if (endpoint < 0)
        recv_err_set(e, RECV_ENODEV, "usb %s: interface %d has no bulk-IN endpoint", want, interface);
    else
        recv_err_set(e, RECV_ENODEV, "usb %s: interface %d has no endpoint 0x%02x (--usb-ep)", want, interface,
                     endpoint);
    list_endpoints(id, e);
    return RECV_ENODEV;
}

static int pick_endpoint(tp_usb *u, libusb_device *dev, recv_err *e)
{
    struct libusb_config_descriptor *cd = NULL;
    int rc = libusb_get_active_config_descriptor(dev, &cd);
    if (rc != 0)
        return recv_err_set(e, RECV_EIO, "usb %s: cannot read the configuration descriptor: %s", u->want,
                            libusb_strerror(rc));
    rc = tp_usb_pick_endpoint(cd, u->cfg.interface, u->cfg.endpoint, u->want, &u->ep, &u->xfer_len, e);
    libusb_free_config_descriptor(cd);
    return rc;
}

static void release(tp_usb *u)
{
    if (u->h) {
        if (u->claimed)
            (void)libusb_release_interface(u->h, u->cfg.interface);   /* auto-detach reattaches the driver */
        libusb_close(u->h);
    }
    u->h = NULL;
    u->claimed = 0;
}

/* Find, open and claim the device. RECV_ENODEV when it is not there. */
static int open_device(tp_usb *u, recv_err *e)
{
    libusb_device **list = NULL, *dev = NULL;
    struct libusb_device_descriptor dd;
    ssize_t n = libusb_get_device_list(u->ctx, &list), i;
    int rc;
    if (n < 0)
        return recv_err_set(e, RECV_EIO, "usb %s: cannot list USB devices: %s", u->want, libusb_strerror((int)n));
    for (i = 0; i < n && !dev; i++)
        if (dev_matches(u, list[i]))
            dev = list[i];
    if (!dev) {
        recv_err_set(e, RECV_ENODEV, "usb %s: no USB device matches %s (--usb)", u->want, u->want);
        list_devices(list, n, e);
        libusb_free_device_list(list, 1);
        return RECV_ENODEV;
    }
    (void)libusb_get_device_descriptor(dev, &dd);
    if ((rc = libusb_open(dev, &u->h)) != 0) {
        u->h = NULL;
        if (rc == LIBUSB_ERROR_ACCESS) {
            recv_err_set(e, RECV_EACCESS, "usb %s: cannot open %04x:%04x (bus %03u address %03u): permission denied",
                         u->want, dd.idVendor, dd.idProduct, libusb_get_bus_number(dev),
                         libusb_get_device_address(dev));
            udev_rule(e, dd.idVendor, dd.idProduct);
        } else {
            recv_err_set(e, rc == LIBUSB_ERROR_NO_DEVICE ? RECV_ENODEV : RECV_EIO, "usb %s: cannot open: %s",
                         u->want, libusb_strerror(rc));
        }
        libusb_free_device_list(list, 1);
        return e->code;
    }
    rc = pick_endpoint(u, dev, e);
    libusb_free_device_list(list, 1);
    if (rc != RECV_OK) {
        release(u);
        return rc;
    }
    /* let libusb detach a kernel driver bound to the interface (and put it
     * back on release); where it cannot, detach by hand */
    if (libusb_set_auto_detach_kernel_driver(u->h, 1) != 0 && libusb_kernel_driver_active(u->h, u->cfg.interface) == 1 &&
        (rc = libusb_detach_kernel_driver(u->h, u->cfg.interface)) != 0) {
        recv_err_set(e, rc == LIBUSB_ERROR_ACCESS ? RECV_EACCESS : RECV_EBUSY,
                     "usb %s: interface %d is bound to a kernel driver that cannot be detached: %s", u->want,
                     u->cfg.interface, libusb_strerror(rc));
        release(u);
        return e->code;
    }
    if ((rc = libusb_claim_interface(u->h, u->cfg.interface)) != 0) {
        recv_err_set(e, rc == LIBUSB_ERROR_BUSY ? RECV_EBUSY : rc == LIBUSB_ERROR_ACCESS ? RECV_EACCESS : RECV_EIO,
                     "usb %s: cannot claim interface %d: %s%s", u->want, u->cfg.interface, libusb_strerror(rc),
                     rc == LIBUSB_ERROR_BUSY ? " (another program has it: is a second mbc-recv running?)" : "");
        release(u);
        return e->code;
    }
    u->claimed = 1;
    tp_framer_reset(&u->fr);
    snprintf(u->base.name, sizeof u->base.name, "usb %04x:%04x ep 0x%02x", dd.idVendor, dd.idProduct, u->ep);
    return RECV_OK;
}

static int LIBUSB_CALL on_arrival(libusb_context *ctx, libusb_device *dev, libusb_hotplug_event ev, void *user)
{
    tp_usb *u = (tp_usb *)user;
    (void)ctx;
    if (ev == LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED && dev_matches(u, dev))
        u->arrived = 1;
    return 0;                   /* stay registered */
}

/* While the device is away: wait up to ms for it, then try to open it.
 * 1 opened, 0 still away, -1 a failure other than "not there". */
static int wait_device(tp_usb *u, int ms)
{
    recv_err e;
    int64_t now = tp_now_ms();
    if (u->hotplug) {
        struct timeval tv;
        tv.tv_sec = ms / 1000;
        tv.tv_usec = (ms % 1000) * 1000;
        (void)libusb_handle_events_timeout_completed(u->ctx, &tv, NULL);
        if (!u->arrived && now < u->next_scan_ms)
            return 0;
    } else if (now < u->next_scan_ms) {
        struct timespec ts;
        int64_t left = u->next_scan_ms - now;
        left = left < ms ? left : ms;
        ts.tv_sec = (time_t)(left / 1000);
        ts.tv_nsec = (long)(left % 1000) * 1000000L;
        nanosleep(&ts, NULL);
        return 0;
    }
    u->arrived = 0;
    u->next_scan_ms = tp_now_ms() + RESCAN_MS * (u->hotplug ? 5 : 1);   /* hotplug: a rare safety rescan */
    recv_err_clear(&e);
    if (open_device(u, &e) == RECV_OK) {
        u->base.stats.reconnects++;
        fprintf(stderr, "%s: device is back, reading again\n", u->base.name);
        return 1;
    }
    if (e.code == RECV_ENODEV)
        return 0;
    u->base.err = e;
    return -1;
}

static void unplugged(tp_usb *u)
{
    release(u);
    u->next_scan_ms = 0;
    fprintf(stderr, "%s: device unplugged; waiting for it to come back (--usb-wait)\n", u->base.name);
}

static int usb_read(transport *t, uint8_t *buf, size_t cap, int timeout_ms)
{
    tp_usb *u = (tp_usb *)(void *)t;
    int64_t deadline = timeout_ms >= 0 ? tp_now_ms() + timeout_ms : -1;
    for (;;) {
        int64_t now = tp_now_ms();
        int remaining = deadline < 0 ? -1 : deadline > now ? (int)(deadline - now) : 0;
        int slice = remaining < 0 || remaining > SLICE_MS ? SLICE_MS : remaining;
        int quiet = tp_framer_pending(&u->fr) > 0 && now - u->last_byte_ms >= QUIET_MS;
        int n, rc, got = 0;
        uint8_t *dst;
        size_t room;
        if (u->h && (n = tp_framer_next(&u->fr, buf, cap, quiet)) > 0) {
            t->stats.skipped += u->fr.skipped;
            u->fr.skipped = 0;
            t->stats.packets++;
            return n;
        }
        t->stats.skipped += u->fr.skipped;
        u->fr.skipped = 0;
        if (u->cfg.stop && *u->cfg.stop)
            return TP_TIMEOUT;
        if (!u->h) {
            rc = wait_device(u, slice > 0 ? slice : 1);
            if (rc < 0)
                return TP_ERROR;
            if (rc == 0 && remaining == 0)
                return TP_TIMEOUT;
            continue;
        }
        if (tp_framer_pending(&u->fr) > 0) {
            int q = (int)(u->last_byte_ms + QUIET_MS - now);
            slice = q >= 1 && q < slice ? q : slice;
        }
        room = tp_framer_room(&u->fr, &dst);     /* >= 3 KB: less than a packet is pending */
        room = room < u->xfer_len ? room : u->xfer_len;
        /* timeout 0 means "forever" to libusb: 1 ms is the shortest wait */
        rc = libusb_bulk_transfer(u->h, u->ep, dst, (int)room, &got, (unsigned)(slice > 0 ? slice : 1));
        if (got > 0) {
            tp_framer_commit(&u->fr, (size_t)got);
            t->stats.bytes += (uint64_t)got;
            u->last_byte_ms = tp_now_ms();
        }
        switch (rc) {
        case 0:
        case LIBUSB_ERROR_TIMEOUT:          /* no bytes yet: not an error */
        case LIBUSB_ERROR_INTERRUPTED:
            if (got == 0 && remaining == 0)
                return TP_TIMEOUT;
            break;
        case LIBUSB_ERROR_OVERFLOW:         /* the device sent more than asked: bytes lost, resync */
            break;
        case LIBUSB_ERROR_PIPE:             /* endpoint halted: clear it and go on */
            fprintf(stderr, "%s: endpoint stalled, clearing the halt\n", t->name);
            (void)libusb_clear_halt(u->h, u->ep);
            break;
        case LIBUSB_ERROR_NO_DEVICE:
            if (u->cfg.wait) {
                unplugged(u);
                break;
            }
            recv_err_set(&t->err, RECV_ENODEV, "%s: device unplugged (use --usb-wait to wait for it to come back)",
                         t->name);
            release(u);
            return TP_ERROR;
        default:
            recv_err_set(&t->err, RECV_EIO, "%s: bulk transfer failed: %s", t->name, libusb_strerror(rc));
            return TP_ERROR;
        }
    }
}

static void usb_close(transport *t)
{
    tp_usb *u = (tp_usb *)(void *)t;
    release(u);
    if (u->hp_registered)
        libusb_hotplug_deregister_callback(u->ctx, u->hp);
    libusb_exit(u->ctx);
    free(u);
}

transport *tp_open_usb(const tp_usb_config *c, recv_err *e)
{
    tp_usb *u = calloc(1, sizeof *u);
    int rc;
    if (!u) {
        recv_err_set(e, RECV_EIO, "usb: out of memory");
        return NULL;
    }
    u->cfg = *c;
    if (c->by_bus)
        snprintf(u->want, sizeof u->want, "%03u/%03u", c->bus, c->address);
    else
        snprintf(u->want, sizeof u->want, "%04x:%04x", c->vid, c->pid);
    snprintf(u->base.name, sizeof u->base.name, "usb %s", u->want);
    u->base.read = usb_read;
    u->base.close = usb_close;
    tp_framer_reset(&u->fr);
    if ((rc = libusb_init(&u->ctx)) != 0) {
        recv_err_set(e, RECV_EIO, "usb %s: cannot initialise libusb: %s", u->want, libusb_strerror(rc));
        free(u);
        return NULL;
    }
    if (c->wait && libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG)) {
        u->hotplug = 1;
        if (libusb_hotplug_register_callback(u->ctx, LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED, 0,
                                             c->by_bus ? LIBUSB_HOTPLUG_MATCH_ANY : c->vid,
                                             c->by_bus ? LIBUSB_HOTPLUG_MATCH_ANY : c->pid,
                                             LIBUSB_HOTPLUG_MATCH_ANY, on_arrival, u, &u->hp) == 0)
            u->hp_registered = 1;
        else
            u->hotplug = 0;
    }
    recv_err_clear(e);
    if (open_device(u, e) != RECV_OK) {
        if (e->code != RECV_ENODEV || !c->wait) {
            usb_close(&u->base);
            return NULL;
        }
        fprintf(stderr, "usb %s: not there yet; waiting for it (--usb-wait)\n", u->want);
        recv_err_clear(e);
        u->next_scan_ms = tp_now_ms() + RESCAN_MS;
    }
    u->last_byte_ms = tp_now_ms();
    return &u->base;
}
