/* GPIO signals of mbc-recv (libgpiod v1, the character-device API):
 *   strobe  output, one pulse (or one toggle) per rendered frame: "frame ready"
 *   led     output, on while packets arrive, off after the link timeout
 *   button  input, a demo button that cycles through the model's FEPs;
 *           debounced, edge-triggered from line events (or by polling the
 *           value where the chip cannot deliver events)
 * All lines live on one chip, given by name ("gpiochip0"), path
 * ("/dev/gpiochip0"), label ("pinctrl-bcm2835") or number; a line by its
 * offset ("17") or its name ("GPIO17"). Wiring: docs/hardware.md. */
#ifndef MBC_GPIO_H
#define MBC_GPIO_H

#include <stdint.h>

#include "recv_error.h"

typedef struct gpio_config {
    const char *chip;               /* NULL: "gpiochip0" */
    const char *strobe, *led, *button;  /* line offset or name; NULL: not used */
    int strobe_toggle;              /* 1: toggle per frame (a square wave at fps / 2) */
    int button_active_high;         /* 0: pressed = low, with the pull-up on (button to ground) */
    unsigned debounce_ms;           /* 0: 30 ms */
} gpio_config;

typedef struct gpio_ctx gpio_ctx;

/* Line spec: 1 = an offset (*offset set), 0 = a line name, -1 = neither
 * (empty, a sign, blanks, or an offset beyond 65535). */
int gpio_parse_line(const char *spec, long *offset);

/* Open the chip and request the configured lines (consumer "mbc-recv").
 * *out is NULL (and RECV_OK returned) when no line is configured. Errors:
 * RECV_ENODEV (no such chip, line name or offset), RECV_EACCESS,
 * RECV_EBUSY (line in use: the message names its consumer), RECV_EUSAGE. */
int gpio_open(gpio_ctx **out, const gpio_config *c, recv_err *e);
void gpio_frame(gpio_ctx *g);               /* a frame was rendered */
void gpio_link(gpio_ctx *g, int up);        /* link state for the LED */
/* Debounced presses since the last call (now_ms: CLOCK_MONOTONIC ms). */
int gpio_button_poll(gpio_ctx *g, int64_t now_ms);
/* The debouncer (exposed for tests): an edge at t_ms to the pressed
 * (pressed = 1) or released level; 1 when it is a press, i.e. it comes
 * at least debounce_ms after the previous edge of either kind. */
int gpio_debounce(int64_t *last_edge_ms, unsigned debounce_ms, int pressed, int64_t t_ms);
/* "line events" / "polling" / NULL (no button). */
const char *gpio_button_mode(const gpio_ctx *g);
void gpio_close(gpio_ctx *g);               /* LED off, lines released; NULL ok */

#endif
