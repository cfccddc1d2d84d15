/* regd configuration, phase 1 (config_internal.h): errors, the INI line
 * reader (through libinih) that stores every key with its line. */
#define _DEFAULT_SOURCE 1

#include <errno.h>
#include <stdarg.h>
#include <string.h>

#include <ini.h>

#include "config_internal.h"

/* ---- errors ------------------------------------------------------------- */


void cfg_add_error(loader *ld, unsigned line, const char *fmt, ...)
{
    va_list ap;
    error_line *e;
    char *p;
    int n;
    if (ld->n_err >= MAX_ERRORS) {
        ld->dropped_errors++;
        return;
    }
    e = &ld->errs[ld->n_err++];
    e->line = line;
    if (line > 0u) {
        n = snprintf(e->text, sizeof e->text, "%s:%u: ", ld->path, line);
    } else {
        n = snprintf(e->text, sizeof e->text, "%s: ", ld->path);
    }
    if (n < 0 || (size_t)n >= sizeof e->text) {
        return;
    }
    va_start(ap, fmt);
    (void)vsnprintf(e->text + n, sizeof e->text - (size_t)n, fmt, ap);
    va_end(ap);
    /* One line per error, whatever the file holds: control bytes quoted
     * from it (CR, form feed, escape sequences) become '?'. */
    for (p = e->text; *p != '\0'; ++p) {
        if ((unsigned char)*p < 0x20u || (unsigned char)*p == 0x7Fu) {
            *p = '?';
        }
    }
}

/* An error about one key: "[section] key: message". */

void cfg_key_error(loader *ld, const entry *e, const char *fmt, ...)
{
    char msg[256];
    va_list ap;
    va_start(ap, fmt);
    (void)vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    cfg_add_error(ld, e->line, "[%s] %s: %s", e->section, e->key, msg);
}

/* Join the errors, sorted by line (stable), into err. */
void cfg_format_errors(loader *ld, char *err, size_t size)
{
    unsigned i, j;
    size_t len = 0;
    if (err == NULL || size == 0u) {
        return;
    }
    err[0] = '\0';
    for (i = 1; i < ld->n_err; ++i) { /* insertion sort: stable, few items */
        error_line tmp = ld->errs[i];
        j = i;
        while (j > 0u && ld->errs[j - 1u].line > tmp.line) {
            ld->errs[j] = ld->errs[j - 1u];
            --j;
        }
        ld->errs[j] = tmp;
    }
    for (i = 0; i < ld->n_err; ++i) {
        const size_t need = strlen(ld->errs[i].text) + 1u;
        if (len + need + 4u > size) {
            if (size >= 4u) {
                (void)strcpy(err + (len < size - 4u ? len : size - 4u), "...");
            }
            return;
        }
        (void)memcpy(err + len, ld->errs[i].text, need - 1u);
        len += need - 1u;
        err[len++] = '\n';
        err[len] = '\0';
    }
    if (ld->dropped_errors > 0u && len + 40u < size) {
        (void)snprintf(err + len, size - len, "%s: (%u more errors)\n", ld->path,
                       ld->dropped_errors);
    }
}

/* ---- phase 1: reading ----------------------------------------------------- */

const section *cfg_find_section(const loader *ld, const char *name)
{
    unsigned i;
    for (i = 0; i < ld->n_sec; ++i) {
        if (strcmp(ld->sec[i].name, name) == 0) {
            return &ld->sec[i];
        }
    }
    return NULL;
}

char *cfg_trim(char *s)
{
    char *end;
    while (*s == ' ' || *s == '\t') {
        ++s;
    }
    end = s + strlen(s);
    while (end > s && (end[-1] == ' ' || end[-1] == '\t' || end[-1] == '\r' || end[-1] == '\n')) {
        *--end = '\0';
    }
    return s;
}

/*
 * inih's line reader. Hands inih each line without its leading blanks (so an
 * indented line is never taken as the continuation of the previous value),
 * and replaces by a comment every line that inih would misread or report
 * without a reason: too long, a section header without ']', a line that is
 * neither a comment, a header nor "key = value".
 */
/* One line into ld->buf, counted in bytes (not with fgets and strlen, which
 * a NUL would cut short: the tail of such a line would be read as the next
 * line). 0 at the end of the file, 1 for a line; *too_long when it did not
 * fit (the rest is consumed, never read as another line), *nul when it held
 * a NUL byte. */
static int read_line(loader *ld, int *too_long, int *nul)
{
    size_t n = 0;
    int c, any = 0;
    *too_long = 0;
    *nul = 0;
    while ((c = getc(ld->fp)) != EOF) {
        any = 1;
        if (c == '\0') {
            *nul = 1;
        }
        if (n < sizeof ld->buf - 1u) {
            ld->buf[n++] = (char)c;
        } else {
            *too_long = 1;
        }
        if (c == '\n') {
            break;
        }
    }
    ld->buf[n] = '\0';
    return any;
}

static char *cfg_line_reader(char *str, int num, void *stream)
{
    loader *ld = (loader *)stream;
    size_t len;
    char *s;
    int too_long, nul;
    if (!read_line(ld, &too_long, &nul)) {
        return NULL;
    }
    ld->line++;
    if (ld->line == 1u && memcmp(ld->buf, "\xEF\xBB\xBF", 3) == 0) { /* a UTF-8 BOM */
        memmove(ld->buf, ld->buf + 3, strlen(ld->buf + 3) + 1u);
    }
    if (nul) {
        cfg_add_error(ld, ld->line, "NUL byte in the line (not a text file?)");
        (void)snprintf(str, (size_t)num, ";\n");
        return str;
    }
    if (too_long) {
        cfg_add_error(ld, ld->line, "line too long (at most %d characters)", num - 3);
        (void)snprintf(str, (size_t)num, ";\n");
        return str;
    }
    s = cfg_trim(ld->buf);
    len = strlen(s);
    if ((int)len > num - 3) {
        cfg_add_error(ld, ld->line, "line too long (at most %d characters)", num - 3);
        (void)snprintf(str, (size_t)num, ";\n");
        return str;
    }
    if (s[0] == '[') {
        char *close = strchr(s, ']');
        if (close == NULL) {
            cfg_add_error(ld, ld->line, "section header without ']'");
            (void)snprintf(str, (size_t)num, ";\n");
            return str;
        } else {
            char name[LINE_SIZE];
            char *n;
            const section *prev;
            size_t nlen = (size_t)(close - s - 1);
            (void)memcpy(name, s + 1, nlen);
            name[nlen] = '\0';
            n = cfg_trim(name);
            prev = cfg_find_section(ld, n);
            if (strlen(n) > INIH_SECTION_MAX) {
                cfg_add_error(ld, ld->line, "[%.20s...]: section name too long (at most %d characters)",
                          n, INIH_SECTION_MAX);
            } else if (prev != NULL) {
                cfg_add_error(ld, ld->line, "[%s]: section given twice (first on line %u)", n,
                          prev->line);
            } else if (ld->n_sec >= MAX_SECTIONS) {
                cfg_add_error(ld, ld->line, "[%s]: too many sections (at most %d)", n, MAX_SECTIONS);
            } else {
                cfg_copy_str(ld->sec[ld->n_sec].name, SECTION_SIZE, n);
                ld->sec[ld->n_sec].line = ld->line;
                ld->n_sec++;
            }
        }
    } else if (s[0] != '\0' && s[0] != ';' && s[0] != '#' && strchr(s, '=') == NULL &&
               strchr(s, ':') == NULL) {
        cfg_add_error(ld, ld->line, "expected '[section]' or 'key = value', found '%.40s'", s);
        (void)snprintf(str, (size_t)num, ";\n");
        return str;
    }
    (void)snprintf(str, (size_t)num, "%s\n", s);
    return str;
}

/* Copy at most size-1 bytes of src and a NUL (size > 0). */
void cfg_copy_str(char *dst, size_t size, const char *src)
{
    size_t n = strlen(src);
    if (n >= size) {
        n = size - 1u;
    }
    (void)memcpy(dst, src, n);
    dst[n] = '\0';
}

/* "noise_az_deg" -> base "noise_az", factor DEG; otherwise the key itself. */
int cfg_split_deg(const char *key, char *base, size_t size)
{
    const size_t n = strlen(key);
    if (n > 4u && strcmp(key + n - 4u, "_deg") == 0 && n - 4u < size) {
        (void)memcpy(base, key, n - 4u);
        base[n - 4u] = '\0';
        return 1;
    }
    cfg_copy_str(base, size, key);
    return 0;
}

static int cfg_key_handler(void *user, const char *sec, const char *name, const char *value)
{
    loader *ld = (loader *)user;
    entry *e;
    char base[KEY_SIZE], other[KEY_SIZE];
    unsigned i;
    if (sec[0] == '\0') {
        cfg_add_error(ld, ld->line, "%s: key outside any section", name);
        return 1;
    }
    if (strlen(name) >= INIH_NAME_MAX) {
        cfg_add_error(ld, ld->line, "[%s] %.20s...: key name too long", sec, name);
        return 1;
    }
    if (cfg_find_section(ld, sec) == NULL) {
        return 1; /* its header was rejected (and reported) */
    }
    (void)cfg_split_deg(name, base, sizeof base);
    for (i = 0; i < ld->n_ent; ++i) {
        if (strcmp(ld->ent[i].section, sec) != 0) {
            continue;
        }
        (void)cfg_split_deg(ld->ent[i].key, other, sizeof other);
        if (strcmp(other, base) == 0) {
            cfg_add_error(ld, ld->line, "[%s] %s: given twice (first on line %u as %s)", sec, name,
                      ld->ent[i].line, ld->ent[i].key);
            return 1;
        }
    }
    if (ld->n_ent >= MAX_ENTRIES) {
        cfg_add_error(ld, ld->line, "too many keys (at most %d)", MAX_ENTRIES);
        return 1;
    }
    e = &ld->ent[ld->n_ent++];
    cfg_copy_str(e->section, sizeof e->section, sec);
    cfg_copy_str(e->key, sizeof e->key, name);
    cfg_copy_str(e->value, sizeof e->value, value);
    e->line = ld->line;
    return 1;
}

void cfg_read(loader *ld)
{
    unsigned i;
    const int rc = ini_parse_stream(cfg_line_reader, ld, cfg_key_handler, ld);
    if (ferror(ld->fp)) {
        cfg_add_error(ld, 0u, "read error: %s", strerror(errno));
    }
    if (rc > 0) {
        unsigned seen = 0;
        for (i = 0; i < ld->n_err; ++i) {
            seen |= ld->errs[i].line == (unsigned)rc;
        }
        if (!seen) {
            cfg_add_error(ld, (unsigned)rc, "syntax error");
        }
    } else if (rc < 0) {
        cfg_add_error(ld, 0u, "cannot parse (libinih error %d)", rc);
    }
}
