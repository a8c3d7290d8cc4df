#include "cfd/navier_stokes.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace wb::cfd {

namespace {

using Idx = std::ptrdiff_t;

// r x f as a 3-vector (2D: r, f in the plane, the moment is along z)
template <int dim> Vec3 cross3(const VecD<dim> &r, const VecD<dim> &f) {
  if constexpr (dim == 2)
    return Vec3(0, 0, r[0] * f[1] - r[1] * f[0]);
  else
    return Vec3(r[0], r[1], r[2]).cross(Vec3(f[0], f[1], f[2]));
}

// calls f(i) for every index tuple with a <= i <= b (inclusive, per dimension), dimension 0
// fastest; nothing when a range is empty
template <int dim, class F> void for_each_index(const IndexD<dim> &a, const IndexD<dim> &b, F &&f) {
  for (int d = 0; d < dim; ++d)
    if (a[static_cast<std::size_t>(d)] > b[static_cast<std::size_t>(d)])
      return;
  IndexD<dim> i = a;
  while (true) {
    f(i);
    int d = 0;
    for (; d < dim; ++d) {
      auto &k = i[static_cast<std::size_t>(d)];
      if (++k <= b[static_cast<std::size_t>(d)])
        break;
      k = a[static_cast<std::size_t>(d)];
    }
    if (d == dim)
      return;
  }
}

// body(r) for every row r < rows on `threads` OpenMP threads (static schedule). With one thread
// it is a plain loop: libgomp allocates a new one-thread team for every parallel region, and a
// step allocates nothing (docs/CFD.md "Allocation")
template <class Body> void for_rows(int threads, Idx rows, const Body &body) {
  if (threads <= 1) {
    for (Idx r = 0; r < rows; ++r)
      body(r);
    return;
  }
#pragma omp parallel for num_threads(threads) schedule(static)
  for (Idx r = 0; r < rows; ++r)
    body(r);
}

// 2D: the velocity (dpsi/dy, -dpsi/dx) of a streamfunction psi (n0 x n1 values at the cell
// corners, rows of n0, periodic) at face (i, j) of component a: a u face lies between corners
// (i, j - 1) and (i, j), a v face between (i - 1, j) and (i, j) [psi's unit / m]
inline Real streamfunction_velocity(const Real *psi, Idx n0, Idx n1, Real inv_h, int a, Idx i,
                                    Idx j) {
  const Idx ii = (i + n0) % n0, jj = (j + n1) % n1;
  return a == 0 ? (psi[jj * n0 + ii] - psi[((jj + n1 - 1) % n1) * n0 + ii]) * inv_h
                : -(psi[jj * n0 + ii] - psi[jj * n0 + (ii + n0 - 1) % n0]) * inv_h;
}

// interior index tuple of padded linear index p
template <int dim> IndexD<dim> cell_index(const Grid<dim> &g, Idx p) {
  IndexD<dim> i{};
  for (int d = 0; d < dim; ++d)
    i[static_cast<std::size_t>(d)] = static_cast<int>((p / g.stride(d)) % (g.n(d) + 2)) - 1;
  return i;
}

// -div(u_a u) h and lap(u_a) h^2 at face p of component a: the products at cell centres
// (b = a) and cell edges (b != a), Harlow & Welch 1965's divergence form on the MAC grid
template <int dim, int a>
inline void face_terms(const std::array<const Real *, dim> &u, const std::array<Idx, dim> &s, Idx p,
                       Real &adv, Real &lap) {
  const Real *ua = u[a];
  const Idx sa = s[a];
  adv = 0;
  lap = -2 * dim * ua[p];
  for (int b = 0; b < dim; ++b) {
    const Idx sb = s[static_cast<std::size_t>(b)];
    lap += ua[p + sb] + ua[p - sb];
    if (b == a) {
      const Real cp = 0.5 * (ua[p] + ua[p + sa]), cm = 0.5 * (ua[p - sa] + ua[p]);
      adv += cp * cp - cm * cm;
    } else {
      const Real *ub = u[static_cast<std::size_t>(b)];
      const Real ep = (ua[p] + ua[p + sb]) * (ub[p] + ub[p + sa]);
      const Real em = (ua[p - sb] + ua[p]) * (ub[p - sb] + ub[p - sb + sa]);
      adv += 0.25 * (ep - em);
    }
  }
}

// w_a = u_a + dt (-div(u_a u) + nu lap(u_a)) for every component, in one sweep over the grid
// (each velocity value is read once for all components)
template <int dim>
void advect_diffuse(const Grid<dim> &g, const std::array<Field, dim> &uf,
                    std::array<Field, dim> &wf, Real dt, Real nu, int threads) {
  const Real c_adv = -dt / g.h(), c_lap = dt * nu / (g.h() * g.h());
  std::array<const Real *, dim> u{};
  std::array<Real *, dim> w{};
  std::array<Idx, dim> s{};
  for (int d = 0; d < dim; ++d) {
    u[static_cast<std::size_t>(d)] = uf[static_cast<std::size_t>(d)].data();
    w[static_cast<std::size_t>(d)] = wf[static_cast<std::size_t>(d)].data();
    s[static_cast<std::size_t>(d)] = g.stride(d);
  }
  const Idx n0 = g.n(0), rows = g.rows();
  for_rows(threads, rows, [&](Idx r) {
    const Idx p0 = g.row_start(r);
    for (Idx p = p0; p < p0 + n0; ++p) {
      Real adv, lap;
      face_terms<dim, 0>(u, s, p, adv, lap);
      w[0][p] = u[0][p] + c_lap * lap + c_adv * adv;
      face_terms<dim, 1>(u, s, p, adv, lap);
      w[1][p] = u[1][p] + c_lap * lap + c_adv * adv;
      if constexpr (dim == 3) {
        face_terms<dim, 2>(u, s, p, adv, lap);
        w[2][p] = u[2][p] + c_lap * lap + c_adv * adv;
      }
    }
  });
}

} // namespace

template <int dim>
FlowSolver<dim>::FlowSolver(FlowConfig<dim> config)
    : cfg_(std::move(config)), grid_(cfg_.cells, cfg_.h_m, cfg_.origin_m) {
  cfg_.threads = std::max(1, cfg_.threads);
  const auto n = static_cast<std::size_t>(grid_.padded_size());
  for (int a = 0; a < dim; ++a) {
    const auto k = static_cast<std::size_t>(a);
    u_[k].assign(n, 0.0);
    u0_[k].assign(n, 0.0);
    w_[k].assign(n, 0.0);
    chi_[k].assign(n, 0.0);
  }
  p_mean_.assign(n, 0.0);
  chi_c_.assign(n, 0.0);
  if (cfg_.incremental_pressure)
    p_last_.assign(static_cast<std::size_t>(grid_.cells()), 0.0);
  poisson_ = std::make_unique<PoissonFft<dim>>(grid_, cfg_.threads);
  const Real h = grid_.h(), nu = cfg_.viscosity_m2_s;
  // default permeability time: a penalization layer sqrt(nu eta) of h / 10, and no longer
  // than a hundredth of the time the reference speed takes over a cell
  eta_ = cfg_.penalty_time_s > 0 ? cfg_.penalty_time_s : 0.01 * h * h / nu;
  if (cfg_.penalty_time_s <= 0 && cfg_.reference_speed_m_s > 0)
    eta_ = std::min(eta_, 0.01 * h / cfg_.reference_speed_m_s);
  eps_ = cfg_.mask_half_width_cells * h;
  if (cfg_.vorticity_sponge && dim != 2)
    throw std::invalid_argument("FlowConfig::vorticity_sponge: 2D only so far (3D needs the "
                                "vector streamfunction of the vorticity's three components)");
  if (cfg_.vorticity_sponge && cfg_.sponge_width_m > 0)
    cv_psi_.assign(static_cast<std::size_t>(grid_.cells()), 0.0);
  Real speed = cfg_.reference_speed_m_s;
  if (cfg_.far_field)
    speed = std::max(speed, cfg_.far_field(0).norm());
  const Real w = cfg_.sponge_width_m;
  eta_sponge_ = cfg_.sponge_time_s > 0 ? cfg_.sponge_time_s
                : speed > 0            ? 0.1 * w / speed
                                       : 0.01 * w * w / nu;
  build_sponge();
  // rest: u = far field everywhere
  if (cfg_.far_field) {
    const VecD<dim> U = cfg_.far_field(0);
    for (int a = 0; a < dim; ++a)
      std::fill(u_[static_cast<std::size_t>(a)].begin(), u_[static_cast<std::size_t>(a)].end(),
                U[a]);
  }
}

template <int dim> FlowSolver<dim>::~FlowSolver() = default;

template <int dim> Real FlowSolver<dim>::chi_of(Real d) const {
  d += cfg_.mask_offset * eps_;
  if (d <= -eps_)
    return 1;
  if (d >= eps_)
    return 0;
  return 0.5 * (1 - std::sin(0.5 * kPi * d / eps_));
}

template <int dim> void FlowSolver<dim>::build_sponge() {
  // chi_sp = max_d ramp_d(x_d), ramp = 1/2 (1 + cos(pi s / w)) of the distance s to the nearer
  // edge along d: one 1D profile per component and dimension (at the component's face
  // positions), so the sponge costs no per-face storage and skips the rows it does not touch
  const Real w = cfg_.sponge_width_m;
  for (int a = 0; a < dim; ++a)
    for (int d = 0; d < dim; ++d) {
      auto &prof = sponge_[static_cast<std::size_t>(a)][static_cast<std::size_t>(d)];
      prof.assign(static_cast<std::size_t>(grid_.n(d)), 0.0);
      if (w <= 0)
        continue;
      const Real lo = grid_.origin()[d], hi = lo + grid_.length(d);
      for (int i = 0; i < grid_.n(d); ++i) {
        const Real x = lo + (i + (d == a ? 1.0 : 0.5)) * grid_.h();
        const Real dist = std::min(x - lo, hi - x);
        prof[static_cast<std::size_t>(i)] =
            dist < w ? 0.5 * (1 + std::cos(kPi * std::max(dist, 0.0) / w)) : 0.0;
      }
    }
  // leading and trailing cells of the x profile inside the sponge
  sponge_x_ends_ = 0;
  if (w > 0)
    while (sponge_x_ends_ < grid_.n(0) / 2 &&
           sponge_[0][0][static_cast<std::size_t>(sponge_x_ends_)] > 0)
      ++sponge_x_ends_;
  sponge_x_ends_ = std::min(sponge_x_ends_ + 1, grid_.n(0) / 2);
}

template <int dim> void FlowSolver<dim>::add_body(Body<dim> *body, bool moving) {
  bodies_.push_back(body);
  moving_.push_back(moving);
  sampling_.push_back(body->samples_loads());
  loads_.emplace_back();
  stage_loads_.emplace_back();
  carry_.emplace_back();
  carry_prev_.emplace_back();
  build_masks(time_, true);
}

template <int dim> void FlowSolver<dim>::build_masks(Real t, bool all) {
  // clear the previous masks (only where they were set)
  for (int a = 0; a < dim; ++a) {
    auto &list = pen_[static_cast<std::size_t>(a)];
    for (const auto &e : list)
      chi_[static_cast<std::size_t>(a)][static_cast<std::size_t>(e.index)] = 0;
    list.clear();
  }
  for (const Idx c : centres_)
    chi_c_[static_cast<std::size_t>(c)] = 0;
  centres_.clear();
  body_speed_ = 0;
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    if (all || moving_[b])
      bodies_[b]->move_to(t);
    const Box<dim> box = bodies_[b]->bounds(eps_ * (1 + std::abs(cfg_.mask_offset)) + grid_.h());
    IndexD<dim> lo = grid_.cell_of(box.lo), hi = grid_.cell_of(box.hi);
    for_each_index<dim>(lo, hi, [&](const IndexD<dim> &i) {
      const Idx p = grid_.index(i);
      {
        const Real d = bodies_[b]->signed_distance(grid_.centre(i));
        const Real chi = chi_of(d);
        if (chi > 0 && chi > chi_c_[static_cast<std::size_t>(p)]) {
          if (chi_c_[static_cast<std::size_t>(p)] == 0)
            centres_.push_back(p);
          chi_c_[static_cast<std::size_t>(p)] = chi;
        }
      }
      for (int a = 0; a < dim; ++a) {
        const VecD<dim> x = grid_.face(i, a);
        const Real d = bodies_[b]->signed_distance(x);
        const Real chi = chi_of(d);
        auto &field = chi_[static_cast<std::size_t>(a)];
        if (chi <= 0 || chi <= field[static_cast<std::size_t>(p)])
          continue;
        const Real us = bodies_[b]->velocity(x)[a];
        auto &list = pen_[static_cast<std::size_t>(a)];
        if (field[static_cast<std::size_t>(p)] > 0) { // another body had it: take it over
          for (auto &e : list)
            if (e.index == p)
              e = {p, chi, us, static_cast<int>(b)};
        } else {
          list.push_back({p, chi, us, static_cast<int>(b)});
        }
        field[static_cast<std::size_t>(p)] = chi;
        body_speed_ = std::max(body_speed_, std::abs(us));
      }
    });
  }
  // room for a moving body's mask to change size without reallocating every few steps
  // (grown to twice the size whenever less than a quarter is left)
  for (auto &list : pen_)
    if (4 * list.capacity() < 5 * list.size() + 64)
      list.reserve(2 * list.size() + 64);
  if (4 * centres_.capacity() < 5 * centres_.size() + 64)
    centres_.reserve(2 * centres_.size() + 64);
}

template <int dim>
void FlowSolver<dim>::set_velocity(const std::function<VecD<dim>(const VecD<dim> &)> &u, Real t) {
  time_ = t;
  for (int a = 0; a < dim; ++a) {
    Field &ua = u_[static_cast<std::size_t>(a)];
    for (Idx r = 0; r < grid_.rows(); ++r) {
      IndexD<dim> i;
      const Idx p0 = grid_.row_start(r, &i);
      for (int i0 = 0; i0 < grid_.n(0); ++i0) {
        i[0] = i0;
        ua[static_cast<std::size_t>(p0 + i0)] = u(grid_.face(i, a))[a];
      }
    }
  }
  // project: w = u, solve, u = w - grad phi (dt = 1: phi is a potential [m^2/s])
  for (int a = 0; a < dim; ++a)
    w_[static_cast<std::size_t>(a)] = u_[static_cast<std::size_t>(a)];
  std::fill(p_mean_.begin(), p_mean_.end(), 0.0);
  std::fill(p_last_.begin(), p_last_.end(), 0.0);
  project_combine(1.0, 0.0, 0.0);
  std::fill(p_mean_.begin(), p_mean_.end(), 0.0);
  std::fill(p_last_.begin(), p_last_.end(), 0.0); // that was a potential, not a pressure
  if (!bodies_.empty())
    build_masks(time_, true);
  for (auto &f : u_)
    grid_.fill_ghosts(f.data());
  measure(0);
}

template <int dim> Real FlowSolver<dim>::suggest_dt() const {
  const Real h = grid_.h();
  Real speed = std::max(cfg_.reference_speed_m_s, body_speed_);
  // advective: dt sum_a max|u_a| / h = cfl, with the solver's current max speed in every
  // component as the bound of the sum
  speed = std::max(speed, diag_.max_speed_m_s);
  if (cfg_.far_field)
    speed = std::max(speed, cfg_.far_field(time_).cwiseAbs().maxCoeff());
  Real dt = cfg_.dt_max_s;
  if (speed > 0)
    dt = std::min(dt, cfg_.cfl * h / (dim * speed));
  dt = std::min(dt, cfg_.viscous_number * h * h / (2 * dim * cfg_.viscosity_m2_s));
  return dt;
}

template <int dim> void FlowSolver<dim>::penalize(Real dt, Real t, Real weight) {
  const Real lambda = dt / eta_;
  const Real rho_dv = cfg_.density_kg_m3 * grid_.cell_volume();
  for (int a = 0; a < dim; ++a) {
    Real *wa = w_[static_cast<std::size_t>(a)].data();
    for (const auto &e : pen_[static_cast<std::size_t>(a)]) {
      const Real before = wa[e.index];
      const Real after = (before + lambda * e.chi * e.us) / (1 + lambda * e.chi);
      wa[e.index] = after;
      // reaction on the body of the forcing (after - before) / dt on the fluid
      const Real f = weight * rho_dv * (before - after) / dt;
      auto &L = stage_loads_[static_cast<std::size_t>(e.body)];
      VecD<dim> fv = VecD<dim>::Zero();
      fv[a] = f;
      L.force += fv;
      L.moment += cross3<dim>(grid_.face(cell_index(grid_, e.index), a) -
                                  bodies_[static_cast<std::size_t>(e.body)]->reference_point(),
                              fv);
      L.power_W -= f * e.us;
      if (sampling_[static_cast<std::size_t>(e.body)])
        bodies_[static_cast<std::size_t>(e.body)]->add_face_load(
            grid_.face(cell_index(grid_, e.index), a), fv);
    }
  }
  if (cfg_.sponge_width_m <= 0 || cfg_.vorticity_sponge) // damp_vorticity does that sponge
    return;
  const Real ls = dt / eta_sponge_;
  const VecD<dim> U = cfg_.far_field ? cfg_.far_field(t) : VecD<dim>::Zero();
  const Idx n0 = grid_.n(0), ends = sponge_x_ends_;
  for (int a = 0; a < dim; ++a) {
    Real *wa = w_[static_cast<std::size_t>(a)].data();
    const auto &prof = sponge_[static_cast<std::size_t>(a)];
    const Real *px = prof[0].data();
    const Real Ua = U[a];
    auto relax = [&](Idx q, Real chi) { wa[q] = (wa[q] + ls * chi * Ua) / (1 + ls * chi); };
    for_rows(cfg_.threads, grid_.rows(), [&](Idx r) {
      IndexD<dim> cell;
      const Idx p0 = grid_.row_start(r, &cell);
      Real row = 0;
      for (int d = 1; d < dim; ++d)
        row = std::max(row, prof[static_cast<std::size_t>(d)]
                                [static_cast<std::size_t>(cell[static_cast<std::size_t>(d)])]);
      if (row > 0) {
        for (Idx i = 0; i < n0; ++i)
          relax(p0 + i, std::max(row, px[i]));
      } else {
        for (Idx i = 0; i < ends; ++i)
          if (px[i] > 0)
            relax(p0 + i, px[i]);
        for (Idx i = n0 - ends; i < n0; ++i)
          if (px[i] > 0)
            relax(p0 + i, px[i]);
      }
    });
  }
}

template <int dim> void FlowSolver<dim>::project_combine(Real dt, Real weight, Real a0) {
  for (auto &f : w_)
    grid_.fill_ghosts(f.data());
  const Idx n0 = grid_.n(0), rows = grid_.rows();
  const Real inv_h_dt = 1 / (grid_.h() * dt);
  Real *rhs = poisson_->rhs();
  std::array<const Real *, dim> w{};
  std::array<Idx, dim> s{};
  for (int a = 0; a < dim; ++a) {
    w[static_cast<std::size_t>(a)] = w_[static_cast<std::size_t>(a)].data();
    s[static_cast<std::size_t>(a)] = grid_.stride(a);
  }
  for_rows(cfg_.threads, rows, [&](Idx r) {
    const Idx p0 = grid_.row_start(r);
    Real *__restrict out = rhs + r * n0;
    const Real *__restrict w0 = w[0] + p0;
    const Real *__restrict w1 = w[1] + p0;
    const Idx s1 = s[1];
    if constexpr (dim == 2) {
      for (Idx i = 0; i < n0; ++i)
        out[i] = (w0[i] - w0[i - 1] + w1[i] - w1[i - s1]) * inv_h_dt;
    } else {
      const Real *__restrict w2 = w[2] + p0;
      const Idx s2 = s[2];
      for (Idx i = 0; i < n0; ++i)
        out[i] = (w0[i] - w0[i - 1] + w1[i] - w1[i - s1] + w2[i] - w2[i - s2]) * inv_h_dt;
    }
  });
  // the pressure is read where the solver leaves it (rows of n0, no ghosts, periodic: the
  // upper neighbour of the last cell in a direction is the first), without copying it into a
  // padded field; one sweep updates every component and the stage-weighted pressure sum
  // (interior; its ghosts are filled once after the step)
  poisson_->solve();
  const Real *P = poisson_->rhs();
  const Real dt_h = dt / grid_.h();
  Real *pm = p_mean_.data();
  std::array<Real *, dim> u{};
  std::array<const Real *, dim> u0{};
  for (int a = 0; a < dim; ++a) {
    u[static_cast<std::size_t>(a)] = u_[static_cast<std::size_t>(a)].data();
    u0[static_cast<std::size_t>(a)] = u0_[static_cast<std::size_t>(a)].data();
  }
  const bool accumulate = weight != 0, first = a0 == 0;
  const bool incremental = !p_last_.empty();
  const Real b0 = 1 - a0;
  const Idx n1 = grid_.n(1), n2 = dim == 3 ? grid_.n(dim - 1) : 1;
  for_rows(cfg_.threads, rows, [&](Idx r) {
    const Idx p0 = grid_.row_start(r);
    const Real *__restrict pr = P + r * n0;
    // the rows above in directions 1 (and 2), with the periodic wrap
    const Idx j = r % n1, k = r / n1;
    const Real *__restrict pn1 = P + (j + 1 < n1 ? r + 1 : r - (n1 - 1)) * n0;
    const Real *__restrict pn2 = P + (k + 1 < n2 ? r + n1 : r - n1 * (n2 - 1)) * n0;
    Real *__restrict pmr = pm + p0;
    if (incremental) { // the pressure is the last one plus this increment
      Real *__restrict pl = p_last_.data() + r * n0;
      for (Idx i = 0; i < n0; ++i)
        pl[i] += pr[i];
      if (accumulate && first)
        for (Idx i = 0; i < n0; ++i)
          pmr[i] = weight * pl[i];
      else if (accumulate)
        for (Idx i = 0; i < n0; ++i)
          pmr[i] += weight * pl[i];
    } else if (accumulate && first) // the first stage starts the sum
      for (Idx i = 0; i < n0; ++i)
        pmr[i] = weight * pr[i];
    else if (accumulate)
      for (Idx i = 0; i < n0; ++i)
        pmr[i] += weight * pr[i];
    const Real *__restrict w0 = w[0] + p0;
    const Real *__restrict w1 = w[1] + p0;
    const Real *__restrict u00 = u0[0] + p0;
    const Real *__restrict u01 = u0[1] + p0;
    Real *__restrict o0 = u[0] + p0;
    Real *__restrict o1 = u[1] + p0;
    // w is not needed after this
    for (Idx i = 0; i + 1 < n0; ++i)
      o0[i] = a0 * u00[i] + b0 * (w0[i] - dt_h * (pr[i + 1] - pr[i]));
    o0[n0 - 1] = a0 * u00[n0 - 1] + b0 * (w0[n0 - 1] - dt_h * (pr[0] - pr[n0 - 1]));
    for (Idx i = 0; i < n0; ++i)
      o1[i] = a0 * u01[i] + b0 * (w1[i] - dt_h * (pn1[i] - pr[i]));
    if constexpr (dim == 3) {
      const Real *__restrict w2 = w[dim - 1] + p0;
      const Real *__restrict u02 = u0[dim - 1] + p0;
      Real *__restrict o2 = u[dim - 1] + p0;
      for (Idx i = 0; i < n0; ++i)
        o2[i] = a0 * u02[i] + b0 * (w2[i] - dt_h * (pn2[i] - pr[i]));
    } else {
      (void)pn2;
    }
  });
}

template <int dim> void FlowSolver<dim>::apply_last_pressure(Real dt) {
  const Idx n0 = grid_.n(0), n1 = grid_.n(1), n2 = dim == 3 ? grid_.n(dim - 1) : 1;
  const Real dt_h = dt / grid_.h();
  const Real *P = p_last_.data();
  std::array<Real *, dim> w{};
  for (int a = 0; a < dim; ++a)
    w[static_cast<std::size_t>(a)] = w_[static_cast<std::size_t>(a)].data();
  for_rows(cfg_.threads, grid_.rows(), [&](Idx r) {
    const Idx p0 = grid_.row_start(r);
    const Real *__restrict pr = P + r * n0;
    // the rows above in directions 1 (and 2), with the periodic wrap (as project_combine)
    const Idx j = r % n1, k = r / n1;
    const Real *__restrict pn1 = P + (j + 1 < n1 ? r + 1 : r - (n1 - 1)) * n0;
    const Real *__restrict pn2 = P + (k + 1 < n2 ? r + n1 : r - n1 * (n2 - 1)) * n0;
    Real *__restrict w0 = w[0] + p0;
    Real *__restrict w1 = w[1] + p0;
    for (Idx i = 0; i + 1 < n0; ++i)
      w0[i] -= dt_h * (pr[i + 1] - pr[i]);
    w0[n0 - 1] -= dt_h * (pr[0] - pr[n0 - 1]);
    for (Idx i = 0; i < n0; ++i)
      w1[i] -= dt_h * (pn1[i] - pr[i]);
    if constexpr (dim == 3) {
      Real *__restrict w2 = w[dim - 1] + p0;
      for (Idx i = 0; i < n0; ++i)
        w2[i] -= dt_h * (pn2[i] - pr[i]);
    } else {
      (void)pn2;
    }
  });
}

template <int dim> void FlowSolver<dim>::damp_vorticity(Real dt, Real t) {
  if constexpr (dim == 2) {
    // seed of the method: Engels et al. 2016 (FLUSI). The removed vorticity
    // q = (1 - exp(-chi_sp dt / eta_sp)) omega at the cell corners has the streamfunction
    // lap(psi) = -q (periodic, the same MAC Laplacian the projection inverts, so the FFT
    // solver serves at corners too), and u -= (dpsi/dy, -dpsi/dx) takes exactly q out of the
    // discrete curl while keeping div u = 0. The mean of q, which no periodic streamfunction
    // carries, stays; chi_sp = max(ramp_x, ramp_y) at the corner, as at the faces.
    for (auto &f : u_)
      grid_.fill_ghosts(f.data());
    const Idx n0 = grid_.n(0), n1 = grid_.n(1), s1 = grid_.stride(1);
    const Real inv_h = 1 / grid_.h(), rate = dt / eta_sponge_;
    const Real *px = sponge_[0][0].data(); // x ramp at u faces: x = (i + 1) h, the corners'
    const Real *py = sponge_[1][1].data(); // y ramp at v faces: y = (j + 1) h
    Real *q = poisson_->rhs();
    const Real *u = u_[0].data(), *v = u_[1].data();
    for_rows(cfg_.threads, n1, [&](Idx j) {
      const Idx p0 = grid_.row_start(j);
      Real *__restrict out = q + j * n0;
      for (Idx i = 0; i < n0; ++i) {
        const Real chi = std::max(px[i], py[j]);
        const Idx p = p0 + i;
        const Real omega = ((v[p + 1] - v[p]) - (u[p + s1] - u[p])) * inv_h; // [1/s]
        // lap(psi) = -q
        out[i] = chi > 0 ? -(1 - std::exp(-rate * chi)) * omega : 0.0;
      }
    });
    poisson_->solve();
    const Real *psi = poisson_->rhs(); // [m^2/s], rows of n0 with the periodic wrap
    Real *uo = u_[0].data(), *vo = u_[1].data();
    Real *cv = cv_psi_.data();
    for_rows(cfg_.threads, n1, [&](Idx j) { // u -= streamfunction_velocity, row by row
      const Idx p0 = grid_.row_start(j);
      const Real *__restrict pr = psi + j * n0;
      Real *__restrict cvr = cv + j * n0;
      for (Idx i = 0; i < n0; ++i) // for control_volume_force
        cvr[i] += pr[i];
      const Real *__restrict pd = psi + (j > 0 ? j - 1 : n1 - 1) * n0; // the row below
      for (Idx i = 0; i < n0; ++i) // u face (i, j) lies between corners (i, j - 1) and (i, j)
        uo[p0 + i] -= (pr[i] - pd[i]) * inv_h;
      vo[p0] += (pr[0] - pr[n0 - 1]) * inv_h; // v face (i, j): corners (i - 1, j) and (i, j)
      for (Idx i = 1; i < n0; ++i)
        vo[p0 + i] += (pr[i] - pr[i - 1]) * inv_h;
    });
    // the fluid inside the masks moved with the rest, by no force of the body's: its momentum
    // at the last step's end moves too (as in add_uniform_velocity), or the bodies would book
    // the change as a load
    for (int a = 0; a < dim; ++a)
      for (const auto &e : pen_[static_cast<std::size_t>(a)]) {
        const IndexD<dim> c = cell_index(grid_, e.index);
        move_inside_momentum(e, a, -streamfunction_velocity(psi, n0, n1, inv_h, a, c[0], c[1]));
      }
    // the mean flow, which the vorticity does not set: a uniform shift to U_inf(t), booked on
    // no body (add_uniform_velocity moves the masks' inside momentum with it)
    VecD<dim> mean = VecD<dim>::Zero();
    for (int a = 0; a < dim; ++a) {
      const Real *ua = u_[static_cast<std::size_t>(a)].data();
      Real sum = 0;
      for (Idx r = 0; r < grid_.rows(); ++r) {
        const Idx p0 = grid_.row_start(r);
        for (Idx i = 0; i < n0; ++i)
          sum += ua[p0 + i];
      }
      mean[a] = sum / static_cast<Real>(grid_.cells());
    }
    const VecD<dim> U = cfg_.far_field ? cfg_.far_field(t) : VecD<dim>::Zero();
    add_uniform_velocity(U - mean);
    cv_shift_ += U - mean;
  } else {
    (void)dt;
    (void)t;
  }
}

template <int dim> void FlowSolver<dim>::measure(Real dt) {
  const Idx n0 = grid_.n(0), rows = grid_.rows();
  Real vmax = 0, ke = 0, divmax = 0;
  bool finite = true;
  std::array<const Real *, dim> u{};
  std::array<Idx, dim> s{};
  for (int a = 0; a < dim; ++a) {
    u[static_cast<std::size_t>(a)] = u_[static_cast<std::size_t>(a)].data();
    s[static_cast<std::size_t>(a)] = grid_.stride(a);
  }
  // one row's share of the maxima and the kinetic energy sum
  auto row = [&](Idx r, Real &vm, Real &k2, Real &dm, bool &fin) {
    const Idx p0 = grid_.row_start(r);
    for (Idx q = p0; q < p0 + n0; ++q) {
      Real div = 0;
      for (int a = 0; a < dim; ++a) {
        const Real v = u[static_cast<std::size_t>(a)][q];
        k2 += v * v;
        vm = std::max(vm, std::abs(v));
        div += v - u[static_cast<std::size_t>(a)][q - s[static_cast<std::size_t>(a)]];
      }
      dm = std::max(dm, std::abs(div));
    }
    fin = fin && std::isfinite(k2);
  };
  if (cfg_.threads <= 1) { // a plain loop, as for_rows
    for (Idx r = 0; r < rows; ++r)
      row(r, vmax, ke, divmax, finite);
  } else {
#pragma omp parallel for num_threads(cfg_.threads) schedule(static)                            \
    reduction(max : vmax, divmax) reduction(+ : ke) reduction(&& : finite)
    for (Idx r = 0; r < rows; ++r)
      row(r, vmax, ke, divmax, finite);
  }
  diag_.time_s = time_;
  diag_.dt_s = dt;
  diag_.max_speed_m_s = vmax;
  diag_.kinetic_energy_J = finite && std::isfinite(ke)
                               ? 0.5 * cfg_.density_kg_m3 * grid_.cell_volume() * ke
                               : std::numeric_limits<Real>::quiet_NaN();
  diag_.max_divergence_1_s = divmax / grid_.h();
  diag_.cfl = dt * dim * vmax / grid_.h();
}

template <int dim> StepStatus FlowSolver<dim>::step(Real dt) {
  if (!(dt > 0) || !std::isfinite(dt))
    return StepStatus::kInvalidStep;
  // Shu-Osher SSP-RK3: stage times t + c dt, combination u = a0 u0 + (1 - a0) w, and the
  // stages' weights in the step's momentum change (the Butcher b)
  static constexpr Real c[3] = {0, 1, 0.5};
  static constexpr Real a0[3] = {0, 0.75, 1.0 / 3.0};
  static constexpr Real bw[3] = {1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0};
  const bool any_moving = std::find(moving_.begin(), moving_.end(), true) != moving_.end();
  const Real speed_before = diag_.max_speed_m_s;
  // u0 keeps the step's initial state: swap the buffers (no copy); stage 0 reads u0 and writes
  // all of u's interior
  std::swap(u_, u0_);
  for (auto &L : stage_loads_)
    L = BodyLoads<dim>{};
  for (std::size_t b = 0; b < bodies_.size(); ++b)
    if (sampling_[b])
      bodies_[b]->begin_loads();
  for (int k = 0; k < 3; ++k) {
    const Real tk = time_ + c[k] * dt;
    if (any_moving) {
      build_masks(tk, false);
    }
    auto &uk = k == 0 ? u0_ : u_;
    if (k > 0) // u0's ghosts are those of the previous step's end
      for (auto &f : u_)
        grid_.fill_ghosts(f.data());
    advect_diffuse<dim>(grid_, uk, w_, dt, cfg_.viscosity_m2_s, cfg_.threads);
    if (!p_last_.empty()) // incremental_pressure (the one test project_combine uses too)
      apply_last_pressure(dt);
    penalize(dt, tk, bw[k]);
    project_combine(dt, bw[k], a0[k]);
  }
  time_ += dt;
  ++diag_.steps;
  // moving bodies: the mask at the step's end time, for the inside fluid, the pressure part
  // and the saved mask (the last stage built it at t + dt / 2)
  if (any_moving)
    build_masks(time_, false);
  if (cfg_.vorticity_sponge && cfg_.sponge_width_m > 0)
    damp_vorticity(dt, time_);
  for (auto &f : u_)
    grid_.fill_ghosts(f.data());
  grid_.fill_ghosts(p_mean_.data());
  measure(dt);
  // pressure part int p grad(chi) dV over the faces next to the mask's cells
  const Real dv = grid_.cell_volume(), inv_h = 1 / grid_.h();
  for (std::size_t b = 0; b < bodies_.size(); ++b)
    stage_loads_[b].pressure_force.setZero();
  for (const Idx cidx : centres_) {
    // the body whose mask dominates at this cell: the nearest one
    std::size_t owner = 0;
    if (bodies_.size() > 1) {
      const VecD<dim> x = grid_.centre(cell_index(grid_, cidx));
      Real best = 1e300;
      for (std::size_t b = 0; b < bodies_.size(); ++b) {
        const Real d = bodies_[b]->signed_distance(x);
        if (d < best) {
          best = d;
          owner = b;
        }
      }
    }
    for (int a = 0; a < dim; ++a) {
      const Idx sa = grid_.stride(a);
      // the cell's upper face always, its lower face when the cell below is outside the mask
      for (const Idx f : {cidx, cidx - sa}) {
        if (f != cidx && chi_c_[static_cast<std::size_t>(f)] > 0)
          continue;
        const Real pf = 0.5 * (p_mean_[static_cast<std::size_t>(f)] +
                               p_mean_[static_cast<std::size_t>(f + sa)]);
        const Real dchi =
            (chi_c_[static_cast<std::size_t>(f + sa)] - chi_c_[static_cast<std::size_t>(f)]) *
            inv_h;
        // p is the kinematic pressure p / rho [m^2/s^2]
        stage_loads_[owner].pressure_force[a] += cfg_.density_kg_m3 * pf * dchi * dv;
      }
    }
  }
  // The fluid inside the mask belongs to the body: the force on the body is the reaction to
  // the penalization plus the rate of change of that fluid's momentum, rho int chi u dV with the
  // fluid's own velocity (u_s where the mask is solid, plus what the projection leaves inside).
  // A step much shorter than the one before still books part of the previous projection's
  // leftover in the mask under its own dt, so its force sample jumps (by about 3x at a tenth of
  // the step): run_flow never shortens steps (docs/CFD.md "Forces").
  {
    const Real rho_dv = cfg_.density_kg_m3 * grid_.cell_volume();
    for (std::size_t b = 0; b < bodies_.size(); ++b)
      carry_[b] = BodyLoads<dim>{};
    for (int a = 0; a < dim; ++a) {
      const Real *ua = u_[static_cast<std::size_t>(a)].data();
      for (const auto &e : pen_[static_cast<std::size_t>(a)]) {
        const Real m = rho_dv * e.chi * ua[e.index];
        auto &C = carry_[static_cast<std::size_t>(e.body)];
        VecD<dim> mv = VecD<dim>::Zero();
        mv[a] = m;
        C.force += mv;
        C.moment += cross3<dim>(grid_.face(cell_index(grid_, e.index), a) -
                                    bodies_[static_cast<std::size_t>(e.body)]->reference_point(),
                                mv);
        C.power_W += 0.5 * rho_dv * e.chi * e.us * e.us; // the solid's motion: 0 at rest
        if (sampling_[static_cast<std::size_t>(e.body)])
          bodies_[static_cast<std::size_t>(e.body)]->add_inside_momentum(
              grid_.face(cell_index(grid_, e.index), a), mv);
      }
    }
    if (!carry_started_) {
      carry_prev_ = carry_;
      carry_started_ = true;
    }
  }
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    loads_[b] = stage_loads_[b];
    loads_[b].force += (carry_[b].force - carry_prev_[b].force) / dt;
    loads_[b].moment += (carry_[b].moment - carry_prev_[b].moment) / dt;
    loads_[b].power_W -= (carry_[b].power_W - carry_prev_[b].power_W) / dt;
    loads_[b].viscous_force = loads_[b].force - loads_[b].pressure_force;
    carry_prev_[b] = carry_[b];
    if (sampling_[b])
      bodies_[b]->end_loads(dt);
  }
  if (!std::isfinite(diag_.kinetic_energy_J))
    return StepStatus::kNonFinite;
  // blown up: the fastest signal crossed more than 5 cells per dimension in the step (and
  // more than 4 times the requested CFL), or the peak speed grew tenfold within one step
  // beyond every speed the flow was set up with
  Real scale = std::max({speed_before, cfg_.reference_speed_m_s, body_speed_});
  if (cfg_.far_field)
    scale = std::max(scale, cfg_.far_field(time_).norm());
  if (diag_.cfl > std::max<Real>(5 * dim, 4 * cfg_.cfl * dim) ||
      (scale > 0 && diag_.max_speed_m_s > 10 * scale))
    return StepStatus::kDiverged;
  return StepStatus::kOk;
}

template <int dim> void FlowSolver<dim>::add_uniform_velocity(const VecD<dim> &du) {
  for (int a = 0; a < dim; ++a)
    for (Real &x : u_[static_cast<std::size_t>(a)])
      x += du[a];
  // the fluid inside the masks moves with the rest: its momentum at the last step's end
  // changes too, or the next step would book the shift as a force on the bodies
  for (int a = 0; a < dim; ++a)
    for (const auto &e : pen_[static_cast<std::size_t>(a)])
      move_inside_momentum(e, a, du[a]);
}

template <int dim>
void FlowSolver<dim>::move_inside_momentum(const PenaltyFace &e, int a, Real du) {
  const std::size_t b = static_cast<std::size_t>(e.body);
  VecD<dim> mv = VecD<dim>::Zero();
  mv[a] = cfg_.density_kg_m3 * grid_.cell_volume() * e.chi * du;
  const VecD<dim> x = grid_.face(cell_index(grid_, e.index), a);
  carry_prev_[b].force += mv;
  carry_prev_[b].moment += cross3<dim>(x - bodies_[b]->reference_point(), mv);
  if (sampling_[b])
    bodies_[b]->shift_inside_momentum(x, mv);
}

template <int dim> void FlowSolver<dim>::save(Checkpoint &cp) const {
  cp.u = u_;
  cp.chi = chi_;
  cp.p_mean = p_mean_;
  cp.p_last = p_last_;
  cp.chi_c = chi_c_;
  cp.pen = pen_;
  cp.centres = centres_;
  cp.loads = loads_;
  cp.carry = carry_;
  cp.carry_prev = carry_prev_;
  cp.carry_started = carry_started_;
  cp.time = time_;
  cp.body_speed = body_speed_;
  cp.diag = diag_;
  cp.cv_momentum = cv_momentum_;
  cp.cv_shift = cv_shift_;
  cp.cv_psi = cv_psi_;
  cp.cv_time = cv_time_;
}

template <int dim> void FlowSolver<dim>::restore(const Checkpoint &cp) {
  // before anything is changed: a refused checkpoint leaves the solver as it was
  if (cp.p_last.size() != p_last_.size())
    throw std::invalid_argument("FlowSolver::restore: a checkpoint of the other projection "
                                "(incremental_pressure differs)");
  if (cp.cv_psi.size() != cv_psi_.size())
    throw std::invalid_argument("FlowSolver::restore: a checkpoint of the other sponge "
                                "(vorticity_sponge differs)");
  u_ = cp.u;
  chi_ = cp.chi;
  p_mean_ = cp.p_mean;
  p_last_ = cp.p_last;
  chi_c_ = cp.chi_c;
  pen_ = cp.pen;
  centres_ = cp.centres;
  loads_ = cp.loads;
  carry_ = cp.carry;
  carry_prev_ = cp.carry_prev;
  carry_started_ = cp.carry_started;
  time_ = cp.time;
  body_speed_ = cp.body_speed;
  diag_ = cp.diag;
  cv_momentum_ = cp.cv_momentum;
  cv_shift_ = cp.cv_shift;
  cv_psi_ = cp.cv_psi;
  cv_time_ = cp.cv_time;
}

template <int dim> void FlowSolver<dim>::vorticity(std::vector<Real> &out) const {
  if constexpr (dim == 2) {
    const int n0 = grid_.n(0), n1 = grid_.n(1);
    out.resize(static_cast<std::size_t>(n0) * static_cast<std::size_t>(n1));
    const Real *u = u_[0].data(), *v = u_[1].data();
    const Idx s1 = grid_.stride(1);
    const Real inv_h = 1 / grid_.h();
    for (int j = 0; j < n1; ++j)
      for (int i = 0; i < n0; ++i) {
        const Idx p = grid_.index({i, j});
        out[static_cast<std::size_t>(j) * static_cast<std::size_t>(n0) +
            static_cast<std::size_t>(i)] = ((v[p + 1] - v[p]) - (u[p + s1] - u[p])) * inv_h;
      }
  } else {
    out.clear();
  }
}

template <int dim> void FlowSolver<dim>::centred_velocity(int a, std::vector<Real> &out) const {
  out.resize(static_cast<std::size_t>(grid_.cells()));
  const Real *ua = u_[static_cast<std::size_t>(a)].data();
  const Idx sa = grid_.stride(a), n0 = grid_.n(0);
  for (Idx r = 0; r < grid_.rows(); ++r) {
    const Idx p0 = grid_.row_start(r);
    for (Idx i = 0; i < n0; ++i)
      out[static_cast<std::size_t>(r * n0 + i)] = 0.5 * (ua[p0 + i] + ua[p0 + i - sa]);
  }
}

template <int dim> void FlowSolver<dim>::centred_mask(std::vector<Real> &out) const {
  out.resize(static_cast<std::size_t>(grid_.cells()));
  const Idx n0 = grid_.n(0);
  for (Idx r = 0; r < grid_.rows(); ++r) {
    const Idx p0 = grid_.row_start(r);
    for (Idx i = 0; i < n0; ++i)
      out[static_cast<std::size_t>(r * n0 + i)] = chi_c_[static_cast<std::size_t>(p0 + i)];
  }
}

template <int dim>
VecD<dim> FlowSolver<dim>::control_volume_force(const VecD<dim> &lo_x, const VecD<dim> &hi_x) {
  // the box of cells [lo, hi) (indices of cells), its faces planes at lo and hi
  IndexD<dim> lo{}, hi{};
  for (int d = 0; d < dim; ++d) {
    const auto k = static_cast<std::size_t>(d);
    lo[k] = std::clamp(static_cast<int>(std::lround((lo_x[d] - grid_.origin()[d]) / grid_.h())), 1,
                       grid_.n(d) - 2);
    hi[k] = std::clamp(static_cast<int>(std::lround((hi_x[d] - grid_.origin()[d]) / grid_.h())),
                       lo[k] + 1, grid_.n(d) - 1);
  }
  const Real rho = cfg_.density_kg_m3, mu = rho * cfg_.viscosity_m2_s;
  const Real h = grid_.h(), dv = grid_.cell_volume(), ds = dv / h;
  // iterate over index tuples with per-dimension inclusive ranges
  // momentum in the box: faces of component a from the lower plane (face index lo - 1) to the
  // upper one (hi - 1), trapezoidal weights 1/2 on the two planes
  VecD<dim> momentum = VecD<dim>::Zero();
  VecD<dim> volume = VecD<dim>::Zero(); // the same weights' sum per component [m^3/m in 2D]
  // with the vorticity sponge: the momentum its removed vorticity's velocity (curl psi, psi
  // summed since the last call) put on the same faces with the same weights [N s/m in 2D]
  VecD<dim> swept = VecD<dim>::Zero();
  const Idx n0 = grid_.n(0), n1 = grid_.n(1);
  // the sponge's velocity change at face (i, j) of component a [m/s] (2D)
  const auto sponge_du = [&](int a, Idx i, Idx j) {
    return -streamfunction_velocity(cv_psi_.data(), n0, n1, 1 / h, a, i, j);
  };
  for (int a = 0; a < dim; ++a) {
    IndexD<dim> a_lo = lo, a_hi = hi;
    for (int d = 0; d < dim; ++d)
      a_hi[static_cast<std::size_t>(d)] -= 1;
    a_lo[static_cast<std::size_t>(a)] = lo[static_cast<std::size_t>(a)] - 1;
    const Field &ua = u_[static_cast<std::size_t>(a)];
    for_each_index<dim>(a_lo, a_hi, [&](const IndexD<dim> &i) {
      const int ia = i[static_cast<std::size_t>(a)];
      const Real wgt =
          (ia == a_lo[static_cast<std::size_t>(a)] || ia == a_hi[static_cast<std::size_t>(a)])
              ? 0.5
              : 1.0;
      momentum[a] += wgt * rho * ua[static_cast<std::size_t>(grid_.index(i))] * dv;
      volume[a] += wgt * dv;
      if constexpr (dim == 2)
        if (!cv_psi_.empty())
          swept[a] += wgt * rho * sponge_du(a, i[0], i[1]) * dv;
    });
  }
  // fluxes through the planes normal to b at lo_b (n = -1) and hi_b (n = +1)
  VecD<dim> flux = VecD<dim>::Zero();
  for (int b = 0; b < dim; ++b) {
    const Idx sb = grid_.stride(b);
    const Field &ub = u_[static_cast<std::size_t>(b)];
    for (const int side : {-1, 1}) {
      const int fb =
          (side > 0 ? hi[static_cast<std::size_t>(b)] : lo[static_cast<std::size_t>(b)]) - 1;
      for (int a = 0; a < dim; ++a) {
        const Field &ua = u_[static_cast<std::size_t>(a)];
        const Idx sa = grid_.stride(a);
        IndexD<dim> r_lo = lo, r_hi = hi;
        for (int d = 0; d < dim; ++d)
          r_hi[static_cast<std::size_t>(d)] -= 1;
        r_lo[static_cast<std::size_t>(b)] = r_hi[static_cast<std::size_t>(b)] = fb;
        if (a != b)
          r_lo[static_cast<std::size_t>(a)] = lo[static_cast<std::size_t>(a)] - 1;
        for_each_index<dim>(r_lo, r_hi, [&](const IndexD<dim> &i) {
          const auto q = static_cast<std::size_t>(grid_.index(i));
          const auto Q = static_cast<Idx>(q);
          Real f;
          Real wgt = 1;
          if (a == b) {
            const Real un = ub[q];
            const Real pf = 0.5 * (p_mean_[q] + p_mean_[static_cast<std::size_t>(Q + sb)]);
            const Real dudn =
                (ub[static_cast<std::size_t>(Q + sb)] - ub[static_cast<std::size_t>(Q - sb)]) /
                (2 * h);
            f = rho * (un * un + pf) - 2 * mu * dudn; // pf: kinematic pressure
          } else {
            const int ia = i[static_cast<std::size_t>(a)];
            if (ia == r_lo[static_cast<std::size_t>(a)] || ia == r_hi[static_cast<std::size_t>(a)])
              wgt = 0.5;
            const Real uae = 0.5 * (ua[q] + ua[static_cast<std::size_t>(Q + sb)]);
            const Real ube = 0.5 * (ub[q] + ub[static_cast<std::size_t>(Q + sa)]);
            const Real tau = mu * ((ua[static_cast<std::size_t>(Q + sb)] - ua[q]) / h +
                                   (ub[static_cast<std::size_t>(Q + sa)] - ub[q]) / h);
            f = rho * uae * ube - tau;
          }
          flux[a] += side * wgt * f * ds;
        });
      }
    }
  }
  VecD<dim> force = -flux;
  // the fluid inside moving bodies is part of the box but not of the flow around them
  // the bodies the box encloses (by their reference points)
  const auto encloses = [&](std::size_t b) {
    const VecD<dim> ref = bodies_[b]->reference_point();
    bool in = true;
    for (int d = 0; d < dim; ++d)
      in = in && ref[d] > lo_x[d] && ref[d] < hi_x[d];
    return in;
  };
  VecD<dim> inside = VecD<dim>::Zero(), inside_volume = VecD<dim>::Zero();
  for (std::size_t b = 0; b < bodies_.size(); ++b) { // the fluid inside the masks in the box
    if (!encloses(b))
      continue;
    inside += carry_[b].force;
    for (int a = 0; a < dim; ++a)
      for (const auto &e : pen_[static_cast<std::size_t>(a)])
        if (static_cast<std::size_t>(e.body) == b)
          inside_volume[a] += e.chi * dv;
  }
  // the vorticity sponge moved the box's fluid without any flux through its surface: its
  // shifts of the mean flow (a uniform body force of the periodic box) and the velocity of
  // the vorticity it took out (curl psi, with psi summed since the last call), on the box's
  // faces with the momentum's weights, less the part inside the masks
  VecD<dim> shifted = swept;
  for (int a = 0; a < dim; ++a)
    shifted[a] += rho * cv_shift_[a] * (volume[a] - inside_volume[a]);
  if constexpr (dim == 2) {
    if (!cv_psi_.empty()) {
      for (int a = 0; a < dim; ++a)
        for (const auto &e : pen_[static_cast<std::size_t>(a)]) {
          if (!encloses(static_cast<std::size_t>(e.body)))
            continue;
          const IndexD<dim> c = cell_index(grid_, e.index);
          shifted[a] -= rho * e.chi * sponge_du(a, c[0], c[1]) * dv;
        }
      std::fill(cv_psi_.begin(), cv_psi_.end(), 0.0);
    }
  }
  if (cv_time_ >= 0 && time_ > cv_time_)
    force -= ((momentum - inside) - cv_momentum_ - shifted) / (time_ - cv_time_);
  cv_momentum_ = momentum - inside;
  cv_time_ = time_;
  cv_shift_.setZero();
  return force;
}

template <int dim>
std::size_t FlowSolver<dim>::estimate_bytes(const IndexD<dim> &cells, int threads,
                                            bool incremental_pressure, bool vorticity_sponge) {
  std::size_t padded = 1, interior = 1;
  for (int d = 0; d < dim; ++d) {
    padded *= static_cast<std::size_t>(cells[static_cast<std::size_t>(d)] + 2);
    interior *= static_cast<std::size_t>(cells[static_cast<std::size_t>(d)]);
  }
  // u, u0, w, chi per component; p_mean, chi_c; the last pressure (incremental); the vorticity
  // sponge's summed streamfunction; the Poisson solver's buffers and scratch
  const std::size_t fields = 4 * dim + 2;
  return fields * padded * sizeof(Real) + (incremental_pressure ? interior * sizeof(Real) : 0) +
         (vorticity_sponge ? interior * sizeof(Real) : 0) +
         PoissonFft<dim>::estimate_bytes(cells, threads);
}

template class FlowSolver<2>;
template class FlowSolver<3>;

} // namespace wb::cfd
