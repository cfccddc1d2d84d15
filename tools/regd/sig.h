/*
 * regd signals: the handlers only set flags; the loops act on them.
 *   SIGTERM, SIGINT  stop cleanly (final publication, state saved)
 *   SIGHUP           reload the configuration file
 *   SIGUSR1          log one status line (counters, estimators)
 *   SIGPIPE          ignored (a closed output pipe is a write error instead)
 * Installed without SA_RESTART, so a blocking read or epoll_wait returns
 * EINTR and the loop sees the flag at once. Installed first thing in main,
 * with the four blocked meanwhile and unblocked after, so a signal sent
 * during start-up (or pending from the parent) reaches its handler.
 */
#ifndef REGD_SIG_H
#define REGD_SIG_H

#include <signal.h>

extern volatile sig_atomic_t regd_sig_stop;   /**< the signal number that asked to stop, or 0 */
extern volatile sig_atomic_t regd_sig_reload; /**< SIGHUP seen */
extern volatile sig_atomic_t regd_sig_status; /**< SIGUSR1 seen */

/** Install the handlers. 0, or -1 (errno set). */
int regd_signals_install(void);

#endif /* REGD_SIG_H */
