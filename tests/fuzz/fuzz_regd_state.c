/*
 * libFuzzer target: regd's state-file loader (state.c) as someone who can
 * write the file sees it: the input is the file image with its CRC-32
 * trailer recomputed, so that the checks behind the CRC (header, sizes,
 * build identity, every record's radar, kind and rr_estimator_check) are
 * what stands between the file and the estimators.
 *
 * Properties checked (abort on violation; ASan and UBSan watch the rest):
 *  - regd_state_read returns RESTORED or REJECTED (never ABSENT: the file
 *    exists) with a one-line reason ending in ": cold start" when rejected;
 *  - a restored file has at most REGD_STATE_MAX_RECORDS records, each with
 *    radar < RR_MAX_RADARS, its kind, and passing rr_estimator_check;
 *  - a restored estimator can be read and take a sample without a
 *    sanitizer report (whether a hostile but check-passing state gives a
 *    finite estimate is the core's rr_estimator_check's concern, not
 *    asserted here).
 */
#define _DEFAULT_SOURCE 1

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "log.h"
#include "state.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

#define CHECK(c)     \
    do {             \
        if (!(c)) {  \
            abort(); \
        }            \
    } while (0)

#define MAX_IMAGE (8u << 20)

static char g_path[64];
static char g_why[1024];
static uint8_t g_image[MAX_IMAGE];
static regd_state_record g_rec[REGD_STATE_MAX_RECORDS];

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    int fd;
    (void)argc;
    (void)argv;
    (void)snprintf(g_path, sizeof g_path, "/tmp/fuzz_regd_state-XXXXXX");
    fd = mkstemp(g_path);
    CHECK(fd >= 0);
    (void)close(fd);
    regd_log_open(0, REGD_LOG_ERROR);
    regd_log_set_level(REGD_LOG_ERROR);
    return 0;
}

static void put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    FILE *fp;
    unsigned n = 0, i;
    regd_state_result res;
    if (size > MAX_IMAGE) {
        return 0;
    }
    memcpy(g_image, data, size);
    if (size >= 4u) {
        put_u32(g_image + size - 4u, regd_crc32(g_image, size - 4u));
    }
    fp = fopen(g_path, "wb");
    CHECK(fp != NULL);
    CHECK(fwrite(g_image, 1, size, fp) == size);
    CHECK(fclose(fp) == 0);
    res = regd_state_read(g_path, g_rec, &n, g_why, sizeof g_why);
    CHECK(res == REGD_STATE_RESTORED || res == REGD_STATE_REJECTED);
    if (res == REGD_STATE_REJECTED) {
        const size_t len = strlen(g_why);
        CHECK(n == 0u && strchr(g_why, '\n') == NULL);
        CHECK(len >= 12u && strcmp(g_why + len - 12u, ": cold start") == 0);
        return 0;
    }
    CHECK(n <= REGD_STATE_MAX_RECORDS);
    for (i = 0; i < n; ++i) {
        rr_estimator *e = &g_rec[i].est;
        rr_estimate est;
        rr_sph s;
        int rc;
        CHECK(g_rec[i].radar < RR_MAX_RADARS && g_rec[i].kind < RR_EST_KIND_COUNT);
        CHECK(e->kind == (rr_estimator_kind)g_rec[i].kind);
        CHECK(rr_estimator_check(e) == RR_OK);
        memset(&est, 0, sizeof est);
        rc = rr_estimator_get(e, &est);
        (void)rc;
        s.r = (rr_real)10;
        s.az = (rr_real)0.001;
        s.el = (rr_real)0.001;
        if (est.t < INT64_MAX - 1000000) {
            (void)rr_estimator_push(e, &s, est.t + 1000000);
        }
        (void)rr_estimator_get(e, &est);
    }
    return 0;
}
