#include "radreg/platform.h"

#include <string.h>

#include "radreg/geometry.h"
#include "radreg/igmsr.h"
#include "rr_math.h"

#define PLATFORM_MAGIC 0x504C4154u /* "PLAT" */
#define NS RR_PLATFORM_NSTATE
#define NP RR_PLATFORM_NPARAM

static const char *const param_names[NP] = {"site_x", "site_y", "site_z",
                                            "pitch",  "roll",   "clock"};

const char *rr_platform_param_name(int i)
{
    return (i >= 0 && i < NP) ? param_names[i] : "?";
}

void rr_platform_config_default(rr_platform_config *cfg, const rr_sph *sample_noise)
{
    if (cfg == NULL) {
        return;
    }
    cfg->groups = 0u;
    cfg->noise = (sample_noise != NULL) ? *sample_noise : rr_default_sample_noise();
    cfg->bias_prior.r = RR_C(800.0);
    cfg->bias_prior.az = RR_C(2.0) * RR_PI / RR_C(180.0);
    cfg->bias_prior.el = cfg->bias_prior.az;
    cfg->bias_walk.r = RR_C(0.01) * cfg->noise.r;
    cfg->bias_walk.az = RR_C(0.01) * cfg->noise.az;
    cfg->bias_walk.el = RR_C(0.01) * cfg->noise.el;
    cfg->prior_site_m = RR_C(300.0);
    cfg->prior_tilt_rad = RR_PI / RR_C(180.0);
    cfg->prior_clock_s = RR_C(1.0);
    cfg->max_se_ratio = RR_C(0.25);
    cfg->min_samples = 30u;
    cfg->min_significance = RR_C(3.0);
    cfg->gate_chi2 = RR_C(16.266236196238129);
    cfg->kernel_scale = RR_C(RR_IGMSR_DEFAULT_BANDWIDTH_SCALE);
    cfg->min_cos_el = RR_C(0.08715574274765817);
}

static int positive(rr_real v)
{
    return RR_FINITE(v) && v > RR_C(0);
}

rr_status rr_platform_config_check(const rr_platform_config *cfg)
{
    if (cfg == NULL) {
        return RR_E_ARG;
    }
    if ((cfg->groups & ~RR_PLATFORM_ALL) != 0u || !rr_sph_positive(&cfg->noise) ||
        !rr_sph_positive(&cfg->bias_prior) || !rr_sph_finite(&cfg->bias_walk) ||
        cfg->bias_walk.r < RR_C(0) || cfg->bias_walk.az < RR_C(0) ||
        cfg->bias_walk.el < RR_C(0) || !positive(cfg->prior_site_m) ||
        !positive(cfg->prior_tilt_rad) || !positive(cfg->prior_clock_s) ||
        !positive(cfg->max_se_ratio) || !(cfg->max_se_ratio < RR_C(1)) ||
        !RR_FINITE(cfg->min_significance) || cfg->min_significance < RR_C(0) ||
        !positive(cfg->gate_chi2) || !positive(cfg->kernel_scale) ||
        !positive(cfg->min_cos_el) || !(cfg->min_cos_el < RR_C(1))) {
        return RR_E_CONFIG;
    }
    return RR_OK;
}

rr_status rr_platform_config_set(rr_platform_config *cfg, const char *key, double value)
{
    static const struct {
        const char *key;
        uint32_t bit;
    } groups[] = {{"site", RR_PLATFORM_SITE}, {"tilt", RR_PLATFORM_TILT},
                  {"clock", RR_PLATFORM_CLOCK}};
    size_t i;
    rr_real *target = NULL;
    if (cfg == NULL || key == NULL) {
        return RR_E_ARG;
    }
    if (value != value) {
        return RR_E_CONFIG;
    }
    for (i = 0; i < sizeof groups / sizeof groups[0]; ++i) {
        if (strcmp(key, groups[i].key) == 0) {
            if (value != 0.0 && value != 1.0) {
                return RR_E_CONFIG;
            }
            cfg->groups = (value == 1.0) ? (cfg->groups | groups[i].bit)
                                         : (cfg->groups & ~groups[i].bit);
            return RR_OK;
        }
    }
    if (strcmp(key, "min_samples") == 0) {
        if (!(value >= 0.0) || !(value < 4294967296.0) || value != (double)(uint32_t)value) {
            return RR_E_CONFIG;
        }
        cfg->min_samples = (uint32_t)value;
        return RR_OK;
    }
    if (strcmp(key, "prior_site_m") == 0) {
        target = &cfg->prior_site_m;
    } else if (strcmp(key, "prior_tilt_rad") == 0) {
        target = &cfg->prior_tilt_rad;
    } else if (strcmp(key, "prior_clock_s") == 0) {
        target = &cfg->prior_clock_s;
    } else if (strcmp(key, "min_significance") == 0) {
        target = &cfg->min_significance;
    } else if (strcmp(key, "max_se_ratio") == 0) {
        target = &cfg->max_se_ratio;
    } else if (strcmp(key, "gate_chi2") == 0) {
        target = &cfg->gate_chi2;
    } else if (strcmp(key, "kernel_scale") == 0) {
        target = &cfg->kernel_scale;
    } else if (strcmp(key, "min_cos_el") == 0) {
        target = &cfg->min_cos_el;
    } else if (strcmp(key, "bias_walk_r") == 0) {
        target = &cfg->bias_walk.r;
    } else if (strcmp(key, "bias_walk_az") == 0) {
        target = &cfg->bias_walk.az;
    } else if (strcmp(key, "bias_walk_el") == 0) {
        target = &cfg->bias_walk.el;
    } else if (strcmp(key, "bias_prior_r") == 0) {
        target = &cfg->bias_prior.r;
    } else if (strcmp(key, "bias_prior_az") == 0) {
        target = &cfg->bias_prior.az;
    } else if (strcmp(key, "bias_prior_el") == 0) {
        target = &cfg->bias_prior.el;
    } else if (strcmp(key, "noise_r") == 0) {
        target = &cfg->noise.r;
    } else if (strcmp(key, "noise_az") == 0) {
        target = &cfg->noise.az;
    } else if (strcmp(key, "noise_el") == 0) {
        target = &cfg->noise.el;
    } else {
        return RR_E_CONFIG;
    }
    *target = (rr_real)value;
    return RR_OK;
}

static void clear_state(rr_platform *pl)
{
    uint32_t i, k;
    for (i = 0; i < NS; ++i) {
        pl->x[i] = RR_C(0);
        for (k = 0; k < NS; ++k) {
            pl->p[i][k] = (i == k && pl->active[i]) ? RR_C(1) : RR_C(0);
        }
    }
    for (i = 0; i < NP; ++i) {
        pl->guarded[i] = RR_C(0);
        pl->se[i] = pl->active[3u + i] ? pl->scale[3u + i] : RR_C(0);
        pl->status[i] = (uint8_t)(pl->active[3u + i] ? RR_PARAM_UNOBSERVABLE : RR_PARAM_OFF);
    }
    pl->t_last = 0;
    pl->clock_info = RR_C(0);
    pl->clock_noise = RR_C(0);
    pl->clock_removed = RR_C(0);
    pl->updates = 0u;
    pl->refused = 0u;
    pl->any = 0u;
}

rr_status rr_platform_init(rr_platform *pl, const rr_platform_config *cfg)
{
    rr_status st;
    uint32_t g, i;
    if (pl == NULL || cfg == NULL) {
        return RR_E_ARG;
    }
    st = rr_platform_config_check(cfg);
    if (st != RR_OK) {
        return st;
    }
    pl->cfg = *cfg;
    g = cfg->groups;
    pl->scale[0] = cfg->bias_prior.r;
    pl->scale[1] = cfg->bias_prior.az;
    pl->scale[2] = cfg->bias_prior.el;
    for (i = 0; i < 3u; ++i) {
        pl->scale[3u + i] = cfg->prior_site_m;
        pl->active[3u + i] = (uint8_t)((g & RR_PLATFORM_SITE) ? 1u : 0u);
    }
    pl->scale[3u + RR_PLATFORM_PITCH] = cfg->prior_tilt_rad;
    pl->scale[3u + RR_PLATFORM_ROLL] = cfg->prior_tilt_rad;
    pl->active[3u + RR_PLATFORM_PITCH] = (uint8_t)((g & RR_PLATFORM_TILT) ? 1u : 0u);
    pl->active[3u + RR_PLATFORM_ROLL] = pl->active[3u + RR_PLATFORM_PITCH];
    pl->scale[3u + RR_PLATFORM_CLOCK_S] = cfg->prior_clock_s;
    pl->active[3u + RR_PLATFORM_CLOCK_S] = (uint8_t)((g & RR_PLATFORM_CLOCK) ? 1u : 0u);
    for (i = 0; i < 3u; ++i) {
        pl->active[i] = (uint8_t)((g != 0u) ? 1u : 0u);
    }
    clear_state(pl);
    pl->magic = PLATFORM_MAGIC;
    return RR_OK;
}

void rr_platform_reset(rr_platform *pl)
{
    if (pl == NULL || pl->magic != PLATFORM_MAGIC) {
        return;
    }
    clear_state(pl);
}

int rr_platform_enabled(const rr_platform *pl)
{
    return pl != NULL && pl->magic == PLATFORM_MAGIC && pl->cfg.groups != 0u;
}

/* ---- the model ------------------------------------------------------------ */

/* y = A^T x for a 3x3 row-major A. */
static rr_vec3 mul_t(const rr_real a[3][3], rr_vec3 x)
{
    rr_vec3 y;
    y.x = a[0][0] * x.x + a[1][0] * x.y + a[2][0] * x.z;
    y.y = a[0][1] * x.x + a[1][1] * x.y + a[2][1] * x.z;
    y.z = a[0][2] * x.x + a[1][2] * x.y + a[2][2] * x.z;
    return y;
}

static rr_vec3 mul(const rr_real a[3][3], rr_vec3 x)
{
    rr_vec3 y;
    y.x = a[0][0] * x.x + a[0][1] * x.y + a[0][2] * x.z;
    y.y = a[1][0] * x.x + a[1][1] * x.y + a[1][2] * x.z;
    y.z = a[2][0] * x.x + a[2][1] * x.y + a[2][2] * x.z;
    return y;
}

/* R = Rx(pitch) Ry(roll) and its partial derivatives (all row-major). */
static void rotation(rr_real pitch, rr_real roll, rr_real r[3][3], rr_real dp[3][3],
                     rr_real dq[3][3])
{
    const rr_real cp = RR_COS(pitch), sp = RR_SIN(pitch);
    const rr_real cq = RR_COS(roll), sq = RR_SIN(roll);
    /* Rx = [1 0 0; 0 cp -sp; 0 sp cp], Ry = [cq 0 sq; 0 1 0; -sq 0 cq] */
    r[0][0] = cq;
    r[0][1] = RR_C(0);
    r[0][2] = sq;
    r[1][0] = sp * sq;
    r[1][1] = cp;
    r[1][2] = -sp * cq;
    r[2][0] = -cp * sq;
    r[2][1] = sp;
    r[2][2] = cp * cq;
    /* dR/dpitch = dRx Ry, dRx = [0 0 0; 0 -sp -cp; 0 cp -sp] */
    dp[0][0] = RR_C(0);
    dp[0][1] = RR_C(0);
    dp[0][2] = RR_C(0);
    dp[1][0] = cp * sq;
    dp[1][1] = -sp;
    dp[1][2] = -cp * cq;
    dp[2][0] = sp * sq;
    dp[2][1] = cp;
    dp[2][2] = -sp * cq;
    /* dR/droll = Rx dRy, dRy = [-sq 0 cq; 0 0 0; -cq 0 -sq] */
    dq[0][0] = -sq;
    dq[0][1] = RR_C(0);
    dq[0][2] = cq;
    dq[1][0] = sp * cq;
    dq[1][1] = RR_C(0);
    dq[1][2] = sp * sq;
    dq[2][0] = -cp * cq;
    dq[2][1] = RR_C(0);
    dq[2][2] = -cp * sq;
}

static rr_real dot(rr_vec3 a, rr_vec3 b)
{
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

rr_status rr_platform_model(const rr_platform_geom *g, const rr_platform_params *theta,
                            rr_real min_cos_el, rr_sph *d,
                            rr_real sens[3][RR_PLATFORM_NPARAM])
{
    rr_platform_params th;
    rr_real r[3][3], dp[3][3], dq[3][3];
    rr_vec3 w, a, er, eaz, eel, col[NP];
    rr_real rho, rng, ce, se, ca, sa, az, el;
    rr_sph out;
    int i;
    if (g == NULL || d == NULL || !(min_cos_el > RR_C(0)) || !(min_cos_el < RR_C(1))) {
        return RR_E_ARG;
    }
    if (theta != NULL) {
        th = *theta;
    } else {
        memset(&th, 0, sizeof th);
    }
    if (!rr_vec3_finite(&g->site) || !rr_sph_finite(&g->m) || !rr_vec3_finite(&g->ref) ||
        !rr_vec3_finite(&g->vel) || !rr_vec3_finite(&th.site_offset) || !RR_FINITE(th.pitch) ||
        !RR_FINITE(th.roll) || !RR_FINITE(th.clock) || !RR_FINITE(g->clock_sens_var)) {
        return RR_E_NONFINITE;
    }
    if (g->clock_sens_var < RR_C(0)) {
        return RR_E_ARG;
    }
    if (RR_FABS(g->m.el) > RR_HALF_PI) {
        return RR_E_ARG;
    }
    if (g->m.r <= RR_C(0)) {
        return RR_E_RANGE;
    }
    if (RR_COS(g->m.el) < min_cos_el) {
        return RR_E_ILLCOND;
    }
    rotation(th.pitch, th.roll, r, dp, dq);
    /* w: line of sight from the corrected site to the target at the true
     * measurement time; a: the same in the antenna frame (R^T w). */
    w.x = g->ref.x - g->vel.x * th.clock - g->site.x - th.site_offset.x;
    w.y = g->ref.y - g->vel.y * th.clock - g->site.y - th.site_offset.y;
    w.z = g->ref.z - g->vel.z * th.clock - g->site.z - th.site_offset.z;
    a = mul_t((const rr_real(*)[3])r, w);
    rho = RR_SQRT(a.x * a.x + a.y * a.y);
    rng = RR_SQRT(rho * rho + a.z * a.z);
    if (!(rng > RR_C(0)) || !RR_FINITE(rng)) {
        return RR_E_RANGE;
    }
    ce = rho / rng;
    if (ce < min_cos_el) {
        return RR_E_ILLCOND;
    }
    se = a.z / rng;
    az = RR_ATAN2(a.x, a.y);
    el = RR_ATAN2(a.z, rho);
    out.r = g->m.r - rng;
    out.az = rr_wrap_pi(g->m.az - az);
    out.el = g->m.el - el;
    if (!rr_sph_finite(&out)) {
        return RR_E_NONFINITE;
    }
    if (sens != NULL) {
        sa = a.x / rho;
        ca = a.y / rho;
        /* Rows of J(a) = d sph / d cart at a: e_r, e_az / (r cos el), e_el / r. */
        er.x = sa * ce;
        er.y = ca * ce;
        er.z = se;
        eaz.x = ca / (rng * ce);
        eaz.y = -sa / (rng * ce);
        eaz.z = RR_C(0);
        eel.x = -sa * se / rng;
        eel.y = -ca * se / rng;
        eel.z = ce / rng;
        /* da/dtheta columns: -R^T e_k (site), dR^T/dpitch w, dR^T/droll w,
         * -R^T v (clock). */
        {
            rr_vec3 e;
            e.x = RR_C(-1);
            e.y = RR_C(0);
            e.z = RR_C(0);
            col[0] = mul_t((const rr_real(*)[3])r, e);
            e.x = RR_C(0);
            e.y = RR_C(-1);
            col[1] = mul_t((const rr_real(*)[3])r, e);
            e.y = RR_C(0);
            e.z = RR_C(-1);
            col[2] = mul_t((const rr_real(*)[3])r, e);
        }
        col[3] = mul_t((const rr_real(*)[3])dp, w);
        col[4] = mul_t((const rr_real(*)[3])dq, w);
        col[5] = mul_t((const rr_real(*)[3])r, g->vel);
        col[5].x = -col[5].x;
        col[5].y = -col[5].y;
        col[5].z = -col[5].z;
        for (i = 0; i < NP; ++i) {
            sens[0][i] = dot(er, col[i]);
            sens[1][i] = dot(eaz, col[i]);
            sens[2][i] = dot(eel, col[i]);
        }
    }
    *d = out;
    return RR_OK;
}

static void params_from(const rr_real v[NP], rr_platform_params *p)
{
    p->site_offset.x = v[RR_PLATFORM_SITE_X];
    p->site_offset.y = v[RR_PLATFORM_SITE_Y];
    p->site_offset.z = v[RR_PLATFORM_SITE_Z];
    p->pitch = v[RR_PLATFORM_PITCH];
    p->roll = v[RR_PLATFORM_ROLL];
    p->clock = v[RR_PLATFORM_CLOCK_S];
}

rr_status rr_platform_correct_sample(const rr_platform *pl, const rr_platform_geom *g,
                                     rr_sph *d)
{
    rr_platform_params th;
    if (pl == NULL || pl->magic != PLATFORM_MAGIC) {
        return RR_E_ARG;
    }
    params_from(pl->guarded, &th);
    return rr_platform_model(g, &th, pl->cfg.min_cos_el, d, NULL);
}

/* ---- the filter ----------------------------------------------------------- */

/* Solve A x = b (n x n, n <= NP, A symmetric positive definite in exact
 * arithmetic) by Gauss elimination with partial pivoting, in place for
 * `nrhs` right-hand sides stored as columns of b. Returns 0 if singular. */
static int solve(rr_real a[NP][NP], rr_real b[NP][NS], uint32_t n, uint32_t nrhs)
{
    uint32_t i, k, c, piv;
    for (k = 0; k < n; ++k) {
        rr_real best = RR_FABS(a[k][k]);
        piv = k;
        for (i = k + 1u; i < n; ++i) {
            if (RR_FABS(a[i][k]) > best) {
                best = RR_FABS(a[i][k]);
                piv = i;
            }
        }
        if (!(best > RR_C(1e-30))) {
            return 0;
        }
        if (piv != k) {
            for (c = 0; c < n; ++c) {
                const rr_real t = a[k][c];
                a[k][c] = a[piv][c];
                a[piv][c] = t;
            }
            for (c = 0; c < nrhs; ++c) {
                const rr_real t = b[k][c];
                b[k][c] = b[piv][c];
                b[piv][c] = t;
            }
        }
        for (i = k + 1u; i < n; ++i) {
            const rr_real f = a[i][k] / a[k][k];
            for (c = k; c < n; ++c) {
                a[i][c] -= f * a[k][c];
            }
            for (c = 0; c < nrhs; ++c) {
                b[i][c] -= f * b[k][c];
            }
        }
    }
    for (k = n; k-- > 0u;) {
        for (c = 0; c < nrhs; ++c) {
            rr_real s = b[k][c];
            for (i = k + 1u; i < n; ++i) {
                s -= a[k][i] * b[i][c];
            }
            b[k][c] = s / a[k][k];
        }
    }
    return 1;
}

/* Condition the states o_idx[0..no) on the states h_idx[0..nh) held at 0:
 * x_O - P_OH P_HH^-1 x_H and P_OO - P_OH P_HH^-1 P_HO (its diagonal
 * clamped at 0), normalised. */
static void condition(const rr_platform *pl, const uint32_t *o_idx, uint32_t no,
                      const uint32_t *h_idx, uint32_t nh, rr_real *cx, rr_real cp[NP][NP])
{
    rr_real a[NP][NP], rhs[NP][NS];
    uint32_t i, k, l;
    for (k = 0; k < no; ++k) {
        cx[k] = pl->x[o_idx[k]];
        for (l = 0; l < no; ++l) {
            cp[k][l] = pl->p[o_idx[k]][o_idx[l]];
        }
    }
    if (nh == 0u) {
        return;
    }
    for (i = 0; i < nh; ++i) {
        for (k = 0; k < nh; ++k) {
            a[i][k] = pl->p[h_idx[i]][h_idx[k]];
        }
        rhs[i][0] = pl->x[h_idx[i]];
        for (k = 0; k < no; ++k) {
            rhs[i][1u + k] = pl->p[h_idx[i]][o_idx[k]];
        }
    }
    if (!solve(a, rhs, nh, 1u + no)) {
        return; /* singular: keep the marginal values */
    }
    for (k = 0; k < no; ++k) {
        rr_real sx = RR_C(0);
        for (i = 0; i < nh; ++i) {
            sx += pl->p[o_idx[k]][h_idx[i]] * rhs[i][0];
        }
        cx[k] -= sx;
        for (l = 0; l < no; ++l) {
            rr_real sp = RR_C(0);
            for (i = 0; i < nh; ++i) {
                sp += pl->p[o_idx[k]][h_idx[i]] * rhs[i][1u + l];
            }
            cp[k][l] -= sp;
        }
        if (!(cp[k][k] > RR_C(0))) {
            cp[k][k] = RR_C(0);
        }
    }
}

/* The significance group of parameter i: 0 for the three components of the
 * site offset (one lever-arm error), its own for each other parameter (the
 * pitch and the roll are tested one at a time: they trade off against each
 * other and against the elevation bias's drift, and a joint test applied
 * both where one was noise, section 6 of docs/extended-model.md). */
#define RR_PLATFORM_GROUPS (RR_PLATFORM_NPARAM - 2)
static uint32_t param_group(uint32_t i)
{
    return (i < 3u) ? 0u : i - 2u;
}

/* Upper tail of the chi-square distribution with k = 1, 2 or 3 degrees of
 * freedom at x >= 0 (closed forms). */
static rr_real chi2_tail(rr_real x, uint32_t k)
{
    const rr_real h = RR_SQRT(x * RR_C(0.5));
    if (k == 1u) {
        return RR_ERFC(h);
    }
    if (k == 2u) {
        return RR_EXP(-x * RR_C(0.5));
    }
    return RR_ERFC(h) + RR_SQRT(RR_C(2) * x / RR_PI) * RR_EXP(-x * RR_C(0.5));
}

/* |x| / se of conditioned state k; RR_REAL_MAX when its variance is 0. */
static rr_real z_score(const rr_real *cx, rr_real cp[NP][NP], uint32_t k)
{
    const rr_real se = RR_SQRT(cp[k][k]);
    return (se > RR_C(0)) ? RR_FABS(cx[k]) / se : RR_REAL_MAX;
}

/* Whether the observable parameters of group g (positions in o_idx) are
 * significant together: their conditioned chi-square, x^T P^-1 x (by a
 * Cholesky factor of the group's block, at most 3 x 3), has a tail
 * probability below p_min. One parameter alone: |x| / se >= min_sig, the
 * rule before the groups (no erfc). A block of two or three that is not
 * positive definite gives no evidence: not significant. */
static int group_significant(const uint32_t *o_idx, uint32_t no, const rr_real *cx,
                             rr_real cp[NP][NP], uint32_t g, rr_real p_min, rr_real min_sig)
{
    rr_real l[3][3], y[3], chi2 = RR_C(0);
    uint32_t pos[3], n = 0u, i, j, k;
    for (k = 0; k < no && n < 3u; ++k) {
        if (param_group(o_idx[k] - 3u) == g) {
            pos[n++] = k;
        }
    }
    if (n == 0u) {
        return 0;
    }
    if (n == 1u) {
        return z_score(cx, cp, pos[0]) >= min_sig;
    }
    for (i = 0; i < n; ++i) {
        for (j = 0; j <= i; ++j) {
            rr_real v = cp[pos[i]][pos[j]];
            for (k = 0; k < j; ++k) {
                v -= l[i][k] * l[j][k];
            }
            if (i == j) {
                if (!(v > RR_C(0))) {
                    return 0;
                }
                l[i][i] = RR_SQRT(v);
            } else {
                l[i][j] = v / l[j][j];
            }
        }
        y[i] = cx[pos[i]];
        for (k = 0; k < i; ++k) {
            y[i] -= l[i][k] * y[k];
        }
        y[i] /= l[i][i];
        chi2 += y[i] * y[i];
    }
    return chi2_tail(chi2, n) < p_min;
}

/* Recompute the guarded estimate, its standard errors and the statuses:
 * unobservable parameters are held at 0; the observable ones are
 * conditioned on that; then, one at a time, the least significant
 * parameter of a group that is not significant as a whole is held at 0
 * too (RR_PARAM_ZERO) and the rest conditioned again. A group (the site
 * offset's three components; each other parameter alone, param_group) is
 * significant when the conditioned chi-square of its observable parameters has a tail
 * probability below that of min_significance standard errors for one
 * (erfc(min_significance / sqrt 2)); a lone parameter is then significant
 * when |estimate| >= min_significance x se. Why by group: the components
 * of one lever-arm error come together, and a vertical offset that is not
 * yet significant alone is applied with the horizontal ones that are
 * (docs/extended-model.md section 6). At most NP passes of O(NP^3). */
static void guard(rr_platform *pl)
{
    uint32_t h_idx[NP], o_idx[NP], nh = 0u, no = 0u, i, k, g, pass;
    rr_real cx[NP], cp[NP][NP];
    const rr_real ratio2 = pl->cfg.max_se_ratio * pl->cfg.max_se_ratio;
    const int enough = pl->updates >= pl->cfg.min_samples;
    const rr_real p_min = RR_ERFC(pl->cfg.min_significance / RR_SQRT(RR_C(2)));
    /* a clock column that is mostly the velocity's noise (rr_platform_update) */
    const int noisy_clock =
        pl->clock_noise > (rr_real)RR_PLATFORM_MAX_PHANTOM * pl->clock_info;
    for (i = 0; i < NP; ++i) {
        const uint32_t s = 3u + i;
        if (!pl->active[s]) {
            pl->status[i] = (uint8_t)RR_PARAM_OFF;
            pl->guarded[i] = RR_C(0);
            pl->se[i] = RR_C(0);
            continue;
        }
        if (enough && pl->p[s][s] < ratio2 &&
            !(i == (uint32_t)RR_PLATFORM_CLOCK_S && noisy_clock)) {
            o_idx[no++] = s;
        } else {
            h_idx[nh++] = s;
            pl->status[i] = (uint8_t)RR_PARAM_UNOBSERVABLE;
            pl->guarded[i] = RR_C(0);
            pl->se[i] = pl->scale[s];
        }
    }
    for (pass = 0; pass < (uint32_t)NP && no > 0u; ++pass) {
        uint32_t weakest = NP;
        rr_real weakest_z = RR_C(0);
        int significant[RR_PLATFORM_GROUPS];
        condition(pl, o_idx, no, h_idx, nh, cx, cp);
        for (g = 0; g < (uint32_t)RR_PLATFORM_GROUPS; ++g) {
            significant[g] =
                group_significant(o_idx, no, cx, cp, g, p_min, pl->cfg.min_significance);
        }
        for (k = 0; k < no; ++k) {
            const rr_real z = z_score(cx, cp, k);
            if (!significant[param_group(o_idx[k] - 3u)] && (weakest == NP || z < weakest_z)) {
                weakest = k;
                weakest_z = z;
            }
        }
        if (weakest == NP) {
            break;
        }
        {
            const uint32_t s = o_idx[weakest];
            pl->status[s - 3u] = (uint8_t)RR_PARAM_ZERO;
            pl->guarded[s - 3u] = RR_C(0);
            pl->se[s - 3u] = RR_SQRT(cp[weakest][weakest]) * pl->scale[s];
            h_idx[nh++] = s;
            for (k = weakest; k + 1u < no; ++k) {
                o_idx[k] = o_idx[k + 1u];
            }
            no--;
        }
    }
    if (no > 0u) {
        condition(pl, o_idx, no, h_idx, nh, cx, cp);
    }
    for (k = 0; k < no; ++k) {
        const uint32_t s = o_idx[k];
        pl->status[s - 3u] = (uint8_t)RR_PARAM_ESTIMATED;
        pl->guarded[s - 3u] = cx[k] * pl->scale[s];
        pl->se[s - 3u] = RR_SQRT(cp[k][k]) * pl->scale[s];
    }
}

/* Errors in variables: the clock column of H is built from a noisy
 * velocity, so each update adds clock_sens_var (in the state's units, times
 * the sample's kernel weight) of information that the data do not carry,
 * and the estimate is pulled towards 0 by the ratio of the true to the
 * observed spread of that column. Removed as a rank-one information
 * downdate (the corrected score of errors-in-variables least squares):
 * P <- (P^-1 - g e e^T)^-1 = P + g P e e^T P / (1 - g P_cc), with the
 * information vector P^-1 x unchanged. Skipped (and the sample left out of
 * the sums) when one step would take more than half of the clock's
 * information, and whenever the removed total would exceed
 * RR_PLATFORM_MAX_PHANTOM of the information the samples added: where the
 * velocity's noise is most of the column (slow or distant targets) the
 * corrected estimator has no finite variance to speak of, and the
 * uncorrected, attenuated one is not to be trusted: the guard reports the
 * clock unobservable while the noise exceeds that share (clock_noise).
 * h: the update's normalised rows; sums: clock_info, clock_noise,
 * clock_removed (radreg/platform.h). */
static void clock_downdate(const rr_platform *pl, const rr_platform_geom *g,
                           const rr_real h[3][NS], rr_real rvar, rr_real pn[NS][NS],
                           rr_real xn[NS], rr_real sums[3])
{
    const uint32_t ci = 3u + (uint32_t)RR_PLATFORM_CLOCK_S;
    rr_real info, gam, den, xc, pe[NS];
    uint32_t c, i;
    if (!pl->active[ci]) {
        return;
    }
    info = (h[0][ci] * h[0][ci] + h[1][ci] * h[1][ci] + h[2][ci] * h[2][ci]) / rvar;
    if (!(g->clock_sens_var > RR_C(0))) {
        sums[0] += info;
        return;
    }
    gam = pl->scale[ci] * pl->scale[ci] * g->clock_sens_var / rvar;
    den = RR_C(1) - gam * pn[ci][ci];
    if (!(den >= RR_C(0.5))) {
        /* left out of the sums too: one sample with a wild velocity (two
         * history entries close in time) must not mark the clock noisy */
        return;
    }
    sums[0] += info;
    sums[1] += gam;
    if (!(sums[2] + gam <= (rr_real)RR_PLATFORM_MAX_PHANTOM * sums[0])) {
        return;
    }
    sums[2] += gam;
    xc = xn[ci];
    for (c = 0; c < NS; ++c) {
        pe[c] = pn[c][ci];
    }
    for (c = 0; c < NS; ++c) {
        xn[c] += gam * pe[c] * xc / den;
        for (i = 0; i < NS; ++i) {
            pn[c][i] += gam * pe[c] * pe[i] / den;
        }
    }
}

static rr_real sph_axis(const rr_sph *s, uint32_t k)
{
    return (k == 0u) ? s->r : (k == 1u) ? s->az : s->el;
}

rr_status rr_platform_update(rr_platform *pl, const rr_platform_geom *g, rr_time_us t,
                             const rr_estimate *primary, int primary_accepted)
{
    rr_platform_params th_f, th_g;
    rr_real raw[NP], sens[3][NP];
    rr_real h[3][NS], nu[3], rvar[3], sig[3];
    rr_real pn[NS][NS], xn[NS], sums[3];
    rr_sph d_f, d_g;
    rr_status st;
    uint32_t i, k, c;
    if (pl == NULL || g == NULL) {
        return RR_E_ARG;
    }
    if (pl->magic != PLATFORM_MAGIC) {
        return RR_E_STATE;
    }
    if (pl->cfg.groups == 0u) {
        return RR_OK;
    }
    if (pl->any && t < pl->t_last) {
        return RR_E_TIME;
    }
    for (i = 0; i < NP; ++i) {
        raw[i] = pl->x[3u + i] * pl->scale[3u + i];
    }
    params_from(raw, &th_f);
    params_from(pl->guarded, &th_g);
    st = rr_platform_model(g, &th_f, pl->cfg.min_cos_el, &d_f, sens);
    if (st != RR_OK) {
        return st;
    }
    st = rr_platform_model(g, &th_g, pl->cfg.min_cos_el, &d_g, NULL);
    if (st != RR_OK) {
        return st;
    }
    if (!primary_accepted) {
        pl->refused++;
        return RR_E_IMPLAUSIBLE;
    }
    sig[0] = pl->cfg.noise.r;
    sig[1] = pl->cfg.noise.az;
    sig[2] = pl->cfg.noise.el;
    /* Prediction: b is a random walk, theta constant. */
    memcpy(pn, pl->p, sizeof pn);
    memcpy(xn, pl->x, sizeof xn);
    sums[0] = pl->clock_info;
    sums[1] = pl->clock_noise;
    sums[2] = pl->clock_removed;
    if (pl->any) {
        const rr_real dt = rr_us_to_s(t - pl->t_last);
        const rr_real q[3] = {pl->cfg.bias_walk.r, pl->cfg.bias_walk.az, pl->cfg.bias_walk.el};
        for (k = 0; k < 3u; ++k) {
            const rr_real qs = q[k] / pl->scale[k];
            pn[k][k] += qs * qs * dt;
        }
    }
    /* Normalised measurement rows: y_k = d_k / sigma_k. */
    for (k = 0; k < 3u; ++k) {
        for (c = 0; c < NS; ++c) {
            h[k][c] = RR_C(0);
        }
        h[k][k] = pl->scale[k] / sig[k];
        for (i = 0; i < NP; ++i) {
            if (pl->active[3u + i]) {
                h[k][3u + i] = sens[k][i] * pl->scale[3u + i] / sig[k];
            }
        }
        nu[k] = (sph_axis(&d_f, k) - xn[k] * pl->scale[k]) / sig[k];
        rvar[k] = RR_C(1);
    }
    /* Gate 1: the filter's own innovation against its predicted covariance
     * S = H P H^T + I (3x3, Cholesky). */
    {
        rr_real s3[3][3], ph[NS][3], l[3][3], z[3], chi2 = RR_C(0);
        for (c = 0; c < NS; ++c) {
            for (k = 0; k < 3u; ++k) {
                rr_real acc = RR_C(0);
                for (i = 0; i < NS; ++i) {
                    acc += pn[c][i] * h[k][i];
                }
                ph[c][k] = acc;
            }
        }
        for (k = 0; k < 3u; ++k) {
            for (i = 0; i < 3u; ++i) {
                rr_real acc = (k == i) ? RR_C(1) : RR_C(0);
                for (c = 0; c < NS; ++c) {
                    acc += h[k][c] * ph[c][i];
                }
                s3[k][i] = acc;
            }
        }
        for (k = 0; k < 3u; ++k) {
            rr_real diag = s3[k][k];
            for (i = 0; i < k; ++i) {
                rr_real off = s3[k][i];
                for (c = 0; c < i; ++c) {
                    off -= l[k][c] * l[i][c];
                }
                l[k][i] = off / l[i][i];
                diag -= l[k][i] * l[k][i];
            }
            if (!(diag > RR_C(0))) {
                pl->refused++;
                return RR_E_IMPLAUSIBLE;
            }
            l[k][k] = RR_SQRT(diag);
        }
        for (k = 0; k < 3u; ++k) {
            rr_real acc = nu[k];
            for (i = 0; i < k; ++i) {
                acc -= l[k][i] * z[i];
            }
            z[k] = acc / l[k][k];
            chi2 += z[k] * z[k];
        }
        if (!(chi2 <= pl->cfg.gate_chi2)) {
            pl->refused++;
            return RR_E_IMPLAUSIBLE;
        }
        /* Gate 2 and weight: the primary estimator's kernel around its
         * estimate, widened by the parameters' uncertainty. */
        if (primary != NULL) {
            rr_real chi2p = RR_C(0), wgt;
            for (k = 0; k < 3u; ++k) {
                const rr_real hb = pl->cfg.kernel_scale * sig[k];
                /* theta part of (H P H^T)_kk in physical units */
                rr_real vth = RR_C(0);
                for (i = 3u; i < NS; ++i) {
                    rr_real acc = RR_C(0);
                    for (c = 3u; c < NS; ++c) {
                        acc += pn[i][c] * h[k][c];
                    }
                    vth += h[k][i] * acc;
                }
                {
                    const rr_real e = sph_axis(&d_g, k) - sph_axis(&primary->value, k);
                    const rr_real v = hb * hb + vth * sig[k] * sig[k];
                    const rr_real ew = (k == 1u) ? rr_wrap_pi(e) : e;
                    chi2p += ew * ew / v;
                }
            }
            if (!(chi2p <= pl->cfg.gate_chi2)) {
                pl->refused++;
                return RR_E_IMPLAUSIBLE;
            }
            wgt = RR_EXP(RR_C(-0.5) * chi2p);
            for (k = 0; k < 3u; ++k) {
                rvar[k] = RR_C(1) / wgt;
            }
        }
    }
    /* Three scalar updates (the noise is diagonal), each linearised at the
     * predicted state: the innovation of axis k is corrected for what the
     * earlier axes moved. */
    {
        rr_real x0[NS];
        memcpy(x0, xn, sizeof x0);
        for (k = 0; k < 3u; ++k) {
            rr_real ph[NS], s = rvar[k], innov = nu[k], gain;
            for (c = 0; c < NS; ++c) {
                rr_real acc = RR_C(0);
                for (i = 0; i < NS; ++i) {
                    acc += pn[c][i] * h[k][i];
                }
                ph[c] = acc;
                s += h[k][c] * acc;
                innov -= h[k][c] * (xn[c] - x0[c]);
            }
            if (!(s > RR_C(0))) {
                pl->refused++;
                return RR_E_IMPLAUSIBLE;
            }
            for (c = 0; c < NS; ++c) {
                gain = ph[c] / s;
                xn[c] += gain * innov;
            }
            for (c = 0; c < NS; ++c) {
                for (i = 0; i < NS; ++i) {
                    pn[c][i] -= ph[c] * ph[i] / s;
                }
            }
        }
        clock_downdate(pl, g, (const rr_real(*)[NS])h, rvar[0], pn, xn, sums);
        for (c = 0; c < NS; ++c) {
            for (i = c + 1u; i < NS; ++i) {
                const rr_real avg = RR_C(0.5) * (pn[c][i] + pn[i][c]);
                pn[c][i] = avg;
                pn[i][c] = avg;
            }
            if (!RR_FINITE(xn[c]) || !(pn[c][c] >= RR_C(0)) || !RR_FINITE(pn[c][c])) {
                pl->refused++;
                return RR_E_NONFINITE;
            }
        }
    }
    memcpy(pl->p, pn, sizeof pn);
    memcpy(pl->x, xn, sizeof xn);
    pl->clock_info = sums[0];
    pl->clock_noise = sums[1];
    pl->clock_removed = sums[2];
    pl->t_last = t;
    pl->any = 1u;
    pl->updates++;
    guard(pl);
    return RR_OK;
}

rr_status rr_platform_get(const rr_platform *pl, rr_platform_estimate *out)
{
    uint32_t i;
    if (pl == NULL || out == NULL) {
        return RR_E_ARG;
    }
    if (pl->magic != PLATFORM_MAGIC) {
        return RR_E_STATE;
    }
    params_from(pl->guarded, &out->value);
    params_from(pl->se, &out->std_error);
    for (i = 0; i < NP; ++i) {
        out->status[i] = pl->status[i];
    }
    out->updates = pl->updates;
    out->refused = pl->refused;
    return RR_OK;
}

rr_status rr_platform_correct_plot(const rr_platform *pl, const rr_sph *m, const rr_sph *b,
                                   rr_time_us t, rr_sph *out, rr_time_us *t_out)
{
    rr_real r[3][3], dp[3][3], dq[3][3];
    rr_sph mb;
    rr_vec3 zero, c, w;
    rr_sph res;
    rr_status st;
    if (pl == NULL || m == NULL || b == NULL || out == NULL) {
        return RR_E_ARG;
    }
    if (pl->magic != PLATFORM_MAGIC) {
        return RR_E_ARG;
    }
    if (!rr_sph_finite(m) || !rr_sph_finite(b)) {
        return RR_E_NONFINITE;
    }
    mb.r = m->r - b->r;
    mb.az = m->az - b->az;
    mb.el = m->el - b->el;
    if (mb.el > RR_HALF_PI) {
        mb.el = RR_HALF_PI;
    }
    if (mb.el < -RR_HALF_PI) {
        mb.el = -RR_HALF_PI;
    }
    zero.x = zero.y = zero.z = RR_C(0);
    st = rr_sph_to_enu(&zero, &mb, &c);
    if (st != RR_OK) {
        return st;
    }
    rotation(pl->guarded[RR_PLATFORM_PITCH], pl->guarded[RR_PLATFORM_ROLL], r, dp, dq);
    w = mul((const rr_real(*)[3])r, c);
    w.x += pl->guarded[RR_PLATFORM_SITE_X];
    w.y += pl->guarded[RR_PLATFORM_SITE_Y];
    w.z += pl->guarded[RR_PLATFORM_SITE_Z];
    st = rr_enu_to_sph(&zero, &w, &res);
    if (st != RR_OK) {
        return st;
    }
    *out = res;
    if (t_out != NULL) {
        const rr_real us = pl->guarded[RR_PLATFORM_CLOCK_S] * RR_C(1e6);
        const rr_real rounded = RR_FLOOR(us + RR_C(0.5));
        *t_out = t - (rr_time_us)rounded;
    }
    return RR_OK;
}

rr_status rr_platform_shift_time(rr_platform *pl, rr_time_us delta_us)
{
    if (pl == NULL) {
        return RR_E_ARG;
    }
    pl->t_last = rr_time_shift(pl->t_last, delta_us);
    return RR_OK;
}

rr_status rr_platform_check(const rr_platform *pl)
{
    uint32_t i, k;
    if (pl == NULL) {
        return RR_E_ARG;
    }
    if (pl->magic != PLATFORM_MAGIC || rr_platform_config_check(&pl->cfg) != RR_OK) {
        return RR_E_STATE;
    }
    for (i = 0; i < NS; ++i) {
        if (!RR_FINITE(pl->x[i]) || !(pl->scale[i] > RR_C(0)) || pl->active[i] > 1u) {
            return RR_E_STATE;
        }
        for (k = 0; k < NS; ++k) {
            if (!RR_FINITE(pl->p[i][k])) {
                return RR_E_STATE;
            }
        }
        if (pl->p[i][i] < RR_C(0)) {
            return RR_E_STATE;
        }
    }
    for (i = 0; i < NP; ++i) {
        if (pl->status[i] > (uint8_t)RR_PARAM_ZERO || !RR_FINITE(pl->guarded[i]) ||
            !RR_FINITE(pl->se[i])) {
            return RR_E_STATE;
        }
    }
    /* the errors-in-variables sums: the removed part within its bound (to rounding) */
    if (!RR_FINITE(pl->clock_info) || !(pl->clock_info >= RR_C(0)) ||
        !RR_FINITE(pl->clock_noise) || !(pl->clock_noise >= RR_C(0)) ||
        !(pl->clock_removed >= RR_C(0)) || !(pl->clock_removed <= pl->clock_noise) ||
        !(pl->clock_removed <=
          (rr_real)RR_PLATFORM_MAX_PHANTOM * pl->clock_info * RR_C(1.000001))) {
        return RR_E_STATE;
    }
    return RR_OK;
}
