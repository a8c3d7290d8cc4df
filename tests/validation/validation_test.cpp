// Asserts the validation cases of tests/validation/cases.cpp (docs/VALIDATION.md).
#include "validation/cases.hpp"

#include <cmath>
#include <gtest/gtest.h>

namespace {
using namespace wb::validation;

const std::vector<Case> &cases() {
  static const std::vector<Case> all = run_all();
  return all;
}

// One test, three checks: ctest runs each test in its own process, and running every case
// (run_all) is most of this test's time (16 s under the sanitizers), so they share one run.
TEST(Validation, CasesAgainstThePapers) {
  {
    SCOPED_TRACE("required cases within tolerance");
    int n = 0;
    for (const auto &c : cases()) {
      if (c.expect != Expect::kPass)
        continue;
      ++n;
      EXPECT_TRUE(c.passed()) << c.id << ": " << c.what << " measured " << c.measured << " "
                              << c.unit << ", reference " << c.reference << " (" << c.source
                              << "), error " << 100 * c.relative_error() << " %, tolerance "
                              << 100 * c.tolerance << " %";
    }
    EXPECT_GE(n, 15);
  }
  {
    // a required comparison the model misses must say why (docs/VALIDATION.md)
    SCOPED_TRACE("known deviations flagged and explained");
    for (const auto &c : cases())
      if (c.expect == Expect::kKnownDeviation) {
        EXPECT_FALSE(c.passed()) << c.id << " passes: make it a required case";
        EXPECT_GT(c.note.size(), 40u) << c.id << " needs an explanation";
      }
  }
  {
    SCOPED_TRACE("every case finite");
    for (const auto &c : cases())
      EXPECT_TRUE(std::isfinite(c.measured)) << c.id;
  }
}
} // namespace
