#include "radreg/sample.h"

#include "radreg/geometry.h"
#include "rr_math.h"

void rr_sample_config_default(rr_sample_config *cfg)
{
    if (cfg == NULL) {
        return;
    }
    cfg->method = RR_SAMPLE_EXACT;
    cfg->min_cos_el = RR_C(0.08715574274765817); /* cos(85 deg) */
    cfg->max_abs.r = RR_C(2000.0);
    cfg->max_abs.az = RR_C(5.0) * RR_PI / RR_C(180.0);
    cfg->max_abs.el = RR_C(5.0) * RR_PI / RR_C(180.0);
}

rr_status rr_sample_config_check(const rr_sample_config *cfg)
{
    if (cfg == NULL) {
        return RR_E_ARG;
    }
    if (cfg->method != RR_SAMPLE_LINEARISED && cfg->method != RR_SAMPLE_EXACT) {
        return RR_E_CONFIG;
    }
    if (!(cfg->min_cos_el > RR_C(0)) || !(cfg->min_cos_el < RR_C(1))) {
        return RR_E_CONFIG;
    }
    if (isnan(cfg->max_abs.r) || isnan(cfg->max_abs.az) || isnan(cfg->max_abs.el)) {
        return RR_E_CONFIG;
    }
    return RR_OK;
}

static int beyond(rr_real v, rr_real bound)
{
    return bound > RR_C(0) && RR_FABS(v) > bound;
}

rr_status rr_bias_sample_point(const rr_sample_config *cfg,
                               const rr_vec3 *site_j, const rr_sph *m_j,
                               const rr_vec3 *p_ref, rr_sph *d)
{
    rr_status st;
    rr_sph out;
    if (cfg == NULL || site_j == NULL || m_j == NULL || p_ref == NULL || d == NULL) {
        return RR_E_ARG;
    }
    st = rr_sample_config_check(cfg);
    if (st != RR_OK) {
        return st;
    }
    if (!rr_sph_finite(m_j) || !rr_vec3_finite(site_j) || !rr_vec3_finite(p_ref)) {
        return RR_E_NONFINITE;
    }
    if (m_j->r <= RR_C(0)) {
        return RR_E_RANGE;
    }
    if (RR_FABS(m_j->el) > RR_HALF_PI) {
        return RR_E_ARG;
    }
    if (RR_COS(m_j->el) < cfg->min_cos_el) {
        return RR_E_ILLCOND;
    }

    if (cfg->method == RR_SAMPLE_LINEARISED) {
        /* Psi = x_j - x_ref (eq. 8), d = C(m_j)^-1 Psi (eq. 11). */
        rr_vec3 x_j, psi;
        st = rr_sph_to_enu(site_j, m_j, &x_j);
        if (st != RR_OK) {
            return st;
        }
        psi.x = x_j.x - p_ref->x;
        psi.y = x_j.y - p_ref->y;
        psi.z = x_j.z - p_ref->z;
        st = rr_sph_jacobian_solve(m_j, &psi, cfg->min_cos_el, &out);
        if (st != RR_OK) {
            return st;
        }
    } else {
        /* d = m_j - sph_j(x_ref): the reference point in radar j's coordinates. */
        rr_sph ref_in_j;
        st = rr_enu_to_sph(site_j, p_ref, &ref_in_j);
        if (st != RR_OK) {
            return st;
        }
        if (RR_COS(ref_in_j.el) < cfg->min_cos_el) {
            return RR_E_ILLCOND;
        }
        out.r = m_j->r - ref_in_j.r;
        out.az = rr_wrap_pi(m_j->az - ref_in_j.az);
        out.el = m_j->el - ref_in_j.el;
    }
    if (!rr_sph_finite(&out)) {
        return RR_E_NONFINITE;
    }
    if (beyond(out.r, cfg->max_abs.r) || beyond(out.az, cfg->max_abs.az) ||
        beyond(out.el, cfg->max_abs.el)) {
        return RR_E_IMPLAUSIBLE;
    }
    *d = out;
    return RR_OK;
}

rr_status rr_bias_sample(const rr_sample_config *cfg,
                         const rr_vec3 *site_j, const rr_sph *m_j,
                         const rr_vec3 *site_ref, const rr_sph *m_ref,
                         rr_sph *d)
{
    rr_status st;
    rr_vec3 p_ref;
    if (cfg == NULL || site_j == NULL || m_j == NULL || site_ref == NULL ||
        m_ref == NULL || d == NULL) {
        return RR_E_ARG;
    }
    st = rr_sample_config_check(cfg);
    if (st != RR_OK) {
        return st;
    }
    st = rr_sph_to_enu(site_ref, m_ref, &p_ref);
    if (st != RR_OK) {
        return st;
    }
    if (RR_COS(m_ref->el) < cfg->min_cos_el) {
        return RR_E_ILLCOND;
    }
    return rr_bias_sample_point(cfg, site_j, m_j, &p_ref, d);
}
