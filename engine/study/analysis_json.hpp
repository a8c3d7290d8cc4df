#pragma once
// Pieces of the `analysis` member shared by the run kinds that have one (flight, control,
// flexible-wing CFD runs; docs/API.md "Flight and control results"): complex numbers as
// [re, im], matrices as arrays of rows, modes with their kinds and eigenvectors, and units as
// summary-key suffixes.
#include "flight/modes.hpp"
#include "study/spec.hpp"

#include <complex>
#include <string>
#include <vector>

namespace wb {

Json complex_json(std::complex<Real> z); // [re, im]
Json matrix_json(const Eigen::MatrixXd &M);
// one entry per mode (a conjugate pair once): kind, eigenvalue_per_s, eigenvalue_per_cycle,
// conjugate_pair, times, period, damping ratio and the eigenvector by state name
Json modes_json(const std::vector<Mode> &modes, const std::vector<std::string> &states);
// "N m s/rad" -> "N_m_s_per_rad" (summary keys name their unit)
std::string unit_key(const char *unit);

} // namespace wb
