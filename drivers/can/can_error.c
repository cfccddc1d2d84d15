/* radreg CAN library: error frames (radreg/can_error.h). */
#include "radreg/can_error.h"

#include <string.h>

#include "codec_internal.h"

RR_STATIC_ASSERT(RR_CAN_ERR_FRAME_LEN <= RR_CAN_CLASSIC_MAX_DLEN, err_frame_is_classic);

/* The most severe state the frame states outright wins; else the ISO
 * 11898-1 fault confinement levels from the (8-bit) error counters. */
static rr_can_ctrl_state implied_state(const rr_can_errinfo *e)
{
    unsigned worst;
    if ((e->classes & RR_CAN_ERR_BUSOFF) != 0u) {
        return RR_CAN_STATE_BUS_OFF;
    }
    if ((e->ctrl & (RR_CAN_CTRL_RX_PASSIVE | RR_CAN_CTRL_TX_PASSIVE)) != 0u) {
        return RR_CAN_STATE_PASSIVE;
    }
    if ((e->ctrl & (RR_CAN_CTRL_RX_WARNING | RR_CAN_CTRL_TX_WARNING)) != 0u) {
        return RR_CAN_STATE_WARNING;
    }
    if ((e->ctrl & RR_CAN_CTRL_ACTIVE) != 0u || (e->classes & RR_CAN_ERR_RESTARTED) != 0u) {
        return RR_CAN_STATE_ACTIVE;
    }
    if ((e->classes & RR_CAN_ERR_CNT) == 0u) {
        return RR_CAN_STATE_UNKNOWN;
    }
    worst = e->tx_errors > e->rx_errors ? e->tx_errors : e->rx_errors;
    return worst >= 128u ? RR_CAN_STATE_PASSIVE
         : worst >= 96u  ? RR_CAN_STATE_WARNING
                         : RR_CAN_STATE_ACTIVE;
}

int rr_can_classify_error(const rr_can_frame *frame, rr_can_errinfo *info)
{
    rr_can_errinfo e;
    if (frame == NULL || info == NULL) {
        return RR_CAN_E_ARG;
    }
    if ((frame->flags & RR_CAN_FLAG_ERR) == 0u) {
        return RR_CAN_E_FLAGS;
    }
    if (frame->len != RR_CAN_ERR_FRAME_LEN) {
        return RR_CAN_E_DLC;
    }
    memset(&e, 0, sizeof e);
    e.classes = frame->id & RR_CAN_ERR_ALL;
    if ((e.classes & RR_CAN_ERR_LOSTARB) != 0u) {
        e.lostarb_bit = frame->data[0];
    }
    if ((e.classes & RR_CAN_ERR_CRTL) != 0u) {
        e.ctrl = frame->data[1];
    }
    if ((e.classes & RR_CAN_ERR_PROT) != 0u) {
        e.prot_type = frame->data[2];
        e.prot_loc = frame->data[3];
    }
    if ((e.classes & RR_CAN_ERR_TRX) != 0u) {
        e.trx = frame->data[4];
    }
    if ((e.classes & RR_CAN_ERR_CNT) != 0u) {
        e.tx_errors = frame->data[6];
        e.rx_errors = frame->data[7];
    }
    e.state = implied_state(&e);
    *info = e;
    return RR_CAN_OK;
}
