/* regd --help text (help.h). Keep in step with docs/regd.md and regd.ini.
 * The estimator and [pairing] keys and every domain are printed from the
 * core's parameter table (radreg/params.h), never written here. */
#include "help.h"

#include <stdio.h>
#include <string.h>

#include "config.h"

static const char *const help_head[] = {
    "NAME\n",
    "    regd - radar bias registration daemon (radreg)\n",
    "\n",
    "SYNOPSIS\n",
    "    regd --config FILE [--estimates-out FILE] [--state FILE | --no-state]\n",
    "         [--syslog] [-v | -q] [--stats]\n",
    "    regd --config FILE --replay LOG [--replay-out OUT.log] [--estimates-out FILE]\n",
    "         [--state FILE | --no-state] [--stats]\n",
    "    regd --config FILE --check-config\n",
    "    regd --help | --version\n",
    "\n",
    "DESCRIPTION\n",
    "    regd reads the plots of two or more 3D radars from CAN (PlotA/PlotB pairs or\n",
    "    PlotFD frames, drivers/can/PROTOCOL.md), pairs the plots of each radar with the\n",
    "    main radar's (time alignment and association), estimates each radar's bias\n",
    "    relative to the main radar (IGMSR by default, with optional comparison\n",
    "    estimators fed the identical samples), and publishes on CAN:\n",
    "      - Bias_R<n> (0x200+n), pages 0 and 1, for every estimator of every\n",
    "        registered radar, every [output] bias_period_s, with a status:\n",
    "          reset       no sample yet (cold start)\n",
    "          converging  fewer than valid_min_samples samples, or quality below\n",
    "                      valid_min_quality (and not yet valid)\n",
    "          valid       reached valid_min_samples with quality >= valid_min_quality,\n",
    "                      and quality has not since fallen below invalid_quality\n",
    "          stale       no sample for stale_after_s\n",
    "        Comparison estimators share the Bias_R<n> id: receivers tell them apart by\n",
    "        page 1's Estimator signal (the primary is sent first each period).\n",
    "      - Platform_R<n> (0x210+n), pages 0..5, right after the primary's Bias pages\n",
    "        when [pairing] platform_site / platform_tilt / platform_clock is on: the\n",
    "        extended model's site offset, tilt and clock offset, each with its\n",
    "        standard error and status (off, unobservable, estimated, zero).\n",
    "      - CorrPlot*_R<n> (0x180+n / 0x188+n / 0x190+n): one corrected plot per\n",
    "        accepted plot of a registered radar, as it comes, in the form it came in\n",
    "        (or as [output] corrected_frames says): the plot minus the last published\n",
    "        primary estimate (exactly the values on the bus), if that estimate is valid\n",
    "        (or stale after valid); otherwise the plot unchanged ([output]\n",
    "        correct_when = always: whatever the status but reset).\n",
    "      - Heartbeat (0x700), all 15 pages once a second: state (starting until the\n",
    "        main radar's first plot, running, degraded while a link is down or\n",
    "        bus-off, stopping in the last burst) and the counters RxFrames, UnknownId,\n",
    "        WrongDlc, OutOfRange, UnmatchedPart, Duplicate, TimeBackwards,\n",
    "        ErrorFrames, KernelDrops, TxDrops, ParseErrors (replay log lines that are\n",
    "        not frames), and the capacity counters TracksDropped, Forced,\n",
    "        CapacityEpisodes (one warning per capacity episode).\n",
    "    Bad input (unknown ids, wrong lengths, out-of-range signals, unmatched or\n",
    "    duplicated plot parts, plots whose time is not after their radar's previous\n",
    "    plot, error frames) is counted and dropped; it never reaches the estimators.\n",
    "    A reset of the shared mission clock (8 main-radar plots in a row older than\n",
    "    its newest by more than track_timeout_s) is followed, the estimates kept.\n",
    "\n",
    "    Live (without --replay), regd waits on every [can] interface with epoll; its\n",
    "    timers run on CLOCK_MONOTONIC. With --replay it reads a candump -L log at full\n",
    "    speed and runs the same timers on the log's timestamps, so it publishes what a\n",
    "    live run at that timing would; --replay-out writes those frames as a candump\n",
    "    log, to be scored like a recording of a live run.\n",
    "\n",
    "    At stop, and every [regd] save_period_s, regd writes the estimator states to\n",
    "    the state file (temporary file, fsync, rename); at start it restores those\n",
    "    whose configuration is unchanged (warm start) and starts the others cold. A\n",
    "    truncated, corrupted or foreign state file is rejected with a message.\n",
    "\n",
    "OPTIONS\n",
    "    -c, --config FILE        the configuration (INI), required\n",
    "    -r, --replay LOG         replay a candump -L log ('-': standard input)\n",
    "    -o, --replay-out FILE    replay: write the published frames as a candump\n",
    "                             log ('-': standard output)\n",
    "    -e, --estimates-out FILE write every estimate update as a JSON line\n",
    "                             ('-': standard output)\n",
    "    -s, --state FILE         state file (overrides [regd] state_file)\n",
    "        --no-state           neither restore nor save estimator states\n",
    "        --check-config       validate the configuration, print a summary, exit\n",
    "        --stats              at exit, print one JSON line on standard output:\n",
    "                             frames read and processed, plots, throughput\n",
    "                             (per second of wall time and of CPU time),\n",
    "                             frame-in to corrected-plot-out latency (median,\n",
    "                             p90, p99, max, ns; CLOCK_MONOTONIC)\n",
    "        --syslog             log to syslog (LOG_DAEMON) instead of stderr\n",    "        --allow-root         run live as root (refused otherwise: regd needs\n",
    "                             no privilege; regd.service uses DynamicUser)\n",
    "    -v, --verbose            one log level more ([regd] log_level + 1)\n",
    "    -q, --quiet              one log level less\n",
    "    -h, --help               this text\n",
    "    -V, --version            version, radreg library version, protocol version\n",
    "\n",
    "CONFIGURATION FILE\n",
    "    INI (libinih): [section], key = value, comments from ';' or '#' at the start\n",
    "    of a line or ' ;' after a value. Unknown sections and keys, bad numbers,\n",
    "    out-of-range values and missing required keys are errors, reported as\n",
    "    FILE:LINE: [section] key: message. Units: metres, seconds, radians; every\n",
    "    angle key also accepts degrees as <key>_deg. The commented example,\n",
    "    tools/regd/regd.ini, lists every key with its default.\n",
    "    [regd]        main_radar (required), state_file, save_period_s, log_level,\n",
    "                  estimates_file (JSON lines as --estimates-out; relative: in\n",
    "                  $LOGS_DIRECTORY; reopened on SIGHUP)\n",
    "    [metrics]     file (Prometheus text, replaced atomically; relative: in\n",
    "                  $STATE_DIRECTORY), period_s\n",
    "    [radar.N]     one per radar, N = 0..7 (the low 3 bits of its CAN ids): name,\n",
    "                  site = x, y, z (metres, ENU; required), noise_r (m),\n",
    "                  noise_az, noise_el (1 sigma; required)\n",
    "    [can]         input = IF[, IF...] (required), output = IF (default: the\n",
    "                  first input), fd, restart_on_bus_off, part_gap_ms, rcvbuf_kib\n",
    "    [output]      bias_period_s, corrected_plots, corrected_frames\n",
    "                  (same|classic|fd), correct_when (valid|always), forward_main,\n",
    "                  heartbeat\n",
    "    [status]      valid_min_samples, valid_min_quality, invalid_quality,\n",
    "                  stale_after_s, no_sample_warn_s (default 60; 0: off: warn\n",
    "                  when a radar's plots give no sample this long)\n",
};

static const char *const help_tail[] = {
    "\n",
    "ESTIMATES (--estimates-out)\n",
    "    One JSON object per line: event (update, restored, reset, reload), rx_us\n",
    "    (receive time: kernel timestamp live, log time in replay), t_us (mission time\n",
    "    of the newest sample), radar, estimator, primary, status, bias_range_m,\n",
    "    bias_azimuth_rad, bias_elevation_rad, std_range_m, std_azimuth_rad,\n",
    "    std_elevation_rad, quality, samples, window, iterations; with the platform\n",
    "    model on, the primary's line adds platform: {site_x, site_y, site_z, pitch,\n",
    "    roll, clock: {status, value, std_error} (m, rad, s), updates, refused}.\n",
    "    An update line is\n",
    "    written for every estimator after each pairing step that gave it samples.\n",
    "\n",
    "SIGNALS\n",
    "    SIGTERM, SIGINT  stop: decide pending plots, publish the last estimates and a\n",
    "                     heartbeat burst (Stopping), save the state, exit 0\n",
    "    SIGHUP           reload the configuration; if the new file is invalid, log\n",
    "                     why and keep running on the old one; estimator states whose\n",
    "                     configuration did not change are kept ([can] interfaces only\n",
    "                     change at the next start); a file whose content did not\n",
    "                     change is not reloaded at all (nothing rebuilt). Counters\n",
    "                     run on across reloads. Reopens the estimates file (after\n",
    "                     logrotate renamed it)\n",
    "    SIGUSR1          log one status line: every counter and estimator\n",
    "\n",
    "FILES\n",
    "    /etc/regd/regd.ini       configuration (regd.service)\n",
    "    /var/lib/regd/state.bin  state file (regd.service: StateDirectory=regd; a\n",
    "                             relative state_file is taken in $STATE_DIRECTORY)\n",
    "    STATE.tmp                the state being written (O_EXCL, never through a\n",
    "                             link), renamed over STATE\n",
    "    STATE.lock               flock held while regd runs: one regd per state file\n",
    "    METRICS.tmp              the metrics being written, renamed over METRICS\n",
    "\n",
    "ENVIRONMENT\n",
    "    NOTIFY_SOCKET, WATCHDOG_USEC, WATCHDOG_PID  systemd Type=notify: READY=1,\n",
    "                     RELOADING=1, STOPPING=1, WATCHDOG=1, STATUS= (sd_notify)\n",
    "    JOURNAL_STREAM   when it names stderr, log lines get <N> priority prefixes\n",
    "    STATE_DIRECTORY, LOGS_DIRECTORY  where relative paths of the INI go\n",
    "\n",
    "EXIT STATUS\n",
    "    0   stopped by a signal, or the replay finished\n",
    "    64  bad command line (EX_USAGE)\n",
    "    65  no line of the replay log is a candump frame (EX_DATAERR)\n",
    "    66  the replay log cannot be opened (EX_NOINPUT)\n",
    "    69  a CAN interface cannot be opened (EX_UNAVAILABLE)\n",
    "    70  internal error (EX_SOFTWARE)\n",
    "    71  signal handlers cannot be installed (EX_OSERR)\n",
    "    64  also: two of config, replay log, state, outputs are the same file\n",
    "    73  an output file cannot be created, or an output or the state path is\n",
    "        not a regular file (device node but /dev/null for an output, FIFO,\n",
    "        directory; a state symlink), or\n",
    "        the state file exists but cannot be read (never overwritten)\n",
    "        (EX_CANTCREAT)\n",
    "    74  read error on the replay log, write error on an output, or the final\n",
    "        state save failed (EX_IOERR)\n",
    "    75  another regd holds the state file's lock (EX_TEMPFAIL)\n",
    "    77  live mode as root without --allow-root (EX_NOPERM)\n",
    "    78  invalid configuration (EX_CONFIG)\n",
    "\n",
    "EXAMPLES\n",
    "    regd --config /etc/regd/regd.ini\n",
    "    regd -c regd.ini --check-config\n",
    "    regd -c regd.ini --replay plots.log --replay-out regd.log --estimates-out est.jsonl\n",
    "    radsim simulate scenarios/paper.toml --out out/paper &&\n",
    "      python -m radsim.regdconf out/paper/scenario.json --out out/paper/regd.ini &&\n",
    "      regd -c out/paper/regd.ini -r out/paper/plots.log -o out/paper/regd.log --no-state\n",
    "    kill -USR1 $(pidof regd)    # status line in the log\n",
    "\n",
    "SEE ALSO\n",
    "    regd(8), docs/regd.md, tools/regd/regd.ini, regd.service,\n",
    "    drivers/can/PROTOCOL.md, candump(1), canplayer(1)\n",
};

#define ALL_KINDS ((1u << RR_EST_KIND_COUNT) - 1u)

/* The names of the rows in `scope`, once each, wrapped at 80 columns. */
static void print_keys(FILE *fp, const char *label, uint32_t scope)
{
    size_t i, j, col, n = 0;
    col = (size_t)fprintf(fp, "    %-14s", label);
    for (i = 0; i < rr_param_count(); ++i) {
        const rr_param *p = rr_param_at(i);
        int seen = 0;
        if ((p->scope & scope) == 0u) {
            continue;
        }
        for (j = 0; j < i; ++j) {
            const rr_param *q = rr_param_at(j);
            seen |= (q->scope & scope) != 0u && strcmp(q->name, p->name) == 0;
        }
        if (seen) {
            continue;
        }
        if (n++ > 0u) {
            col += (size_t)fprintf(fp, ",");
        }
        if (col + strlen(p->name) + 2u > 80u) {
            (void)fprintf(fp, "\n%18s", "");
            col = 18;
        } else if (n > 1u) {
            col += (size_t)fprintf(fp, " ");
        }
        col += (size_t)fprintf(fp, "%s", p->name);
    }
    (void)fputs("\n", fp);
}

static void print_scope(FILE *fp, uint32_t scope)
{
    unsigned k;
    const char *sep = "";
    if ((scope & ALL_KINDS) == ALL_KINDS) {
        (void)fputs("every estimator", fp);
        sep = ", ";
    } else {
        for (k = 0; k < RR_EST_KIND_COUNT; ++k) {
            if ((scope & RR_PARAM_KIND(k)) != 0u) {
                (void)fprintf(fp, "%s%s", sep, rr_estimator_name((rr_estimator_kind)k));
                sep = ", ";
            }
        }
    }
    if ((scope & RR_PARAM_PAIRING) != 0u) {
        (void)fprintf(fp, "%s[pairing]", sep);
        sep = ", ";
    }
    if ((scope & RR_PARAM_RADAR) != 0u) {
        (void)fprintf(fp, "%s[radar.N]", sep);
    }
}

void regd_print_help_config(FILE *fp)
{
    size_t i;
    char domain[128];
    print_keys(fp, "[pairing]", RR_PARAM_PAIRING);
    (void)fputs("    [estimator]   kind (igmsr|msr|ls|rls|kf|igmsr-t|cvkf|igmsr-a), compare = KIND[, KIND...],\n"
                "                  and the primary's parameters (as its kind allows):\n", fp);
    print_keys(fp, "", ALL_KINDS);
    (void)fputs("    [estimator.KIND]      parameters of comparison estimator KIND\n"
                "    [radar.N.estimator]   parameters of radar N's primary estimator only\n"
                "\n"
                "PARAMETERS (the radreg core's table, radreg/params.h; angles in radians or\n"
                "as <key>_deg in degrees)\n",
                fp);
    for (i = 0; i < rr_param_count(); ++i) {
        const rr_param *p = rr_param_at(i);
        (void)fprintf(fp, "    %-18s %s\n      ", p->name, p->doc);
        print_scope(fp, p->scope);
        (void)fprintf(fp, ": %s\n", regd_param_domain(p, 0, domain, sizeof domain));
    }
}

void regd_print_help(void)
{
    size_t i;
    for (i = 0; i < sizeof help_head / sizeof help_head[0]; ++i) {
        (void)fputs(help_head[i], stdout);
    }
    regd_print_help_config(stdout);
    for (i = 0; i < sizeof help_tail / sizeof help_tail[0]; ++i) {
        (void)fputs(help_tail[i], stdout);
    }
}
