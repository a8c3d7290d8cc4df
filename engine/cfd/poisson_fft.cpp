#include "cfd/poisson_fft.hpp"

#include <algorithm>
#include <cstring>
#include <fftw3.h>
#include <mutex>
#include <omp.h>
#include <stdexcept>

namespace wb::cfd {

namespace {
std::mutex &planner_mutex() {
  static std::mutex m;
  return m;
}

fftw_complex *as_fftw(std::complex<Real> *p) { return reinterpret_cast<fftw_complex *>(p); }

// make(flags) plans a transform. FFTW has no unbuffered real-to-complex plan for most odd
// lengths (17 to 1099 except 25 in FFTW 3.3.10): those are planned again with buffers, and
// then allocate on every execution (docs/CFD.md "Allocation"); no plan at all is an error
template <class Make> void *plan_unbuffered_if_possible(unsigned flags, const Make &make) {
  void *p = make(flags);
  if (p == nullptr)
    p = make(flags & ~static_cast<unsigned>(FFTW_NO_BUFFERING));
  if (p == nullptr)
    throw std::runtime_error("PoissonFft: FFTW could not plan a transform for this grid");
  return p;
}
int alignment(const void *p) {
  return fftw_alignment_of(const_cast<Real *>(static_cast<const Real *>(p)));
}

} // namespace

template <int dim> PoissonFft<dim>::Layout::Layout(const IndexD<dim> &n) {
  for (int d = 0; d < dim; ++d)
    cells *= n[static_cast<std::size_t>(d)];
  last_n = n[dim - 1];
  slab_real = cells / last_n;
  slab_spec = slab_real / n[0] * (n[0] / 2 + 1);
  blocks = (slab_spec + kBlockWidth - 1) / kBlockWidth;
  // one cache line more than the length, so that a power-of-two length does not put the
  // 16 values of one index into one cache set
  pitch = last_n + 4;
  // slabs per group: up to 16 (4 KiB pieces in 2D), fewer when slabs are large (3D)
  group = std::clamp<std::ptrdiff_t>(16384 / slab_spec, 1, 16);
}

template <int dim>
PoissonFft<dim>::PoissonFft(const Grid<dim> &grid, int threads)
    : grid_(grid), lay_(grid.n()), threads_(std::max(1, threads)) {
  constexpr std::ptrdiff_t W = kBlockWidth;
  const int nx_spec = grid.n(0) / 2 + 1;
  // FFTW_NO_BUFFERING: plans that would allocate a buffer on every execution are not chosen
  flags_ = (grid.cells() >= (1 << 16) ? FFTW_MEASURE : FFTW_ESTIMATE) | FFTW_NO_BUFFERING;

  auto alloc = [](std::ptrdiff_t n) {
    auto *p =
        reinterpret_cast<std::complex<Real> *>(fftw_alloc_complex(static_cast<std::size_t>(n)));
    if (p == nullptr)
      throw std::bad_alloc();
    std::fill(p, p + n, std::complex<Real>(0, 0));
    return p;
  };
  real_ = fftw_alloc_real(static_cast<std::size_t>(grid.cells()));
  if (real_ == nullptr)
    throw std::bad_alloc();
  std::fill(real_, real_ + grid.cells(), Real(0));
  // one thread: the spectrum in FFTW's natural order; several: padded to whole column blocks
  spectrum_ = alloc(threads_ == 1 ? lay_.slab_spec * lay_.last_n : lay_.blocks * lay_.last_n * W);
  const Real h2 = grid.h() * grid.h();
  const Real N = static_cast<Real>(grid.cells());
  auto term = [&](int d, std::ptrdiff_t k) {
    return (2 * std::cos(2 * kPi * static_cast<Real>(k) / grid.n(d)) - 2) / h2;
  };
  // eigenvalue term of the dimensions 0 .. dim-2 of slab spectral entry s (x index fastest,
  // 0 .. n0/2), and whether all their indices are 0
  auto slab_term = [&](std::ptrdiff_t s, bool &zero) {
    Real lambda = 0;
    zero = true;
    for (int d = 0; d < dim - 1; ++d) {
      const std::ptrdiff_t nd = d == 0 ? nx_spec : grid.n(d);
      const std::ptrdiff_t k = s % nd;
      s /= nd;
      lambda += term(d, k);
      zero = zero && k == 0;
    }
    return lambda;
  };
  // inverse_eigen_[index(s, k)] = 1 / (lambda N) for slab spectral entry s and last-dimension
  // index k (0 for the mean); each layout below gives its own index
  auto fill_eigen = [&](const auto &index) {
    for (std::ptrdiff_t s = 0; s < lay_.slab_spec; ++s) {
      bool zero = true;
      const Real ls = slab_term(s, zero);
      for (int k = 0; k < lay_.last_n; ++k)
        inverse_eigen_[static_cast<std::size_t>(index(s, k))] =
            zero && k == 0 ? 0.0 : 1.0 / ((ls + term(dim - 1, k)) * N);
    }
  };

  if (threads_ == 1) {
    // one thread: FFTW's own dim-dimensional plans, the spectrum in its natural order in
    // spectrum_ (slab entry fastest), which is faster serially than the slab copies
    int nrev[dim];
    for (int d = 0; d < dim; ++d)
      nrev[d] = grid.n(dim - 1 - d);
    {
      std::lock_guard<std::mutex> lock(planner_mutex());
      serial_forward_ = plan_unbuffered_if_possible(flags_ | FFTW_DESTROY_INPUT, [&](unsigned f) {
        return static_cast<void *>(fftw_plan_dft_r2c(dim, nrev, real_, as_fftw(spectrum_), f));
      });
      serial_backward_ = plan_unbuffered_if_possible(flags_ | FFTW_DESTROY_INPUT, [&](unsigned f) {
        return static_cast<void *>(fftw_plan_dft_c2r(dim, nrev, as_fftw(spectrum_), real_, f));
      });
    }
    inverse_eigen_.resize(static_cast<std::size_t>(lay_.slab_spec * lay_.last_n));
    fill_eigen([&](std::ptrdiff_t s, int k) { return k * lay_.slab_spec + s; });
    return;
  }

  for (int t = 0; t < threads_; ++t) {
    slab_scratch_.push_back(alloc(lay_.group * lay_.slab_spec));
    column_scratch_.push_back(alloc(W * lay_.pitch));
  }
  {
    std::lock_guard<std::mutex> lock(planner_mutex());
    for (std::ptrdiff_t s = 0; s < lay_.last_n; s += lay_.group) {
      SlabGroup g;
      g.first = s;
      g.count = std::min(lay_.group, lay_.last_n - s);
      g.forward = find_or_plan_slabs(g.count, real_ + s * lay_.slab_real, slab_scratch_[0], true);
      g.backward = find_or_plan_slabs(g.count, real_ + s * lay_.slab_real, slab_scratch_[0], false);
      groups_.push_back(g);
    }
    fftw_complex *c = as_fftw(column_scratch_[0]);
    const int n = lay_.last_n, w = static_cast<int>(W);
    const int m = lay_.pitch;
    column_forward_ = plan_unbuffered_if_possible(flags_, [&](unsigned f) {
      return static_cast<void *>(
          fftw_plan_many_dft(1, &n, w, c, nullptr, 1, m, c, nullptr, 1, m, FFTW_FORWARD, f));
    });
    column_backward_ = plan_unbuffered_if_possible(flags_, [&](unsigned f) {
      return static_cast<void *>(
          fftw_plan_many_dft(1, &n, w, c, nullptr, 1, m, c, nullptr, 1, m, FFTW_BACKWARD, f));
    });
  }
  std::fill(column_scratch_[0], column_scratch_[0] + W * lay_.pitch, std::complex<Real>(0, 0));

  // eigenvalues in the column scratch's order: block j, column c (slab spectral entry
  // 16 j + c), last-dimension index k; 0 in the padding
  inverse_eigen_.assign(static_cast<std::size_t>(lay_.blocks * W * lay_.pitch), 0.0);
  fill_eigen([&](std::ptrdiff_t s, int k) { return s * lay_.pitch + k; });
}

// real-to-complex (or back) over dimensions 0 .. dim-2 of `count` consecutive slabs; a plan is
// shared by every group with the same count and alignments
template <int dim>
void *PoissonFft<dim>::find_or_plan_slabs(std::ptrdiff_t count, Real *in, std::complex<Real> *out,
                                          bool forward) {
  const int ai = alignment(in), ao = alignment(out);
  for (const Plan &p : plans_)
    if (p.count == count && p.in_alignment == ai && p.out_alignment == ao && p.forward == forward)
      return p.plan;
  int nrev[dim - 1]; // FFTW takes the slowest dimension first: reverse ours
  for (int d = 0; d < dim - 1; ++d)
    nrev[d] = grid_.n(dim - 2 - d);
  const int howmany = static_cast<int>(count), rd = static_cast<int>(lay_.slab_real),
            sd = static_cast<int>(lay_.slab_spec);
  void *plan = plan_unbuffered_if_possible(flags_ | FFTW_DESTROY_INPUT, [&](unsigned f) {
    return forward
               ? static_cast<void *>(fftw_plan_many_dft_r2c(dim - 1, nrev, howmany, in, nullptr, 1,
                                                            rd, as_fftw(out), nullptr, 1, sd, f))
               : static_cast<void *>(fftw_plan_many_dft_c2r(dim - 1, nrev, howmany, as_fftw(out),
                                                            nullptr, 1, sd, in, nullptr, 1, rd, f));
  });
  plans_.push_back({count, ai, ao, forward, plan});
  return plan;
}

template <int dim> PoissonFft<dim>::~PoissonFft() {
  std::lock_guard<std::mutex> lock(planner_mutex());
  for (const Plan &p : plans_)
    fftw_destroy_plan(static_cast<fftw_plan>(p.plan));
  for (void *p : {serial_forward_, serial_backward_, column_forward_, column_backward_})
    if (p != nullptr)
      fftw_destroy_plan(static_cast<fftw_plan>(p));
  fftw_free(real_);
  fftw_free(spectrum_);
  for (auto *p : slab_scratch_)
    fftw_free(p);
  for (auto *p : column_scratch_)
    fftw_free(p);
}

template <int dim> void PoissonFft<dim>::solve() {
  constexpr std::ptrdiff_t W = kBlockWidth;
  Real *const re = real_;
  std::complex<Real> *const blk = spectrum_;
  const Real *const ie = inverse_eigen_.data();
  const std::ptrdiff_t S = lay_.slab_spec, L = lay_.last_n, m = lay_.pitch, nb = lay_.blocks;
  const auto ng = static_cast<std::ptrdiff_t>(groups_.size());
  if (threads_ == 1) {
    fftw_execute(static_cast<fftw_plan>(serial_forward_));
    const std::ptrdiff_t n = S * L;
    for (std::ptrdiff_t q = 0; q < n; ++q)
      blk[q] *= ie[q];
    fftw_execute(static_cast<fftw_plan>(serial_backward_));
    return;
  }
#pragma omp parallel num_threads(threads_)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    std::complex<Real> *const slab = slab_scratch_[t];
    std::complex<Real> *const col = column_scratch_[t];
    // 1. slabs forward, into the column blocks
#pragma omp for schedule(static)
    for (std::ptrdiff_t i = 0; i < ng; ++i) {
      const SlabGroup &g = groups_[static_cast<std::size_t>(i)];
      fftw_execute_dft_r2c(static_cast<fftw_plan>(g.forward), re + g.first * lay_.slab_real,
                           as_fftw(slab));
      for (std::ptrdiff_t j = 0; j < nb; ++j) {
        std::complex<Real> *dst = blk + (j * L + g.first) * W;
        const std::complex<Real> *src = slab + j * W;
        const std::ptrdiff_t width = std::min(W, S - j * W);
        for (std::ptrdiff_t r = 0; r < g.count; ++r)
          for (std::ptrdiff_t c = 0; c < width; ++c)
            dst[r * W + c] = src[r * S + c];
      }
    }
    // 2. along the last dimension, block by block: phi_k = rhs_k / (lambda_k N)
#pragma omp for schedule(static)
    for (std::ptrdiff_t j = 0; j < nb; ++j) {
      std::complex<Real> *b = blk + j * L * W;
      for (std::ptrdiff_t k = 0; k < L; ++k)
        for (std::ptrdiff_t c = 0; c < W; ++c)
          col[c * m + k] = b[k * W + c];
      fftw_execute_dft(static_cast<fftw_plan>(column_forward_), as_fftw(col), as_fftw(col));
      const Real *e = ie + j * W * m;
      for (std::ptrdiff_t q = 0; q < W * m; ++q)
        col[q] *= e[q];
      fftw_execute_dft(static_cast<fftw_plan>(column_backward_), as_fftw(col), as_fftw(col));
      for (std::ptrdiff_t k = 0; k < L; ++k)
        for (std::ptrdiff_t c = 0; c < W; ++c)
          b[k * W + c] = col[c * m + k];
    }
    // 3. out of the column blocks, slabs backward
#pragma omp for schedule(static)
    for (std::ptrdiff_t i = 0; i < ng; ++i) {
      const SlabGroup &g = groups_[static_cast<std::size_t>(i)];
      for (std::ptrdiff_t j = 0; j < nb; ++j) {
        const std::complex<Real> *src = blk + (j * L + g.first) * W;
        std::complex<Real> *dst = slab + j * W;
        const std::ptrdiff_t width = std::min(W, S - j * W);
        for (std::ptrdiff_t r = 0; r < g.count; ++r)
          for (std::ptrdiff_t c = 0; c < width; ++c)
            dst[r * S + c] = src[r * W + c];
      }
      fftw_execute_dft_c2r(static_cast<fftw_plan>(g.backward), as_fftw(slab),
                           re + g.first * lay_.slab_real);
    }
  }
}

template <int dim> void PoissonFft<dim>::solve_into(Real *phi) {
  solve();
  const std::ptrdiff_t n0 = grid_.n(0), rows = grid_.rows();
  for (std::ptrdiff_t r = 0; r < rows; ++r) // (tests and benchmarks only: the step reads rhs())
    std::memcpy(phi + grid_.row_start(r), real_ + r * n0,
                static_cast<std::size_t>(n0) * sizeof(Real));
  grid_.fill_ghosts(phi);
}

template <int dim>
std::size_t PoissonFft<dim>::estimate_bytes(const IndexD<dim> &cells, int threads) {
  const Layout l(cells);
  const auto n = [](std::ptrdiff_t k) { return static_cast<std::size_t>(k); };
  constexpr std::ptrdiff_t W = kBlockWidth;
  if (threads <= 1) // natural-order spectrum and eigenvalues
    return n(l.cells) * sizeof(Real) +
           n(l.slab_spec * l.last_n) * (sizeof(std::complex<Real>) + sizeof(Real));
  return n(l.cells) * sizeof(Real) + n(l.blocks * l.last_n * W) * sizeof(std::complex<Real>) +
         n(l.blocks * W * l.pitch) * sizeof(Real) +
         n(threads) * n(l.group * l.slab_spec + W * l.pitch) * sizeof(std::complex<Real>);
}

template <int dim> std::size_t PoissonFft<dim>::bytes() const {
  return estimate_bytes(grid_.n(), threads_);
}

template class PoissonFft<2>;
template class PoissonFft<3>;

} // namespace wb::cfd
