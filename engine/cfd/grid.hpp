#pragma once
// Uniform Cartesian grid of the CFD solver, periodic in every direction, in `dim` = 2 or 3
// dimensions (one code for both: the dimension is a template parameter everywhere in cfd/).
//
// Cells are cubes of edge h [m]; cell i = (i_0, ..., i_{dim-1}) spans
// [origin + i h, origin + (i + 1) h]. Arrays are stored with one ghost layer on every side
// (padded extent n_d + 2), dimension 0 fastest, so a stencil reads its neighbours at fixed
// offsets +-stride(d) and never wraps indices; fill_ghosts() copies the periodic images.
//
// Staggered (MAC) placement (Harlow & Welch 1965, Phys. Fluids 8:2182): pressure and
// divergence live at cell centres, velocity component a at the centre of the cell's upper
// face in direction a, i.e. at origin + (i + 1/2 + e_a / 2) h.
#include "core/types.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace wb::cfd {

template <int dim> using VecD = Eigen::Matrix<Real, dim, 1>;
template <int dim> using IndexD = std::array<int, dim>;

template <int dim> class Grid {
  static_assert(dim == 2 || dim == 3, "the CFD grid is 2D or 3D");

public:
  Grid() = default;
  // n cells per direction, cell size h [m], lower corner origin [m]
  Grid(IndexD<dim> n, Real h, VecD<dim> origin) : n_(n), h_(h), origin_(origin) {
    std::ptrdiff_t s = 1;
    for (int d = 0; d < dim; ++d) {
      stride_[static_cast<std::size_t>(d)] = s;
      s *= n_[static_cast<std::size_t>(d)] + 2;
    }
    padded_ = s;
    interior_ = 1;
    for (int d = 0; d < dim; ++d)
      interior_ *= n_[static_cast<std::size_t>(d)];
  }

  int n(int d) const { return n_[static_cast<std::size_t>(d)]; }
  const IndexD<dim> &n() const { return n_; }
  Real h() const { return h_; } // [m]
  const VecD<dim> &origin() const { return origin_; }
  Real length(int d) const { return h_ * n(d); } // domain edge [m]
  Real cell_volume() const {                     // [m^dim]
    Real v = 1;
    for (int d = 0; d < dim; ++d)
      v *= h_;
    return v;
  }
  std::ptrdiff_t stride(int d) const { return stride_[static_cast<std::size_t>(d)]; }
  std::ptrdiff_t padded_size() const { return padded_; }
  std::ptrdiff_t cells() const { return interior_; }
  // rows along dimension 0: one per interior index (i_1, ..., i_{dim-1})
  std::ptrdiff_t rows() const { return interior_ / n_[0]; }

  // linear index of interior cell i (0-based interior indices)
  std::ptrdiff_t index(const IndexD<dim> &i) const {
    std::ptrdiff_t p = 0;
    for (int d = 0; d < dim; ++d)
      p += (i[static_cast<std::size_t>(d)] + 1) * stride_[static_cast<std::size_t>(d)];
    return p;
  }
  // linear index of the first interior cell of row r (rows() of them), and that row's
  // interior indices i_1.. (i_0 = 0)
  std::ptrdiff_t row_start(std::ptrdiff_t r, IndexD<dim> *cell = nullptr) const {
    IndexD<dim> i{};
    for (int d = 1; d < dim; ++d) {
      const auto nd = static_cast<std::ptrdiff_t>(n_[static_cast<std::size_t>(d)]);
      i[static_cast<std::size_t>(d)] = static_cast<int>(r % nd);
      r /= nd;
    }
    if (cell)
      *cell = i;
    return index(i);
  }
  // position of cell centre i [m]
  VecD<dim> centre(const IndexD<dim> &i) const {
    VecD<dim> x;
    for (int d = 0; d < dim; ++d)
      x[d] = origin_[d] + (i[static_cast<std::size_t>(d)] + 0.5) * h_;
    return x;
  }
  // position of the velocity-a face of cell i [m]
  VecD<dim> face(const IndexD<dim> &i, int a) const {
    VecD<dim> x = centre(i);
    x[a] += 0.5 * h_;
    return x;
  }
  // interior index of the cell containing x, clamped to the grid (no wrap)
  IndexD<dim> cell_of(const VecD<dim> &x) const {
    IndexD<dim> i{};
    for (int d = 0; d < dim; ++d) {
      // clamped in floating point first: NaN and huge coordinates map to the edge cells
      const Real k = std::floor((x[d] - origin_[d]) / h_);
      const Real kc = std::isnan(k) ? 0.0 : std::clamp(k, 0.0, static_cast<Real>(n(d) - 1));
      i[static_cast<std::size_t>(d)] = static_cast<int>(kc);
    }
    return i;
  }

  // periodic ghost layer of a padded array: dimension by dimension over the full padded
  // extent of the others, so edges and corners are filled too
  void fill_ghosts(Real *f) const {
    for (int d = 0; d < dim; ++d) {
      const std::ptrdiff_t s = stride(d);          // contiguous block below dimension d
      const std::ptrdiff_t slab = s * (n(d) + 2);  // one step of the dimensions above d
      const std::ptrdiff_t outer = padded_ / slab; // how many such steps
      const std::ptrdiff_t nd = n(d);
      for (std::ptrdiff_t o = 0; o < outer; ++o) {
        Real *base = f + o * slab;
        if (s == 1) {
          base[0] = base[nd];
          base[nd + 1] = base[1];
        } else {
          std::memcpy(base, base + nd * s, static_cast<std::size_t>(s) * sizeof(Real));
          std::memcpy(base + (nd + 1) * s, base + s, static_cast<std::size_t>(s) * sizeof(Real));
        }
      }
    }
  }

private:
  IndexD<dim> n_{};
  Real h_ = 1;
  VecD<dim> origin_ = VecD<dim>::Zero();
  std::array<std::ptrdiff_t, dim> stride_{};
  std::ptrdiff_t padded_ = 0;
  std::ptrdiff_t interior_ = 0;
};

// one scalar on a padded grid (allocated once; solvers never resize during a run)
using Field = std::vector<Real>;

} // namespace wb::cfd
