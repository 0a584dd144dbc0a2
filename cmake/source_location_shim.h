// Clang 14 cannot compile libstdc++ 12's <source_location> (no __builtin_source_location), which
// renderer/error.h includes. Error only needs it for checkVk's file:line, so give old clang a
// placeholder: force-included (renderer/CMakeLists.txt, shadelab_core's PUBLIC options) into every
// target that links shadelab_core, only for clang < 15 (the sanitize preset on Debian 12).
#pragma once
#include <version>
#if defined(__clang__) && __clang_major__ < 15 && !defined(__cpp_lib_source_location)
namespace std {
struct source_location {
  static constexpr source_location current() noexcept { return {}; }
  constexpr const char* file_name() const noexcept { return ""; }
  constexpr const char* function_name() const noexcept { return ""; }
  constexpr unsigned line() const noexcept { return 0; }
  constexpr unsigned column() const noexcept { return 0; }
};
}  // namespace std
#endif
