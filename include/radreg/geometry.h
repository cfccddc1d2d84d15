/** @file
 * radreg geometry: spherical radar measurements <-> common ENU frame, and the
 * Jacobian C(k) of the spherical-to-Cartesian map (paper eq. 4, 7, 10, 11).
 *
 * Frame and angle conventions are stated once, in radreg/types.h:
 * ENU metres; azimuth clockwise from north (+y); elevation up from the
 * horizontal; x = r sin(az) cos(el), y = r cos(az) cos(el), z = r sin(el).
 *
 * All functions are O(1), use no memory beyond their arguments, and leave
 * their outputs untouched when they return an error.
 */
#ifndef RADREG_GEOMETRY_H
#define RADREG_GEOMETRY_H

#include "radreg/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Point in the common frame seen by a radar at `site` with measurement `m`:
 * p = site + r (sin az cos el, cos az cos el, sin el).
 *
 * Errors: RR_E_ARG if a pointer is NULL or |m->el| > pi/2;
 * RR_E_NONFINITE if any input is NaN/inf; RR_E_RANGE if m->r <= 0.
 * Any finite azimuth is accepted (it is periodic).
 */
rr_status rr_sph_to_enu(const rr_vec3 *site, const rr_sph *m, rr_vec3 *p);

/**
 * Inverse of rr_sph_to_enu: the measurement a radar at `site` would make of
 * point `p`. Azimuth is returned in [0, 2*pi), elevation in [-pi/2, pi/2].
 *
 * Errors: RR_E_ARG for NULL; RR_E_NONFINITE for NaN/inf; RR_E_RANGE if p
 * coincides with the site (range 0). Directly above the site the azimuth is
 * undefined and returned as 0.
 */
rr_status rr_enu_to_sph(const rr_vec3 *site, const rr_vec3 *p, rr_sph *m);

/**
 * Jacobian C = d(x, y, z) / d(r, az, el) at measurement `m` (paper eq. 10;
 * C(k) of eq. 11 when evaluated at radar 1's measurement):
 *
 *   | sin az cos el    r cos az cos el   -r sin az sin el |
 *   | cos az cos el   -r sin az cos el   -r cos az sin el |
 *   | sin el           0                  r cos el         |
 *
 * det C = r^2 cos el: singular at the zenith.
 * Errors: as rr_sph_to_enu.
 */
rr_status rr_sph_jacobian(const rr_sph *m, rr_mat3 *c);

/**
 * Solve C(m) d = v for d without forming an inverse. The columns of C are
 * orthogonal (unit vectors e_r, e_az, e_el scaled by 1, r cos el, r), so
 * d = (e_r . v, e_az . v / (r cos el), e_el . v / r) exactly.
 *
 * `min_cos_el` (in (0, 1)) is the conditioning limit: if cos(m->el) is below
 * it the system is declared ill-conditioned (target too near the zenith).
 * Errors: RR_E_ARG for NULL or min_cos_el outside (0, 1); RR_E_NONFINITE;
 * RR_E_RANGE if r <= 0; RR_E_ILLCOND as above.
 */
rr_status rr_sph_jacobian_solve(const rr_sph *m, const rr_vec3 *v,
                                rr_real min_cos_el, rr_sph *d);

/** Angle wrapped into (-pi, pi]. Non-finite input is returned unchanged. O(1). */
rr_real rr_wrap_pi(rr_real a);

/** Angle wrapped into [0, 2*pi). Non-finite input is returned unchanged. O(1). */
rr_real rr_wrap_2pi(rr_real a);

#ifdef __cplusplus
}
#endif

#endif /* RADREG_GEOMETRY_H */
