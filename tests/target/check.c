/* The runner behind tests/target/check.h: static tables (no allocation),
 * setjmp/longjmp to leave a failed test case, results on stdout through
 * semihosting. */
#include "check.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#define RR_CK_MAX_TESTS 256
#define RR_CK_MAX_TCASES 32
#define RR_CK_MAX_SUITES 8

typedef struct rr_ck_entry {
    const TTest *test;
    int start, end;
} rr_ck_entry;

struct TCase {
    const char *name;
    SFun setup, teardown;
    unsigned first, count;
};
struct Suite {
    const char *name;
    TCase *tcase[RR_CK_MAX_TCASES];
    unsigned n_tcase;
};
struct SRunner {
    Suite *suite[RR_CK_MAX_SUITES];
    unsigned n_suite;
    int failed, run;
};

static rr_ck_entry entries[RR_CK_MAX_TESTS];
static unsigned n_entries;
static TCase tcases[RR_CK_MAX_TCASES];
static unsigned n_tcases;
static Suite suites[RR_CK_MAX_SUITES];
static unsigned n_suites;
static SRunner runner;
static jmp_buf on_failure;

static void too_many(const char *what)
{
    printf("check shim: too many %s\n", what);
    fflush(stdout);
    _Exit(98);
}

Suite *suite_create(const char *name)
{
    if (n_suites == RR_CK_MAX_SUITES) {
        too_many("suites");
    }
    suites[n_suites].name = name;
    return &suites[n_suites++];
}

TCase *tcase_create(const char *name)
{
    TCase *tc;
    if (n_tcases == RR_CK_MAX_TCASES) {
        too_many("test cases");
    }
    tc = &tcases[n_tcases++];
    tc->name = name;
    tc->first = n_entries;
    return tc;
}

void suite_add_tcase(Suite *s, TCase *tc)
{
    if (s->n_tcase == RR_CK_MAX_TCASES) {
        too_many("test cases in a suite");
    }
    s->tcase[s->n_tcase++] = tc;
}

void rr_ck_add(TCase *tc, const TTest *t, int start, int end)
{
    /* tests are added to the newest test case (as every test here does) */
    if (n_entries == RR_CK_MAX_TESTS || tc->first + tc->count != n_entries) {
        too_many("tests, or tests added to an older test case");
    }
    entries[n_entries].test = t;
    entries[n_entries].start = start;
    entries[n_entries].end = end;
    n_entries++;
    tc->count++;
}

void tcase_add_checked_fixture(TCase *tc, SFun setup, SFun teardown)
{
    tc->setup = setup;
    tc->teardown = teardown;
}

void tcase_set_timeout(TCase *tc, double seconds)
{
    (void)tc;
    (void)seconds;
}

SRunner *srunner_create(Suite *s)
{
    runner.n_suite = 0;
    runner.failed = runner.run = 0;
    srunner_add_suite(&runner, s);
    return &runner;
}

void srunner_add_suite(SRunner *sr, Suite *s)
{
    if (sr->n_suite == RR_CK_MAX_SUITES) {
        too_many("suites in a runner");
    }
    sr->suite[sr->n_suite++] = s;
}

void rr_ck_fail(const char *file, int line, const char *expr, const char *fmt, ...)
{
    va_list ap;
    printf("%s:%d: ", file, line);
    if (expr != NULL) {
        printf("Assertion '%s' failed: ", expr);
    }
    va_start(ap, fmt);
    vprintf(fmt, ap);
    va_end(ap);
    printf("\n");
    longjmp(on_failure, 1);
}

static void run_one(SRunner *sr, const TCase *tc, const rr_ck_entry *e, int i)
{
    /* volatile: read after longjmp */
    volatile int failed = 0;
    if (setjmp(on_failure) == 0) {
        if (tc->setup) {
            tc->setup();
        }
        e->test->fn(i);
    } else {
        failed = 1;
    }
    if (tc->teardown) {
        tc->teardown();
    }
    sr->run++;
    if (failed) {
        sr->failed++;
        printf("FAIL %s:%s:%d\n", tc->name, e->test->name, i);
    }
}

void srunner_run_all(SRunner *sr, enum print_output mode)
{
    unsigned s, t, k;
    for (s = 0; s < sr->n_suite; ++s) {
        const Suite *su = sr->suite[s];
        for (t = 0; t < su->n_tcase; ++t) {
            const TCase *tc = su->tcase[t];
            for (k = 0; k < tc->count; ++k) {
                const rr_ck_entry *e = &entries[tc->first + k];
                int i;
                for (i = e->start; i < e->end; ++i) {
                    run_one(sr, tc, e, i);
                }
            }
        }
        if (mode != CK_SILENT) {
            printf("%s: %d%%: Checks: %d, Failures: %d\n", su->name,
                   sr->run ? 100 * (sr->run - sr->failed) / sr->run : 100, sr->run, sr->failed);
        }
    }
    fflush(stdout);
}

int srunner_ntests_failed(SRunner *sr)
{
    return sr->failed;
}

void srunner_free(SRunner *sr)
{
    (void)sr;
}
