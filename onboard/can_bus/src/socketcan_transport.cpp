// "socketcan:<iface>[?filter=id:mask,...]" — Linux SocketCAN raw socket: non-blocking, poll(),
// kernel receive timestamps (SO_TIMESTAMP), error frames (CAN_RAW_ERR_FILTER = CAN_ERR_MASK) and
// kernel receive-queue drops (SO_RXQ_OVFL). Exercised on vcan0 in the HIL test (this CI kernel has
// no AF_CAN).
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "transports.hpp"

#ifndef SO_RXQ_OVFL
#define SO_RXQ_OVFL 40
#endif

namespace polibot::can_bus {
namespace {

class SocketCanTransport final : public detail::SocketTransport {
 public:
  SocketCanTransport(const std::string& url, const std::string& spec, CanDirection direction)
      : SocketTransport(url) {
    std::string iface = spec;
    std::vector<can_filter> filters;
    const size_t q = spec.find('?');
    if (q != std::string::npos) {
      iface = spec.substr(0, q);
      parse_options(spec.substr(q + 1), filters);
    }
    if (iface.empty() || iface.size() >= IFNAMSIZ) fail("bad interface name '" + iface + "'");

    fd_ = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (fd_ < 0) fail_errno("socket(PF_CAN, SOCK_RAW, CAN_RAW)");
    const unsigned index = if_nametoindex(iface.c_str());
    if (index == 0) fail_errno(("interface '" + iface + "'").c_str());
    // Send only: no error frames and (below) no acceptance filter, the kernel's send-only use
    // (can.rst, RAW socket option CAN_RAW_FILTER): nothing is queued for this socket.
    const bool send_only = direction == CanDirection::kSendOnly;
    const can_err_mask_t err_mask = send_only ? 0 : CAN_ERR_MASK;
    if (setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0) {
      fail_errno("CAN_RAW_ERR_FILTER");
    }
    if (send_only && setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, nullptr, 0) < 0)
      fail_errno("CAN_RAW_FILTER (send only)");
    if (!send_only && !filters.empty() &&
        setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                   static_cast<socklen_t>(filters.size() * sizeof(can_filter))) < 0) {
      fail_errno("CAN_RAW_FILTER");
    }
    const int one = 1;
    if (setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMP, &one, sizeof one) < 0) fail_errno("SO_TIMESTAMP");
    setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one);  // best effort (drop counter)
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(index);
    if (bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) fail_errno("bind");
  }
  bool send(const CanFrame& f) override {
    can_frame cf{};
    if (f.flags & CanFrame::kFlagExtended) {
      cf.can_id = (f.id & CAN_EFF_MASK) | CAN_EFF_FLAG;
    } else {
      cf.can_id = f.id & CAN_SFF_MASK;
    }
    if (f.flags & CanFrame::kFlagRemote) cf.can_id |= CAN_RTR_FLAG;
    cf.can_dlc = f.dlc > 8 ? 8 : f.dlc;
    std::memcpy(cf.data, f.data, 8);
    const ssize_t n = write(fd_, &cf, sizeof cf);
    if (n != static_cast<ssize_t>(sizeof cf)) {
      ++stats_.tx_errors;  // EAGAIN/ENOBUFS: tx queue full, or bus off
      return false;
    }
    ++stats_.tx;
    return true;
  }

  int receive(CanFrame* out, int max_frames, int timeout_ms) override {
    int n = 0;
    bool waited = false;
    while (n < max_frames) {
      can_frame cf{};
      iovec iov{&cf, sizeof cf};
      alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timeval)) + CMSG_SPACE(sizeof(uint32_t))];
      msghdr msg{};
      msg.msg_iov = &iov;
      msg.msg_iovlen = 1;
      msg.msg_control = control;
      msg.msg_controllen = sizeof control;
      const ssize_t r = recvmsg(fd_, &msg, MSG_DONTWAIT);
      if (r < 0) {
        if (retry_after_empty_receive(n, &waited, timeout_ms)) continue;
        break;
      }
      if (r != static_cast<ssize_t>(sizeof cf)) {  // CAN FD frame or truncated
        ++stats_.rx_errors;
        continue;
      }
      CanFrame& f = out[n++];
      f = CanFrame{};
      if (cf.can_id & CAN_ERR_FLAG) {
        f.flags |= CanFrame::kFlagError;
        f.id = cf.can_id & CAN_ERR_MASK;
        ++stats_.error_frames;
      } else if (cf.can_id & CAN_EFF_FLAG) {
        f.flags |= CanFrame::kFlagExtended;
        f.id = cf.can_id & CAN_EFF_MASK;
      } else {
        f.id = cf.can_id & CAN_SFF_MASK;
      }
      if (cf.can_id & CAN_RTR_FLAG) f.flags |= CanFrame::kFlagRemote;
      f.dlc = cf.can_dlc > 8 ? 8 : cf.can_dlc;
      std::memcpy(f.data, cf.data, 8);
      for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
        if (c->cmsg_level != SOL_SOCKET) continue;
        if (c->cmsg_type == SCM_TIMESTAMP) {
          timeval tv;
          std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
          f.timestamp_us = static_cast<int64_t>(tv.tv_sec) * 1000000 + tv.tv_usec;
        } else if (c->cmsg_type == SO_RXQ_OVFL) {
          uint32_t drops;
          std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
          stats_.dropped = drops;  // cumulative kernel count for this socket
        }
      }
      ++stats_.rx;
    }
    return n;
  }

 private:
  // "filter=0x100:0x7FF,0x110:0x7F0" (id:mask; an id with bit 31 or > 0x7FF is extended).
  void parse_options(const std::string& options, std::vector<can_filter>& filters) {
    if (options.rfind("filter=", 0) != 0)
      fail("unknown option '" + options + "' (filter=id:mask,...)");
    std::string list = options.substr(7);
    size_t pos = 0;
    while (pos <= list.size()) {
      const size_t comma = list.find(',', pos);
      const std::string item =
          list.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
      const size_t colon = item.find(':');
      if (item.empty() || colon == std::string::npos)
        fail("bad filter '" + item + "' (expected id:mask)");
      char* end = nullptr;
      const std::string id_text = item.substr(0, colon), mask_text = item.substr(colon + 1);
      const unsigned long id = std::strtoul(id_text.c_str(), &end, 0);
      if (id_text.empty() || *end) fail("bad filter id '" + id_text + "'");
      const unsigned long mask = std::strtoul(mask_text.c_str(), &end, 0);
      if (mask_text.empty() || *end) fail("bad filter mask '" + mask_text + "'");
      if (id > CAN_EFF_MASK || mask > CAN_EFF_MASK) fail("filter '" + item + "' exceeds 29 bits");
      can_filter f{};
      f.can_id = static_cast<canid_t>(id);
      // Match the frame format too (standard filters do not accept extended frames); RTR frames
      // pass so the decoder counts them.
      f.can_mask = static_cast<canid_t>(mask) | CAN_EFF_FLAG;
      if (id > CAN_SFF_MASK) f.can_id |= CAN_EFF_FLAG;
      filters.push_back(f);
      if (comma == std::string::npos) break;
      pos = comma + 1;
    }
  }
};

}  // namespace

namespace detail {
std::unique_ptr<CanTransport> open_socketcan(const std::string& url, const std::string& spec,
                                             CanDirection direction) {
  return std::make_unique<SocketCanTransport>(url, spec, direction);
}
}  // namespace detail

}  // namespace polibot::can_bus
