#include "vk/fatal_signal.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstring>

namespace shadelab {

namespace {

// Written by setFatalSignalActivity, read by the handler: a fixed buffer, because a signal
// handler may only call async-signal-safe functions (no allocation, no std::string).
char activity[512];
std::atomic<size_t> activityLength{0};

void put(const char* s, size_t n)
{
  while (n > 0) {
    const ssize_t w = ::write(STDERR_FILENO, s, n);
    if (w <= 0)
      return;
    s += w;
    n -= size_t(w);
  }
}

void put(const char* s) { put(s, std::strlen(s)); }

void onFatalSignal(int sig)
{
  const char* name = sig == SIGSEGV ? "SIGSEGV" : sig == SIGBUS ? "SIGBUS" : sig == SIGILL ? "SIGILL" : "SIGFPE";
  put("shadelab: error: fatal signal ");
  put(name);
  const size_t n = activityLength.load();
  if (n > 0) {
    put(" while ");
    put(activity, n);
  }
  put(". No output file was completed. A crash inside the Vulkan driver during the first draw is often "
      "its shader compiler failing on the model's code; try another --shading or simplify the BRDF.\n");
  ::_exit(1);
}

}  // namespace

void setFatalSignalActivity(std::string_view text)
{
  const size_t n = std::min(text.size(), sizeof(activity));
  activityLength.store(0);
  std::memcpy(activity, text.data(), n);
  activityLength.store(n);
}

void installFatalSignalReport()
{
  struct sigaction sa {};
  sa.sa_handler = onFatalSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;  // a second fault in the handler ends the process the default way
  for (int sig : {SIGSEGV, SIGBUS, SIGILL, SIGFPE})
    sigaction(sig, &sa, nullptr);
}

}  // namespace shadelab
