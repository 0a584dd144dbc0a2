// The storage of a mesh's vertex and index streams. Whole pages, so that a device that imports host
// memory (VK_EXT_external_memory_host) draws from a stream where the loader wrote it; counted, so
// that a device buffer over a stream keeps its pages alive after the mesh lets go of them.
#pragma once

#include <cstddef>
#include <new>
#include <utility>
#include <vector>

namespace shadelab {

inline constexpr size_t kStreamPage = 4096;

// Every allocation starts on a page and is whole pages; one count per allocation, 1 at first.
namespace stream_pages {
void* allocate(size_t bytes);
// Adds an owner to the allocation that starts at data, and returns its size in bytes (whole pages).
size_t retain(const void* data);
// Drops an owner; the last one frees the pages.
void release(const void* data);
}  // namespace stream_pages

template <typename T>
struct StreamAllocator {
  using value_type = T;
  StreamAllocator() = default;
  template <typename U>
  StreamAllocator(const StreamAllocator<U>&) noexcept
  {
  }
  T* allocate(size_t n) { return static_cast<T*>(stream_pages::allocate(n * sizeof(T))); }
  void deallocate(T* p, size_t) noexcept { stream_pages::release(p); }
  // resize() default-initialises: the loaders write every element, and zeroing would write each
  // page once more.
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args)
  {
    if constexpr (sizeof...(Args) == 0)
      ::new (static_cast<void*>(p)) U;
    else
      ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  template <typename U>
  bool operator==(const StreamAllocator<U>&) const noexcept
  {
    return true;
  }
};

template <typename T>
using Stream = std::vector<T, StreamAllocator<T>>;

}  // namespace shadelab
