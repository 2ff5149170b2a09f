#!/bin/sh
# The SDL2 window under a virtual X server (Xvfb): mbc-recv shows the
# decoded head (--hold keeps the last picture up); a screenshot of the
# whole screen (the window fills it) has skin-coloured pixels in the
# middle and the decoder's background (38, 42, 52) in the corners; then
# SIGINT closes the window cleanly (exit 0, the summary).
. "$(dirname "$0")/_common.sh"
for t in Xvfb xwd convert; do command -v $t >/dev/null || skip "$t absent"; done
make_streams

# Xvfb picks a free display and writes its number to fd 3
Xvfb -displayfd 3 -screen 0 352x288x24 -nolisten tcp 3>"$W/display" 2>"$W/xvfb.log" &
xpid=$!
PIDS="$xpid"
wait_for "$W/display" "[0-9]" 20 "$xpid"
export DISPLAY=":$(head -n 1 "$W/display")"

"$RECV" "$MODEL" "$W/short.mbc" --no-pace --sdl --sdl-scale 2 --hold 2>"$W/recv.log" &
rpid=$!
PIDS="$xpid $rpid"
wait_for "$W/recv.log" "holding the picture" 30 "$rpid"

# the picture is redrawn at the frame rate: retry the screenshot until it
# shows the head (a condition, not a time limit on the program)
i=0
while :; do
    xwd -root -silent > "$W/shot.xwd" 2>/dev/null && convert "$W/shot.xwd" "$W/shot.png" 2>/dev/null &&
        centre=$(convert "$W/shot.png" -format '%[fx:int(255*p{176,150}.r)] %[fx:int(255*p{176,150}.g)] %[fx:int(255*p{176,150}.b)]' info:) &&
        set -- $centre && [ "$1" -gt $(($3 + 30)) ] && [ "$1" -gt 120 ] && break
    i=$((i + 1))
    [ $i -lt 100 ] || fail "no head in the middle of the screen (centre pixel: ${centre:-none})"
    sleep 0.1
done
ok "skin-coloured centre pixel: $centre"
for xy in 2,2 349,2 2,285 349,285; do
    px=$(convert "$W/shot.png" -format "%[fx:int(255*p{$xy}.r)] %[fx:int(255*p{$xy}.g)] %[fx:int(255*p{$xy}.b)]" info:)
    [ "$px" = "38 42 52" ] || fail "corner $xy is '$px', not the background 38 42 52"
done
ok "the four corners show the background (38, 42, 52)"

kill -INT "$rpid"
wait "$rpid"
rc=$?
PIDS="$xpid"
cat "$W/recv.log"
[ $rc -eq 0 ] || fail "mbc-recv exit $rc after SIGINT"
grep -q "summary: stopped by SIGINT" "$W/recv.log" || fail "no summary after SIGINT"
ok "SIGINT closes the window: exit 0 with the summary"
