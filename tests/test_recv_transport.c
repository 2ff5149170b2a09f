/* mbc-recv transports (ports/linux/transport*.c): the byte-stream framer
 * (back to back, garbage, corrupted and truncated packets, byte-by-byte
 * arrival), the file transport on a regular file and on a pipe (timeouts,
 * a partial packet waiting for its end, end of stream), and UDP on
 * loopback (one packet per datagram, oversize datagrams dropped, bind
 * errors). Packets are built here: header, payload, CRC-16 (the framing is
 * all the transports look at). */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "mbc/bitstream.h"
#include "transport.h"

/* A packet with a valid header and CRC: magic/version, flags 0, length,
 * sequence number, 24-bit tick, payload bytes, CRC-16 (little-endian). */
static size_t make_packet(uint8_t *p, uint16_t seq, uint32_t tick, size_t payload, uint8_t fill)
{
    size_t len = MBC_BS_PACKET_HEADER + payload + MBC_BS_CRC_SIZE, i;
    uint16_t crc;
    p[0] = 0xB0 | MBC_BS_VERSION_MAJOR;
    p[1] = 0;
    p[2] = (uint8_t)len;
    p[3] = (uint8_t)(len >> 8);
    p[4] = (uint8_t)seq;
    p[5] = (uint8_t)(seq >> 8);
    p[6] = (uint8_t)tick;
    p[7] = (uint8_t)(tick >> 8);
    p[8] = (uint8_t)(tick >> 16);
    for (i = 0; i < payload; i++)
        p[MBC_BS_PACKET_HEADER + i] = (uint8_t)(fill + i);
    crc = mbc_bs_crc16(p, len - 2);
    p[len - 2] = (uint8_t)crc;
    p[len - 1] = (uint8_t)(crc >> 8);
    return len;
}

static uint16_t seq_of(const uint8_t *p) { return (uint16_t)(p[4] | p[5] << 8); }

/* A stream: garbage, P0, a corrupted P1, garbage that looks like a packet
 * start (magic byte, then a long bogus length), P2, P3, then a truncated
 * P4. Returns the length; *junk = bytes that must be skipped. */
static size_t make_stream(uint8_t *s, size_t *junk)
{
    uint8_t tmp[MBC_BS_MAX_PACKET];
    size_t n = 0, l;
    static const uint8_t g1[] = { 0x00, 0xFF, 0x12, 0xB1 }, g2[] = { 0xB1, 0x00, 0x00, 0x03, 0x77 };
    *junk = 0;
    memcpy(s + n, g1, sizeof g1), n += sizeof g1, *junk += sizeof g1;
    n += make_packet(s + n, 100, 0, 20, 1);
    l = make_packet(tmp, 101, 2, 30, 2);
    tmp[15] ^= 0x40;                            /* one flipped bit: CRC fails */
    memcpy(s + n, tmp, l), n += l, *junk += l;
    memcpy(s + n, g2, sizeof g2), n += sizeof g2, *junk += sizeof g2;
    n += make_packet(s + n, 102, 5, 0, 3);
    n += make_packet(s + n, 103, 9, 200, 4);
    l = make_packet(tmp, 104, 12, 40, 5);
    memcpy(s + n, tmp, l / 2), n += l / 2, *junk += l / 2;
    return n;
}

static void expect_packets(uint16_t *got, int n)
{
    assert_int_equal(n, 3);
    assert_int_equal(got[0], 100);
    assert_int_equal(got[1], 102);
    assert_int_equal(got[2], 103);
}

static void test_framer_resync(void **state)
{
    static tp_framer f;
    static uint8_t s[4096], out[MBC_BS_MAX_PACKET];
    size_t junk, n = make_stream(s, &junk), room;
    uint16_t got[8];
    int k = 0, len;
    uint8_t *dst;
    (void)state;
    tp_framer_reset(&f);
    room = tp_framer_room(&f, &dst);
    assert_true(room >= n);
    memcpy(dst, s, n);
    tp_framer_commit(&f, n);
    while ((len = tp_framer_next(&f, out, sizeof out, 0)) > 0)
        got[k++] = seq_of(out);
    /* the bogus start before P2 (length 768) did not hold P2 and P3 back;
     * the truncated P4 is a plausible start: kept until more bytes come */
    assert_int_equal(k, 3);
    assert_int_equal(tp_framer_pending(&f), (size_t)(MBC_BS_PACKET_HEADER + 40 + MBC_BS_CRC_SIZE) / 2);
    while ((len = tp_framer_next(&f, out, sizeof out, 1)) > 0)
        got[k++] = seq_of(out);
    expect_packets(got, k);
    assert_int_equal(tp_framer_pending(&f), 0);
    assert_int_equal(f.skipped, junk);
}

/* Bytes arriving one at a time give the same packets (reassembly across
 * reads, as USB bulk transfers deliver them). */
static void test_framer_byte_by_byte(void **state)
{
    static tp_framer f;
    static uint8_t s[4096], out[MBC_BS_MAX_PACKET];
    size_t junk, n = make_stream(s, &junk), i;
    uint16_t got[8];
    int k = 0, len;
    (void)state;
    tp_framer_reset(&f);
    for (i = 0; i < n; i++) {
        uint8_t *dst;
        assert_true(tp_framer_room(&f, &dst) >= 1);
        *dst = s[i];
        tp_framer_commit(&f, 1);
        while ((len = tp_framer_next(&f, out, sizeof out, 0)) > 0)
            got[k++] = seq_of(out);
    }
    while ((len = tp_framer_next(&f, out, sizeof out, 1)) > 0)
        got[k++] = seq_of(out);
    expect_packets(got, k);
    assert_int_equal(f.skipped, junk);
}

static void test_file_regular(void **state)
{
    static uint8_t s[4096], out[MBC_BS_MAX_PACKET];
    char path[] = "/tmp/mbc_recv_tp_XXXXXX";
    size_t junk, n = make_stream(s, &junk);
    uint16_t got[8];
    int fd = mkstemp(path), k = 0, r;
    recv_err e;
    transport *t;
    (void)state;
    assert_true(fd >= 0);
    assert_int_equal(write(fd, s, n), (ssize_t)n);
    close(fd);
    t = tp_open_file(path, &e);
    assert_non_null(t);
    assert_non_null(strstr(t->name, path));
    while ((r = tp_read(t, out, sizeof out, -1)) > 0)
        got[k++] = seq_of(out);
    assert_int_equal(r, TP_EOF);
    expect_packets(got, k);
    assert_int_equal(t->stats.skipped, junk);
    assert_int_equal(t->stats.bytes, n);
    assert_int_equal(t->stats.packets, 3);
    assert_int_equal(tp_read(t, out, sizeof out, 0), TP_EOF);
    tp_close(t);
    unlink(path);
}

/* A pipe: nothing yet (timeout), half a packet (still a timeout: it waits
 * for the rest), the rest (the packet), then the writer closes (EOF). */
static void test_file_pipe(void **state)
{
    static uint8_t p[MBC_BS_MAX_PACKET], out[MBC_BS_MAX_PACKET];
    char path[64];
    int fds[2];
    size_t l = make_packet(p, 7, 3, 50, 9);
    recv_err e;
    transport *t;
    (void)state;
    assert_int_equal(pipe(fds), 0);
    snprintf(path, sizeof path, "/dev/fd/%d", fds[0]);
    t = tp_open_file(path, &e);
    assert_non_null(t);
    assert_int_equal(tp_read(t, out, sizeof out, 0), TP_TIMEOUT);
    assert_int_equal(tp_read(t, out, sizeof out, 20), TP_TIMEOUT);
    assert_int_equal(write(fds[1], p, l / 2), (ssize_t)(l / 2));
    assert_int_equal(tp_read(t, out, sizeof out, 0), TP_TIMEOUT);
    assert_int_equal(write(fds[1], p + l / 2, l - l / 2), (ssize_t)(l - l / 2));
    assert_int_equal(tp_read(t, out, sizeof out, -1), (int)l);
    assert_memory_equal(out, p, l);
    close(fds[1]);
    assert_int_equal(tp_read(t, out, sizeof out, -1), TP_EOF);
    assert_int_equal(t->stats.skipped, 0);
    tp_close(t);
    close(fds[0]);
}

static void test_file_missing(void **state)
{
    recv_err e;
    (void)state;
    assert_null(tp_open_file("/nonexistent/mbc/stream.mbc", &e));
    assert_int_equal(e.code, RECV_ENODEV);
    assert_non_null(strstr(e.msg, "/nonexistent/mbc/stream.mbc"));
    assert_non_null(strstr(e.msg, "No such file"));
}

static int udp_port(const transport *t)
{
    const char *c = strrchr(t->name, ':');
    return c ? atoi(c + 1) : 0;
}

/* Datagrams keep their boundaries: two packets, an oversize datagram in
 * between (dropped, counted) and two packets glued into one datagram
 * (handed out as sent: one unit the decoder will reject). */
static void test_udp_loopback(void **state)
{
    static uint8_t a[MBC_BS_MAX_PACKET], b[MBC_BS_MAX_PACKET], big[1500], two[2 * MBC_BS_MAX_PACKET];
    static uint8_t out[MBC_BS_MAX_PACKET];
    size_t la = make_packet(a, 1, 0, 10, 1), lb = make_packet(b, 2, 1, 300, 2);
    struct sockaddr_in to;
    recv_err e;
    transport *t = tp_open_udp("127.0.0.1:0", &e);
    int fd;
    (void)state;
    assert_non_null(t);
    assert_non_null(strstr(t->name, "udp 127.0.0.1:"));
    assert_true(udp_port(t) > 0);
    assert_int_equal(tp_read(t, out, sizeof out, 0), TP_TIMEOUT);
    fd = socket(AF_INET, SOCK_DGRAM, 0);
    assert_true(fd >= 0);
    memset(&to, 0, sizeof to);
    to.sin_family = AF_INET;
    to.sin_port = htons((uint16_t)udp_port(t));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    memset(big, 0xB1, sizeof big);
    memcpy(two, a, la);
    memcpy(two + la, b, lb);
    assert_int_equal(sendto(fd, a, la, 0, (struct sockaddr *)&to, sizeof to), (ssize_t)la);
    assert_int_equal(sendto(fd, big, sizeof big, 0, (struct sockaddr *)&to, sizeof to), (ssize_t)sizeof big);
    assert_int_equal(sendto(fd, b, lb, 0, (struct sockaddr *)&to, sizeof to), (ssize_t)lb);
    assert_int_equal(sendto(fd, two, la + lb, 0, (struct sockaddr *)&to, sizeof to), (ssize_t)(la + lb));
    assert_int_equal(tp_read(t, out, sizeof out, -1), (int)la);
    assert_memory_equal(out, a, la);
    assert_int_equal(tp_read(t, out, sizeof out, -1), (int)lb);
    assert_memory_equal(out, b, lb);
    assert_int_equal(tp_read(t, out, sizeof out, -1), (int)(la + lb));
    assert_int_equal(tp_read(t, out, sizeof out, 0), TP_TIMEOUT);
    assert_int_equal(t->stats.oversize, 1);
    assert_int_equal(t->stats.packets, 3);
    close(fd);
    tp_close(t);
}

static void test_udp_errors(void **state)
{
    recv_err e;
    transport *t, *t2;
    char spec[64];
    (void)state;
    assert_null(tp_open_udp("127.0.0.1:99999", &e));
    assert_int_equal(e.code, RECV_EUSAGE);
    assert_non_null(strstr(e.msg, "--udp 127.0.0.1:99999"));
    assert_null(tp_open_udp("localhost:http", &e));
    assert_int_equal(e.code, RECV_EUSAGE);
    assert_null(tp_open_udp("[::1:5000", &e));
    assert_int_equal(e.code, RECV_EUSAGE);
    /* the same port twice: the second bind fails, and says so */
    t = tp_open_udp("127.0.0.1:0", &e);
    assert_non_null(t);
    snprintf(spec, sizeof spec, "127.0.0.1:%d", udp_port(t));
    t2 = tp_open_udp(spec, &e);
    assert_null(t2);
    assert_int_equal(e.code, RECV_EBUSY);
    assert_non_null(strstr(e.msg, "cannot bind"));
    assert_non_null(strstr(e.msg, spec));
    tp_close(t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_framer_resync),
        cmocka_unit_test(test_framer_byte_by_byte),
        cmocka_unit_test(test_file_regular),
        cmocka_unit_test(test_file_pipe),
        cmocka_unit_test(test_file_missing),
        cmocka_unit_test(test_udp_loopback),
        cmocka_unit_test(test_udp_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
