#include "radreg/igmsra.h"

#include <string.h>

#include "rr_math.h"

#define IGMSRA_MAGIC 0x49474131u /* "IGA1" */
#define IGMSRA_QUALITY_ALPHA RR_C(0.03125) /* 1/32 */
#define IGMSRA_CLIP RR_C(3)          /* clip of |innovation| / sqrt(S) in the likelihood */
#define IGMSRA_MIN_WEIGHT RR_C(1e-6) /* kernel weights below this skip the update */
#define IGMSRA_BANK 0
#define IGMSRA_M_IGMSR 1
#define IGMSRA_M_IGMSRT 2
#define IGMSRA_M_CVKF 3
#define IGMSRA_M_KF 4
#define IGMSRA_M_LONG 5

void rr_igmsra_config_default(rr_igmsra_config *cfg, const rr_sph *sample_noise)
{
    rr_sph n;
    if (cfg == NULL) {
        return;
    }
    n = (sample_noise != NULL) ? *sample_noise : rr_default_sample_noise();
    cfg->noise = n;
    cfg->memory = 1024u;
#define SQ(x) ((x) * (x))
    cfg->q_level.r = SQ(n.r / RR_C(50));
    cfg->q_level.az = SQ(n.az / RR_C(50));
    cfg->q_level.el = SQ(n.el / RR_C(50));
    cfg->q_trend.r = SQ(n.r / RR_C(20000));
    cfg->q_trend.az = SQ(n.az / RR_C(20000));
    cfg->q_trend.el = SQ(n.el / RR_C(20000));
    cfg->q_fast.r = SQ(n.r / RR_C(1000));
    cfg->q_fast.az = SQ(n.az / RR_C(1000));
    cfg->q_fast.el = SQ(n.el / RR_C(1000));
#undef SQ
    cfg->rate_sigma.r = n.r / RR_C(100);
    cfg->rate_sigma.az = n.az / RR_C(100);
    cfg->rate_sigma.el = n.el / RR_C(100);
    cfg->bandwidth_scale = RR_C(4);
    cfg->test_memory = 1024u;
    cfg->complexity = RR_C(1);
    cfg->dispersion = RR_C(1);
    cfg->reseed = RR_C(8);
    cfg->gate = RR_C(16.266236196238129);
    cfg->reacquire = 4u;
    cfg->change_threshold = RR_C(15);
    cfg->lag = 8u;
    cfg->ensemble_memory = 4096u;
    cfg->pool = RR_C(1);
    cfg->sharpness = RR_C(1);
    cfg->long_window = 1024u;
}

rr_status rr_igmsra_config_check(const rr_igmsra_config *cfg)
{
    if (cfg == NULL) {
        return RR_E_ARG;
    }
    if (!rr_sph_positive(&cfg->noise) || cfg->memory < 2u || !rr_sph_positive(&cfg->q_level) ||
        !rr_sph_positive(&cfg->q_trend) || !rr_sph_positive(&cfg->q_fast) ||
        !rr_sph_positive(&cfg->rate_sigma) || !(cfg->bandwidth_scale > RR_C(0)) ||
        !RR_FINITE(cfg->bandwidth_scale) || cfg->test_memory < 2u ||
        cfg->test_memory > 4096u || !(cfg->complexity >= RR_C(0)) ||
        !RR_FINITE(cfg->complexity) || !(cfg->dispersion > RR_C(0)) ||
        !RR_FINITE(cfg->dispersion) || !(cfg->reseed >= RR_C(0)) || !RR_FINITE(cfg->reseed) ||
        !(cfg->gate > RR_C(0)) || !RR_FINITE(cfg->gate) || cfg->reacquire < 1u ||
        cfg->reacquire > RR_IGMSRA_MAX_REACQUIRE || !(cfg->change_threshold >= RR_C(0)) ||
        !RR_FINITE(cfg->change_threshold) || cfg->lag < 1u || cfg->lag > RR_IGMSRA_MAX_LAG ||
        cfg->ensemble_memory < 2u || cfg->ensemble_memory > 65536u ||
        !(cfg->pool >= RR_C(0) && cfg->pool <= RR_C(1)) || !(cfg->sharpness > RR_C(0)) ||
        !RR_FINITE(cfg->sharpness) || cfg->long_window < 2u ||
        cfg->long_window > RR_IGMSRA_MAX_LONG) {
        return RR_E_CONFIG;
    }
    return RR_OK;
}

static rr_real ax(const rr_sph *v, int d)
{
    return (d == 0) ? v->r : (d == 1) ? v->az : v->el;
}

static void set_ax(rr_sph *v, int d, rr_real x)
{
    if (d == 0) {
        v->r = x;
    } else if (d == 1) {
        v->az = x;
    } else {
        v->el = x;
    }
}

/* The prior probabilities exp(-complexity m), normalised. */
static void prior(const rr_igmsra_config *cfg, rr_real pr[RR_IGMSRA_MODES])
{
    rr_real sum = RR_C(0);
    int m;
    for (m = 0; m < RR_IGMSRA_MODES; ++m) {
        pr[m] = RR_EXP(-cfg->complexity * (rr_real)m);
        sum += pr[m];
    }
    for (m = 0; m < RR_IGMSRA_MODES; ++m) {
        pr[m] /= sum;
    }
}

static void update_output(rr_igmsra *s);
static void ensemble_clear(rr_igmsra *s);

/* The members other than the bank forget their samples. */
static void members_reset(rr_igmsra *s)
{
#if RR_IGMSRA_ENSEMBLE
    rr_igmsr_reset(&s->m_igmsr);
    rr_igmsrt_reset(&s->m_igmsrt);
    rr_cvkf_reset(&s->m_cvkf);
    rr_kf_reset(&s->m_kf);
    memset(s->lring, 0, sizeof s->lring);
    memset(&s->lsum, 0, sizeof s->lsum);
    memset(&s->lfresh, 0, sizeof s->lfresh);
    s->lhead = 0u;
    s->llen = 0u;
#else
    (void)s;
#endif
}

#if RR_IGMSRA_ENSEMBLE
/* The long-window member takes a sample. Its sum is kept by adding the new
 * sample and subtracting the one it replaces; so that rounding cannot
 * accumulate, a second sum adds up only the samples written since the ring
 * last wrapped, and when it wraps (the ring then holds exactly those) it
 * replaces the running one: a fresh sum every long_window samples, at O(1). */
static void long_push(rr_igmsra *s, const rr_sph *y)
{
    const uint32_t w = s->cfg.long_window;
    if (s->llen == w) {
        const rr_sph *old = &s->lring[s->lhead];
        s->lsum.r -= old->r;
        s->lsum.az -= old->az;
        s->lsum.el -= old->el;
    } else {
        s->llen++;
    }
    s->lring[s->lhead] = *y;
    s->lsum.r += y->r;
    s->lsum.az += y->az;
    s->lsum.el += y->el;
    s->lfresh.r += y->r;
    s->lfresh.az += y->az;
    s->lfresh.el += y->el;
    s->lhead = (s->lhead + 1u) % w;
    if (s->lhead == 0u) {
        s->lsum = s->lfresh;
        s->lfresh.r = s->lfresh.az = s->lfresh.el = RR_C(0);
    }
}
#endif

/* Every filter starts on level y with variance var_d per axis, rate 0. */
static void start_all(rr_igmsra *s, const rr_sph *y, const rr_sph *var)
{
    rr_real pr[RR_IGMSRA_MODES];
    int m, d;
    prior(&s->cfg, pr);
    for (m = 0; m < RR_IGMSRA_MODES; ++m) {
        for (d = 0; d < 3; ++d) {
            const rr_real rs = ax(&s->cfg.rate_sigma, d);
            s->b[m][d] = ax(y, d);
            s->c[m][d] = RR_C(0);
            s->p[m][d][0] = ax(var, d);
            s->p[m][d][1] = RR_C(0);
            s->p[m][d][2] = (m >= RR_IGMSRA_TREND) ? rs * rs : RR_C(0);
            s->u[m][d] = RR_C(0);
            s->prob[m][d] = pr[m];
        }
    }
    s->gated_run = 0u;
    s->h_head = 0u;
    s->h_len = 0u;
    memset(s->cusum, 0, sizeof s->cusum);
    memset(s->run_sum, 0, sizeof s->run_sum);
    memset(s->run_len, 0, sizeof s->run_len);
    update_output(s);
}

static rr_sph noise_var(const rr_igmsra *s)
{
    rr_sph v;
    v.r = s->cfg.noise.r * s->cfg.noise.r;
    v.az = s->cfg.noise.az * s->cfg.noise.az;
    v.el = s->cfg.noise.el * s->cfg.noise.el;
    return v;
}

void rr_igmsra_reset(rr_igmsra *s)
{
    rr_sph zero, var;
    if (s == NULL) {
        return;
    }
    zero.r = zero.az = zero.el = RR_C(0);
    var = noise_var(s);
    start_all(s, &zero, &var);
    s->count = 0u;
    s->nonfinite_resets = 0u;
    s->used = 0u;
    s->restarts = 0u;
    s->changes = 0u;
    s->t_latest = 0;
    s->quality = RR_C(0);
    memset(s->buf, 0, sizeof s->buf);
    memset(s->hb, 0, sizeof s->hb);
    memset(s->hc, 0, sizeof s->hc);
    memset(s->hp, 0, sizeof s->hp);
    memset(s->ht, 0, sizeof s->ht);
    members_reset(s);
    ensemble_clear(s);
}

rr_status rr_igmsra_init(rr_igmsra *s, const rr_igmsra_config *cfg)
{
    rr_status st;
    if (s == NULL || cfg == NULL) {
        return RR_E_ARG;
    }
    st = rr_igmsra_config_check(cfg);
    if (st != RR_OK) {
        return st;
    }
#if RR_IGMSRA_ENSEMBLE
    {
        /* the members, with their library defaults for this sample noise */
        rr_igmsr_config ic, tc;
        rr_cvkf_config cc;
        rr_kf_config kc;
        rr_igmsr_config_default(&ic, &cfg->noise);
        rr_igmsrt_config_default(&tc, &cfg->noise);
        tc.max_iterations = 1u; /* warm-started from its previous fit each sample */
        rr_cvkf_config_default(&cc, &cfg->noise);
        rr_kf_config_default(&kc, &cfg->noise);
        st = rr_igmsr_init(&s->m_igmsr, &ic);
        if (st == RR_OK) {
            st = rr_igmsrt_init(&s->m_igmsrt, &tc);
        }
        if (st == RR_OK) {
            st = rr_cvkf_init(&s->m_cvkf, &cc);
        }
        if (st == RR_OK) {
            st = rr_kf_init(&s->m_kf, &kc);
        }
        if (st != RR_OK) {
            return st;
        }
    }
#endif
    s->cfg = *cfg;
    s->magic = IGMSRA_MAGIC;
    rr_igmsra_reset(s);
    return RR_OK;
}

/* Uniform weights, no loss, no past estimate. */
static void ensemble_clear(rr_igmsra *s)
{
    int i, d;
    for (i = 0; i < RR_IGMSRA_MEMBERS; ++i) {
        for (d = 0; d < 3; ++d) {
            s->loss[i][d] = RR_C(0);
            s->weight[i][d] = RR_C(1) / (rr_real)RR_IGMSRA_MEMBERS;
        }
    }
    memset(s->mvalue, 0, sizeof s->mvalue);
    memset(s->mstd, 0, sizeof s->mstd);
    memset(s->mh, 0, sizeof s->mh);
    memset(s->mh_valid, 0, sizeof s->mh_valid);
    memset(s->mix_h, 0, sizeof s->mix_h);
    memset(s->mix_loss, 0, sizeof s->mix_loss);
    for (i = 0; i < RR_IGMSRA_MIXTURES; ++i) {
        for (d = 0; d < 3; ++d) {
            s->mix_weight[i][d] = RR_C(1) / (rr_real)RR_IGMSRA_MIXTURES;
        }
    }
    memset(&s->value, 0, sizeof s->value);
    memset(&s->std_error, 0, sizeof s->std_error);
    s->mvalid = 0u;
    s->e_head = 0u;
    s->e_len = 0u;
    s->dominant_member = IGMSRA_BANK;
}

/* The bank's mixture value, its spread, and its dominant mode. */
static void update_output(rr_igmsra *s)
{
    rr_real tot[RR_IGMSRA_MODES] = {RR_C(0), RR_C(0), RR_C(0), RR_C(0)};
    int m, d;
    uint32_t best = 0u;
    for (d = 0; d < 3; ++d) {
        rr_real v = RR_C(0), var = RR_C(0);
        for (m = 0; m < RR_IGMSRA_MODES; ++m) {
            v += s->prob[m][d] * s->b[m][d];
            tot[m] += s->prob[m][d];
        }
        for (m = 0; m < RR_IGMSRA_MODES; ++m) {
            const rr_real e = s->b[m][d] - v;
            var += s->prob[m][d] * (s->p[m][d][0] + e * e);
        }
        set_ax(&s->bank_value, d, v);
        set_ax(&s->bank_std_error, d, RR_SQRT(var));
    }
    for (m = 1; m < RR_IGMSRA_MODES; ++m) {
        if (tot[m] > tot[best]) {
            best = (uint32_t)m;
        }
    }
    s->dominant = best;
}

/* Predicted level, rate and covariance of mode m on axis d after dt s. */
typedef struct pred {
    rr_real b, c, pbb, pbc, pcc;
} pred;

static pred predict(const rr_igmsra *s, int m, int d, rr_real dt)
{
    const rr_real *p = s->p[m][d];
    pred o;
    if (m == RR_IGMSRA_STILL) {
        const rr_real sg = ax(&s->cfg.noise, d);
        const rr_real floor_var = sg * sg / (rr_real)(s->cfg.memory - 1u);
        o.b = s->b[m][d];
        o.c = RR_C(0);
        /* bounded memory: the gain never falls below 1 / memory */
        o.pbb = (p[0] > floor_var) ? p[0] : floor_var;
        o.pbc = o.pcc = RR_C(0);
    } else if (m == RR_IGMSRA_LEVEL) {
        o.b = s->b[m][d];
        o.c = RR_C(0);
        o.pbb = p[0] + ax(&s->cfg.q_level, d) * dt;
        o.pbc = o.pcc = RR_C(0);
    } else {
        const rr_real q = ax(m == RR_IGMSRA_TREND ? &s->cfg.q_trend : &s->cfg.q_fast, d);
        o.b = s->b[m][d] + dt * s->c[m][d];
        o.c = s->c[m][d];
        o.pbb = p[0] + dt * (RR_C(2) * p[1] + dt * p[2]) + q * dt * dt * dt / RR_C(3);
        o.pbc = p[1] + dt * p[2] + q * dt * dt / RR_C(2);
        o.pcc = p[2] + q * dt;
    }
    return o;
}

static rr_real clip(rr_real x, rr_real lim)
{
    return (x > lim) ? lim : (x < -lim) ? -lim : x;
}

/* Softmax weights exp(-scale (f - min f)) over the entries set in `use`
 * (the bank's mode probabilities, the ensemble's member and mixture weights). */
static void softmax(rr_real *w, const rr_real *f, int n, uint32_t use, rr_real scale)
{
    rr_real lo = RR_REAL_MAX, sum = RR_C(0);
    int i;
    for (i = 0; i < n; ++i) {
        if (((use >> i) & 1u) && f[i] < lo) {
            lo = f[i];
        }
    }
    for (i = 0; i < n; ++i) {
        w[i] = ((use >> i) & 1u) ? RR_EXP(-(scale * (f[i] - lo))) : RR_C(0);
        sum += w[i];
    }
    for (i = 0; i < n; ++i) {
        w[i] /= sum; /* sum >= 1: the smallest f has weight 1 */
    }
}

/* The bank's update (and the argument checks of a push). */
static rr_status bank_push(rr_igmsra *s, const rr_sph *sample, rr_time_us t)
{
    pred pr[RR_IGMSRA_MODES][3];
    rr_real w[RR_IGMSRA_MODES];
    rr_real nis_dom = RR_C(0), nis_q = RR_C(0);
    rr_real dt, alpha, h2;
    int m, d;
    if (s == NULL || sample == NULL) {
        return RR_E_ARG;
    }
    if (s->magic != IGMSRA_MAGIC || rr_igmsra_config_check(&s->cfg) != RR_OK ||
        s->dominant >= (uint32_t)RR_IGMSRA_MODES || s->gated_run >= s->cfg.reacquire) {
        return RR_E_STATE;
    }
    if (!rr_sph_finite(sample)) {
        return RR_E_NONFINITE;
    }
    if (!rr_time_ok(t)) {
        return RR_E_ARG;
    }
    if (s->count > 0u && t < s->t_latest) {
        return RR_E_TIME;
    }
    if (s->count == 0u) {
        const rr_sph var = noise_var(s);
        start_all(s, sample, &var);
        s->used = 1u;
        s->quality = RR_C(1);
        s->count = 1u;
        s->t_latest = t;
        return RR_OK;
    }
    dt = rr_us_to_s(t - s->t_latest);
    h2 = s->cfg.bandwidth_scale * s->cfg.bandwidth_scale;
    for (m = 0; m < RR_IGMSRA_MODES; ++m) {
        rr_real g = RR_C(0);
        for (d = 0; d < 3; ++d) {
            const rr_real sg = ax(&s->cfg.noise, d);
            const rr_real nu = ax(sample, d) - (pr[m][d] = predict(s, m, d, dt)).b;
            const rr_real sv = pr[m][d].pbb + sg * sg;
            g += nu * nu / sv;
            if ((uint32_t)m == s->dominant) {
                nis_dom += nu * nu / sv;
            }
        }
        w[m] = RR_EXP(RR_C(-0.5) * g / h2);
    }
    for (d = 0; d < 3; ++d) {
        const rr_real sg = ax(&s->cfg.noise, d);
        const rr_real e = ax(sample, d) - ax(&s->value, d);
        nis_q += e * e / (sg * sg);
    }
    s->quality += IGMSRA_QUALITY_ALPHA *
                  ((nis_q <= RR_C(RR_QUALITY_GATE_CHI2) ? RR_C(1) : RR_C(0)) - s->quality);
    if (s->count < UINT32_MAX) {
        s->count++;
    }
    s->t_latest = t;

    /* Re-acquisition: a run of samples outside the dominant mode's gate. */
    if (nis_dom > s->cfg.gate) {
        s->buf[s->gated_run++] = *sample;
        if (s->gated_run >= s->cfg.reacquire) {
            rr_sph mean, var;
            uint32_t i;
            const rr_real n = (rr_real)s->gated_run;
            mean.r = mean.az = mean.el = RR_C(0);
            for (i = 0u; i < s->gated_run; ++i) {
                mean.r += s->buf[i].r / n;
                mean.az += s->buf[i].az / n;
                mean.el += s->buf[i].el / n;
            }
            var = noise_var(s);
            var.r /= n;
            var.az /= n;
            var.el /= n;
            start_all(s, &mean, &var);
            s->used = s->gated_run;
            s->restarts++;
            s->gated_run = 0u;
            return RR_OK;
        }
    } else {
        s->gated_run = 0u;
    }

    /* Per-axis change detector on the mixture's prediction. */
    if (s->cfg.change_threshold > RR_C(0)) {
        for (d = 0; d < 3; ++d) {
            const rr_real sg = ax(&s->cfg.noise, d);
            rr_real yp = RR_C(0), pp = RR_C(0), z;
            int k;
            for (m = 0; m < RR_IGMSRA_MODES; ++m) {
                yp += s->prob[m][d] * pr[m][d].b;
                pp += s->prob[m][d] * pr[m][d].pbb;
            }
            z = clip((ax(sample, d) - yp) / RR_SQRT(sg * sg + pp), IGMSRA_CLIP);
            for (k = 0; k < 2; ++k) {
                const rr_real zk = (k == 0) ? z : -z;
                s->cusum[d][k] += zk - RR_C(0.5);
                if (s->cusum[d][k] <= RR_C(0)) {
                    s->cusum[d][k] = RR_C(0);
                    s->run_sum[d][k] = RR_C(0);
                    s->run_len[d][k] = 0u;
                } else {
                    s->run_sum[d][k] += ax(sample, d);
                    s->run_len[d][k]++;
                }
            }
            for (k = 0; k < 2; ++k) {
                if (s->cusum[d][k] > s->cfg.change_threshold && s->run_len[d][k] > 0u) {
                    const rr_real n = (rr_real)s->run_len[d][k];
                    const rr_real lvl = s->run_sum[d][k] / n;
                    for (m = 0; m < RR_IGMSRA_MODES; ++m) {
                        /* the level restarts; a rate, if any, is kept */
                        pr[m][d].b = lvl;
                        pr[m][d].pbb = sg * sg / n;
                        pr[m][d].pbc = RR_C(0);
                        s->u[m][d] = RR_C(0);
                    }
                    s->cusum[d][0] = s->cusum[d][1] = RR_C(0);
                    s->run_sum[d][0] = s->run_sum[d][1] = RR_C(0);
                    s->run_len[d][0] = s->run_len[d][1] = 0u;
                    s->changes++;
                    break;
                }
            }
        }
    }

    /* Robust updates (one mean-shift step each) and the innovation tests. */
    alpha = RR_C(1) / (rr_real)s->cfg.test_memory;
    for (m = 0; m < RR_IGMSRA_MODES; ++m) {
        for (d = 0; d < 3; ++d) {
            const rr_real sg = ax(&s->cfg.noise, d);
            const pred *q = &pr[m][d];
            const rr_real nu = ax(sample, d) - q->b;
            const rr_real sv = q->pbb + sg * sg;
            rr_real *p = s->p[m][d];
            {
                /* discounted robust predictive log-likelihood (relative to
                 * sigma^2; the squared innovation clipped at 3^2), of the
                 * prediction made `lag` samples ago (the newest one until
                 * the ring holds that many states) */
                rr_real nul = nu, svl = sv, e2, ll;
                if (s->h_len >= s->cfg.lag) {
                    const uint32_t slot =
                        (s->h_head + RR_IGMSRA_MAX_LAG - s->cfg.lag) % RR_IGMSRA_MAX_LAG;
                    const rr_real dl = rr_us_to_s(t - s->ht[slot]);
                    nul = ax(sample, d) - (s->hb[slot][m][d] + dl * s->hc[slot][m][d]);
                    svl = s->hp[slot][m][d] + sg * sg +
                          ((m == RR_IGMSRA_LEVEL) ? ax(&s->cfg.q_level, d) * dl : RR_C(0));
                }
                e2 = nul * nul / svl;
                ll = RR_C(-0.5) * ((e2 < IGMSRA_CLIP * IGMSRA_CLIP)
                                                     ? e2 : IGMSRA_CLIP * IGMSRA_CLIP) -
                                   RR_C(0.5) * RR_LOG(svl / (sg * sg));
                s->u[m][d] = (RR_C(1) - alpha) * s->u[m][d] + ll;
            }
            if (w[m] > IGMSRA_MIN_WEIGHT) {
                const rr_real se = q->pbb + sg * sg / w[m];
                const rr_real kb = q->pbb / se, kc = q->pbc / se;
                s->b[m][d] = q->b + kb * nu;
                s->c[m][d] = q->c + kc * nu;
                p[0] = q->pbb - kb * q->pbb;
                p[1] = q->pbc - kb * q->pbc;
                p[2] = q->pcc - kc * q->pbc;
            } else {
                s->b[m][d] = q->b;
                s->c[m][d] = q->c;
                p[0] = q->pbb;
                p[1] = q->pbc;
                p[2] = q->pcc;
            }
        }
    }
    /* Mode probabilities per axis: prior x likelihood of the averages. */
    for (d = 0; d < 3; ++d) {
        rr_real nlp[RR_IGMSRA_MODES], pm[RR_IGMSRA_MODES];
        int dom = 0;
        for (m = 0; m < RR_IGMSRA_MODES; ++m) {
            /* minus the log posterior, up to a constant */
            nlp[m] = s->cfg.complexity * (rr_real)m - s->u[m][d] / s->cfg.dispersion;
            if (nlp[m] < nlp[dom]) {
                dom = m;
            }
        }
        softmax(pm, nlp, RR_IGMSRA_MODES, (1u << RR_IGMSRA_MODES) - 1u, RR_C(1));
        for (m = 0; m < RR_IGMSRA_MODES; ++m) {
            s->prob[m][d] = pm[m];
        }
        /* Interaction: a clearly wrong mode restarts from the dominant one's
         * level (and rate, if it has one); its statistic is kept, so it
         * returns only once its own predictions are right again. */
        if (s->cfg.reseed > RR_C(0)) {
            for (m = 0; m < RR_IGMSRA_MODES; ++m) {
                if (m != dom && (s->u[dom][d] - s->u[m][d]) / s->cfg.dispersion > s->cfg.reseed) {
                    s->b[m][d] = s->b[dom][d];
                    if (s->p[m][d][0] < s->p[dom][d][0]) {
                        s->p[m][d][0] = s->p[dom][d][0];
                    }
                    if (m >= RR_IGMSRA_TREND) {
                        s->c[m][d] = (dom >= RR_IGMSRA_TREND) ? s->c[dom][d] : RR_C(0);
                        s->p[m][d][1] = RR_C(0);
                    }
                }
            }
        }
    }
    if (s->used < UINT32_MAX) {
        s->used++;
    }
    for (m = 0; m < RR_IGMSRA_MODES; ++m) {
        for (d = 0; d < 3; ++d) {
            s->hb[s->h_head][m][d] = s->b[m][d];
            s->hc[s->h_head][m][d] = s->c[m][d];
            s->hp[s->h_head][m][d] = s->p[m][d][0];
        }
    }
    s->ht[s->h_head] = t;
    s->h_head = (s->h_head + 1u) % RR_IGMSRA_MAX_LAG;
    if (s->h_len < RR_IGMSRA_MAX_LAG) {
        s->h_len++;
    }
    update_output(s);
    return RR_OK;
}

/* The members' estimates after the newest sample (a member without one,
 * or whose push failed, is left out of the weights). */
static void members_push(rr_igmsra *s, const rr_sph *sample, rr_time_us t)
{
    rr_estimate e;
    rr_status st[RR_IGMSRA_MEMBERS];
    int i;
    st[IGMSRA_BANK] = RR_OK;
#if RR_IGMSRA_ENSEMBLE
    st[IGMSRA_M_IGMSR] = rr_igmsr_push(&s->m_igmsr, sample, t);
    st[IGMSRA_M_IGMSRT] = rr_igmsrt_push(&s->m_igmsrt, sample, t);
    st[IGMSRA_M_CVKF] = rr_cvkf_push(&s->m_cvkf, sample, t);
    /* KF has no robustness of its own: it takes only the samples inside the
     * bank's gate (the other members have their kernels or gate) */
    st[IGMSRA_M_KF] = (s->gated_run == 0u) ? rr_kf_push(&s->m_kf, sample, t) : RR_OK;
    if (s->gated_run == 0u) {
        long_push(s, sample);
    }
    st[IGMSRA_M_LONG] = (s->llen > 0u) ? RR_OK : RR_E_EMPTY;
#else
    (void)sample;
    (void)t;
#endif
    s->mvalid = 0u;
    for (i = 0; i < RR_IGMSRA_MEMBERS; ++i) {
        rr_status g;
        if (i == IGMSRA_BANK) {
            e.value = s->bank_value;
            e.std_error = s->bank_std_error;
            g = RR_OK;
#if RR_IGMSRA_ENSEMBLE
        } else if (i == IGMSRA_M_IGMSR) {
            g = rr_igmsr_get(&s->m_igmsr, &e);
        } else if (i == IGMSRA_M_IGMSRT) {
            g = rr_igmsrt_get(&s->m_igmsrt, &e);
        } else if (i == IGMSRA_M_CVKF) {
            g = rr_cvkf_get(&s->m_cvkf, &e);
        } else if (i == IGMSRA_M_KF) {
            g = rr_kf_get(&s->m_kf, &e);
        } else {
            const rr_real n = (rr_real)((s->llen > 0u) ? s->llen : 1u), sq = RR_SQRT(n);
            e.value.r = s->lsum.r / n;
            e.value.az = s->lsum.az / n;
            e.value.el = s->lsum.el / n;
            e.std_error.r = s->cfg.noise.r / sq;
            e.std_error.az = s->cfg.noise.az / sq;
            e.std_error.el = s->cfg.noise.el / sq;
            g = RR_OK;
#endif
        }
        if (st[i] == RR_OK && g == RR_OK && rr_sph_finite(&e.value) &&
            rr_sph_finite(&e.std_error)) {
            s->mvalue[i] = e.value;
            s->mstd[i] = e.std_error;
            s->mvalid |= 1u << i;
        }
    }
}

/* Discounted clipped squared error of `past` (the estimate made `lag`
 * samples before) against the sample, per axis; the clip when there was none. */
static void score(rr_real loss[3], const rr_sph *sample, const rr_sph *past, int valid,
                  const rr_sph *noise, rr_real keep)
{
    const rr_real clip2 = IGMSRA_CLIP * IGMSRA_CLIP;
    int d;
    for (d = 0; d < 3; ++d) {
        rr_real e2 = clip2;
        if (valid) {
            const rr_real z = (ax(sample, d) - ax(past, d)) / ax(noise, d);
            e2 = (z * z < clip2) ? z * z : clip2;
        }
        loss[d] = keep * loss[d] + e2;
    }
}

/* Score the estimates made `lag` samples ago, take the new ones, weigh: two
 * mixtures of the members (weights from the losses pooled over the axes by
 * `pool`, and from each axis's own), then the two mixed by their own lagged
 * scores, so that the pooling is used where the axes agree. */
static void ensemble_push(rr_igmsra *s, const rr_sph *sample, rr_time_us t)
{
    const rr_real scale = RR_C(0.5) * s->cfg.sharpness;
    rr_real tot[RR_IGMSRA_MEMBERS], mean[RR_IGMSRA_MEMBERS];
    rr_real mw[RR_IGMSRA_MIXTURES][RR_IGMSRA_MEMBERS][3];
    uint32_t use;
    int i, j, d;
    if (s->e_len >= s->cfg.lag) {
        const uint32_t slot = (s->e_head + RR_IGMSRA_MAX_LAG - s->cfg.lag) % RR_IGMSRA_MAX_LAG;
        const rr_real keep = RR_C(1) - RR_C(1) / (rr_real)s->cfg.ensemble_memory;
        for (i = 0; i < RR_IGMSRA_MEMBERS; ++i) {
            score(s->loss[i], sample, &s->mh[slot][i], (int)((s->mh_valid[slot] >> i) & 1u),
                  &s->cfg.noise, keep);
        }
        for (j = 0; j < RR_IGMSRA_MIXTURES; ++j) {
            score(s->mix_loss[j], sample, &s->mix_h[slot][j], 1, &s->cfg.noise, keep);
        }
    }
    members_push(s, sample, t);
    /* a member is weighed once it has been scored: the bank alone until then */
    use = (s->e_len >= s->cfg.lag) ? s->mvalid : (s->mvalid & (1u << IGMSRA_BANK));
    for (i = 0; i < RR_IGMSRA_MEMBERS; ++i) {
        s->mh[s->e_head][i] = s->mvalue[i];
        tot[i] = RR_C(0);
    }
    s->mh_valid[s->e_head] = s->mvalid;
    for (i = 0; i < RR_IGMSRA_MEMBERS; ++i) {
        mean[i] = (s->loss[i][0] + s->loss[i][1] + s->loss[i][2]) / RR_C(3);
    }
    for (j = 0; j < RR_IGMSRA_MIXTURES; ++j) {
        const rr_real pool = (j == 0) ? s->cfg.pool : RR_C(0);
        for (d = 0; d < 3; ++d) {
            rr_real f[RR_IGMSRA_MEMBERS], w[RR_IGMSRA_MEMBERS], v = RR_C(0);
            for (i = 0; i < RR_IGMSRA_MEMBERS; ++i) {
                f[i] = (RR_C(1) - pool) * s->loss[i][d] + pool * mean[i];
            }
            softmax(w, f, RR_IGMSRA_MEMBERS, use, scale);
            for (i = 0; i < RR_IGMSRA_MEMBERS; ++i) {
                mw[j][i][d] = w[i];
                v += w[i] * ax(&s->mvalue[i], d);
            }
            set_ax(&s->mix_h[s->e_head][j], d, v);
        }
    }
    for (d = 0; d < 3; ++d) {
        rr_real f[RR_IGMSRA_MIXTURES], u[RR_IGMSRA_MIXTURES], v = RR_C(0), var = RR_C(0);
        for (j = 0; j < RR_IGMSRA_MIXTURES; ++j) {
            f[j] = s->mix_loss[j][d];
        }
        softmax(u, f, RR_IGMSRA_MIXTURES, (1u << RR_IGMSRA_MIXTURES) - 1u, scale);
        for (i = 0; i < RR_IGMSRA_MEMBERS; ++i) {
            rr_real w = RR_C(0);
            for (j = 0; j < RR_IGMSRA_MIXTURES; ++j) {
                w += u[j] * mw[j][i][d];
            }
            s->weight[i][d] = w; /* the member's effective weight */
            v += w * ax(&s->mvalue[i], d);
            tot[i] += w;
        }
        for (i = 0; i < RR_IGMSRA_MEMBERS; ++i) {
            const rr_real e = ax(&s->mvalue[i], d) - v, se = ax(&s->mstd[i], d);
            var += s->weight[i][d] * (se * se + e * e);
        }
        for (j = 0; j < RR_IGMSRA_MIXTURES; ++j) {
            s->mix_weight[j][d] = u[j];
        }
        set_ax(&s->value, d, v);
        set_ax(&s->std_error, d, RR_SQRT(var));
    }
    s->e_head = (s->e_head + 1u) % RR_IGMSRA_MAX_LAG;
    if (s->e_len < RR_IGMSRA_MAX_LAG) {
        s->e_len++;
    }
    s->dominant_member = IGMSRA_BANK;
    for (i = 1; i < RR_IGMSRA_MEMBERS; ++i) {
        if (tot[i] > tot[s->dominant_member]) {
            s->dominant_member = (uint32_t)i;
        }
    }
}

static rr_status igmsra_push(rr_igmsra *s, const rr_sph *sample, rr_time_us t)
{
    const uint32_t restarts = (s != NULL) ? s->restarts : 0u;
    const rr_status st = bank_push(s, sample, t);
    if (st == RR_OK) {
        if (s->restarts != restarts) {
            /* a confirmed large step: the other members restart with the
             * bank, and the bank alone speaks until they have been scored */
            members_reset(s);
            ensemble_clear(s);
        }
        ensemble_push(s, sample, t);
    }
    return st;
}

rr_status rr_igmsra_get(const rr_igmsra *s, rr_estimate *out)
{
    if (s == NULL || out == NULL) {
        return RR_E_ARG;
    }
    memset(out, 0, sizeof *out);
    if (s->count == 0u) {
        return RR_E_EMPTY;
    }
    out->value = s->value;
    out->std_error = s->std_error;
    out->quality = s->quality;
    out->count = s->count;
    out->window = s->used;
    out->iterations = 1u;
#if RR_IGMSRA_ENSEMBLE
    {
        rr_estimate m;
        if (rr_igmsr_get(&s->m_igmsr, &m) == RR_OK) {
            out->iterations = m.iterations;
        }
    }
#endif
    out->t = s->t_latest;
    return RR_OK;
}

rr_status rr_igmsra_mode(const rr_igmsra *s, uint32_t *mode, rr_real *probs)
{
    int m, d;
    if (s == NULL || mode == NULL) {
        return RR_E_ARG;
    }
    *mode = (s->dominant_member == IGMSRA_BANK)
                ? s->dominant
                : (uint32_t)RR_IGMSRA_MODES + s->dominant_member - 1u;
    if (probs != NULL) {
        for (m = 0; m < RR_IGMSRA_MODES; ++m) {
            for (d = 0; d < 3; ++d) {
                probs[m * 3 + d] = s->prob[m][d];
            }
        }
    }
    return (s->count == 0u) ? RR_E_EMPTY : RR_OK;
}

rr_status rr_igmsra_weights(const rr_igmsra *s, rr_real *weights)
{
    int i, d;
    if (s == NULL || weights == NULL) {
        return RR_E_ARG;
    }
    for (i = 0; i < RR_IGMSRA_MEMBERS; ++i) {
        for (d = 0; d < 3; ++d) {
            weights[i * 3 + d] = s->weight[i][d];
        }
    }
    return (s->count == 0u) ? RR_E_EMPTY : RR_OK;
}

const char *rr_igmsra_mode_name(uint32_t mode)
{
    static const char *const names[RR_IGMSRA_MODE_IDS] = {
        "still", "level", "trend", "fast", "window", "line", "velocity", "walk", "long"};
    return (mode < (uint32_t)RR_IGMSRA_MODE_IDS) ? names[mode] : "?";
}

uint32_t rr_igmsra_restarts(const rr_igmsra *s)
{
    return (s == NULL) ? 0u : s->restarts;
}

rr_status rr_igmsra_shift_time(rr_igmsra *s, rr_time_us delta_us)
{
    uint32_t k;
    rr_status st = RR_OK;
    if (s == NULL) {
        return RR_E_ARG;
    }
#if RR_IGMSRA_ENSEMBLE
    st = rr_igmsr_shift_time(&s->m_igmsr, delta_us);
    if (st == RR_OK) {
        st = rr_igmsrt_shift_time(&s->m_igmsrt, delta_us);
    }
    if (st == RR_OK) {
        st = rr_cvkf_shift_time(&s->m_cvkf, delta_us);
    }
    if (st == RR_OK) {
        st = rr_kf_shift_time(&s->m_kf, delta_us);
    }
#endif
    s->t_latest = rr_time_shift(s->t_latest, delta_us);
    for (k = 0u; k < RR_IGMSRA_MAX_LAG; ++k) {
        s->ht[k] = rr_time_shift(s->ht[k], delta_us);
    }
    return st;
}

/* Whether column d of w[n][3] is a distribution: every entry in [0, 1], the
 * sum 1 (to 1e-3), and, with loss not NULL, every loss[i][d] finite, >= 0. */
static int distribution_ok(const rr_real (*w)[3], const rr_real (*loss)[3], int n, int d)
{
    rr_real sum = RR_C(0);
    int i;
    for (i = 0; i < n; ++i) {
        if (!(w[i][d] >= RR_C(0) && w[i][d] <= RR_C(1)) ||
            (loss != NULL && (!RR_FINITE(loss[i][d]) || loss[i][d] < RR_C(0)))) {
            return 0;
        }
        sum += w[i][d];
    }
    return RR_FABS(sum - RR_C(1)) <= RR_C(1e-3);
}

/* The ensemble's part of rr_igmsra_check. */
static rr_status ensemble_check(const rr_igmsra *s)
{
    int i, d;
    if (s->h_head >= RR_IGMSRA_MAX_LAG || s->h_len > RR_IGMSRA_MAX_LAG ||
        s->e_head >= RR_IGMSRA_MAX_LAG || s->e_len > RR_IGMSRA_MAX_LAG ||
        s->dominant_member >= (uint32_t)RR_IGMSRA_MEMBERS ||
        s->mvalid >= (1u << RR_IGMSRA_MEMBERS)) {
        return RR_E_STATE;
    }
#if RR_IGMSRA_ENSEMBLE
    if (rr_igmsr_check(&s->m_igmsr) != RR_OK || rr_igmsrt_check(&s->m_igmsrt) != RR_OK ||
        rr_cvkf_check(&s->m_cvkf) != RR_OK || rr_kf_check(&s->m_kf) != RR_OK ||
        s->llen > s->cfg.long_window || s->lhead >= s->cfg.long_window ||
        !rr_sph_finite(&s->lsum) || !rr_sph_finite(&s->lfresh)) {
        return RR_E_STATE;
    }
    for (i = 0; i < (int)s->llen; ++i) {
        if (!rr_sph_finite(&s->lring[i])) {
            return RR_E_STATE;
        }
    }
#endif
    for (i = 0; i < RR_IGMSRA_MEMBERS; ++i) {
        if (!rr_sph_finite(&s->mvalue[i]) || !rr_sph_finite(&s->mstd[i])) {
            return RR_E_STATE;
        }
    }
    for (d = 0; d < 3; ++d) {
        if (!distribution_ok(s->weight, s->loss, RR_IGMSRA_MEMBERS, d) ||
            !distribution_ok(s->mix_weight, s->mix_loss, RR_IGMSRA_MIXTURES, d)) {
            return RR_E_STATE;
        }
    }
    for (i = 0; i < (int)RR_IGMSRA_MAX_LAG; ++i) {
        int m;
        if (s->mh_valid[i] >= (1u << RR_IGMSRA_MEMBERS) || !rr_sph_finite(&s->mix_h[i][0]) ||
            !rr_sph_finite(&s->mix_h[i][1])) {
            return RR_E_STATE;
        }
        for (m = 0; m < RR_IGMSRA_MEMBERS; ++m) {
            if (!rr_sph_finite(&s->mh[i][m])) {
                return RR_E_STATE;
            }
        }
        for (m = 0; m < RR_IGMSRA_MODES; ++m) {
            for (d = 0; d < 3; ++d) {
                if (!RR_FINITE(s->hb[i][m][d]) || !RR_FINITE(s->hc[i][m][d]) ||
                    !RR_FINITE(s->hp[i][m][d]) || s->hp[i][m][d] < RR_C(0)) {
                    return RR_E_STATE;
                }
            }
        }
    }
    return RR_OK;
}

rr_status rr_igmsra_check(const rr_igmsra *s)
{
    int m, d;
    if (s == NULL) {
        return RR_E_ARG;
    }
    if (s->magic != IGMSRA_MAGIC || rr_igmsra_config_check(&s->cfg) != RR_OK ||
        s->dominant >= (uint32_t)RR_IGMSRA_MODES || s->gated_run >= s->cfg.reacquire ||
        s->used > s->count || !rr_sph_finite(&s->value) || !rr_sph_finite(&s->std_error) ||
        !rr_sph_finite(&s->bank_value) || !rr_sph_finite(&s->bank_std_error) ||
        !(s->quality >= RR_C(0) && s->quality <= RR_C(1))) {
        return RR_E_STATE;
    }
    for (d = 0; d < 3; ++d) {
        for (m = 0; m < RR_IGMSRA_MODES; ++m) {
            const rr_real *p = s->p[m][d];
            if (!RR_FINITE(s->b[m][d]) || !RR_FINITE(s->c[m][d]) || !RR_FINITE(s->u[m][d]) ||
                !RR_FINITE(p[0]) || !RR_FINITE(p[1]) || !RR_FINITE(p[2]) || !(p[0] > RR_C(0)) ||
                p[2] < RR_C(0) || s->u[m][d] > RR_C(0)) {
                return RR_E_STATE;
            }
        }
        if (!distribution_ok(s->prob, NULL, RR_IGMSRA_MODES, d)) {
            return RR_E_STATE;
        }
    }
    return ensemble_check(s);
}

rr_status rr_igmsra_push(rr_igmsra *s, const rr_sph *sample, rr_time_us t)
{
    rr_estimate e;
    const rr_status st = igmsra_push(s, sample, t);
    /* Never RR_OK with an estimate that overflowed: reset, count, report. */
    if (st == RR_OK && rr_igmsra_get(s, &e) == RR_OK && !rr_estimate_finite(&e)) {
        const uint32_t n = s->nonfinite_resets;
        rr_igmsra_reset(s);
        s->nonfinite_resets = rr_count_up(n);
        return RR_E_NONFINITE;
    }
    return st;
}
