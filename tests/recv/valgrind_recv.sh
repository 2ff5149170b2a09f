#!/bin/sh
# mbc-recv itself under valgrind (memcheck, the project's settings and
# suppression files): a file to Y4M + framebuffer file + PNG, a lossy pipe
# with garbage, UDP ended by SIGINT, the USB and GPIO failure paths, a USB
# wait ended by SIGINT and, under Xvfb, the SDL window: no invalid access,
# no uninitialised value, no leak. valgrind exits 99 on any error.
. "$(dirname "$0")/_common.sh"
command -v valgrind >/dev/null || skip "valgrind absent"
make_streams
VG="valgrind --error-exitcode=99 --leak-check=full --show-leak-kinds=all --errors-for-leak-kinds=all -q
    --child-silent-after-fork=yes --suppressions=$ROOT/ports/linux/osmesa.supp --suppressions=$ROOT/ports/linux/sdl.supp"

check() {   # name expected-exit
    [ "$2" = "$3" ] || { cat "$W/$1.log"; fail "$1: exit $3 under valgrind, expected $2"; }
    ok "$1: valgrind-clean (exit $3)"
}

python3 -c "open('$W/fb.raw', 'wb').write(bytes(200 * 160 * 4))" 2>/dev/null || head -c $((200 * 160 * 4)) /dev/zero > "$W/fb.raw"
$VG "$RECV" "$MODEL" "$W/short.mbc" --no-pace --quiet -o "$W/v.y4m" --fb "$W/fb.raw" --fb-geometry 200x160x32 \
    --last-png "$W/v.png" --png-dir "$W/pngs" 2>"$W/file.log"
check file 0 $?
"$SEND" "$W/long.mbc" --out - --loss 10 --seed 2 --garbage 10 --quiet |
    $VG "$RECV" "$MODEL" - --no-pace --quiet --frames 300 2>"$W/pipe.log"
check pipe 0 $?

$VG "$RECV" "$MODEL" --udp 127.0.0.1:0 --no-pace 2>"$W/udp.log" &
pid=$!
PIDS="$pid"
wait_for "$W/udp.log" "reading udp 127.0.0.1:" 60 "$pid"
port=$(sed -n 's/.*reading udp 127\.0\.0\.1:\([0-9]*\).*/\1/p' "$W/udp.log")
"$SEND" "$W/short.mbc" --udp "127.0.0.1:$port" --loss 10 --seed 1 --quiet
kill -INT "$pid"
wait "$pid"
rc=$?
PIDS=""
check udp-sigint 0 $rc

$VG "$RECV" "$MODEL" --usb 0000:0000 2>"$W/usb.log"
check usb-no-device 3 $?
$VG "$RECV" "$MODEL" "$W/short.mbc" --gpio-chip mbc-no-such-chip --gpio-led 3 --gpio-button 4 2>"$W/gpio.log"
check gpio-no-chip 3 $?
$VG "$RECV" "$MODEL" --usb 0000:0000 --usb-wait 2>"$W/usbw.log" &
pid=$!
PIDS="$pid"
wait_for "$W/usbw.log" "reading usb" 60 "$pid"
kill -INT "$pid"
wait "$pid"
rc=$?
PIDS=""
check usb-wait-sigint 0 $rc

command -v Xvfb >/dev/null || skip "Xvfb absent: the window part is left out"
Xvfb -displayfd 3 -screen 0 352x288x24 -nolisten tcp 3>"$W/display" 2>"$W/xvfb.log" &
xpid=$!
PIDS="$xpid"
wait_for "$W/display" "[0-9]" 20 "$xpid"
DISPLAY=":$(head -n 1 "$W/display")" $VG "$RECV" "$MODEL" "$W/short.mbc" --no-pace --sdl --hold 2>"$W/sdl.log" &
pid=$!
PIDS="$xpid $pid"
wait_for "$W/sdl.log" "holding the picture" 120 "$pid"
kill -INT "$pid"
wait "$pid"
rc=$?
PIDS="$xpid"
check sdl-window 0 $rc
