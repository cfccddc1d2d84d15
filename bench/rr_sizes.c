/* rr_sizes: prints the size in bytes of radreg's state structs for this
 * build (its rr_build.h), one "name bytes" pair per line. README.md quotes
 * the figures of a build with RADREG_IGMSR_MAX_WINDOW=128, which
 * tools/test.sh rebuilds and compares. */
#include <stdio.h>

#include "radreg/radreg.h"

int main(void)
{
    printf("real %s\n", RR_REAL_IS_FLOAT ? "float" : "double");
    printf("RR_IGMSR_MAX_WINDOW %d\n", RR_IGMSR_MAX_WINDOW);
    printf("rr_igmsr %zu\n", sizeof(rr_igmsr));
    printf("rr_igmsrt %zu\n", sizeof(rr_igmsrt));
    printf("rr_msr %zu\n", sizeof(rr_msr));
    printf("rr_ls %zu\n", sizeof(rr_ls));
    printf("rr_kf %zu\n", sizeof(rr_kf));
    printf("rr_estimator %zu\n", sizeof(rr_estimator));
    printf("rr_pairing %zu\n", sizeof(rr_pairing));
    /* what the engine's capacity limits cost per entry */
    printf("RR_MAX_RADARS %d\nRR_MAX_TRACKS %d\nRR_MAX_PENDING %d\n", RR_MAX_RADARS,
           RR_MAX_TRACKS, RR_MAX_PENDING);
    printf("rr_main_track %zu\n", sizeof(rr_main_track));
    printf("rr_pending %zu\n", sizeof(rr_pending) + sizeof(uint16_t)); /* with its order[] index */
    return 0;
}
