/* regd state file (state.h). */
#define _DEFAULT_SOURCE 1

#include "state.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "log.h"
#include "pipeline.h"

static const char g_magic[8] = {'R', 'R', 'R', 'E', 'G', 'D', 'S', 'T'};

#define RECORD_SIZE (REGD_STATE_RECORD_HEADER + sizeof(rr_estimator))
#define MAX_RECORDS (RR_MAX_RADARS * REGD_MAX_EST)
#define MAX_FILE (REGD_STATE_HEADER_SIZE + MAX_RECORDS * RECORD_SIZE + 4u)

/* One buffer for saving and loading (about 2.8 MB). */
static uint8_t g_buf[MAX_FILE + 1u];

/* ---- CRC-32 ---------------------------------------------------------------- */

static uint32_t g_crc_table[256];
static int g_crc_ready;

uint32_t regd_crc32(const void *data, size_t n)
{
    const uint8_t *p = (const uint8_t *)data;
    uint32_t c = 0xFFFFFFFFu;
    size_t i;
    if (!g_crc_ready) {
        uint32_t k, b;
        for (k = 0; k < 256u; ++k) {
            uint32_t v = k;
            for (b = 0; b < 8u; ++b) {
                v = (v & 1u) ? (0xEDB88320u ^ (v >> 1)) : (v >> 1);
            }
            g_crc_table[k] = v;
        }
        g_crc_ready = 1;
    }
    for (i = 0; i < n; ++i) {
        c = g_crc_table[(c ^ p[i]) & 0xFFu] ^ (c >> 8);
    }
    return c ^ 0xFFFFFFFFu;
}

/* ---- little-endian fields ---------------------------------------------------- */

static void put_u32(uint8_t *p, uint32_t v)
{
    unsigned i;
    for (i = 0; i < 4u; ++i) {
        p[i] = (uint8_t)(v >> (8u * i));
    }
}

static void put_u64(uint8_t *p, uint64_t v)
{
    unsigned i;
    for (i = 0; i < 8u; ++i) {
        p[i] = (uint8_t)(v >> (8u * i));
    }
}

static uint32_t get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

static uint64_t get_u64(const uint8_t *p)
{
    return (uint64_t)get_u32(p) | ((uint64_t)get_u32(p + 4) << 32);
}

/* ---- save ---------------------------------------------------------------------- */

static int write_all(int fd, const uint8_t *p, size_t n)
{
    while (n > 0u) {
        const ssize_t w = write(fd, p, n);
        if (w < 0) {
            if (errno == EINTR) {
                continue;
            }
            return -1;
        }
        p += (size_t)w;
        n -= (size_t)w;
    }
    return 0;
}

static void dir_of(const char *path, char *dir, size_t size)
{
    const char *slash = strrchr(path, '/');
    if (slash == NULL) {
        (void)snprintf(dir, size, ".");
    } else if (slash == path) {
        (void)snprintf(dir, size, "/");
    } else {
        (void)snprintf(dir, size, "%.*s", (int)(slash - path), path);
    }
}

int regd_state_save(const regd_daemon *d, const char *path)
{
    const regd_core *c = d->core;
    char tmp[REGD_PATH_SIZE + 8];
    char dir[REGD_PATH_SIZE];
    uint8_t *p = g_buf + REGD_STATE_HEADER_SIZE;
    uint32_t n_rec = 0;
    uint64_t cfg_hash = 0xcbf29ce484222325ull;
    unsigned r, s, i;
    size_t total;
    int fd, dfd;
    if (path == NULL || path[0] == '\0') {
        return -1;
    }
    memset(g_buf, 0, REGD_STATE_HEADER_SIZE);
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        for (s = 0; s < c->n_est[r]; ++s) {
            const rr_estimator *est = regd_daemon_estimator(d, (uint8_t)r, s);
            const uint64_t h = c->meta[r][s].hash;
            if (est == NULL) {
                continue;
            }
            memset(p, 0, REGD_STATE_RECORD_HEADER);
            p[0] = (uint8_t)r;
            p[1] = (uint8_t)c->meta[r][s].kind;
            put_u64(p + 8, h);
            memcpy(p + REGD_STATE_RECORD_HEADER, est, sizeof *est);
            p += RECORD_SIZE;
            ++n_rec;
            for (i = 0; i < 8u; ++i) {
                cfg_hash = (cfg_hash ^ ((h >> (8u * i)) & 0xFFu)) * 0x100000001b3ull;
            }
        }
    }
    memcpy(g_buf, g_magic, sizeof g_magic);
    put_u32(g_buf + 8, REGD_STATE_VERSION);
    put_u32(g_buf + 12, REGD_STATE_HEADER_SIZE);
    (void)strncpy((char *)g_buf + 16, rr_version(), 15);
    put_u32(g_buf + 32, (uint32_t)rr_abi_sizeof("rr_estimator"));
    put_u32(g_buf + 36, (uint32_t)rr_real_is_float());
    put_u32(g_buf + 40, n_rec);
    put_u64(g_buf + 48, cfg_hash);
    put_u64(g_buf + 56, (uint64_t)regd_wall_us());
    total = (size_t)(p - g_buf);
    put_u32(p, regd_crc32(g_buf, total));
    total += 4u;

    (void)snprintf(tmp, sizeof tmp, "%s.tmp", path);
    fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    if (fd < 0) {
        regd_error("state file %s: cannot create: %s", tmp, strerror(errno));
        return -1;
    }
    if (write_all(fd, g_buf, total) != 0 || fsync(fd) != 0) {
        regd_error("state file %s: cannot write: %s", tmp, strerror(errno));
        (void)close(fd);
        (void)unlink(tmp);
        return -1;
    }
    if (close(fd) != 0) {
        regd_error("state file %s: cannot close: %s", tmp, strerror(errno));
        (void)unlink(tmp);
        return -1;
    }
    if (rename(tmp, path) != 0) {
        regd_error("state file %s: cannot rename to %s: %s", tmp, path, strerror(errno));
        (void)unlink(tmp);
        return -1;
    }
    dir_of(path, dir, sizeof dir);
    dfd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        (void)fsync(dfd); /* the rename itself is durable */
        (void)close(dfd);
    }
    regd_debug("state saved to %s (%u estimators, %zu bytes)", path, (unsigned)n_rec, total);
    return 0;
}

/* ---- load ------------------------------------------------------------------------ */

static void append(char *buf, size_t size, const char *fmt, ...) REGD_PRINTF(3, 4);

static void append(char *buf, size_t size, const char *fmt, ...)
{
    const size_t len = strlen(buf);
    va_list ap;
    if (len + 1u >= size) {
        return;
    }
    va_start(ap, fmt);
    (void)vsnprintf(buf + len, size - len, fmt, ap);
    va_end(ap);
}

static regd_state_result reject(char *why, size_t size, const char *fmt, ...) REGD_PRINTF(3, 4);

static regd_state_result reject(char *why, size_t size, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    (void)vsnprintf(why, size, fmt, ap);
    va_end(ap);
    append(why, size, ": cold start");
    regd_warn("%s", why);
    return REGD_STATE_REJECTED;
}

regd_state_result regd_state_load(regd_daemon *d, const char *path, char *why, size_t why_size,
                                  unsigned *n_restored)
{
    static char tmp_why[1024];
    size_t got = 0, expect;
    uint32_t version, hsize, est_size, is_float, n_rec, stored_crc, crc;
    char ver[17];
    unsigned i, r, s, restored = 0, total = 0;
    int fd;
    regd_core *c = d->core;
    if (why == NULL || why_size == 0u) {
        why = tmp_why;
        why_size = sizeof tmp_why;
    }
    why[0] = '\0';
    if (n_restored != NULL) {
        *n_restored = 0u;
    }
    fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        if (errno == ENOENT) {
            (void)snprintf(why, why_size, "no state file %s: cold start", path);
            regd_info("%s", why);
            return REGD_STATE_ABSENT;
        }
        return reject(why, why_size, "state file %s: cannot open: %s", path, strerror(errno));
    }
    for (;;) {
        const ssize_t n = read(fd, g_buf + got, sizeof g_buf - got);
        if (n < 0 && errno == EINTR) {
            continue;
        }
        if (n < 0) {
            const int e = errno;
            (void)close(fd);
            return reject(why, why_size, "state file %s: read error: %s", path, strerror(e));
        }
        if (n == 0 || got + (size_t)n >= sizeof g_buf) {
            got += (size_t)n;
            break;
        }
        got += (size_t)n;
    }
    (void)close(fd);
    if (got > MAX_FILE) {
        return reject(why, why_size, "state file %s: too large (more than %zu bytes)", path,
                      (size_t)MAX_FILE);
    }
    if (got < 16u) {
        return reject(why, why_size, "state file %s: truncated (%zu bytes, the header needs %u)",
                      path, got, REGD_STATE_HEADER_SIZE);
    }
    if (memcmp(g_buf, g_magic, sizeof g_magic) != 0) {
        return reject(why, why_size, "state file %s: not a regd state file (bad magic)", path);
    }
    version = get_u32(g_buf + 8);
    if (version != REGD_STATE_VERSION) {
        return reject(why, why_size, "state file %s: format version %lu, this regd reads version %u",
                      path, (unsigned long)version, REGD_STATE_VERSION);
    }
    hsize = get_u32(g_buf + 12);
    if (got < REGD_STATE_HEADER_SIZE + 4u) {
        return reject(why, why_size, "state file %s: truncated (%zu bytes, the header needs %u)",
                      path, got, REGD_STATE_HEADER_SIZE);
    }
    n_rec = get_u32(g_buf + 40);
    if (hsize != REGD_STATE_HEADER_SIZE || n_rec > MAX_RECORDS) {
        return reject(why, why_size, "state file %s: corrupted header (header size %lu, %lu records)",
                      path, (unsigned long)hsize, (unsigned long)n_rec);
    }
    /* Record size from the file's own estimator size, so that a file of
     * another build is told apart (below) from a truncated one. */
    est_size = get_u32(g_buf + 32);
    expect = REGD_STATE_HEADER_SIZE + (size_t)n_rec * (REGD_STATE_RECORD_HEADER + (size_t)est_size) + 4u;
    if (est_size > sizeof(rr_estimator) * 4u || got != expect) {
        return reject(why, why_size,
                      "state file %s: truncated or corrupted (%zu bytes, the header says %zu)", path,
                      got, expect);
    }
    stored_crc = get_u32(g_buf + got - 4u);
    crc = regd_crc32(g_buf, got - 4u);
    if (stored_crc != crc) {
        return reject(why, why_size,
                      "state file %s: CRC mismatch (stored %08lx, computed %08lx): corrupted", path,
                      (unsigned long)stored_crc, (unsigned long)crc);
    }
    memcpy(ver, g_buf + 16, 16);
    ver[16] = '\0';
    if (strcmp(ver, rr_version()) != 0) {
        return reject(why, why_size, "state file %s: written by radreg %s, this is radreg %s", path,
                      ver, rr_version());
    }
    if (est_size != rr_abi_sizeof("rr_estimator") || est_size != sizeof(rr_estimator)) {
        return reject(why, why_size,
                      "state file %s: rr_estimator is %lu bytes in the file, %zu in this build "
                      "(ABI changed)",
                      path, (unsigned long)est_size, sizeof(rr_estimator));
    }
    is_float = get_u32(g_buf + 36);
    if (is_float != (uint32_t)rr_real_is_float()) {
        return reject(why, why_size, "state file %s: written with rr_real %s, this build has %s",
                      path, is_float ? "float" : "double", rr_real_is_float() ? "float" : "double");
    }
    /* Every record must be sound before anything is restored. */
    for (i = 0; i < n_rec; ++i) {
        const uint8_t *rec = g_buf + REGD_STATE_HEADER_SIZE + (size_t)i * RECORD_SIZE;
        static rr_estimator st;
        memcpy(&st, rec + REGD_STATE_RECORD_HEADER, sizeof st);
        if (rec[0] >= RR_MAX_RADARS || rec[1] >= RR_EST_KIND_COUNT || st.kind != (rr_estimator_kind)rec[1]) {
            return reject(why, why_size, "state file %s: record %u: bad radar %u or kind %u", path,
                          i, (unsigned)rec[0], (unsigned)rec[1]);
        }
        if (rr_estimator_check(&st) != RR_OK) {
            return reject(why, why_size,
                          "state file %s: record %u (radar %u %s): fails rr_estimator_check", path,
                          i, (unsigned)rec[0], rr_estimator_name(st.kind));
        }
    }
    (void)snprintf(why, why_size, "state file %s:", path);
    for (r = 0; r < RR_MAX_RADARS; ++r) {
        for (s = 0; s < c->n_est[r]; ++s) {
            regd_est_meta *m = &c->meta[r][s];
            const char *kname = rr_estimator_name(m->kind);
            int found = 0;
            ++total;
            for (i = 0; i < n_rec; ++i) {
                const uint8_t *rec = g_buf + REGD_STATE_HEADER_SIZE + (size_t)i * RECORD_SIZE;
                static rr_estimator st;
                rr_estimator_config embedded;
                const rr_estimator_config *want;
                if (rec[0] != r || rec[1] != (uint8_t)m->kind) {
                    continue;
                }
                found = 1;
                memcpy(&st, rec + REGD_STATE_RECORD_HEADER, sizeof st);
                (void)rr_estimator_config_of(&st, &embedded);
                want = regd_config_estimator(d->cfg, (uint8_t)r, m->kind);
                if (get_u64(rec + 8) != m->hash || want == NULL ||
                    regd_estimator_config_hash(&embedded) != regd_estimator_config_hash(want)) {
                    append(why, why_size,
                           " radar %u %s: configuration changed since the state was saved: cold "
                           "start;",
                           r, kname);
                } else if (regd_daemon_set_estimator(d, (uint8_t)r, s, &st) != 0) {
                    append(why, why_size, " radar %u %s: state refused by the core: cold start;", r,
                           kname);
                } else {
                    rr_estimate e;
                    memset(&e, 0, sizeof e);
                    (void)rr_estimator_get(&st, &e);
                    m->check_future = 1u;
                    m->have_rx = 1u;
                    m->last_sample_rx_us = d->now_us;
                    m->latched = (e.count >= d->cfg->valid_min_samples &&
                                  (double)e.quality >= d->cfg->valid_min_quality)
                                     ? 1u
                                     : 0u;
                    append(why, why_size, " radar %u %s: warm start (%lu samples);", r, kname,
                           (unsigned long)e.count);
                    ++restored;
                }
                break;
            }
            if (!found) {
                append(why, why_size, " radar %u %s: not in the state file: cold start;", r, kname);
            }
        }
    }
    append(why, why_size, " restored %u of %u estimators", restored, total);
    regd_info("%s", why);
    if (n_restored != NULL) {
        *n_restored = restored;
    }
    return REGD_STATE_RESTORED;
}
