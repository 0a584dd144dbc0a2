#include "frame_sequence.h"

#include "error.h"

namespace shadelab {

std::pair<int64_t, int64_t> parseFrameRange(const std::string& text)
{
  const size_t colon = text.find(':');
  const auto number = [&](const std::string& s) -> int64_t {
    if (s.empty() || s.size() > 7 || s.find_first_not_of("0123456789") != std::string::npos)
      throw UsageError("--frames " + text + ": expected A:B, frame numbers from 0 to 9999999 with A <= B");
    return std::stoll(s);
  };
  if (colon == std::string::npos) throw UsageError("--frames " + text + ": expected A:B (A <= B)");
  const int64_t a = number(text.substr(0, colon)), b = number(text.substr(colon + 1));
  if (b < a) throw UsageError("--frames " + text + ": the last frame is before the first");
  return {a, b};
}

bool hasFrameNumber(const std::string& pattern)
{
  const size_t slash = pattern.rfind('/'), last = pattern.rfind('#');
  return last != std::string::npos && (slash == std::string::npos || last > slash);
}

std::string frameName(const std::string& pattern, int64_t frame)
{
  if (!hasFrameNumber(pattern)) return pattern;
  const size_t last = pattern.rfind('#');
  size_t first = last;
  while (first > 0 && pattern[first - 1] == '#')
    --first;
  std::string number = std::to_string(frame);
  if (number.size() < last - first + 1) number.insert(0, last - first + 1 - number.size(), '0');
  return pattern.substr(0, first) + number + pattern.substr(last + 1);
}

}  // namespace shadelab
