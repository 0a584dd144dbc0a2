#include "scene/stream.h"

#include <algorithm>
#include <cstdlib>
#include <mutex>
#include <unordered_map>

namespace shadelab::stream_pages {
namespace {

struct Allocation {
  size_t bytes = 0;
  size_t owners = 0;
};

// Allocations are per stream, not per element: a map under one lock costs nothing beside them.
std::mutex& lock()
{
  static std::mutex m;
  return m;
}
std::unordered_map<const void*, Allocation>& allocations()
{
  static std::unordered_map<const void*, Allocation> a;
  return a;
}

}  // namespace

void* allocate(size_t bytes)
{
  const size_t whole = (std::max<size_t>(bytes, 1) + kStreamPage - 1) / kStreamPage * kStreamPage;
  void* p = std::aligned_alloc(kStreamPage, whole);
  if (!p) throw std::bad_alloc();
  std::lock_guard<std::mutex> guard(lock());
  allocations()[p] = Allocation{whole, 1};
  return p;
}

size_t retain(const void* data)
{
  std::lock_guard<std::mutex> guard(lock());
  Allocation& a = allocations().at(data);
  ++a.owners;
  return a.bytes;
}

void release(const void* data)
{
  {
    std::lock_guard<std::mutex> guard(lock());
    auto it = allocations().find(data);
    if (it == allocations().end() || --it->second.owners > 0) return;
    allocations().erase(it);
  }
  std::free(const_cast<void*>(data));
}

}  // namespace shadelab::stream_pages
