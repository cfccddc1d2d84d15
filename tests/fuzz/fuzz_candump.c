/*
 * libFuzzer target: the candump -L line parser and formatter.
 *
 * The input is split at '\n' into lines (the last one may lack it); each line
 * is parsed with its terminator. Properties checked (abort on violation):
 *  - the parser returns a frame, a skip, or one of the documented errors;
 *  - what parses formats (RR_CANDUMP_LINE_MAX always suffices), and the
 *    formatted line parses back to the identical record (round trip);
 *  - formatting into every shorter buffer returns RR_CAN_E_SPACE and writes
 *    nothing beyond the buffer (ASan watches the heap copy of exact size).
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "radreg/candump.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define CHECK(c)       \
    do {               \
        if (!(c)) {    \
            abort();   \
        }              \
    } while (0)

static int same(const rr_candump_rec *x, const rr_candump_rec *y)
{
    return x->t_us == y->t_us && strcmp(x->ifname, y->ifname) == 0 && x->frame.id == y->frame.id &&
           x->frame.len == y->frame.len && x->frame.flags == y->frame.flags &&
           memcmp(x->frame.data, y->frame.data, x->frame.len) == 0 && x->fdf == y->fdf &&
           x->len8_dlc == y->len8_dlc && x->dir == y->dir;
}

static void one_line(const char *line, size_t len)
{
    rr_candump_rec r, back;
    char buf[RR_CANDUMP_LINE_MAX];
    int st = rr_candump_parse(line, len, &r), n, m;
    size_t size;
    if (st != RR_CANDUMP_FRAME) {
        CHECK(st == RR_CANDUMP_SKIP || (st <= RR_CAN_E_SYNTAX && st >= RR_CAN_E_DATA) ||
              st == RR_CAN_E_DLC);
        return;
    }
    CHECK(r.t_us >= 0 && r.frame.len <= RR_CAN_MAX_DLEN);
    n = rr_candump_format(&r, buf, sizeof(buf));
    CHECK(n > 0 && (size_t)n < sizeof(buf) && buf[n] == '\0' && strlen(buf) == (size_t)n);
    m = rr_candump_parse(buf, (size_t)n, &back);
    CHECK(m == RR_CANDUMP_FRAME && same(&r, &back));
    /* every buffer too small by 1..n+1 bytes: E_SPACE, no write beyond it */
    for (size = 0; size <= (size_t)n; size += 1u + size / 8u) {
        char *small = (char *)malloc(size > 0 ? size : 1u);
        CHECK(small != NULL);
        CHECK(rr_candump_format(&r, small, size) == RR_CAN_E_SPACE);
        if (size > 0) {
            CHECK(small[0] == '\0');
        }
        free(small);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    /* a private copy of exactly `size` bytes, so that ASan sees any over-read */
    char *copy = (char *)malloc(size > 0 ? size : 1u);
    size_t start = 0, i;
    if (copy == NULL) {
        return 0;
    }
    if (size > 0) {
        memcpy(copy, data, size);
    }
    for (i = 0; i < size; i++) {
        if (copy[i] == '\n') {
            one_line(copy + start, i + 1 - start);
            start = i + 1;
        }
    }
    if (start < size || size == 0) {
        one_line(copy + start, size - start);
    }
    free(copy);
    return 0;
}
