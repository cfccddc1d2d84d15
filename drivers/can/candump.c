/*
 * radreg: the can-utils log line format (candump -L), parse and format.
 * OS-free: no stdio, no locale, no allocation. The accepted grammar is stated
 * in include/radreg/candump.h; this file follows it field by field.
 */
#include "radreg/candump.h"

#include <string.h>

#include "codec_internal.h"

#define CAN_ERR_FLAG 0x20000000u   /* as in <linux/can.h> */
#define CAN_ID_FLAGS 0xE0000000u   /* EFF | RTR | ERR bits of a Linux can_id */
#define SECONDS_DIGITS_MAX 13u     /* 13 digits: < 1e13 s, no overflow; bounded below */
#define MICROS_DIGITS 6u
#define FD_FLAG_BRS 0x1u
#define FD_FLAG_ESI 0x2u
#define FD_FLAG_FDF 0x4u

RR_STATIC_ASSERT(RR_CANDUMP_IFNAME_MAX == 15u, ifnamsiz);
RR_STATIC_ASSERT(RR_CANDUMP_LINE_MAX >= 1u + 20u + 1u + 6u + 1u + 1u + 15u + 1u + 8u + 2u + 1u +
                                                2u * RR_CAN_MAX_DLEN + 2u + 2u + 3u,
                     line_max_holds_longest_line);

static int hexval(char c)
{
    if (c >= '0' && c <= '9') {
        return c - '0';
    }
    if (c >= 'A' && c <= 'F') {
        return c - 'A' + 10;
    }
    if (c >= 'a' && c <= 'f') {
        return c - 'a' + 10;
    }
    return -1;
}

static int is_digit(char c)
{
    return c >= '0' && c <= '9';
}

/* A valid CAN FD payload length? */
static int fd_len_ok(size_t n)
{
    return n <= 8u || n == 12u || n == 16u || n == 20u || n == 24u || n == 32u || n == 48u ||
           n == 64u;
}

/* Hex byte pairs of s[0..n-1] into data (at most max bytes). */
static int parse_data(const char *s, size_t n, uint8_t *data, size_t max, uint8_t *len)
{
    size_t i;
    for (i = 0; i < n; i++) {
        if (hexval(s[i]) < 0) {
            return RR_CAN_E_DATA;
        }
    }
    if (n % 2u != 0) {
        return RR_CAN_E_DATA;
    }
    if (n / 2u > max) {
        return RR_CAN_E_DLC;
    }
    for (i = 0; i < n / 2u; i++) {
        data[i] = (uint8_t)((hexval(s[2u * i]) << 4) | hexval(s[2u * i + 1u]));
    }
    *len = (uint8_t)(n / 2u);
    return RR_CAN_OK;
}

/* FRAME token s[0..n-1] (see the header) into rec->frame, fdf, len8_dlc. */
static int parse_frame(const char *s, size_t n, rr_candump_rec *rec)
{
    size_t h, i;
    uint32_t v = 0;
    rr_can_frame *f = &rec->frame;
    const char *rest;
    size_t nrest;

    for (h = 0; h < n && s[h] != '#'; h++) {
    }
    if (h == n) {
        return RR_CAN_E_SYNTAX;
    }
    if (h != 3u && h != 8u) {
        return RR_CAN_E_CANID;
    }
    for (i = 0; i < h; i++) {
        int d = hexval(s[i]);
        if (d < 0) {
            return RR_CAN_E_CANID;
        }
        v = (v << 4) | (uint32_t)d;
    }
    if (h == 3u) {
        if (v > RR_CAN_SFF_MASK) {
            return RR_CAN_E_CANID;
        }
        f->id = v;
    } else if ((v & CAN_ID_FLAGS) == CAN_ERR_FLAG) {
        f->id = v & RR_CAN_EFF_MASK;
        f->flags = RR_CAN_FLAG_ERR;
    } else if ((v & CAN_ID_FLAGS) == 0u) {
        f->id = v;
        f->flags = RR_CAN_FLAG_EFF;
    } else {
        return RR_CAN_E_CANID;
    }

    rest = s + h + 1u;
    nrest = n - h - 1u;
    if (nrest > 0u && (rest[0] == 'R' || rest[0] == 'r')) {
        if (f->flags & RR_CAN_FLAG_ERR) {
            return RR_CAN_E_SYNTAX;
        }
        f->flags = (uint8_t)(f->flags | RR_CAN_FLAG_RTR);
        if (nrest == 1u) {
            f->len = 0;
        } else if (nrest == 2u && rest[1] >= '0' && rest[1] <= '8') {
            f->len = (uint8_t)(rest[1] - '0');
        } else {
            return RR_CAN_E_SYNTAX;
        }
        return RR_CAN_OK;
    }
    if (nrest > 0u && rest[0] == '#') {
        int fl;
        if (f->flags & RR_CAN_FLAG_ERR) {
            return RR_CAN_E_SYNTAX;
        }
        if (nrest < 2u || (fl = hexval(rest[1])) < 0 || (fl & 0x8) != 0) {
            return RR_CAN_E_DATA;
        }
        f->flags = (uint8_t)(f->flags | RR_CAN_FLAG_FD);
        if (fl & (int)FD_FLAG_BRS) {
            f->flags = (uint8_t)(f->flags | RR_CAN_FLAG_BRS);
        }
        if (fl & (int)FD_FLAG_ESI) {
            f->flags = (uint8_t)(f->flags | RR_CAN_FLAG_ESI);
        }
        rec->fdf = (fl & (int)FD_FLAG_FDF) ? 1u : 0u;
        {
            int st = parse_data(rest + 2, nrest - 2u, f->data, RR_CAN_MAX_DLEN, &f->len);
            if (st != RR_CAN_OK) {
                return st;
            }
        }
        return fd_len_ok(f->len) ? RR_CAN_OK : RR_CAN_E_DLC;
    }
    /* classic data, optionally "_L" with the raw DLC of an 8-byte frame */
    {
        size_t nd = nrest;
        int st;
        if (nrest >= 2u && rest[nrest - 2u] == '_') {
            int dlc = hexval(rest[nrest - 1u]);
            nd = nrest - 2u;
            if (nd != 2u * RR_CAN_CLASSIC_MAX_DLEN || dlc < 9) {
                return RR_CAN_E_DATA;
            }
            rec->len8_dlc = (uint8_t)dlc;
        }
        st = parse_data(rest, nd, f->data, RR_CAN_CLASSIC_MAX_DLEN, &f->len);
        return st;
    }
}

int rr_candump_parse(const char *line, size_t len, rr_candump_rec *out)
{
    rr_candump_rec rec;
    size_t i = 0, start, n;
    int64_t sec = 0, usec = 0;
    int st;

    if (out == NULL || (line == NULL && len > 0u)) {
        return RR_CAN_E_ARG;
    }
    if (len > 0u && line[len - 1u] == '\n') {
        len--;
    }
    if (len > 0u && line[len - 1u] == '\r') {
        len--;
    }
    while (i < len && (line[i] == ' ' || line[i] == '\t')) {
        i++;
    }
    if (i == len || line[i] == '#') {
        return RR_CANDUMP_SKIP;
    }
    for (start = 0; start < len; start++) {
        if (line[start] == '\0') {
            return RR_CAN_E_SYNTAX; /* a NUL byte is not a shorter line */
        }
    }
    if (line[0] != '(') {
        return RR_CAN_E_SYNTAX;
    }
    memset(&rec, 0, sizeof(rec));

    /* (SECONDS.MICROS) */
    i = 1;
    start = i;
    while (i < len && is_digit(line[i]) && i - start < SECONDS_DIGITS_MAX) {
        sec = sec * 10 + (line[i] - '0');
        i++;
    }
    if (i == start || i >= len || line[i] != '.') {
        return RR_CAN_E_TIMESTAMP;
    }
    i++;
    start = i;
    while (i < len && is_digit(line[i]) && i - start < MICROS_DIGITS) {
        usec = usec * 10 + (line[i] - '0');
        i++;
    }
    if (i - start != MICROS_DIGITS || i >= len || line[i] != ')') {
        return RR_CAN_E_TIMESTAMP;
    }
    if (sec > RR_CANDUMP_MAX_T_US / 1000000) {
        return RR_CAN_E_TIMESTAMP; /* a time later code could overflow on */
    }
    rec.t_us = sec * 1000000 + usec;
    i++;

    /* " IFNAME " */
    if (i >= len || line[i] != ' ') {
        return RR_CAN_E_SYNTAX;
    }
    i++;
    start = i;
    while (i < len && line[i] != ' ') {
        if (line[i] < 0x21 || line[i] > 0x7E) {
            return RR_CAN_E_IFNAME;
        }
        i++;
    }
    n = i - start;
    if (n == 0u || n > RR_CANDUMP_IFNAME_MAX) {
        return RR_CAN_E_IFNAME;
    }
    if (i >= len) {
        return RR_CAN_E_SYNTAX; /* no frame */
    }
    memcpy(rec.ifname, line + start, n);
    rec.ifname[n] = '\0';
    i++;

    /* FRAME[ DIR] */
    start = i;
    while (i < len && line[i] != ' ') {
        i++;
    }
    if (i < len) {
        if (i + 2u == len && (line[i + 1u] == 'R' || line[i + 1u] == 'T')) {
            rec.dir = line[i + 1u];
        } else {
            return RR_CAN_E_SYNTAX;
        }
    }
    if (i == start) {
        return RR_CAN_E_SYNTAX;
    }
    st = parse_frame(line + start, i - start, &rec);
    if (st != RR_CAN_OK) {
        return st;
    }
    *out = rec;
    return RR_CANDUMP_FRAME;
}

/* ---- Formatting -------------------------------------------------------------------- */
typedef struct rr_out {
    char *buf;
    size_t size;
    size_t n;
    int full;
} rr_out;

static void put_c(rr_out *o, char c)
{
    if (o->n + 1u < o->size) {
        o->buf[o->n++] = c;
    } else {
        o->full = 1;
    }
}

static void put_hex(rr_out *o, uint32_t v, unsigned digits)
{
    static const char HEX[] = "0123456789ABCDEF";
    while (digits > 0u) {
        digits--;
        put_c(o, HEX[(v >> (4u * digits)) & 0xFu]);
    }
}

static void put_dec(rr_out *o, uint64_t v, unsigned min_digits)
{
    char tmp[20];
    unsigned k = 0;
    do {
        tmp[k++] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v != 0u && k < sizeof(tmp));
    while (k < min_digits) {
        put_c(o, '0');
        min_digits--;
    }
    while (k > 0u) {
        put_c(o, tmp[--k]);
    }
}

static int record_ok(const rr_candump_rec *r)
{
    const rr_can_frame *f = &r->frame;
    const uint8_t known = RR_CAN_FLAG_EFF | RR_CAN_FLAG_RTR | RR_CAN_FLAG_ERR | RR_CAN_FLAG_FD |
                          RR_CAN_FLAG_BRS | RR_CAN_FLAG_ESI;
    size_t n, i;
    int fd = (f->flags & RR_CAN_FLAG_FD) != 0;

    if (r->t_us < 0 || r->t_us > RR_CANDUMP_MAX_T_US) {
        return 0;
    }
    for (n = 0; n <= RR_CANDUMP_IFNAME_MAX && r->ifname[n] != '\0'; n++) {
    }
    if (n == 0u || n > RR_CANDUMP_IFNAME_MAX) {
        return 0;
    }
    for (i = 0; i < n; i++) {
        if (r->ifname[i] < 0x21 || r->ifname[i] > 0x7E) {
            return 0;
        }
    }
    if (f->flags & (uint8_t)~known) {
        return 0;
    }
    if (f->flags & RR_CAN_FLAG_ERR) {
        if (f->flags & (RR_CAN_FLAG_EFF | RR_CAN_FLAG_RTR | RR_CAN_FLAG_FD)) {
            return 0;
        }
        if (f->id > RR_CAN_EFF_MASK) {
            return 0;
        }
    } else if (f->id > ((f->flags & RR_CAN_FLAG_EFF) ? RR_CAN_EFF_MASK : RR_CAN_SFF_MASK)) {
        return 0;
    }
    if (fd) {
        if ((f->flags & RR_CAN_FLAG_RTR) || !fd_len_ok(f->len)) {
            return 0;
        }
    } else {
        if (f->flags & (RR_CAN_FLAG_BRS | RR_CAN_FLAG_ESI)) {
            return 0;
        }
        if (r->fdf != 0 || f->len > RR_CAN_CLASSIC_MAX_DLEN) {
            return 0;
        }
    }
    if (r->fdf > 1u) {
        return 0;
    }
    if (r->len8_dlc != 0u) {
        if (r->len8_dlc < 9u || r->len8_dlc > 15u || fd || (f->flags & RR_CAN_FLAG_RTR) ||
            f->len != RR_CAN_CLASSIC_MAX_DLEN) {
            return 0;
        }
    }
    return r->dir == 0 || r->dir == 'R' || r->dir == 'T';
}

int rr_candump_format(const rr_candump_rec *rec, char *buf, size_t size)
{
    rr_out o;
    const rr_can_frame *f;
    uint8_t i;

    if (rec == NULL || buf == NULL || !record_ok(rec)) {
        return RR_CAN_E_ARG;
    }
    f = &rec->frame;
    o.buf = buf;
    o.size = size;
    o.n = 0;
    o.full = 0;

    put_c(&o, '(');
    put_dec(&o, (uint64_t)(rec->t_us / 1000000), 10u);
    put_c(&o, '.');
    put_dec(&o, (uint64_t)(rec->t_us % 1000000), 6u);
    put_c(&o, ')');
    put_c(&o, ' ');
    for (i = 0; rec->ifname[i] != '\0'; i++) {
        put_c(&o, rec->ifname[i]);
    }
    put_c(&o, ' ');
    if (f->flags & RR_CAN_FLAG_ERR) {
        put_hex(&o, f->id | CAN_ERR_FLAG, 8u);
    } else if (f->flags & RR_CAN_FLAG_EFF) {
        put_hex(&o, f->id, 8u);
    } else {
        put_hex(&o, f->id, 3u);
    }
    put_c(&o, '#');
    if (f->flags & RR_CAN_FLAG_RTR) {
        put_c(&o, 'R');
        if (f->len > 0u) {
            put_c(&o, (char)('0' + f->len));
        }
    } else {
        if (f->flags & RR_CAN_FLAG_FD) {
            uint32_t nib = ((f->flags & RR_CAN_FLAG_BRS) ? FD_FLAG_BRS : 0u) |
                           ((f->flags & RR_CAN_FLAG_ESI) ? FD_FLAG_ESI : 0u) |
                           (rec->fdf ? FD_FLAG_FDF : 0u);
            put_c(&o, '#');
            put_hex(&o, nib, 1u);
        }
        for (i = 0; i < f->len; i++) {
            put_hex(&o, f->data[i], 2u);
        }
        if (rec->len8_dlc != 0u) {
            put_c(&o, '_');
            put_hex(&o, rec->len8_dlc, 1u);
        }
    }
    if (rec->dir != 0) {
        put_c(&o, ' ');
        put_c(&o, rec->dir);
    }
    if (o.full) {
        if (size > 0u) {
            buf[0] = '\0';
        }
        return RR_CAN_E_SPACE;
    }
    buf[o.n] = '\0';
    return (int)o.n;
}
