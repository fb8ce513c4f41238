#pragma once
// Helpers shared by the libFuzzer targets (tests/fuzz, built only with -DPOLIBOT_FUZZ=ON).
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <string>

namespace polibot::fuzz {

// Reads typed values from the fuzz input; past the end it yields zeros (never reads beyond).
class Bytes {
 public:
  Bytes(const uint8_t* d, size_t n) : d_(d), n_(n) {}
  bool empty() const { return pos_ >= n_; }
  size_t left() const { return n_ - pos_; }
  uint8_t u8() { return pos_ < n_ ? d_[pos_++] : 0; }
  template <class T>
  T get() {
    T v{};
    uint8_t b[sizeof(T)] = {};
    for (size_t i = 0; i < sizeof(T); ++i) b[i] = u8();
    std::memcpy(&v, b, sizeof(T));
    return v;
  }
  // A double that is often "interesting": raw bits (NaN, inf, 1e300) or a small decimal.
  double number(double scale) {
    const uint8_t k = u8();
    if (k < 64) return get<double>();
    return static_cast<double>(get<int16_t>()) * scale;
  }
  const uint8_t* rest(size_t* n) {
    *n = left();
    const uint8_t* p = d_ + pos_;
    pos_ = n_;
    return p;
  }

 private:
  const uint8_t* d_;
  size_t n_;
  size_t pos_ = 0;
};

// The fuzz input as a file (an anonymous memfd): for loaders that only take a path.
class MemFile {
 public:
  MemFile(const uint8_t* d, size_t n) {
    fd_ = memfd_create("fuzz", MFD_CLOEXEC);
    if (fd_ >= 0) {
      size_t off = 0;
      while (off < n) {
        const ssize_t w = write(fd_, d + off, n - off);
        if (w <= 0) break;
        off += static_cast<size_t>(w);
      }
      path_ = "/proc/self/fd/" + std::to_string(fd_);
    }
  }
  ~MemFile() {
    if (fd_ >= 0) close(fd_);
  }
  bool ok() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }

 private:
  int fd_ = -1;
  std::string path_;
};

}  // namespace polibot::fuzz
