#include "flight/modes.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace wb {

std::string to_string(ModeKind k) {
  switch (k) {
  case ModeKind::kNeutral:
    return "neutral";
  case ModeKind::kSubsidence:
    return "subsidence";
  case ModeKind::kDivergence:
    return "divergence";
  case ModeKind::kStableOscillation:
    return "stable oscillation";
  case ModeKind::kUnstableOscillation:
    return "unstable oscillation";
  }
  return "neutral";
}

namespace {

bool before(const std::complex<Real> &a, const std::complex<Real> &b) {
  if (a.real() != b.real())
    return a.real() > b.real();
  return a.imag() > b.imag();
}

} // namespace

std::vector<std::complex<Real>> eigenvalues(const Eigen::MatrixXd &A) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  std::vector<std::complex<Real>> v(es.eigenvalues().data(),
                                    es.eigenvalues().data() + es.eigenvalues().size());
  std::sort(v.begin(), v.end(), before);
  return v;
}

Real max_real_part(const Eigen::MatrixXd &A, Real tol) {
  Real m = -std::numeric_limits<Real>::infinity();
  for (const auto &l : eigenvalues(A))
    if (std::abs(l) > tol)
      m = std::max(m, l.real());
  return m;
}

std::vector<Mode> analyse_modes(const Eigen::MatrixXd &A, Real f, Real tol) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, true);
  const Eigen::VectorXcd lam = es.eigenvalues();
  const Eigen::MatrixXcd vec = es.eigenvectors();
  std::vector<Mode> modes;
  // a pair's imaginary parts cancel to round-off relative to the matrix scale
  const Real scale = std::max<Real>(1, A.cwiseAbs().maxCoeff());
  for (Eigen::Index i = 0; i < lam.size(); ++i) {
    const std::complex<Real> l = lam(i);
    const bool complex = std::abs(l.imag()) > 1e-12 * scale;
    if (complex && l.imag() < 0)
      continue; // listed with its conjugate
    Mode m;
    m.eigenvalue = complex ? l : std::complex<Real>(l.real(), 0);
    m.eigenvalue_per_cycle = m.eigenvalue / f;
    m.conjugate_pair = complex;
    Eigen::VectorXcd v = vec.col(i);
    Eigen::Index k = 0;
    v.cwiseAbs().maxCoeff(&k);
    if (std::abs(v(k)) > 0)
      v /= v(k);
    m.eigenvector = v;
    const Real re = m.eigenvalue.real(), mag = std::abs(m.eigenvalue);
    if (mag <= tol) {
      m.kind = ModeKind::kNeutral;
    } else {
      if (complex)
        m.kind = re < 0 ? ModeKind::kStableOscillation : ModeKind::kUnstableOscillation;
      else
        m.kind = re < 0 ? ModeKind::kSubsidence : ModeKind::kDivergence;
      if (re != 0) {
        m.time_to_half_or_double_s = std::numbers::ln2 / std::abs(re);
        m.time_to_half_or_double_cycles = m.time_to_half_or_double_s * f;
      }
      m.damping_ratio = -re / mag;
      if (complex) {
        m.period_s = 2 * kPi / std::abs(m.eigenvalue.imag());
        m.period_cycles = m.period_s * f;
      }
    }
    modes.push_back(std::move(m));
  }
  std::sort(modes.begin(), modes.end(),
            [](const Mode &a, const Mode &b) { return before(a.eigenvalue, b.eigenvalue); });
  return modes;
}

} // namespace wb
