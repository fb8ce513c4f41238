#pragma once
// Internal: the concrete transports behind open_can_transport(). Not installed; use the URL API.
#include <memory>
#include <string>

#include "polibot/can_bus/can_transport.hpp"

namespace polibot::can_bus::detail {

// `spec` is the URL without its scheme ("vcan0?filter=...", "239.255.76.68:7668", "/path.log").
std::unique_ptr<CanTransport> open_socketcan(const std::string& url, const std::string& spec);
std::unique_ptr<CanTransport> open_udpbus(const std::string& url, const std::string& spec);
std::unique_ptr<CanTransport> open_candump(const std::string& url, const std::string& spec);

// Human-readable errno, e.g. "Address family not supported by protocol (EAFNOSUPPORT)".
std::string errno_text(int err);

}  // namespace polibot::can_bus::detail
