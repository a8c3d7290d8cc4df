#include "structure/spanwise_bending.hpp"

#include "core/text.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <string>

namespace wb {
namespace {

std::string num(Real v) { return number_text(v); }

} // namespace

SpanwiseStiffness SpanwiseStiffness::logistic(Real ei_root_Nm2, Real slope_per_mm,
                                              Real midpoint_mm) {
  SpanwiseStiffness s;
  s.kind_ = Kind::kLogistic;
  s.ei_root_Nm2_ = ei_root_Nm2;
  s.slope_per_mm_ = slope_per_mm;
  s.midpoint_mm_ = midpoint_mm;
  return s;
}

SpanwiseStiffness SpanwiseStiffness::table(std::vector<Real> r_m, std::vector<Real> ei_Nm2) {
  SpanwiseStiffness s;
  s.kind_ = Kind::kTable;
  s.r_m_ = std::move(r_m);
  s.log_ei_.resize(ei_Nm2.size());
  for (std::size_t i = 0; i < ei_Nm2.size(); ++i) // a non-positive EI becomes NaN: problems()
    s.log_ei_[i] = ei_Nm2[i] > 0 ? std::log(ei_Nm2[i]) : std::nan("");
  return s;
}

SpanwiseStiffness SpanwiseStiffness::function(std::function<Real(Real)> ei_Nm2_of_r_m) {
  SpanwiseStiffness s;
  s.kind_ = Kind::kFunction;
  s.fn_ = std::move(ei_Nm2_of_r_m);
  return s;
}

Real SpanwiseStiffness::ei_Nm2(Real r_m) const {
  switch (kind_) {
  case Kind::kLogistic: {
    const Real a = slope_per_mm_ * (r_m * 1e3 - midpoint_mm_);
    return a > 700 ? ei_root_Nm2_ * std::exp(-a) : ei_root_Nm2_ / (1 + std::exp(a));
  }
  case Kind::kTable: {
    if (r_m_.empty())
      return std::nan("");
    if (r_m <= r_m_.front())
      return std::exp(log_ei_.front());
    if (r_m >= r_m_.back())
      return std::exp(log_ei_.back());
    const auto it = std::upper_bound(r_m_.begin(), r_m_.end(), r_m);
    const std::size_t i = static_cast<std::size_t>(it - r_m_.begin()) - 1;
    const Real u = (r_m - r_m_[i]) / (r_m_[i + 1] - r_m_[i]);
    return std::exp((1 - u) * log_ei_[i] + u * log_ei_[i + 1]);
  }
  case Kind::kFunction:
    return fn_ ? fn_(r_m) : std::nan("");
  }
  return std::nan("");
}

std::vector<Problem> SpanwiseStiffness::problems(Real length_m) const {
  std::vector<Problem> ps;
  switch (kind_) {
  case Kind::kLogistic:
    if (!(std::isfinite(ei_root_Nm2_) && ei_root_Nm2_ > 0))
      ps.push_back({"/stiffness/ei_root_Nm2",
                    "the root flexural stiffness must be positive and finite, got " +
                        num(ei_root_Nm2_) + " N m^2"});
    if (!std::isfinite(slope_per_mm_))
      ps.push_back({"/stiffness/slope_per_mm", "the logistic slope must be finite"});
    if (!std::isfinite(midpoint_mm_))
      ps.push_back({"/stiffness/midpoint_mm", "the logistic midpoint must be finite"});
    break;
  case Kind::kTable:
    if (r_m_.empty())
      ps.push_back({"/stiffness/r_m", "the stiffness table is empty"});
    if (r_m_.size() != log_ei_.size())
      ps.push_back({"/stiffness/ei_Nm2", "the stiffness table has " + std::to_string(r_m_.size()) +
                                             " radii but " + std::to_string(log_ei_.size()) +
                                             " EI values"});
    for (std::size_t i = 0; i < r_m_.size(); ++i) {
      if (!std::isfinite(r_m_[i]))
        ps.push_back({"/stiffness/r_m/" + std::to_string(i), "radius is not finite"});
      if (i > 0 && !(r_m_[i] > r_m_[i - 1]))
        ps.push_back({"/stiffness/r_m/" + std::to_string(i),
                      "stiffness table radii must increase strictly (" + num(r_m_[i - 1]) +
                          " m then " + num(r_m_[i]) + " m)"});
    }
    for (std::size_t i = 0; i < log_ei_.size(); ++i)
      if (!std::isfinite(log_ei_[i]))
        ps.push_back({"/stiffness/ei_Nm2/" + std::to_string(i),
                      "flexural stiffness must be positive and finite [N m^2]"});
    break;
  case Kind::kFunction:
    if (!fn_) {
      ps.push_back({"/stiffness", "no stiffness function given"});
      break;
    }
    for (int i = 0; i <= 256; ++i) {
      const Real r = length_m * i / 256.0, v = fn_(r);
      if (!(std::isfinite(v) && v > 0)) {
        ps.push_back({"/stiffness", "the stiffness function gives EI = " + num(v) +
                                        " N m^2 at r = " + num(r) +
                                        " m; it must be positive and finite on [0, R]"});
        break;
      }
    }
    break;
  }
  return ps;
}

Real seed002_combined_ei_Nm2(Real r_m) {
  const Real x = r_m * 1e3;
  return (-49.5 + 71.1 * x - 7.28 * x * x) * 1e-9;
}

Real combined_ei_Nm2(const SpanwiseStiffness &ei, Real r_m, int intervals) {
  if (!(r_m > 0))
    return ei.ei_Nm2(0);
  const int n = std::max(2, intervals + (intervals & 1));
  const Real h = r_m / n;
  Real s = 0;
  for (int i = 0; i <= n; ++i) {
    const Real x = i * h, w = (i == 0 || i == n) ? 1 : (i & 1 ? 4 : 2);
    s += w * (r_m - x) * (r_m - x) / ei.ei_Nm2(x);
  }
  s *= h / 3;
  return r_m * r_m * r_m / (3 * s);
}

std::vector<Real> blade_thickness_from_mass_m(const Wing &wing, Real density_kg_m3) {
  std::vector<Real> h;
  h.reserve(wing.blades.size());
  for (const Blade &b : wing.blades)
    h.push_back(b.mass_kg / (density_kg_m3 * b.chord_m * b.dr_m));
  return h;
}

CantileverBlades make_cantilever(const Wing &wing, const SpanwiseStiffness &ei,
                                 std::span<const Real> thickness_m) {
  CantileverBlades b;
  b.length_m = wing.length_m;
  const std::size_t n = wing.blades.size();
  for (auto *v : {&b.r_m, &b.width_m, &b.chord_m, &b.ei_Nm2, &b.station_m})
    v->reserve(n);
  for (const Blade &bl : wing.blades) {
    b.r_m.push_back(bl.r_m);
    b.width_m.push_back(bl.dr_m);
    b.chord_m.push_back(bl.chord_m);
    b.ei_Nm2.push_back(ei.ei_Nm2(bl.r_m));
    b.station_m.push_back(bl.r_m - 0.5 * bl.dr_m);
  }
  if (thickness_m.empty())
    b.thickness_m = blade_thickness_from_mass_m(wing);
  else
    b.thickness_m.assign(thickness_m.begin(), thickness_m.end());
  return b;
}

std::vector<Problem> cantilever_problems(const CantileverBlades &b) {
  std::vector<Problem> ps;
  const std::size_t n = b.r_m.size();
  if (!(std::isfinite(b.length_m) && b.length_m > 0))
    ps.push_back({"/wing/length_m", "the wing length must be positive, got " + num(b.length_m)});
  if (n == 0) {
    ps.push_back({"/wing/blades", "the wing has no blades"});
    return ps;
  }
  if (b.width_m.size() != n || b.chord_m.size() != n || b.ei_Nm2.size() != n ||
      b.station_m.size() != n) {
    ps.push_back({"/wing/blades", "blade arrays differ in length"});
    return ps;
  }
  if (b.thickness_m.size() != n) {
    ps.push_back({"/thickness_m", "the thickness table has " +
                                      std::to_string(b.thickness_m.size()) + " entries for " +
                                      std::to_string(n) + " blades"});
    return ps;
  }
  const Real tol = 1e-6 * b.length_m;
  for (std::size_t j = 0; j < n; ++j) {
    const std::string at = "/wing/blades/" + std::to_string(j);
    const Real lo = b.r_m[j] - 0.5 * b.width_m[j], hi = b.r_m[j] + 0.5 * b.width_m[j];
    if (!(std::isfinite(b.width_m[j]) && b.width_m[j] > 0))
      ps.push_back({at + "/dr_m", "blade width must be positive, got " + num(b.width_m[j]) + " m"});
    if (!(std::isfinite(b.chord_m[j]) && b.chord_m[j] > 0))
      ps.push_back({at + "/chord_m", "blade chord must be positive, got " + num(b.chord_m[j])});
    if (!(std::isfinite(b.thickness_m[j]) && b.thickness_m[j] > 0))
      ps.push_back({"/thickness_m/" + std::to_string(j),
                    "blade thickness must be positive, got " + num(b.thickness_m[j]) + " m"});
    if (!(std::isfinite(b.ei_Nm2[j]) && b.ei_Nm2[j] > 0))
      ps.push_back({at, "flexural stiffness at r = " + num(b.r_m[j]) +
                            " m must be positive and finite, got " + num(b.ei_Nm2[j]) + " N m^2"});
    if (lo < -tol || hi > b.length_m + tol)
      ps.push_back({at + "/r_m", "blade [" + num(lo) + ", " + num(hi) +
                                     "] m lies outside the wing [0, " + num(b.length_m) + "] m"});
    if (j > 0) {
      const Real plo = b.r_m[j - 1] - 0.5 * b.width_m[j - 1];
      const Real phi = b.r_m[j - 1] + 0.5 * b.width_m[j - 1];
      if (!(b.r_m[j] > b.r_m[j - 1]))
        ps.push_back({at + "/r_m", "blade centres must increase from root to tip"});
      else if (lo < plo || hi < phi)
        ps.push_back({at + "/dr_m", "blade edges must not decrease from root to tip"});
    }
  }
  return ps;
}

Real bending_moment_Nm(std::span<const Real> r_m, std::span<const Real> width_m,
                       std::span<const Real> f_n_N, Real at_m) {
  assert(r_m.size() == width_m.size() && r_m.size() == f_n_N.size());
  Real m = 0;
  for (std::size_t j = 0; j < r_m.size(); ++j) {
    const Real lo = r_m[j] - 0.5 * width_m[j], hi = r_m[j] + 0.5 * width_m[j];
    if (lo >= at_m)
      m += f_n_N[j] * (r_m[j] - at_m); // wholly beyond: the resultant at the centre
    else if (hi > at_m)
      m += 0.5 * f_n_N[j] / width_m[j] * (hi - at_m) * (hi - at_m);
  }
  return m;
}

void bending_moments_Nm(std::span<const Real> r_m, std::span<const Real> width_m,
                        std::span<const Real> f_n_N, std::span<const Real> at_m,
                        std::span<Real> out_Nm) {
  assert(r_m.size() == width_m.size() && r_m.size() == f_n_N.size());
  assert(at_m.size() == out_Nm.size());
  // from the tip: blades wholly beyond the point act through their resultant, F (r_j - s);
  // blades that straddle it (a contiguous run, edges non-decreasing) through their part
  std::size_t p = r_m.size(); // blades p.. lie wholly beyond the current point
  Real V = 0, S = 0;          // sum F_j and sum F_j r_j over them
  for (std::size_t i = at_m.size(); i-- > 0;) {
    const Real s = at_m[i];
    assert(i + 1 == at_m.size() || s <= at_m[i + 1]);
    while (p > 0 && r_m[p - 1] - 0.5 * width_m[p - 1] >= s) {
      --p;
      V += f_n_N[p];
      S += f_n_N[p] * r_m[p];
    }
    Real m = S - s * V;
    for (std::size_t k = p; k-- > 0;) {
      const Real hi = r_m[k] + 0.5 * width_m[k];
      if (hi <= s)
        break;
      m += 0.5 * f_n_N[k] / width_m[k] * (hi - s) * (hi - s);
    }
    out_Nm[i] = m;
  }
}

Real end_load_deflection_m(Real force_N, Real length_m, Real ei_Nm2) {
  return force_N * length_m * length_m * length_m / (3 * ei_Nm2);
}

Real point_load_deflection_m(Real force_N, Real load_at_m, Real at_m, Real ei_Nm2) {
  const Real a = load_at_m, x = at_m;
  return x >= a ? force_N * a * a * (3 * x - a) / (6 * ei_Nm2)
                : force_N * x * x * (3 * a - x) / (6 * ei_Nm2);
}

Real blade_deflection_m(Real moment_Nm, Real width_m, Real ei_Nm2) {
  return end_load_deflection_m(moment_Nm / width_m, width_m, ei_Nm2);
}

Real tip_deflection_seed002_m(const CantileverBlades &b, std::span<const Real> station_moment_Nm) {
  assert(station_moment_Nm.size() == b.size());
  Real d = 0;
  for (std::size_t j = 0; j < b.size(); ++j) {
    const Real w = b.width_m[j], L = b.length_m - b.station_m[j];
    // blade j: a cantilever of length w, clamped at its station, end load M_j / w; A11 with
    // the load at w on a beam of length L (rigid beyond the blade)
    d += point_load_deflection_m(station_moment_Nm[j] / w, w, L, b.ei_Nm2[j]);
  }
  return d;
}

Real tip_deflection_angle_deg(Real tip_deflection_m, Real length_m) {
  return std::atan2(tip_deflection_m, length_m) * kRadToDeg;
}

Real elastic_potential_energy_J(Real ei_Nm2, Real deflection_m, Real width_m) {
  return 1.5 * ei_Nm2 * deflection_m * deflection_m / (width_m * width_m * width_m);
}

Real strain_energy_density_J_m3(Real moment_Nm, Real ei_Nm2, Real chord_m, Real thickness_m) {
  return 0.5 * moment_Nm * moment_Nm / (ei_Nm2 * chord_m * thickness_m);
}

Real elastic_efficiency(Real unloading_J, Real loading_J) {
  assert(loading_J > 0);
  return unloading_J / loading_J;
}

Real deformation_power_W(Real mean_epe_J, Real frequency_hz, Real efficiency) {
  return efficiency * mean_epe_J * frequency_hz;
}

Real elastic_loss_power_W(Real mean_epe_J, Real frequency_hz, Real efficiency) {
  return (1 - efficiency) * mean_epe_J * frequency_hz;
}

Real blade_power_W(std::span<const Real> force_N, std::span<const Real> speed_m_s) {
  assert(force_N.size() == speed_m_s.size());
  Real p = 0;
  for (std::size_t j = 0; j < force_N.size(); ++j)
    p += force_N[j] * speed_m_s[j];
  return p;
}

MomentAreaBeam::MomentAreaBeam(const CantileverBlades &b, const SpanwiseStiffness &ei,
                               int points_per_blade)
    : r_m_(b.r_m), width_m_(b.width_m) {
  const std::size_t n =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::max(1, points_per_blade)) * b.size());
  const Real L = b.length_m, h = L / static_cast<Real>(n);
  x_m_.resize(n + 1);
  inv_ei_.resize(n + 1);
  for (std::size_t i = 0; i <= n; ++i) {
    x_m_[i] = L * static_cast<Real>(i) / static_cast<Real>(n);
    inv_ei_[i] = 1 / ei.ei_Nm2(x_m_[i]);
  }
  m_.assign(n + 1, 0.0);
  theta_.assign(n + 1, 0.0);
  delta_.assign(n + 1, 0.0);
  for (const Real r : b.r_m) {
    const Real u = std::clamp(r / h, 0.0, static_cast<Real>(n));
    const std::size_t i = std::min(n - 1, static_cast<std::size_t>(u));
    centre_index_.push_back(i);
    centre_weight_.push_back(u - static_cast<Real>(i));
  }
}

MomentAreaBeam::Result MomentAreaBeam::solve(std::span<const Real> f_n_N,
                                             std::span<Real> blade_deflection_m) {
  assert(f_n_N.size() == r_m_.size());
  assert(blade_deflection_m.empty() || blade_deflection_m.size() == r_m_.size());
  bending_moments_Nm(r_m_, width_m_, f_n_N, x_m_, m_);
  const std::size_t n = x_m_.size() - 1;
  const Real h = x_m_[n] / static_cast<Real>(n);
  Real U = 0;
  theta_[0] = delta_[0] = 0;
  Real k0 = m_[0] * inv_ei_[0], e0 = m_[0] * k0;
  for (std::size_t i = 0; i < n; ++i) {
    const Real k1 = m_[i + 1] * inv_ei_[i + 1], e1 = m_[i + 1] * k1;
    theta_[i + 1] = theta_[i] + 0.5 * h * (k0 + k1);
    delta_[i + 1] = delta_[i] + 0.5 * h * (theta_[i] + theta_[i + 1]);
    U += 0.25 * h * (e0 + e1); // M^2 / (2 EI), trapezoid
    k0 = k1;
    e0 = e1;
  }
  for (std::size_t j = 0; j < blade_deflection_m.size(); ++j) {
    const std::size_t i = centre_index_[j];
    const Real w = centre_weight_[j];
    blade_deflection_m[j] = (1 - w) * delta_[i] + w * delta_[i + 1];
  }
  return {delta_[n], theta_[n], U};
}

SpanwiseBins::SpanwiseBins(int bins, std::size_t blades)
    : bins_(std::max(1, bins)), blades_(blades),
      sum_(static_cast<std::size_t>(bins_) * blades, 0.0),
      weight_(static_cast<std::size_t>(bins_), 0.0) {}

int SpanwiseBins::bin_of(Real tau, int bins) {
  const Real u = tau - std::floor(tau);
  const int b = static_cast<int>(std::floor(u * bins));
  return std::clamp(b, 0, bins - 1);
}

void SpanwiseBins::add(int bin, std::span<const Real> values, Real weight) {
  assert(bin >= 0 && bin < bins_ && values.size() == blades_);
  Real *row = sum_.data() + static_cast<std::size_t>(bin) * blades_;
  for (std::size_t j = 0; j < blades_; ++j)
    row[j] += weight * values[j];
  weight_[static_cast<std::size_t>(bin)] += weight;
}

std::vector<Real> SpanwiseBins::means() const {
  std::vector<Real> m(sum_.size(), 0.0);
  for (int b = 0; b < bins_; ++b) {
    const Real w = weight_[static_cast<std::size_t>(b)];
    if (!(w > 0))
      continue;
    for (std::size_t j = 0; j < blades_; ++j) {
      const std::size_t k = static_cast<std::size_t>(b) * blades_ + j;
      m[k] = sum_[k] / w;
    }
  }
  return m;
}

} // namespace wb
