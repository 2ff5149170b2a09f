/* GPIO signals through libgpiod v1 (gpio.h). */
#define _DEFAULT_SOURCE
#include "gpio.h"

#include <errno.h>
#include <gpiod.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CONSUMER "mbc-recv"

struct gpio_ctx {
    struct gpiod_chip *chip;
    struct gpiod_line *strobe, *led, *button;
    int strobe_toggle, strobe_value, led_value;
    int button_events;              /* 1: line events, 0: polling the value */
    int button_raw;                 /* last value seen (polling) */
    int64_t last_edge_ms;
    unsigned debounce_ms;
    char chip_desc[96];             /* "gpiochip0 [pinctrl-bcm2835]" */
};

int gpio_parse_line(const char *spec, long *offset)
{
    size_t n = spec ? strlen(spec) : 0;
    if (n == 0 || spec[0] == '-' || spec[0] == '+' || strpbrk(spec, " \t\n"))
        return -1;
    if (strspn(spec, "0123456789") == n) {
        if (n > 5 || atol(spec) > 65535)
            return -1;
        *offset = atol(spec);
        return 1;
    }
    return 0;
}

/* The chips that ARE there, for a "not found" message. */
static void list_chips(recv_err *e)
{
    struct gpiod_chip_iter *it = gpiod_chip_iter_new();
    struct gpiod_chip *c;
    int n = 0;
    if (it) {
        gpiod_foreach_chip(it, c) {
            recv_err_append(e, "%s %s [%s] (%u lines)", n ? "," : "\n  chips present:", gpiod_chip_name(c),
                            gpiod_chip_label(c), gpiod_chip_num_lines(c));
            n++;
        }
        gpiod_chip_iter_free(it);
    }
    if (n == 0)
        recv_err_append(e, "\n  no GPIO chips on this system (no /dev/gpiochip*): gpiodetect lists them on a board");
}

static int open_chip(gpio_ctx *g, const char *desc, recv_err *e)
{
    int err;
    g->chip = gpiod_chip_open_lookup(desc);
    if (g->chip) {
        snprintf(g->chip_desc, sizeof g->chip_desc, "%s [%s]", gpiod_chip_name(g->chip), gpiod_chip_label(g->chip));
        return RECV_OK;
    }
    err = errno;
    if (err == EACCES || err == EPERM)
        return recv_err_set(e, RECV_EACCESS,
                            "GPIO chip '%s' (--gpio-chip): permission denied: add yourself to the group that "
                            "owns /dev/gpiochip* (Debian/Raspberry Pi OS: gpio; sudo usermod -aG gpio $USER) or "
                            "add a udev rule: SUBSYSTEM==\"gpio\", KERNEL==\"gpiochip*\", GROUP=\"gpio\", MODE=\"0660\"",
                            desc);
    if (err == ENOENT || err == ENODEV || err == ENXIO) {
        recv_err_set(e, RECV_ENODEV, "GPIO chip '%s' (--gpio-chip): no such chip (by name, path, label or number)",
                     desc);
        list_chips(e);
        return RECV_ENODEV;
    }
    if (err == ENOTTY || err == EINVAL) {
        recv_err_set(e, RECV_ENODEV, "GPIO chip '%s' (--gpio-chip): not a GPIO character device", desc);
        list_chips(e);
        return RECV_ENODEV;
    }
    return recv_err_set(e, RECV_EIO, "GPIO chip '%s' (--gpio-chip): cannot open: %s", desc, strerror(err));
}

static struct gpiod_line *find_line(gpio_ctx *g, const char *what, const char *spec, recv_err *e)
{
    long off = 0;
    struct gpiod_line *l;
    int kind = gpio_parse_line(spec, &off);
    unsigned nl = gpiod_chip_num_lines(g->chip);
    if (kind < 0) {
        recv_err_set(e, RECV_EUSAGE, "--gpio-%s '%s': expected a line offset (0..%u on %s) or a line name", what,
                     spec, nl ? nl - 1 : 0, g->chip_desc);
        return NULL;
    }
    if (kind == 1) {
        if ((unsigned long)off >= nl) {
            recv_err_set(e, RECV_ENODEV, "--gpio-%s %ld: line offset out of range: chip %s has %u lines (0..%u)",
                         what, off, g->chip_desc, nl, nl ? nl - 1 : 0);
            return NULL;
        }
        l = gpiod_chip_get_line(g->chip, (unsigned)off);
    } else {
        l = gpiod_chip_find_line(g->chip, spec);
        if (!l) {
            recv_err_set(e, RECV_ENODEV, "--gpio-%s '%s': no line of that name on chip %s (gpioinfo %s lists them)",
                         what, spec, g->chip_desc, gpiod_chip_name(g->chip));
            return NULL;
        }
    }
    if (!l)
        recv_err_set(e, RECV_EIO, "--gpio-%s %s: cannot get the line on chip %s: %s", what, spec, g->chip_desc,
                     strerror(errno));
    return l;
}

static int request_fail(gpio_ctx *g, struct gpiod_line *l, const char *what, const char *spec, recv_err *e)
{
    int err = errno;
    if (err == EBUSY) {
        const char *who = NULL;
        if (gpiod_line_update(l) == 0)
            who = gpiod_line_consumer(l);
        return recv_err_set(e, RECV_EBUSY, "--gpio-%s %s: line %u of chip %s is busy: used by '%s'", what, spec,
                            gpiod_line_offset(l), g->chip_desc, who ? who : "another program or driver");
    }
    return recv_err_set(e, err == EACCES || err == EPERM ? RECV_EACCESS : RECV_EIO,
                        "--gpio-%s %s: cannot request line %u of chip %s: %s", what, spec, gpiod_line_offset(l),
                        g->chip_desc, strerror(err));
}

static int open_output(gpio_ctx *g, struct gpiod_line **out, const char *what, const char *spec, recv_err *e)
{
    struct gpiod_line *l = find_line(g, what, spec, e);
    if (!l)
        return e->code;
    if (gpiod_line_request_output(l, CONSUMER, 0) != 0)
        return request_fail(g, l, what, spec, e);
    *out = l;
    return RECV_OK;
}

static int open_button(gpio_ctx *g, const gpio_config *c, recv_err *e)
{
    struct gpiod_line *l = find_line(g, "button", c->button, e);
    int flags = c->button_active_high ? 0 : GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW | GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP;
    if (!l)
        return e->code;
    /* both edges: the event type then follows the logical level */
    if (gpiod_line_request_both_edges_events_flags(l, CONSUMER, flags) == 0 ||
        (errno == EINVAL && gpiod_line_request_both_edges_events_flags(
                                l, CONSUMER, flags & ~GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP) == 0)) {
        g->button_events = 1;
    } else if (errno == EBUSY || errno == EACCES || errno == EPERM) {
        return request_fail(g, l, "button", c->button, e);
    } else if (gpiod_line_request_input_flags(l, CONSUMER, flags) != 0 &&
               gpiod_line_request_input_flags(l, CONSUMER, flags & ~GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP) != 0) {
        return request_fail(g, l, "button", c->button, e);
    } else {
        g->button_events = 0;       /* no interrupt on this line: poll its value */
        g->button_raw = gpiod_line_get_value(l) == 1;
    }
    g->button = l;
    return RECV_OK;
}

/* Line specs are checked before any chip is touched: a typo is a usage
 * error whatever the hardware. */
static int check_spec(const char *what, const char *spec, recv_err *e)
{
    long off;
    if (spec && gpio_parse_line(spec, &off) < 0)
        return recv_err_set(e, RECV_EUSAGE, "--gpio-%s '%s': expected a line offset (0..65535) or a line name", what,
                            spec);
    return RECV_OK;
}

int gpio_open(gpio_ctx **out, const gpio_config *c, recv_err *e)
{
    gpio_ctx *g;
    int rc;
    *out = NULL;
    recv_err_clear(e);
    if (!c->strobe && !c->led && !c->button)
        return RECV_OK;
    if ((rc = check_spec("strobe", c->strobe, e)) != RECV_OK || (rc = check_spec("led", c->led, e)) != RECV_OK ||
        (rc = check_spec("button", c->button, e)) != RECV_OK)
        return rc;
    if (!(g = calloc(1, sizeof *g)))
        return recv_err_set(e, RECV_EIO, "GPIO: out of memory");
    g->strobe_toggle = c->strobe_toggle;
    g->debounce_ms = c->debounce_ms ? c->debounce_ms : 30;
    g->last_edge_ms = INT64_MIN / 2;
    if ((rc = open_chip(g, c->chip ? c->chip : "gpiochip0", e)) != RECV_OK ||
        (c->strobe && (rc = open_output(g, &g->strobe, "strobe", c->strobe, e)) != RECV_OK) ||
        (c->led && (rc = open_output(g, &g->led, "led", c->led, e)) != RECV_OK) ||
        (c->button && (rc = open_button(g, c, e)) != RECV_OK)) {
        gpio_close(g);
        return rc;
    }
    *out = g;
    return RECV_OK;
}

void gpio_frame(gpio_ctx *g)
{
    if (!g || !g->strobe)
        return;
    if (g->strobe_toggle) {
        g->strobe_value ^= 1;
        (void)gpiod_line_set_value(g->strobe, g->strobe_value);
    } else {
        /* two ioctls: a pulse of a few microseconds, enough for an
         * edge-triggered input or a logic analyser */
        (void)gpiod_line_set_value(g->strobe, 1);
        (void)gpiod_line_set_value(g->strobe, 0);
    }
}

void gpio_link(gpio_ctx *g, int up)
{
    if (!g || !g->led || g->led_value == !!up)
        return;
    g->led_value = !!up;
    (void)gpiod_line_set_value(g->led, g->led_value);
}

/* A press counts when the line goes to "pressed" after at least
 * debounce_ms without any edge: contact bounce (at the press and at the
 * release) comes in bursts shorter than that. */
int gpio_debounce(int64_t *last_edge_ms, unsigned debounce_ms, int pressed, int64_t t_ms)
{
    int quiet = t_ms - *last_edge_ms >= (int64_t)debounce_ms;
    *last_edge_ms = t_ms;
    return pressed && quiet;
}

static int edge(gpio_ctx *g, int pressed, int64_t t_ms)
{
    return gpio_debounce(&g->last_edge_ms, g->debounce_ms, pressed, t_ms);
}

int gpio_button_poll(gpio_ctx *g, int64_t now_ms)
{
    int presses = 0;
    if (!g || !g->button)
        return 0;
    if (g->button_events) {
        struct timespec zero = { 0, 0 };
        struct gpiod_line_event ev;
        while (gpiod_line_event_wait(g->button, &zero) == 1 && gpiod_line_event_read(g->button, &ev) == 0)
            presses += edge(g, ev.event_type == GPIOD_LINE_EVENT_RISING_EDGE,
                            (int64_t)ev.ts.tv_sec * 1000 + ev.ts.tv_nsec / 1000000);
    } else {
        int v = gpiod_line_get_value(g->button) == 1;
        if (v != g->button_raw) {
            g->button_raw = v;
            presses += edge(g, v, now_ms);
        }
    }
    return presses;
}

const char *gpio_button_mode(const gpio_ctx *g)
{
    if (!g || !g->button)
        return NULL;
    return g->button_events ? "line events" : "polling";
}

void gpio_close(gpio_ctx *g)
{
    if (!g)
        return;
    if (g->led) {
        (void)gpiod_line_set_value(g->led, 0);
        gpiod_line_release(g->led);
    }
    if (g->strobe) {
        (void)gpiod_line_set_value(g->strobe, 0);
        gpiod_line_release(g->strobe);
    }
    if (g->button)
        gpiod_line_release(g->button);
    if (g->chip)
        gpiod_chip_close(g->chip);
    free(g);
}
