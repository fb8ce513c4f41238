// URL dispatch for open_can_transport().
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "transports.hpp"

namespace polibot::can_bus {
namespace detail {

std::string errno_text(int err) {
  const char* name = nullptr;
  switch (err) {
    case EAFNOSUPPORT:
      name = "EAFNOSUPPORT";
      break;
    case ENODEV:
      name = "ENODEV";
      break;
    case ENOENT:
      name = "ENOENT";
      break;
    case EACCES:
      name = "EACCES";
      break;
    case EPERM:
      name = "EPERM";
      break;
    case EADDRINUSE:
      name = "EADDRINUSE";
      break;
    case EADDRNOTAVAIL:
      name = "EADDRNOTAVAIL";
      break;
    case ENETDOWN:
      name = "ENETDOWN";
      break;
    case ENETUNREACH:
      name = "ENETUNREACH";
      break;
    case ENOBUFS:
      name = "ENOBUFS";
      break;
    case EINVAL:
      name = "EINVAL";
      break;
    default:
      break;
  }
  std::string s = std::strerror(err);
  if (name) s += std::string(" (") + name + ")";
  return s;
}

}  // namespace detail

std::unique_ptr<CanTransport> open_can_transport(const std::string& url, CanDirection direction) {
  const size_t colon = url.find(':');
  if (colon == std::string::npos) {
    throw std::runtime_error(
        "CAN bus URL '" + url +
        "': expected socketcan:<iface>, udpbus:<group>:<port> or candump:<file>");
  }
  const std::string scheme = url.substr(0, colon);
  const std::string spec = url.substr(colon + 1);
  if (scheme == "socketcan") return detail::open_socketcan(url, spec, direction);
  if (scheme == "udpbus") return detail::open_udpbus(url, spec, direction);
  if (scheme == "candump") return detail::open_candump(url, spec);
  throw std::runtime_error("CAN bus URL '" + url + "': unknown scheme '" + scheme +
                           "' (socketcan, udpbus, candump)");
}

}  // namespace polibot::can_bus
