/*
 * regd estimator bank: every estimator of every registered radar, the
 * primary and the comparisons alike, addressed as (radar, slot) with slot 0
 * the primary and 1.. the comparisons in [estimator] compare order.
 *
 * The primary estimator of a radar lives inside the pairing engine (it gates
 * the association), the comparisons beside it; that split is known here and
 * nowhere else. The bank feeds one pairing step's samples to every estimator
 * (one iteration: the primary took its sample inside rr_pairing_push, the
 * comparisons get the identical sample here), keeps per estimator the Valid
 * latch (one rule, regd_bank_latch) and the time of its newest sample, and
 * carries states across a reload.
 *
 * Memory: all in the struct (one rr_pairing and up to
 * RR_MAX_RADARS * REGD_MAX_COMPARE rr_estimator); nothing is allocated.
 */
#ifndef REGD_BANK_H
#define REGD_BANK_H

#include <stdint.h>

#include "config.h"
#include "radreg/radreg.h"

/** Bookkeeping of one estimator. */
typedef struct regd_est_meta {
    rr_estimator_kind kind;
    uint64_t hash;             /**< regd_config_reg_hash of its configuration */
    uint8_t latched;           /**< Valid reached and quality not yet below invalid_quality */
    uint8_t have_rx;           /**< last_sample_rx_us is set */
    uint8_t check_future;      /**< warm-started comparison: compare with the first plot's time */
    uint8_t updated;           /**< scratch: took a sample in the current step */
    int64_t last_sample_rx_us; /**< daemon clock of its newest sample (for Stale) */
} regd_est_meta;

typedef struct regd_bank {
    rr_pairing pairing; /**< the engine; holds slot 0 of every registered radar */
    rr_estimator compare[RR_MAX_RADARS][REGD_MAX_COMPARE];
    regd_est_meta meta[RR_MAX_RADARS][REGD_MAX_EST];
    uint8_t n_est[RR_MAX_RADARS]; /**< estimators of each radar (0: main or unconfigured) */
} regd_bank;

/** Build the bank for cfg: the pairing engine and every estimator cold.
 *  0, or -1 if the core refused the configuration (logged). */
int regd_bank_build(regd_bank *b, const regd_config *cfg);

/** Estimator `slot` of `radar`, or NULL if there is none. O(1). */
const rr_estimator *regd_bank_estimator(const regd_bank *b, uint8_t radar, unsigned slot);

/** Replace an estimator's state: it must be of the slot's kind and pass
 *  rr_estimator_check. 0, or -1 (nothing changed). */
int regd_bank_set(regd_bank *b, uint8_t radar, unsigned slot, const rr_estimator *state);

/** Start estimator `slot` of `radar` cold (latch and sample time cleared).
 *  0, or -1 if cfg has no configuration for it. */
int regd_bank_reset(regd_bank *b, const regd_config *cfg, uint8_t radar, unsigned slot);

/** The Valid latch with hysteresis, the one rule: set when the estimate has
 *  valid_min_samples and valid_min_quality, cleared when its quality falls
 *  below invalid_quality or it is empty. `get` is rr_estimator_get's status. */
void regd_bank_latch(const regd_config *cfg, regd_est_meta *m, const rr_estimate *e,
                     rr_status get);

/** One pairing step's events: mark the primaries whose sample was taken,
 *  push every sample to the radar's comparisons. Returns the number of
 *  estimators updated; regd_bank_next_updated visits them. */
unsigned regd_bank_feed(regd_bank *b, const regd_config *cfg, const rr_pair_event *ev, size_t n);

/** The next updated estimator (radar order, then slot order) at or after
 *  *radar / *slot: clears its mark, latches it (regd_bank_latch), stamps
 *  its sample time now_us, and returns 1; 0 when none is left. Start with
 *  *radar = 0, *slot = 0. */
int regd_bank_next_updated(regd_bank *b, const regd_config *cfg, int64_t now_us, uint8_t *radar,
                           unsigned *slot);

/** A warm-started comparison estimator of `radar` newer than a plot at t_us
 *  (beyond max_gap_us) would refuse every sample: start it cold. Looks once
 *  per estimator after a restore. The primary (slot 0) is the engine's to
 *  check (pairing.h 5d, rr_pairing_time_info.cold_started). Returns a bit
 *  mask of the slots reset. */
unsigned regd_bank_check_future(regd_bank *b, const regd_config *cfg, uint8_t radar, int64_t t_us);

/** Mark a restored estimator: latched by the rule, fresh at now_us, checked
 *  against the first plot's time. */
void regd_bank_restored(regd_bank *b, const regd_config *cfg, uint8_t radar, unsigned slot,
                        int64_t now_us);

/** Shift the comparison estimators' stored times by delta_us: the engine
 *  shifted its own (and the primaries') on a reset of the shared clock
 *  (RR_TIME_RESET, rr_pairing_time_info.shift_us). */
void regd_bank_shift_compare(regd_bank *b, int64_t delta_us);

#define REGD_BANK_COLD 0xFFu /**< regd_bank_adopt: the slot started cold */

/** Carry into nb (freshly built for its configuration) the states of old
 *  whose kind and registration hash are unchanged, with their latch and
 *  sample time. from[r][s] receives the slot of old that nb's slot s of
 *  radar r came from, or REGD_BANK_COLD. Returns the number kept. */
unsigned regd_bank_adopt(regd_bank *nb, const regd_bank *old,
                         uint8_t from[RR_MAX_RADARS][REGD_MAX_EST]);

/** Bias status (rr_can_bias_status) of an estimator at now_us. */
int regd_bank_status(const regd_bank *b, const regd_config *cfg, uint8_t radar, unsigned slot,
                     int64_t now_us);

#endif /* REGD_BANK_H */
