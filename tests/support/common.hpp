#pragma once
// Small helpers shared by several test files (and so by one unity-build translation unit).
#include <string>

namespace wbtest {

// irrational sample offset: sample times that never fall on a program's breakpoints
inline constexpr double kGolden = 0.6180339887498949;
// U+00B5 MICRO SIGN in UTF-8, as plot labels and unit strings write it
inline const std::string kMicro = "\xC2\xB5";
// the eight-byte PNG signature
inline bool is_png(const std::string &b) {
  return b.size() > 8 && b.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

} // namespace wbtest
