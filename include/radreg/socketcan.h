/** @file
 * radreg SocketCAN driver (Linux only): CAN_RAW sockets on up to
 * RR_SC_MAX_IFACES interfaces, read through one epoll set, converted to and
 * from the OS-free rr_can_frame (radreg/can_frame.h).
 *
 * What it does for the caller:
 *  - kernel-side id filters (CAN_RAW_FILTER, up to RR_SC_MAX_FILTERS pairs);
 *  - CAN FD where the interface's MTU is 72 (CAN_RAW_FD_FRAMES);
 *  - a kernel receive timestamp for every frame (SO_TIMESTAMP), microseconds;
 *  - the kernel's drop counter (SO_RXQ_OVFL), cumulative and "new";
 *  - error frames (CAN_RAW_ERR_FILTER), classified (bus-off, passive, ...);
 *  - link loss survived: an interface that goes down, or is deleted and
 *    created again, is reported as a LINK_DOWN event, then LINK_UP when it is
 *    usable again (re-opened by name if needed); frames then flow again;
 *  - bounded retry when the transmit queue is full (ENOBUFS);
 *  - controller state and restart through libsocketcan, where the link has a
 *    CAN controller. Virtual links (vcan, vxcan) have none: that is reported
 *    as RR_SC_STATE_NOT_CONTROLLER, a property of the link, not an error.
 *
 * Memory: every object is caller-owned and fixed-size (rr_sc_bus holds all
 * interface state, filters included). Nothing here allocates on the heap,
 * prints or aborts. File descriptors: one epoll fd per bus, one socket per
 * open interface, and a short-lived netlink socket inside rr_sc_open and the
 * controller calls.
 *
 * Threads: a bus is used from one thread at a time (no internal locking).
 * Distinct buses are independent.
 *
 * Errors: functions return rr_sc_status. RR_SC_OK is 0; RR_SC_TIMEOUT and
 * RR_SC_INTERRUPTED are positive and not errors; errors are negative. The
 * errno of the system call that failed is kept in the bus (rr_sc_errno) for
 * the caller's message (strerror).
 *
 * Times: rr_time_us, microseconds since the Unix epoch on CLOCK_REALTIME (the
 * kernel's software receive timestamp). Timeouts and periods are named with
 * their unit (_ms, _us).
 */
#ifndef RADREG_SOCKETCAN_H
#define RADREG_SOCKETCAN_H

#include <stddef.h>
#include <stdint.h>

#include "radreg/can_error.h"
#include "radreg/can_frame.h"
#include "radreg/types.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RR_SC_MAX_IFACES 4    /**< interfaces per rr_sc_bus */
#define RR_SC_MAX_FILTERS 16  /**< id/mask filters per interface */
#define RR_SC_IFNAME_SIZE 16  /**< interface name buffer, NUL included (IFNAMSIZ) */

/** Status codes. Stable values (part of the ABI). */
typedef enum rr_sc_status {
    RR_SC_OK = 0,
    RR_SC_TIMEOUT = 1,       /**< rr_sc_recv: nothing happened within the timeout (not an error) */
    RR_SC_INTERRUPTED = 2,   /**< rr_sc_recv: a signal arrived (EINTR); call again (not an error) */
    RR_SC_E_ARG = -1,        /**< NULL pointer, bad index, bad name, or a config value out of range */
    RR_SC_E_STATE = -2,      /**< the bus is not initialised (or was closed) */
    RR_SC_E_FULL = -3,       /**< RR_SC_MAX_IFACES interfaces already open on this bus */
    RR_SC_E_NODEV = -4,      /**< no interface of that name (rr_sc_open) */
    RR_SC_E_NOTCAN = -5,     /**< the interface exists but is not a CAN interface */
    RR_SC_E_SOCKET = -6,     /**< socket, setsockopt or bind failed; EAFNOSUPPORT: kernel without CAN_RAW */
    RR_SC_E_EPOLL = -7,      /**< epoll_create1/epoll_ctl/epoll_wait failed */
    RR_SC_E_FRAME = -8,      /**< frame not valid: id out of range, bad length, RTR with FD, ERR on a controller */
    RR_SC_E_NOFD = -9,       /**< a CAN FD frame on an interface without CAN FD (MTU 16) */
    RR_SC_E_LINKDOWN = -10,  /**< the interface is down or gone: nothing can be sent now */
    RR_SC_E_TXFULL = -11,    /**< the transmit queue stayed full (ENOBUFS/EAGAIN) through every retry */
    RR_SC_E_IO = -12,        /**< another send/receive failure (see rr_sc_errno) */
    RR_SC_E_NOTCTRL = -13,   /**< rr_sc_restart on a link without a CAN controller (vcan, vxcan) */
    RR_SC_E_NETLINK = -14    /**< a netlink / libsocketcan query failed (see rr_sc_errno) */
} rr_sc_status;

/** Filter flags (rr_sc_filter.flags); EFF and RTR are the rr_can_frame flags. */
#define RR_SC_FILTER_INVERT 0x80u /**< pass the frames that do NOT match */

/**
 * One kernel filter. A data frame passes when its id format (standard or
 * extended, RR_CAN_FLAG_EFF) and its remote flag (RR_CAN_FLAG_RTR) equal the
 * filter's and (frame id & mask) == (id & mask). `id` and `mask` are 11-bit
 * values without EFF, 29-bit with it. Error frames are not filtered here (see
 * rr_sc_config.err_mask).
 */
typedef struct rr_sc_filter {
    uint32_t id; /**< identifier to match */
    uint32_t mask; /**< bits of the identifier that must match `id` */
    uint8_t flags; /**< RR_CAN_FLAG_EFF, RR_CAN_FLAG_RTR, RR_SC_FILTER_INVERT */
} rr_sc_filter;

/* Error frames are classified by the OS-free CAN library (radreg/can_error.h,
 * rr_can_classify_error); these are its names under the driver's prefix,
 * kept for the driver's callers. */
#define RR_SC_ERR_TX_TIMEOUT RR_CAN_ERR_TX_TIMEOUT /**< = RR_CAN_ERR_TX_TIMEOUT */
#define RR_SC_ERR_LOSTARB RR_CAN_ERR_LOSTARB /**< = RR_CAN_ERR_LOSTARB */
#define RR_SC_ERR_CRTL RR_CAN_ERR_CRTL /**< = RR_CAN_ERR_CRTL */
#define RR_SC_ERR_PROT RR_CAN_ERR_PROT /**< = RR_CAN_ERR_PROT */
#define RR_SC_ERR_TRX RR_CAN_ERR_TRX /**< = RR_CAN_ERR_TRX */
#define RR_SC_ERR_ACK RR_CAN_ERR_ACK /**< = RR_CAN_ERR_ACK */
#define RR_SC_ERR_BUSOFF RR_CAN_ERR_BUSOFF /**< = RR_CAN_ERR_BUSOFF */
#define RR_SC_ERR_BUSERROR RR_CAN_ERR_BUSERROR /**< = RR_CAN_ERR_BUSERROR */
#define RR_SC_ERR_RESTARTED RR_CAN_ERR_RESTARTED /**< = RR_CAN_ERR_RESTARTED */
#define RR_SC_ERR_CNT RR_CAN_ERR_CNT /**< = RR_CAN_ERR_CNT */
#define RR_SC_ERR_ALL RR_CAN_ERR_ALL /**< = RR_CAN_ERR_ALL */

#define RR_SC_CTRL_RX_OVERFLOW RR_CAN_CTRL_RX_OVERFLOW /**< = RR_CAN_CTRL_RX_OVERFLOW */
#define RR_SC_CTRL_TX_OVERFLOW RR_CAN_CTRL_TX_OVERFLOW /**< = RR_CAN_CTRL_TX_OVERFLOW */
#define RR_SC_CTRL_RX_WARNING RR_CAN_CTRL_RX_WARNING /**< = RR_CAN_CTRL_RX_WARNING */
#define RR_SC_CTRL_TX_WARNING RR_CAN_CTRL_TX_WARNING /**< = RR_CAN_CTRL_TX_WARNING */
#define RR_SC_CTRL_RX_PASSIVE RR_CAN_CTRL_RX_PASSIVE /**< = RR_CAN_CTRL_RX_PASSIVE */
#define RR_SC_CTRL_TX_PASSIVE RR_CAN_CTRL_TX_PASSIVE /**< = RR_CAN_CTRL_TX_PASSIVE */
#define RR_SC_CTRL_ACTIVE RR_CAN_CTRL_ACTIVE /**< = RR_CAN_CTRL_ACTIVE */

/** CAN controller state (rr_can_ctrl_state). */
typedef rr_can_ctrl_state rr_sc_ctrl_state;
#define RR_SC_STATE_UNKNOWN RR_CAN_STATE_UNKNOWN /**< = RR_CAN_STATE_UNKNOWN */
#define RR_SC_STATE_ACTIVE RR_CAN_STATE_ACTIVE /**< = RR_CAN_STATE_ACTIVE */
#define RR_SC_STATE_WARNING RR_CAN_STATE_WARNING /**< = RR_CAN_STATE_WARNING */
#define RR_SC_STATE_PASSIVE RR_CAN_STATE_PASSIVE /**< = RR_CAN_STATE_PASSIVE */
#define RR_SC_STATE_BUS_OFF RR_CAN_STATE_BUS_OFF /**< = RR_CAN_STATE_BUS_OFF */
#define RR_SC_STATE_STOPPED RR_CAN_STATE_STOPPED /**< = RR_CAN_STATE_STOPPED */
#define RR_SC_STATE_SLEEPING RR_CAN_STATE_SLEEPING /**< = RR_CAN_STATE_SLEEPING */
#define RR_SC_STATE_NOT_CONTROLLER RR_CAN_STATE_NOT_CONTROLLER /**< = RR_CAN_STATE_NOT_CONTROLLER */

/** What an error frame says (rr_can_errinfo). */
typedef rr_can_errinfo rr_sc_errinfo;

/**
 * Per-interface options, copied by rr_sc_open. Start from
 * rr_sc_config_default() and change what you need.
 */
typedef struct rr_sc_config {
    rr_sc_filter filters[RR_SC_MAX_FILTERS]; /**< the first n_filters are used */
    uint8_t n_filters;         /**< 0 (default): every data and remote frame */
    uint8_t fd;                /**< 1 (default): CAN FD when the MTU is 72; 0: classic only */
    uint8_t recv_own;          /**< 1: also receive this socket's own frames (default 0) */
    uint32_t err_mask;         /**< RR_SC_ERR_* classes received as error frames; default RR_SC_ERR_ALL; 0: none */
    int32_t rcvbuf_bytes;      /**< SO_RCVBUF request; 0 (default): the kernel's default; >= 0 */
    uint16_t tx_retries;       /**< retries of a send that meets a full queue, default 8, <= 1000 */
    uint32_t tx_retry_wait_us; /**< wait before each retry, microseconds, default 1000, <= 1000000 */
    uint32_t link_poll_ms;     /**< how often a down link is checked for coming up, default 100, 1..60000 */
    uint32_t reopen_ms;        /**< how often a deleted link is looked for by name, default 1000, 1..60000 */
} rr_sc_config;

/** Kinds of rr_sc_event. */
typedef enum rr_sc_event_kind {
    RR_SC_EV_FRAME = 1,       /**< a data or remote frame in `frame` */
    RR_SC_EV_ERROR_FRAME = 2, /**< an error frame: `frame` has RR_CAN_FLAG_ERR, `err` classifies it */
    RR_SC_EV_LINK_DOWN = 3,   /**< the link went down (sys_errno ENETDOWN) or vanished (ENODEV) */
    RR_SC_EV_LINK_UP = 4      /**< the link is usable again (re-opened by name if it had vanished) */
} rr_sc_event_kind;

/** One thing rr_sc_recv reports. */
typedef struct rr_sc_event {
    rr_sc_event_kind kind; /**< what happened */
    uint8_t iface;        /**< index given by rr_sc_open */
    int sys_errno;        /**< LINK_DOWN: ENETDOWN or ENODEV; otherwise 0 */
    rr_time_us t_us;      /**< frames: kernel receive time; link events: when detected (CLOCK_REALTIME, microseconds) */
    uint64_t drops_total; /**< frames the kernel dropped for this interface since rr_sc_open (re-opens included) */
    uint32_t drops_new;   /**< of which since the previous event of this interface */
    rr_can_frame frame;   /**< FRAME and ERROR_FRAME */
    rr_sc_errinfo err;    /**< ERROR_FRAME */
} rr_sc_event;

/** What rr_sc_get_info reports. */
typedef struct rr_sc_iface_info {
    char name[RR_SC_IFNAME_SIZE]; /**< interface name */
    int ifindex;          /**< kernel index; 0 while the interface is gone */
    uint8_t present;      /**< the interface exists and our socket is bound to it */
    uint8_t up;           /**< the link is up (last known) */
    uint8_t fd;           /**< CAN FD frames enabled (MTU 72 and config fd) */
    uint8_t controller;   /**< a CAN controller (link kind "can"): state and restart work */
    uint16_t mtu;         /**< 16 (classic) or 72 (FD) */
    uint64_t rx_frames;   /**< frames and error frames received */
    uint64_t tx_frames;   /**< frames sent */
    uint64_t drops_total; /**< as in rr_sc_event, up to the last frame read */
    uint32_t reopens;     /**< times the interface was re-opened after vanishing */
    int32_t rcvbuf_bytes; /**< receive buffer the kernel granted (SO_RCVBUF as read back,
                               halved as Linux reports it doubled): less than asked when
                               net.core.rmem_max caps it; 0 if unknown */
} rr_sc_iface_info;

/** One open interface. Private: read it through rr_sc_get_info only. */
typedef struct rr_sc_iface {
    rr_sc_config cfg; /**< options, copied at open */
    char name[RR_SC_IFNAME_SIZE]; /**< interface name */
    int sock;               /**< -1 while the interface is gone */
    int ifindex; /**< kernel interface index (0 while gone) */
    uint16_t mtu; /**< MTU: 16 classic, 72 CAN FD */
    uint8_t fd_on; /**< CAN FD frames enabled on the socket */
    uint8_t controller; /**< 1: a real CAN controller (not vcan / vxcan) */
    uint8_t up;             /**< link state as last seen */
    uint8_t told_up;        /**< link state as last reported to the caller */
    uint8_t down_latched;   /**< a down happened that the caller has not been told of */
    int down_errno; /**< ENETDOWN or ENODEV for the latched down */
    int64_t next_check_us;  /**< CLOCK_MONOTONIC: next link poll / re-open attempt */
    uint32_t ovfl_last;     /**< last SO_RXQ_OVFL value of the current socket */
    uint64_t drops_base;    /**< drops of sockets closed before the current one */
    uint64_t drops_told;    /**< drops_total at the previous event */
    uint64_t rx_frames; /**< frames received */
    uint64_t tx_frames; /**< frames sent */
    uint32_t reopens; /**< times the socket was re-opened */
    int32_t rcvbuf_bytes;   /**< granted receive buffer, see rr_sc_iface_info */
    uint8_t has_pending;    /**< `pending` holds a frame that waits behind a LINK_UP event */
    rr_sc_event pending; /**< the held-back event */
} rr_sc_iface;

/** A set of interfaces read together. Caller-owned; fields are private. */
typedef struct rr_sc_bus {
    uint32_t magic; /**< set by rr_sc_bus_init, cleared by rr_sc_bus_close */
    int epfd; /**< the epoll descriptor */
    int last_errno; /**< errno of the last failed call (rr_sc_errno) */
    uint8_t n_ifaces; /**< interfaces open */
    uint8_t rr_next; /**< round-robin start, so a busy interface cannot starve the others */
    rr_sc_iface ifs[RR_SC_MAX_IFACES]; /**< the interfaces, by index */
} rr_sc_bus;

/**
 * Fill *cfg with the defaults documented in rr_sc_config (no filters, FD on,
 * all error classes, 8 retries of 1000 us, link poll 100 ms, re-open 1000 ms).
 * O(1), no system call. A NULL cfg is ignored.
 */
void rr_sc_config_default(rr_sc_config *cfg);

/**
 * Initialise an empty bus: creates its epoll descriptor.
 * Returns RR_SC_OK; RR_SC_E_ARG if bus is NULL; RR_SC_E_EPOLL if
 * epoll_create1 fails (errno kept). Must not be called on a bus that is open
 * (its descriptors would leak): close it first. O(1), does not block.
 */
rr_sc_status rr_sc_bus_init(rr_sc_bus *bus);

/**
 * Close every socket and the epoll descriptor; the bus is then closed (any
 * call but rr_sc_bus_init returns RR_SC_E_STATE). Safe on a NULL or already
 * closed bus. O(RR_SC_MAX_IFACES), does not block.
 */
void rr_sc_bus_close(rr_sc_bus *bus);

/**
 * Open interface `ifname` (e.g. "can0", "vcan1") with CAN_RAW and add it to
 * the bus. `cfg` NULL means rr_sc_config_default(). On success *index (if not
 * NULL) receives the interface's index on this bus, 0.. in opening order.
 * The interface may be down: it opens all the same, reports up = 0 in
 * rr_sc_get_info, and a LINK_UP event once it comes up.
 * Errors: RR_SC_E_ARG (NULL bus/ifname, name empty or >= RR_SC_IFNAME_SIZE
 * bytes, more than RR_SC_MAX_FILTERS filters, a filter id/mask wider than its
 * format, rcvbuf_bytes < 0, tx_retries > 1000, tx_retry_wait_us > 1000000,
 * link_poll_ms or reopen_ms outside 1..60000), RR_SC_E_STATE (bus not
 * initialised), RR_SC_E_FULL, RR_SC_E_NODEV, RR_SC_E_NOTCAN, RR_SC_E_SOCKET
 * (errno kept: EAFNOSUPPORT when the kernel has no CAN), RR_SC_E_NETLINK (the
 * link kind query failed), RR_SC_E_EPOLL. On error nothing is added.
 * Blocks only for a local netlink query (answered by the kernel at once;
 * bounded by a 1 s receive timeout). O(n_filters).
 */
rr_sc_status rr_sc_open(rr_sc_bus *bus, const char *ifname, const rr_sc_config *cfg, uint8_t *index);

/**
 * Wait at most timeout_ms milliseconds (0: do not wait; negative: no limit)
 * for the next event on any interface of the bus and store it in *ev.
 * Returns RR_SC_OK with *ev filled; RR_SC_TIMEOUT when nothing happened in
 * time; RR_SC_INTERRUPTED when a signal interrupted the wait. Interfaces are
 * served in turn, so one busy interface does not starve the others.
 * Link handling: a link that goes down gives RR_SC_EV_LINK_DOWN (sys_errno
 * ENETDOWN) and is then checked every link_poll_ms; one that vanishes
 * (ENODEV) gives RR_SC_EV_LINK_DOWN (sys_errno ENODEV), its socket is closed
 * and it is looked for by name every reopen_ms and re-opened with the same
 * configuration. A deleted link can show first as down (the kernel takes it
 * down before it removes it): the event then says ENETDOWN, and the removal
 * is noticed at the next link_poll_ms check with no second event
 * (rr_sc_get_info's `present` turns 0). Either way RR_SC_EV_LINK_UP
 * follows when it is usable, and frames flow again. Those checks happen
 * inside this call, so call it regularly (a negative timeout still wakes up
 * for them).
 * Frames with an impossible size or length are skipped, not reported.
 * Errors: RR_SC_E_ARG (NULL bus or ev), RR_SC_E_STATE, RR_SC_E_EPOLL,
 * RR_SC_E_IO (a receive error other than link loss; errno kept).
 * Blocks up to timeout_ms. No allocation.
 */
rr_sc_status rr_sc_recv(rr_sc_bus *bus, int32_t timeout_ms, rr_sc_event *ev);

/**
 * Send one frame on interface `index`. A frame with RR_CAN_FLAG_FD goes as a
 * CAN FD frame (BRS/ESI from its flags), otherwise as classic CAN. A frame
 * with RR_CAN_FLAG_ERR is sent as an error frame (len 8), which is allowed
 * only on links without a controller (vcan, vxcan: for tests and simulators).
 * When the transmit queue is full (ENOBUFS, EAGAIN) the send is retried up to
 * tx_retries times, waiting tx_retry_wait_us before each.
 * Errors: RR_SC_E_ARG (NULL, bad index), RR_SC_E_STATE, RR_SC_E_FRAME (id
 * wider than its format, len > 8 classic or not a CAN FD length, RTR with FD,
 * ERR on a controller or with len != 8), RR_SC_E_NOFD (FD frame, interface
 * without FD), RR_SC_E_LINKDOWN (down or gone; the next rr_sc_recv reports
 * the link event), RR_SC_E_TXFULL (still full after the retries), RR_SC_E_IO.
 * Blocks at most (tx_retries x tx_retry_wait_us). No allocation.
 */
rr_sc_status rr_sc_send(rr_sc_bus *bus, uint8_t index, const rr_can_frame *frame);

/**
 * Describe interface `index` in *info (name, state, counters). No system
 * call. Errors: RR_SC_E_ARG (NULL, bad index), RR_SC_E_STATE. O(1).
 */
rr_sc_status rr_sc_get_info(const rr_sc_bus *bus, uint8_t index, rr_sc_iface_info *info);

/**
 * The controller state of interface `index`, asked from the kernel through
 * libsocketcan (can_get_state). On a link without a controller (vcan, vxcan)
 * it is RR_SC_STATE_NOT_CONTROLLER with RR_SC_OK: a property of the link, and
 * libsocketcan is not called. Errors: RR_SC_E_ARG, RR_SC_E_STATE,
 * RR_SC_E_LINKDOWN (the interface is gone), RR_SC_E_NETLINK (the query
 * failed, errno kept when libsocketcan sets one; libsocketcan itself may
 * print a line on stderr then). Blocks for one local netlink exchange.
 */
rr_sc_status rr_sc_get_ctrl_state(rr_sc_bus *bus, uint8_t index, rr_sc_ctrl_state *state);

/**
 * Restart the controller of interface `index` (libsocketcan can_do_restart),
 * e.g. after bus-off when automatic restart is off. Errors: RR_SC_E_ARG,
 * RR_SC_E_STATE, RR_SC_E_LINKDOWN (gone), RR_SC_E_NOTCTRL (the link has no
 * controller: vcan, vxcan), RR_SC_E_NETLINK (the kernel refused, e.g. the
 * controller is not bus-off). Blocks for one local netlink exchange.
 */
rr_sc_status rr_sc_restart(rr_sc_bus *bus, uint8_t index);

/**
 * rr_can_classify_error (radreg/can_error.h, in radreg_can) with the
 * driver's status codes, for the driver's callers. Pure function, O(1).
 * Errors: RR_SC_E_ARG (NULL), RR_SC_E_FRAME (no RR_CAN_FLAG_ERR, or len != 8).
 */
rr_sc_status rr_sc_classify_error(const rr_can_frame *frame, rr_sc_errinfo *info);

struct canfd_frame; /* <linux/can.h> */

/**
 * Convert to the kernel's layout. Writes *out (always as a struct
 * canfd_frame; a classic frame uses its first 16 bytes) and returns the
 * number of bytes to write to a CAN_RAW socket: 16 (classic) or 72 (FD), or
 * RR_SC_E_ARG (NULL) / RR_SC_E_FRAME (as in rr_sc_send). Pure, O(len).
 */
int rr_sc_frame_to_linux(const rr_can_frame *in, struct canfd_frame *out);

/**
 * Convert from the kernel's layout: `nbytes` is what the socket returned, 16
 * (struct can_frame) or 72 (struct canfd_frame). A CAN FD length that is not
 * one of the valid lengths is rounded up to the next one, as controllers do
 * (the added bytes are zero). Errors: RR_SC_E_ARG (NULL), RR_SC_E_FRAME
 * (nbytes neither 16 nor 72, classic len > 8, FD len > 64). Pure, O(len).
 */
rr_sc_status rr_sc_frame_from_linux(const struct canfd_frame *in, size_t nbytes, rr_can_frame *out);

/** errno of the last failed system call on this bus (0 if none, or bus NULL). */
int rr_sc_errno(const rr_sc_bus *bus);

/**
 * The epoll descriptor of the bus (readable when a frame or error waits), to
 * sleep on it together with other descriptors; then call rr_sc_recv with
 * timeout 0. Link checks still need rr_sc_recv calls at least every
 * link_poll_ms. Returns -1 for a NULL or closed bus.
 */
int rr_sc_bus_fd(const rr_sc_bus *bus);

/** Name of a status ("ok", "timeout", "link down", ...); static, never NULL. O(1). */
const char *rr_sc_status_str(rr_sc_status s);

/** Name of a controller state ("error-active", "bus-off", ...); static, never NULL. O(1). */
const char *rr_sc_ctrl_state_str(rr_sc_ctrl_state s);

#ifdef __cplusplus
}
#endif

#endif /* RADREG_SOCKETCAN_H */
