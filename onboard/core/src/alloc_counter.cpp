// Replaces the global allocation functions to count allocations per thread. Counting is a
// thread_local increment: cheap enough to keep in production builds, so the health channel can
// report allocations inside steps on the real rover. Sanitizer builds keep their own allocator
// (ASan intercepts malloc, which these call), so the counts stay valid there too.
#include "polibot/core/alloc_counter.hpp"

#include <cstdlib>
#include <new>

namespace {
thread_local uint64_t g_thread_allocations = 0;

void* counted_alloc(std::size_t size) {
  ++g_thread_allocations;
  if (size == 0) size = 1;
  void* p = std::malloc(size);
  if (!p) throw std::bad_alloc();
  return p;
}
void* counted_alloc_aligned(std::size_t size, std::align_val_t align) {
  ++g_thread_allocations;
  std::size_t a = static_cast<std::size_t>(align);
  if (size == 0) size = a;
  size = (size + a - 1) / a * a;
  void* p = std::aligned_alloc(a, size);
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace

namespace polibot::core {
uint64_t AllocationCounter::thread_allocations() { return g_thread_allocations; }
}  // namespace polibot::core

void* operator new(std::size_t size) { return counted_alloc(size); }
void* operator new[](std::size_t size) { return counted_alloc(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return counted_alloc(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return counted_alloc(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t size, std::align_val_t a) { return counted_alloc_aligned(size, a); }
void* operator new[](std::size_t size, std::align_val_t a) {
  return counted_alloc_aligned(size, a);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
