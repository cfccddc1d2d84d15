#include "radreg/abi.h"

#include <string.h>

#include "radreg/pairing.h"

const char *rr_version(void)
{
    return RR_VERSION_STRING;
}

int rr_real_is_float(void)
{
    return RR_REAL_IS_FLOAT;
}

typedef struct named_size {
    const char *name;
    size_t size;
} named_size;

static size_t lookup(const named_size *table, size_t n, const char *name)
{
    size_t i;
    if (name == NULL) {
        return 0u;
    }
    for (i = 0; i < n; ++i) {
        if (strcmp(table[i].name, name) == 0) {
            return table[i].size;
        }
    }
    return 0u;
}

size_t rr_abi_sizeof(const char *type_name)
{
    static const named_size sizes[] = {
        {"rr_real", sizeof(rr_real)},
        {"rr_sph", sizeof(rr_sph)},
        {"rr_vec3", sizeof(rr_vec3)},
        {"rr_plot", sizeof(rr_plot)},
        {"rr_estimate", sizeof(rr_estimate)},
        {"rr_pair_event", sizeof(rr_pair_event)},
        {"rr_sample_config", sizeof(rr_sample_config)},
        {"rr_igmsr", sizeof(rr_igmsr)},
        {"rr_igmsrt", sizeof(rr_igmsrt)},
        {"rr_msr", sizeof(rr_msr)},
        {"rr_ls", sizeof(rr_ls)},
        {"rr_rls", sizeof(rr_rls)},
        {"rr_kf", sizeof(rr_kf)},
        {"rr_cvkf", sizeof(rr_cvkf)},
        {"rr_igmsra", sizeof(rr_igmsra)},
        {"rr_estimator", sizeof(rr_estimator)},
        {"rr_estimator_config", sizeof(rr_estimator_config)},
        {"rr_pairing", sizeof(rr_pairing)},
        {"rr_pairing_config", sizeof(rr_pairing_config)},
        {"rr_platform", sizeof(rr_platform)},
        {"rr_platform_config", sizeof(rr_platform_config)},
        {"rr_platform_estimate", sizeof(rr_platform_estimate)},
        {"rr_platform_geom", sizeof(rr_platform_geom)},
    };
    return lookup(sizes, sizeof sizes / sizeof sizes[0], type_name);
}

size_t rr_abi_limit(const char *name)
{
    static const named_size limits[] = {
        {"RR_MAX_RADARS", RR_MAX_RADARS},
        {"RR_MAX_TRACKS", RR_MAX_TRACKS},
        {"RR_IGMSR_MAX_WINDOW", RR_IGMSR_MAX_WINDOW},
        {"RR_MSR_MAX_WINDOW", RR_MSR_MAX_WINDOW},
        {"RR_MAX_PENDING", RR_MAX_PENDING},
        {"RR_PAIRING_MAX_EVENTS", RR_PAIRING_MAX_EVENTS},
        {"RR_IGMSR_MAX_ITERATIONS", RR_IGMSR_MAX_ITERATIONS},
    };
    return lookup(limits, sizeof limits / sizeof limits[0], name);
}
