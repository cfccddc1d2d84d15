/* The installation constants of the example firmware: the ship of
 * scenarios/paper.toml (radar 1 registered against the main radar 2), as
 * `radsim regd-config` writes them for regd. A real installation compiles in
 * its own surveyed sites and radar noise figures. */
#ifndef RR_FW_SHIP_CONFIG_H
#define RR_FW_SHIP_CONFIG_H

#define FW_MAIN_RADAR 2u
#define FW_RADAR_MASK ((1u << 1) | (1u << 2))
/* 0.3 degree in radians, as the INI carries it; the tables are rr_real
 * (converted at compile time: no double arithmetic at run time) */
#define FW_NOISE_ANGLE_RAD ((rr_real)0.005235987755982988)

/* Sites (east, north, up; metres) and noises (m, rad, rad) by radar id. */
#define FW_SITES {{0, 0, 0}, {-90.0, -90.0, -46.0}, {145.0, 145.0, 55.0}}
#define FW_NOISES                                                                              \
    {{100.0, FW_NOISE_ANGLE_RAD, FW_NOISE_ANGLE_RAD},                                          \
     {100.0, FW_NOISE_ANGLE_RAD, FW_NOISE_ANGLE_RAD},                                          \
     {100.0, FW_NOISE_ANGLE_RAD, FW_NOISE_ANGLE_RAD}}
#define FW_N_SITES 3u

/* regd's defaults ([output] / [status] sections of tools/regd/regd.ini). */
#define FW_BIAS_PERIOD_US 1000000ll   /* bias_period_s = 1 */
#define FW_PART_GAP_US 50000ll        /* part_gap_ms = 50 */
#define FW_VALID_MIN_SAMPLES 30u
#define FW_VALID_MIN_QUALITY 0.5
#define FW_INVALID_QUALITY 0.3
#define FW_STALE_AFTER_US 30000000ll /* 30 s */

#endif
