/*
 * Unit tests of the candump -L line codec (include/radreg/candump.h) and its
 * stdio reader / writer: every frame form formats to the hand-written line
 * can-utils writes and parses back; the hand-written can-utils log
 * tests/can/data/canutils.log re-formats byte-identically; malformed lines are
 * rejected with the documented status.
 */
#define _POSIX_C_SOURCE 200809L
#include <check.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "radreg/candump.h"

#ifndef RADREG_CAN_TEST_DATA
#error "RADREG_CAN_TEST_DATA (the tests/can/data directory) must be defined"
#endif

static void rec_eq(const rr_candump_rec *x, const rr_candump_rec *y)
{
    ck_assert_int_eq(x->t_us, y->t_us);
    ck_assert_str_eq(x->ifname, y->ifname);
    ck_assert_uint_eq(x->frame.id, y->frame.id);
    ck_assert_uint_eq(x->frame.len, y->frame.len);
    ck_assert_uint_eq(x->frame.flags, y->frame.flags);
    ck_assert_mem_eq(x->frame.data, y->frame.data, x->frame.len);
    ck_assert_uint_eq(x->fdf, y->fdf);
    ck_assert_uint_eq(x->len8_dlc, y->len8_dlc);
    ck_assert_int_eq(x->dir, y->dir);
}

static rr_candump_rec rec(int64_t t_us, const char *ifname, uint32_t id, uint8_t flags,
                          const char *hex)
{
    rr_candump_rec r;
    size_t i, n = strlen(hex);
    memset(&r, 0, sizeof(r));
    r.t_us = t_us;
    strcpy(r.ifname, ifname);
    r.frame.id = id;
    r.frame.flags = flags;
    for (i = 0; 2 * i < n; i++) {
        unsigned v = 0;
        ck_assert_int_eq(sscanf(hex + 2 * i, "%2x", &v), 1);
        r.frame.data[i] = (uint8_t)v;
    }
    r.frame.len = (uint8_t)(n / 2);
    return r;
}

/* format -> the expected text -> parse -> the same record */
static void check_form(const rr_candump_rec *r, const char *want)
{
    char buf[RR_CANDUMP_LINE_MAX];
    rr_candump_rec back;
    int n = rr_candump_format(r, buf, sizeof(buf));
    ck_assert_int_eq(n, (int)strlen(want));
    ck_assert_str_eq(buf, want);
    memset(&back, 0x55, sizeof(back));
    ck_assert_int_eq(rr_candump_parse(buf, (size_t)n, &back), RR_CANDUMP_FRAME);
    rec_eq(&back, r);
}

START_TEST(test_every_frame_form)
{
    rr_candump_rec r;
    r = rec(1436509052249713ll, "vcan0", 0x123, 0, "DEADBEEF");
    check_form(&r, "(1436509052.249713) vcan0 123#DEADBEEF");
    r = rec(0, "can0", 0x7FF, 0, "");
    check_form(&r, "(0000000000.000000) can0 7FF#");
    r = rec(1000001, "vcan0", 0x1ABCDEF, RR_CAN_FLAG_EFF, "0011223344556677");
    check_form(&r, "(0000000001.000001) vcan0 01ABCDEF#0011223344556677");
    r = rec(5, "vcan0", 0x123, RR_CAN_FLAG_RTR, "");
    check_form(&r, "(0000000000.000005) vcan0 123#R");
    r = rec(5, "vcan0", 0x123, RR_CAN_FLAG_RTR, "");
    r.frame.len = 5;
    check_form(&r, "(0000000000.000005) vcan0 123#R5");
    r = rec(5, "vcan0", 0x1FFFFFFF, RR_CAN_FLAG_RTR | RR_CAN_FLAG_EFF, "");
    r.frame.len = 8;
    check_form(&r, "(0000000000.000005) vcan0 1FFFFFFF#R8");
    r = rec(7, "vcan0", 0x4, RR_CAN_FLAG_ERR, "0004000000000000");
    check_form(&r, "(0000000000.000007) vcan0 20000004#0004000000000000");
    r = rec(7, "vcan0", 0x110, RR_CAN_FLAG_FD | RR_CAN_FLAG_BRS, "00112233445566778899AABBCCDDEEFF");
    check_form(&r, "(0000000000.000007) vcan0 110##100112233445566778899AABBCCDDEEFF");
    r.fdf = 1;
    check_form(&r, "(0000000000.000007) vcan0 110##500112233445566778899AABBCCDDEEFF");
    r = rec(7, "vcan0", 0x110, RR_CAN_FLAG_FD | RR_CAN_FLAG_ESI, "");
    check_form(&r, "(0000000000.000007) vcan0 110##2");
    r.fdf = 1;
    r.frame.flags = RR_CAN_FLAG_FD | RR_CAN_FLAG_ESI | RR_CAN_FLAG_BRS;
    check_form(&r, "(0000000000.000007) vcan0 110##7");
    r = rec(7, "vcan0", 0x12345678, RR_CAN_FLAG_FD | RR_CAN_FLAG_EFF, "0102030405060708090A0B0C");
    check_form(&r, "(0000000000.000007) vcan0 12345678##00102030405060708090A0B0C");
    r = rec(7, "vcan0", 0x123, 0, "1122334455667788");
    r.len8_dlc = 0xC;
    check_form(&r, "(0000000000.000007) vcan0 123#1122334455667788_C");
    r = rec(7, "vcan0", 0x100, 0, "11");
    r.dir = 'T';
    check_form(&r, "(0000000000.000007) vcan0 100#11 T");
    r.dir = 'R';
    check_form(&r, "(0000000000.000007) vcan0 100#11 R");
    r = rec(RR_CANDUMP_MAX_T_US, "longifname01234", 0x0, 0, "");
    check_form(&r, "(999999999999.999999) longifname01234 000#");
}
END_TEST

START_TEST(test_fd_lengths)
{
    static const unsigned ok[] = {0, 1, 7, 8, 12, 16, 20, 24, 32, 48, 64};
    static const unsigned bad[] = {9, 10, 11, 13, 17, 25, 33, 49, 63};
    char line[RR_CANDUMP_LINE_MAX];
    rr_candump_rec r;
    size_t i, k;
    for (i = 0; i < sizeof(ok) / sizeof(ok[0]) + sizeof(bad) / sizeof(bad[0]); i++) {
        int is_ok = i < sizeof(ok) / sizeof(ok[0]);
        unsigned n = is_ok ? ok[i] : bad[i - sizeof(ok) / sizeof(ok[0])];
        int len = snprintf(line, sizeof(line), "(1.000000) vcan0 110##1");
        for (k = 0; k < n; k++) {
            len += snprintf(line + len, sizeof(line) - (size_t)len, "%02X", (unsigned)k);
        }
        if (is_ok) {
            ck_assert_int_eq(rr_candump_parse(line, (size_t)len, &r), RR_CANDUMP_FRAME);
            ck_assert_uint_eq(r.frame.len, n);
        } else {
            ck_assert_int_eq(rr_candump_parse(line, (size_t)len, &r), RR_CAN_E_DLC);
            /* and the formatter refuses such a record */
            memset(&r, 0, sizeof(r));
            r.t_us = 1;
            strcpy(r.ifname, "vcan0");
            r.frame.id = 0x110;
            r.frame.flags = RR_CAN_FLAG_FD;
            r.frame.len = (uint8_t)n;
            ck_assert_int_eq(rr_candump_format(&r, line, sizeof(line)), RR_CAN_E_ARG);
        }
    }
}
END_TEST

START_TEST(test_canutils_log_byte_identical)
{
    FILE *fp = fopen(RADREG_CAN_TEST_DATA "/canutils.log", "r");
    char line[RR_CANDUMP_LINE_MAX], out[RR_CANDUMP_LINE_MAX];
    unsigned n = 0;
    ck_assert_msg(fp != NULL, "cannot open %s", RADREG_CAN_TEST_DATA "/canutils.log");
    while (fgets(line, sizeof(line), fp) != NULL) {
        rr_candump_rec r;
        size_t len = strlen(line);
        int st = rr_candump_parse(line, len, &r);
        ck_assert_msg(st == RR_CANDUMP_FRAME, "line %u: %s -> %d", n + 1, line, st);
        ck_assert_int_gt(rr_candump_format(&r, out, sizeof(out)), 0);
        line[strcspn(line, "\r\n")] = '\0';
        ck_assert_str_eq(out, line);
        n++;
    }
    fclose(fp);
    ck_assert_uint_eq(n, 24);
}
END_TEST

START_TEST(test_log_content)
{
    /* what the parser makes of some lines of the log, worked out by hand */
    static const char l1[] = "(1436509052.250005) vcan0 110##5F3FF00CA9A3B0000300706FEFFD08AC8\n";
    static const char l2[] = "(1436509052.250004) vcan0 20000004#0004000000000000";
    static const char l3[] = "(1436509052.249714) vcan0 12345678#0011223344556677\r\n";
    rr_candump_rec r;
    ck_assert_int_eq(rr_candump_parse(l1, strlen(l1), &r), RR_CANDUMP_FRAME);
    ck_assert_int_eq(r.t_us, 1436509052250005ll);
    ck_assert_str_eq(r.ifname, "vcan0");
    ck_assert_uint_eq(r.frame.id, 0x110);
    ck_assert_uint_eq(r.frame.flags, RR_CAN_FLAG_FD | RR_CAN_FLAG_BRS);
    ck_assert_uint_eq(r.fdf, 1);
    ck_assert_uint_eq(r.frame.len, 16);
    ck_assert_uint_eq(r.frame.data[0], 0xF3);
    ck_assert_uint_eq(r.frame.data[15], 0xC8);
    ck_assert_int_eq(rr_candump_parse(l2, strlen(l2), &r), RR_CANDUMP_FRAME);
    ck_assert_uint_eq(r.frame.flags, RR_CAN_FLAG_ERR);
    ck_assert_uint_eq(r.frame.id, 0x4);
    ck_assert_uint_eq(r.frame.len, 8);
    ck_assert_uint_eq(r.frame.data[1], 0x04);
    ck_assert_int_eq(rr_candump_parse(l3, strlen(l3), &r), RR_CANDUMP_FRAME);
    ck_assert_uint_eq(r.frame.flags, RR_CAN_FLAG_EFF);
    ck_assert_uint_eq(r.frame.id, 0x12345678);
    ck_assert_int_eq(r.dir, 0);
}
END_TEST

typedef struct bad_line {
    const char *line;
    int status;
} bad_line;

START_TEST(test_malformed_lines)
{
    static const bad_line cases[] = {
        {"", RR_CANDUMP_SKIP},
        {"\n", RR_CANDUMP_SKIP},
        {"\r\n", RR_CANDUMP_SKIP},
        {" \t ", RR_CANDUMP_SKIP},
        {"# a comment", RR_CANDUMP_SKIP},
        {"   # indented comment\r\n", RR_CANDUMP_SKIP},
        {"(1436509052.249713) vcan0 123#DE\r", RR_CANDUMP_FRAME},
        {"(999999999999.999999) vcan0 123#DE", RR_CANDUMP_FRAME},
        /* issue 9: accepted before the bound, then overflowed regd's timers */
        {"(9223372036853.999999) vcan0 123#DE", RR_CAN_E_TIMESTAMP},
        {"(1000000000000.000000) vcan0 123#DE", RR_CAN_E_TIMESTAMP},
        {"(0999999999999.999999) vcan0 123#DE", RR_CANDUMP_FRAME},
        {"1436509052.249713 vcan0 123#DE", RR_CAN_E_SYNTAX},
        {" (1436509052.249713) vcan0 123#DE", RR_CAN_E_SYNTAX},
        {"(1436509052.24971) vcan0 123#DE", RR_CAN_E_TIMESTAMP},
        {"(1436509052.2497131) vcan0 123#DE", RR_CAN_E_TIMESTAMP},
        {"(.249713) vcan0 123#DE", RR_CAN_E_TIMESTAMP},
        {"(1436509052) vcan0 123#DE", RR_CAN_E_TIMESTAMP},
        {"(1436509052.249713 vcan0 123#DE", RR_CAN_E_TIMESTAMP},
        {"(14365090a2.249713) vcan0 123#DE", RR_CAN_E_TIMESTAMP},
        {"(-1.000000) vcan0 123#DE", RR_CAN_E_TIMESTAMP},
        {"(+1.000000) vcan0 123#DE", RR_CAN_E_TIMESTAMP},
        {"(1.5e3.000000) vcan0 123#DE", RR_CAN_E_TIMESTAMP},
        {"(12345678901234.000000) vcan0 123#DE", RR_CAN_E_TIMESTAMP},
        {"(9223372036854.000000) vcan0 123#DE", RR_CAN_E_TIMESTAMP},
        {"(", RR_CAN_E_TIMESTAMP},
        {"(1436509052.249713)", RR_CAN_E_SYNTAX},
        {"(1436509052.249713)vcan0 123#DE", RR_CAN_E_SYNTAX},
        {"(1436509052.249713)  vcan0 123#DE", RR_CAN_E_IFNAME},
        {"(1436509052.249713) vcan0123456789ab 123#DE", RR_CAN_E_IFNAME},
        {"(1436509052.249713) vc\x01n0 123#DE", RR_CAN_E_IFNAME},
        {"(1436509052.249713) vc\xc3\xa9n0 123#DE", RR_CAN_E_IFNAME},
        {"(1436509052.249713) vcan0", RR_CAN_E_SYNTAX},
        {"(1436509052.249713) vcan0 ", RR_CAN_E_SYNTAX},
        {"(1436509052.249713) vcan0 123", RR_CAN_E_SYNTAX},
        {"(1436509052.249713) vcan0 #DE", RR_CAN_E_CANID},
        {"(1436509052.249713) vcan0 12#DE", RR_CAN_E_CANID},
        {"(1436509052.249713) vcan0 1234#DE", RR_CAN_E_CANID},
        {"(1436509052.249713) vcan0 123456789#DE", RR_CAN_E_CANID},
        {"(1436509052.249713) vcan0 800#DE", RR_CAN_E_CANID},
        {"(1436509052.249713) vcan0 12G#DE", RR_CAN_E_CANID},
        {"(1436509052.249713) vcan0 80000123#DE", RR_CAN_E_CANID},
        {"(1436509052.249713) vcan0 40000123#DE", RR_CAN_E_CANID},
        {"(1436509052.249713) vcan0 60000004#DE", RR_CAN_E_CANID},
        {"(1436509052.249713) vcan0 123#DEA", RR_CAN_E_DATA},
        {"(1436509052.249713) vcan0 123#DEXX", RR_CAN_E_DATA},
        {"(1436509052.249713) vcan0 123#DE.AD", RR_CAN_E_DATA},
        {"(1436509052.249713) vcan0 123#112233445566778899", RR_CAN_E_DLC},
        {"(1436509052.249713) vcan0 123#R9", RR_CAN_E_SYNTAX},
        {"(1436509052.249713) vcan0 123#R55", RR_CAN_E_SYNTAX},
        {"(1436509052.249713) vcan0 123#RA", RR_CAN_E_SYNTAX},
        {"(1436509052.249713) vcan0 20000004#R", RR_CAN_E_SYNTAX},
        {"(1436509052.249713) vcan0 20000004##100", RR_CAN_E_SYNTAX},
        {"(1436509052.249713) vcan0 123##", RR_CAN_E_DATA},
        {"(1436509052.249713) vcan0 123##8DE", RR_CAN_E_DATA},
        {"(1436509052.249713) vcan0 123##G", RR_CAN_E_DATA},
        {"(1436509052.249713) vcan0 123##1DEA", RR_CAN_E_DATA},
        {"(1436509052.249713) vcan0 123##1001122334455667788", RR_CAN_E_DLC},
        {"(1436509052.249713) vcan0 123###1", RR_CAN_E_DATA},
        {"(1436509052.249713) vcan0 123#11223344_C", RR_CAN_E_DATA},
        {"(1436509052.249713) vcan0 123#1122334455667788_8", RR_CAN_E_DATA},
        {"(1436509052.249713) vcan0 123#1122334455667788_", RR_CAN_E_DATA},
        {"(1436509052.249713) vcan0 123#1122334455667788_G", RR_CAN_E_DATA},
        {"(1436509052.249713) vcan0 123#DE X", RR_CAN_E_SYNTAX},
        {"(1436509052.249713) vcan0 123#DE RT", RR_CAN_E_SYNTAX},
        {"(1436509052.249713) vcan0 123#DE R extra", RR_CAN_E_SYNTAX},
        {"(1436509052.249713) vcan0 123#DE ", RR_CAN_E_SYNTAX},
        {"(1436509052.249713) vcan0 123#DE\t", RR_CAN_E_DATA},
        {"(1436509052.249713) vcan0 123#DE\n\n", RR_CAN_E_DATA},
    };
    size_t i;
    for (i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
        rr_candump_rec r;
        int st;
        memset(&r, 0x66, sizeof(r));
        st = rr_candump_parse(cases[i].line, strlen(cases[i].line), &r);
        ck_assert_msg(st == cases[i].status, "\"%s\": got %d (%s), want %d (%s)", cases[i].line, st,
                      rr_can_status_str(st), cases[i].status, rr_can_status_str(cases[i].status));
    }
}
END_TEST

START_TEST(test_parse_edges)
{
    static const char with_nul[] = "(1.000000) vcan0 123#DE\0AD";
    rr_candump_rec r, sentinel;
    memset(&sentinel, 0x66, sizeof(sentinel));
    r = sentinel;
    /* a NUL inside the given length is a syntax error, not a shorter line */
    ck_assert_int_eq(rr_candump_parse(with_nul, sizeof(with_nul) - 1, &r), RR_CAN_E_SYNTAX);
    /* only `len` bytes are read: the same buffer, cut before the NUL, parses */
    ck_assert_int_eq(rr_candump_parse(with_nul, 23, &r), RR_CANDUMP_FRAME);
    ck_assert_uint_eq(r.frame.len, 1);
    /* lower-case hex is accepted and normalised; R0 is the same as R */
    r = sentinel;
    ck_assert_int_eq(rr_candump_parse("(1.000000) vcan0 1ab#deadbeef", 29, &r), RR_CANDUMP_FRAME);
    ck_assert_uint_eq(r.frame.id, 0x1AB);
    ck_assert_uint_eq(r.frame.data[3], 0xEF);
    ck_assert_int_eq(rr_candump_parse("(1.000000) vcan0 123#r0", 23, &r), RR_CANDUMP_FRAME);
    ck_assert_uint_eq(r.frame.flags, RR_CAN_FLAG_RTR);
    ck_assert_uint_eq(r.frame.len, 0);
    /* a short seconds field */
    ck_assert_int_eq(rr_candump_parse("(1.000002) vcan0 123#", 21, &r), RR_CANDUMP_FRAME);
    ck_assert_int_eq(r.t_us, 1000002);
    /* arguments; output untouched on errors and skips */
    r = sentinel;
    ck_assert_int_eq(rr_candump_parse(NULL, 0, &r), RR_CANDUMP_SKIP);
    ck_assert_int_eq(rr_candump_parse(NULL, 5, &r), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_candump_parse("x", 1, NULL), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_candump_parse("(1.000000) vcan0 123#DEA", 24, &r), RR_CAN_E_DATA);
    ck_assert_int_eq(rr_candump_parse("# c", 3, &r), RR_CANDUMP_SKIP);
    ck_assert_mem_eq(&r, &sentinel, sizeof(r));
}
END_TEST

START_TEST(test_format_space)
{
    rr_candump_rec r = rec(1436509052249713ll, "vcan0", 0x123, 0, "DEADBEEF");
    const char *want = "(1436509052.249713) vcan0 123#DEADBEEF";
    char buf[64];
    size_t n = strlen(want), size;
    for (size = 0; size <= n; size++) {
        memset(buf, 'x', sizeof(buf));
        ck_assert_int_eq(rr_candump_format(&r, buf, size), RR_CAN_E_SPACE);
        if (size > 0) {
            ck_assert_int_eq(buf[0], '\0');
        }
        ck_assert_int_eq(buf[size], 'x'); /* nothing written beyond size */
    }
    ck_assert_int_eq(rr_candump_format(&r, buf, n + 1), (int)n);
    ck_assert_str_eq(buf, want);
}
END_TEST

START_TEST(test_format_rejects_invalid_records)
{
    rr_candump_rec good = rec(1, "vcan0", 0x123, 0, "11"), r;
    char buf[RR_CANDUMP_LINE_MAX];
    ck_assert_int_gt(rr_candump_format(&good, buf, sizeof(buf)), 0);
#define BAD(stmt)                                                              \
    do {                                                                       \
        r = good;                                                              \
        stmt;                                                                  \
        ck_assert_int_eq(rr_candump_format(&r, buf, sizeof(buf)), RR_CAN_E_ARG); \
    } while (0)
    BAD(r.t_us = -1);
    BAD(r.t_us = RR_CANDUMP_MAX_T_US + 1);
    BAD(r.ifname[0] = '\0');
    BAD(memset(r.ifname, 'a', sizeof(r.ifname)));
    BAD(r.ifname[1] = ' ');
    BAD(r.frame.id = 0x800);
    BAD((r.frame.flags = RR_CAN_FLAG_EFF, r.frame.id = 0x20000000));
    BAD((r.frame.flags = RR_CAN_FLAG_ERR, r.frame.id = 0x20000000));
    BAD(r.frame.flags = RR_CAN_FLAG_ERR | RR_CAN_FLAG_EFF);
    BAD(r.frame.flags = RR_CAN_FLAG_ERR | RR_CAN_FLAG_RTR);
    BAD(r.frame.flags = RR_CAN_FLAG_ERR | RR_CAN_FLAG_FD);
    BAD(r.frame.flags = RR_CAN_FLAG_RTR | RR_CAN_FLAG_FD);
    BAD(r.frame.flags = RR_CAN_FLAG_BRS);
    BAD(r.frame.flags = RR_CAN_FLAG_ESI);
    BAD(r.frame.flags = 0x40);
    BAD(r.frame.len = 9);
    BAD((r.frame.flags = RR_CAN_FLAG_RTR, r.frame.len = 9));
    BAD(r.fdf = 1);
    BAD((r.frame.flags = RR_CAN_FLAG_FD, r.fdf = 2));
    BAD(r.len8_dlc = 9); /* only with 8 bytes */
    BAD((r.frame.len = 8, r.len8_dlc = 8));
    BAD((r.frame.len = 8, r.len8_dlc = 16));
    BAD((r.frame.len = 8, r.frame.flags = RR_CAN_FLAG_FD, r.len8_dlc = 9));
    BAD(r.dir = 'X');
#undef BAD
    ck_assert_int_eq(rr_candump_format(NULL, buf, sizeof(buf)), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_candump_format(&good, NULL, sizeof(buf)), RR_CAN_E_ARG);
}
END_TEST

START_TEST(test_reader)
{
    FILE *fp = tmpfile();
    rr_candump_reader rd;
    rr_candump_rec r;
    char buf[64];
    int i;
    ck_assert_ptr_nonnull(fp);
    fputs("# header comment\n", fp);
    fputs("\n", fp);
    fputs("(1.000000) vcan0 123#01\r\n", fp);                        /* line 3 */
    fputs("(1.000001) vcan0 123#0G\n", fp);                          /* line 4: bad */
    for (i = 0; i < 100; i++) {                                      /* line 5: too long */
        fputc('#', fp);
    }
    fputc('\n', fp);
    fputs("(1.000002) vcan0 12", fp);                                /* line 6 */
    fputc('\0', fp);                                                 /* a NUL byte */
    fputs("3#02\n", fp);
    fputs("(1.000003) vcan0 123#03", fp);                            /* line 7, no newline */
    rewind(fp);
    ck_assert_int_eq(rr_candump_reader_init(&rd, fp), RR_CAN_OK);
    ck_assert_int_eq(rr_candump_read(&rd, buf, sizeof(buf), &r), RR_CANDUMP_FRAME);
    ck_assert_uint_eq(rd.line_no, 3);
    ck_assert_uint_eq(r.frame.data[0], 1);
    ck_assert_str_eq(buf, "(1.000000) vcan0 123#01\r");
    ck_assert_int_eq(rr_candump_read(&rd, buf, sizeof(buf), &r), RR_CAN_E_DATA);
    ck_assert_uint_eq(rd.line_no, 4);
    ck_assert_int_eq(rr_candump_read(&rd, buf, sizeof(buf), &r), RR_CAN_E_TOOLONG);
    ck_assert_uint_eq(rd.line_no, 5);
    ck_assert_int_eq(rr_candump_read(&rd, buf, sizeof(buf), &r), RR_CAN_E_SYNTAX);
    ck_assert_uint_eq(rd.line_no, 6);
    ck_assert_int_eq(rr_candump_read(&rd, buf, sizeof(buf), &r), RR_CANDUMP_FRAME);
    ck_assert_uint_eq(rd.line_no, 7);
    ck_assert_uint_eq(r.frame.data[0], 3);
    ck_assert_int_eq(rr_candump_read(&rd, buf, sizeof(buf), &r), RR_CANDUMP_EOF);
    ck_assert_int_eq(rr_candump_read(&rd, buf, sizeof(buf), &r), RR_CANDUMP_EOF);
    ck_assert_int_eq(rr_candump_read(&rd, buf, 1, &r), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_candump_read(NULL, buf, sizeof(buf), &r), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_candump_reader_init(&rd, NULL), RR_CAN_E_ARG);
    fclose(fp);
}
END_TEST

START_TEST(test_reader_exact_fit)
{
    /* a line of exactly size-1 characters fits; one more does not */
    FILE *fp = tmpfile();
    rr_candump_reader rd;
    rr_candump_rec r;
    const char *line = "(1.000000) vcan0 123#0102";
    char buf[32];
    size_t n = strlen(line);
    ck_assert_ptr_nonnull(fp);
    fprintf(fp, "%s\n%s3\n", line, line);
    rewind(fp);
    ck_assert_int_eq(rr_candump_reader_init(&rd, fp), RR_CAN_OK);
    ck_assert_int_eq(rr_candump_read(&rd, buf, n + 1, &r), RR_CANDUMP_FRAME);
    ck_assert_int_eq(rr_candump_read(&rd, buf, n + 1, &r), RR_CAN_E_TOOLONG);
    ck_assert_int_eq(rr_candump_read(&rd, buf, n + 1, &r), RR_CANDUMP_EOF);
    fclose(fp);
}
END_TEST

START_TEST(test_writer_round_trip)
{
    FILE *fp = tmpfile();
    rr_candump_reader rd;
    rr_candump_rec in[3], r;
    char buf[RR_CANDUMP_LINE_MAX];
    int i;
    in[0] = rec(10, "vcan0", 0x100, 0, "0102030405060708");
    in[1] = rec(20, "can1", 0x113, RR_CAN_FLAG_FD | RR_CAN_FLAG_BRS, "00112233445566778899AABBCCDDEEFF");
    in[2] = rec(30, "vcan0", 0x7, RR_CAN_FLAG_ERR, "0000000000000000");
    ck_assert_ptr_nonnull(fp);
    for (i = 0; i < 3; i++) {
        int n = rr_candump_write(fp, &in[i]);
        ck_assert_int_eq(n, rr_candump_format(&in[i], buf, sizeof(buf)) + 1);
    }
    r = in[0];
    r.t_us = -5;
    ck_assert_int_eq(rr_candump_write(fp, &r), RR_CAN_E_ARG);
    ck_assert_int_eq(rr_candump_write(NULL, &in[0]), RR_CAN_E_ARG);
    rewind(fp);
    ck_assert_int_eq(rr_candump_reader_init(&rd, fp), RR_CAN_OK);
    for (i = 0; i < 3; i++) {
        ck_assert_int_eq(rr_candump_read(&rd, buf, sizeof(buf), &r), RR_CANDUMP_FRAME);
        rec_eq(&r, &in[i]);
    }
    ck_assert_int_eq(rr_candump_read(&rd, buf, sizeof(buf), &r), RR_CANDUMP_EOF);
    fclose(fp);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("can_candump");
    TCase *tc = tcase_create("line");
    tcase_add_test(tc, test_every_frame_form);
    tcase_add_test(tc, test_fd_lengths);
    tcase_add_test(tc, test_canutils_log_byte_identical);
    tcase_add_test(tc, test_log_content);
    tcase_add_test(tc, test_malformed_lines);
    tcase_add_test(tc, test_parse_edges);
    tcase_add_test(tc, test_format_space);
    tcase_add_test(tc, test_format_rejects_invalid_records);
    suite_add_tcase(s, tc);
    tc = tcase_create("stdio");
    tcase_add_test(tc, test_reader);
    tcase_add_test(tc, test_reader_exact_fit);
    tcase_add_test(tc, test_writer_round_trip);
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
