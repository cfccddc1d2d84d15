/* regd clocks and latency histogram (stats.h). */
#define _POSIX_C_SOURCE 200809L

#include "stats.h"

#include <string.h>
#include <time.h>

void regd_hist_clear(regd_hist *h)
{
    memset(h, 0, sizeof *h);
}

static unsigned bucket_of(uint64_t v)
{
    unsigned msb = 0;
    uint64_t x = v;
    if (v < REGD_HIST_SUB) {
        return (unsigned)v;
    }
    while (x >>= 1u) {
        ++msb;
    }
    if (msb - 4u > REGD_HIST_OCTAVES) { /* beyond the table: last bucket */
        return REGD_HIST_BUCKETS - 1u;
    }
    /* msb >= 5: octave msb-4 (1-based), 32 sub-buckets of 2^(msb-5) each. */
    return (msb - 4u) * REGD_HIST_SUB + (unsigned)((v >> (msb - 5u)) - REGD_HIST_SUB);
}

static uint64_t bucket_mid(unsigned i)
{
    unsigned octave, sub, shift;
    if (i < REGD_HIST_SUB) {
        return i;
    }
    octave = i / REGD_HIST_SUB; /* >= 1 */
    sub = i % REGD_HIST_SUB;
    shift = octave - 1u;
    return (((uint64_t)(REGD_HIST_SUB + sub)) << shift) + ((((uint64_t)1u) << shift) >> 1u);
}

void regd_hist_add(regd_hist *h, uint64_t v)
{
    h->b[bucket_of(v)]++;
    h->count++;
    h->sum += v;
    if (v > h->max) {
        h->max = v;
    }
}

uint64_t regd_hist_quantile(const regd_hist *h, double q)
{
    uint64_t rank, seen = 0;
    unsigned i;
    if (h->count == 0u) {
        return 0u;
    }
    if (q < 0.0) {
        q = 0.0;
    }
    if (q > 1.0) {
        q = 1.0;
    }
    rank = (uint64_t)(q * (double)(h->count - 1u)) + 1u; /* 1-based */
    for (i = 0; i < REGD_HIST_BUCKETS; ++i) {
        seen += h->b[i];
        if (seen >= rank) {
            const uint64_t mid = bucket_mid(i);
            return mid < h->max ? mid : h->max;
        }
    }
    return h->max;
}

int64_t regd_mono_ns(void)
{
    struct timespec ts;
    (void)clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000ll + (int64_t)ts.tv_nsec;
}

int64_t regd_mono_us(void)
{
    return regd_mono_ns() / 1000;
}

int64_t regd_wall_us(void)
{
    struct timespec ts;
    (void)clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000ll + (int64_t)ts.tv_nsec / 1000;
}

double regd_cpu_s(void)
{
    struct timespec ts;
    (void)clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}
