#!/bin/sh
# Failure paths through the real libraries: libusb (no device matching
# VID:PID or bus/address: the message lists what is there; bad specs),
# libgpiod (no such chip, not a chip, bad line specs), the framebuffer
# (absent, not a framebuffer, file without geometry) and the options.
# Each: the specific message and exit code (3 no device, 2 usage).
. "$(dirname "$0")/_common.sh"
make_streams

expect() {   # exit-code message args...
    code=$1 msg=$2
    shift 2
    "$RECV" "$MODEL" "$@" >"$W/out" 2>"$W/err"
    rc=$?
    [ $rc -eq "$code" ] || { cat "$W/err"; fail "mbc-recv $*: exit $rc, expected $code"; }
    grep -qF -- "$msg" "$W/err" || { cat "$W/err"; fail "mbc-recv $*: no '$msg'"; }
    ok "$* -> exit $code: $msg"
}

expect 3 "usb 0000:0000: no USB device matches 0000:0000 (--usb)" --usb 0000:0000
grep -Eq "devices present:|no USB devices at all" "$W/err" || fail "no list of the USB devices present"
expect 3 "no USB device matches 255/127" --usb 255/127 --usb-iface 1 --usb-ep 0x82
expect 2 "--usb 12345:1: expected VID:PID in hex" --usb 12345:1
expect 2 "--usb-ep 0x02: expected an IN endpoint address" --usb 1234:5678 --usb-ep 0x02
expect 3 "GPIO chip 'mbc-no-such-chip' (--gpio-chip): no such chip" "$W/short.mbc" --gpio-chip mbc-no-such-chip --gpio-led 3
grep -Eq "chips present:|no GPIO chips on this system" "$W/err" || fail "no list of the GPIO chips present"
# the default chip, where the machine has none (boards have one)
[ -e /dev/gpiochip0 ] || expect 3 "GPIO chip 'gpiochip0' (--gpio-chip): no such chip" "$W/short.mbc" --gpio-strobe 4
expect 3 "GPIO chip '/dev/null' (--gpio-chip): not a GPIO character device" "$W/short.mbc" --gpio-chip /dev/null --gpio-button 17
expect 2 "--gpio-led '-1': expected a line offset (0..65535) or a line name" "$W/short.mbc" --gpio-led -1
expect 2 "--gpio-button '99999'" "$W/short.mbc" --gpio-button 99999
expect 3 "--fb /dev/fb-mbc-none: no such framebuffer" "$W/short.mbc" --fb /dev/fb-mbc-none
expect 3 "--fb /dev/null: not a framebuffer" "$W/short.mbc" --fb /dev/null
expect 2 "give its layout with --fb-geometry WxHxBPP" "$W/short.mbc" --fb "$W/short.mbc"
expect 3 "cannot open the input stream" "$W/no-such-stream.mbc"
expect 2 "give exactly one input" "$W/short.mbc" --udp 127.0.0.1:0
expect 2 "--udp 127.0.0.1:70000: expected [HOST:]PORT" --udp 127.0.0.1:70000
"$RECV" --help | grep -q "Exit codes:" || fail "--help"
ok "--help"
