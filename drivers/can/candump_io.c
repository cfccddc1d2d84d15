/*
 * radreg: stdio reader / writer for candump -L logs (library radreg_canio).
 * A thin layer over the OS-free line codec in candump.c.
 */
#include "radreg/candump.h"

#include <stdio.h>

int rr_candump_reader_init(rr_candump_reader *r, FILE *fp)
{
    if (r == NULL || fp == NULL) {
        return RR_CAN_E_ARG;
    }
    r->fp = fp;
    r->line_no = 0;
    return RR_CAN_OK;
}

/* One line without its '\n' into buf (NUL-terminated). Returns its length,
 * RR_CANDUMP_EOF-style -1 at end of file, or a negative status. getc() rather
 * than fgets() so that a NUL byte in the file cannot shorten the line. */
static int read_line(FILE *fp, char *buf, size_t size, size_t *n_out, int *eof)
{
    size_t n = 0;
    int c, too_long = 0, any = 0;
    *eof = 0;
    while ((c = getc(fp)) != EOF) {
        any = 1;
        if (c == '\n') {
            break;
        }
        if (n + 1u < size) {
            buf[n++] = (char)c;
        } else {
            too_long = 1; /* keep consuming up to the newline */
        }
    }
    if (ferror(fp)) {
        return RR_CAN_E_IO;
    }
    if (!any) {
        *eof = 1;
    }
    buf[n] = '\0';
    *n_out = n;
    return too_long ? RR_CAN_E_TOOLONG : RR_CAN_OK;
}

int rr_candump_read(rr_candump_reader *r, char *buf, size_t size, rr_candump_rec *out)
{
    if (r == NULL || r->fp == NULL || buf == NULL || out == NULL || size < 2u) {
        return RR_CAN_E_ARG;
    }
    for (;;) {
        size_t n = 0;
        int eof = 0;
        int st = read_line(r->fp, buf, size, &n, &eof);
        if (st == RR_CAN_E_IO) {
            return st;
        }
        if (eof) {
            return RR_CANDUMP_EOF;
        }
        r->line_no++;
        if (st != RR_CAN_OK) {
            return st;
        }
        st = rr_candump_parse(buf, n, out);
        if (st != RR_CANDUMP_SKIP) {
            return st;
        }
    }
}

int rr_candump_write(FILE *fp, const rr_candump_rec *rec)
{
    char line[RR_CANDUMP_LINE_MAX];
    int n;
    if (fp == NULL) {
        return RR_CAN_E_ARG;
    }
    n = rr_candump_format(rec, line, sizeof(line));
    if (n < 0) {
        return n;
    }
    if (fputs(line, fp) == EOF || putc('\n', fp) == EOF) {
        return RR_CAN_E_IO;
    }
    return n + 1;
}
