#pragma once
// Modes of a linear system x' = A x: the eigenvalues and eigenvectors of A (Eigen's
// EigenSolver, real Schur form; Golub & Van Loan, Matrix Computations, ch. 7), each classified:
//   zero (|lambda| below a tolerance): neutral, e.g. position or heading;
//   real < 0: subsidence, time to half amplitude t_half = ln 2 / |Re lambda|;
//   real > 0: divergence, time to double t_double = ln 2 / Re lambda;
//   complex pair: oscillation, period 2 pi / |Im lambda|, stable (half) or unstable (double),
//   damping ratio zeta = -Re lambda / |lambda|.
// Non-dimensional form: lambda+ = lambda / f with f the flapping frequency (per wingbeat, as
// seed 001 Fig. 3 ("units of each axis are period^-1") and seed 003 Table 4 scale them).
#include "core/types.hpp"

#include <complex>
#include <string>
#include <vector>

namespace wb {

enum class ModeKind {
  kNeutral,
  kSubsidence,
  kDivergence,
  kStableOscillation,
  kUnstableOscillation
};
std::string to_string(ModeKind k);

struct Mode {
  std::complex<Real> eigenvalue;           // [1/s]
  std::complex<Real> eigenvalue_per_cycle; // lambda / f [1/wingbeat]
  Eigen::VectorXcd eigenvector;            // largest component 1 (phase 0)
  ModeKind kind = ModeKind::kNeutral;
  Real time_to_half_or_double_s = 0;      // ln 2 / |Re lambda| (0 for a neutral mode)
  Real time_to_half_or_double_cycles = 0; // the same in wingbeats
  Real period_s = 0;                      // 2 pi / |Im lambda| (0 when real)
  Real period_cycles = 0;
  Real damping_ratio = 0;      // -Re lambda / |lambda| (0 for a neutral mode)
  bool conjugate_pair = false; // this mode stands for lambda and its conjugate
};

// Eigen-analysis of A: modes sorted by decreasing real part (the least stable first), a complex
// pair listed once (positive imaginary part). `neutral_tolerance` [1/s] marks eigenvalues
// that are zero within round-off of the finite differences that built A.
std::vector<Mode> analyse_modes(const Eigen::MatrixXd &A, Real frequency_hz,
                                Real neutral_tolerance_per_s = 1e-9);

// all eigenvalues of A [1/s], sorted by decreasing real part then imaginary part
std::vector<std::complex<Real>> eigenvalues(const Eigen::MatrixXd &A);

// largest real part among the eigenvalues, ignoring those within `neutral_tolerance` of zero
Real max_real_part(const Eigen::MatrixXd &A, Real neutral_tolerance_per_s = 1e-9);

} // namespace wb
