/*
 * radreg CAN plot assembler: joins PlotA/PlotB (CorrPlotA/CorrPlotB) parts by
 * their rolling counter. The rules are stated in include/radreg/can_codec.h and
 * drivers/can/PROTOCOL.md section 3; this file implements them in that order.
 * Fixed-size state, no allocation.
 */
#include "radreg/can_codec.h"

#include <stddef.h>
#include <string.h>

#include "codec_internal.h"

RR_STATIC_ASSERT(RR_CAN_KIND_COUNT < 255, last_kind_fits_u8);
RR_STATIC_ASSERT(sizeof(((rr_can_asm_slot *)0)->last_data) >= RR_CAN_PLOTFD_LEN, slot_holds_fd);

int rr_can_asm_init(rr_can_asm *as, int64_t max_gap_us)
{
    if (as == NULL || max_gap_us < 0) {
        return RR_CAN_E_ARG;
    }
    memset(as, 0, sizeof(*as));
    as->max_gap_us = max_gap_us;
    return RR_CAN_OK;
}

/* Receive-time gap, saturating instead of overflowing on absurd clocks. */
static int too_late(const rr_can_asm *as, int64_t a_rx_us, int64_t now_us)
{
    if (as->max_gap_us == 0) {
        return 0;
    }
    if (now_us <= a_rx_us) {
        return 0; /* clock did not advance (or stepped back): not late */
    }
    /* now_us > a_rx_us, so the difference is exact in uint64_t (no overflow) */
    return (uint64_t)now_us - (uint64_t)a_rx_us > (uint64_t)as->max_gap_us;
}

static void remember(rr_can_asm_slot *s, int kind, const rr_can_frame *f)
{
    s->last_kind = (uint8_t)(kind + 1);
    s->last_len = f->len;
    memcpy(s->last_data, f->data, f->len);
}

static int is_duplicate(const rr_can_asm_slot *s, int kind, const rr_can_frame *f)
{
    uint8_t i;
    if (s->last_kind != (uint8_t)(kind + 1) || s->last_len != f->len) {
        return 0;
    }
    for (i = 0; i < f->len; i++) {
        if (s->last_data[i] != f->data[i]) {
            return 0;
        }
    }
    return 1;
}

static void join(const rr_can_plot_a *a, const rr_can_plot_b *b, rr_can_plot *out)
{
    out->radar = a->radar;
    out->counter = a->counter;
    out->track = a->track;
    out->timestamp_us = a->timestamp_us;
    out->range_m = b->range_m;
    out->azimuth_rad = b->azimuth_rad;
    out->elevation_rad = b->elevation_rad;
    out->quality = b->quality;
}

int rr_can_asm_push(rr_can_asm *as, const rr_can_frame *f, int64_t now_us, rr_can_plot *out,
                    rr_can_stream *stream)
{
    uint8_t radar = 0;
    int kind;
    if (as == NULL || f == NULL || out == NULL) {
        return RR_CAN_E_ARG;
    }
    kind = rr_can_classify(f, &radar);
    if (kind < 0) {
        return kind;
    }
    return rr_can_asm_push_classified(as, f, kind, radar, now_us, out, stream);
}

int rr_can_asm_push_classified(rr_can_asm *as, const rr_can_frame *f, int kind, uint8_t radar,
                               int64_t now_us, rr_can_plot *out, rr_can_stream *stream)
{
    int st;
    rr_can_stream str;
    rr_can_asm_slot *s;

    if (as == NULL || f == NULL || out == NULL || kind < 0 || kind >= RR_CAN_KIND_COUNT ||
        radar >= RR_CAN_RADARS) {
        return RR_CAN_E_ARG;
    }
    switch (kind) {
    case RR_CAN_KIND_PLOT_A:
    case RR_CAN_KIND_PLOT_B:
    case RR_CAN_KIND_PLOT_FD:
        str = RR_CAN_STREAM_PLOT;
        break;
    case RR_CAN_KIND_CORR_PLOT_A:
    case RR_CAN_KIND_CORR_PLOT_B:
    case RR_CAN_KIND_CORR_PLOT_FD:
        str = RR_CAN_STREAM_CORR;
        break;
    case RR_CAN_KIND_BIAS:
    case RR_CAN_KIND_HEARTBEAT:
        return RR_CAN_E_NOT_PLOT;
    default:
        return RR_CAN_E_NOT_PLOT;
    }
    s = &as->slot[str][radar];

    if (kind == RR_CAN_KIND_PLOT_A || kind == RR_CAN_KIND_CORR_PLOT_A) {
        rr_can_plot_a a;
        int had_a;
        st = rr_can_plot_unpack_classified(f, kind, radar, &a, NULL, NULL);
        if (st < 0) {
            as->stats.invalid++;
            return st;
        }
        if (is_duplicate(s, kind, f)) {
            as->stats.duplicate++;
            return RR_CAN_E_DUP;
        }
        remember(s, kind, f);
        had_a = s->has_a;
        s->a = a;
        s->a_rx_us = now_us;
        s->has_a = 1;
        if (had_a) {
            as->stats.incomplete++;
            return RR_CAN_E_INCOMPLETE;
        }
        return RR_CAN_ASM_WAITING;
    }

    if (kind == RR_CAN_KIND_PLOT_B || kind == RR_CAN_KIND_CORR_PLOT_B) {
        rr_can_plot_b b;
        st = rr_can_plot_unpack_classified(f, kind, radar, NULL, &b, NULL);
        if (st < 0) {
            as->stats.invalid++;
            return st;
        }
        if (is_duplicate(s, kind, f)) {
            as->stats.duplicate++;
            return RR_CAN_E_DUP;
        }
        remember(s, kind, f);
        if (!s->has_a) {
            as->stats.no_a++;
            return RR_CAN_E_NO_A;
        }
        s->has_a = 0; /* from here on the pending A is used up or dropped */
        if (too_late(as, s->a_rx_us, now_us)) {
            as->stats.late++;
            return RR_CAN_E_LATE;
        }
        if (s->a.counter != b.counter) {
            as->stats.mismatch++;
            return RR_CAN_E_COUNTER;
        }
        join(&s->a, &b, out);
        if (stream != NULL) {
            *stream = str;
        }
        as->stats.complete++;
        return RR_CAN_ASM_COMPLETE;
    }

    /* PlotFD / CorrPlotFD: a whole plot */
    {
        rr_can_plot p;
        st = rr_can_plot_unpack_classified(f, kind, radar, NULL, NULL, &p);
        if (st < 0) {
            as->stats.invalid++;
            return st;
        }
        if (is_duplicate(s, kind, f)) {
            as->stats.duplicate++;
            return RR_CAN_E_DUP;
        }
        remember(s, kind, f);
        *out = p;
        if (stream != NULL) {
            *stream = str;
        }
        as->stats.complete++;
        return RR_CAN_ASM_COMPLETE;
    }
}

int rr_can_asm_expire(rr_can_asm *as, int64_t now_us)
{
    int dropped = 0;
    unsigned st, r;
    if (as == NULL) {
        return RR_CAN_E_ARG;
    }
    for (st = 0; st < RR_CAN_STREAM_COUNT; st++) {
        for (r = 0; r < RR_CAN_RADARS; r++) {
            rr_can_asm_slot *s = &as->slot[st][r];
            if (s->has_a && too_late(as, s->a_rx_us, now_us)) {
                s->has_a = 0;
                as->stats.incomplete++;
                dropped++;
            }
        }
    }
    return dropped;
}
