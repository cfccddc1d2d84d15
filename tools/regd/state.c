/* regd state file (state.h). */
#define _DEFAULT_SOURCE 1

#include "state.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "log.h"
#include "stats.h"

static const char g_magic[8] = {'R', 'R', 'R', 'E', 'G', 'D', 'S', 'T'};

#define RECORD_SIZE (REGD_STATE_RECORD_HEADER + sizeof(rr_estimator))
#define MAX_RECORDS REGD_STATE_MAX_RECORDS
#define PLAT_RECORD_SIZE (REGD_STATE_RECORD_HEADER + sizeof(rr_platform))
#define MAX_FILE                                                                            \
    (REGD_STATE_HEADER_SIZE + MAX_RECORDS * RECORD_SIZE +                                   \
     REGD_STATE_MAX_PLATFORM * PLAT_RECORD_SIZE + 4u)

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

/* The file image of n records in g_buf; returns its size. */
static size_t encode(const regd_state_record *rec, unsigned n, const regd_state_platform *plat,
                     unsigned n_plat)
{
    uint8_t *p = g_buf + REGD_STATE_HEADER_SIZE;
    uint64_t cfg_hash = 0xcbf29ce484222325ull;
    unsigned k, i;
    size_t total;
    memset(g_buf, 0, REGD_STATE_HEADER_SIZE);
    for (k = 0; k < n; ++k) {
        const uint64_t h = rec[k].hash;
        memset(p, 0, REGD_STATE_RECORD_HEADER);
        p[0] = rec[k].radar;
        p[1] = rec[k].kind;
        put_u64(p + 8, h);
        memcpy(p + REGD_STATE_RECORD_HEADER, &rec[k].est, sizeof rec[k].est);
        p += RECORD_SIZE;
        for (i = 0; i < 8u; ++i) {
            cfg_hash = (cfg_hash ^ ((h >> (8u * i)) & 0xFFu)) * 0x100000001b3ull;
        }
    }
    for (k = 0; k < n_plat; ++k) {
        memset(p, 0, REGD_STATE_RECORD_HEADER);
        p[0] = plat[k].radar;
        p[1] = (uint8_t)REGD_STATE_PLATFORM_KIND;
        put_u32(p + 4, (uint32_t)sizeof(rr_platform));
        put_u64(p + 8, plat[k].hash);
        memcpy(p + REGD_STATE_RECORD_HEADER, &plat[k].pl, sizeof plat[k].pl);
        p += PLAT_RECORD_SIZE;
    }
    memcpy(g_buf, g_magic, sizeof g_magic);
    put_u32(g_buf + 8, REGD_STATE_VERSION);
    put_u32(g_buf + 12, REGD_STATE_HEADER_SIZE);
    (void)strncpy((char *)g_buf + 16, rr_version(), 15);
    put_u32(g_buf + 32, (uint32_t)rr_abi_sizeof("rr_estimator"));
    put_u32(g_buf + 36, (uint32_t)rr_real_is_float());
    put_u32(g_buf + 40, n);
    put_u32(g_buf + 44, n_plat);
    put_u64(g_buf + 48, cfg_hash);
    put_u64(g_buf + 56, (uint64_t)regd_wall_us());
    total = (size_t)(p - g_buf);
    put_u32(p, regd_crc32(g_buf, total));
    return total + 4u;
}

/* What a stat says the node is, for messages. */
static const char *node_kind(mode_t m)
{
    return S_ISDIR(m)    ? "a directory"
           : S_ISCHR(m)  ? "a character device"
           : S_ISBLK(m)  ? "a block device"
           : S_ISFIFO(m) ? "a FIFO"
           : S_ISSOCK(m) ? "a socket"
           : S_ISLNK(m)  ? "a symbolic link"
                         : "not a regular file";
}

/* The save replaces `path` by rename: only a regular file (or nothing) may
 * be there. A device node, FIFO, directory or symbolic link is left alone. */
static int check_target(const char *path)
{
    struct stat st;
    if (lstat(path, &st) != 0) {
        if (errno == ENOENT) {
            return 0;
        }
        regd_error("state file %s: %s: not saved", path, strerror(errno));
        return -1;
    }
    if (!S_ISREG(st.st_mode)) {
        regd_error("state file %s: is %s, not a regular file: not replaced, not saved", path,
                   node_kind(st.st_mode));
        return -1;
    }
    return 0;
}

/* Create <path>.tmp exclusively, never through a link. A regular file of
 * ours already there is the leftover of a save that was interrupted (kill
 * -9, power loss): removed and created again. Anything else (a symbolic
 * link, a file of another user, a hard link) is refused: not followed. */
static int open_temp(const char *tmp)
{
    const int flags = O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC;
    struct stat st;
    int fd = open(tmp, flags, 0600);
    if (fd < 0 && errno == EEXIST && lstat(tmp, &st) == 0 && S_ISREG(st.st_mode) &&
        st.st_nlink == 1u && st.st_uid == geteuid() && unlink(tmp) == 0) {
        fd = open(tmp, flags, 0600);
    }
    if (fd < 0) {
        if (errno == EEXIST && lstat(tmp, &st) == 0) {
            regd_error("state file %s: already exists and is %s%s: not followed, not saved "
                       "(remove it)",
                       tmp, S_ISREG(st.st_mode) ? "a file regd did not leave" : node_kind(st.st_mode),
                       S_ISREG(st.st_mode) ? " (other owner or hard-linked)" : "");
        } else {
            regd_error("state file %s: cannot create: %s", tmp, strerror(errno));
        }
    }
    return fd;
}

int regd_state_write(const char *path, const regd_state_record *rec, unsigned n_rec)
{
    return regd_state_write_all(path, rec, n_rec, NULL, 0u);
}

int regd_state_write_all(const char *path, const regd_state_record *rec, unsigned n_rec,
                         const regd_state_platform *plat, unsigned n_plat)
{
    char tmp[REGD_PATH_SIZE];
    char dir[REGD_PATH_SIZE];
    size_t total;
    int fd, dfd;
    if (path == NULL || path[0] == '\0' || n_rec > MAX_RECORDS || (rec == NULL && n_rec > 0u) ||
        n_plat > REGD_STATE_MAX_PLATFORM || (plat == NULL && n_plat > 0u)) {
        return -1;
    }
    if (strlen(path) + sizeof REGD_STATE_TMP_SUFFIX > sizeof tmp) {
        regd_error("state file %.64s...: path too long (at most %u characters)", path,
                   (unsigned)REGD_STATE_PATH_MAX);
        return -1;
    }
    if (check_target(path) != 0) {
        return -1;
    }
    total = encode(rec, n_rec, plat, n_plat);

    (void)snprintf(tmp, sizeof tmp, "%s" REGD_STATE_TMP_SUFFIX, path);
    fd = open_temp(tmp);
    if (fd < 0) {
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
    regd_debug("state saved to %s (%u estimators, %u platform models, %zu bytes)", path,
               (unsigned)n_rec, (unsigned)n_plat, total);
    return 0;
}

/* ---- start-up checks and the instance lock ------------------------------------------ */

/* Open `path` for reading without blocking (a FIFO) and without following a
 * link, and check it is a regular file. The fd, -1 with errno ENOENT when
 * there is none, or -2 (why set: it is unusable). */
static int open_existing(const char *path, char *why, size_t why_size)
{
    struct stat st;
    int fd;
    memset(&st, 0, sizeof st);
    if (strlen(path) > REGD_STATE_PATH_MAX) {
        (void)snprintf(why, why_size, "state file %.64s...: path too long (at most %u characters)",
                       path, (unsigned)REGD_STATE_PATH_MAX);
        return -2;
    }
    fd = open(path, O_RDONLY | O_NONBLOCK | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) {
        const int e = errno;
        if (e == ENOENT) {
            return -1;
        }
        if (e == ELOOP && lstat(path, &st) == 0 && S_ISLNK(st.st_mode)) {
            (void)snprintf(why, why_size,
                           "state file %s: is a symbolic link (the save would replace the link): "
                           "give the real path",
                           path);
        } else if (e == EACCES || e == EPERM || e == EIO) {
            (void)snprintf(why, why_size,
                           "state file %s: exists but cannot be read: %s (regd would overwrite "
                           "the saved state): fix it or give --no-state",
                           path, strerror(e));
        } else {
            (void)snprintf(why, why_size, "state file %s: cannot be used: %s", path, strerror(e));
        }
        return -2;
    }
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        (void)snprintf(why, why_size, "state file %s: is %s, not a regular file%s", path,
                       node_kind(st.st_mode), " (no state file: --no-state)");
        (void)close(fd);
        return -2;
    }
    return fd;
}

int regd_state_probe(const char *path, char *why, size_t why_size)
{
    const int fd = open_existing(path, why, why_size);
    if (fd == -2) {
        return -1;
    }
    if (fd >= 0) {
        (void)close(fd);
    }
    why[0] = '\0';
    return 0;
}

int regd_state_lock(const char *path, char *why, size_t why_size)
{
    char lock[REGD_PATH_SIZE];
    struct stat st;
    int fd;
    if (strlen(path) + sizeof REGD_STATE_LOCK_SUFFIX > sizeof lock) {
        (void)snprintf(why, why_size, "state file %.64s...: path too long (at most %u characters)",
                       path, (unsigned)REGD_STATE_PATH_MAX);
        return -1;
    }
    (void)snprintf(lock, sizeof lock, "%s" REGD_STATE_LOCK_SUFFIX, path);
    fd = open(lock, O_RDWR | O_CREAT | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0600);
    if (fd < 0) {
        (void)snprintf(why, why_size, "state lock %s: cannot open: %s", lock, strerror(errno));
        return -1;
    }
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        (void)snprintf(why, why_size, "state lock %s: is %s, not a regular file", lock,
                       node_kind(st.st_mode));
        (void)close(fd);
        return -1;
    }
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        const int e = errno;
        (void)close(fd);
        if (e == EWOULDBLOCK) {
            (void)snprintf(why, why_size,
                           "state file %s: in use by another regd (it holds the lock %s): not "
                           "started",
                           path, lock);
            return -2;
        }
        (void)snprintf(why, why_size, "state lock %s: cannot lock: %s", lock, strerror(e));
        return -1;
    }
    why[0] = '\0';
    return fd; /* held until the process exits (or the fd is closed) */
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

/* Read the whole file into g_buf: its size, or -1 with why set. */
static long read_image(const char *path, char *why, size_t why_size, regd_state_result *res)
{
    size_t got = 0;
    int fd = open_existing(path, why, why_size);
    if (fd == -1) {
        (void)snprintf(why, why_size, "no state file %s: cold start", path);
        regd_info("%s", why);
        *res = REGD_STATE_ABSENT;
        return -1;
    }
    if (fd < 0) {
        regd_error("%s", why);
        *res = REGD_STATE_UNUSABLE;
        return -1;
    }
    for (;;) {
        const ssize_t n = read(fd, g_buf + got, sizeof g_buf - got);
        if (n < 0 && errno == EINTR) {
            continue;
        }
        if (n < 0) { /* EIO: the file is there, unread; never overwritten */
            const int e = errno;
            (void)close(fd);
            (void)snprintf(why, why_size, "state file %s: read error: %s (regd would overwrite "
                           "the saved state): fix it or give --no-state", path, strerror(e));
            regd_error("%s", why);
            *res = REGD_STATE_UNUSABLE;
            return -1;
        }
        got += (size_t)n;
        if (n == 0 || got >= sizeof g_buf) {
            break;
        }
    }
    (void)close(fd);
    return (long)got;
}

/* The header and the trailer of an image of `got` bytes: the number of
 * records (*n_plat the platform records), or -1 (rejected, why set). */
static long check_header(const char *path, size_t got, char *why, size_t why_size,
                         uint32_t *n_plat)
{
    uint32_t version, hsize, est_size, is_float, n_rec, stored_crc, crc;
    size_t expect;
    char ver[17];
    if (got > MAX_FILE) {
        (void)reject(why, why_size, "state file %s: too large (more than %zu bytes)", path,
                     (size_t)MAX_FILE);
        return -1;
    }
    if (got < 16u) {
        (void)reject(why, why_size, "state file %s: truncated (%zu bytes, the header needs %u)",
                     path, got, REGD_STATE_HEADER_SIZE);
        return -1;
    }
    if (memcmp(g_buf, g_magic, sizeof g_magic) != 0) {
        (void)reject(why, why_size, "state file %s: not a regd state file (bad magic)", path);
        return -1;
    }
    version = get_u32(g_buf + 8);
    if (version < REGD_STATE_VERSION_MIN || version > REGD_STATE_VERSION) {
        (void)reject(why, why_size,
                     "state file %s: format version %lu, this regd reads versions %u to %u", path,
                     (unsigned long)version, REGD_STATE_VERSION_MIN, REGD_STATE_VERSION);
        return -1;
    }
    hsize = get_u32(g_buf + 12);
    if (got < REGD_STATE_HEADER_SIZE + 4u) {
        (void)reject(why, why_size, "state file %s: truncated (%zu bytes, the header needs %u)",
                     path, got, REGD_STATE_HEADER_SIZE);
        return -1;
    }
    n_rec = get_u32(g_buf + 40);
    *n_plat = version >= 2u ? get_u32(g_buf + 44) : 0u;
    if (hsize != REGD_STATE_HEADER_SIZE || n_rec > MAX_RECORDS ||
        *n_plat > REGD_STATE_MAX_PLATFORM || (version < 2u && get_u32(g_buf + 44) != 0u)) {
        (void)reject(why, why_size,
                     "state file %s: corrupted header (header size %lu, %lu records, %lu "
                     "platform records)",
                     path, (unsigned long)hsize, (unsigned long)n_rec, (unsigned long)*n_plat);
        return -1;
    }
    /* Record size from the file's own estimator size, so that a file of
     * another build is told apart (below) from a truncated one. */
    est_size = get_u32(g_buf + 32);
    expect = REGD_STATE_HEADER_SIZE +
             (size_t)n_rec * (REGD_STATE_RECORD_HEADER + (size_t)est_size) +
             (size_t)*n_plat * PLAT_RECORD_SIZE + 4u;
    if (est_size > sizeof(rr_estimator) * 4u || got != expect) {
        (void)reject(why, why_size,
                     "state file %s: truncated or corrupted (%zu bytes, the header says %zu)",
                     path, got, expect);
        return -1;
    }
    stored_crc = get_u32(g_buf + got - 4u);
    crc = regd_crc32(g_buf, got - 4u);
    if (stored_crc != crc) {
        (void)reject(why, why_size,
                     "state file %s: CRC mismatch (stored %08lx, computed %08lx): corrupted", path,
                     (unsigned long)stored_crc, (unsigned long)crc);
        return -1;
    }
    memcpy(ver, g_buf + 16, 16);
    ver[16] = '\0';
    if (strcmp(ver, rr_version()) != 0) {
        /* the file's bytes go into a one-line log message: no control characters */
        size_t k;
        for (k = 0; ver[k] != '\0'; ++k) {
            if ((unsigned char)ver[k] < 0x20u || (unsigned char)ver[k] >= 0x7fu) {
                ver[k] = '?';
            }
        }
        (void)reject(why, why_size, "state file %s: written by radreg %s, this is radreg %s",
                     path, ver, rr_version());
        return -1;
    }
    if (est_size != rr_abi_sizeof("rr_estimator") || est_size != sizeof(rr_estimator)) {
        (void)reject(why, why_size,
                     "state file %s: rr_estimator is %lu bytes in the file, %zu in this build "
                     "(ABI changed)",
                     path, (unsigned long)est_size, sizeof(rr_estimator));
        return -1;
    }
    is_float = get_u32(g_buf + 36);
    if (is_float != (uint32_t)rr_real_is_float()) {
        (void)reject(why, why_size, "state file %s: written with rr_real %s, this build has %s",
                     path, is_float ? "float" : "double", rr_real_is_float() ? "float" : "double");
        return -1;
    }
    return (long)n_rec;
}

regd_state_result regd_state_read(const char *path, regd_state_record *rec, unsigned *n, char *why,
                                  size_t why_size)
{
    return regd_state_read_all(path, rec, n, NULL, NULL, why, why_size);
}

regd_state_result regd_state_read_all(const char *path, regd_state_record *rec, unsigned *n,
                                      regd_state_platform *plat, unsigned *n_plat, char *why,
                                      size_t why_size)
{
    static char tmp_why[1024];
    regd_state_result res = REGD_STATE_REJECTED;
    long got, n_rec;
    uint32_t np = 0u;
    unsigned i;
    if (why == NULL || why_size == 0u) {
        why = tmp_why;
        why_size = sizeof tmp_why;
    }
    why[0] = '\0';
    *n = 0u;
    if (n_plat != NULL) {
        *n_plat = 0u;
    }
    got = read_image(path, why, why_size, &res);
    if (got < 0) {
        return res;
    }
    n_rec = check_header(path, (size_t)got, why, why_size, &np);
    if (n_rec < 0) {
        return REGD_STATE_REJECTED;
    }
    /* Every record must be sound before any is returned. */
    for (i = 0; i < (unsigned)n_rec; ++i) {
        const uint8_t *p = g_buf + REGD_STATE_HEADER_SIZE + (size_t)i * RECORD_SIZE;
        regd_state_record *r = &rec[i];
        r->radar = p[0];
        r->kind = p[1];
        r->hash = get_u64(p + 8);
        memcpy(&r->est, p + REGD_STATE_RECORD_HEADER, sizeof r->est);
        if (r->radar >= RR_MAX_RADARS || r->kind >= RR_EST_KIND_COUNT ||
            r->est.kind != (rr_estimator_kind)r->kind) {
            return reject(why, why_size, "state file %s: record %u: bad radar %u or kind %u", path,
                          i, (unsigned)r->radar, (unsigned)r->kind);
        }
        if (rr_estimator_check(&r->est) != RR_OK) {
            return reject(why, why_size,
                          "state file %s: record %u (radar %u %s): fails rr_estimator_check", path,
                          i, (unsigned)r->radar, rr_estimator_name(r->est.kind));
        }
    }
    for (i = 0; i < np; ++i) {
        const uint8_t *p = g_buf + REGD_STATE_HEADER_SIZE + (size_t)n_rec * RECORD_SIZE +
                           (size_t)i * PLAT_RECORD_SIZE;
        static regd_state_platform probe;
        regd_state_platform *q = plat != NULL ? &plat[i] : &probe;
        q->radar = p[0];
        q->hash = get_u64(p + 8);
        memcpy(&q->pl, p + REGD_STATE_RECORD_HEADER, sizeof q->pl);
        if (q->radar >= RR_MAX_RADARS || p[1] != (uint8_t)REGD_STATE_PLATFORM_KIND ||
            get_u32(p + 4) != (uint32_t)sizeof(rr_platform)) {
            return reject(why, why_size,
                          "state file %s: platform record %u: bad radar %u, kind %u or size %lu",
                          path, i, (unsigned)q->radar, (unsigned)p[1],
                          (unsigned long)get_u32(p + 4));
        }
        if (rr_platform_check(&q->pl) != RR_OK) {
            return reject(why, why_size,
                          "state file %s: platform record %u (radar %u): fails rr_platform_check",
                          path, i, (unsigned)q->radar);
        }
    }
    *n = (unsigned)n_rec;
    if (n_plat != NULL) {
        *n_plat = np;
    }
    return REGD_STATE_RESTORED;
}
