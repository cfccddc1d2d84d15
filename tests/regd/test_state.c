/*
 * regd state file: a saved state restores bit-identically; every kind of
 * bad file is rejected with its own message and leaves the estimators cold;
 * a changed configuration starts exactly the changed estimators cold.
 */
#define _DEFAULT_SOURCE 1

#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "config.h"
#include "persist.h"
#include "pipeline.h"
#include "state.h"

static char g_dir[256];
static char g_ini[512];
static char g_state[512];
static char g_err[REGD_ERR_SIZE];
static char g_why[4096];
static regd_config g_cfg_a, g_cfg_b;
static regd_daemon g_d;
static rr_estimator g_saved[REGD_MAX_EST];
static uint8_t g_file[4u << 20];
static regd_state_record g_rec_buf[REGD_STATE_MAX_RECORDS];

/* Radars 1 and 2 (main 2); primary IGMSR, comparisons MSR and KF. */
static const char cfg_text[] = "[regd]\nmain_radar = 2\n"
                               "[radar.1]\nsite = 0, 0, 0\nnoise_r = 100\nnoise_az_deg = 0.3\n"
                               "noise_el_deg = 0.3\n"
                               "[radar.2]\nsite = 100, 50, 10\nnoise_r = 100\nnoise_az_deg = 0.3\n"
                               "noise_el_deg = 0.3\n"
                               "[can]\ninput = vcan0\n"
                               "[estimator]\ncompare = msr, kf\n";

static void load_cfg(regd_config *cfg, const char *extra)
{
    FILE *fp = fopen(g_ini, "w");
    ck_assert_ptr_nonnull(fp);
    (void)fputs(cfg_text, fp);
    (void)fputs(extra, fp);
    ck_assert_int_eq(fclose(fp), 0);
    ck_assert_int_eq(regd_config_load(cfg, g_ini, g_err, sizeof g_err), 0);
}

static void init_daemon(const regd_config *cfg)
{
    const regd_sink none = {NULL, NULL};
    ck_assert_int_eq(regd_daemon_init(&g_d, cfg, g_state, none, NULL), 0);
}

/* A state of `kind` for radar 1 holding n samples near (300 m, 1 deg, 0.5 deg). */
static void make_state(const regd_config *cfg, rr_estimator_kind kind, unsigned n, rr_estimator *e)
{
    unsigned i;
    const rr_estimator_config *ec = regd_config_estimator(cfg, 1, kind);
    ck_assert_ptr_nonnull(ec);
    ck_assert_int_eq(rr_estimator_init(e, ec), RR_OK);
    for (i = 0; i < n; ++i) {
        rr_sph s;
        const double u = (double)((i * 7919u) % 101u) / 100.0 - 0.5;
        s.r = (rr_real)(300.0 + 150.0 * u);
        s.az = (rr_real)(0.0175 + 0.004 * u);
        s.el = (rr_real)(0.0087 - 0.003 * u);
        ck_assert_int_eq(rr_estimator_push(e, &s, (rr_time_us)(1000000000ll + 2000000ll * i)), RR_OK);
    }
}

/* A daemon with configuration a, radar 1's three estimators filled, saved. */
static size_t save_reference(void)
{
    unsigned s;
    struct stat st;
    char tmp[600];
    init_daemon(&g_cfg_a);
    for (s = 0; s < 3u; ++s) {
        make_state(&g_cfg_a, g_d.core->bank.meta[1][s].kind, 40u + 10u * s, &g_saved[s]);
        ck_assert_int_eq(regd_daemon_set_estimator(&g_d, 1, s, &g_saved[s]), 0);
    }
    ck_assert_int_eq(regd_persist_save(&g_d, g_state), 0);
    (void)snprintf(tmp, sizeof tmp, "%s.tmp", g_state);
    ck_assert_int_ne(access(tmp, F_OK), 0); /* renamed, nothing left over */
    ck_assert_int_eq(stat(g_state, &st), 0);
    return (size_t)st.st_size;
}

static size_t read_file(void)
{
    FILE *fp = fopen(g_state, "rb");
    size_t n;
    ck_assert_ptr_nonnull(fp);
    n = fread(g_file, 1, sizeof g_file, fp);
    (void)fclose(fp);
    return n;
}

static void write_file(size_t n)
{
    FILE *fp = fopen(g_state, "wb");
    ck_assert_ptr_nonnull(fp);
    ck_assert_uint_eq(fwrite(g_file, 1, n, fp), n);
    ck_assert_int_eq(fclose(fp), 0);
}

static void put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static void fix_crc(size_t n)
{
    put_u32(g_file + n - 4u, regd_crc32(g_file, n - 4u));
}

static unsigned count_of(uint8_t radar, unsigned slot)
{
    rr_estimate e;
    const rr_estimator *est = regd_daemon_estimator(&g_d, radar, slot);
    ck_assert_ptr_nonnull(est);
    memset(&e, 0, sizeof e);
    (void)rr_estimator_get(est, &e);
    return e.count;
}

/* Load into a fresh daemon with configuration a: rejected, all cold. */
static void expect_rejected(const char *fragment)
{
    unsigned n = 99u, s;
    init_daemon(&g_cfg_a);
    ck_assert_int_eq(regd_persist_load(&g_d, g_state, g_why, sizeof g_why, &n), REGD_STATE_REJECTED);
    ck_assert_uint_eq(n, 0u);
    ck_assert_msg(strstr(g_why, fragment) != NULL, "message '%s' lacks '%s'", g_why, fragment);
    ck_assert_msg(strstr(g_why, ": cold start") != NULL, "message '%s' lacks the cold start", g_why);
    for (s = 0; s < 3u; ++s) {
        ck_assert_uint_eq(count_of(1, s), 0u);
    }
}

static void setup(void)
{
    (void)snprintf(g_dir, sizeof g_dir, "/tmp/regd-test-state-XXXXXX");
    ck_assert_ptr_nonnull(mkdtemp(g_dir));
    (void)snprintf(g_ini, sizeof g_ini, "%s/regd.ini", g_dir);
    (void)snprintf(g_state, sizeof g_state, "%s/state.bin", g_dir);
    load_cfg(&g_cfg_a, "");
}

static void teardown(void)
{
    char tmp[600];
    (void)unlink(g_ini);
    (void)unlink(g_state);
    (void)snprintf(tmp, sizeof tmp, "%s.tmp", g_state);
    (void)unlink(tmp);
    (void)rmdir(g_dir);
}

START_TEST(round_trip_is_bit_identical)
{
    unsigned n = 0, s;
    const size_t size = save_reference();
    ck_assert_uint_eq(size, REGD_STATE_HEADER_SIZE +
                                3u * (REGD_STATE_RECORD_HEADER + sizeof(rr_estimator)) + 4u);
    init_daemon(&g_cfg_a);
    ck_assert_uint_eq(count_of(1, 0), 0u);
    ck_assert_int_eq(regd_persist_load(&g_d, g_state, g_why, sizeof g_why, &n), REGD_STATE_RESTORED);
    ck_assert_uint_eq(n, 3u);
    for (s = 0; s < 3u; ++s) {
        const rr_estimator *est = regd_daemon_estimator(&g_d, 1, s);
        rr_estimate a, b;
        ck_assert_int_eq(memcmp(est, &g_saved[s], sizeof *est), 0);
        ck_assert_int_eq(rr_estimator_get(est, &a), RR_OK);
        ck_assert_int_eq(rr_estimator_get(&g_saved[s], &b), RR_OK);
        ck_assert(a.value.r == b.value.r && a.value.az == b.value.az && a.count == b.count);
    }
    ck_assert_ptr_nonnull(strstr(g_why, "radar 1 igmsr: warm start (40 samples)"));
    ck_assert_ptr_nonnull(strstr(g_why, "radar 1 msr: warm start (50 samples)"));
    ck_assert_ptr_nonnull(strstr(g_why, "radar 1 kf: warm start (60 samples)"));
    ck_assert_ptr_nonnull(strstr(g_why, "restored 3 of 3 estimators"));
}
END_TEST

START_TEST(absent_file_is_a_cold_start)
{
    unsigned n = 99u;
    init_daemon(&g_cfg_a);
    ck_assert_int_eq(regd_persist_load(&g_d, g_state, g_why, sizeof g_why, &n), REGD_STATE_ABSENT);
    ck_assert_uint_eq(n, 0u);
    (void)snprintf(g_err, sizeof g_err, "no state file %s: cold start", g_state);
    ck_assert_str_eq(g_why, g_err);
}
END_TEST

START_TEST(truncated_file_is_rejected)
{
    const size_t size = save_reference();
    const size_t cuts[] = {0u, 10u, 63u, 68u, 64u + 16u + 100u, size / 2u, size - 1u};
    unsigned i;
    for (i = 0; i < sizeof cuts / sizeof cuts[0]; ++i) {
        (void)read_file();
        write_file(cuts[i]);
        expect_rejected("truncated");
        (void)save_reference();
    }
    /* One byte too many is as wrong. */
    (void)read_file();
    g_file[size] = 0u;
    write_file(size + 1u);
    expect_rejected("truncated or corrupted");
}
END_TEST

START_TEST(corrupted_byte_fails_the_crc)
{
    const size_t size = save_reference();
    const size_t where[] = {REGD_STATE_HEADER_SIZE + 20u, size / 2u, size - 5u, size - 1u, 60u};
    unsigned i;
    for (i = 0; i < sizeof where / sizeof where[0]; ++i) {
        (void)read_file();
        g_file[where[i]] ^= 0x10u;
        write_file(size);
        expect_rejected("CRC mismatch");
        ck_assert_ptr_nonnull(strstr(g_why, "corrupted"));
    }
}
END_TEST

START_TEST(other_format_version_is_rejected)
{
    const size_t size = save_reference();
    (void)read_file();
    put_u32(g_file + 8, 3u);
    fix_crc(size);
    write_file(size);
    expect_rejected("format version 3, this regd reads versions 1 to 2");
    put_u32(g_file + 8, 0u);
    fix_crc(size);
    write_file(size);
    expect_rejected("format version 0, this regd reads versions 1 to 2");
}
END_TEST

/* Version 1 (before the platform records) is still read: the same records
 * with the version field 1 and no platform records restore warm; a version 1
 * header claiming platform records is corrupted. */
START_TEST(version_1_file_is_still_read)
{
    const size_t size = save_reference();
    unsigned n = 0u;
    (void)read_file();
    ck_assert_uint_eq(g_file[8], 2u);
    put_u32(g_file + 8, 1u);
    fix_crc(size);
    write_file(size);
    init_daemon(&g_cfg_a);
    ck_assert_int_eq(regd_persist_load(&g_d, g_state, g_why, sizeof g_why, &n), REGD_STATE_RESTORED);
    ck_assert_uint_eq(n, 3u);
    put_u32(g_file + 44, 1u);
    fix_crc(size);
    write_file(size);
    expect_rejected("corrupted header");
}
END_TEST

START_TEST(bad_magic_is_rejected)
{
    const size_t size = save_reference();
    (void)read_file();
    g_file[0] = 'X';
    write_file(size);
    expect_rejected("not a regd state file (bad magic)");
}
END_TEST

/* A file from a build whose rr_estimator has another size (other limits):
 * consistent in itself, so it is the ABI check that refuses it. */
START_TEST(other_abi_size_is_rejected)
{
    const size_t size = save_reference();
    const size_t rec = REGD_STATE_RECORD_HEADER + sizeof(rr_estimator);
    const size_t small = rec - 8u;
    size_t i, out;
    static uint8_t copy[4u << 20];
    char want[128];
    (void)read_file();
    memcpy(copy, g_file, size);
    out = REGD_STATE_HEADER_SIZE;
    for (i = 0; i < 3u; ++i) {
        memcpy(g_file + out, copy + REGD_STATE_HEADER_SIZE + i * rec, small);
        out += small;
    }
    out += 4u;
    put_u32(g_file + 32, (uint32_t)(sizeof(rr_estimator) - 8u));
    fix_crc(out);
    write_file(out);
    (void)snprintf(want, sizeof want, "rr_estimator is %u bytes in the file, %u in this build (ABI changed)",
                   (unsigned)(sizeof(rr_estimator) - 8u), (unsigned)sizeof(rr_estimator));
    expect_rejected(want);
}
END_TEST

/* The reference file with its radreg version field set to the n bytes of
 * `field`: rejected, the message quoting it as `shown`, on one line. */
static void expect_version_rejected(size_t size, const char *field, size_t n, const char *shown)
{
    char want[128];
    (void)read_file();
    memset(g_file + 16, 0, 16);
    memcpy(g_file + 16, field, n);
    fix_crc(size);
    write_file(size);
    (void)snprintf(want, sizeof want, "written by radreg %s, this is radreg %s", shown,
                   rr_version());
    expect_rejected(want);
    ck_assert_ptr_null(strchr(g_why, '\n'));
}

START_TEST(other_library_version_or_precision_is_rejected)
{
    const size_t size = save_reference();
    expect_version_rejected(size, "9.9.9", 5, "9.9.9");
    /* the version field is the file's: a newline or escape in it is not
     * copied into the one-line message (found by fuzz_regd_state) */
    expect_version_rejected(size, "0.1\n\033[2J", 8, "0.1??[2J");

    (void)save_reference();
    (void)read_file();
    put_u32(g_file + 36, rr_real_is_float() ? 0u : 1u);
    fix_crc(size);
    write_file(size);
    expect_rejected(rr_real_is_float() ? "written with rr_real double, this build has float"
                                       : "written with rr_real float, this build has double");
}
END_TEST

/* A CRC-valid file whose state is not sound (NaN estimate): rr_estimator_check. */
START_TEST(unsound_state_is_rejected)
{
    const size_t size = save_reference();
    rr_estimator st;
    uint8_t *rec = g_file + REGD_STATE_HEADER_SIZE; /* record 0: radar 1 igmsr */
    (void)read_file();
    memcpy(&st, rec + REGD_STATE_RECORD_HEADER, sizeof st);
    ck_assert_int_eq(st.kind, RR_EST_IGMSR);
    st.u.igmsr.core.x.r = (rr_real)NAN;
    memcpy(rec + REGD_STATE_RECORD_HEADER, &st, sizeof st);
    fix_crc(size);
    write_file(size);
    expect_rejected("record 0 (radar 1 igmsr): fails rr_estimator_check");

    (void)save_reference();
    (void)read_file();
    rec[1] = (uint8_t)RR_EST_LS; /* header kind differs from the state's */
    fix_crc(size);
    write_file(size);
    expect_rejected("record 0: bad radar 1 or kind 2");
}
END_TEST

START_TEST(changed_configuration_starts_those_estimators_cold)
{
    unsigned n = 0;
    (void)save_reference();
    /* Primary window and KF process noise changed; MSR unchanged. */
    load_cfg(&g_cfg_b, "window = 64\n[estimator.kf]\nq_r = 5\n");
    init_daemon(&g_cfg_b);
    ck_assert_int_eq(regd_persist_load(&g_d, g_state, g_why, sizeof g_why, &n), REGD_STATE_RESTORED);
    ck_assert_uint_eq(n, 1u);
    ck_assert_ptr_nonnull(strstr(g_why, "radar 1 igmsr: configuration changed since the state was "
                                        "saved: cold start"));
    ck_assert_ptr_nonnull(strstr(g_why, "radar 1 msr: warm start (50 samples)"));
    ck_assert_ptr_nonnull(strstr(g_why, "radar 1 kf: configuration changed"));
    ck_assert_ptr_nonnull(strstr(g_why, "restored 1 of 3 estimators"));
    ck_assert_uint_eq(count_of(1, 0), 0u);
    ck_assert_uint_eq(count_of(1, 1), 50u);
    ck_assert_uint_eq(count_of(1, 2), 0u);
    ck_assert_uint_eq(regd_daemon_estimator(&g_d, 1, 0)->u.igmsr.cfg.window, 64u);
}
END_TEST

START_TEST(moved_site_or_main_radar_is_a_changed_configuration)
{
    unsigned n = 0;
    FILE *fp;
    (void)save_reference();
    /* The same estimators, radar 1 surveyed 5 m further east. */
    fp = fopen(g_ini, "w");
    ck_assert_ptr_nonnull(fp);
    (void)fputs("[regd]\nmain_radar = 2\n"
                "[radar.1]\nsite = 5, 0, 0\nnoise_r = 100\nnoise_az_deg = 0.3\nnoise_el_deg = 0.3\n"
                "[radar.2]\nsite = 100, 50, 10\nnoise_r = 100\nnoise_az_deg = 0.3\nnoise_el_deg = 0.3\n"
                "[can]\ninput = vcan0\n[estimator]\ncompare = msr, kf\n",
                fp);
    ck_assert_int_eq(fclose(fp), 0);
    ck_assert_int_eq(regd_config_load(&g_cfg_b, g_ini, g_err, sizeof g_err), 0);
    init_daemon(&g_cfg_b);
    ck_assert_int_eq(regd_persist_load(&g_d, g_state, g_why, sizeof g_why, &n), REGD_STATE_RESTORED);
    ck_assert_uint_eq(n, 0u);
    ck_assert_ptr_nonnull(strstr(g_why, "restored 0 of 3 estimators"));
}
END_TEST

START_TEST(new_radar_is_not_in_the_file)
{
    unsigned n = 0;
    (void)save_reference();
    load_cfg(&g_cfg_b, "[radar.3]\nsite = 1, 1, 1\nnoise_r = 100\nnoise_az_deg = 0.3\n"
                       "noise_el_deg = 0.3\n");
    init_daemon(&g_cfg_b);
    ck_assert_int_eq(regd_persist_load(&g_d, g_state, g_why, sizeof g_why, &n), REGD_STATE_RESTORED);
    ck_assert_uint_eq(n, 3u);
    ck_assert_ptr_nonnull(strstr(g_why, "radar 3 igmsr: not in the state file: cold start"));
    ck_assert_ptr_nonnull(strstr(g_why, "restored 3 of 6 estimators"));
}
END_TEST

/* A writer killed half-way leaves <path>.tmp, never a half <path>: the next
 * start reads <path> only, and the next save replaces the leftover. */
START_TEST(leftover_temporary_file_is_harmless)
{
    char tmp[600];
    FILE *fp;
    unsigned n = 0;
    (void)save_reference();
    (void)snprintf(tmp, sizeof tmp, "%s.tmp", g_state);
    fp = fopen(tmp, "wb");
    ck_assert_ptr_nonnull(fp);
    (void)fputs("RRREGDST half a file", fp);
    ck_assert_int_eq(fclose(fp), 0);
    init_daemon(&g_cfg_a);
    ck_assert_int_eq(regd_persist_load(&g_d, g_state, g_why, sizeof g_why, &n), REGD_STATE_RESTORED);
    ck_assert_uint_eq(n, 3u);
    ck_assert_int_eq(regd_persist_save(&g_d, g_state), 0);
    ck_assert_int_ne(access(tmp, F_OK), 0);
}
END_TEST

START_TEST(failed_save_keeps_the_old_file)
{
    char bad[600];
    const size_t size = save_reference();
    (void)snprintf(bad, sizeof bad, "%s/no/such/dir/state.bin", g_dir);
    ck_assert_int_eq(regd_persist_save(&g_d, bad), -1);
    ck_assert_uint_eq(read_file(), size);
}
END_TEST

/* A link planted at <path>.tmp is never followed: the save fails, its
 * target and the link stay as they were, the old state file too. */
START_TEST(planted_symlink_at_the_temporary_file_is_not_followed)
{
    char tmp[600], victim[600];
    FILE *fp;
    struct stat st;
    const size_t size = save_reference();
    (void)snprintf(tmp, sizeof tmp, "%s.tmp", g_state);
    (void)snprintf(victim, sizeof victim, "%s/victim", g_dir);
    fp = fopen(victim, "w");
    ck_assert_ptr_nonnull(fp);
    (void)fputs("keep", fp);
    ck_assert_int_eq(fclose(fp), 0);
    ck_assert_int_eq(symlink(victim, tmp), 0);
    ck_assert_int_eq(regd_persist_save(&g_d, g_state), -1);
    ck_assert_int_eq(lstat(tmp, &st), 0);
    ck_assert(S_ISLNK(st.st_mode));
    ck_assert_int_eq(stat(victim, &st), 0);
    ck_assert_int_eq((int)st.st_size, 4);
    ck_assert_uint_eq(read_file(), size);
    (void)unlink(tmp);
    (void)unlink(victim);
}
END_TEST

/* A FIFO (or device node) at the state path is never replaced, never
 * blocks the load, and is not a cold start: the caller must not start. */
START_TEST(fifo_at_the_state_path_is_unusable_and_kept)
{
    struct stat st;
    unsigned n = 99u;
    ck_assert_int_eq(mkfifo(g_state, 0600), 0);
    init_daemon(&g_cfg_a);
    ck_assert_int_eq(regd_state_probe(g_state, g_why, sizeof g_why), -1);
    ck_assert_ptr_nonnull(strstr(g_why, "is a FIFO, not a regular file"));
    ck_assert_int_eq(regd_persist_load(&g_d, g_state, g_why, sizeof g_why, &n), REGD_STATE_UNUSABLE);
    ck_assert_uint_eq(n, 0u);
    ck_assert_int_eq(regd_persist_save(&g_d, g_state), -1);
    ck_assert_int_eq(lstat(g_state, &st), 0);
    ck_assert(S_ISFIFO(st.st_mode));
}
END_TEST

START_TEST(second_lock_on_one_state_file_is_refused)
{
    char lock[600];
    int a, b;
    a = regd_state_lock(g_state, g_why, sizeof g_why);
    ck_assert_int_ge(a, 0);
    b = regd_state_lock(g_state, g_why, sizeof g_why);
    ck_assert_int_eq(b, -2);
    ck_assert_ptr_nonnull(strstr(g_why, "in use by another regd"));
    ck_assert_int_eq(close(a), 0);
    b = regd_state_lock(g_state, g_why, sizeof g_why);
    ck_assert_int_ge(b, 0);
    ck_assert_int_eq(close(b), 0);
    (void)snprintf(lock, sizeof lock, "%s.lock", g_state);
    (void)unlink(lock);
}
END_TEST

/* fuzz_regd_state found it: a window sample time of INT64_MIN (a file
 * written by someone, CRC and all) passed rr_estimator_check, and the next
 * push overflowed (now - t) in the mean-shift kernel. The core's check now
 * bounds every stored time (rr_time_ok): the file is rejected, cold start. */
START_TEST(window_time_beyond_the_time_limit_is_rejected)
{
    regd_state_record rec;
    unsigned n = 99u;
    memset(&rec, 0, sizeof rec);
    make_state(&g_cfg_a, RR_EST_IGMSR, 20u, &rec.est);
    ck_assert_int_eq(rr_estimator_check(&rec.est), RR_OK);
    rec.radar = 1u;
    rec.kind = (uint8_t)RR_EST_IGMSR;
    rec.est.u.igmsr.t[0] = INT64_MIN;
    ck_assert_int_eq(rr_estimator_check(&rec.est), RR_E_STATE);
    ck_assert_int_eq(regd_state_write(g_state, &rec, 1u), 0);
    ck_assert_int_eq(regd_state_read(g_state, g_rec_buf, &n, g_why, sizeof g_why), REGD_STATE_REJECTED);
    ck_assert_uint_eq(n, 0u);
    ck_assert_ptr_nonnull(strstr(g_why, "fails rr_estimator_check"));
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("regd_state");
    TCase *tc = tcase_create("state");
    tcase_add_checked_fixture(tc, setup, teardown);
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, round_trip_is_bit_identical);
    tcase_add_test(tc, absent_file_is_a_cold_start);
    tcase_add_test(tc, truncated_file_is_rejected);
    tcase_add_test(tc, corrupted_byte_fails_the_crc);
    tcase_add_test(tc, other_format_version_is_rejected);
    tcase_add_test(tc, version_1_file_is_still_read);
    tcase_add_test(tc, bad_magic_is_rejected);
    tcase_add_test(tc, other_abi_size_is_rejected);
    tcase_add_test(tc, other_library_version_or_precision_is_rejected);
    tcase_add_test(tc, unsound_state_is_rejected);
    tcase_add_test(tc, changed_configuration_starts_those_estimators_cold);
    tcase_add_test(tc, moved_site_or_main_radar_is_a_changed_configuration);
    tcase_add_test(tc, new_radar_is_not_in_the_file);
    tcase_add_test(tc, leftover_temporary_file_is_harmless);
    tcase_add_test(tc, failed_save_keeps_the_old_file);
    tcase_add_test(tc, planted_symlink_at_the_temporary_file_is_not_followed);
    tcase_add_test(tc, fifo_at_the_state_path_is_unusable_and_kept);
    tcase_add_test(tc, second_lock_on_one_state_file_is_refused);
    tcase_add_test(tc, window_time_beyond_the_time_limit_is_rejected);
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
