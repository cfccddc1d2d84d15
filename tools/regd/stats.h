/*
 * regd clocks and the latency histogram of --stats.
 *
 * The histogram keeps 32 buckets per power of two (log-linear, as HDR
 * histograms do): a value v >= 32 lands in a bucket 1/32 of its octave wide,
 * so a reported quantile is within about 3 % of the true one, for any value
 * up to 2^40 ns (18 minutes). Fixed size, no allocation, O(1) per value.
 */
#ifndef REGD_STATS_H
#define REGD_STATS_H

#include <stdint.h>

#define REGD_HIST_SUB 32u
#define REGD_HIST_OCTAVES 36u
#define REGD_HIST_BUCKETS (REGD_HIST_SUB * (REGD_HIST_OCTAVES + 1u))

typedef struct regd_hist {
    uint64_t count;
    uint64_t sum; /**< of the values (Prometheus _sum) */
    uint64_t max;
    uint64_t b[REGD_HIST_BUCKETS];
} regd_hist;

void regd_hist_clear(regd_hist *h);
void regd_hist_add(regd_hist *h, uint64_t v);
/** Value at quantile q in [0, 1] (the middle of its bucket; exact below 32),
 *  0 for an empty histogram. */
uint64_t regd_hist_quantile(const regd_hist *h, double q);

/** CLOCK_MONOTONIC in nanoseconds / microseconds; CLOCK_REALTIME in
 *  microseconds since the Unix epoch. */
int64_t regd_mono_ns(void);
int64_t regd_mono_us(void);
int64_t regd_wall_us(void);
/** CPU time of the process, seconds. */
double regd_cpu_s(void);

#endif /* REGD_STATS_H */
