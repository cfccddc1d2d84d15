#include "radreg/geometry.h"

#include "rr_math.h"

static rr_status check_meas(const rr_sph *m)
{
    if (!rr_sph_finite(m)) {
        return RR_E_NONFINITE;
    }
    if (m->r <= RR_C(0)) {
        return RR_E_RANGE;
    }
    if (RR_FABS(m->el) > RR_HALF_PI) {
        return RR_E_ARG;
    }
    return RR_OK;
}

rr_real rr_wrap_pi(rr_real a)
{
    if (!RR_FINITE(a)) {
        return a;
    }
    if (a > RR_PI || a <= -RR_PI) {
        a -= RR_TWO_PI * RR_FLOOR((a + RR_PI) / RR_TWO_PI);
        /* floor() rounding can leave a exactly on -pi: map it to +pi. */
        if (a <= -RR_PI) {
            a += RR_TWO_PI;
        }
        if (a > RR_PI) {
            a -= RR_TWO_PI;
        }
    }
    return a;
}

rr_real rr_wrap_2pi(rr_real a)
{
    if (!RR_FINITE(a)) {
        return a;
    }
    if (a < RR_C(0) || a >= RR_TWO_PI) {
        a -= RR_TWO_PI * RR_FLOOR(a / RR_TWO_PI);
        if (a >= RR_TWO_PI) {
            a -= RR_TWO_PI;
        }
        if (a < RR_C(0)) {
            a = RR_C(0);
        }
    }
    return a;
}

rr_status rr_sph_to_enu(const rr_vec3 *site, const rr_sph *m, rr_vec3 *p)
{
    rr_status st;
    rr_real ca, sa, ce, se;
    if (site == NULL || m == NULL || p == NULL) {
        return RR_E_ARG;
    }
    if (!rr_vec3_finite(site)) {
        return RR_E_NONFINITE;
    }
    st = check_meas(m);
    if (st != RR_OK) {
        return st;
    }
    sa = RR_SIN(m->az);
    ca = RR_COS(m->az);
    se = RR_SIN(m->el);
    ce = RR_COS(m->el);
    p->x = site->x + m->r * sa * ce;
    p->y = site->y + m->r * ca * ce;
    p->z = site->z + m->r * se;
    return RR_OK;
}

rr_status rr_enu_to_sph(const rr_vec3 *site, const rr_vec3 *p, rr_sph *m)
{
    rr_real dx, dy, dz, rho, r;
    if (site == NULL || p == NULL || m == NULL) {
        return RR_E_ARG;
    }
    if (!rr_vec3_finite(site) || !rr_vec3_finite(p)) {
        return RR_E_NONFINITE;
    }
    dx = p->x - site->x;
    dy = p->y - site->y;
    dz = p->z - site->z;
    rho = RR_SQRT(dx * dx + dy * dy);
    r = RR_SQRT(rho * rho + dz * dz);
    if (!(r > RR_C(0)) || !RR_FINITE(r)) {
        return RR_E_RANGE;
    }
    m->r = r;
    m->az = (rho > RR_C(0)) ? rr_wrap_2pi(RR_ATAN2(dx, dy)) : RR_C(0);
    m->el = RR_ATAN2(dz, rho);
    return RR_OK;
}

rr_status rr_sph_jacobian(const rr_sph *m, rr_mat3 *c)
{
    rr_status st;
    rr_real ca, sa, ce, se, r;
    if (m == NULL || c == NULL) {
        return RR_E_ARG;
    }
    st = check_meas(m);
    if (st != RR_OK) {
        return st;
    }
    r = m->r;
    sa = RR_SIN(m->az);
    ca = RR_COS(m->az);
    se = RR_SIN(m->el);
    ce = RR_COS(m->el);
    c->m[0][0] = sa * ce;
    c->m[0][1] = r * ca * ce;
    c->m[0][2] = -r * sa * se;
    c->m[1][0] = ca * ce;
    c->m[1][1] = -r * sa * ce;
    c->m[1][2] = -r * ca * se;
    c->m[2][0] = se;
    c->m[2][1] = RR_C(0);
    c->m[2][2] = r * ce;
    return RR_OK;
}

rr_status rr_sph_jacobian_solve(const rr_sph *m, const rr_vec3 *v,
                                rr_real min_cos_el, rr_sph *d)
{
    rr_status st;
    rr_real ca, sa, ce, se;
    if (m == NULL || v == NULL || d == NULL || !(min_cos_el > RR_C(0)) ||
        !(min_cos_el < RR_C(1))) {
        return RR_E_ARG;
    }
    st = check_meas(m);
    if (st != RR_OK) {
        return st;
    }
    if (!rr_vec3_finite(v)) {
        return RR_E_NONFINITE;
    }
    sa = RR_SIN(m->az);
    ca = RR_COS(m->az);
    se = RR_SIN(m->el);
    ce = RR_COS(m->el);
    if (ce < min_cos_el) {
        return RR_E_ILLCOND;
    }
    /* Unit column vectors of C: e_r = (sa ce, ca ce, se),
     * e_az = (ca, -sa, 0), e_el = (-sa se, -ca se, ce). */
    d->r = sa * ce * v->x + ca * ce * v->y + se * v->z;
    d->az = (ca * v->x - sa * v->y) / (m->r * ce);
    d->el = (-sa * se * v->x - ca * se * v->y + ce * v->z) / m->r;
    return RR_OK;
}
