#pragma once
// Periodic Poisson solver for the pressure projection: lap(phi) = rhs on the cell centres of a
// Grid<dim>, where lap is the discrete operator div(grad) of the MAC grid (the (2 dim + 1)-point
// Laplacian). FFTW real-to-complex transforms diagonalise it exactly: mode k has eigenvalue
//   lambda(k) = sum_d (2 cos(2 pi k_d / n_d) - 2) / h^2                      [1/m^2]
// so the projected velocity is divergence-free to round-off, not to a solver tolerance. The
// mean of rhs (k = 0) must vanish on a periodic domain; it is removed and phi has zero mean.
// Plans and buffers are made once in the constructor (FFTW_MEASURE for grids of 2^16 cells
// or more); solve() allocates nothing. FFTW's planner is not thread-safe: construction is
// serialised by a mutex. `threads` > 1 uses FFTW's OpenMP transforms.
#include "cfd/grid.hpp"

#include <complex>
#include <memory>

namespace wb::cfd {

template <int dim> class PoissonFft {
public:
  PoissonFft(const Grid<dim> &grid, int threads = 1);
  ~PoissonFft();
  PoissonFft(const PoissonFft &) = delete;
  PoissonFft &operator=(const PoissonFft &) = delete;

  // contiguous interior buffer (cells(), dimension 0 fastest): write rhs here [any unit / m^2]
  Real *rhs() { return real_; }
  // solves in place: on return rhs() holds phi [any unit] with zero mean
  void solve();
  // the same phi copied into a padded field (ghosts filled)
  void solve_into(Real *padded_phi);

  std::size_t bytes() const; // memory held [B]

private:
  const Grid<dim> grid_;
  Real *real_ = nullptr;
  std::complex<Real> *spec_ = nullptr;
  std::vector<Real> inverse_eigen_; // 1 / (lambda(k) N), 0 for k = 0
  void *forward_ = nullptr, *backward_ = nullptr;
  std::ptrdiff_t n_spec_ = 0;
  int threads_ = 1;
};

extern template class PoissonFft<2>;
extern template class PoissonFft<3>;

} // namespace wb::cfd
