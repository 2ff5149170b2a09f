/* Channel damage for mbc bitstreams and the recovery measurement (host
 * only): shared by mbc-corrupt (ports/linux/mbc_corrupt.c) and
 * tests/test_corruption.c.
 *
 * Damage: a stream of packets back to back (.mbc / .mbs) is split into its
 * packets; inside a byte window, whole packets are dropped with a given
 * probability and bits of the others flipped at a given bit error rate;
 * then the stream may be cut after some bytes. What happened to each packet
 * is recorded.
 *
 * Recovery: two decoders (mbc_decoder_*) run in lockstep, one on the
 * original stream and one on the damaged one, each packet fed when the
 * frame clock reaches its time (as mbc-dec does, bytes that start no valid
 * packet skipped one by one). Every frame compares the animation state
 * (every AU's extension and the pose, mbc_anim of mbc_decoder_anim()) and
 * the CRC-32 of the rendered picture. */
#ifndef MBC_PORTS_CORRUPT_H
#define MBC_PORTS_CORRUPT_H

#include <stddef.h>
#include <stdint.h>

#include "mbc/model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mbc_corrupt_params {
    double ber;                  /* bit error rate inside the window (0: none) */
    double drop_pct;             /* chance (percent) that a packet in the window is dropped */
    long truncate;               /* keep only this many bytes of the result (< 0: all) */
    uint64_t seed;
    size_t win_from, win_to;     /* damage packets that start in [from, to); to == 0: to the end */
} mbc_corrupt_params;

enum mbc_damage { MBC_DMG_NONE = 0, MBC_DMG_BITS = 1, MBC_DMG_DROP = 2, MBC_DMG_CUT = 3 };

/* One packet of the original stream. */
typedef struct mbc_pkt_ref {
    size_t off, len;
    uint32_t tick;               /* packet time */
    uint32_t last_event_tick;    /* latest event start it carries (its tick if none) */
    uint8_t refresh;             /* it carries a REFRESH segment */
    uint8_t damage;              /* enum mbc_damage */
    uint16_t bits;               /* bits flipped in it */
} mbc_pkt_ref;

typedef struct mbc_corrupt_stats {
    size_t packets, dropped, damaged, cut;
    size_t bits_flipped;
    size_t bytes_in, bytes_out;
    long first_damaged, last_damaged; /* packet indices, -1: none */
} mbc_corrupt_stats;

/* Split a clean stream into packets (*count of them, at most cap), each
 * described with its time and, if m is not NULL, the latest event time it
 * carries and whether it is a refresh point (parsed against m). Returns 0,
 * or -1 when the bytes are not a clean stream of packets. */
int mbc_stream_packets(const uint8_t *s, size_t len, const mbc_model *m, mbc_pkt_ref *pk, size_t cap,
                       size_t *count);

/* Damage a clean stream: out (at least len bytes) receives the result,
 * *out_len its length; pk[0..n) (from mbc_stream_packets) get their damage
 * field. Deterministic for a seed. Returns 0 or -1 (bad parameters). */
int mbc_corrupt(const uint8_t *in, size_t len, mbc_pkt_ref *pk, size_t n, const mbc_corrupt_params *p,
                uint8_t *out, size_t *out_len, mbc_corrupt_stats *st);

typedef struct mbc_recovery {
    uint32_t frames;             /* frames compared (1 .. frames) */
    uint32_t bad_frames;         /* frames whose state or picture differed */
    long first_bad, last_bad;    /* frame numbers; -1: none */
    long recovered_frame;        /* first frame from which all are equal to the end; -1: never */
    long damage_end_tick;        /* latest tick the damage touched (events of damaged packets); -1: none */
    long refresh_tick;           /* first refresh point at or after damage_end_tick + 2 (it can restore
                                    everything); -1: none in the stream */
    long packets_to_recover;     /* original packets after the last damaged one, up to the recovery frame */
    long frames_to_recover;      /* recovered_frame - tick of the last damaged packet (>= 0) */
    uint32_t accepted, rejected, skipped_bytes; /* of the damaged stream's decoder */
    uint32_t ref_accepted;
    int render_error;            /* a render call failed (MBC_E*), 0 when all succeeded */
} mbc_recovery;

/* What a decoder shows, frame by frame: digest[f - 1] for frames 1..frames
 * is a CRC-32 of every AU extension, the pose and the rendered picture. */
typedef struct mbc_trace {
    uint32_t frames;
    uint32_t *digest;            /* malloc'd; mbc_trace_free() */
    uint32_t accepted;           /* packets the decoder accepted */
    unsigned w, h;
} mbc_trace;

/* Decode a stream (packets fed at their time, as mbc-dec does) for
 * `frames` frames of w x h pixels. Returns 0, or -1 (no memory, a
 * decoder that cannot be set up). */
int mbc_trace_stream(const mbc_model *m, const uint8_t *s, size_t len, unsigned w, unsigned h, uint32_t frames,
                     mbc_trace *t);
void mbc_trace_free(mbc_trace *t);
/* Frames to decode for a stream: its last packet time plus tail_frames. */
uint32_t mbc_stream_frames(const uint8_t *s, size_t len, uint32_t tail_frames);

/* Decode the damaged stream beside the original's trace and compare them
 * frame by frame. pk / n: the original's packets with their damage (for
 * the figures about the damage; may be NULL). Returns 0 or -1. */
int mbc_compare_trace(const mbc_model *m, const mbc_trace *ref, const uint8_t *bad, size_t bad_len,
                      const mbc_pkt_ref *pk, size_t n, mbc_recovery *r);
/* Both in one: the original traced for its last packet time + tail_frames. */
int mbc_compare_decode(const mbc_model *m, const uint8_t *ref, size_t ref_len, const uint8_t *bad, size_t bad_len,
                       const mbc_pkt_ref *pk, size_t n, unsigned w, unsigned h, uint32_t tail_frames,
                       mbc_recovery *r);

#ifdef __cplusplus
}
#endif
#endif
