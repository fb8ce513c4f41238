#pragma once
// One small interface for every way the stack reaches a CAN bus:
//   "socketcan:vcan0"                  Linux SocketCAN raw socket (can0, vcan0, ...). Non-blocking,
//   "socketcan:can0?filter=0x100:0x7FF,0x110:0x7F0"   poll()-driven, SO_TIMESTAMP kernel receive
//                                      timestamps, error frames enabled (CAN_ERR_MASK) and returned
//                                      with CanFrame::kFlagError, optional id:mask acceptance
//                                      filters.
//   "udpbus:239.255.76.68:7668"        user-space bus for machines without AF_CAN (CI): UDP
//   multicast on
//                                      the loopback interface, ttl 0, IP_MULTICAST_LOOP on, one
//                                      frame per datagram incl. the sender's timestamp. Every
//                                      transport on the bus (other processes and other objects in
//                                      this process) sees every other transport's frames, never its
//                                      own.
//   "candump:/path/file.log"           reads a `candump -L` log; receive() returns -1 at its end.
// open_can_transport() validates the URL and opens the bus, throwing std::runtime_error with a
// message naming the URL and the cause (e.g. EAFNOSUPPORT) at init. After that, send()/receive()
// never throw and never allocate: failures are returned and counted in stats().
//
// Timestamps (CanFrame::timestamp_us) filled by receive():
//   socketcan: the kernel receive time (SO_TIMESTAMP, CLOCK_REALTIME, us);
//   udpbus:    the sender's CanFrame::timestamp_us as passed to send() (the sender's clock, e.g.
//              simulation time in lockstep);
//   candump:   the log time.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "polibot/can/can_frame.hpp"

namespace polibot::can_bus {

using can::CanFrame;

constexpr const char* kDefaultBusUrl = "udpbus:239.255.76.68:7668";

class CanTransport {
 public:
  struct Stats {
    uint64_t tx = 0;            // frames sent
    uint64_t rx = 0;            // frames received (incl. error frames)
    uint64_t tx_errors = 0;     // send() returned false (full queue, bus off, read-only log, ...)
    uint64_t rx_errors = 0;     // malformed datagrams / log lines, socket read errors
    uint64_t error_frames = 0;  // CAN error frames received (also counted in rx)
    uint64_t dropped = 0;       // frames lost before we read them (kernel queue overflow
                                // SO_RXQ_OVFL for socketcan, sequence gaps for udpbus)
  };

  virtual ~CanTransport() = default;
  // Sends one frame; false when it could not be sent (counted in tx_errors). Never blocks.
  virtual bool send(const CanFrame& frame) = 0;
  // Waits up to timeout_ms (0 = don't wait, <0 = forever) for frames and returns n >= 0 frames
  // written to out[0..n), n <= max_frames; -1 at the end of a log file.
  virtual int receive(CanFrame* out, int max_frames, int timeout_ms) = 0;
  // File descriptor to poll() for readability; -1 when there is none (candump file: always ready).
  virtual int poll_fd() const { return -1; }
  virtual const char* name() const = 0;  // the URL it was opened with
  virtual Stats stats() const = 0;
};

// kSendOnly: for a user that never reads the bus (the planner's drive commands). The transport
// queues none of the bus's frames, so an unread kernel queue neither fills (and drops every later
// frame, which the host's UDP / CAN drop counters would then show beside real losses) nor holds
// memory; receive() returns 0. udpbus: a socket that is no member of the group and not bound to
// its port; socketcan: no acceptance filter, no error frames; candump: no difference.
enum class CanDirection { kSendAndReceive, kSendOnly };

// Opens a transport by URL (see above). Throws std::runtime_error on a malformed URL or when the
// bus cannot be opened.
std::unique_ptr<CanTransport> open_can_transport(
    const std::string& url, CanDirection direction = CanDirection::kSendAndReceive);

// Writes frames in the `candump -L` format that candump writes and canplayer/log2asc/log2long read:
//   (1690000000.123456) vcan0 123#DEADBEEF
// timestamp_us is printed as seconds.microseconds; extended ids with 8 hex digits; RTR as `123#R`;
// error frames with CAN_ERR_FLAG in the id (8 hex digits). Throws std::runtime_error when the file
// cannot be created. write() does not allocate (stdio buffer, allocated at open).
class CandumpLogWriter {
 public:
  CandumpLogWriter(const std::string& path, const std::string& interface_name);
  ~CandumpLogWriter();
  CandumpLogWriter(const CandumpLogWriter&) = delete;
  CandumpLogWriter& operator=(const CandumpLogWriter&) = delete;
  // Returns false on a write error (e.g. disk full).
  bool write(const CanFrame& frame);
  void flush();
  uint64_t frames_written() const { return frames_; }

 private:
  std::FILE* file_ = nullptr;
  char interface_[32] = {};
  uint64_t frames_ = 0;
};

// Parses one `candump -L` line into `out` (timestamp from the log). Returns false for a malformed
// or CAN FD line. interface_name (optional) receives the interface token, NUL-terminated.
bool parse_candump_line(const char* line, CanFrame& out, char* interface_name = nullptr,
                        size_t interface_name_size = 0);
// Formats one frame as a `candump -L` line (no newline). Returns the length, or -1 if it did not
// fit.
int format_candump_line(const CanFrame& frame, const char* interface_name, char* buf, size_t size);

}  // namespace polibot::can_bus
