/* mbc-recv's USB transport (ports/linux/transport_usb.c) against the real
 * libusb-1.0: device specs, "no device matches" with the list of what is
 * there, and --usb-wait (a transport that waits, and gives up when told
 * to), and the endpoint checks on hand-made descriptors (interface absent,
 * endpoint absent, not bulk, not IN: each message lists what there is).
 * The machines that run the suite have no USB device to claim, so open,
 * claim, transfers and unplugging are exercised on hardware only
 * (docs/hardware.md). */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <libusb.h>
#include <signal.h>
#include <string.h>

#include "transport.h"

static void test_parse(void **state)
{
    tp_usb_config c;
    recv_err e;
    (void)state;
    memset(&c, 0, sizeof c);
    assert_int_equal(tp_usb_parse_device("1234:5678", &c, &e), RECV_OK);
    assert_int_equal(c.by_bus, 0);
    assert_int_equal(c.vid, 0x1234);
    assert_int_equal(c.pid, 0x5678);
    assert_int_equal(tp_usb_parse_device("cafe:BABE", &c, &e), RECV_OK);
    assert_int_equal(c.vid, 0xcafe);
    assert_int_equal(c.pid, 0xbabe);
    assert_int_equal(tp_usb_parse_device("001/004", &c, &e), RECV_OK);
    assert_int_equal(c.by_bus, 1);
    assert_int_equal(c.bus, 1);
    assert_int_equal(c.address, 4);
    {
        static const char *bad[] = { "", "1234", "12345:1", "1234:56789", "zz:11", "12:", ":12", "0/1",
                                     "1/0", "1/128", "256/1", "1/2/3", "1:2:3", "-1/2", "0x12:34" };
        size_t i;
        for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
            assert_int_equal(tp_usb_parse_device(bad[i], &c, &e), RECV_EUSAGE);
            assert_non_null(strstr(e.msg, "--usb"));
            assert_non_null(strstr(e.msg, "VID:PID"));
        }
    }
}

static void expect_listing(const char *msg)
{
    /* what IS there follows the complaint: a list, or why there is none */
    assert_true(strstr(msg, "devices present:") != NULL || strstr(msg, "no USB devices at all") != NULL);
}

static void test_no_device(void **state)
{
    tp_usb_config c;
    recv_err e;
    (void)state;
    memset(&c, 0, sizeof c);
    c.endpoint = -1;
    /* 0000:0000 is never a real device */
    assert_int_equal(tp_usb_parse_device("0000:0000", &c, &e), RECV_OK);
    assert_null(tp_open_usb(&c, &e));
    assert_int_equal(e.code, RECV_ENODEV);
    assert_non_null(strstr(e.msg, "no USB device matches 0000:0000"));
    expect_listing(e.msg);
    /* by bus and address: address 127 on bus 255 */
    assert_int_equal(tp_usb_parse_device("255/127", &c, &e), RECV_OK);
    assert_null(tp_open_usb(&c, &e));
    assert_int_equal(e.code, RECV_ENODEV);
    assert_non_null(strstr(e.msg, "no USB device matches 255/127"));
    expect_listing(e.msg);
}

/* --usb-wait: the device is absent, the transport waits (reads time out,
 * which is not an error) and a stop request ends a blocking read. */
static void test_wait(void **state)
{
    static volatile sig_atomic_t stop;
    static uint8_t buf[MBC_BS_MAX_PACKET];
    tp_usb_config c;
    recv_err e;
    transport *t;
    (void)state;
    memset(&c, 0, sizeof c);
    c.endpoint = -1;
    c.wait = 1;
    c.stop = &stop;
    assert_int_equal(tp_usb_parse_device("0000:0000", &c, &e), RECV_OK);
    t = tp_open_usb(&c, &e);
    assert_non_null(t);
    assert_int_equal(tp_read(t, buf, sizeof buf, 0), TP_TIMEOUT);
    assert_int_equal(tp_read(t, buf, sizeof buf, 30), TP_TIMEOUT);
    stop = 1;
    assert_int_equal(tp_read(t, buf, sizeof buf, -1), TP_TIMEOUT);
    assert_int_equal(t->stats.packets, 0);
    tp_close(t);
}

/* A configuration: interface 2 with interrupt IN 0x83, bulk OUT 0x02,
 * bulk IN 0x81 (64-byte packets); interface 3 without endpoints. */
static void make_config(struct libusb_config_descriptor *cd, struct libusb_interface *ifs,
                        struct libusb_interface_descriptor *ids, struct libusb_endpoint_descriptor *eds)
{
    memset(cd, 0, sizeof *cd);
    memset(ifs, 0, 2 * sizeof *ifs);
    memset(ids, 0, 2 * sizeof *ids);
    memset(eds, 0, 3 * sizeof *eds);
    eds[0].bEndpointAddress = 0x83;
    eds[0].bmAttributes = LIBUSB_TRANSFER_TYPE_INTERRUPT;
    eds[0].wMaxPacketSize = 8;
    eds[1].bEndpointAddress = 0x02;
    eds[1].bmAttributes = LIBUSB_TRANSFER_TYPE_BULK;
    eds[1].wMaxPacketSize = 64;
    eds[2].bEndpointAddress = 0x81;
    eds[2].bmAttributes = LIBUSB_TRANSFER_TYPE_BULK;
    eds[2].wMaxPacketSize = 64;
    ids[0].bInterfaceNumber = 2;
    ids[0].bNumEndpoints = 3;
    ids[0].endpoint = eds;
    ids[1].bInterfaceNumber = 3;
    ifs[0].altsetting = &ids[0];
    ifs[0].num_altsetting = 1;
    ifs[1].altsetting = &ids[1];
    ifs[1].num_altsetting = 1;
    cd->bNumInterfaces = 2;
    cd->interface = ifs;
}

static void test_endpoints(void **state)
{
    struct libusb_config_descriptor cd;
    struct libusb_interface ifs[2];
    struct libusb_interface_descriptor ids[2];
    struct libusb_endpoint_descriptor eds[3];
    uint8_t ep = 0;
    size_t xfer = 0;
    recv_err e;
    (void)state;
    make_config(&cd, ifs, ids, eds);
    /* the first bulk IN by default, or the one asked for */
    assert_int_equal(tp_usb_pick_endpoint(&cd, 2, -1, "1234:5678", &ep, &xfer, &e), RECV_OK);
    assert_int_equal(ep, 0x81);
    assert_int_equal(xfer % 64, 0);
    assert_true(xfer >= 64);
    ep = 0;
    assert_int_equal(tp_usb_pick_endpoint(&cd, 2, 0x81, "1234:5678", &ep, &xfer, &e), RECV_OK);
    assert_int_equal(ep, 0x81);
    /* not IN, not bulk, absent: each lists the endpoints */
    assert_int_equal(tp_usb_pick_endpoint(&cd, 2, 0x02, "1234:5678", &ep, &xfer, &e), RECV_EUSAGE);
    assert_non_null(strstr(e.msg, "usb 1234:5678: endpoint 0x02 (--usb-ep) is bulk OUT, not bulk IN"));
    assert_non_null(strstr(e.msg, "endpoints of interface 2:"));
    assert_non_null(strstr(e.msg, "0x83  interrupt IN, 8 bytes"));
    assert_non_null(strstr(e.msg, "0x02  bulk OUT, 64 bytes"));
    assert_non_null(strstr(e.msg, "0x81  bulk IN, 64 bytes"));
    assert_int_equal(tp_usb_pick_endpoint(&cd, 2, 0x83, "1234:5678", &ep, &xfer, &e), RECV_EUSAGE);
    assert_non_null(strstr(e.msg, "endpoint 0x83 (--usb-ep) is interrupt IN, not bulk IN"));
    assert_int_equal(tp_usb_pick_endpoint(&cd, 2, 0x85, "1234:5678", &ep, &xfer, &e), RECV_ENODEV);
    assert_non_null(strstr(e.msg, "interface 2 has no endpoint 0x85 (--usb-ep)"));
    assert_non_null(strstr(e.msg, "0x81  bulk IN"));
    /* an interface without a bulk IN, and one that does not exist */
    assert_int_equal(tp_usb_pick_endpoint(&cd, 3, -1, "1234:5678", &ep, &xfer, &e), RECV_ENODEV);
    assert_non_null(strstr(e.msg, "interface 3 has no bulk-IN endpoint"));
    assert_non_null(strstr(e.msg, "endpoints of interface 3: none"));
    assert_int_equal(tp_usb_pick_endpoint(&cd, 0, -1, "1234:5678", &ep, &xfer, &e), RECV_ENODEV);
    assert_non_null(strstr(e.msg, "usb 1234:5678: no interface 0 (--usb-iface); the device has: 2 3"));
    /* high-speed packets: still whole packets a transfer */
    eds[2].wMaxPacketSize = 512;
    assert_int_equal(tp_usb_pick_endpoint(&cd, 2, -1, "1234:5678", &ep, &xfer, &e), RECV_OK);
    assert_int_equal(xfer % 512, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse),
        cmocka_unit_test(test_no_device),
        cmocka_unit_test(test_wait),
        cmocka_unit_test(test_endpoints),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
