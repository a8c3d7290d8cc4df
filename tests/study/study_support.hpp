#pragma once
// Helpers shared by the run-spec tests of engine/study (cfd_runs_test.cpp,
// flexible_wing_cfd_runs_test.cpp).
#include "core/error.hpp"
#include "study/spec.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace wb::study_support {

// the problems load_config reports for a spec (none when it loads), each a kInvalidInput
inline std::vector<Problem> problems(const Json &spec) {
  try {
    load_config(spec, "");
  } catch (const SimError &e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalidInput);
    return e.problems();
  }
  return {};
}

// whether one of the problems is at the JSON pointer
inline bool has_at(const std::vector<Problem> &ps, const std::string &pointer) {
  for (const auto &p : ps)
    if (p.pointer == pointer)
      return true;
  return false;
}

} // namespace wb::study_support
