/*
 * SocketCAN driver, the parts that need no CAN in the kernel: frame
 * conversion against the kernel's struct layout, error-frame classification
 * on synthetic frames (values from <linux/can/error.h>), argument checks.
 * The parts that need real interfaces are in test_socketcan_vcan.c.
 */
#define _GNU_SOURCE 1

#include <check.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include <linux/can.h>
#include <linux/can/error.h>

#include "radreg/socketcan.h"

static rr_can_frame frame(uint32_t id, uint8_t flags, uint8_t len)
{
    rr_can_frame f;
    unsigned i;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.flags = flags;
    f.len = len;
    for (i = 0; i < len; ++i) {
        f.data[i] = (uint8_t)(0xA0u + i);
    }
    return f;
}

/* ------------------------------------------------------------ conversion */

START_TEST(to_linux_classic_standard)
{
    rr_can_frame f = frame(0x123, 0, 3);
    struct canfd_frame k;
    ck_assert_int_eq(rr_sc_frame_to_linux(&f, &k), (int)sizeof(struct can_frame));
    ck_assert_uint_eq(k.can_id, 0x123u);
    ck_assert_uint_eq(k.len, 3);
    ck_assert_uint_eq(k.data[0], 0xA0);
    ck_assert_uint_eq(k.data[2], 0xA2);
    ck_assert_uint_eq(k.data[3], 0); /* the rest is cleared */
}
END_TEST

START_TEST(to_linux_extended_remote)
{
    rr_can_frame f = frame(0x1ABCDEF0, RR_CAN_FLAG_EFF | RR_CAN_FLAG_RTR, 4);
    struct canfd_frame k;
    ck_assert_int_eq(rr_sc_frame_to_linux(&f, &k), (int)CAN_MTU);
    ck_assert_uint_eq(k.can_id, 0x1ABCDEF0u | CAN_EFF_FLAG | CAN_RTR_FLAG);
    ck_assert_uint_eq(k.len, 4);
    ck_assert_uint_eq(k.data[0], 0); /* a remote frame carries no data */
}
END_TEST

START_TEST(to_linux_fd)
{
    rr_can_frame f = frame(0x7FF, RR_CAN_FLAG_FD | RR_CAN_FLAG_BRS | RR_CAN_FLAG_ESI, 64);
    struct canfd_frame k;
    ck_assert_int_eq(rr_sc_frame_to_linux(&f, &k), (int)sizeof(struct canfd_frame));
    ck_assert_uint_eq(k.can_id, 0x7FFu);
    ck_assert_uint_eq(k.len, 64);
    ck_assert_uint_eq(k.flags, CANFD_BRS | CANFD_ESI);
    ck_assert_uint_eq(k.data[63], (uint8_t)(0xA0u + 63u));
}
END_TEST

START_TEST(to_linux_error_frame)
{
    rr_can_frame f = frame(CAN_ERR_BUSOFF, RR_CAN_FLAG_ERR, 8);
    struct canfd_frame k;
    ck_assert_int_eq(rr_sc_frame_to_linux(&f, &k), (int)CAN_MTU);
    ck_assert_uint_eq(k.can_id, CAN_ERR_FLAG | CAN_ERR_BUSOFF);
    ck_assert_uint_eq(k.len, CAN_ERR_DLC);
}
END_TEST

START_TEST(to_linux_rejects_invalid)
{
    struct canfd_frame k;
    rr_can_frame f;
    f = frame(0x800, 0, 1); /* 12 bits in a standard id */
    ck_assert_int_eq(rr_sc_frame_to_linux(&f, &k), RR_SC_E_FRAME);
    f = frame(0x20000000, RR_CAN_FLAG_EFF, 1); /* 30 bits */
    ck_assert_int_eq(rr_sc_frame_to_linux(&f, &k), RR_SC_E_FRAME);
    f = frame(0x10, 0, 9); /* classic payload > 8 */
    ck_assert_int_eq(rr_sc_frame_to_linux(&f, &k), RR_SC_E_FRAME);
    f = frame(0x10, RR_CAN_FLAG_FD, 13); /* not a CAN FD length */
    ck_assert_int_eq(rr_sc_frame_to_linux(&f, &k), RR_SC_E_FRAME);
    f = frame(0x10, RR_CAN_FLAG_FD | RR_CAN_FLAG_RTR, 8); /* FD has no remote frames */
    ck_assert_int_eq(rr_sc_frame_to_linux(&f, &k), RR_SC_E_FRAME);
    f = frame(0x10, RR_CAN_FLAG_BRS, 8); /* BRS without FD */
    ck_assert_int_eq(rr_sc_frame_to_linux(&f, &k), RR_SC_E_FRAME);
    f = frame(CAN_ERR_BUSOFF, RR_CAN_FLAG_ERR, 7); /* error frames are 8 bytes */
    ck_assert_int_eq(rr_sc_frame_to_linux(&f, &k), RR_SC_E_FRAME);
    ck_assert_int_eq(rr_sc_frame_to_linux(NULL, &k), RR_SC_E_ARG);
    ck_assert_int_eq(rr_sc_frame_to_linux(&f, NULL), RR_SC_E_ARG);
}
END_TEST

START_TEST(from_linux_classic_and_fd)
{
    struct canfd_frame k;
    rr_can_frame f;
    memset(&k, 0, sizeof k);
    k.can_id = 0x18DAF110u | CAN_EFF_FLAG;
    k.len = 8;
    k.data[7] = 0x77;
    ck_assert_int_eq(rr_sc_frame_from_linux(&k, CAN_MTU, &f), RR_SC_OK);
    ck_assert_uint_eq(f.id, 0x18DAF110u);
    ck_assert_uint_eq(f.flags, RR_CAN_FLAG_EFF);
    ck_assert_uint_eq(f.len, 8);
    ck_assert_uint_eq(f.data[7], 0x77);

    memset(&k, 0, sizeof k);
    k.can_id = 0x321;
    k.len = 48;
    k.flags = CANFD_BRS;
    k.data[47] = 0x55;
    ck_assert_int_eq(rr_sc_frame_from_linux(&k, CANFD_MTU, &f), RR_SC_OK);
    ck_assert_uint_eq(f.id, 0x321);
    ck_assert_uint_eq(f.flags, RR_CAN_FLAG_FD | RR_CAN_FLAG_BRS);
    ck_assert_uint_eq(f.len, 48);
    ck_assert_uint_eq(f.data[47], 0x55);

    memset(&k, 0, sizeof k);
    k.can_id = 0x42 | CAN_RTR_FLAG;
    k.len = 2;
    ck_assert_int_eq(rr_sc_frame_from_linux(&k, CAN_MTU, &f), RR_SC_OK);
    ck_assert_uint_eq(f.flags, RR_CAN_FLAG_RTR);
    ck_assert_uint_eq(f.len, 2);

    memset(&k, 0, sizeof k);
    k.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL;
    k.len = CAN_ERR_DLC;
    k.data[1] = CAN_ERR_CRTL_RX_PASSIVE;
    ck_assert_int_eq(rr_sc_frame_from_linux(&k, CAN_MTU, &f), RR_SC_OK);
    ck_assert_uint_eq(f.flags, RR_CAN_FLAG_ERR);
    ck_assert_uint_eq(f.id, CAN_ERR_CRTL);
    ck_assert_uint_eq(f.data[1], CAN_ERR_CRTL_RX_PASSIVE);
}
END_TEST

START_TEST(from_linux_rounds_fd_length_up)
{
    struct canfd_frame k;
    rr_can_frame f;
    unsigned i;
    memset(&k, 0, sizeof k);
    k.can_id = 0x1;
    k.len = 13; /* a sender may write it; a controller sends DLC 10 = 16 bytes */
    for (i = 0; i < 13u; ++i) {
        k.data[i] = 0xEE;
    }
    k.data[13] = 0x99; /* beyond len: must not leak into the frame */
    ck_assert_int_eq(rr_sc_frame_from_linux(&k, CANFD_MTU, &f), RR_SC_OK);
    ck_assert_uint_eq(f.len, 16);
    ck_assert_uint_eq(f.data[12], 0xEE);
    ck_assert_uint_eq(f.data[13], 0);
    ck_assert_uint_eq(f.data[15], 0);
}
END_TEST

START_TEST(from_linux_rejects_invalid)
{
    struct canfd_frame k;
    rr_can_frame f;
    memset(&k, 0, sizeof k);
    k.len = 9;
    ck_assert_int_eq(rr_sc_frame_from_linux(&k, CAN_MTU, &f), RR_SC_E_FRAME);
    k.len = 65;
    ck_assert_int_eq(rr_sc_frame_from_linux(&k, CANFD_MTU, &f), RR_SC_E_FRAME);
    k.len = 1;
    ck_assert_int_eq(rr_sc_frame_from_linux(&k, 15, &f), RR_SC_E_FRAME);
    ck_assert_int_eq(rr_sc_frame_from_linux(&k, 0, &f), RR_SC_E_FRAME);
    ck_assert_int_eq(rr_sc_frame_from_linux(NULL, CAN_MTU, &f), RR_SC_E_ARG);
    ck_assert_int_eq(rr_sc_frame_from_linux(&k, CAN_MTU, NULL), RR_SC_E_ARG);
}
END_TEST

START_TEST(round_trip_every_fd_length)
{
    static const uint8_t lens[] = {0, 1, 7, 8, 12, 16, 20, 24, 32, 48, 64};
    unsigned i;
    for (i = 0; i < sizeof lens; ++i) {
        rr_can_frame a = frame(0x1234567, RR_CAN_FLAG_EFF | RR_CAN_FLAG_FD, lens[i]), b;
        struct canfd_frame k;
        int n = rr_sc_frame_to_linux(&a, &k);
        ck_assert_int_eq(n, (int)CANFD_MTU);
        ck_assert_int_eq(rr_sc_frame_from_linux(&k, (size_t)n, &b), RR_SC_OK);
        ck_assert_int_eq(memcmp(&a, &b, sizeof a), 0);
    }
}
END_TEST

/* --------------------------------------------------------- classification */

static rr_can_frame err_frame(uint32_t classes)
{
    return frame(classes, RR_CAN_FLAG_ERR, 8);
}

START_TEST(classify_bus_off)
{
    rr_can_frame f = err_frame(CAN_ERR_BUSOFF | CAN_ERR_CRTL);
    rr_sc_errinfo e;
    f.data[1] = CAN_ERR_CRTL_TX_PASSIVE; /* bus-off outranks passive */
    ck_assert_int_eq(rr_sc_classify_error(&f, &e), RR_SC_OK);
    ck_assert_int_eq(e.state, RR_SC_STATE_BUS_OFF);
    ck_assert_uint_eq(e.classes, RR_SC_ERR_BUSOFF | RR_SC_ERR_CRTL);
    ck_assert_uint_eq(e.ctrl, RR_SC_CTRL_TX_PASSIVE);
}
END_TEST

START_TEST(classify_passive_and_warning)
{
    rr_can_frame f = err_frame(CAN_ERR_CRTL);
    rr_sc_errinfo e;
    f.data[1] = CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_RX_WARNING;
    ck_assert_int_eq(rr_sc_classify_error(&f, &e), RR_SC_OK);
    ck_assert_int_eq(e.state, RR_SC_STATE_PASSIVE);
    f.data[1] = CAN_ERR_CRTL_TX_WARNING;
    ck_assert_int_eq(rr_sc_classify_error(&f, &e), RR_SC_OK);
    ck_assert_int_eq(e.state, RR_SC_STATE_WARNING);
    f.data[1] = CAN_ERR_CRTL_RX_OVERFLOW; /* a controller problem, not a state */
    ck_assert_int_eq(rr_sc_classify_error(&f, &e), RR_SC_OK);
    ck_assert_int_eq(e.state, RR_SC_STATE_UNKNOWN);
    ck_assert_uint_eq(e.ctrl, RR_SC_CTRL_RX_OVERFLOW);
    f.data[1] = CAN_ERR_CRTL_ACTIVE;
    ck_assert_int_eq(rr_sc_classify_error(&f, &e), RR_SC_OK);
    ck_assert_int_eq(e.state, RR_SC_STATE_ACTIVE);
}
END_TEST

START_TEST(classify_restarted_and_details)
{
    rr_can_frame f = err_frame(CAN_ERR_RESTARTED);
    rr_sc_errinfo e;
    ck_assert_int_eq(rr_sc_classify_error(&f, &e), RR_SC_OK);
    ck_assert_int_eq(e.state, RR_SC_STATE_ACTIVE);

    f = err_frame(CAN_ERR_LOSTARB | CAN_ERR_PROT | CAN_ERR_TRX | CAN_ERR_ACK);
    memset(f.data, 0, sizeof f.data);
    f.data[0] = 17;
    f.data[2] = CAN_ERR_PROT_BIT | CAN_ERR_PROT_FORM;
    f.data[3] = CAN_ERR_PROT_LOC_ACK;
    f.data[4] = CAN_ERR_TRX_CANH_NO_WIRE;
    f.data[1] = 0xFF; /* CRTL not flagged: ignored */
    ck_assert_int_eq(rr_sc_classify_error(&f, &e), RR_SC_OK);
    ck_assert_uint_eq(e.lostarb_bit, 17);
    ck_assert_uint_eq(e.prot_type, CAN_ERR_PROT_BIT | CAN_ERR_PROT_FORM);
    ck_assert_uint_eq(e.prot_loc, CAN_ERR_PROT_LOC_ACK);
    ck_assert_uint_eq(e.trx, CAN_ERR_TRX_CANH_NO_WIRE);
    ck_assert_uint_eq(e.ctrl, 0);
    ck_assert_int_eq(e.state, RR_SC_STATE_UNKNOWN);
    ck_assert_uint_ne(e.classes & RR_SC_ERR_ACK, 0);
}
END_TEST

START_TEST(classify_from_counters)
{
    rr_can_frame f = err_frame(RR_SC_ERR_CNT);
    rr_sc_errinfo e;
    f.data[6] = 95;
    f.data[7] = 3;
    ck_assert_int_eq(rr_sc_classify_error(&f, &e), RR_SC_OK);
    ck_assert_int_eq(e.state, RR_SC_STATE_ACTIVE);
    ck_assert_uint_eq(e.tx_errors, 95);
    ck_assert_uint_eq(e.rx_errors, 3);
    f.data[6] = 96;
    ck_assert_int_eq(rr_sc_classify_error(&f, &e), RR_SC_OK);
    ck_assert_int_eq(e.state, RR_SC_STATE_WARNING);
    f.data[6] = 10;
    f.data[7] = 128;
    ck_assert_int_eq(rr_sc_classify_error(&f, &e), RR_SC_OK);
    ck_assert_int_eq(e.state, RR_SC_STATE_PASSIVE);
}
END_TEST

START_TEST(classify_rejects)
{
    rr_can_frame f = frame(CAN_ERR_BUSOFF, 0, 8); /* a data frame */
    rr_sc_errinfo e;
    ck_assert_int_eq(rr_sc_classify_error(&f, &e), RR_SC_E_FRAME);
    f = frame(CAN_ERR_BUSOFF, RR_CAN_FLAG_ERR, 6);
    ck_assert_int_eq(rr_sc_classify_error(&f, &e), RR_SC_E_FRAME);
    ck_assert_int_eq(rr_sc_classify_error(NULL, &e), RR_SC_E_ARG);
    ck_assert_int_eq(rr_sc_classify_error(&f, NULL), RR_SC_E_ARG);
}
END_TEST

/* ---------------------------------------------------------- bus and args */

START_TEST(uninitialised_bus_is_refused)
{
    rr_sc_bus bus;
    rr_sc_event ev;
    rr_can_frame f = frame(1, 0, 1);
    rr_sc_iface_info info;
    rr_sc_ctrl_state st;
    memset(&bus, 0, sizeof bus);
    ck_assert_int_eq(rr_sc_open(&bus, "vcan0", NULL, NULL), RR_SC_E_STATE);
    ck_assert_int_eq(rr_sc_recv(&bus, 0, &ev), RR_SC_E_STATE);
    ck_assert_int_eq(rr_sc_send(&bus, 0, &f), RR_SC_E_STATE);
    ck_assert_int_eq(rr_sc_get_info(&bus, 0, &info), RR_SC_E_STATE);
    ck_assert_int_eq(rr_sc_get_ctrl_state(&bus, 0, &st), RR_SC_E_STATE);
    ck_assert_int_eq(rr_sc_restart(&bus, 0), RR_SC_E_STATE);
    ck_assert_int_eq(rr_sc_bus_fd(&bus), -1);
    rr_sc_bus_close(&bus); /* harmless */
    rr_sc_bus_close(NULL);
}
END_TEST

START_TEST(open_checks_arguments)
{
    rr_sc_bus bus;
    rr_sc_config c;
    ck_assert_int_eq(rr_sc_bus_init(&bus), RR_SC_OK);
    ck_assert_int_ge(rr_sc_bus_fd(&bus), 0);
    ck_assert_int_eq(rr_sc_open(NULL, "vcan0", NULL, NULL), RR_SC_E_ARG);
    ck_assert_int_eq(rr_sc_open(&bus, NULL, NULL, NULL), RR_SC_E_ARG);
    ck_assert_int_eq(rr_sc_open(&bus, "", NULL, NULL), RR_SC_E_ARG);
    ck_assert_int_eq(rr_sc_open(&bus, "a23456789012345", NULL, NULL), RR_SC_E_NODEV); /* 15: fits */
    ck_assert_int_eq(rr_sc_open(&bus, "a234567890123456", NULL, NULL), RR_SC_E_ARG);  /* 16: not */

    rr_sc_config_default(&c);
    c.n_filters = RR_SC_MAX_FILTERS + 1;
    ck_assert_int_eq(rr_sc_open(&bus, "vcan0", &c, NULL), RR_SC_E_ARG);
    rr_sc_config_default(&c);
    c.n_filters = 1;
    c.filters[0].id = 0x800; /* standard filter, 12-bit id */
    c.filters[0].mask = 0x7FF;
    ck_assert_int_eq(rr_sc_open(&bus, "vcan0", &c, NULL), RR_SC_E_ARG);
    c.filters[0].flags = RR_CAN_FLAG_EFF; /* as an extended filter it is fine */
    ck_assert_int_ne(rr_sc_open(&bus, "nonexistent0", &c, NULL), RR_SC_E_ARG);
    c.filters[0].flags = 0x40; /* unknown flag */
    ck_assert_int_eq(rr_sc_open(&bus, "vcan0", &c, NULL), RR_SC_E_ARG);
    rr_sc_config_default(&c);
    c.link_poll_ms = 0;
    ck_assert_int_eq(rr_sc_open(&bus, "vcan0", &c, NULL), RR_SC_E_ARG);
    rr_sc_config_default(&c);
    c.reopen_ms = 60001;
    ck_assert_int_eq(rr_sc_open(&bus, "vcan0", &c, NULL), RR_SC_E_ARG);
    rr_sc_config_default(&c);
    c.rcvbuf_bytes = -1;
    ck_assert_int_eq(rr_sc_open(&bus, "vcan0", &c, NULL), RR_SC_E_ARG);
    rr_sc_config_default(&c);
    c.tx_retries = 1001;
    ck_assert_int_eq(rr_sc_open(&bus, "vcan0", &c, NULL), RR_SC_E_ARG);

    ck_assert_int_eq(rr_sc_open(&bus, "nonexistent0", NULL, NULL), RR_SC_E_NODEV);
    ck_assert_int_eq(rr_sc_errno(&bus), ENODEV);
    rr_sc_bus_close(&bus);
    ck_assert_int_eq(rr_sc_open(&bus, "vcan0", NULL, NULL), RR_SC_E_STATE);
}
END_TEST

START_TEST(calls_on_empty_bus)
{
    rr_sc_bus bus;
    rr_sc_event ev;
    rr_sc_iface_info info;
    rr_can_frame f = frame(1, 0, 1);
    ck_assert_int_eq(rr_sc_bus_init(&bus), RR_SC_OK);
    ck_assert_int_eq(rr_sc_recv(&bus, 0, &ev), RR_SC_TIMEOUT);
    ck_assert_int_eq(rr_sc_recv(&bus, 20, NULL), RR_SC_E_ARG);
    ck_assert_int_eq(rr_sc_send(&bus, 0, &f), RR_SC_E_ARG);
    ck_assert_int_eq(rr_sc_get_info(&bus, 0, &info), RR_SC_E_ARG);
    ck_assert_int_eq(rr_sc_restart(&bus, 0), RR_SC_E_ARG);
    rr_sc_bus_close(&bus);
}
END_TEST

START_TEST(status_names)
{
    int s;
    for (s = -14; s <= 2; ++s) {
        const char *n = rr_sc_status_str((rr_sc_status)s);
        ck_assert_ptr_nonnull(n);
        ck_assert_str_ne(n, "unknown status");
    }
    ck_assert_str_eq(rr_sc_status_str((rr_sc_status)-99), "unknown status");
    ck_assert_str_eq(rr_sc_ctrl_state_str(RR_SC_STATE_BUS_OFF), "bus-off");
    ck_assert_str_eq(rr_sc_ctrl_state_str((rr_sc_ctrl_state)42), "unknown");
}
END_TEST

int main(void)
{
    Suite *s = suite_create("socketcan_unit");
    TCase *conv = tcase_create("conversion");
    TCase *cls = tcase_create("classification");
    TCase *args = tcase_create("arguments");
    SRunner *sr;
    int failed;

    tcase_add_test(conv, to_linux_classic_standard);
    tcase_add_test(conv, to_linux_extended_remote);
    tcase_add_test(conv, to_linux_fd);
    tcase_add_test(conv, to_linux_error_frame);
    tcase_add_test(conv, to_linux_rejects_invalid);
    tcase_add_test(conv, from_linux_classic_and_fd);
    tcase_add_test(conv, from_linux_rounds_fd_length_up);
    tcase_add_test(conv, from_linux_rejects_invalid);
    tcase_add_test(conv, round_trip_every_fd_length);
    tcase_add_test(cls, classify_bus_off);
    tcase_add_test(cls, classify_passive_and_warning);
    tcase_add_test(cls, classify_restarted_and_details);
    tcase_add_test(cls, classify_from_counters);
    tcase_add_test(cls, classify_rejects);
    tcase_add_test(args, uninitialised_bus_is_refused);
    tcase_add_test(args, open_checks_arguments);
    tcase_add_test(args, calls_on_empty_bus);
    tcase_add_test(args, status_names);
    suite_add_tcase(s, conv);
    suite_add_tcase(s, cls);
    suite_add_tcase(s, args);
    sr = srunner_create(s);
    srunner_run_all(sr, CK_NORMAL);
    failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
