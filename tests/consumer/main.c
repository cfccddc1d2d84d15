/* Uses the installed headers and library the way an integrator would:
 * registers a constant relative bias and checks the estimate. */
#include <math.h>
#include <stdio.h>

#include <radreg/radreg.h>

static rr_igmsr state;

int main(void)
{
    rr_igmsr_config cfg;
    rr_estimate est;
    const rr_sph bias = {250.0f, 0.02f, -0.01f};
    int i;
    rr_igmsr_config_default(&cfg, NULL);
    if (rr_igmsr_init(&state, &cfg) != RR_OK) {
        return 1;
    }
    for (i = 0; i < 50; ++i) {
        rr_sph s = bias;
        s.r += (rr_real)((i % 5) - 2); /* +-2 m around the bias */
        if (rr_igmsr_push(&state, &s, (rr_time_us)i * 500000) != RR_OK) {
            return 2;
        }
    }
    if (rr_igmsr_get(&state, &est) != RR_OK || fabs((double)est.value.r - 250.0) > 1.0) {
        return 3;
    }
    printf("radreg %s: estimate %.1f m after %u samples (rr_real is %s)\n", RR_VERSION_STRING,
           (double)est.value.r, est.count, RR_REAL_IS_FLOAT ? "float" : "double");
    return 0;
}
