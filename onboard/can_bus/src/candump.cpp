// candump -L log files: parse, format, write, and the read-only "candump:" transport.
// Format (can-utils lib.c): "(%010lu.%06lu) <iface> <frame>", frame = "123#11223344" (3 hex digits
// standard id), "12345678#..." (8 digits extended), "123#R" or "123#R8" (RTR with optional DLC),
// error frames as 8 digits with CAN_ERR_FLAG (0x20000000) set, "123##<flags><data>" for CAN FD
// (not used by Polibot: rejected). Newer candump versions may append direction tokens: ignored.
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "transports.hpp"

namespace polibot::can_bus {
namespace {

constexpr uint32_t kCanErrFlag = 0x20000000u;  // linux/can.h CAN_ERR_FLAG
constexpr uint32_t kCanEffMask = 0x1FFFFFFFu;
constexpr uint32_t kCanSffMask = 0x7FFu;

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}
bool is_space(char c) { return c == ' ' || c == '\t'; }

// Each phase parses from p, advances it past what it read, and returns false on a malformed line.

// "(seconds.fraction)" -> us
bool parse_timestamp(const char*& p, int64_t& us) {
  while (is_space(*p)) ++p;
  if (*p++ != '(') return false;
  int64_t seconds = 0;
  int digits = 0;
  while (*p >= '0' && *p <= '9') {
    if (++digits > 12) return false;
    seconds = seconds * 10 + (*p++ - '0');
  }
  if (digits == 0 || *p++ != '.') return false;
  int64_t micros = 0;
  int frac = 0;
  while (*p >= '0' && *p <= '9') {
    if (frac < 6) micros = micros * 10 + (*p - '0');
    ++frac;
    ++p;
  }
  if (frac == 0) return false;
  for (int i = frac; i < 6; ++i) micros *= 10;
  if (*p++ != ')') return false;
  us = seconds * 1000000 + micros;
  return true;
}

// " <iface> " (copied, truncated, into interface_name when given)
bool parse_interface(const char*& p, char* interface_name, size_t interface_name_size) {
  if (!is_space(*p)) return false;
  while (is_space(*p)) ++p;
  const char* iface = p;
  while (*p && !is_space(*p) && *p != '\n' && *p != '\r') ++p;
  const size_t iface_len = static_cast<size_t>(p - iface);
  if (iface_len == 0) return false;
  if (interface_name && interface_name_size > 0) {
    const size_t n = iface_len < interface_name_size - 1 ? iface_len : interface_name_size - 1;
    std::memcpy(interface_name, iface, n);
    interface_name[n] = '\0';
  }
  while (is_space(*p)) ++p;
  return true;
}

// "123#" (standard), "12345678#" (extended, or an error frame with CAN_ERR_FLAG); not CAN FD.
bool parse_id(const char*& p, CanFrame& f) {
  const char* id_start = p;
  uint32_t id = 0;
  while (hex_value(*p) >= 0) {
    if (p - id_start >= 8) return false;
    id = (id << 4) | static_cast<uint32_t>(hex_value(*p++));
  }
  const long id_digits = p - id_start;
  if (*p++ != '#') return false;
  if (*p == '#') return false;  // CAN FD
  if (id_digits == 3) {
    if (id > kCanSffMask) return false;
    f.id = id;
  } else if (id_digits == 8) {
    if (id & kCanErrFlag) {
      f.flags |= CanFrame::kFlagError;
      f.id = id & kCanEffMask & ~kCanErrFlag;
    } else {
      f.flags |= CanFrame::kFlagExtended;
      f.id = id & kCanEffMask;
    }
  } else {
    return false;
  }
  return true;
}

// "R" / "R8" (remote, optional DLC) or up to 8 data bytes in hex pairs ('.' separators allowed),
// then the end of the frame token.
bool parse_payload(const char*& p, CanFrame& f) {
  if (*p == 'R' || *p == 'r') {
    f.flags |= CanFrame::kFlagRemote;
    ++p;
    if (*p >= '0' && *p <= '8') f.dlc = static_cast<uint8_t>(*p++ - '0');
  } else {
    int n = 0;
    while (true) {
      if (*p == '.') {
        ++p;
        continue;
      }
      const int hi = hex_value(*p);
      if (hi < 0) break;
      const int lo = hex_value(p[1]);
      if (lo < 0 || n >= 8) return false;
      f.data[n++] = static_cast<uint8_t>((hi << 4) | lo);
      p += 2;
    }
    f.dlc = static_cast<uint8_t>(n);
  }
  return !*p || is_space(*p) || *p == '\n' || *p == '\r';
}

}  // namespace

bool parse_candump_line(const char* line, CanFrame& out, char* interface_name,
                        size_t interface_name_size) {
  const char* p = line;
  int64_t us = 0;
  CanFrame f{};
  if (!parse_timestamp(p, us) || !parse_interface(p, interface_name, interface_name_size) ||
      !parse_id(p, f) || !parse_payload(p, f))
    return false;
  f.timestamp_us = us;
  out = f;
  return true;
}

int format_candump_line(const CanFrame& f, const char* interface_name, char* buf, size_t size) {
  const int64_t ts =
      f.timestamp_us < 0 ? 0 : f.timestamp_us;  // candump logs have no negative times
  int n = std::snprintf(buf, size, "(%010lld.%06lld) %s ", static_cast<long long>(ts / 1000000),
                        static_cast<long long>(ts % 1000000), interface_name);
  if (n < 0 || static_cast<size_t>(n) >= size) return -1;
  int m;
  if (f.flags & CanFrame::kFlagError) {
    m = std::snprintf(buf + n, size - n, "%08X#", (f.id & kCanEffMask) | kCanErrFlag);
  } else if (f.flags & CanFrame::kFlagExtended) {
    m = std::snprintf(buf + n, size - n, "%08X#", f.id & kCanEffMask);
  } else {
    m = std::snprintf(buf + n, size - n, "%03X#", f.id & kCanSffMask);
  }
  if (m < 0 || static_cast<size_t>(n + m) >= size) return -1;
  n += m;
  const int dlc = f.dlc > 8 ? 8 : f.dlc;
  if (f.flags & CanFrame::kFlagRemote) {
    m = dlc > 0 ? std::snprintf(buf + n, size - n, "R%d", dlc)
                : std::snprintf(buf + n, size - n, "R");
    if (m < 0 || static_cast<size_t>(n + m) >= size) return -1;
    return n + m;
  }
  for (int i = 0; i < dlc; ++i) {
    m = std::snprintf(buf + n, size - n, "%02X", f.data[i]);
    if (m < 0 || static_cast<size_t>(n + m) >= size) return -1;
    n += m;
  }
  return n;
}

// ---- writer ------------------------------------------------------------------------------------
CandumpLogWriter::CandumpLogWriter(const std::string& path, const std::string& interface_name) {
  if (interface_name.empty() || interface_name.size() >= sizeof interface_ ||
      interface_name.find_first_of(" \t\n") != std::string::npos) {
    throw std::runtime_error("candump log '" + path + "': bad interface name '" + interface_name +
                             "'");
  }
  std::memcpy(interface_, interface_name.c_str(), interface_name.size() + 1);
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) {
    throw std::runtime_error("candump log '" + path +
                             "': cannot create: " + detail::errno_text(errno));
  }
}

CandumpLogWriter::~CandumpLogWriter() {
  if (file_) std::fclose(file_);
}

bool CandumpLogWriter::write(const CanFrame& frame) {
  char line[96];
  const int n = format_candump_line(frame, interface_, line, sizeof line);
  if (n < 0) return false;
  line[n] = '\n';
  if (std::fwrite(line, 1, static_cast<size_t>(n + 1), file_) != static_cast<size_t>(n + 1))
    return false;
  ++frames_;
  return true;
}

void CandumpLogWriter::flush() { std::fflush(file_); }

// ---- reader transport --------------------------------------------------------------------------
namespace {

class CandumpTransport final : public CanTransport {
 public:
  CandumpTransport(const std::string& url, const std::string& path) : url_(url) {
    if (path.empty()) throw std::runtime_error("CAN bus URL '" + url + "': no file path");
    file_ = std::fopen(path.c_str(), "r");
    if (!file_) {
      throw std::runtime_error("CAN bus URL '" + url + "': cannot open '" + path +
                               "': " + detail::errno_text(errno));
    }
  }
  ~CandumpTransport() override { std::fclose(file_); }

  bool send(const CanFrame&) override {
    ++stats_.tx_errors;  // a log being replayed is read-only
    return false;
  }

  int receive(CanFrame* out, int max_frames, int /*timeout_ms: a file is always ready*/) override {
    if (eof_) return -1;
    int n = 0;
    while (n < max_frames) {
      const LineRead lr = read_line();
      if (lr == LineRead::kEnd) {
        eof_ = true;
        break;
      }
      if (lr != LineRead::kOk) {  // over-long line or a NUL byte in it: malformed, skipped
        ++stats_.rx_errors;
        continue;
      }
      const char* p = line_;
      while (*p == ' ' || *p == '\t') ++p;
      if (*p == '\0' || *p == '\n' || *p == '\r' || *p == '#') continue;  // blank / comment
      if (!parse_candump_line(line_, out[n])) {
        ++stats_.rx_errors;
        continue;
      }
      if (out[n].flags & CanFrame::kFlagError) ++stats_.error_frames;
      ++stats_.rx;
      ++n;
    }
    return (n == 0 && eof_) ? -1 : n;
  }

  const char* name() const override { return url_.c_str(); }
  Stats stats() const override { return stats_; }

 private:
  enum class LineRead { kOk, kEnd, kTooLong, kNul };
  // Reads one line (up to and including '\n', or to the end of the file) into line_, always
  // consuming exactly that line: fgets cannot tell a NUL byte from the end of the line, which made
  // the old reader skip the *next* (valid) line after a NUL.
  LineRead read_line() {
    size_t n = 0;
    bool nul = false, any = false, too_long = false;
    int c;
    while ((c = std::getc(file_)) != EOF) {
      any = true;
      if (c == '\n') break;
      if (c == '\0') nul = true;
      if (n + 1 < sizeof line_)
        line_[n++] = static_cast<char>(c);
      else
        too_long = true;
    }
    line_[n] = '\0';
    if (!any) return LineRead::kEnd;
    if (too_long) return LineRead::kTooLong;
    return nul ? LineRead::kNul : LineRead::kOk;
  }

  std::string url_;
  std::FILE* file_ = nullptr;
  bool eof_ = false;
  char line_[256];
  Stats stats_;
};

}  // namespace

namespace detail {
std::unique_ptr<CanTransport> open_candump(const std::string& url, const std::string& spec) {
  return std::make_unique<CandumpTransport>(url, spec);
}
}  // namespace detail

}  // namespace polibot::can_bus
