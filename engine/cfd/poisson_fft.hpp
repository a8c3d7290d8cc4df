#pragma once
// Periodic Poisson solver for the pressure projection: lap(phi) = rhs on the cell centres of a
// Grid<dim>, where lap is the discrete operator div(grad) of the MAC grid (the (2 dim + 1)-point
// Laplacian). FFTW real-to-complex transforms diagonalise it exactly: mode k has eigenvalue
//   lambda(k) = sum_d (2 cos(2 pi k_d / n_d) - 2) / h^2                      [1/m^2]
// so the projected velocity is divergence-free to round-off, not to a solver tolerance. The
// mean of rhs (k = 0) must vanish on a periodic domain; it is removed and phi has zero mean.
//
// Parallel layout (a slab decomposition, shared by the caller's OpenMP threads in one parallel
// region per solve): a slab is one index of the last dimension (a row in 2D, a plane in 3D).
//   1. each thread transforms groups of slabs (real-to-complex, dimensions 0 .. dim-2) into its
//      own scratch and copies them into the column-blocked spectrum: block j holds spectral
//      slab entries 16 j .. 16 j + 15 for every index of the last dimension, contiguously;
//   2. each thread takes whole blocks: copies one into its scratch column by column, transforms
//      along the last dimension, divides by lambda N, transforms back and copies it back;
//   3. as 1, backwards (complex-to-real into rhs()).
// Every exchange between threads reads and writes whole contiguous pieces (16 slabs x 16
// entries, 4 KiB in 2D), never single strided values: on the 2-core host, strided reads of
// values the other core had just written made the column phase slower on two threads than
// on one (docs/PERFORMANCE.md "CFD"). With one thread the slab copies are pure overhead:
// FFTW's own dim-dimensional plans do the whole transform.
// Plans and buffers are made once in the constructor (FFTW_MEASURE for grids of 2^16 cells
// or more). The plans are made with FFTW_NO_BUFFERING, so that solve() allocates nothing,
// for every n0 that is even (or 25, or at most 15) and every n_d whose prime factors are
// small. Otherwise FFTW allocates inside the execution (docs/CFD.md "Allocation"): it has no
// unbuffered real-to-complex plan for most odd n0 (those are planned with buffers), and its
// Rader and Bluestein transforms for large prime factors allocate in any case. FFTW's planner
// is not thread-safe: construction is serialised by a mutex; executing plans from several
// threads at once is safe. Throws std::runtime_error if FFTW cannot plan the grid at all.
#include "cfd/grid.hpp"

#include <complex>
#include <vector>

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
  // the memory a solver of these cells and threads will hold, before making one [B]
  static std::size_t estimate_bytes(const IndexD<dim> &cells, int threads);

  static constexpr std::ptrdiff_t kBlockWidth = 16; // spectral slab entries per column block

private:
  // a group of consecutive slabs and its plans (shared by groups of the same size and
  // alignment)
  struct SlabGroup {
    std::ptrdiff_t first = 0, count = 0;
    void *forward = nullptr, *backward = nullptr;
  };
  void *find_or_plan_slabs(std::ptrdiff_t count, Real *in, std::complex<Real> *out, bool forward);

  // the sizes derived from the cells (one definition for the solver and estimate_bytes)
  struct Layout {
    std::ptrdiff_t cells = 1;
    std::ptrdiff_t slab_real = 0; // real values per slab (n_0 ... n_(dim-2))
    std::ptrdiff_t slab_spec = 0; // complex values per slab (n_0/2+1) n_1 ... n_(dim-2)
    std::ptrdiff_t blocks = 0;    // column blocks, ceil(slab_spec / kBlockWidth)
    std::ptrdiff_t group = 0;     // slabs per group
    int last_n = 0;               // n_(dim-1), the column length
    int pitch = 0;                // column pitch in the column scratch [complex values]
    explicit Layout(const IndexD<dim> &n);
  };

  const Grid<dim> grid_;
  const Layout lay_;
  int threads_ = 1;
  unsigned flags_ = 0;

  Real *real_ = nullptr; // rhs / phi, cells()
  // the spectrum: several threads, blocks x last_n x kBlockWidth; one thread, FFTW's natural
  // order (slab entry fastest, slab_spec x last_n)
  std::complex<Real> *spectrum_ = nullptr;
  // 1 / (lambda N): several threads, per block, column and index with the column pitch; one
  // thread, in the spectrum's natural order
  std::vector<Real> inverse_eigen_;
  std::vector<std::complex<Real> *> slab_scratch_, column_scratch_; // one of each per thread
  std::vector<SlabGroup> groups_;
  void *column_forward_ = nullptr, *column_backward_ = nullptr;
  void *serial_forward_ = nullptr, *serial_backward_ = nullptr; // one thread only
  struct Plan {
    std::ptrdiff_t count;
    int in_alignment, out_alignment;
    bool forward;
    void *plan;
  };
  std::vector<Plan> plans_; // every distinct slab plan, destroyed once
};

extern template class PoissonFft<2>;
extern template class PoissonFft<3>;

} // namespace wb::cfd
