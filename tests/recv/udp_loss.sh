#!/bin/sh
# UDP end to end on loopback: mbc-send (10 % loss) -> mbc-recv. The
# receiver reports the losses its sequence numbers show (all drops between
# two delivered packets), renders the stream's frames, decodes exactly the
# delivered packets, its final frame equals the lossless decode's (every
# loss lies before a refresh point it got), and SIGINT ends it cleanly:
# exit 0 and the summary.
. "$(dirname "$0")/_common.sh"
make_streams
"$DEC" "$MODEL" "$W/long.mbc" -o "$W/ref.y4m" 2>/dev/null || fail "mbc-dec"
N=$(y4m_frames "$W/ref.y4m")
seed=$(seed_restored_by_refresh "$W/long.mbc" 1 10) || fail "no seed found whose losses a refresh point repairs"

"$RECV" "$MODEL" --udp 127.0.0.1:0 --no-pace --frames "$N" -o "$W/udp.y4m" 2>"$W/recv.log" &
rpid=$!
PIDS="$rpid"
wait_for "$W/recv.log" "reading udp 127.0.0.1:" 20 "$rpid"
port=$(sed -n 's/.*reading udp 127\.0\.0\.1:\([0-9]*\).*/\1/p' "$W/recv.log")
"$SEND" "$W/long.mbc" --udp "127.0.0.1:$port" --loss 10 --seed "$seed" 2>"$W/send.log" || fail "mbc-send"
# every datagram is in the receiver's socket now; SIGINT = end of input (--no-pace)
kill -INT "$rpid"
wait "$rpid"
rc=$?
PIDS=""
cat "$W/send.log" "$W/recv.log"
[ $rc -eq 0 ] || fail "mbc-recv exit $rc after SIGINT"
grep -q "summary: stopped by SIGINT" "$W/recv.log" || fail "no summary line after SIGINT"
lost=$(summary_field "$W/recv.log" lost)
[ "$lost" -gt 0 ] && [ "$lost" = "$(send_between "$W/send.log")" ] || fail "lost $lost, the sender dropped $(send_between "$W/send.log") between sent packets"
[ "$(frames_of_summary "$W/recv.log")" = "$N" ] && [ "$(y4m_frames "$W/udp.y4m")" = "$N" ] || fail "frames: expected $N"
"$SEND" "$W/long.mbc" --out "$W/delivered.mbc" --loss 10 --seed "$seed" --list "$W/list.txt" --quiet
last=$(awk '$9 == "sent" { t = $4 } END { print t }' "$W/list.txt")
"$DEC" "$MODEL" "$W/delivered.mbc" --tail-ms $(( (N - 1 - last) * 40 )) -o "$W/delivered.y4m" 2>/dev/null
cmp -s "$W/udp.y4m" "$W/delivered.y4m" || fail "UDP: frames differ from mbc-dec on the delivered packets"
same_last_frame "$W/udp.y4m" "$W/ref.y4m" || fail "final frame differs from the lossless decode's"
ok "UDP, 10 % loss (seed $seed): lost $lost as sent, $N frames, final frame = lossless, SIGINT -> exit 0"

# Without loss: every frame is mbc-dec's.
"$RECV" "$MODEL" --udp 127.0.0.1:0 --no-pace -o "$W/udp0.y4m" 2>"$W/recv0.log" &
rpid=$!
PIDS="$rpid"
wait_for "$W/recv0.log" "reading udp 127.0.0.1:" 20 "$rpid"
port=$(sed -n 's/.*reading udp 127\.0\.0\.1:\([0-9]*\).*/\1/p' "$W/recv0.log")
"$SEND" "$W/long.mbc" --udp "127.0.0.1:$port" --quiet || fail "mbc-send"
kill -TERM "$rpid"
wait "$rpid"
rc=$?
PIDS=""
[ $rc -eq 0 ] || fail "mbc-recv exit $rc after SIGTERM"
grep -q "summary: stopped by SIGTERM" "$W/recv0.log" || fail "no summary after SIGTERM"
cmp -s "$W/udp0.y4m" "$W/ref.y4m" || fail "UDP without loss: frames differ from mbc-dec's"
ok "UDP without loss: mbc-dec's $N frames byte for byte, SIGTERM -> exit 0"
