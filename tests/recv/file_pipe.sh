#!/bin/sh
# mbc-recv's byte-stream transports end to end: a file and stdin give the
# very frames mbc-dec gives (paced or not); a sender process piping the
# stream with 10 % loss and garbage bytes into a receiver process: the
# receiver counts exactly the losses the sequence numbers show, skips
# exactly the garbage, decodes exactly the packets that got through, and
# its final frame is the lossless one when every lost packet lies before a
# refresh point it received (refresh points restore the state).
. "$(dirname "$0")/_common.sh"
make_streams

for s in long short tex; do
    [ -f "$W/$s.mbc" ] || continue
    "$DEC" "$MODEL" "$W/$s.mbc" -o "$W/$s.ref.y4m" 2>/dev/null || fail "mbc-dec $s.mbc"
    "$RECV" "$MODEL" "$W/$s.mbc" --no-pace --quiet -o "$W/$s.file.y4m" 2>"$W/log" || { cat "$W/log"; fail "mbc-recv $s.mbc"; }
    cmp -s "$W/$s.ref.y4m" "$W/$s.file.y4m" || fail "$s.mbc from a file: frames differ from mbc-dec's"
    cat "$W/$s.mbc" | "$RECV" "$MODEL" - --no-pace --quiet -o "$W/$s.pipe.y4m" 2>"$W/log" || fail "mbc-recv - ($s)"
    cmp -s "$W/$s.ref.y4m" "$W/$s.pipe.y4m" || fail "$s.mbc through stdin: frames differ from mbc-dec's"
    ok "$s.mbc: file and stdin give mbc-dec's $(y4m_frames "$W/$s.ref.y4m") frames byte for byte"
done

# Paced at the session's fps (clock_nanosleep): the same frames; no timing checked.
"$RECV" "$MODEL" "$W/short.mbc" --quiet -o "$W/short.paced.y4m" 2>"$W/log" || fail "paced mbc-recv"
cmp -s "$W/short.ref.y4m" "$W/short.paced.y4m" || fail "paced: frames differ from mbc-dec's"
ok "paced: the same $(y4m_frames "$W/short.ref.y4m") frames"

# 10 % loss and garbage through a pipe, sender and receiver processes.
N=$(y4m_frames "$W/long.ref.y4m")
seed=$(seed_restored_by_refresh "$W/long.mbc" 1 10) || fail "no seed found whose losses a refresh point repairs"
"$SEND" "$W/long.mbc" --out - --loss 10 --seed "$seed" --garbage 10 2>"$W/send.log" |
    "$RECV" "$MODEL" - --no-pace --frames "$N" -o "$W/lossy.y4m" 2>"$W/recv.log" || { cat "$W/recv.log"; fail "mbc-recv (pipe, loss)"; }
cat "$W/send.log" "$W/recv.log"
lost=$(summary_field "$W/recv.log" lost)
[ "$lost" -gt 0 ] && [ "$lost" = "$(send_between "$W/send.log")" ] || fail "lost $lost, the sender dropped $(send_between "$W/send.log") between sent packets"
skipped=$(sed -n 's/.* \([0-9]*\) bytes skipped.*/\1/p' "$W/recv.log")
[ "$(send_garbage "$W/send.log")" -gt 0 ] && [ "$skipped" = "$(send_garbage "$W/send.log")" ] ||
    fail "skipped $skipped bytes, the sender wrote $(send_garbage "$W/send.log") garbage bytes"
[ "$(y4m_frames "$W/lossy.y4m")" = "$N" ] || fail "$(y4m_frames "$W/lossy.y4m") frames, expected $N"
# exactly the packets that got through (same seed, no garbage: the same drops)
"$SEND" "$W/long.mbc" --out "$W/delivered.mbc" --loss 10 --seed "$seed" --list "$W/list.txt" --quiet
last=$(awk '$9 == "sent" { t = $4 } END { print t }' "$W/list.txt")
"$DEC" "$MODEL" "$W/delivered.mbc" --tail-ms $(( (N - 1 - last) * 40 )) -o "$W/delivered.y4m" 2>/dev/null
cmp -s "$W/lossy.y4m" "$W/delivered.y4m" || fail "pipe with loss: frames differ from mbc-dec on the delivered packets"
same_last_frame "$W/lossy.y4m" "$W/long.ref.y4m" || fail "seed $seed: final frame differs from the lossless one"
ok "pipe, 10 % loss (seed $seed): lost $lost as sent, $skipped garbage bytes skipped, final frame = lossless"

# The textured stream: texture pieces are sent once, so a lost piece stays
# lost; what holds is that the receiver decodes exactly what got through.
if [ -f "$W/tex.mbc" ]; then
    N=$(y4m_frames "$W/tex.ref.y4m")
    "$SEND" "$W/tex.mbc" --out - --loss 10 --seed 3 --garbage 5 2>"$W/send.log" |
        "$RECV" "$MODEL" - --no-pace --frames "$N" -o "$W/tlossy.y4m" 2>"$W/recv.log" || fail "mbc-recv (textured, loss)"
    [ "$(summary_field "$W/recv.log" lost)" = "$(send_between "$W/send.log")" ] || fail "textured: loss count"
    "$SEND" "$W/tex.mbc" --out "$W/tdeliv.mbc" --loss 10 --seed 3 --list "$W/list.txt" --quiet
    last=$(awk '$9 == "sent" { t = $4 } END { print t }' "$W/list.txt")
    "$DEC" "$MODEL" "$W/tdeliv.mbc" --tail-ms $(( (N - 1 - last) * 40 )) -o "$W/tdeliv.y4m" 2>/dev/null
    cmp -s "$W/tlossy.y4m" "$W/tdeliv.y4m" || fail "textured with loss: frames differ from mbc-dec on the delivered packets"
    if same_last_frame "$W/tlossy.y4m" "$W/tex.ref.y4m"; then note="= lossless"; else note="differs from lossless (texture pieces lost)"; fi
    ok "textured, 10 % loss: lost $(summary_field "$W/recv.log" lost), frames = mbc-dec on the delivered packets; final frame $note"
fi
