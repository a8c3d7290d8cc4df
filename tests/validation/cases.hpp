#pragma once
// Validation cases: each computes the physics through the engine and compares it with a
// published value, its source and a tolerance. The same cases drive the GoogleTest check
// (validation_test.cpp) and the generated report docs/VALIDATION.md (report_main.cpp).
#include <string>
#include <vector>

namespace wb::validation {

enum class Expect {
  kPass,           // asserted by the test suite
  kKnownDeviation, // reported; the test asserts only what the note says the model does reach
  kInformative,    // a further comparison with the paper, reported, not asserted
};

struct Case {
  std::string id;     // stable identifier
  std::string what;   // the quantity and setup
  std::string source; // citation of the reference value
  std::string unit;
  double reference = 0;
  double measured = 0;
  double tolerance = 0; // relative, e.g. 0.015
  Expect expect = Expect::kPass;
  std::string note;     // why the tolerance is what it is, or why the model deviates
  bool at_most = false; // the reference is an upper bound ("less than two wingbeats"): passes
                        // when measured <= reference (the tolerance is unused)
  bool passed() const;
  double relative_error() const;
};

std::vector<Case> run_all(); // runs every case (a few seconds)

} // namespace wb::validation
