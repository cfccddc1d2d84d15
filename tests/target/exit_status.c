/* The board's exit status reaches ctest: prints with newlib's printf and
 * expf (through semihosting) and exits with the status given as argv[1]
 * (default 0). target_exit_status_* run it with 0 and with 3. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    volatile float x = 1.5f;
    const int status = argc > 1 ? atoi(argv[1]) : 0;
    printf("expf(%.1f) = %.6f, exiting with %d\n", (double)x, (double)expf(x), status);
    return status;
}
