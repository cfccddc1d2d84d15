/*
 * A bare-metal stand-in for the subset of the Check unit-test API that the
 * core's and the codec's tests use (tests/core, tests/can), so that the same
 * test cases run on the Cortex-M targets under QEMU (Check itself needs
 * fork() or at least an OS). Found before the real <check.h> by include
 * order (tests/target/CMakeLists.txt).
 *
 * Semantics follow Check in CK_FORK=no mode: a failed assertion prints
 * "file:line: message", ends the test case (longjmp) and counts it as
 * failed; the runner goes on with the next test. Timeouts are not enforced
 * (ctest's TIMEOUT bounds the QEMU run instead).
 */
#ifndef RADREG_TARGET_CHECK_H
#define RADREG_TARGET_CHECK_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

enum print_output { CK_SILENT, CK_MINIMAL, CK_NORMAL, CK_VERBOSE };

typedef void (*rr_ck_fn)(int _i);
typedef struct TTest {
    const char *name;
    rr_ck_fn fn;
} TTest;
typedef void (*SFun)(void);
typedef struct TCase TCase;
typedef struct Suite Suite;
typedef struct SRunner SRunner;

#define START_TEST(tname)                                                   \
    static void tname##_fn(int _i __attribute__((unused)));                 \
    static const TTest tname##_ttest = {#tname, tname##_fn};                \
    static const TTest *tname = &tname##_ttest;                             \
    static void tname##_fn(int _i __attribute__((unused)))
#define END_TEST

Suite *suite_create(const char *name);
TCase *tcase_create(const char *name);
void suite_add_tcase(Suite *s, TCase *tc);
void rr_ck_add(TCase *tc, const TTest *t, int start, int end);
#define tcase_add_test(tc, t) rr_ck_add((tc), (t), 0, 1)
#define tcase_add_loop_test(tc, t, s, e) rr_ck_add((tc), (t), (s), (e))
void tcase_add_checked_fixture(TCase *tc, SFun setup, SFun teardown);
void tcase_set_timeout(TCase *tc, double seconds);
SRunner *srunner_create(Suite *s);
void srunner_add_suite(SRunner *sr, Suite *s);
void srunner_run_all(SRunner *sr, enum print_output mode);
int srunner_ntests_failed(SRunner *sr);
void srunner_free(SRunner *sr);

/* Failure: prints and leaves the test case; never returns. */
void rr_ck_fail(const char *file, int line, const char *expr, const char *fmt, ...)
    __attribute__((noreturn, format(printf, 4, 5)));

#define ck_assert_msg(expr, ...) \
    ((expr) ? (void)0 : rr_ck_fail(__FILE__, __LINE__, #expr, __VA_ARGS__))
#define ck_assert(expr) ck_assert_msg(expr, "%s", "")
#define ck_abort_msg(...) rr_ck_fail(__FILE__, __LINE__, NULL, __VA_ARGS__)

#define rr_ck_cmp(type, fmt, cast, X, OP, Y)                                              \
    do {                                                                                  \
        type rr_ck_x = (X), rr_ck_y = (Y);                                                \
        ck_assert_msg(rr_ck_x OP rr_ck_y, "%s == " fmt ", %s == " fmt, #X, (cast)rr_ck_x, \
                      #Y, (cast)rr_ck_y);                                                 \
    } while (0)
#define ck_assert_int_eq(X, Y) rr_ck_cmp(intmax_t, "%lld", long long, X, ==, Y)
#define ck_assert_int_ne(X, Y) rr_ck_cmp(intmax_t, "%lld", long long, X, !=, Y)
#define ck_assert_int_lt(X, Y) rr_ck_cmp(intmax_t, "%lld", long long, X, <, Y)
#define ck_assert_int_le(X, Y) rr_ck_cmp(intmax_t, "%lld", long long, X, <=, Y)
#define ck_assert_int_gt(X, Y) rr_ck_cmp(intmax_t, "%lld", long long, X, >, Y)
#define ck_assert_int_ge(X, Y) rr_ck_cmp(intmax_t, "%lld", long long, X, >=, Y)
#define ck_assert_uint_eq(X, Y) rr_ck_cmp(uintmax_t, "%llu", unsigned long long, X, ==, Y)
#define ck_assert_uint_ne(X, Y) rr_ck_cmp(uintmax_t, "%llu", unsigned long long, X, !=, Y)
#define ck_assert_uint_lt(X, Y) rr_ck_cmp(uintmax_t, "%llu", unsigned long long, X, <, Y)
#define ck_assert_uint_le(X, Y) rr_ck_cmp(uintmax_t, "%llu", unsigned long long, X, <=, Y)
#define ck_assert_uint_gt(X, Y) rr_ck_cmp(uintmax_t, "%llu", unsigned long long, X, >, Y)
#define ck_assert_uint_ge(X, Y) rr_ck_cmp(uintmax_t, "%llu", unsigned long long, X, >=, Y)
#define ck_assert_ptr_eq(X, Y) rr_ck_cmp(const void *, "%p", const void *, X, ==, Y)
#define ck_assert_ptr_ne(X, Y) rr_ck_cmp(const void *, "%p", const void *, X, !=, Y)
#define ck_assert_ptr_null(X) ck_assert_msg((X) == NULL, "%s is not NULL", #X)
#define ck_assert_ptr_nonnull(X) ck_assert_msg((X) != NULL, "%s is NULL", #X)
/* as Check: |X - Y| < T */
#define ck_assert_double_eq_tol(X, Y, T)                                                     \
    do {                                                                                     \
        double rr_ck_x = (double)(X), rr_ck_y = (double)(Y), rr_ck_t = (double)(T);          \
        double rr_ck_d = rr_ck_x > rr_ck_y ? rr_ck_x - rr_ck_y : rr_ck_y - rr_ck_x;          \
        ck_assert_msg(rr_ck_d < rr_ck_t, "%s == %.17g, %s == %.17g, tolerance %g", #X,       \
                      rr_ck_x, #Y, rr_ck_y, rr_ck_t);                                        \
    } while (0)
#define ck_assert_str_eq(X, Y)                                                               \
    do {                                                                                     \
        const char *rr_ck_x = (X), *rr_ck_y = (Y);                                           \
        ck_assert_msg(rr_ck_x != NULL && rr_ck_y != NULL && strcmp(rr_ck_x, rr_ck_y) == 0,   \
                      "%s == \"%s\", %s == \"%s\"", #X, rr_ck_x ? rr_ck_x : "(null)", #Y,    \
                      rr_ck_y ? rr_ck_y : "(null)");                                         \
    } while (0)
#define ck_assert_str_ne(X, Y)                                                               \
    do {                                                                                     \
        const char *rr_ck_x = (X), *rr_ck_y = (Y);                                           \
        ck_assert_msg(rr_ck_x != NULL && rr_ck_y != NULL && strcmp(rr_ck_x, rr_ck_y) != 0,   \
                      "%s == \"%s\", %s == \"%s\"", #X, rr_ck_x ? rr_ck_x : "(null)", #Y,    \
                      rr_ck_y ? rr_ck_y : "(null)");                                         \
    } while (0)
#define ck_assert_mem_eq(X, Y, L)                                                            \
    ck_assert_msg(memcmp((X), (Y), (L)) == 0, "%s and %s differ in their first %lu bytes",   \
                  #X, #Y, (unsigned long)(L))

#endif
