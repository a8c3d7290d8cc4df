#pragma once
// Numbers in messages and labels, the way a person writes them: 6 significant digits ("%g").
#include <cstdio>
#include <string>

namespace wb {

inline std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

} // namespace wb
