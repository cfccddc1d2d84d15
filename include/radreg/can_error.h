/** @file
 * radreg CAN library: error frames. What a CAN error frame (an rr_can_frame
 * with RR_CAN_FLAG_ERR, as a SocketCAN receiver delivers them, or as a
 * microcontroller's CAN driver can build them from its status registers)
 * says about the bus and the controller. Pure functions, no OS: part of
 * radreg_can, so it builds for a microcontroller. The bit values are the
 * Linux ones (linux/can/error.h); drivers/socketcan checks that at compile
 * time.
 */
#ifndef RADREG_CAN_ERROR_H
#define RADREG_CAN_ERROR_H

#include <stdint.h>

#include "radreg/can_codec.h"
#include "radreg/can_frame.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Payload length of an error frame (Linux CAN_ERR_DLC). */
#define RR_CAN_ERR_FRAME_LEN 8u

/** Error classes: the bits of an error frame's id (equal to Linux CAN_ERR_*). */
#define RR_CAN_ERR_TX_TIMEOUT 0x001u /**< transmission timed out */
#define RR_CAN_ERR_LOSTARB 0x002u    /**< lost arbitration (bit number in lostarb_bit) */
#define RR_CAN_ERR_CRTL 0x004u       /**< controller problem (ctrl bits) */
#define RR_CAN_ERR_PROT 0x008u       /**< protocol violation (prot_type, prot_loc) */
#define RR_CAN_ERR_TRX 0x010u        /**< transceiver status (trx) */
#define RR_CAN_ERR_ACK 0x020u        /**< no acknowledge on transmission */
#define RR_CAN_ERR_BUSOFF 0x040u     /**< bus off */
#define RR_CAN_ERR_BUSERROR 0x080u   /**< bus error */
#define RR_CAN_ERR_RESTARTED 0x100u  /**< controller restarted */
#define RR_CAN_ERR_CNT 0x200u        /**< tx_errors / rx_errors are valid */
#define RR_CAN_ERR_ALL 0x1FFFFFFFu   /**< every class */

/** Controller problem bits (rr_can_errinfo.ctrl, data[1] of an error frame). */
#define RR_CAN_CTRL_RX_OVERFLOW 0x01u /**< receive buffer overflow */
#define RR_CAN_CTRL_TX_OVERFLOW 0x02u /**< transmit buffer overflow */
#define RR_CAN_CTRL_RX_WARNING 0x04u /**< receive error counter reached the warning level */
#define RR_CAN_CTRL_TX_WARNING 0x08u /**< transmit error counter reached the warning level */
#define RR_CAN_CTRL_RX_PASSIVE 0x10u /**< error passive (receive) */
#define RR_CAN_CTRL_TX_PASSIVE 0x20u /**< error passive (transmit) */
#define RR_CAN_CTRL_ACTIVE 0x40u /**< back to error active */

/** CAN controller state. */
typedef enum rr_can_ctrl_state {
    RR_CAN_STATE_UNKNOWN = 0,       /**< nothing said about it */
    RR_CAN_STATE_ACTIVE = 1,        /**< error-active (normal) */
    RR_CAN_STATE_WARNING = 2,       /**< an error counter reached the warning level (96) */
    RR_CAN_STATE_PASSIVE = 3,       /**< error-passive (a counter at 128 or more) */
    RR_CAN_STATE_BUS_OFF = 4,       /**< bus-off: the controller stopped; restart needed */
    RR_CAN_STATE_STOPPED = 5,       /**< the controller is stopped (interface down) */
    RR_CAN_STATE_SLEEPING = 6,      /**< the controller sleeps */
    RR_CAN_STATE_NOT_CONTROLLER = 7 /**< the link has no controller (vcan, vxcan) */
} rr_can_ctrl_state;

/** What an error frame says (rr_can_classify_error). */
typedef struct rr_can_errinfo {
    uint32_t classes;        /**< RR_CAN_ERR_* bits present */
    rr_can_ctrl_state state; /**< state this frame implies, RR_CAN_STATE_UNKNOWN if none */
    uint8_t ctrl;            /**< RR_CAN_CTRL_* bits (with RR_CAN_ERR_CRTL) */
    uint8_t prot_type;       /**< Linux CAN_ERR_PROT_* type bits (with RR_CAN_ERR_PROT) */
    uint8_t prot_loc;        /**< Linux CAN_ERR_PROT_LOC_* location (with RR_CAN_ERR_PROT) */
    uint8_t trx;             /**< Linux CAN_ERR_TRX_* status (with RR_CAN_ERR_TRX) */
    uint8_t lostarb_bit;     /**< bit where arbitration was lost, 0 = unspecified */
    uint8_t tx_errors;       /**< transmit error counter (with RR_CAN_ERR_CNT) */
    uint8_t rx_errors;       /**< receive error counter (with RR_CAN_ERR_CNT) */
} rr_can_errinfo;

/**
 * Classify an error frame (RR_CAN_FLAG_ERR, len RR_CAN_ERR_FRAME_LEN):
 * classes from the id, details from the data bytes, and the controller state
 * it implies (bus-off > passive > warning > active, from the classes and
 * controller bits, else from the error counters when RR_CAN_ERR_CNT is set).
 * Returns RR_CAN_OK; RR_CAN_E_ARG (NULL), RR_CAN_E_FLAGS (no RR_CAN_FLAG_ERR),
 * RR_CAN_E_DLC (len != 8); *info is written only on success. Pure, O(1).
 */
int rr_can_classify_error(const rr_can_frame *frame, rr_can_errinfo *info);

#ifdef __cplusplus
}
#endif

#endif /* RADREG_CAN_ERROR_H */
