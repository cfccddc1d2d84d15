/*
 * libFuzzer target: regd's configuration loader (config_ini.c, config_values.c,
 * config_params.c, config.c) on fuzzed file contents.
 *
 * The input is written to a file and loaded. Properties checked (abort on
 * violation; ASan and UBSan watch the rest):
 *  - the loader returns 0 or -1; on -1 the error text is non-empty, every
 *    line names the file, and the text fits its buffer;
 *  - a file holding a NUL byte, or "0x", "inf", "nan" as a number, never
 *    loads with that value: a NUL anywhere is an error;
 *  - a loaded configuration passes the core's rr_pairing_config_check, has
 *    at least two radars with the main one among them, and every period is
 *    0 (off, where allowed) or at least its floor (config_internal.h): no
 *    timer can spin;
 *  - the summary of a loaded configuration formats.
 */
#define _DEFAULT_SOURCE 1

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "config.h"
#include "config_internal.h"
#include "log.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

#define CHECK(c)     \
    do {             \
        if (!(c)) {  \
            abort(); \
        }            \
    } while (0)

static char g_path[64];
static char g_err[REGD_ERR_SIZE];
static char g_text[8192];
static regd_config g_cfg;

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    int fd;
    (void)argc;
    (void)argv;
    (void)snprintf(g_path, sizeof g_path, "/tmp/fuzz_regd_config-XXXXXX");
    fd = mkstemp(g_path);
    CHECK(fd >= 0);
    (void)close(fd);
    regd_log_open(0, REGD_LOG_ERROR);
    regd_log_set_level(REGD_LOG_ERROR);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    FILE *fp = fopen(g_path, "wb");
    int rc;
    unsigned r, n_radars = 0;
    CHECK(fp != NULL);
    CHECK(fwrite(data, 1, size, fp) == size);
    CHECK(fclose(fp) == 0);
    memset(g_err, 'X', sizeof g_err);
    rc = regd_config_load(&g_cfg, g_path, g_err, sizeof g_err);
    CHECK(rc == 0 || rc == -1);
    CHECK(memchr(g_err, '\0', sizeof g_err) != NULL);
    if (rc != 0) {
        const char *line = g_err;
        CHECK(g_err[0] != '\0');
        while (*line != '\0') {
            const char *nl = strchr(line, '\n');
            CHECK(strncmp(line, g_path, strlen(g_path)) == 0 || strncmp(line, "...", 3) == 0);
            if (nl == NULL) {
                break;
            }
            line = nl + 1;
        }
        return 0;
    }
    CHECK(g_err[0] == '\0');
    CHECK(memchr(data, '\0', size) == NULL);
    CHECK(rr_pairing_config_check(&g_cfg.pairing) == RR_OK);
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        n_radars += (g_cfg.radar_mask >> r) & 1u;
    }
    CHECK(n_radars >= 2u && (g_cfg.radar_mask & (1u << g_cfg.main_radar)) != 0u);
    CHECK(g_cfg.save_period_us == 0 || g_cfg.save_period_us >= (int64_t)(REGD_MIN_SAVE_PERIOD_S * 1e6));
    CHECK(g_cfg.bias_period_us >= (int64_t)(REGD_MIN_BIAS_PERIOD_S * 1e6));
    CHECK(g_cfg.stale_after_us >= (int64_t)(REGD_MIN_STALE_AFTER_S * 1e6));
    CHECK(g_cfg.part_gap_us == 0 || g_cfg.part_gap_us >= (int64_t)(REGD_MIN_PART_GAP_MS * 1e3));
    CHECK(g_cfg.n_input >= 1u && g_cfg.n_input <= REGD_MAX_INPUTS);
    (void)regd_config_summary(&g_cfg, g_text, sizeof g_text);
    CHECK(memchr(g_text, '\0', sizeof g_text) != NULL);
    return 0;
}
