/* regd signals (sig.h). */
#define _POSIX_C_SOURCE 200809L

#include "sig.h"

#include <string.h>

volatile sig_atomic_t regd_sig_stop;
volatile sig_atomic_t regd_sig_reload;
volatile sig_atomic_t regd_sig_status;

static int install(const int *sigs, size_t n);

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
    sigset_t ours;
    unsigned i;
    int rc;
    /* Blocked while the handlers go in, unblocked after: one that is
     * pending (sent before regd ran, or inherited blocked from the parent)
     * then reaches its handler instead of the default action (or nothing). */
    (void)sigemptyset(&ours);
    for (i = 0; i < sizeof sigs / sizeof sigs[0]; ++i) {
        (void)sigaddset(&ours, sigs[i]);
    }
    (void)sigprocmask(SIG_BLOCK, &ours, NULL);
    rc = install(sigs, sizeof sigs / sizeof sigs[0]);
    (void)sigprocmask(SIG_UNBLOCK, &ours, NULL);
    return rc;
}

static int install(const int *sigs, size_t n)
{
    struct sigaction sa;
    size_t i;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    (void)sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0; /* no SA_RESTART: blocking calls return EINTR */
    for (i = 0; i < n; ++i) {
        if (sigaction(sigs[i], &sa, NULL) != 0) {
            return -1;
        }
    }
    sa.sa_handler = SIG_IGN;
    return sigaction(SIGPIPE, &sa, NULL);
}
