/*
 * radreg SocketCAN driver. Contract in include/radreg/socketcan.h.
 *
 * Linux specifics used: CAN_RAW sockets (non-blocking, one per interface),
 * epoll over them, SO_TIMESTAMP and SO_RXQ_OVFL ancillary data, raw rtnetlink
 * (RTM_GETLINK) to learn a link's kind, libsocketcan for controller state and
 * restart. No heap, no printing.
 */
#define _GNU_SOURCE 1

#include "radreg/socketcan.h"

#include <errno.h>
#include <fcntl.h>
#include <net/if.h>
#include <string.h>
#include <sys/epoll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <time.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/netlink.h>
#include <linux/can/raw.h>
#include <linux/if_arp.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>

#include <libsocketcan.h>

#include "radreg/static_assert.h"

/* Our public constants are the kernel's: checked here, once. */
RR_STATIC_ASSERT(RR_SC_ERR_TX_TIMEOUT == CAN_ERR_TX_TIMEOUT, tx_timeout);
RR_STATIC_ASSERT(RR_SC_ERR_LOSTARB == CAN_ERR_LOSTARB, lostarb);
RR_STATIC_ASSERT(RR_SC_ERR_CRTL == CAN_ERR_CRTL, crtl);
RR_STATIC_ASSERT(RR_SC_ERR_PROT == CAN_ERR_PROT, prot);
RR_STATIC_ASSERT(RR_SC_ERR_TRX == CAN_ERR_TRX, trx);
RR_STATIC_ASSERT(RR_SC_ERR_ACK == CAN_ERR_ACK, ack);
RR_STATIC_ASSERT(RR_SC_ERR_BUSOFF == CAN_ERR_BUSOFF, busoff);
RR_STATIC_ASSERT(RR_SC_ERR_BUSERROR == CAN_ERR_BUSERROR, buserror);
RR_STATIC_ASSERT(RR_SC_ERR_RESTARTED == CAN_ERR_RESTARTED, restarted);
RR_STATIC_ASSERT(RR_SC_ERR_ALL == CAN_ERR_MASK, err_mask);
RR_STATIC_ASSERT(RR_SC_CTRL_RX_OVERFLOW == CAN_ERR_CRTL_RX_OVERFLOW, rx_overflow);
RR_STATIC_ASSERT(RR_SC_CTRL_TX_OVERFLOW == CAN_ERR_CRTL_TX_OVERFLOW, tx_overflow);
RR_STATIC_ASSERT(RR_SC_CTRL_RX_WARNING == CAN_ERR_CRTL_RX_WARNING, rx_warning);
RR_STATIC_ASSERT(RR_SC_CTRL_TX_WARNING == CAN_ERR_CRTL_TX_WARNING, tx_warning);
RR_STATIC_ASSERT(RR_SC_CTRL_RX_PASSIVE == CAN_ERR_CRTL_RX_PASSIVE, rx_passive);
RR_STATIC_ASSERT(RR_SC_CTRL_TX_PASSIVE == CAN_ERR_CRTL_TX_PASSIVE, tx_passive);
RR_STATIC_ASSERT(RR_SC_CTRL_ACTIVE == CAN_ERR_CRTL_ACTIVE, ctrl_active);
RR_STATIC_ASSERT(RR_SC_IFNAME_SIZE == IFNAMSIZ, ifnamsiz);
RR_STATIC_ASSERT(RR_CAN_MAX_DLEN == CANFD_MAX_DLEN, fd_dlen);
RR_STATIC_ASSERT(RR_CAN_SFF_MASK == CAN_SFF_MASK && RR_CAN_EFF_MASK == CAN_EFF_MASK, id_masks);
RR_STATIC_ASSERT(RR_SC_MAX_IFACES <= 255, iface_index_fits_u8);

/* CAN_ERR_CNT appeared in Linux 6.2 headers; its value is fixed ABI. */
#ifndef CAN_ERR_CNT
#define CAN_ERR_CNT 0x00000200U
#endif
RR_STATIC_ASSERT(RR_SC_ERR_CNT == CAN_ERR_CNT, cnt);

#define RR_SC_MAGIC 0x72725343u /* "rrSC" */
#define RR_SC_ERR_FRAME_LEN RR_CAN_ERR_FRAME_LEN /* CAN_ERR_DLC */
RR_STATIC_ASSERT(RR_SC_ERR_FRAME_LEN == CAN_ERR_DLC, err_dlc);

/* ------------------------------------------------------------ small helpers */

static int64_t mono_us(void)
{
    struct timespec ts;
    (void)clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

static rr_time_us real_us(void)
{
    struct timespec ts;
    (void)clock_gettime(CLOCK_REALTIME, &ts);
    return (rr_time_us)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

static rr_sc_status fail(rr_sc_bus *bus, rr_sc_status st, int err)
{
    bus->last_errno = err;
    return st;
}

static int bus_ok(const rr_sc_bus *bus)
{
    return bus != NULL && bus->magic == RR_SC_MAGIC;
}

/* The valid CAN FD payload lengths, as the DLC codes 0..15 give them. */
static const uint8_t fd_dlc_len[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};

static int fd_len_valid(uint8_t len)
{
    unsigned i;
    for (i = 0; i < 16u; ++i) {
        if (fd_dlc_len[i] == len) {
            return 1;
        }
    }
    return 0;
}

static uint8_t fd_len_round_up(uint8_t len)
{
    unsigned i;
    for (i = 0; i < 16u; ++i) {
        if (fd_dlc_len[i] >= len) {
            return fd_dlc_len[i];
        }
    }
    return RR_CAN_MAX_DLEN;
}

/* --------------------------------------------------------- frame conversion */

int rr_sc_frame_to_linux(const rr_can_frame *in, struct canfd_frame *out)
{
    canid_t id;
    if (in == NULL || out == NULL) {
        return RR_SC_E_ARG;
    }
    memset(out, 0, sizeof *out);
    if ((in->flags & RR_CAN_FLAG_ERR) != 0u) {
        if ((in->flags & (RR_CAN_FLAG_FD | RR_CAN_FLAG_EFF | RR_CAN_FLAG_RTR)) != 0u ||
            in->len != RR_SC_ERR_FRAME_LEN || in->id > CAN_ERR_MASK) {
            return RR_SC_E_FRAME;
        }
        out->can_id = CAN_ERR_FLAG | in->id;
        out->len = RR_SC_ERR_FRAME_LEN;
        memcpy(out->data, in->data, RR_SC_ERR_FRAME_LEN);
        return (int)CAN_MTU;
    }
    if ((in->flags & RR_CAN_FLAG_EFF) != 0u) {
        if (in->id > CAN_EFF_MASK) {
            return RR_SC_E_FRAME;
        }
        id = in->id | CAN_EFF_FLAG;
    } else {
        if (in->id > CAN_SFF_MASK) {
            return RR_SC_E_FRAME;
        }
        id = in->id;
    }
    if ((in->flags & RR_CAN_FLAG_FD) != 0u) {
        if ((in->flags & RR_CAN_FLAG_RTR) != 0u || !fd_len_valid(in->len)) {
            return RR_SC_E_FRAME;
        }
        out->can_id = id;
        out->len = in->len;
        out->flags = (uint8_t)(((in->flags & RR_CAN_FLAG_BRS) != 0u ? CANFD_BRS : 0u) |
                               ((in->flags & RR_CAN_FLAG_ESI) != 0u ? CANFD_ESI : 0u));
        memcpy(out->data, in->data, in->len);
        return (int)CANFD_MTU;
    }
    if (in->len > CAN_MAX_DLEN || (in->flags & (RR_CAN_FLAG_BRS | RR_CAN_FLAG_ESI)) != 0u) {
        return RR_SC_E_FRAME;
    }
    out->can_id = id | ((in->flags & RR_CAN_FLAG_RTR) != 0u ? CAN_RTR_FLAG : 0u);
    out->len = in->len;
    if ((in->flags & RR_CAN_FLAG_RTR) == 0u) {
        memcpy(out->data, in->data, in->len);
    }
    return (int)CAN_MTU;
}

rr_sc_status rr_sc_frame_from_linux(const struct canfd_frame *in, size_t nbytes, rr_can_frame *out)
{
    uint8_t len;
    if (in == NULL || out == NULL) {
        return RR_SC_E_ARG;
    }
    if (nbytes != CAN_MTU && nbytes != CANFD_MTU) {
        return RR_SC_E_FRAME;
    }
    len = in->len;
    if ((nbytes == CAN_MTU && len > CAN_MAX_DLEN) || len > CANFD_MAX_DLEN) {
        return RR_SC_E_FRAME;
    }
    memset(out, 0, sizeof *out);
    if ((in->can_id & CAN_ERR_FLAG) != 0u) {
        out->id = in->can_id & CAN_ERR_MASK;
        out->flags = RR_CAN_FLAG_ERR;
    } else if ((in->can_id & CAN_EFF_FLAG) != 0u) {
        out->id = in->can_id & CAN_EFF_MASK;
        out->flags = RR_CAN_FLAG_EFF;
    } else {
        out->id = in->can_id & CAN_SFF_MASK;
    }
    if (nbytes == CANFD_MTU) {
        out->flags = (uint8_t)(out->flags | RR_CAN_FLAG_FD |
                               ((in->flags & CANFD_BRS) != 0u ? RR_CAN_FLAG_BRS : 0u) |
                               ((in->flags & CANFD_ESI) != 0u ? RR_CAN_FLAG_ESI : 0u));
        out->len = fd_len_round_up(len);
        memcpy(out->data, in->data, len);
        return RR_SC_OK;
    }
    out->len = len;
    if ((in->can_id & CAN_RTR_FLAG) != 0u && (in->can_id & CAN_ERR_FLAG) == 0u) {
        out->flags = (uint8_t)(out->flags | RR_CAN_FLAG_RTR);
    } else {
        memcpy(out->data, in->data, len);
    }
    return RR_SC_OK;
}

/* ------------------------------------------------------------- error frames */

rr_sc_status rr_sc_classify_error(const rr_can_frame *frame, rr_sc_errinfo *info)
{
    const int st = rr_can_classify_error(frame, info);
    if (st == RR_CAN_OK) {
        return RR_SC_OK;
    }
    return st == RR_CAN_E_ARG ? RR_SC_E_ARG : RR_SC_E_FRAME;
}

/* ------------------------------------------------------------ link queries */

/* Copy the IFLA_INFO_KIND string out of an RTM_NEWLINK reply (attribute
 * walk by hand: memcpy for alignment, explicit widths for -Wconversion). */
static int find_kind(const unsigned char *attrs, size_t len, char *kind, size_t kind_size)
{
    size_t off = 0;
    while (off + sizeof(struct rtattr) <= len) {
        struct rtattr a;
        size_t alen;
        memcpy(&a, attrs + off, sizeof a);
        alen = a.rta_len;
        if (alen < sizeof a || off + alen > len) {
            return 0;
        }
        if (a.rta_type == IFLA_LINKINFO) {
            size_t sub = off + RTA_LENGTH(0);
            size_t end = off + alen;
            while (sub + sizeof(struct rtattr) <= end) {
                struct rtattr b;
                size_t blen;
                memcpy(&b, attrs + sub, sizeof b);
                blen = b.rta_len;
                if (blen < sizeof b || sub + blen > end) {
                    return 0;
                }
                if (b.rta_type == IFLA_INFO_KIND) {
                    size_t n = blen - RTA_LENGTH(0);
                    if (n >= kind_size) {
                        n = kind_size - 1u;
                    }
                    memcpy(kind, attrs + sub + RTA_LENGTH(0), n);
                    kind[n] = '\0';
                    return 1;
                }
                sub += RTA_ALIGN(blen);
            }
            return 1; /* link info without a kind */
        }
        off += RTA_ALIGN(alen);
    }
    return 1; /* no link info: a plain device, kind "" */
}

/* The link's rtnetlink kind ("can", "vcan", "vxcan", "" ...). 0 or -errno. */
static int link_kind(int ifindex, char *kind, size_t kind_size)
{
    struct {
        struct nlmsghdr nh;
        struct ifinfomsg ifi;
    } req;
    union {
        struct nlmsghdr align;
        unsigned char b[8192]; /* an RTM_NEWLINK of a CAN link is under 2 KiB */
    } resp;
    struct timeval tv;
    ssize_t n;
    int fd, result = -EPROTO;

    kind[0] = '\0';
    fd = socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_ROUTE);
    if (fd < 0) {
        return -errno;
    }
    tv.tv_sec = 1;
    tv.tv_usec = 0;
    (void)setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    memset(&req, 0, sizeof req);
    req.nh.nlmsg_len = (uint32_t)NLMSG_LENGTH(sizeof(struct ifinfomsg));
    req.nh.nlmsg_type = RTM_GETLINK;
    req.nh.nlmsg_flags = NLM_F_REQUEST;
    req.nh.nlmsg_seq = 1;
    req.ifi.ifi_family = AF_UNSPEC;
    req.ifi.ifi_index = ifindex;
    if (send(fd, &req, req.nh.nlmsg_len, 0) < 0) {
        result = -errno;
        (void)close(fd);
        return result;
    }
    n = recv(fd, resp.b, sizeof resp.b, 0);
    if (n < 0) {
        result = -errno;
    } else if ((size_t)n >= sizeof(struct nlmsghdr)) {
        struct nlmsghdr h;
        memcpy(&h, resp.b, sizeof h);
        if (h.nlmsg_len > (size_t)n || h.nlmsg_len < sizeof h) {
            result = -EPROTO;
        } else if (h.nlmsg_type == NLMSG_ERROR &&
                   h.nlmsg_len >= NLMSG_LENGTH(sizeof(struct nlmsgerr))) {
            struct nlmsgerr e;
            memcpy(&e, resp.b + NLMSG_HDRLEN, sizeof e);
            result = e.error < 0 ? e.error : -EPROTO;
        } else if (h.nlmsg_type == RTM_NEWLINK &&
                   h.nlmsg_len >= NLMSG_LENGTH(sizeof(struct ifinfomsg))) {
            size_t at = NLMSG_HDRLEN + NLMSG_ALIGN(sizeof(struct ifinfomsg));
            result = find_kind(resp.b + at, h.nlmsg_len - at, kind, kind_size) ? 0 : -EPROTO;
        }
    }
    (void)close(fd);
    return result;
}

static void ifreq_for(const char *name, struct ifreq *ifr)
{
    memset(ifr, 0, sizeof *ifr);
    memcpy(ifr->ifr_name, name, strlen(name) + 1u); /* < IFNAMSIZ: checked at open */
}

/* ------------------------------------------------------------ configuration */

void rr_sc_config_default(rr_sc_config *cfg)
{
    if (cfg == NULL) {
        return;
    }
    memset(cfg, 0, sizeof *cfg);
    cfg->fd = 1;
    cfg->err_mask = RR_SC_ERR_ALL;
    cfg->tx_retries = 8;
    cfg->tx_retry_wait_us = 1000;
    cfg->link_poll_ms = 100;
    cfg->reopen_ms = 1000;
}

static int config_valid(const rr_sc_config *c)
{
    unsigned i;
    if (c->n_filters > RR_SC_MAX_FILTERS || c->rcvbuf_bytes < 0 || c->tx_retries > 1000u ||
        c->tx_retry_wait_us > 1000000u || c->link_poll_ms < 1u || c->link_poll_ms > 60000u ||
        c->reopen_ms < 1u || c->reopen_ms > 60000u || c->err_mask > CAN_ERR_MASK) {
        return 0;
    }
    for (i = 0; i < c->n_filters; ++i) {
        const rr_sc_filter *f = &c->filters[i];
        uint32_t wide = (f->flags & RR_CAN_FLAG_EFF) != 0u ? CAN_EFF_MASK : CAN_SFF_MASK;
        if (f->id > wide || f->mask > wide ||
            (f->flags & ~(unsigned)(RR_CAN_FLAG_EFF | RR_CAN_FLAG_RTR | RR_SC_FILTER_INVERT)) != 0u) {
            return 0;
        }
    }
    return 1;
}

/* ------------------------------------------------------------------- sockets */

static void drop_socket(rr_sc_bus *bus, rr_sc_iface *f)
{
    if (f->sock >= 0) {
        (void)epoll_ctl(bus->epfd, EPOLL_CTL_DEL, f->sock, NULL);
        (void)close(f->sock);
    }
    f->sock = -1;
    f->ifindex = 0;
    f->drops_base += f->ovfl_last;
    f->ovfl_last = 0;
}

/* Open, configure and bind the socket of f (f->name, f->cfg), register it
 * with the epoll set under `idx`, and learn the link's MTU, flags and kind. */
static rr_sc_status open_socket(rr_sc_bus *bus, rr_sc_iface *f, uint8_t idx)
{
    const rr_sc_config *c = &f->cfg;
    struct can_filter kf[RR_SC_MAX_FILTERS];
    struct sockaddr_can addr;
    struct epoll_event ev;
    struct ifreq ifr;
    char kind[32];
    unsigned ifindex;
    int s, one = 1, r;
    unsigned i;

    ifindex = if_nametoindex(f->name);
    if (ifindex == 0u) {
        return fail(bus, RR_SC_E_NODEV, errno != 0 ? errno : ENODEV);
    }
    s = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (s < 0) {
        return fail(bus, RR_SC_E_SOCKET, errno);
    }
    ifreq_for(f->name, &ifr);
    if (ioctl(s, SIOCGIFHWADDR, &ifr) < 0) {
        r = errno;
        (void)close(s);
        return fail(bus, r == ENODEV ? RR_SC_E_NODEV : RR_SC_E_SOCKET, r);
    }
    if (ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) {
        (void)close(s);
        return fail(bus, RR_SC_E_NOTCAN, EINVAL);
    }
    ifreq_for(f->name, &ifr);
    if (ioctl(s, SIOCGIFMTU, &ifr) < 0) {
        r = errno;
        (void)close(s);
        return fail(bus, RR_SC_E_SOCKET, r);
    }
    f->mtu = (uint16_t)ifr.ifr_mtu;
    f->fd_on = (uint8_t)(c->fd != 0u && ifr.ifr_mtu == (int)CANFD_MTU);

    if (f->fd_on && setsockopt(s, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &one, sizeof one) < 0) {
        goto sockopt_failed;
    }
    if (c->n_filters > 0u) {
        for (i = 0; i < c->n_filters; ++i) {
            const rr_sc_filter *cf = &c->filters[i];
            canid_t eff = (cf->flags & RR_CAN_FLAG_EFF) != 0u ? CAN_EFF_FLAG : 0u;
            canid_t rtr = (cf->flags & RR_CAN_FLAG_RTR) != 0u ? CAN_RTR_FLAG : 0u;
            kf[i].can_id = cf->id | eff | rtr |
                           ((cf->flags & RR_SC_FILTER_INVERT) != 0u ? CAN_INV_FILTER : 0u);
            /* Always match the EFF and RTR bits: a filter is for one id format
             * and one frame type, as documented. */
            kf[i].can_mask = cf->mask | CAN_EFF_FLAG | CAN_RTR_FLAG;
        }
        if (setsockopt(s, SOL_CAN_RAW, CAN_RAW_FILTER, kf,
                       (socklen_t)(sizeof kf[0] * c->n_filters)) < 0) {
            goto sockopt_failed;
        }
    }
    {
        can_err_mask_t em = c->err_mask;
        if (em != 0u && setsockopt(s, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &em, sizeof em) < 0) {
            goto sockopt_failed;
        }
    }
    if (c->recv_own != 0u &&
        setsockopt(s, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &one, sizeof one) < 0) {
        goto sockopt_failed;
    }
    if (setsockopt(s, SOL_SOCKET, SO_TIMESTAMP, &one, sizeof one) < 0 ||
        setsockopt(s, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one) < 0) {
        goto sockopt_failed;
    }
    if (c->rcvbuf_bytes > 0) {
        int rb = c->rcvbuf_bytes;
        if (setsockopt(s, SOL_SOCKET, SO_RCVBUF, &rb, sizeof rb) < 0) {
            goto sockopt_failed;
        }
    }
    {
        /* What the kernel granted: SO_RCVBUF is capped by net.core.rmem_max
         * without an error, and Linux reports twice the usable size. */
        int got = 0;
        socklen_t len = sizeof got;
        f->rcvbuf_bytes = (getsockopt(s, SOL_SOCKET, SO_RCVBUF, &got, &len) == 0 && got > 0)
                              ? (int32_t)(got / 2)
                              : 0;
    }
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = (int)ifindex;
    if (bind(s, (const struct sockaddr *)(const void *)&addr, sizeof addr) < 0) {
        r = errno;
        (void)close(s);
        return fail(bus, r == ENODEV ? RR_SC_E_NODEV : RR_SC_E_SOCKET, r);
    }
    r = link_kind((int)ifindex, kind, sizeof kind);
    if (r < 0) {
        (void)close(s);
        return fail(bus, r == -ENODEV ? RR_SC_E_NODEV : RR_SC_E_NETLINK, -r);
    }
    f->controller = (uint8_t)(strcmp(kind, "can") == 0);
    ifreq_for(f->name, &ifr);
    if (ioctl(s, SIOCGIFFLAGS, &ifr) < 0) {
        r = errno;
        (void)close(s);
        return fail(bus, r == ENODEV ? RR_SC_E_NODEV : RR_SC_E_SOCKET, r);
    }
    memset(&ev, 0, sizeof ev);
    ev.events = EPOLLIN;
    ev.data.u32 = idx;
    if (epoll_ctl(bus->epfd, EPOLL_CTL_ADD, s, &ev) < 0) {
        r = errno;
        (void)close(s);
        return fail(bus, RR_SC_E_EPOLL, r);
    }
    f->sock = s;
    f->ifindex = (int)ifindex;
    f->up = (uint8_t)((ifr.ifr_flags & IFF_UP) != 0);
    f->ovfl_last = 0;
    return RR_SC_OK;

sockopt_failed:
    r = errno;
    (void)close(s);
    return fail(bus, RR_SC_E_SOCKET, r);
}

/* ------------------------------------------------------------------ the bus */

rr_sc_status rr_sc_bus_init(rr_sc_bus *bus)
{
    unsigned i;
    if (bus == NULL) {
        return RR_SC_E_ARG;
    }
    memset(bus, 0, sizeof *bus);
    for (i = 0; i < RR_SC_MAX_IFACES; ++i) {
        bus->ifs[i].sock = -1;
    }
    bus->epfd = epoll_create1(EPOLL_CLOEXEC);
    if (bus->epfd < 0) {
        bus->last_errno = errno;
        return RR_SC_E_EPOLL;
    }
    bus->magic = RR_SC_MAGIC;
    return RR_SC_OK;
}

void rr_sc_bus_close(rr_sc_bus *bus)
{
    unsigned i;
    if (!bus_ok(bus)) {
        return;
    }
    for (i = 0; i < bus->n_ifaces; ++i) {
        if (bus->ifs[i].sock >= 0) {
            (void)close(bus->ifs[i].sock);
            bus->ifs[i].sock = -1;
        }
    }
    (void)close(bus->epfd);
    bus->epfd = -1;
    bus->n_ifaces = 0;
    bus->magic = 0;
}

rr_sc_status rr_sc_open(rr_sc_bus *bus, const char *ifname, const rr_sc_config *cfg, uint8_t *index)
{
    rr_sc_iface *f;
    rr_sc_status st;
    size_t n;
    uint8_t idx;

    if (bus == NULL || ifname == NULL) {
        return RR_SC_E_ARG;
    }
    if (!bus_ok(bus)) {
        return RR_SC_E_STATE;
    }
    n = strnlen(ifname, RR_SC_IFNAME_SIZE);
    if (n == 0u || n >= RR_SC_IFNAME_SIZE || (cfg != NULL && !config_valid(cfg))) {
        return fail(bus, RR_SC_E_ARG, EINVAL);
    }
    if (bus->n_ifaces >= RR_SC_MAX_IFACES) {
        return fail(bus, RR_SC_E_FULL, EMFILE);
    }
    idx = bus->n_ifaces;
    f = &bus->ifs[idx];
    memset(f, 0, sizeof *f);
    f->sock = -1;
    if (cfg != NULL) {
        f->cfg = *cfg;
    } else {
        rr_sc_config_default(&f->cfg);
    }
    memcpy(f->name, ifname, n + 1u);
    st = open_socket(bus, f, idx);
    if (st != RR_SC_OK) {
        memset(f, 0, sizeof *f);
        f->sock = -1;
        return st;
    }
    f->told_up = f->up;
    f->next_check_us = mono_us();
    bus->n_ifaces = (uint8_t)(idx + 1u);
    if (index != NULL) {
        *index = idx;
    }
    return RR_SC_OK;
}

/* ------------------------------------------------------------------ receive */

static void link_lost(rr_sc_bus *bus, rr_sc_iface *f, int err, int64_t now)
{
    if (err == ENODEV || err == ENXIO) {
        /* The interface was deleted: the socket is bound to a dead index and
         * will never receive again. Look for the name from now on. */
        drop_socket(bus, f);
        f->down_errno = ENODEV;
        f->next_check_us = now + (int64_t)f->cfg.reopen_ms * 1000;
    } else {
        f->down_errno = ENETDOWN;
        f->next_check_us = now; /* it may be back already */
    }
    f->up = 0;
    f->down_latched = 1;
}

static void fill_link_event(rr_sc_iface *f, uint8_t idx, rr_sc_event_kind kind, rr_sc_event *ev)
{
    uint64_t total = f->drops_base + f->ovfl_last;
    memset(ev, 0, sizeof *ev);
    ev->kind = kind;
    ev->iface = idx;
    ev->sys_errno = kind == RR_SC_EV_LINK_DOWN ? f->down_errno : 0;
    ev->t_us = real_us();
    ev->drops_total = total;
    ev->drops_new = (uint32_t)(total - f->drops_told);
    f->drops_told = total;
}

/* Poll down links, re-open vanished ones, and report what the caller has not
 * been told yet. Returns 1 with *ev filled, else 0. */
static int service_links(rr_sc_bus *bus, int64_t now, rr_sc_event *ev)
{
    unsigned k;
    for (k = 0; k < bus->n_ifaces; ++k) {
        uint8_t idx = (uint8_t)((bus->rr_next + k) % bus->n_ifaces);
        rr_sc_iface *f = &bus->ifs[idx];
        if (!f->up && now >= f->next_check_us) {
            if (f->sock < 0) {
                int keep_errno = bus->last_errno;
                f->next_check_us = now + (int64_t)f->cfg.reopen_ms * 1000;
                if (open_socket(bus, f, idx) == RR_SC_OK) {
                    f->reopens++;
                    /* Back but maybe still down: poll it at the link rate. */
                    f->next_check_us = now + (int64_t)f->cfg.link_poll_ms * 1000;
                }
                bus->last_errno = keep_errno; /* a failed attempt is expected, not news */
            } else {
                struct ifreq ifr;
                ifreq_for(f->name, &ifr);
                f->next_check_us = now + (int64_t)f->cfg.link_poll_ms * 1000;
                if (ioctl(f->sock, SIOCGIFFLAGS, &ifr) == 0) {
                    f->up = (uint8_t)((ifr.ifr_flags & IFF_UP) != 0);
                } else if (errno == ENODEV || errno == ENXIO) {
                    link_lost(bus, f, ENODEV, now);
                }
            }
        }
        if (f->told_up && (f->down_latched || !f->up)) {
            f->told_up = 0;
            f->down_latched = 0;
            fill_link_event(f, idx, RR_SC_EV_LINK_DOWN, ev);
            return 1;
        }
        f->down_latched = 0;
        if (!f->told_up && f->up) {
            f->told_up = 1;
            fill_link_event(f, idx, RR_SC_EV_LINK_UP, ev);
            return 1;
        }
    }
    return 0;
}

/* Read one datagram from interface idx. 1: *ev filled; 0: nothing to report
 * now; negative: an error status. */
static int read_one(rr_sc_bus *bus, uint8_t idx, int64_t now, rr_sc_event *ev)
{
    rr_sc_iface *f = &bus->ifs[idx];
    struct canfd_frame kf;
    struct iovec iov;
    struct msghdr msg;
    struct cmsghdr *cm;
    union {
        struct cmsghdr align;
        unsigned char b[CMSG_SPACE(sizeof(struct timeval)) + CMSG_SPACE(sizeof(uint32_t)) + 64];
    } ctl;
    rr_time_us t = 0;
    uint64_t total;
    ssize_t n;

    if (f->sock < 0) {
        return 0;
    }
    iov.iov_base = &kf;
    iov.iov_len = sizeof kf;
    memset(&msg, 0, sizeof msg);
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = ctl.b;
    msg.msg_controllen = sizeof ctl.b;
    n = recvmsg(f->sock, &msg, MSG_DONTWAIT);
    if (n < 0) {
        int err = errno;
        if (err == EAGAIN || err == EWOULDBLOCK || err == EINTR) {
            return 0;
        }
        if (err == ENETDOWN || err == ENODEV || err == ENXIO) {
            link_lost(bus, f, err, now);
            return 0; /* service_links reports it */
        }
        return fail(bus, RR_SC_E_IO, err);
    }
    memset(ev, 0, sizeof *ev);
    if (rr_sc_frame_from_linux(&kf, (size_t)n, &ev->frame) != RR_SC_OK) {
        return 0; /* not a frame we can represent: skipped, as documented */
    }
    for (cm = CMSG_FIRSTHDR(&msg); cm != NULL; cm = CMSG_NXTHDR(&msg, cm)) {
        if (cm->cmsg_level != SOL_SOCKET) {
            continue;
        }
        if (cm->cmsg_type == SCM_TIMESTAMP && cm->cmsg_len >= CMSG_LEN(sizeof(struct timeval))) {
            struct timeval tv;
            memcpy(&tv, CMSG_DATA(cm), sizeof tv);
            t = (rr_time_us)tv.tv_sec * 1000000 + (rr_time_us)tv.tv_usec;
        } else if (cm->cmsg_type == SO_RXQ_OVFL && cm->cmsg_len >= CMSG_LEN(sizeof(uint32_t))) {
            uint32_t o;
            memcpy(&o, CMSG_DATA(cm), sizeof o);
            /* The kernel counter only grows for one socket. */
            if (o > f->ovfl_last) {
                f->ovfl_last = o;
            }
        }
    }
    ev->kind = (ev->frame.flags & RR_CAN_FLAG_ERR) != 0u ? RR_SC_EV_ERROR_FRAME : RR_SC_EV_FRAME;
    ev->iface = idx;
    ev->t_us = t != 0 ? t : real_us();
    total = f->drops_base + f->ovfl_last;
    ev->drops_total = total;
    ev->drops_new = (uint32_t)(total - f->drops_told);
    f->drops_told = total;
    if (ev->kind == RR_SC_EV_ERROR_FRAME) {
        (void)rr_sc_classify_error(&ev->frame, &ev->err);
    }
    f->rx_frames++;
    return 1;
}

/* Is the link of f up right now (a flags query)? */
static int link_is_up(const rr_sc_iface *f)
{
    struct ifreq ifr;
    if (f->sock < 0) {
        return 0;
    }
    ifreq_for(f->name, &ifr);
    return ioctl(f->sock, SIOCGIFFLAGS, &ifr) == 0 && (ifr.ifr_flags & IFF_UP) != 0;
}

/* Deliver a frame held back behind a LINK_UP event. 1 if *ev was filled. */
static int take_pending(rr_sc_bus *bus, rr_sc_event *ev)
{
    unsigned i;
    for (i = 0; i < bus->n_ifaces; ++i) {
        rr_sc_iface *f = &bus->ifs[i];
        if (f->has_pending) {
            *ev = f->pending;
            f->has_pending = 0;
            return 1;
        }
    }
    return 0;
}

/* Milliseconds until the next link check, or -1 if no link needs one. */
static int next_check_ms(const rr_sc_bus *bus, int64_t now)
{
    int64_t soonest = -1;
    unsigned i;
    for (i = 0; i < bus->n_ifaces; ++i) {
        const rr_sc_iface *f = &bus->ifs[i];
        if (!f->up) {
            int64_t d = f->next_check_us - now;
            if (d < 0) {
                d = 0;
            }
            if (soonest < 0 || d < soonest) {
                soonest = d;
            }
        }
    }
    return soonest < 0 ? -1 : (int)((soonest + 999) / 1000);
}

rr_sc_status rr_sc_recv(rr_sc_bus *bus, int32_t timeout_ms, rr_sc_event *ev)
{
    struct epoll_event evs[RR_SC_MAX_IFACES];
    int64_t deadline;

    if (bus == NULL || ev == NULL) {
        return RR_SC_E_ARG;
    }
    if (!bus_ok(bus)) {
        return RR_SC_E_STATE;
    }
    deadline = timeout_ms < 0 ? -1 : mono_us() + (int64_t)timeout_ms * 1000;
    for (;;) {
        int64_t now = mono_us();
        int wait_ms, check_ms, n, i;
        unsigned k;
        uint8_t ready[RR_SC_MAX_IFACES];

        if (service_links(bus, now, ev) || take_pending(bus, ev)) {
            return RR_SC_OK;
        }
        if (deadline < 0) {
            wait_ms = -1;
        } else {
            int64_t left = deadline - now;
            wait_ms = left <= 0 ? 0 : (int)((left + 999) / 1000);
        }
        check_ms = next_check_ms(bus, now);
        if (check_ms >= 0 && (wait_ms < 0 || check_ms < wait_ms)) {
            wait_ms = check_ms;
        }
        n = epoll_wait(bus->epfd, evs, RR_SC_MAX_IFACES, wait_ms);
        if (n < 0) {
            if (errno == EINTR) {
                return RR_SC_INTERRUPTED;
            }
            return fail(bus, RR_SC_E_EPOLL, errno);
        }
        memset(ready, 0, sizeof ready);
        for (i = 0; i < n; ++i) {
            if (evs[i].data.u32 < bus->n_ifaces) {
                ready[evs[i].data.u32] = 1;
            }
        }
        now = mono_us();
        for (k = 0; k < bus->n_ifaces; ++k) {
            uint8_t idx = (uint8_t)((bus->rr_next + k) % bus->n_ifaces);
            int r;
            if (!ready[idx]) {
                continue;
            }
            r = read_one(bus, idx, now, ev);
            if (r < 0) {
                return (rr_sc_status)r;
            }
            if (r > 0) {
                rr_sc_iface *f = &bus->ifs[idx];
                bus->rr_next = (uint8_t)((idx + 1u) % bus->n_ifaces);
                if (!f->told_up && link_is_up(f)) {
                    /* The link came back before the poll noticed: say so
                     * first, and deliver this frame on the next call. */
                    f->up = 1;
                    f->pending = *ev;
                    f->has_pending = 1;
                    if (service_links(bus, mono_us(), ev)) {
                        return RR_SC_OK;
                    }
                    *ev = f->pending;
                    f->has_pending = 0;
                }
                /* Otherwise it is a frame queued before the link went down:
                 * delivered as it is. */
                return RR_SC_OK;
            }
        }
        if (deadline >= 0 && mono_us() >= deadline) {
            /* One last look, so that a link change at the deadline is not lost. */
            if (service_links(bus, mono_us(), ev)) {
                return RR_SC_OK;
            }
            return RR_SC_TIMEOUT;
        }
    }
}

/* --------------------------------------------------------------------- send */

static void sleep_us(uint32_t us)
{
    struct timespec ts, rem;
    ts.tv_sec = (time_t)(us / 1000000u);
    ts.tv_nsec = (long)(us % 1000000u) * 1000L;
    while (nanosleep(&ts, &rem) != 0 && errno == EINTR) {
        ts = rem;
    }
}

rr_sc_status rr_sc_send(rr_sc_bus *bus, uint8_t index, const rr_can_frame *frame)
{
    struct canfd_frame kf;
    rr_sc_iface *f;
    unsigned attempt;
    int size;

    if (bus == NULL || frame == NULL) {
        return RR_SC_E_ARG;
    }
    if (!bus_ok(bus)) {
        return RR_SC_E_STATE;
    }
    if (index >= bus->n_ifaces) {
        return fail(bus, RR_SC_E_ARG, EINVAL);
    }
    f = &bus->ifs[index];
    size = rr_sc_frame_to_linux(frame, &kf);
    if (size < 0) {
        return fail(bus, (rr_sc_status)size, EINVAL);
    }
    if ((frame->flags & RR_CAN_FLAG_ERR) != 0u && f->controller) {
        return fail(bus, RR_SC_E_FRAME, EINVAL);
    }
    if (f->sock < 0) {
        return fail(bus, RR_SC_E_LINKDOWN, ENODEV);
    }
    if (size == (int)CANFD_MTU && !f->fd_on) {
        return fail(bus, RR_SC_E_NOFD, EINVAL);
    }
    for (attempt = 0;; ++attempt) {
        ssize_t n = send(f->sock, &kf, (size_t)size, MSG_DONTWAIT);
        int err;
        if (n == (ssize_t)size) {
            f->tx_frames++;
            return RR_SC_OK;
        }
        err = n < 0 ? errno : EIO;
        if (err == ENOBUFS || err == EAGAIN || err == EWOULDBLOCK || err == EINTR) {
            if (attempt >= f->cfg.tx_retries) {
                return fail(bus, RR_SC_E_TXFULL, err);
            }
            if (err != EINTR) {
                sleep_us(f->cfg.tx_retry_wait_us);
            }
            continue;
        }
        if (err == ENETDOWN || err == ENODEV || err == ENXIO) {
            link_lost(bus, f, err, mono_us());
            return fail(bus, RR_SC_E_LINKDOWN, err);
        }
        return fail(bus, RR_SC_E_IO, err);
    }
}

/* ------------------------------------------------------------ introspection */

rr_sc_status rr_sc_get_info(const rr_sc_bus *bus, uint8_t index, rr_sc_iface_info *info)
{
    const rr_sc_iface *f;
    if (bus == NULL || info == NULL) {
        return RR_SC_E_ARG;
    }
    if (!bus_ok(bus)) {
        return RR_SC_E_STATE;
    }
    if (index >= bus->n_ifaces) {
        return RR_SC_E_ARG;
    }
    f = &bus->ifs[index];
    memset(info, 0, sizeof *info);
    memcpy(info->name, f->name, sizeof info->name);
    info->ifindex = f->ifindex;
    info->present = (uint8_t)(f->sock >= 0);
    info->up = f->up;
    info->fd = f->fd_on;
    info->controller = f->controller;
    info->mtu = f->mtu;
    info->rx_frames = f->rx_frames;
    info->tx_frames = f->tx_frames;
    info->drops_total = f->drops_base + f->ovfl_last;
    info->reopens = f->reopens;
    info->rcvbuf_bytes = f->rcvbuf_bytes;
    return RR_SC_OK;
}

rr_sc_status rr_sc_get_ctrl_state(rr_sc_bus *bus, uint8_t index, rr_sc_ctrl_state *state)
{
    rr_sc_iface *f;
    int st = -1;
    if (bus == NULL || state == NULL) {
        return RR_SC_E_ARG;
    }
    if (!bus_ok(bus)) {
        return RR_SC_E_STATE;
    }
    if (index >= bus->n_ifaces) {
        return fail(bus, RR_SC_E_ARG, EINVAL);
    }
    f = &bus->ifs[index];
    if (f->sock < 0) {
        return fail(bus, RR_SC_E_LINKDOWN, ENODEV);
    }
    if (!f->controller) {
        *state = RR_SC_STATE_NOT_CONTROLLER;
        return RR_SC_OK;
    }
    errno = 0;
    if (can_get_state(f->name, &st) != 0) {
        return fail(bus, RR_SC_E_NETLINK, errno);
    }
    switch (st) {
    case CAN_STATE_ERROR_ACTIVE: *state = RR_SC_STATE_ACTIVE; break;
    case CAN_STATE_ERROR_WARNING: *state = RR_SC_STATE_WARNING; break;
    case CAN_STATE_ERROR_PASSIVE: *state = RR_SC_STATE_PASSIVE; break;
    case CAN_STATE_BUS_OFF: *state = RR_SC_STATE_BUS_OFF; break;
    case CAN_STATE_STOPPED: *state = RR_SC_STATE_STOPPED; break;
    case CAN_STATE_SLEEPING: *state = RR_SC_STATE_SLEEPING; break;
    default: *state = RR_SC_STATE_UNKNOWN; break;
    }
    return RR_SC_OK;
}

rr_sc_status rr_sc_restart(rr_sc_bus *bus, uint8_t index)
{
    rr_sc_iface *f;
    if (bus == NULL) {
        return RR_SC_E_ARG;
    }
    if (!bus_ok(bus)) {
        return RR_SC_E_STATE;
    }
    if (index >= bus->n_ifaces) {
        return fail(bus, RR_SC_E_ARG, EINVAL);
    }
    f = &bus->ifs[index];
    if (f->sock < 0) {
        return fail(bus, RR_SC_E_LINKDOWN, ENODEV);
    }
    if (!f->controller) {
        return fail(bus, RR_SC_E_NOTCTRL, EOPNOTSUPP);
    }
    errno = 0;
    if (can_do_restart(f->name) != 0) {
        return fail(bus, RR_SC_E_NETLINK, errno);
    }
    return RR_SC_OK;
}

int rr_sc_errno(const rr_sc_bus *bus)
{
    return bus == NULL ? 0 : bus->last_errno;
}

int rr_sc_bus_fd(const rr_sc_bus *bus)
{
    return bus_ok(bus) ? bus->epfd : -1;
}

const char *rr_sc_status_str(rr_sc_status s)
{
    switch (s) {
    case RR_SC_OK: return "ok";
    case RR_SC_TIMEOUT: return "timeout";
    case RR_SC_INTERRUPTED: return "interrupted by a signal";
    case RR_SC_E_ARG: return "bad argument";
    case RR_SC_E_STATE: return "bus not initialised";
    case RR_SC_E_FULL: return "too many interfaces on the bus";
    case RR_SC_E_NODEV: return "no such interface";
    case RR_SC_E_NOTCAN: return "not a CAN interface";
    case RR_SC_E_SOCKET: return "CAN socket setup failed";
    case RR_SC_E_EPOLL: return "epoll failed";
    case RR_SC_E_FRAME: return "invalid frame";
    case RR_SC_E_NOFD: return "CAN FD frame on a classic CAN interface";
    case RR_SC_E_LINKDOWN: return "link down";
    case RR_SC_E_TXFULL: return "transmit queue full";
    case RR_SC_E_IO: return "I/O error";
    case RR_SC_E_NOTCTRL: return "link has no CAN controller";
    case RR_SC_E_NETLINK: return "netlink query failed";
    }
    return "unknown status";
}

const char *rr_sc_ctrl_state_str(rr_sc_ctrl_state s)
{
    switch (s) {
    case RR_SC_STATE_UNKNOWN: return "unknown";
    case RR_SC_STATE_ACTIVE: return "error-active";
    case RR_SC_STATE_WARNING: return "error-warning";
    case RR_SC_STATE_PASSIVE: return "error-passive";
    case RR_SC_STATE_BUS_OFF: return "bus-off";
    case RR_SC_STATE_STOPPED: return "stopped";
    case RR_SC_STATE_SLEEPING: return "sleeping";
    case RR_SC_STATE_NOT_CONTROLLER: return "no controller";
    }
    return "unknown";
}
