/* Internal: the pairing engine's hooks into the extended platform model
 * (radreg/platform.h), kept out of pairing.c. Not installed. */
#ifndef RADREG_PAIRING_PLATFORM_H
#define RADREG_PAIRING_PLATFORM_H

#include "radreg/pairing.h"

/* Platform defaults of every radar, with the sample noise of the pair. */
void rr_pp_config_default(rr_pairing_config *cfg);
/* RR_OK or the first registered radar's platform config error. */
rr_status rr_pp_config_check(const rr_pairing_config *cfg);
/* `key` without its "platform_" prefix, for every non-main configured radar. */
rr_status rr_pp_config_set(rr_pairing_config *cfg, const char *key, double value);
/* The value of platform key `key` (without "platform_"), as the first
 * registered radar's model holds it (rr_pp_config_set sets them alike), or
 * the default's; NaN for an unknown key. */
rr_real rr_pp_config_param(const rr_pairing_config *cfg, const char *key);
/* Initialise every registered radar's platform state (cfg checked). */
void rr_pp_init(rr_pairing *e);
/* A candidate sample d of pending plot p against main track tr at point q
 * (interpolated between its ring slots a and b):
 * fill its geometry and, with the model on, replace d by the sample corrected
 * with the current estimate. Returns the model's error if the corrected
 * sample cannot be formed. */
rr_status rr_pp_candidate(const rr_pairing *e, const rr_pending *p, const rr_main_track *tr,
                          uint32_t a, uint32_t b, const rr_vec3 *q, rr_sph *d,
                          rr_platform_geom *geom);
/* Push the decided sample of radar j (geometry geom, time t) to its
 * estimator (re-corrected with the newest estimate) and update the model.
 * Returns the estimator's push status; *sample is what was pushed. */
rr_status rr_pp_push(rr_pairing *e, uint8_t j, const rr_platform_geom *geom, rr_time_us t,
                     rr_sph *sample);
/* Full-model correction of a registered radar's plot with estimate b. */
rr_status rr_pp_correct(const rr_pairing *e, const rr_plot *in, const rr_sph *b, rr_plot *out);

#endif
