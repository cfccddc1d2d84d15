/* The board's exit status reaches ctest: prints with newlib's printf and
 * expf (through semihosting) and exits with the status given as argv[1]
 * (default 0), or faults ("fault"). target_exit_status_* run it with 0, 3
 * and fault (the board's fault handler exits with 99). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    volatile float x = 1.5f;
    const int status = argc > 1 ? atoi(argv[1]) : 0;
    if (argc > 1 && argv[1][0] == 'f') { /* "fault": a bus fault ends the run with 99 */
        printf("reading unmapped memory\n");
        fflush(stdout);
        return (int)*(volatile unsigned *)0xF0000000u;
    }
    printf("expf(%.1f) = %.6f, exiting with %d\n", (double)x, (double)expf(x), status);
    return status;
}
