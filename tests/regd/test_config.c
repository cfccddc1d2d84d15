/*
 * regd configuration loader: good files give the documented values, bad
 * files give exactly one "FILE:LINE: [section] key: message" per problem.
 */
#define _DEFAULT_SOURCE 1

#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "config.h"
#include "help.h"

/* Equal as the build's rr_real can hold them: a value read from the file
 * (in degrees, converted in double) and the same default computed by the
 * core in float differ in the last bit. */
#define REAL_EQ(a, b) \
    (fabs((double)(a) - (double)(b)) <= (RR_REAL_IS_FLOAT ? 1e-6 : 1e-15) * (1.0 + fabs((double)(b))))

#ifndef REGD_SOURCE_DIR
#error "REGD_SOURCE_DIR (tools/regd) must be defined by the build"
#endif

static char g_dir[256];
static char g_path[512];
static char g_err[REGD_ERR_SIZE];
static char g_expect[REGD_ERR_SIZE];
static regd_config g_cfg, g_cfg2;

/* The smallest valid file. Line numbers matter to the tests below:
 *  1 [regd]  2 main_radar  4 [radar.1]  5 site  6-8 noise  10 [radar.2]
 * 11 site  12-14 noise  16 [can]  17 input; appended text starts at line 18. */
static const char base[] = "[regd]\n"
                           "main_radar = 2\n"
                           "\n"
                           "[radar.1]\n"
                           "site = 0, 0, 0\n"
                           "noise_r = 100\n"
                           "noise_az_deg = 0.3\n"
                           "noise_el_deg = 0.3\n"
                           "\n"
                           "[radar.2]\n"
                           "site = 100, 50, 10\n"
                           "noise_r = 50\n"
                           "noise_az_deg = 0.2\n"
                           "noise_el_deg = 0.4\n"
                           "\n"
                           "[can]\n"
                           "input = vcan0\n";

static void setup(void)
{
    (void)snprintf(g_dir, sizeof g_dir, "/tmp/regd-test-config-XXXXXX");
    ck_assert_ptr_nonnull(mkdtemp(g_dir));
}

static void teardown(void)
{
    (void)unlink(g_path);
    (void)rmdir(g_dir);
}

static const char *write_file(const char *text)
{
    FILE *fp;
    (void)snprintf(g_path, sizeof g_path, "%s/regd.ini", g_dir);
    fp = fopen(g_path, "w");
    ck_assert_ptr_nonnull(fp);
    ck_assert_int_eq((int)fwrite(text, 1, strlen(text), fp), (int)strlen(text));
    ck_assert_int_eq(fclose(fp), 0);
    return g_path;
}

/* Load base + extra; return the error text ("" when it loads). */
static const char *load_with(const char *extra, regd_config *cfg)
{
    static char text[8192];
    (void)snprintf(text, sizeof text, "%s%s", base, extra);
    if (regd_config_load(cfg, write_file(text), g_err, sizeof g_err) == 0) {
        ck_assert_str_eq(g_err, "");
        return "";
    }
    ck_assert_str_ne(g_err, "");
    return g_err;
}

/* "<path>:<rest>\n" for each line of `lines` (separated by '|'). */
static const char *expect(const char *lines)
{
    const char *p = lines;
    size_t len = 0;
    g_expect[0] = '\0';
    while (*p != '\0') {
        const char *bar = strchr(p, '|');
        const size_t n = bar ? (size_t)(bar - p) : strlen(p);
        len += (size_t)snprintf(g_expect + len, sizeof g_expect - len, "%s:%.*s\n", g_path, (int)n, p);
        p += n + (bar ? 1u : 0u);
    }
    return g_expect;
}

#define DEG(x) ((x) * 3.14159265358979323846 / 180.0)

/* ---- good files ---------------------------------------------------------- */

START_TEST(minimal_file_gives_the_documented_defaults)
{
    regd_config *c = &g_cfg;
    rr_pairing_config ref;
    rr_vec3 sites[RR_MAX_RADARS];
    rr_sph noises[RR_MAX_RADARS];
    ck_assert_str_eq(load_with("", c), "");
    ck_assert_uint_eq(c->main_radar, 2);
    ck_assert_uint_eq(c->radar_mask, 0x6u);
    ck_assert_str_eq(c->radar_name[1], "radar 1");
    ck_assert_str_eq(c->state_file, "");
    ck_assert_int_eq((int)c->save_period_us, 60000000);
    ck_assert_uint_eq(c->n_input, 1);
    ck_assert_str_eq(c->input[0], "vcan0");
    ck_assert_str_eq(c->output, "vcan0"); /* default: the first input */
    ck_assert_uint_eq(c->fd, 1);
    ck_assert_uint_eq(c->restart_on_bus_off, 0);
    ck_assert_int_eq((int)c->part_gap_us, 50000);
    ck_assert_int_eq((int)c->bias_period_us, 1000000);
    ck_assert_uint_eq(c->corrected_plots, 1);
    ck_assert_int_eq(c->corrected_frames, REGD_FRAMES_SAME);
    ck_assert_int_eq(c->correct_when, REGD_CORRECT_VALID);
    ck_assert_uint_eq(c->forward_main, 0);
    ck_assert_uint_eq(c->heartbeat, 1);
    ck_assert_uint_eq(c->valid_min_samples, 30);
    ck_assert(c->valid_min_quality == 0.5 && c->invalid_quality == 0.3);
    ck_assert_int_eq((int)c->stale_after_us, 30000000);
    ck_assert_int_eq(c->primary, RR_EST_IGMSR);
    ck_assert_uint_eq(c->n_compare, 0);
    /* Sites and noise as written, degrees converted. */
    ck_assert(c->pairing.site[2].x == 100.0 && c->pairing.site[2].y == 50.0 &&
              c->pairing.site[2].z == 10.0);
    ck_assert(c->pairing.noise[2].r == 50.0);
    ck_assert(REAL_EQ(c->pairing.noise[2].az, DEG(0.2)));
    ck_assert(REAL_EQ(c->pairing.noise[2].el, DEG(0.4)));
    /* Estimation exactly as the core's own defaults for these radars. */
    memset(sites, 0, sizeof sites);
    memset(noises, 0, sizeof noises);
    sites[1] = c->pairing.site[1];
    sites[2] = c->pairing.site[2];
    noises[1] = c->pairing.noise[1];
    noises[2] = c->pairing.noise[2];
    noises[0] = noises[3] = noises[4] = noises[5] = noises[6] = noises[7] = noises[1];
    ck_assert_int_eq(rr_pairing_config_default(&ref, 0x6u, 2u, sites, noises, RR_EST_IGMSR), RR_OK);
    ck_assert(c->pairing.max_gap_us == ref.max_gap_us);
    ck_assert(c->pairing.gate_chi2 == ref.gate_chi2);
    ck_assert(c->pairing.sample.method == ref.sample.method);
    ck_assert(regd_estimator_config_hash(&c->pairing.estimator[1]) ==
              regd_estimator_config_hash(&ref.estimator[1]));
    ck_assert_ptr_eq(regd_config_estimator(c, 1, RR_EST_IGMSR), &c->pairing.estimator[1]);
    ck_assert_ptr_null(regd_config_estimator(c, 2, RR_EST_IGMSR)); /* the main radar */
    ck_assert_ptr_null(regd_config_estimator(c, 1, RR_EST_MSR));   /* not configured */
}
END_TEST

/* The shipped example claims to show every default: it must load and give
 * the same estimation as the minimal file with the same radars. */
START_TEST(shipped_example_loads_and_shows_the_defaults)
{
    static const char radars[] = "[regd]\nmain_radar = 2\nstate_file = state.bin\n"
                                 "[radar.1]\nname = aft mast\nsite = -90, -90, -46\nnoise_r = 100\n"
                                 "noise_az_deg = 0.3\nnoise_el_deg = 0.3\n"
                                 "[radar.2]\nsite = 145, 145, 55\nnoise_r = 100\n"
                                 "noise_az_deg = 0.3\nnoise_el_deg = 0.3\n"
                                 "[can]\ninput = can0\n";
    regd_config *ex = &g_cfg, *mi = &g_cfg2;
    unsigned i;
    ck_assert_int_eq(regd_config_load(ex, REGD_SOURCE_DIR "/regd.ini", g_err, sizeof g_err), 0);
    ck_assert_str_eq(g_err, "");
    ck_assert_int_eq(regd_config_load(mi, write_file(radars), g_err, sizeof g_err), 0);
    ck_assert_str_eq(ex->radar_name[1], "aft mast");
    ck_assert_str_eq(ex->state_file, "state.bin");
    ck_assert(ex->save_period_us == mi->save_period_us && ex->log_level == mi->log_level);
    ck_assert(ex->fd == mi->fd && ex->restart_on_bus_off == mi->restart_on_bus_off &&
              ex->part_gap_us == mi->part_gap_us && ex->rcvbuf_bytes == mi->rcvbuf_bytes);
    ck_assert(ex->bias_period_us == mi->bias_period_us &&
              ex->corrected_plots == mi->corrected_plots &&
              ex->corrected_frames == mi->corrected_frames &&
              ex->correct_when == mi->correct_when && ex->forward_main == mi->forward_main &&
              ex->heartbeat == mi->heartbeat);
    ck_assert(ex->valid_min_samples == mi->valid_min_samples &&
              ex->valid_min_quality == mi->valid_min_quality &&
              ex->invalid_quality == mi->invalid_quality &&
              ex->stale_after_us == mi->stale_after_us);
    ck_assert(ex->pairing.max_gap_us == mi->pairing.max_gap_us);
    ck_assert(ex->pairing.track_timeout_us == mi->pairing.track_timeout_us);
    ck_assert(REAL_EQ(ex->pairing.gate_chi2, mi->pairing.gate_chi2));
    ck_assert(REAL_EQ(ex->pairing.bias_prior.r, mi->pairing.bias_prior.r) &&
              REAL_EQ(ex->pairing.bias_prior.az, mi->pairing.bias_prior.az) &&
              REAL_EQ(ex->pairing.bias_prior.el, mi->pairing.bias_prior.el));
    ck_assert(ex->pairing.min_count_for_gate == mi->pairing.min_count_for_gate);
    ck_assert(ex->pairing.sample.method == mi->pairing.sample.method);
    ck_assert(REAL_EQ(ex->pairing.sample.min_cos_el, mi->pairing.sample.min_cos_el));
    ck_assert(REAL_EQ(ex->pairing.sample.max_abs.r, mi->pairing.sample.max_abs.r) &&
              REAL_EQ(ex->pairing.sample.max_abs.az, mi->pairing.sample.max_abs.az) &&
              REAL_EQ(ex->pairing.sample.max_abs.el, mi->pairing.sample.max_abs.el));
    ck_assert_int_eq(ex->primary, mi->primary);
    ck_assert_uint_eq(ex->n_compare, mi->n_compare);
    for (i = 0; i < RR_MAX_RADARS; ++i) {
        ck_assert(regd_estimator_config_hash(&ex->pairing.estimator[i]) ==
                  regd_estimator_config_hash(&mi->pairing.estimator[i]));
    }
    ck_assert(regd_config_reg_hash(ex, 1, &ex->pairing.estimator[1]) ==
              regd_config_reg_hash(mi, 1, &mi->pairing.estimator[1]));
}
END_TEST

START_TEST(every_key_is_applied)
{
    regd_config *c = &g_cfg;
    const char *err = load_with("output = vcan1\n"
                                "fd = off\n"
                                "restart_on_bus_off = yes\n"
                                "part_gap_ms = 20\n"
                                "rcvbuf_kib = 64\n"
                                "[output]\n"
                                "bias_period_s = 0.5\n"
                                "corrected_plots = off\n"
                                "corrected_frames = classic\n"
                                "correct_when = always\n"
                                "forward_main = true\n"
                                "heartbeat = 0\n"
                                "[status]\n"
                                "valid_min_samples = 10\n"
                                "valid_min_quality = 0.8\n"
                                "invalid_quality = 0.6\n"
                                "stale_after_s = 5\n"
                                "[pairing]\n"
                                "max_gap_s = 4\n"
                                "gate_chi2 = 11.3\n"
                                "bias_prior_az_deg = 3\n"
                                "sample_method = linearised\n"
                                "max_abs_r = 0\n"
                                "[estimator]\n"
                                "compare = msr, LS, kf, IGMSR_T\n"
                                "window = 64\n"
                                "lambda = 0.95\n"
                                "bandwidth_az_deg = 1\n"
                                "[estimator.msr]\n"
                                "window = 512\n"
                                "[estimator.kf]\n"
                                "q_r = 4\n"
                                "[estimator.igmsr-t]\n"
                                "change_threshold = 9\n"
                                "slope_shrink = 2\n"
                                "[radar.1.estimator]\n"
                                "iterations = 20\n",
                                c);
    ck_assert_str_eq(err, "");
    ck_assert_str_eq(c->output, "vcan1");
    ck_assert(c->fd == 0 && c->restart_on_bus_off == 1 && c->part_gap_us == 20000 &&
              c->rcvbuf_bytes == 65536);
    ck_assert(c->bias_period_us == 500000 && c->corrected_plots == 0 &&
              c->corrected_frames == REGD_FRAMES_CLASSIC && c->correct_when == REGD_CORRECT_ALWAYS &&
              c->forward_main == 1 && c->heartbeat == 0);
    ck_assert(c->valid_min_samples == 10 && c->valid_min_quality == 0.8 &&
              c->invalid_quality == 0.6 && c->stale_after_us == 5000000);
    ck_assert(c->pairing.max_gap_us == 4000000 && c->pairing.gate_chi2 == (rr_real)11.3);
    ck_assert(c->pairing.bias_prior.az == (rr_real)DEG(3.0));
    ck_assert(c->pairing.sample.method == RR_SAMPLE_LINEARISED && c->pairing.sample.max_abs.r == 0);
    ck_assert_uint_eq(c->n_compare, 4);
    ck_assert(c->compare[0] == RR_EST_MSR && c->compare[1] == RR_EST_LS && c->compare[2] == RR_EST_KF &&
              c->compare[3] == RR_EST_IGMSRT);
    ck_assert(c->compare_cfg[1][3].u.igmsr.change_threshold == 9.0 &&
              c->compare_cfg[1][3].u.igmsr.slope_shrink == 2.0);
    ck_assert_uint_eq(c->pairing.estimator[1].u.igmsr.window, 64);
    ck_assert(c->pairing.estimator[1].u.igmsr.lambda == (rr_real)0.95);
    ck_assert(c->pairing.estimator[1].u.igmsr.bandwidth.az == (rr_real)DEG(1.0));
    ck_assert_uint_eq(c->pairing.estimator[1].u.igmsr.max_iterations, 20);
    ck_assert_uint_eq(c->compare_cfg[1][0].u.msr.window, 512);
    ck_assert_uint_eq(c->compare_cfg[1][1].u.ls.window, 128); /* LS default */
    ck_assert(c->compare_cfg[1][2].u.kf.q.r == 4.0);
    ck_assert_ptr_eq(regd_config_estimator(c, 1, RR_EST_KF), &c->compare_cfg[1][2]);
}
END_TEST

START_TEST(platform_keys_switch_the_extended_model)
{
    regd_config *c = &g_cfg;
    const char *err = load_with("[pairing]\n"
                                "platform_site = 1\n"
                                "platform_clock = 1\n"
                                "platform_prior_site_m = 50\n"
                                "platform_min_significance = 2\n",
                                c);
    ck_assert_str_eq(err, "");
    ck_assert_uint_eq(c->pairing.platform[1].groups, RR_PLATFORM_SITE | RR_PLATFORM_CLOCK);
    ck_assert(c->pairing.platform[1].prior_site_m == (rr_real)50);
    ck_assert(c->pairing.platform[1].min_significance == (rr_real)2);
    /* off by default */
    ck_assert_str_eq(load_with("", c), "");
    ck_assert_uint_eq(c->pairing.platform[1].groups, 0u);
}
END_TEST

START_TEST(platform_model_changes_the_registration_hash)
{
    regd_config *a = &g_cfg, *b = &g_cfg2;
    uint64_t h_off;
    ck_assert_str_eq(load_with("", a), "");
    h_off = regd_config_reg_hash(a, 1, &a->pairing.estimator[1]);
    ck_assert_str_eq(load_with("[pairing]\nplatform_site = 0\n", b), "");
    ck_assert(h_off == regd_config_reg_hash(b, 1, &b->pairing.estimator[1]));
    ck_assert_str_eq(load_with("[pairing]\nplatform_site = 1\n", b), "");
    ck_assert(h_off != regd_config_reg_hash(b, 1, &b->pairing.estimator[1]));
}
END_TEST

START_TEST(order_indentation_comments_and_colons)
{
    /* [pairing] and [estimator] before the radars, indented keys, inline
     * comments, "key: value", a BOM-less CRLF line. */
    static const char text[] = "; a comment\n"
                               "# another\n"
                               "[estimator]\n"
                               "    window = 32   ; inline comment\n"
                               "[pairing]\n"
                               "\tmax_gap_s: 3\n"
                               "[regd]\r\n"
                               "main_radar = 1\r\n"
                               "[radar.1]\n  site = 1,2,3\n  noise_r = 10\n  noise_az = 0.001\n"
                               "  noise_el = 0.002\n"
                               "[radar.4]\nsite = -1.5e3, 2e2, 0\nnoise_r = 10\nnoise_az = 0.001\n"
                               "noise_el = 0.002\n"
                               "[can]\ninput = can0, can1\n";
    regd_config *c = &g_cfg;
    ck_assert_int_eq(regd_config_load(c, write_file(text), g_err, sizeof g_err), 0);
    ck_assert_uint_eq(c->main_radar, 1);
    ck_assert_uint_eq(c->radar_mask, 0x12u);
    ck_assert_uint_eq(c->pairing.estimator[4].u.igmsr.window, 32);
    ck_assert(c->pairing.max_gap_us == 3000000);
    ck_assert(c->pairing.site[4].x == -1500.0 && c->pairing.site[4].y == 200.0);
    ck_assert_uint_eq(c->n_input, 2);
    ck_assert_str_eq(c->input[1], "can1");
    ck_assert_str_eq(c->output, "can0");
}
END_TEST

START_TEST(degrees_and_radians_agree)
{
    regd_config *a = &g_cfg, *b = &g_cfg2;
    ck_assert_str_eq(load_with("[estimator]\nbandwidth_el_deg = 0.5\n", a), "");
    ck_assert_str_eq(load_with("[estimator]\nbandwidth_el = 0.008726646259971648\n", b), "");
    ck_assert(a->pairing.estimator[1].u.igmsr.bandwidth.el ==
              b->pairing.estimator[1].u.igmsr.bandwidth.el);
}
END_TEST

START_TEST(hashes_follow_the_registration_configuration)
{
    regd_config *a = &g_cfg, *b = &g_cfg2;
    uint64_t h1, h2;
    ck_assert_str_eq(load_with("[output]\nbias_period_s = 2\n", a), "");
    ck_assert_str_eq(load_with("[status]\nvalid_min_samples = 5\n", b), "");
    /* Outputs and status rules do not change the meaning of a state. */
    h1 = regd_config_reg_hash(a, 1, &a->pairing.estimator[1]);
    h2 = regd_config_reg_hash(b, 1, &b->pairing.estimator[1]);
    ck_assert(h1 == h2);
    /* An estimator parameter, a site or the sample method do. */
    ck_assert_str_eq(load_with("[estimator]\nkappa = 0.06\n", b), "");
    ck_assert(h1 != regd_config_reg_hash(b, 1, &b->pairing.estimator[1]));
    ck_assert_str_eq(load_with("[pairing]\nsample_method = linearised\n", b), "");
    ck_assert(h1 != regd_config_reg_hash(b, 1, &b->pairing.estimator[1]));
    ck_assert_str_eq(load_with("[radar.3]\nsite = 1,1,1\nnoise_r = 1\nnoise_az = 0.01\n"
                               "noise_el = 0.01\n",
                               b),
                     "");
    ck_assert(h1 == regd_config_reg_hash(b, 1, &b->pairing.estimator[1])); /* another radar */
}
END_TEST

/* ---- bad files: the exact message --------------------------------------- */

typedef struct bad_case {
    const char *extra;  /* appended to base (first line 18) */
    const char *expect; /* "LINE: [section] key: message", '|' between lines */
} bad_case;

static const bad_case bad_cases[] = {
    {"[foo]\n",
     "18: [foo]: unknown section (known: regd, can, output, status, metrics, pairing, estimator, "
     "estimator.<kind>, radar.<id>, radar.<id>.estimator)"},
    {"inptu = can1\n", "18: [can] inptu: unknown key"},
    {"[radar.3]\nsite = 1, 2\nnoise_r = abc\nnoise_az = 0.01\nnoise_el = 0.01\n",
     "19: [radar.3] site: '1, 2' is not three numbers x, y, z (metres)|"
     "20: [radar.3] noise_r: 'abc' is not a number"},
    {"[estimator]\nlambda = 1.5\n",
     "19: [estimator] lambda: 1.5 is out of range for igmsr (> 0 and <= 1)"},
    {"[estimator]\nwindow = 12.5\n",
     "19: [estimator] window: '12.5' is not a whole number in 0 .. 4294967295"},
    {"[estimator]\nkind = ls\nlambda = 0.9\n",
     "20: [estimator] lambda: not a parameter of the ls estimator"},
    {"[estimator]\nkind = foo\n",
     "19: [estimator] kind: unknown estimator 'foo' (known: igmsr, msr, ls, rls, kf, igmsr-t, cvkf, igmsr-a)"},
    {"[estimator]\ncompare = msr, igmsr\n",
     "19: [estimator] compare: igmsr is the primary estimator ([estimator] kind)"},
    {"[estimator]\ncompare = msr, msr\n", "19: [estimator] compare: msr listed twice"},
    {"[estimator.kf]\nq_r = 1\n",
     "18: [estimator.kf]: kf is not in [estimator] compare (the primary's parameters go in "
     "[estimator])"},
    {"[estimator]\nq_az_deg = 1\n", "19: [estimator] q_az_deg: unknown estimator parameter"},
    {"[estimator]\nchange_threshold = 5\n",
     "19: [estimator] change_threshold: not a parameter of the igmsr estimator"},
    {"[estimator]\nkind = igmsr-t\nchange_threshold = -1\n",
     "20: [estimator] change_threshold: -1 is out of range for igmsr-t (>= 0 sample sigmas; 0: off)"},
    {"[radar.2.estimator]\nwindow = 10\n",
     "18: [radar.2.estimator]: radar 2 is the main radar, it has no estimator"},
    {"[radar.9]\n", "18: [radar.9]: radar id out of range (0 .. 7)"},
    {"[pairing]\nmin_cos_el = 1.5\n", "19: [pairing] min_cos_el: 1.5 is out of range (> 0 and < 1)"},
    {"[pairing]\nsample_method = cubic\n",
     "19: [pairing] sample_method: 'cubic' is not linearised or exact"},
    {"[pairing]\nmax_gap_s = -1\n", "19: [pairing] max_gap_s: -1 is out of range (> 0 s)"},
    {"[pairing]\nplatform_tilt = 2\n", "19: [pairing] platform_tilt: '2' is not on or off (on, off, yes, no, true, false, 1, 0)"},
    {"[output]\nbias_period_s = 0\n",
     "19: [output] bias_period_s: 0 is out of range (0.01 .. 3600 s)"},
    {"[output]\ncorrected_frames = cubic\n",
     "19: [output] corrected_frames: 'cubic' is not same, classic or fd"},
    {"[output]\nheartbeat = maybe\n",
     "19: [output] heartbeat: 'maybe' is not on or off (on, off, yes, no, true, false, 1, 0)"},
    {"fd = off\n[output]\ncorrected_frames = fd\n",
     "20: [output] corrected_frames: fd needs [can] fd = on"},
    {"[status]\nvalid_min_quality = 0.4\ninvalid_quality = 0.6\n",
     "20: [status] invalid_quality: 0.6 is above valid_min_quality (0.4)"},
    {"output = this-name-is-too-long\n",
     "18: [can] output: 'this-name-is-too-long' is not an interface name (1 .. 15 characters)"},
    {"input = vcan1\n", "18: [can] input: given twice (first on line 17 as input)"},
    {"[radar.1]\n", "18: [radar.1]: section given twice (first on line 4)"},
    {"this line has no equals sign\n",
     "18: expected '[section]' or 'key = value', found 'this line has no equals sign'"},
    {"[output\n", "18: section header without ']'"},
    {"[regd]\n", "18: [regd]: section given twice (first on line 1)"},
    /* issue 9: numbers are decimal with nothing after them; tiny periods refused */
    {"[pairing]\nmax_gap_s = 0x10\n", "19: [pairing] max_gap_s: '0x10' is not a number"},
    {"[pairing]\nmax_gap_s = 0x1p3\n", "19: [pairing] max_gap_s: '0x1p3' is not a number"},
    {"[pairing]\nmax_gap_s = inf\n", "19: [pairing] max_gap_s: 'inf' is not a number"},
    {"[pairing]\nmax_gap_s = nan\n", "19: [pairing] max_gap_s: 'nan' is not a number"},
    {"[pairing]\nmax_gap_s = 2s\n", "19: [pairing] max_gap_s: '2s' is not a number"},
    {"[pairing]\nmax_gap_s = 1e-400\n", "19: [pairing] max_gap_s: '1e-400' is not a number"},
    {"[pairing]\nmax_gap_s = 1e\n", "19: [pairing] max_gap_s: '1e' is not a number"},
    {"[radar.3]\nsite = 0x10, 0, 0\nnoise_r = 1\nnoise_az = 0.01\nnoise_el = 0.01\n",
     "19: [radar.3] site: '0x10, 0, 0' is not three numbers x, y, z (metres)"},
    {"part_gap_ms = 0.0001\n", "18: [can] part_gap_ms: 0.0001 is out of range (0.001 .. 10000 ms; 0: no limit)"},
    {"[status]\nstale_after_s = 1e-7\n", "19: [status] stale_after_s: 1e-7 is out of range (0.001 .. 86400 s)"},
    {"[output]\nbias_period_s = 0.001\n",
     "19: [output] bias_period_s: 0.001 is out of range (0.01 .. 3600 s)"},
};

START_TEST(bad_file_gives_the_exact_message)
{
    const bad_case *bc = &bad_cases[_i];
    ck_assert_str_eq(load_with(bc->extra, &g_cfg), expect(bc->expect));
}
END_TEST

START_TEST(window_beyond_the_build_limit)
{
    char extra[64], want[128];
    (void)snprintf(extra, sizeof extra, "[estimator]\nwindow = %u\n", RR_IGMSR_MAX_WINDOW + 1u);
    (void)snprintf(want, sizeof want, "19: [estimator] window: %u is out of range for igmsr (1 .. %u)",
                   RR_IGMSR_MAX_WINDOW + 1u, (unsigned)RR_IGMSR_MAX_WINDOW);
    ck_assert_str_eq(load_with(extra, &g_cfg), expect(want));
    (void)snprintf(extra, sizeof extra, "[estimator]\nwindow = %u\n", RR_IGMSR_MAX_WINDOW);
    ck_assert_str_eq(load_with(extra, &g_cfg), "");
    (void)snprintf(extra, sizeof extra, "[estimator]\nkind = msr\nwindow = %u\n",
                   RR_MSR_MAX_WINDOW + 1u);
    (void)snprintf(want, sizeof want, "20: [estimator] window: %u is out of range for msr (1 .. %u)",
                   RR_MSR_MAX_WINDOW + 1u, (unsigned)RR_MSR_MAX_WINDOW);
    ck_assert_str_eq(load_with(extra, &g_cfg), expect(want));
}
END_TEST

START_TEST(duplicate_key_in_degrees_and_radians)
{
    static const char text[] = "[regd]\nmain_radar = 2\n"
                               "[radar.1]\nsite = 0,0,0\nnoise_r = 1\nnoise_az = 0.01\n"
                               "noise_az_deg = 0.5\nnoise_el = 0.01\n"
                               "[radar.2]\nsite = 0,0,0\nnoise_r = 1\nnoise_az = 0.01\nnoise_el = 0.01\n"
                               "[can]\ninput = can0\n";
    ck_assert_int_eq(regd_config_load(&g_cfg, write_file(text), g_err, sizeof g_err), -1);
    ck_assert_str_eq(g_err, expect("7: [radar.1] noise_az_deg: given twice (first on line 6 as "
                                   "noise_az)"));
}
END_TEST

START_TEST(missing_required_keys)
{
    static const char text[] = "[regd]\n"
                               "state_file = x\n"
                               "[radar.1]\n"
                               "site = 0,0,0\n"
                               "noise_az = 0.01\n"
                               "[radar.2]\n"
                               "site = 0,0,0\nnoise_r = 1\nnoise_az = 0.01\nnoise_el = 0.01\n"
                               "[can]\ninput = can0\n";
    ck_assert_int_eq(regd_config_load(&g_cfg, write_file(text), g_err, sizeof g_err), -1);
    ck_assert_str_eq(g_err, expect("1: [regd] main_radar: required key missing|"
                                   "3: [radar.1] noise_r: required key missing|"
                                   "3: [radar.1] noise_el: required key missing (radians, or "
                                   "degrees as *_deg)"));
}
END_TEST

START_TEST(missing_section_has_no_line)
{
    static const char text[] = "[regd]\nmain_radar = 2\n"
                               "[radar.1]\nsite = 0,0,0\nnoise_r = 1\nnoise_az = 0.01\nnoise_el = 0.01\n"
                               "[radar.2]\nsite = 0,0,0\nnoise_r = 1\nnoise_az = 0.01\nnoise_el = 0.01\n";
    ck_assert_int_eq(regd_config_load(&g_cfg, write_file(text), g_err, sizeof g_err), -1);
    (void)snprintf(g_expect, sizeof g_expect, "%s: [can] input: required key missing\n", g_path);
    ck_assert_str_eq(g_err, g_expect);
}
END_TEST

START_TEST(main_radar_not_configured)
{
    static const char text[] = "[regd]\nmain_radar = 5\n"
                               "[radar.1]\nsite = 0,0,0\nnoise_r = 1\nnoise_az = 0.01\nnoise_el = 0.01\n"
                               "[radar.2]\nsite = 0,0,0\nnoise_r = 1\nnoise_az = 0.01\nnoise_el = 0.01\n"
                               "[can]\ninput = can0\n";
    ck_assert_int_eq(regd_config_load(&g_cfg, write_file(text), g_err, sizeof g_err), -1);
    ck_assert_str_eq(g_err, expect("2: [regd] main_radar: radar 5 is not configured (no "
                                   "[radar.5] section)"));
}
END_TEST

START_TEST(one_radar_is_not_enough)
{
    static const char text[] = "[regd]\nmain_radar = 1\n"
                               "[radar.1]\nsite = 0,0,0\nnoise_r = 1\nnoise_az = 0.01\nnoise_el = 0.01\n"
                               "[can]\ninput = can0\n";
    ck_assert_int_eq(regd_config_load(&g_cfg, write_file(text), g_err, sizeof g_err), -1);
    (void)snprintf(g_expect, sizeof g_expect,
                   "%s: at least two [radar.<id>] sections are needed (found 1)\n", g_path);
    ck_assert_str_eq(g_err, g_expect);
}
END_TEST

START_TEST(errors_are_all_reported_in_line_order)
{
    ck_assert_str_eq(load_with("[status]\n"
                               "stale_after_s = 0\n"
                               "[pairing]\n"
                               "gate_chi2 = x\n"
                               "[output]\n"
                               "bogus = 1\n",
                               &g_cfg),
                     expect("19: [status] stale_after_s: 0 is out of range (0.001 .. 86400 s)|"
                            "21: [pairing] gate_chi2: 'x' is not a number|"
                            "23: [output] bogus: unknown key"));
}
END_TEST

START_TEST(line_too_long)
{
    static char text[4096];
    char longval[400];
    memset(longval, 'x', sizeof longval - 1u);
    longval[sizeof longval - 1u] = '\0';
    (void)snprintf(text, sizeof text, "%sname = %s\n", base, longval);
    ck_assert_int_eq(regd_config_load(&g_cfg, write_file(text), g_err, sizeof g_err), -1);
    ck_assert_str_eq(g_err, expect("18: line too long (at most 197 characters)"));
}
END_TEST

/* Write n bytes (NULs included) and load them. */
static const char *load_bytes(const char *text, size_t n)
{
    FILE *fp;
    (void)snprintf(g_path, sizeof g_path, "%s/regd.ini", g_dir);
    fp = fopen(g_path, "wb");
    ck_assert_ptr_nonnull(fp);
    ck_assert_uint_eq(fwrite(text, 1, n, fp), n);
    ck_assert_int_eq(fclose(fp), 0);
    if (regd_config_load(&g_cfg, g_path, g_err, sizeof g_err) == 0) {
        return "";
    }
    return g_err;
}

/* issue 9: "main_radar = 2<NUL>garbage" was read as 2. */
START_TEST(nul_in_a_value_is_an_error)
{
    static char text[4096];
    size_t n = (size_t)snprintf(text, sizeof text, "[regd]\nmain_radar = 2");
    text[n++] = '\0';
    n += (size_t)snprintf(text + n, sizeof text - n, "garbage\n%s", base + 22);
    ck_assert_str_eq(load_bytes(text, n), expect("2: NUL byte in the line (not a text file?)"));
}
END_TEST

/* issue 9: a comment line with a NUL, longer than the reader's buffer, had
 * its tail parsed as a key (here: one that would make radar 1 the main). */
START_TEST(nul_comment_line_cannot_hide_a_key)
{
    static char text[8192];
    size_t n = 0;
    n += (size_t)snprintf(text + n, sizeof text - n, "%s[output]\n", base);
    text[n++] = ';';
    text[n++] = '\0';
    memset(text + n, 'x', 1021u); /* with ";\0": the 1023 bytes fgets read at once */
    n += 1021u;
    n += (size_t)snprintf(text + n, sizeof text - n, "heartbeat = off\n");
    ck_assert_str_eq(load_bytes(text, n), expect("19: NUL byte in the line (not a text file?)"));
    /* the same line without the NUL: too long, never split */
    text[strlen(base) + 9u + 1u] = 'x';
    ck_assert_str_eq(load_bytes(text, n), expect("19: line too long (at most 197 characters)"));
}
END_TEST

/* issue 9: save_period_s = 0.000001 passed and made regd save forever;
 * smaller values rounded to 0 (saving off). 0 is off, tiny is an error. */
START_TEST(save_period_has_a_floor)
{
    static char text[4096];
    (void)snprintf(text, sizeof text, "[regd]\nsave_period_s = 1e-6\n%s", base + 7);
    ck_assert_str_ne(load_bytes(text, strlen(text)), "");
    ck_assert_str_eq(g_err, expect("2: [regd] save_period_s: 1e-6 is out of range (0.01 .. 86400 s; "
                                   "0: only at stop)"));
    (void)snprintf(text, sizeof text, "[regd]\nsave_period_s = 0\n%s", base + 7);
    ck_assert_str_eq(load_bytes(text, strlen(text)), "");
    ck_assert_int_eq((int)g_cfg.save_period_us, 0);
    (void)snprintf(text, sizeof text, "[regd]\nsave_period_s = 0.01\n%s", base + 7);
    ck_assert_str_eq(load_bytes(text, strlen(text)), "");
    ck_assert_int_eq((int)g_cfg.save_period_us, 10000);
}
END_TEST

START_TEST(unreadable_file)
{
    (void)snprintf(g_path, sizeof g_path, "%s/absent.ini", g_dir);
    ck_assert_int_eq(regd_config_load(&g_cfg, g_path, g_err, sizeof g_err), -1);
    (void)snprintf(g_expect, sizeof g_expect, "%s: cannot open: No such file or directory\n", g_path);
    ck_assert_str_eq(g_err, g_expect);
}
END_TEST

/* ---- the core's parameter table drives the keys ------------------------------ */

/* In-domain values of p (each closed end, or just inside an open one) and
 * values just outside; as in tests/core/test_params.c. */
static unsigned table_values(const rr_param *p, double in[2], double out[2], unsigned *n_out)
{
    const int lo = (p->bounds & RR_PARAM_NO_MIN) == 0u, hi = (p->bounds & RR_PARAM_NO_MAX) == 0u;
    *n_out = 0;
    if (p->type == RR_PARAM_BOOL) { /* on / off: nothing in between to refuse */
        in[0] = 0.0;
        in[1] = 1.0;
        return 2;
    }
    if (lo) {
        out[(*n_out)++] = (p->bounds & RR_PARAM_MIN_OPEN) ? p->min
                                                          : p->min - (p->type != RR_PARAM_REAL ? 1.0 : fmax(1.0, fabs(p->min)) * 1e-3);
    }
    if (hi) {
        out[(*n_out)++] = (p->bounds & RR_PARAM_MAX_OPEN) ? p->max
                                                          : p->max + (p->type != RR_PARAM_REAL ? 1.0 : fmax(1.0, fabs(p->max)) * 1e-3);
    }
    if (lo && hi) {
        in[0] = (p->bounds & RR_PARAM_MIN_OPEN) ? p->min + (p->max - p->min) * 1e-3 : p->min;
        in[1] = (p->bounds & RR_PARAM_MAX_OPEN) ? p->max - (p->max - p->min) * 1e-3 : p->max;
    } else if (lo) {
        in[0] = (p->bounds & RR_PARAM_MIN_OPEN) ? p->min + 1.0 : p->min;
        in[1] = p->min + 1e6;
    } else {
        in[0] = 0.0;
        in[1] = hi ? p->max : -1e6;
    }
    return 2;
}

static void format_value(const rr_param *p, double v, char *buf, size_t size)
{
    if (p->type == RR_PARAM_BOOL) {
        (void)snprintf(buf, size, "%s", v != 0.0 ? "on" : "off");
    } else if (p->type == RR_PARAM_REAL) {
        (void)snprintf(buf, size, "%.17g", v);
    } else {
        (void)snprintf(buf, size, "%.0f", v);
    }
}

/* Every estimator parameter of the table, for every kind it applies to, is
 * an [estimator] key taking exactly the table's domain; the value loaded is
 * the value the core's setter gives. */
START_TEST(estimator_keys_are_the_table)
{
    size_t i;
    unsigned k, j, n_out, checked = 0;
    for (i = 0; i < rr_param_count(); ++i) {
        const rr_param *p = rr_param_at(i);
        double in[2], out[2];
        const unsigned n_in = table_values(p, in, out, &n_out);
        for (k = 0; k < RR_EST_KIND_COUNT; ++k) {
            char head[128], extra[256], val[64], key[80];
            const char *adaptive = "";
            if ((p->scope & RR_PARAM_KIND(k)) == 0u) {
                continue;
            }
            if (strncmp(p->name, "bandwidth_", 10) == 0 && (k == RR_EST_IGMSR || k == RR_EST_IGMSRT)) {
                adaptive = "adaptive = off\n";
            }
            (void)snprintf(head, sizeof head, "[estimator]\nkind = %s\n%s",
                           rr_estimator_name((rr_estimator_kind)k), adaptive);
            ck_assert_str_eq(load_with(head, &g_cfg2), "");
            (void)snprintf(key, sizeof key, "[estimator] %s:", p->name);
            for (j = 0; j < n_in + n_out; ++j) {
                const double v = j < n_in ? in[j] : out[j - n_in];
                const char *err;
                format_value(p, v, val, sizeof val);
                (void)snprintf(extra, sizeof extra, "%s%s = %s\n", head, p->name, val);
                err = load_with(extra, &g_cfg);
                if (j >= n_in) {
                    ck_assert_msg(strstr(err, key) != NULL, "%s = %s (%s) accepted: '%s'", p->name,
                                  val, rr_estimator_name((rr_estimator_kind)k), err);
                    continue;
                }
                ck_assert_msg(err[0] == '\0', "%s = %s (%s): %s", p->name, val,
                              rr_estimator_name((rr_estimator_kind)k), err);
                ck_assert_int_eq(rr_estimator_config_set(&g_cfg2.pairing.estimator[1], p->name, v),
                                 RR_OK);
                ck_assert_msg(regd_estimator_config_hash(&g_cfg.pairing.estimator[1]) ==
                                  regd_estimator_config_hash(&g_cfg2.pairing.estimator[1]),
                              "%s = %s (%s) not applied as the core's setter applies it", p->name,
                              val, rr_estimator_name((rr_estimator_kind)k));
                ck_assert_str_eq(load_with(head, &g_cfg2), "");
                ++checked;
            }
        }
    }
    ck_assert_uint_gt(checked, 80u);
}
END_TEST

/* Every engine parameter of the table is a [pairing] key with its domain. */
START_TEST(pairing_keys_are_the_table)
{
    size_t i;
    unsigned j, n_out, rows = 0;
    for (i = 0; i < rr_param_count(); ++i) {
        const rr_param *p = rr_param_at(i);
        double in[2], out[2];
        const unsigned n_in = table_values(p, in, out, &n_out);
        char extra[256], val[64], key[80];
        if ((p->scope & RR_PARAM_PAIRING) == 0u) {
            continue;
        }
        ++rows;
        (void)snprintf(key, sizeof key, "[pairing] %s:", p->name);
        for (j = 0; j < n_in + n_out; ++j) {
            const double v = j < n_in ? in[j] : out[j - n_in];
            const char *err;
            format_value(p, v, val, sizeof val);
            (void)snprintf(extra, sizeof extra, "[pairing]\n%s = %s\n", p->name, val);
            err = load_with(extra, &g_cfg);
            if (j >= n_in) {
                ck_assert_msg(strstr(err, key) != NULL, "%s = %s accepted", p->name, val);
                continue;
            }
            ck_assert_msg(err[0] == '\0', "%s = %s: %s", p->name, val, err);
            ck_assert_str_eq(load_with("", &g_cfg2), "");
            ck_assert_int_eq(rr_pairing_config_set(&g_cfg2.pairing, p->name, v), RR_OK);
            ck_assert_msg(memcmp(&g_cfg.pairing, &g_cfg2.pairing, sizeof g_cfg.pairing) == 0,
                          "%s = %s not applied as the core's setter applies it", p->name, val);
        }
    }
    ck_assert_uint_ge(rows, 13u); /* reacquire_after among them */
}
END_TEST

/* A radar's site and noise take exactly the table's domains. */
START_TEST(radar_keys_are_the_table)
{
    size_t i;
    unsigned j, n_out, rows = 0;
    for (i = 0; i < rr_param_count(); ++i) {
        const rr_param *p = rr_param_at(i);
        double in[2], out[2];
        const unsigned n_in = table_values(p, in, out, &n_out);
        if ((p->scope & RR_PARAM_RADAR) == 0u) {
            continue;
        }
        ++rows;
        for (j = 0; j < n_in + n_out; ++j) {
            const double v = j < n_in ? in[j] : out[j - n_in];
            char extra[512], val[64], key[80];
            const int is_site = strcmp(p->name, "site") == 0;
            const char *err;
            format_value(p, v, val, sizeof val);
            (void)snprintf(extra, sizeof extra,
                           "[radar.3]\nsite = %s, 0, 0\nnoise_r = %s\nnoise_az = %s\nnoise_el = %s\n",
                           is_site ? val : "7", strcmp(p->name, "noise_r") == 0 ? val : "10",
                           strcmp(p->name, "noise_az") == 0 ? val : "0.01",
                           strcmp(p->name, "noise_el") == 0 ? val : "0.01");
            err = load_with(extra, &g_cfg);
            (void)snprintf(key, sizeof key, "[radar.3] %s:", p->name);
            if (j >= n_in) {
                ck_assert_msg(strstr(err, key) != NULL, "%s = %s accepted: '%s'", p->name, val, err);
            } else {
                ck_assert_msg(err[0] == '\0', "%s = %s: %s", p->name, val, err);
            }
        }
    }
    ck_assert_uint_eq(rows, 4u);
}
END_TEST

/* --help lists every parameter of the table with its domain. */
START_TEST(help_lists_the_table)
{
    char *text = NULL;
    size_t len = 0, i;
    FILE *fp = open_memstream(&text, &len);
    ck_assert_ptr_nonnull(fp);
    regd_print_help_config(fp);
    ck_assert_int_eq(fclose(fp), 0);
    for (i = 0; i < rr_param_count(); ++i) {
        const rr_param *p = rr_param_at(i);
        char domain[160], line[256];
        (void)snprintf(line, sizeof line, "    %-18s %s\n", p->name, p->doc);
        ck_assert_msg(strstr(text, line) != NULL, "--help misses %s", p->name);
        ck_assert_msg(strstr(text, regd_param_domain(p, 0, domain, sizeof domain)) != NULL,
                      "--help misses the domain of %s", p->name);
    }
    ck_assert_ptr_nonnull(strstr(text, "reacquire_after"));
    free(text);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("regd_config");
    TCase *tc = tcase_create("config");
    tcase_add_checked_fixture(tc, setup, teardown);
    tcase_add_test(tc, minimal_file_gives_the_documented_defaults);
    tcase_add_test(tc, shipped_example_loads_and_shows_the_defaults);
    tcase_add_test(tc, every_key_is_applied);
    tcase_add_test(tc, platform_keys_switch_the_extended_model);
    tcase_add_test(tc, platform_model_changes_the_registration_hash);
    tcase_add_test(tc, order_indentation_comments_and_colons);
    tcase_add_test(tc, degrees_and_radians_agree);
    tcase_add_test(tc, hashes_follow_the_registration_configuration);
    tcase_add_test(tc, estimator_keys_are_the_table);
    tcase_add_test(tc, pairing_keys_are_the_table);
    tcase_add_test(tc, radar_keys_are_the_table);
    tcase_add_test(tc, help_lists_the_table);
    tcase_add_loop_test(tc, bad_file_gives_the_exact_message, 0,
                        (int)(sizeof bad_cases / sizeof bad_cases[0]));
    tcase_add_test(tc, window_beyond_the_build_limit);
    tcase_add_test(tc, duplicate_key_in_degrees_and_radians);
    tcase_add_test(tc, missing_required_keys);
    tcase_add_test(tc, missing_section_has_no_line);
    tcase_add_test(tc, main_radar_not_configured);
    tcase_add_test(tc, one_radar_is_not_enough);
    tcase_add_test(tc, errors_are_all_reported_in_line_order);
    tcase_add_test(tc, line_too_long);
    tcase_add_test(tc, nul_in_a_value_is_an_error);
    tcase_add_test(tc, nul_comment_line_cannot_hide_a_key);
    tcase_add_test(tc, save_period_has_a_floor);
    tcase_add_test(tc, unreadable_file);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    SRunner *sr = srunner_create(suite());
    int failed;
    srunner_run_all(sr, CK_NORMAL);
    failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
