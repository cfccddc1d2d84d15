/* radreg parameter table (radreg/params.h). One row per parameter and
 * domain; rows are looked up by name and scope. */
#include "radreg/params.h"

#include <string.h>

#include "radreg/estimator.h"
#include "rr_math.h"

#define K_IGMSR RR_PARAM_KIND(RR_EST_IGMSR)
#define K_IGMSRT RR_PARAM_KIND(RR_EST_IGMSRT)
#define K_MSR RR_PARAM_KIND(RR_EST_MSR)
#define K_LS RR_PARAM_KIND(RR_EST_LS)
#define K_RLS RR_PARAM_KIND(RR_EST_RLS)
#define K_KF RR_PARAM_KIND(RR_EST_KF)
#define K_CVKF RR_PARAM_KIND(RR_EST_CVKF)
#define K_IGMSRA RR_PARAM_KIND(RR_EST_IGMSRA)
#define K_ALL ((1u << RR_EST_KIND_COUNT) - 1u)
#define K_IG (K_IGMSR | K_IGMSRT)
#define K_MS (K_IG | K_MSR)

#define HALF_PI 1.57079632679489661923
#define PI_D 3.14159265358979323846
#define UINT32_MAX_D 4294967295.0

/* Why these domains (issue 9, "configuration and numerics"): the lower
 * bounds of noise, bandwidth and prior keep every variance, kernel width
 * and gate away from zero (a sigma of 1e-300 squares to 0 and divides); the
 * upper bounds keep their squares and products far below the float range
 * (1e6 m squared is 1e12; float holds 3e38); gate_chi2 below 0.1 would
 * refuse every pair; sites within 10,000 km of the origin keep positions
 * and their differences exact to well under a millimetre in double. */
static const rr_param g_params[] = {
    /* the radars' measurement noise */
    {"noise_r", RR_PARAM_RADAR, RR_PARAM_REAL, 0, 0, 1e-3, 1e6, "m", "",
     "1-sigma range noise of the radar's plots", RR_C(1e-3), RR_C(1e6)},
    {"noise_az", RR_PARAM_RADAR, RR_PARAM_REAL, 1, 0, 1e-9, HALF_PI, "rad", "",
     "1-sigma azimuth noise of the radar's plots", RR_C(1e-9), RR_C(HALF_PI)},
    {"noise_el", RR_PARAM_RADAR, RR_PARAM_REAL, 1, 0, 1e-9, HALF_PI, "rad", "",
     "1-sigma elevation noise of the radar's plots", RR_C(1e-9), RR_C(HALF_PI)},
    /* every estimator: the noise of its samples, sqrt(a^2 + b^2) of two
     * radars' noise by default, hence twice the radar's upper bound */
    {"noise_r", K_ALL, RR_PARAM_REAL, 0, 0, 1e-3, 2e6, "m", "",
     "1-sigma range noise of the samples", RR_C(1e-3), RR_C(2e6)},
    {"noise_az", K_ALL, RR_PARAM_REAL, 1, 0, 1e-9, PI_D, "rad", "",
     "1-sigma azimuth noise of the samples", RR_C(1e-9), RR_C(PI_D)},
    {"noise_el", K_ALL, RR_PARAM_REAL, 1, 0, 1e-9, PI_D, "rad", "",
     "1-sigma elevation noise of the samples", RR_C(1e-9), RR_C(PI_D)},
    {"site", RR_PARAM_RADAR, RR_PARAM_REAL, 0, 0, -1e7, 1e7, "m", "each of x, y, z (ENU)",
     "the radar's site in the common frame", RR_C(-1e7), RR_C(1e7)},
    /* windowed estimators */
    {"window", K_IG | K_LS, RR_PARAM_UINT, 0, 0, 1.0, (double)RR_IGMSR_MAX_WINDOW, "", "",
     "samples kept (W)", RR_C(1.0), RR_C((double)RR_IGMSR_MAX_WINDOW)},
    {"window", K_MSR, RR_PARAM_UINT, 0, 0, 1.0, (double)RR_MSR_MAX_WINDOW, "", "",
     "samples kept (W)", RR_C(1.0), RR_C((double)RR_MSR_MAX_WINDOW)},
    {"iterations", K_MS, RR_PARAM_UINT, 0, 0, 1.0, (double)RR_IGMSR_MAX_ITERATIONS, "", "",
     "mean-shift iterations per sample (K)", RR_C(1.0), RR_C((double)RR_IGMSR_MAX_ITERATIONS)},
    {"tolerance", K_MS, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN, 0.0, 1e6, "bandwidths", "",
     "mean-shift stops when a step is below this", RR_C(0.0), RR_C(1e6)},
    {"lambda", K_IG, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN, 0.0, 1.0, "", "",
     "forgetting factor per sample", RR_C(0.0), RR_C(1.0)},
    {"kappa", K_IG, RR_PARAM_REAL, 0, 0, 0.0, 1e3, "per second", "",
     "forgetting rate per second of sample age", RR_C(0.0), RR_C(1e3)},
    {"bandwidth_r", K_MS, RR_PARAM_REAL, 0, 0, 1e-3, 1e8, "m", "",
     "kernel bandwidth, range (not adaptive)", RR_C(1e-3), RR_C(1e8)},
    {"bandwidth_az", K_MS, RR_PARAM_REAL, 1, 0, 1e-9, 100.0, "rad", "",
     "kernel bandwidth, azimuth (not adaptive)", RR_C(1e-9), RR_C(100.0)},
    {"bandwidth_el", K_MS, RR_PARAM_REAL, 1, 0, 1e-9, 100.0, "rad", "",
     "kernel bandwidth, elevation (not adaptive)", RR_C(1e-9), RR_C(100.0)},
    {"bandwidth_scale", K_MS, RR_PARAM_REAL, 0, RR_PARAM_SET_ONLY, 1e-2, 1e2, "", "",
     "sets every bandwidth to this times the noise", RR_C(1e-2), RR_C(1e2)},
    {"adaptive", K_IG, RR_PARAM_BOOL, 0, 0, 0.0, 1.0, "", "", "bandwidth from the data", RR_C(0.0), RR_C(1.0)},
    {"adaptive_scale", K_IG, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN, 0.0, 1e3, "", "",
     "adaptive bandwidth factor", RR_C(0.0), RR_C(1e3)},
    {"slope_shrink", K_IGMSRT, RR_PARAM_REAL, 0, 0, 0.0, 1e6, "", "", "trend slope shrinkage", RR_C(0.0), RR_C(1e6)},
    {"change_threshold", K_IGMSRT | K_IGMSRA, RR_PARAM_REAL, 0, RR_PARAM_NO_MAX, 0.0, 0.0, "sample sigmas",
     "0: off", "step detector threshold", RR_C(0.0), RR_C(0.0)},
    {"forgetting", K_RLS, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN, 0.0, 1.0, "", "",
     "RLS forgetting factor", RR_C(0.0), RR_C(1.0)},
    {"q_r", K_KF, RR_PARAM_REAL, 0, 0, 0.0, 1e6, "m^2/s", "", "KF process noise, range", RR_C(0.0), RR_C(1e6)},
    {"q_az", K_KF, RR_PARAM_REAL, 0, 0, 0.0, 1.0, "rad^2/s", "", "KF process noise, azimuth", RR_C(0.0), RR_C(1.0)},
    {"q_el", K_KF, RR_PARAM_REAL, 0, 0, 0.0, 1.0, "rad^2/s", "", "KF process noise, elevation", RR_C(0.0), RR_C(1.0)},
    /* CVKF (radreg/cvkf.h): bias and bias rate per axis */
    {"q_r", K_CVKF, RR_PARAM_REAL, 0, 0, 0.0, 1e6, "m^2/s^3", "", "CVKF rate process noise, range", RR_C(0.0), RR_C(1e6)},
    {"q_az", K_CVKF, RR_PARAM_REAL, 0, 0, 0.0, 1.0, "rad^2/s^3", "",
     "CVKF rate process noise, azimuth", RR_C(0.0), RR_C(1.0)},
    {"q_el", K_CVKF, RR_PARAM_REAL, 0, 0, 0.0, 1.0, "rad^2/s^3", "",
     "CVKF rate process noise, elevation", RR_C(0.0), RR_C(1.0)},
    {"rate_sigma_r", K_CVKF | K_IGMSRA, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN, 0.0, 1e6, "m/s", "",
     "1-sigma prior of the bias rate, range", RR_C(0.0), RR_C(1e6)},
    {"rate_sigma_az", K_CVKF | K_IGMSRA, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN, 0.0, 10.0, "rad/s",
     "", "1-sigma prior of the bias rate, azimuth", RR_C(0.0), RR_C(10.0)},
    {"rate_sigma_el", K_CVKF | K_IGMSRA, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN, 0.0, 10.0, "rad/s",
     "", "1-sigma prior of the bias rate, elevation", RR_C(0.0), RR_C(10.0)},
    {"gate", K_CVKF, RR_PARAM_REAL, 0, 0, 0.0, 1e6, "chi-square(3)", "0: off",
     "innovation gate", RR_C(0.0), RR_C(1e6)},
    {"gate_reset", K_CVKF, RR_PARAM_UINT, 0, 0, 0.0, UINT32_MAX_D, "samples", "0: never",
     "gated samples in a row before the filter restarts", RR_C(0.0), RR_C(UINT32_MAX_D)},
    /* IGMSR-A (radreg/igmsra.h): the adaptive bank */
    {"memory", K_IGMSRA, RR_PARAM_UINT, 0, 0, 2.0, 1e6, "samples", "",
     "memory of the still (long-memory) mode", RR_C(2.0), RR_C(1e6)},
    {"q_level_r", K_IGMSRA, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN, 0.0, 1e6, "m^2/s", "",
     "level mode process noise, range", RR_C(0.0), RR_C(1e6)},
    {"q_level_az", K_IGMSRA, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN, 0.0, 1.0, "rad^2/s", "",
     "level mode process noise, azimuth", RR_C(0.0), RR_C(1.0)},
    {"q_level_el", K_IGMSRA, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN, 0.0, 1.0, "rad^2/s", "",
     "level mode process noise, elevation", RR_C(0.0), RR_C(1.0)},
    {"q_trend_r", K_IGMSRA, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN, 0.0, 1e6, "m^2/s^3", "",
     "trend mode process noise, range", RR_C(0.0), RR_C(1e6)},
    {"q_trend_az", K_IGMSRA, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN, 0.0, 1.0, "rad^2/s^3", "",
     "trend mode process noise, azimuth", RR_C(0.0), RR_C(1.0)},
    {"q_trend_el", K_IGMSRA, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN, 0.0, 1.0, "rad^2/s^3", "",
     "trend mode process noise, elevation", RR_C(0.0), RR_C(1.0)},
    {"q_fast_r", K_IGMSRA, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN, 0.0, 1e6, "m^2/s^3", "",
     "fast mode process noise, range", RR_C(0.0), RR_C(1e6)},
    {"q_fast_az", K_IGMSRA, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN, 0.0, 1.0, "rad^2/s^3", "",
     "fast mode process noise, azimuth", RR_C(0.0), RR_C(1.0)},
    {"q_fast_el", K_IGMSRA, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN, 0.0, 1.0, "rad^2/s^3", "",
     "fast mode process noise, elevation", RR_C(0.0), RR_C(1.0)},
    {"bandwidth_scale", K_IGMSRA, RR_PARAM_REAL, 0, 0, 1e-2, 1e2, "sample sigmas", "",
     "width of the robust kernel on the innovations", RR_C(1e-2), RR_C(1e2)},
    {"test_memory", K_IGMSRA, RR_PARAM_UINT, 0, 0, 2.0, 4096.0, "samples", "",
     "memory of the modes' predictive likelihood", RR_C(2.0), RR_C(4096.0)},
    {"complexity", K_IGMSRA, RR_PARAM_REAL, 0, 0, 0.0, 1e6, "nats", "",
     "likelihood penalty of the richer modes", RR_C(0.0), RR_C(1e6)},
    {"dispersion", K_IGMSRA, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN, 0.0, 1e6, "", "",
     "innovation dispersion factor of the mixing", RR_C(0.0), RR_C(1e6)},
    {"reseed", K_IGMSRA, RR_PARAM_REAL, 0, 0, 0.0, 1e6, "nats", "0: off",
     "a mode this far behind the leader is re-seeded from it", RR_C(0.0), RR_C(1e6)},
    {"gate", K_IGMSRA, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN, 0.0, 1e6, "chi-square(3)", "",
     "innovation gate of the step detector", RR_C(0.0), RR_C(1e6)},
    {"reacquire", K_IGMSRA, RR_PARAM_UINT, 0, 0, 1.0, 16.0, "samples", "",
     "gated samples in a row taken as a step", RR_C(1.0), RR_C(16.0)},
    {"lag", K_IGMSRA, RR_PARAM_UINT, 0, 0, 1.0, 16.0, "samples", "",
     "samples between a prediction and the sample that scores it", RR_C(1.0), RR_C(16.0)},
    {"ensemble_memory", K_IGMSRA, RR_PARAM_UINT, 0, 0, 2.0, 65536.0, "samples", "",
     "memory of the ensemble members' prediction losses", RR_C(2.0), RR_C(65536.0)},
    {"pool", K_IGMSRA, RR_PARAM_REAL, 0, 0, 0.0, 1.0, "", "",
     "share of the mean loss over the axes in each axis's member weights", RR_C(0.0),
     RR_C(1.0)},
    {"sharpness", K_IGMSRA, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN, 0.0, 1e6, "", "",
     "member weights exp(-sharpness / 2 loss)", RR_C(0.0), RR_C(1e6)},
    {"long_window", K_IGMSRA, RR_PARAM_UINT, 0, 0, 2.0, 1024.0, "samples", "",
     "samples averaged by the long-window ensemble member", RR_C(2.0), RR_C(1024.0)},
    /* the pairing engine */
    {"max_gap_s", RR_PARAM_PAIRING, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN | RR_PARAM_NO_MAX, 0.0,
     0.0, "s", "", "longest main-track gap interpolated across", RR_C(0.0), RR_C(0.0)},
    {"track_timeout_s", RR_PARAM_PAIRING, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN | RR_PARAM_NO_MAX,
     0.0, 0.0, "s", "", "a track silent this long is forgotten", RR_C(0.0), RR_C(0.0)},
    {"gate_chi2", RR_PARAM_PAIRING, RR_PARAM_REAL, 0, 0, 0.1, 1e4, "", "",
     "association gate, chi-square with 3 degrees of freedom", RR_C(0.1), RR_C(1e4)},
    {"bias_prior_r", RR_PARAM_PAIRING, RR_PARAM_REAL, 0, 0, 1e-3, 1e6, "m", "",
     "1-sigma of the bias before the estimate is trusted, range", RR_C(1e-3), RR_C(1e6)},
    {"bias_prior_az", RR_PARAM_PAIRING, RR_PARAM_REAL, 1, 0, 1e-9, HALF_PI, "rad", "",
     "the same, azimuth", RR_C(1e-9), RR_C(HALF_PI)},
    {"bias_prior_el", RR_PARAM_PAIRING, RR_PARAM_REAL, 1, 0, 1e-9, HALF_PI, "rad", "",
     "the same, elevation", RR_C(1e-9), RR_C(HALF_PI)},
    {"min_count_for_gate", RR_PARAM_PAIRING, RR_PARAM_UINT, 0, 0, 0.0, UINT32_MAX_D, "", "",
     "samples before the estimate's own error gates", RR_C(0.0), RR_C(UINT32_MAX_D)},
    {"reacquire_after", RR_PARAM_PAIRING, RR_PARAM_UINT, 0, 0, 1.0, UINT32_MAX_D, "", "",
     "plots paired only in the wide gate before re-acquisition", RR_C(1.0), RR_C(UINT32_MAX_D)},
    {"jump_plots", RR_PARAM_PAIRING, RR_PARAM_UINT, 0, 0, 1.0, UINT32_MAX_D, "", "",
     "consistent plots far ahead before they are taken as a clock jump", RR_C(1.0), RR_C(UINT32_MAX_D)},
    {"clock_reset_plots", RR_PARAM_PAIRING, RR_PARAM_UINT, 0, 0, 1.0, UINT32_MAX_D, "", "",
     "consistent main-radar plots far behind before the shared clock counts as reset", RR_C(1.0), RR_C(UINT32_MAX_D)},
    {"sample_method", RR_PARAM_PAIRING, RR_PARAM_CHOICE, 0, 0, 0.0, 1.0, "",
     "0 linearised, 1 exact", "how a sample is computed", RR_C(0.0), RR_C(1.0)},
    {"min_cos_el", RR_PARAM_PAIRING, RR_PARAM_REAL, 0, RR_PARAM_MIN_OPEN | RR_PARAM_MAX_OPEN, 0.0,
     1.0, "", "", "plots steeper than this are not sampled", RR_C(0.0), RR_C(1.0)},
    {"max_abs_r", RR_PARAM_PAIRING, RR_PARAM_REAL, 0, RR_PARAM_NO_MIN | RR_PARAM_NO_MAX, 0.0, 0.0,
     "m", "<= 0 turns the bound off", "samples beyond this are implausible, range", RR_C(0.0), RR_C(0.0)},
    {"max_abs_az", RR_PARAM_PAIRING, RR_PARAM_REAL, 1, RR_PARAM_NO_MIN | RR_PARAM_NO_MAX, 0.0,
     0.0, "rad", "<= 0 turns the bound off", "the same, azimuth", RR_C(0.0), RR_C(0.0)},
    {"max_abs_el", RR_PARAM_PAIRING, RR_PARAM_REAL, 1, RR_PARAM_NO_MIN | RR_PARAM_NO_MAX, 0.0,
     0.0, "rad", "<= 0 turns the bound off", "the same, elevation", RR_C(0.0), RR_C(0.0)},
    /* the extended platform model of every non-main radar (radreg/platform.h,
     * docs/extended-model.md); set through rr_pairing_config_set */
    {"platform_site", RR_PARAM_PAIRING, RR_PARAM_BOOL, 0, 0, 0.0, 1.0, "", "",
     "estimate the relative site offset (x, y, z)", RR_C(0.0), RR_C(1.0)},
    {"platform_tilt", RR_PARAM_PAIRING, RR_PARAM_BOOL, 0, 0, 0.0, 1.0, "", "",
     "estimate the relative mount tilt (pitch, roll)", RR_C(0.0), RR_C(1.0)},
    {"platform_clock", RR_PARAM_PAIRING, RR_PARAM_BOOL, 0, 0, 0.0, 1.0, "", "",
     "estimate the relative clock offset", RR_C(0.0), RR_C(1.0)},
    {"platform_min_samples", RR_PARAM_PAIRING, RR_PARAM_UINT, 0, 0, 0.0, UINT32_MAX_D, "", "",
     "model updates before a parameter may count as observable", RR_C(0.0), RR_C(UINT32_MAX_D)},
    {"platform_prior_site_m", RR_PARAM_PAIRING, RR_PARAM_REAL, 0, 0, 1e-3, 1e5, "m", "",
     "1-sigma prior of each site offset component", RR_C(1e-3), RR_C(1e5)},
    {"platform_prior_tilt_rad", RR_PARAM_PAIRING, RR_PARAM_REAL, 0, 0, 1e-9, HALF_PI, "rad", "",
     "1-sigma prior of pitch and roll", RR_C(1e-9), RR_C(HALF_PI)},
    {"platform_prior_clock_s", RR_PARAM_PAIRING, RR_PARAM_REAL, 0, 0, 1e-9, 1e3, "s", "",
     "1-sigma prior of the clock offset", RR_C(1e-9), RR_C(1e3)},
    {"platform_max_se_ratio", RR_PARAM_PAIRING, RR_PARAM_REAL, 0,
     RR_PARAM_MIN_OPEN | RR_PARAM_MAX_OPEN, 0.0, 1.0, "", "",
     "observable once its standard error is below this fraction of its prior", RR_C(0.0), RR_C(1.0)},
    {"platform_min_significance", RR_PARAM_PAIRING, RR_PARAM_REAL, 0, 0, 0.0, 1e3,
     "standard errors", "0: off", "an estimate closer to 0 than this is held at 0 (the site offset's components: their joint chi-square, at the same tail probability)", RR_C(0.0), RR_C(1e3)},
    {"platform_gate_chi2", RR_PARAM_PAIRING, RR_PARAM_REAL, 0, 0, 0.1, 1e4, "", "",
     "the model's own innovation gate, chi-square with 3 degrees of freedom", RR_C(0.1), RR_C(1e4)},
    {"platform_kernel_scale", RR_PARAM_PAIRING, RR_PARAM_REAL, 0, 0, 1e-2, 1e2, "", "",
     "width of the robust weight around the primary estimate, in sample sigmas", RR_C(1e-2), RR_C(1e2)},
};

size_t rr_param_count(void)
{
    return sizeof g_params / sizeof g_params[0];
}

const rr_param *rr_param_at(size_t i)
{
    return i < rr_param_count() ? &g_params[i] : NULL;
}

const rr_param *rr_param_find(const char *name, uint32_t scope)
{
    size_t i;
    if (name == NULL) {
        return NULL;
    }
    for (i = 0; i < rr_param_count(); ++i) {
        if ((g_params[i].scope & scope) != 0u && strcmp(g_params[i].name, name) == 0) {
            return &g_params[i];
        }
    }
    return NULL;
}

int rr_param_in_domain(const rr_param *p, double v)
{
    double lo, hi;
    if (p == NULL || !(v - v == 0.0)) { /* NaN or infinite */
        return 0;
    }
    /* Reals as an rr_real holds them (a float build stores the value in a
     * float field): value and bounds are both rounded to rr_real first. */
    lo = p->type == RR_PARAM_REAL ? (double)(rr_real)p->min : p->min;
    hi = p->type == RR_PARAM_REAL ? (double)(rr_real)p->max : p->max;
    if (p->type == RR_PARAM_REAL) {
        if (v > 3e38 || v < -3e38) { /* beyond every table bound, and beyond float */
            return (p->bounds & (RR_PARAM_NO_MIN | RR_PARAM_NO_MAX)) ==
                       (RR_PARAM_NO_MIN | RR_PARAM_NO_MAX) ? 1 : 0;
        }
        v = (double)(rr_real)v;
    }
    if ((p->bounds & RR_PARAM_NO_MIN) == 0u &&
        ((p->bounds & RR_PARAM_MIN_OPEN) ? !(v > lo) : !(v >= lo))) {
        return 0;
    }
    if ((p->bounds & RR_PARAM_NO_MAX) == 0u &&
        ((p->bounds & RR_PARAM_MAX_OPEN) ? !(v < hi) : !(v <= hi))) {
        return 0;
    }
    /* whole numbers: every bounded one is below 2^53, so the cast is exact */
    if (p->type != RR_PARAM_REAL && v != (double)(int64_t)v) {
        return 0;
    }
    return 1;
}

int rr_param_in_domain_real(const rr_param *p, rr_real v)
{
    if (p == NULL || !RR_FINITE(v)) {
        return 0;
    }
    if ((p->bounds & RR_PARAM_NO_MIN) == 0u &&
        ((p->bounds & RR_PARAM_MIN_OPEN) ? !(v > p->min_real) : !(v >= p->min_real))) {
        return 0;
    }
    if ((p->bounds & RR_PARAM_NO_MAX) == 0u &&
        ((p->bounds & RR_PARAM_MAX_OPEN) ? !(v < p->max_real) : !(v <= p->max_real))) {
        return 0;
    }
    /* whole numbers (uint32 fields): from 2^32 on every rr_real is whole,
     * below it the cast is defined */
    if (p->type != RR_PARAM_REAL &&
        (!(v >= RR_C(0)) || (v < RR_C(4294967296.0) && v != (rr_real)(uint32_t)v))) {
        return 0;
    }
    return 1;
}
