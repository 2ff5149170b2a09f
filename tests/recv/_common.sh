# Shared by the tests/recv/*.sh end-to-end tests of mbc-recv (sourced, not
# run: the runner in ports/linux/recv.mk skips files starting with "_").
# Environment from make (TEST_ENV): MBC_ROOT, MBC_MODELS, MBC_BUILD.
# Exit codes: 0 pass, 77 skip (a tool is genuinely absent), other: fail.
set -u
ROOT=${MBC_ROOT:-$(pwd)}
BUILD=${MBC_BUILD:-$ROOT/build}
BIN=$BUILD/linux
MODEL=${MBC_MODELS:-$BUILD/models}/generic_head.mbm
RECV=$BIN/mbc-recv
SEND=$BIN/mbc-send
DEC=$BIN/mbc-dec
ENC=$BIN/mbc-enc
FRAME_BYTES=$((176 * 144 * 3 / 2 + 6))     # one Y4M frame at 176x144: "FRAME\n" + 4:2:0
W=$(mktemp -d "${TMPDIR:-/tmp}/mbc-recv-test.XXXXXX")
PIDS=""

cleanup() {
    for p in $PIDS; do kill "$p" 2>/dev/null; done
    rm -rf "$W"
}
trap cleanup EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }
skip() { echo "SKIP: $*"; exit 77; }
ok() { echo "ok: $*"; }

for f in "$RECV" "$SEND" "$DEC" "$ENC" "$MODEL"; do
    [ -e "$f" ] || fail "$f missing (make test-recv builds it)"
done

# The last Y4M frame of a file (frames are fixed-size after the header).
last_frame() { tail -c "$FRAME_BYTES" "$1"; }
same_last_frame() { [ "$(last_frame "$1" | cksum)" = "$(last_frame "$2" | cksum)" ]; }
# Number of frames of a Y4M file: (size - header line) / frame size.
y4m_frames() { echo $(( ($(wc -c < "$1") - $(head -n 1 "$1" | wc -c)) / FRAME_BYTES )); }

# Wait (up to $3 s) for pattern $2 in file $1 while process $4 lives.
wait_for() {
    i=0
    while ! grep -q "$2" "$1" 2>/dev/null; do
        [ -n "${4:-}" ] && ! kill -0 "$4" 2>/dev/null && { cat "$1" >&2; fail "process $4 ended before '$2'"; }
        i=$((i + 1))
        [ $i -gt $(( ${3:-20} * 20 )) ] && { cat "$1" >&2; fail "timed out waiting for '$2' in $1"; }
        sleep 0.05
    done
}

# A field of mbc-recv's summary line: "lost 6" -> 6.
summary_field() { sed -n "s/.*summary:.* $2 \([0-9]*\).*/\1/p" "$1" | tail -n 1; }
frames_of_summary() { sed -n 's/.*summary: \(stopped by SIG[A-Z]*, \)\{0,1\}\([0-9]*\) frames.*/\2/p' "$1" | tail -n 1; }
# mbc-send: "(N between sent packets)" and "N garbage bytes".
send_between() { sed -n 's/.*(\([0-9]*\) between sent packets).*/\1/p' "$1"; }
send_garbage() { sed -n 's/.* \([0-9]*\) garbage bytes.*/\1/p' "$1"; }

# Test streams, encoded from the demo script with the current model:
#   $W/long.mbc  60 s (the demo six times), small packets, a refresh point a second
#   $W/tex.mbc   the 10 s demo with the spherical texture (hundreds of packets)
#   $W/short.mbc the first 2 s of the demo
make_streams() {
    script=$ROOT/models/demo_10s.anim
    awk '/^[0-9]/ { exit } { print }' "$script" > "$W/long.anim"
    cp "$W/long.anim" "$W/short.anim"
    for k in 0 1 2 3 4 5; do
        awk -v off=$((k * 10)) '/^[0-9.]+s / { t = $1; sub(/s$/, "", t); $1 = sprintf("%.2fs", t + off); print }' \
            "$script" >> "$W/long.anim"
    done
    awk '/^[0-9.]+s / { t = $1; sub(/s$/, "", t); if (t + 0 < 1.5) print }' "$script" >> "$W/short.anim"
    "$ENC" "$MODEL" "$W/long.anim" --max-packet 64 --refresh-ms 1000 -o "$W/long.mbc" 2>/dev/null ||
        fail "mbc-enc long.anim"
    "$ENC" "$MODEL" "$W/short.anim" -o "$W/short.mbc" 2>/dev/null || fail "mbc-enc short.anim"
    tex=$BUILD/demo/head_texture.png
    if [ -f "$tex" ] && "$ENC" "$MODEL" "$script" --texture "$tex" -o "$W/tex.mbc" 2>/dev/null; then :; else
        echo "note: no textured stream ($tex absent or not encodable): the textured cases are left out"
        rm -f "$W/tex.mbc"
    fi
}

# The first seed (from $2) whose drops at $3 % all lie more than 25 ticks
# (1 s, the writer's event span) before the last refresh point that gets
# through: every lost event is then overwritten by a refresh the receiver
# has. Uses mbc-send --list on stream $1.
seed_restored_by_refresh() {
    s=$2
    while [ "$s" -lt $(($2 + 200)) ]; do
        "$SEND" "$1" --out /dev/null --loss "$3" --seed "$s" --list "$W/list.txt" --quiet
        if awk '$9 == "sent" && $6 == 1 { lr = $4 } $9 == "dropped" { d[++n] = $4 }
                END { if (n == 0) exit 1; for (i = 1; i <= n; i++) if (d[i] + 25 >= lr) exit 1 }' "$W/list.txt"
        then echo "$s"; return 0; fi
        s=$((s + 1))
    done
    return 1
}
