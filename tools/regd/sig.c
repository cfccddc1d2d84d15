/* regd signals (sig.h). */
#define _POSIX_C_SOURCE 200809L

#include "sig.h"

#include <string.h>

volatile sig_atomic_t regd_sig_stop;
volatile sig_atomic_t regd_sig_reload;
volatile sig_atomic_t regd_sig_status;

static void on_signal(int sig)
{
    switch (sig) {
    case SIGHUP:
        regd_sig_reload = 1;
        break;
    case SIGUSR1:
        regd_sig_status = 1;
        break;
    default:
        regd_sig_stop = sig;
        break;
    }
}

int regd_signals_install(void)
{
    static const int sigs[] = {SIGTERM, SIGINT, SIGHUP, SIGUSR1};
    struct sigaction sa;
    unsigned i;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    (void)sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0; /* no SA_RESTART: blocking calls return EINTR */
    for (i = 0; i < sizeof sigs / sizeof sigs[0]; ++i) {
        if (sigaction(sigs[i], &sa, NULL) != 0) {
            return -1;
        }
    }
    sa.sa_handler = SIG_IGN;
    return sigaction(SIGPIPE, &sa, NULL);
}
