#!/bin/sh
# Clean shutdown: SIGINT / SIGTERM to a paced receiver waiting on UDP, to
# one playing a file at the frame rate, and to one waiting for a USB device
# (--usb-wait): exit 0, the summary line, nothing left behind.
. "$(dirname "$0")/_common.sh"
make_streams

run_and_signal() {   # name signal args...
    name=$1 sig=$2
    shift 2
    "$RECV" "$MODEL" "$@" 2>"$W/$name.log" &
    pid=$!
    PIDS="$pid"
    wait_for "$W/$name.log" "${READY:-reading}" 20 "$pid"
    kill -"$sig" "$pid"
    wait "$pid"
    rc=$?
    PIDS=""
    cat "$W/$name.log"
    [ $rc -eq 0 ] || fail "$name: exit $rc after SIG$sig"
    grep -q "mbc-recv: summary: stopped by SIG$sig, " "$W/$name.log" || fail "$name: no summary line after SIG$sig"
    ok "$name: SIG$sig -> exit 0 with the summary"
}

run_and_signal udp-idle INT --udp 127.0.0.1:0
run_and_signal udp-idle-term TERM --udp 127.0.0.1:0 --quiet
# a file played in real time (60 s): stopped after its first status line
READY="mbc-recv: [0-9.]* s |" run_and_signal file-paced INT "$W/long.mbc" -o "$W/p.y4m"
[ "$(y4m_frames "$W/p.y4m")" -gt 0 ] || fail "file-paced: no frames written before SIGINT"
READY="waiting for it (--usb-wait)" run_and_signal usb-wait INT --usb 0000:0000 --usb-wait
