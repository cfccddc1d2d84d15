/** @file
 * radreg: an OS-free CAN / CAN FD frame, shared by the frame codec, the
 * candump log codec and the SocketCAN driver.
 *
 * It mirrors what Linux's struct canfd_frame carries without depending on any
 * OS header, so the codec builds for a microcontroller. The SocketCAN driver
 * converts between the two.
 */
#ifndef RADREG_CAN_FRAME_H
#define RADREG_CAN_FRAME_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Largest payload: 8 bytes for classic CAN, 64 for CAN FD. */
#define RR_CAN_MAX_DLEN 64 /**< largest CAN FD payload, bytes */
#define RR_CAN_CLASSIC_MAX_DLEN 8 /**< largest classic CAN payload, bytes */

/** Largest identifiers. */
#define RR_CAN_SFF_MASK 0x000007FFu /**< 11-bit standard id */
#define RR_CAN_EFF_MASK 0x1FFFFFFFu /**< 29-bit extended id */

/** Frame flags (rr_can_frame.flags). */
#define RR_CAN_FLAG_EFF 0x01u /**< extended (29-bit) identifier */
#define RR_CAN_FLAG_RTR 0x02u /**< remote transmission request (classic only) */
#define RR_CAN_FLAG_ERR 0x04u /**< error frame reported by the controller; id holds the error class bits */
#define RR_CAN_FLAG_FD  0x08u /**< CAN FD frame */
#define RR_CAN_FLAG_BRS 0x10u /**< CAN FD bit rate switch */
#define RR_CAN_FLAG_ESI 0x20u /**< CAN FD error state indicator */

/** One frame. `id` holds the identifier only (no flag bits); `len` is the
 *  payload length in bytes (0..8 classic; 0..8,12,16,20,24,32,48,64 FD). */
typedef struct rr_can_frame {
    uint32_t id; /**< identifier: 11 bits, or 29 with RR_CAN_FLAG_EFF */
    uint8_t len; /**< payload length, bytes */
    uint8_t flags; /**< RR_CAN_FLAG_* bits */
    uint8_t data[RR_CAN_MAX_DLEN]; /**< payload; bytes from `len` on are unspecified */
} rr_can_frame;

#ifdef __cplusplus
}
#endif

#endif /* RADREG_CAN_FRAME_H */
