/*
 * regd live mode: the pipeline on SocketCAN interfaces ([can] input and
 * output) through one epoll set (radreg::socketcan), with the timers on
 * CLOCK_MONOTONIC. Link loss is survived and reported (heartbeat Degraded
 * while a link is down, or does not exist yet: such an interface is looked
 * for every second and opened when it appears), kernel drops and error frames counted, a bus-off
 * controller restarted when [can] restart_on_bus_off is on.
 */
#ifndef REGD_LIVE_H
#define REGD_LIVE_H

#include "app.h"

/** Run until SIGTERM / SIGINT; returns the process exit status. */
int regd_run_live(regd_app *app);

#endif /* REGD_LIVE_H */
