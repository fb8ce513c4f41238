#pragma once
// Fixed-capacity containers: storage is allocated once (at construction) and never again.
#include <cstddef>
#include <memory>
#include <stdexcept>

namespace polibot::core {

// Single-threaded ring buffer of capacity N set at construction. push() overwrites the oldest
// element when full (and reports it); try_push() refuses instead. Index 0 is the oldest element.
template <class T>
class RingBuffer {
 public:
  explicit RingBuffer(std::size_t capacity)
      : data_(capacity ? std::make_unique<T[]>(capacity) : nullptr), capacity_(capacity) {
    if (capacity == 0) throw std::invalid_argument("RingBuffer capacity must be > 0");
  }
  std::size_t capacity() const { return capacity_; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == capacity_; }

  // Appends; when full, drops the oldest element and returns true (an overwrite happened).
  bool push(const T& v) {
    bool overwrote = false;
    if (size_ == capacity_) {
      head_ = (head_ + 1) % capacity_;
      --size_;
      overwrote = true;
    }
    data_[(head_ + size_) % capacity_] = v;
    ++size_;
    return overwrote;
  }
  // Appends only if there is room.
  bool try_push(const T& v) {
    if (size_ == capacity_) return false;
    data_[(head_ + size_) % capacity_] = v;
    ++size_;
    return true;
  }
  // Removes the oldest element into out; false when empty.
  bool pop(T& out) {
    if (size_ == 0) return false;
    out = data_[head_];
    head_ = (head_ + 1) % capacity_;
    --size_;
    return true;
  }
  const T& operator[](std::size_t i) const { return data_[(head_ + i) % capacity_]; }
  T& operator[](std::size_t i) { return data_[(head_ + i) % capacity_]; }
  const T& oldest() const { return (*this)[0]; }
  const T& newest() const { return (*this)[size_ - 1]; }
  void clear() {
    head_ = 0;
    size_ = 0;
  }

 private:
  std::unique_ptr<T[]> data_;
  std::size_t capacity_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

// Fixed-capacity vector: capacity set at construction; push_back beyond it fails (returns false).
template <class T>
class FixedVector {
 public:
  explicit FixedVector(std::size_t capacity)
      : data_(std::make_unique<T[]>(capacity)), capacity_(capacity) {}
  bool push_back(const T& v) {
    if (size_ == capacity_) return false;
    data_[size_++] = v;
    return true;
  }
  void clear() { size_ = 0; }
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  T* begin() { return data_.get(); }
  T* end() { return data_.get() + size_; }
  const T* begin() const { return data_.get(); }
  const T* end() const { return data_.get() + size_; }

 private:
  std::unique_ptr<T[]> data_;
  std::size_t capacity_;
  std::size_t size_ = 0;
};

}  // namespace polibot::core
