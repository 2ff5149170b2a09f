/* mbc-recv's GPIO signals (ports/linux/gpio.c) against the real libgpiod
 * v1: line specs, a chip that does not exist (the message names it and
 * lists the chips there are), a device that is not a GPIO chip, bad line
 * specs (rejected before any chip is opened), the button's debouncer, and,
 * where the machine has a GPIO chip, an offset beyond its lines. */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <gpiod.h>
#include <stdio.h>
#include <string.h>

#include "gpio.h"

static void test_parse_line(void **state)
{
    long off = -1;
    (void)state;
    assert_int_equal(gpio_parse_line("17", &off), 1);
    assert_int_equal(off, 17);
    assert_int_equal(gpio_parse_line("0", &off), 1);
    assert_int_equal(off, 0);
    assert_int_equal(gpio_parse_line("65535", &off), 1);
    assert_int_equal(gpio_parse_line("GPIO17", &off), 0);
    assert_int_equal(gpio_parse_line("LED_GREEN", &off), 0);
    assert_int_equal(gpio_parse_line("", &off), -1);
    assert_int_equal(gpio_parse_line(NULL, &off), -1);
    assert_int_equal(gpio_parse_line("-1", &off), -1);
    assert_int_equal(gpio_parse_line("+3", &off), -1);
    assert_int_equal(gpio_parse_line("65536", &off), -1);
    assert_int_equal(gpio_parse_line("99999999999", &off), -1);
    assert_int_equal(gpio_parse_line("a b", &off), -1);
}

static void test_nothing_configured(void **state)
{
    gpio_config c;
    gpio_ctx *g = (gpio_ctx *)&c;
    recv_err e;
    (void)state;
    memset(&c, 0, sizeof c);
    assert_int_equal(gpio_open(&g, &c, &e), RECV_OK);
    assert_null(g);
    /* the calls of the receiver loop accept "no GPIO" */
    gpio_frame(NULL);
    gpio_link(NULL, 1);
    assert_int_equal(gpio_button_poll(NULL, 0), 0);
    assert_null(gpio_button_mode(NULL));
    gpio_close(NULL);
}

static void test_no_chip(void **state)
{
    gpio_config c;
    gpio_ctx *g;
    recv_err e;
    (void)state;
    memset(&c, 0, sizeof c);
    c.chip = "mbc-no-such-chip";
    c.led = "3";
    assert_int_equal(gpio_open(&g, &c, &e), RECV_ENODEV);
    assert_null(g);
    assert_non_null(strstr(e.msg, "GPIO chip 'mbc-no-such-chip' (--gpio-chip): no such chip"));
    assert_true(strstr(e.msg, "chips present:") != NULL || strstr(e.msg, "no GPIO chips on this system") != NULL);
    /* a path that does not exist */
    c.chip = "/dev/gpiochip-mbc-test";
    assert_int_equal(gpio_open(&g, &c, &e), RECV_ENODEV);
    assert_non_null(strstr(e.msg, "'/dev/gpiochip-mbc-test'"));
    /* something that exists but is no GPIO chip */
    c.chip = "/dev/null";
    c.led = NULL;
    c.button = "BUTTON";
    assert_int_equal(gpio_open(&g, &c, &e), RECV_ENODEV);
    assert_non_null(strstr(e.msg, "GPIO chip '/dev/null' (--gpio-chip): not a GPIO character device"));
}

static void test_bad_line_spec(void **state)
{
    gpio_config c;
    gpio_ctx *g;
    recv_err e;
    (void)state;
    memset(&c, 0, sizeof c);
    c.chip = "mbc-no-such-chip";
    c.led = "-1";
    assert_int_equal(gpio_open(&g, &c, &e), RECV_EUSAGE);
    assert_non_null(strstr(e.msg, "--gpio-led '-1': expected a line offset (0..65535) or a line name"));
    c.led = NULL;
    c.strobe = "70000";
    assert_int_equal(gpio_open(&g, &c, &e), RECV_EUSAGE);
    assert_non_null(strstr(e.msg, "--gpio-strobe '70000'"));
    c.strobe = NULL;
    c.button = "";
    assert_int_equal(gpio_open(&g, &c, &e), RECV_EUSAGE);
    assert_non_null(strstr(e.msg, "--gpio-button ''"));
}

/* Edge sequences as a bouncing contact gives them (times in ms). */
static void test_debounce(void **state)
{
    int64_t last = INT64_MIN / 2;
    int presses = 0;
    (void)state;
    /* a press that bounces for 3 ms, held 200 ms, a release that bounces */
    presses += gpio_debounce(&last, 30, 1, 1000);
    presses += gpio_debounce(&last, 30, 0, 1001);
    presses += gpio_debounce(&last, 30, 1, 1002);
    presses += gpio_debounce(&last, 30, 0, 1203);
    presses += gpio_debounce(&last, 30, 1, 1204);
    presses += gpio_debounce(&last, 30, 0, 1206);
    assert_int_equal(presses, 1);
    /* the next real press, later: counted */
    assert_int_equal(gpio_debounce(&last, 30, 1, 1500), 1);
    assert_int_equal(gpio_debounce(&last, 30, 0, 1600), 0);
    /* a press right after the release (inside the debounce time): ignored */
    assert_int_equal(gpio_debounce(&last, 30, 1, 1610), 0);
    /* a release edge is never a press */
    assert_int_equal(gpio_debounce(&last, 30, 0, 5000), 0);
    assert_int_equal(gpio_debounce(&last, 30, 1, 5030), 1);
}

/* An offset past the chip's last line: needs a chip (real hardware). */
static void test_offset_out_of_range(void **state)
{
    struct gpiod_chip *chip = gpiod_chip_open_lookup("gpiochip0");
    gpio_config c;
    gpio_ctx *g;
    recv_err e;
    char want[128];
    unsigned n;
    (void)state;
    if (!chip) {
        printf("    no gpiochip0 on this machine (and gpio-sim cannot load): skipped\n");
        skip();
    }
    n = gpiod_chip_num_lines(chip);
    gpiod_chip_close(chip);
    memset(&c, 0, sizeof c);
    c.chip = "gpiochip0";
    c.led = "65535";
    assert_int_equal(gpio_open(&g, &c, &e), RECV_ENODEV);
    snprintf(want, sizeof want, "--gpio-led 65535: line offset out of range: chip gpiochip0");
    assert_non_null(strstr(e.msg, want));
    snprintf(want, sizeof want, "has %u lines (0..%u)", n, n - 1);
    assert_non_null(strstr(e.msg, want));
    c.led = "mbc-no-such-line";
    assert_int_equal(gpio_open(&g, &c, &e), RECV_ENODEV);
    assert_non_null(strstr(e.msg, "no line of that name on chip gpiochip0"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse_line),
        cmocka_unit_test(test_nothing_configured),
        cmocka_unit_test(test_no_chip),
        cmocka_unit_test(test_bad_line_spec),
        cmocka_unit_test(test_debounce),
        cmocka_unit_test(test_offset_out_of_range),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
