/** @file
 * radreg build and ABI facts at run time, for bindings (tools/radsim/core.py
 * loads libradreg.so with ctypes) and for programs that must check that the
 * library they loaded matches the headers they were compiled with.
 */
#ifndef RADREG_ABI_H
#define RADREG_ABI_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Library version, "MAJOR.MINOR.PATCH". */
const char *rr_version(void);

/** 1 if rr_real is float in this build, 0 if double. */
int rr_real_is_float(void);

/**
 * sizeof a public type by name: "rr_real", "rr_sph", "rr_vec3", "rr_plot",
 * "rr_estimate", "rr_pair_event", "rr_sample_config", "rr_igmsr", "rr_igmsrt", "rr_msr", "rr_ls",
 * "rr_rls", "rr_kf", "rr_cvkf", "rr_igmsra", "rr_estimator", "rr_estimator_config", "rr_pairing",
 * "rr_pairing_config", "rr_platform", "rr_platform_config", "rr_platform_estimate",
 * "rr_platform_geom". 0 for NULL or an unknown name. O(number of names).
 */
size_t rr_abi_sizeof(const char *type_name);

/** A compile-time limit by name: "RR_MAX_RADARS", "RR_MAX_TRACKS",
 *  "RR_IGMSR_MAX_WINDOW", "RR_MSR_MAX_WINDOW", "RR_MAX_PENDING",
 *  "RR_PAIRING_MAX_EVENTS", "RR_IGMSR_MAX_ITERATIONS". 0 if unknown. */
size_t rr_abi_limit(const char *name);

#ifdef __cplusplus
}
#endif

#endif /* RADREG_ABI_H */
