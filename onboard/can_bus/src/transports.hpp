#pragma once
// Internal: the concrete transports behind open_can_transport(). Not installed; use the URL API.
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <memory>
#include <stdexcept>
#include <string>

#include "polibot/can_bus/can_transport.hpp"

namespace polibot::can_bus::detail {

// `spec` is the URL without its scheme ("vcan0?filter=...", "239.255.76.68:7668", "/path.log").
std::unique_ptr<CanTransport> open_socketcan(const std::string& url, const std::string& spec,
                                             CanDirection direction);
std::unique_ptr<CanTransport> open_udpbus(const std::string& url, const std::string& spec,
                                          CanDirection direction);
std::unique_ptr<CanTransport> open_candump(const std::string& url, const std::string& spec);

// Decodes one user-space-bus datagram (format in udpbus_transport.cpp). Returns false for anything
// that is not exactly a valid datagram: wrong size, magic or version, dlc > 8, unknown flag bits.
// Never reads beyond size. (Separate from the socket so that it can be fuzzed.)
bool decode_udpbus_datagram(const uint8_t* d, size_t size, CanFrame& out, uint64_t* sender,
                            uint32_t* seq);

// Human-readable errno, e.g. "Address family not supported by protocol (EAFNOSUPPORT)".
std::string errno_text(int err);

// What the socket-based transports (socketcan, udpbus) share: the URL, the descriptor, the
// statistics, and init-time errors that close the socket and name the URL and the cause.
class SocketTransport : public CanTransport {
 public:
  explicit SocketTransport(const std::string& url) : url_(url) {}
  ~SocketTransport() override {
    if (fd_ >= 0) close(fd_);
  }
  int poll_fd() const override { return fd_; }
  const char* name() const override { return url_.c_str(); }
  Stats stats() const override { return stats_; }

 protected:
  [[noreturn]] void fail(const std::string& why) {
    if (fd_ >= 0) close(fd_);
    fd_ = -1;
    throw std::runtime_error("CAN bus URL '" + url_ + "': " + why);
  }
  [[noreturn]] void fail_errno(const char* what) {
    fail(std::string(what) + " failed: " + errno_text(errno));
  }
  // After a non-blocking receive returned < 0 (errno set): true to try again (EINTR, or data
  // arrived within timeout_ms), false to stop reading. A real error is counted; the socket is
  // waited on at most once per read call and only while nothing was read yet.
  bool retry_after_empty_receive(int frames_read, bool* waited, int timeout_ms) {
    if (errno == EINTR) return true;
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      ++stats_.rx_errors;
      return false;
    }
    if (frames_read > 0 || *waited || timeout_ms == 0) return false;
    pollfd p{fd_, POLLIN, 0};
    *waited = true;
    return poll(&p, 1, timeout_ms) > 0;
  }

  std::string url_;
  int fd_ = -1;
  Stats stats_;
};

}  // namespace polibot::can_bus::detail
