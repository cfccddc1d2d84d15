/* A test case that must fail: proves a failed assertion under the Check
 * stand-in gives a failing exit status through QEMU (target_check_fails,
 * WILL_FAIL), so the on-target suites can fail at all. */
#include <check.h>
#include <stdlib.h>

START_TEST(one_is_two)
{
    ck_assert_int_eq(1, 2);
}
END_TEST

START_TEST(passes)
{
    ck_assert_int_eq(2, 2);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("must_fail");
    TCase *tc = tcase_create("core");
    SRunner *sr;
    int failed;
    tcase_add_test(tc, passes);
    tcase_add_test(tc, one_is_two);
    suite_add_tcase(s, tc);
    sr = srunner_create(s);
    srunner_run_all(sr, CK_NORMAL);
    failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed == 1 ? EXIT_FAILURE : EXIT_SUCCESS; /* exactly the one failure */
}
