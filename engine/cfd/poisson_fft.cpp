#include "cfd/poisson_fft.hpp"

#include <fftw3.h>
#include <mutex>

namespace wb::cfd {

namespace {
std::mutex &planner_mutex() {
  static std::mutex m;
  return m;
}
} // namespace

template <int dim>
PoissonFft<dim>::PoissonFft(const Grid<dim> &grid, int threads)
    : grid_(grid), threads_(std::max(1, threads)) {
  // FFTW takes the slowest dimension first: reverse ours (dimension 0 is contiguous)
  int nrev[dim];
  for (int d = 0; d < dim; ++d)
    nrev[d] = grid.n(dim - 1 - d);
  const int nx_spec = grid.n(0) / 2 + 1;
  n_spec_ = grid.cells() / grid.n(0) * nx_spec;
  real_ = fftw_alloc_real(static_cast<std::size_t>(grid.cells()));
  spec_ =
      reinterpret_cast<std::complex<Real> *>(fftw_alloc_complex(static_cast<std::size_t>(n_spec_)));
  {
    std::lock_guard<std::mutex> lock(planner_mutex());
    static const bool threads_ready = fftw_init_threads() != 0;
    fftw_plan_with_nthreads(threads_ready ? std::max(1, threads) : 1);
    const unsigned flags = grid.cells() >= (1 << 16) ? FFTW_MEASURE : FFTW_ESTIMATE;
    forward_ = fftw_plan_dft_r2c(dim, nrev, real_, reinterpret_cast<fftw_complex *>(spec_),
                                 flags | FFTW_DESTROY_INPUT);
    backward_ = fftw_plan_dft_c2r(dim, nrev, reinterpret_cast<fftw_complex *>(spec_), real_,
                                  flags | FFTW_DESTROY_INPUT);
  }
  // eigenvalues of the discrete Laplacian per spectral index (x index fastest, 0..n0/2)
  inverse_eigen_.resize(static_cast<std::size_t>(n_spec_));
  const Real h2 = grid.h() * grid.h();
  const Real N = static_cast<Real>(grid.cells());
  for (std::ptrdiff_t q = 0; q < n_spec_; ++q) {
    std::ptrdiff_t r = q;
    Real lambda = 0;
    for (int d = 0; d < dim; ++d) {
      const std::ptrdiff_t nd = d == 0 ? nx_spec : grid.n(d);
      const std::ptrdiff_t k = r % nd;
      r /= nd;
      lambda += (2 * std::cos(2 * kPi * static_cast<Real>(k) / grid.n(d)) - 2) / h2;
    }
    inverse_eigen_[static_cast<std::size_t>(q)] = q == 0 ? 0.0 : 1.0 / (lambda * N);
  }
}

template <int dim> PoissonFft<dim>::~PoissonFft() {
  std::lock_guard<std::mutex> lock(planner_mutex());
  fftw_destroy_plan(static_cast<fftw_plan>(forward_));
  fftw_destroy_plan(static_cast<fftw_plan>(backward_));
  fftw_free(real_);
  fftw_free(spec_);
}

template <int dim> void PoissonFft<dim>::solve() {
  fftw_execute(static_cast<fftw_plan>(forward_));
  const Real *ie = inverse_eigen_.data();
  std::complex<Real> *sp = spec_;
  const std::ptrdiff_t n = n_spec_;
#pragma omp parallel for num_threads(threads_) schedule(static)
  for (std::ptrdiff_t q = 0; q < n; ++q)
    sp[q] *= ie[q];
  fftw_execute(static_cast<fftw_plan>(backward_));
}

template <int dim> void PoissonFft<dim>::solve_into(Real *phi) {
  solve();
  const std::ptrdiff_t n0 = grid_.n(0), rows = grid_.rows();
#pragma omp parallel for num_threads(threads_) schedule(static)
  for (std::ptrdiff_t r = 0; r < rows; ++r)
    std::memcpy(phi + grid_.row_start(r), real_ + r * n0,
                static_cast<std::size_t>(n0) * sizeof(Real));
  grid_.fill_ghosts(phi);
}

template <int dim> std::size_t PoissonFft<dim>::bytes() const {
  return static_cast<std::size_t>(grid_.cells()) * sizeof(Real) +
         static_cast<std::size_t>(n_spec_) * (sizeof(std::complex<Real>) + sizeof(Real));
}

template class PoissonFft<2>;
template class PoissonFft<3>;

} // namespace wb::cfd
