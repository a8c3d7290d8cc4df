#include "flight/pitch_control.hpp"

#include "core/error.hpp"
#include "flight/dde.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numeric>

namespace wb {

// ---- scales and conversions ----------------------------------------------------------------

PitchScales mean_moth_scales_seed003(Real frequency_hz) {
  PitchScales s;
  s.chord_m = 19.5e-3; // seed 003 Table 1 mean
  s.wing_length_m = 51.3e-3;
  s.frequency_hz = frequency_hz;
  s.stroke_amplitude_rad = 90 * kDegToRad; // horizontal stroke amplitude (Table 1)
  s.r2_hat = 0.51;
  s.fluid_density_kg_m3 = 1.2; // air
  return s;
}

Real gain_unit(GainKind kind, const PitchScales &s) {
  switch (kind) {
  case GainKind::kForcePerVelocity:
    return s.force_N() / s.velocity_m_s();
  case GainKind::kTorquePerAngularVelocity:
    return s.torque_N_m() / s.frequency_hz;
  case GainKind::kTorquePerAngle:
    return s.torque_N_m();
  case GainKind::kTorquePerVelocity:
    return s.torque_N_m() / s.velocity_m_s();
  }
  return kPitchNaN;
}

Real gain_to_plus(Real gain_si, GainKind kind, const PitchScales &s) {
  return gain_si / gain_unit(kind, s);
}
Real gain_from_plus(Real gain_plus, GainKind kind, const PitchScales &s) {
  return gain_plus * gain_unit(kind, s);
}

Real translation_pitch_damping_N_m_s(Real K_xdot_theta_N_s, Real l1_m) {
  return K_xdot_theta_N_s * l1_m; // seed 003 eq. 19, dimensional
}
Real translation_pitch_damping_plus(Real K_xdot_theta_plus, Real l1_over_R, Real Phi_rad,
                                    Real r2_hat) {
  return K_xdot_theta_plus * l1_over_R / (2 * Phi_rad * r2_hat); // seed 003 eq. 19
}

// ---- model ---------------------------------------------------------------------------------

PitchModel PitchModel::open_loop() const {
  PitchModel m = *this;
  m.K_xdot_a_N_s_m = 0;
  m.K_thetadot_a_N_m_s = 0;
  m.K_theta_N_m = 0;
  return m;
}

PitchModel mean_moth_seed003() {
  PitchModel m;
  m.m_b_kg = 1.42e-3;     // seed 003 Table 1 mean
  m.Iyy_kg_m2 = 266.7e-9; // 266.7 g mm^2
  m.theta_h_rad = 35 * kDegToRad;
  m.n_hz = 29;
  m.X_xdot_N_s_m = 5.3e-3;                               // 5.3 mN ms/mm, Fig. 10Bii
  m.K_xdot_theta_N_s = 69.0e-6;                          // 69.0 mN ms, Fig. 10Bi
  m.M_thetadot_N_m_s = 983e-9;                           // 983 mm mN ms/rad, eq. 19
  m.K_xdot_a_N_s_m = 7.2e-3 - m.X_xdot_N_s_m;            // total 7.2 mN ms/mm
  m.K_thetadot_a_N_m_s = 7490.4e-9 - m.M_thetadot_N_m_s; // total 7490.4 mm mN ms/rad
  m.K_theta_N_m = 113.4e-6;                              // 113.4 mm mN/rad
  return m;
}

namespace {

std::string check_model(const PitchModel &m) {
  const auto positive = [](Real v) { return std::isfinite(v) && v > 0; };
  if (!positive(m.m_b_kg))
    return "/pitch_model/m_b_kg: body mass must be positive [kg]";
  if (!positive(m.Iyy_kg_m2))
    return "/pitch_model/Iyy_kg_m2: pitch inertia must be positive [kg m^2]";
  if (!positive(m.n_hz))
    return "/pitch_model/n_hz: wingbeat frequency must be positive [Hz]";
  const Real rest[] = {
      m.g_m_s2,           m.theta_h_rad,    m.X_xdot_N_s_m,       m.K_xdot_theta_N_s,
      m.M_thetadot_N_m_s, m.K_xdot_a_N_s_m, m.K_thetadot_a_N_m_s, m.K_theta_N_m};
  for (Real v : rest)
    if (!std::isfinite(v))
      return "/pitch_model: a coefficient is not finite";
  return {};
}

} // namespace

void validate(const PitchModel &m) {
  const std::string bad = check_model(m);
  if (bad.empty())
    return;
  const auto colon = bad.find(':');
  throw SimError(ErrorKind::kInvalidInput, bad.substr(0, colon), bad.substr(colon + 2));
}

// ---- linear analysis -----------------------------------------------------------------------

Eigen::Matrix4d system_matrix(const PitchModel &m) {
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero(); // seed 003 eq. 20
  a(0, 1) = 1;
  a(1, 1) = -m.K_xdot() / m.m_b_kg;
  a(1, 2) = m.g_m_s2;
  a(2, 3) = 1;
  a(3, 1) = -m.K_xdot_theta_N_s / m.Iyy_kg_m2;
  a(3, 2) = -m.K_theta_N_m / m.Iyy_kg_m2;
  a(3, 3) = -m.K_thetadot() / m.Iyy_kg_m2;
  return a;
}

const char *pitch_mode_kind_name(PitchModeKind k) {
  switch (k) {
  case PitchModeKind::kNeutral:
    return "neutral";
  case PitchModeKind::kSubsidence:
    return "subsidence";
  case PitchModeKind::kDivergence:
    return "divergence";
  case PitchModeKind::kStableOscillation:
    return "stable oscillation";
  case PitchModeKind::kUnstableOscillation:
    return "unstable oscillation";
  }
  return "?";
}

namespace {

Eigen::Vector4cd normalised_to(const Eigen::Vector4cd &v, int k) { return v / v[k]; }

int largest_component(const Eigen::Vector4cd &v) {
  int k = 0;
  for (int i = 1; i < 4; ++i)
    if (std::abs(v[i]) > std::abs(v[k]))
      k = i;
  return k;
}

} // namespace

PitchEigen analyse_pitch_modes(const PitchModel &m, const PitchScales &s) {
  validate(m);
  const Eigen::Matrix4d a = system_matrix(m);
  // eigen-analysis and classification: flight/modes (least stable first, a pair listed once)
  const Real tol = 1e-10 * std::max(Real(1), a.norm());
  const std::vector<Mode> modes = analyse_modes(a, m.n_hz, tol);
  PitchEigen out;
  const Eigen::Vector4d plus_scale(1 / s.chord_m, 1 / s.velocity_m_s(), 1, 1 / m.n_hz);
  int c = 0;
  for (const Mode &mode : modes) {
    PitchMode md;
    md.kind = mode.kind;
    md.eigenvalue_1_s = mode.eigenvalue;
    md.eigenvalue_plus = mode.eigenvalue_per_cycle;
    md.conjugate_pair = mode.conjugate_pair;
    md.eigenvector = mode.eigenvector; // largest component 1
    const Eigen::Vector4cd w = plus_scale.cast<std::complex<Real>>().cwiseProduct(md.eigenvector);
    const int kl = largest_component(w);
    md.eigenvector_plus = normalised_to(w, std::abs(w[2]) > 1e-9 * std::abs(w[kl]) ? 2 : kl);
    const Real re = mode.eigenvalue.real();
    if (md.kind != PitchModeKind::kNeutral && re < 0) {
      md.time_to_half_s = mode.time_to_half_or_double_s;
      md.time_to_half_wingbeats = mode.time_to_half_or_double_cycles;
    } else if (md.kind != PitchModeKind::kNeutral && re > 0) {
      md.time_to_double_s = mode.time_to_half_or_double_s;
      md.time_to_double_wingbeats = mode.time_to_half_or_double_cycles;
    }
    if (md.conjugate_pair) {
      md.period_s = mode.period_s;
      md.period_wingbeats = mode.period_cycles;
    }
    // the full spectrum: a pair as lambda then its conjugate
    out.eigenvalues_1_s[static_cast<std::size_t>(c)] = md.eigenvalue_1_s;
    out.eigenvectors.col(c++) = md.eigenvector;
    if (md.conjugate_pair && c < 4) {
      out.eigenvalues_1_s[static_cast<std::size_t>(c)] = std::conj(md.eigenvalue_1_s);
      out.eigenvectors.col(c++) = md.eigenvector.conjugate();
    }
    out.modes.push_back(md);
  }
  out.max_real_1_s = max_real_part_1_s(m);
  out.stable = out.max_real_1_s < 0;
  return out;
}

Real max_real_part_1_s(const PitchModel &m) {
  const Eigen::Matrix3d b = system_matrix(m).bottomRightCorner<3, 3>();
  Eigen::EigenSolver<Eigen::Matrix3d> es(b, false);
  return es.eigenvalues().real().maxCoeff();
}

namespace {

PitchModel with_pd_plus(const PitchModel &m, const PitchScales &s, Real K_theta_plus,
                        Real K_thetadot_plus) {
  PitchModel q = m;
  q.K_theta_N_m = gain_from_plus(K_theta_plus, GainKind::kTorquePerAngle, s);
  q.K_thetadot_a_N_m_s =
      gain_from_plus(K_thetadot_plus, GainKind::kTorquePerAngularVelocity, s) - m.M_thetadot_N_m_s;
  return q;
}

} // namespace

StabilityMap stability_map(const PitchModel &m, const PitchScales &s,
                           std::span<const Real> K_theta_plus,
                           std::span<const Real> K_thetadot_plus) {
  validate(m);
  StabilityMap map;
  map.K_theta_plus.assign(K_theta_plus.begin(), K_theta_plus.end());
  map.K_thetadot_plus.assign(K_thetadot_plus.begin(), K_thetadot_plus.end());
  map.max_real_1_s.resize(map.K_theta_plus.size() * map.K_thetadot_plus.size());
  map.max_real_plus.resize(map.max_real_1_s.size());
  std::size_t k = 0;
  for (Real kt : map.K_theta_plus)
    for (Real kd : map.K_thetadot_plus) {
      map.max_real_1_s[k] = max_real_part_1_s(with_pd_plus(m, s, kt, kd));
      map.max_real_plus[k] = map.max_real_1_s[k] / m.n_hz;
      ++k;
    }
  return map;
}

Real min_stabilising_K_thetadot_plus(const PitchModel &m, const PitchScales &s, Real max_plus) {
  validate(m);
  const auto growth = [&](Real kd) { return max_real_part_1_s(with_pd_plus(m, s, 0, kd)); };
  if (growth(max_plus) >= 0)
    return kPitchNaN;
  if (growth(0) < 0)
    return 0;
  Real lo = 0, hi = max_plus;
  while (hi - lo > 1e-10) {
    const Real mid = 0.5 * (lo + hi);
    (growth(mid) < 0 ? hi : lo) = mid;
  }
  return hi;
}

Real most_stable_K_theta_plus(const PitchModel &m, const PitchScales &s, Real max_plus) {
  validate(m);
  const Real kd = gain_to_plus(m.K_thetadot(), GainKind::kTorquePerAngularVelocity, s);
  const auto growth = [&](Real kt) { return max_real_part_1_s(with_pd_plus(m, s, kt, kd)); };
  const int n = 1000;
  Real best = 0, best_g = growth(0);
  for (int i = 1; i <= n; ++i) {
    const Real kt = max_plus * i / n;
    const Real g = growth(kt);
    if (g < best_g) {
      best_g = g;
      best = kt;
    }
  }
  // golden section on the bracketing cells
  const Real d = max_plus / n;
  Real a = std::max(Real(0), best - d), b = std::min(max_plus, best + d);
  const Real r = 0.5 * (std::sqrt(5.0) - 1);
  Real c = b - r * (b - a), e = a + r * (b - a);
  Real gc = growth(c), ge = growth(e);
  for (int it = 0; it < 80 && b - a > 1e-10; ++it) {
    if (gc < ge) {
      b = e;
      e = c;
      ge = gc;
      c = b - r * (b - a);
      gc = growth(c);
    } else {
      a = c;
      c = e;
      gc = ge;
      e = a + r * (b - a);
      ge = growth(e);
    }
  }
  return 0.5 * (a + b);
}

// ---- delayed response ----------------------------------------------------------------------

namespace {

// coefficients of eqs. 21-22 per unit mass and inertia
struct DelayedRhs {
  Real a;    // K_xdot / m_b [1/s]
  Real g;    // [m/s^2]
  Real th_h; // [rad]
  Real ka;   // K_thetadot^a / I_yy [1/s]
  Real mp;   // M_thetadot / I_yy [1/s]
  Real kt;   // K_theta / I_yy [1/s^2]
  Real kx;   // K_xdot^theta / I_yy [1/(m s)]
  bool delay_gravity;

  explicit DelayedRhs(const PitchModel &m, bool delay_g)
      : a(m.K_xdot() / m.m_b_kg), g(m.g_m_s2), th_h(m.theta_h_rad),
        ka(m.K_thetadot_a_N_m_s / m.Iyy_kg_m2), mp(m.M_thetadot_N_m_s / m.Iyy_kg_m2),
        kt(m.K_theta_N_m / m.Iyy_kg_m2), kx(m.K_xdot_theta_N_s / m.Iyy_kg_m2),
        delay_gravity(delay_g) {}

  // y = [x, x', theta_b, theta_b']; lag.col(0) = y(t - tau_theta), lag.col(1) = y(t - tau_thetadot)
  void operator()(Real, const Eigen::VectorXd &y, const Eigen::MatrixXd &lag,
                  Eigen::VectorXd &dy) const {
    const Real th_lag = lag(2, 0);
    const Real th_g = delay_gravity ? th_lag : y[2];
    dy[0] = y[1];
    dy[1] = -a * y[1] + g * std::sin(th_g - th_h); // eq. 21
    dy[2] = y[3];
    dy[3] = -ka * lag(3, 1) - mp * y[3] - kt * (th_lag - th_h) - kx * y[1]; // eq. 22
  }
};

struct CoreRun {
  DdeStatus status = DdeStatus::kOk;
  bool unstable = false;
  Real t_unstable_s = kPitchNaN;
  Real rms_rad = kPitchNaN;
  Real t_end_s = 0;
};

// integrates from the absolute state y0 (constant history) for n_steps; stops when |theta_b|
// exceeds stop_rad; eq. 23 by the trapezoidal rule on the nodes
CoreRun run_core(DdeRk4 &dde, const PitchModel &m, Real tau_theta_s, Real tau_thetadot_s,
                 const Eigen::VectorXd &y0, int n_steps, Real stop_rad, bool delay_gravity) {
  CoreRun out;
  const DelayedRhs rhs(m, delay_gravity);
  const Real delays[2] = {tau_theta_s, tau_thetadot_s};
  out.status = dde.start(rhs, 0, y0, delays);
  if (out.status != DdeStatus::kOk)
    return out;
  const Real h = dde.h();
  Real e0 = y0[2] - m.theta_h_rad, sum = 0;
  for (int k = 0; k < n_steps; ++k) {
    out.status = dde.step();
    if (out.status != DdeStatus::kOk)
      return out;
    const Real th = dde.y(k + 1)[2];
    const Real e1 = th - m.theta_h_rad;
    sum += 0.5 * h * (e0 * e0 + e1 * e1);
    e0 = e1;
    if (std::abs(th) > stop_rad) {
      const Real th_prev = std::abs(dde.y(k)[2]);
      const Real frac = (stop_rad - th_prev) / (std::abs(th) - th_prev);
      out.unstable = true;
      out.t_unstable_s = h * (k + std::clamp(frac, Real(0), Real(1)));
      break;
    }
  }
  out.t_end_s = dde.t();
  out.rms_rad = out.t_end_s > 0 ? std::sqrt(sum / out.t_end_s) : std::abs(e0);
  return out;
}

// steps per wingbeat raised so that every positive delay is at least h
int steps_for_delays(int steps_per_wingbeat, Real min_positive_delay_wingbeats) {
  int spw = std::max(steps_per_wingbeat, 1);
  if (min_positive_delay_wingbeats > 0 && std::isfinite(min_positive_delay_wingbeats))
    spw = std::max(spw, static_cast<int>(std::ceil(1 / min_positive_delay_wingbeats - 1e-9)));
  return spw;
}

Real min_positive(std::initializer_list<Real> v) {
  Real out = std::numeric_limits<Real>::infinity();
  for (Real x : v)
    if (x > 0)
      out = std::min(out, x);
  return out;
}

std::string check_delays(Real tau_theta_wb, Real tau_thetadot_wb) {
  if (!std::isfinite(tau_theta_wb) || tau_theta_wb < 0)
    return "/tau_theta_wingbeats: must be finite and >= 0";
  if (!std::isfinite(tau_thetadot_wb) || tau_thetadot_wb < 0)
    return "/tau_thetadot_wingbeats: must be finite and >= 0";
  return {};
}

int steps_for_duration(Real duration_wb, int spw) {
  return static_cast<int>(std::ceil(duration_wb * spw - 1e-9));
}

} // namespace

DelayedResponse simulate_delayed(const PitchModel &m, Real tau_theta_wb, Real tau_thetadot_wb,
                                 const PitchDisturbance &d, const DelayedSimOptions &o) {
  DelayedResponse out;
  std::string bad = check_model(m);
  if (bad.empty())
    bad = check_delays(tau_theta_wb, tau_thetadot_wb);
  if (bad.empty() && !(o.duration_wingbeats > 0 && std::isfinite(o.duration_wingbeats)))
    bad = "/duration_wingbeats: must be positive";
  if (!bad.empty()) {
    out.reason = bad;
    return out;
  }
  const int spw =
      steps_for_delays(o.steps_per_wingbeat, min_positive({tau_theta_wb, tau_thetadot_wb}));
  const Real h = 1 / (m.n_hz * spw);
  const int n_steps = steps_for_duration(o.duration_wingbeats, spw);
  DdeRk4 dde(4, 2, h, n_steps);
  Eigen::VectorXd y0(4);
  y0 << d.x_m, d.xdot_m_s, m.theta_h_rad + d.dtheta_rad, d.thetadot_rad_s;
  const CoreRun r = run_core(dde, m, tau_theta_wb / m.n_hz, tau_thetadot_wb / m.n_hz, y0, n_steps,
                             o.unstable_pitch_rad, o.delay_gravity);
  out.end_time_s = dde.t();
  out.final_state = dde.y(dde.steps());
  if (o.record) {
    const int n = dde.steps() + 1;
    for (auto *v : {&out.t_s, &out.x_m, &out.xdot_m_s, &out.theta_rad, &out.thetadot_rad_s})
      v->resize(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) {
      const auto u = static_cast<std::size_t>(j);
      out.t_s[u] = h * j;
      out.x_m[u] = dde.y(j)[0];
      out.xdot_m_s[u] = dde.y(j)[1];
      out.theta_rad[u] = dde.y(j)[2];
      out.thetadot_rad_s[u] = dde.y(j)[3];
    }
  }
  if (r.status != DdeStatus::kOk) {
    out.reason = dde.reason();
    return out;
  }
  out.ok = true;
  out.rms_pitch_rad = r.rms_rad;
  out.unstable = r.unstable;
  out.unstable_time_s = r.t_unstable_s;
  out.unstable_time_wingbeats = r.t_unstable_s * m.n_hz;
  return out;
}

DelayMap delay_map(const PitchModel &m, const DelayMapOptions &o) {
  DelayMap map;
  std::string bad = check_model(m);
  if (bad.empty() && (o.n_tau_theta < 1 || o.n_tau_thetadot < 1))
    bad = "/n_tau: the grid needs at least one point per axis";
  if (bad.empty())
    bad = check_delays(o.tau_theta_max_wingbeats, o.tau_thetadot_max_wingbeats);
  if (bad.empty() && !(o.sim.duration_wingbeats > 0 && std::isfinite(o.sim.duration_wingbeats)))
    bad = "/duration_wingbeats: must be positive";
  if (!bad.empty()) {
    map.reason = bad;
    return map;
  }
  const auto axis = [](int n, Real max) {
    std::vector<Real> v(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
      v[static_cast<std::size_t>(i)] = n == 1 ? 0 : max * i / (n - 1);
    return v;
  };
  map.tau_theta_wingbeats = axis(o.n_tau_theta, o.tau_theta_max_wingbeats);
  map.tau_thetadot_wingbeats = axis(o.n_tau_thetadot, o.tau_thetadot_max_wingbeats);
  Real min_pos = std::numeric_limits<Real>::infinity();
  for (const auto *v : {&map.tau_theta_wingbeats, &map.tau_thetadot_wingbeats})
    for (Real x : *v)
      if (x > 0)
        min_pos = std::min(min_pos, x);
  const int spw = steps_for_delays(o.sim.steps_per_wingbeat, min_pos);
  map.steps_per_wingbeat = spw;
  const Real h = 1 / (m.n_hz * spw);
  const int n_steps = steps_for_duration(o.sim.duration_wingbeats, spw);
  DdeRk4 dde(4, 2, h, n_steps); // one history buffer for every cell
  Eigen::VectorXd y0(4);
  y0 << o.disturbance.x_m, o.disturbance.xdot_m_s, m.theta_h_rad + o.disturbance.dtheta_rad,
      o.disturbance.thetadot_rad_s;
  const std::size_t cells = map.tau_theta_wingbeats.size() * map.tau_thetadot_wingbeats.size();
  map.rms_rad.assign(cells, kPitchNaN);
  map.unstable.assign(cells, 0);
  std::size_t k = 0;
  for (Real tt : map.tau_theta_wingbeats)
    for (Real td : map.tau_thetadot_wingbeats) {
      const CoreRun r = run_core(dde, m, tt / m.n_hz, td / m.n_hz, y0, n_steps,
                                 o.sim.unstable_pitch_rad, o.sim.delay_gravity);
      if (r.status != DdeStatus::kOk) {
        map.reason = "cell (" + std::to_string(tt) + ", " + std::to_string(td) +
                     " wingbeats): " + dde.reason();
        return map;
      }
      map.rms_rad[k] = r.rms_rad;
      map.unstable[k] = r.unstable ? 1 : 0;
      ++k;
    }
  map.ok = true;
  return map;
}

DelayTolerance delay_tolerance(const DelayMap &map) {
  DelayTolerance t;
  if (!map.ok || map.rows() == 0 || map.cols() == 0 || map.is_unstable(0, 0))
    return t;
  int i = 0;
  while (i + 1 < map.rows() && !map.is_unstable(i + 1, 0))
    ++i;
  t.tau_theta_wingbeats = map.tau_theta_wingbeats[static_cast<std::size_t>(i)];
  int j = 0;
  while (j + 1 < map.cols() && !map.is_unstable(0, j + 1))
    ++j;
  t.tau_thetadot_wingbeats = map.tau_thetadot_wingbeats[static_cast<std::size_t>(j)];
  return t;
}

Real critical_delay_wingbeats(const PitchModel &m, bool theta_axis, Real other_wb, Real lo, Real hi,
                              const PitchDisturbance &d, const DelayedSimOptions &o, Real tol) {
  DelayedSimOptions so = o;
  so.record = false;
  // -1 invalid, 0 stable, 1 unstable
  const auto unstable = [&](Real tau) {
    const DelayedResponse r = theta_axis ? simulate_delayed(m, tau, other_wb, d, so)
                                         : simulate_delayed(m, other_wb, tau, d, so);
    return r.ok ? (r.unstable ? 1 : 0) : -1;
  };
  if (unstable(lo) != 0 || unstable(hi) != 1)
    return kPitchNaN;
  while (hi - lo > tol) {
    const Real mid = 0.5 * (lo + hi);
    const int u = unstable(mid);
    if (u < 0)
      return kPitchNaN;
    (u == 1 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

std::array<DelayGainSet, 3> seed003_delay_gain_sets() {
  return {DelayGainSet{0, 0, 2.5, 1.7, false, 0.9}, DelayGainSet{1, 0.25, 4.3, 2.2, true, 1.0},
          DelayGainSet{2, 0.5, 4.9, 3.7, true, 1.6}};
}

PitchModel delay_study_model(const DelayGainSet &g, const PitchScales &s) {
  PitchModel m = mean_moth_seed003();
  m.M_thetadot_N_m_s = 1329e-9; // M_thetadot+ = 0.3 of the delay study (1329 mm mN ms/rad)
  m.K_xdot_a_N_s_m = gain_from_plus(g.K_xdot_plus, GainKind::kForcePerVelocity, s) - m.X_xdot_N_s_m;
  const Real kd = gain_from_plus(g.K_thetadot_plus, GainKind::kTorquePerAngularVelocity, s);
  m.K_thetadot_a_N_m_s = g.K_thetadot_plus_is_active ? kd : kd - m.M_thetadot_N_m_s;
  m.K_theta_N_m = gain_from_plus(g.K_theta_plus, GainKind::kTorquePerAngle, s);
  return m;
}

// ---- trajectory CSV ------------------------------------------------------------------------

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> f;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    f.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos
                                                                        : comma - start)));
    if (comma == std::string_view::npos)
      break;
    start = comma + 1;
  }
  return f;
}

} // namespace

TrajectoryParse parse_trajectory_csv(std::string_view text) {
  TrajectoryParse out;
  const char *const names[3] = {"t_s", "x_m", "theta_rad"};
  const auto fail = [&](int line, int column, std::string msg) {
    out.ok = false;
    out.line = line;
    out.column = column;
    out.error = "line " + std::to_string(line) +
                (column > 0 ? ", column " + std::to_string(column) : "") + ": " + msg;
    return out;
  };
  bool header = false;
  int line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::string_view raw =
        text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++line_no;
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#')
      continue;
    const std::vector<std::string_view> f = split_fields(line);
    if (!header) {
      if (f.size() != 3 || f[0] != names[0] || f[1] != names[1] || f[2] != names[2])
        return fail(line_no, 0, "the header must be `t_s,x_m,theta_rad`");
      header = true;
      continue;
    }
    if (f.size() != 3)
      return fail(line_no, f.size() < 3 ? static_cast<int>(f.size()) + 1 : 4,
                  "expected 3 fields, found " + std::to_string(f.size()));
    Real v[3];
    for (int c = 0; c < 3; ++c) {
      const std::string_view s = f[static_cast<std::size_t>(c)];
      const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v[c]);
      if (s.empty() || ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v[c]))
        return fail(line_no, c + 1,
                    std::string(names[c]) + ": '" + std::string(s) + "' is not a finite number");
    }
    if (!out.data.t_s.empty() && !(v[0] > out.data.t_s.back()))
      return fail(line_no, 1, "t_s must increase strictly");
    out.data.t_s.push_back(v[0]);
    out.data.x_m.push_back(v[1]);
    out.data.theta_rad.push_back(v[2]);
  }
  if (!header)
    return fail(line_no, 0, "no header line `t_s,x_m,theta_rad`");
  out.ok = true;
  return out;
}

// ---- sampled simulation and the fit --------------------------------------------------------

namespace {

// simulates at fixed step h from t[0] and samples the Hermite interpolant at the sample times;
// allocates once (the DDE history sized for the sample span)
class SampleSimulator {
public:
  SampleSimulator(Real n_hz, int spw, std::span<const Real> t)
      : t_(t.begin(), t.end()), h_(1 / (n_hz * spw)),
        steps_(t.empty() ? 0 : static_cast<int>(std::ceil((t.back() - t.front()) / h_ - 1e-9))),
        dde_(4, 2, h_, steps_), y0_(4), out_(4) {}

  int steps() const { return steps_; }
  Real h() const { return h_; }

  bool run(const PitchModel &m, Real tau_theta_wb, Real tau_thetadot_wb, const Eigen::Vector4d &y0,
           std::vector<Real> &x, std::vector<Real> &th, std::string *reason) {
    const DelayedRhs rhs(m, true);
    const Real delays[2] = {tau_theta_wb / m.n_hz, tau_thetadot_wb / m.n_hz};
    y0_ = y0;
    DdeStatus st = dde_.start(rhs, t_.front(), y0_, delays);
    for (int k = 0; k < steps_ && st == DdeStatus::kOk; ++k)
      st = dde_.step();
    if (st != DdeStatus::kOk) {
      if (reason)
        *reason = dde_.reason();
      return false;
    }
    x.resize(t_.size());
    th.resize(t_.size());
    for (std::size_t i = 0; i < t_.size(); ++i) {
      dde_.value_at(t_[i], out_);
      x[i] = out_[0];
      th[i] = out_[2];
    }
    return true;
  }

private:
  std::vector<Real> t_;
  Real h_;
  int steps_;
  DdeRk4 dde_;
  Eigen::VectorXd y0_, out_;
};

std::string check_trajectory(const PitchTrajectory &d) {
  if (d.t_s.size() != d.x_m.size() || d.t_s.size() != d.theta_rad.size())
    return "/trajectory: t_s, x_m and theta_rad differ in length";
  if (d.t_s.size() < 3)
    return "/trajectory: at least 3 samples are needed";
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (!std::isfinite(d.t_s[i]) || !std::isfinite(d.x_m[i]) || !std::isfinite(d.theta_rad[i]))
      return "/trajectory/" + std::to_string(i) + ": not finite";
    if (i > 0 && !(d.t_s[i] > d.t_s[i - 1]))
      return "/trajectory/" + std::to_string(i) + "/t_s: must increase strictly";
  }
  return {};
}

// the slope at t[0] of the least-squares quadratic through the first k samples
Real initial_rate(const std::vector<Real> &t, const std::vector<Real> &v) {
  const int k = static_cast<int>(std::min<std::size_t>(5, t.size()));
  Eigen::MatrixXd a(k, 3);
  Eigen::VectorXd b(k);
  for (int i = 0; i < k; ++i) {
    const Real dt = t[static_cast<std::size_t>(i)] - t[0];
    a(i, 0) = 1;
    a(i, 1) = dt;
    a(i, 2) = dt * dt;
    b[i] = v[static_cast<std::size_t>(i)];
  }
  return a.colPivHouseholderQr().solve(b)[1];
}

Real range_of(const std::vector<Real> &v) {
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  const Real r = *hi - *lo;
  return r > 0 ? r : 1;
}

} // namespace

bool simulate_samples(const PitchModel &m, Real tau_theta_wb, Real tau_thetadot_wb,
                      const Eigen::Vector4d &y0, std::span<const Real> t_s, int steps_per_wingbeat,
                      std::vector<Real> &x_m, std::vector<Real> &theta_rad, std::string *reason) {
  std::string bad = check_model(m);
  if (bad.empty())
    bad = check_delays(tau_theta_wb, tau_thetadot_wb);
  if (bad.empty() && t_s.empty())
    bad = "/t_s: no sample times";
  for (std::size_t i = 1; bad.empty() && i < t_s.size(); ++i)
    if (!(t_s[i] > t_s[i - 1]))
      bad = "/t_s: must increase strictly";
  if (!bad.empty()) {
    if (reason)
      *reason = bad;
    return false;
  }
  const int spw =
      steps_for_delays(steps_per_wingbeat, min_positive({tau_theta_wb, tau_thetadot_wb}));
  SampleSimulator sim(m.n_hz, spw, t_s);
  return sim.run(m, tau_theta_wb, tau_thetadot_wb, y0, x_m, theta_rad, reason);
}

GainFit fit_pitch_gains(const PitchModel &start, const PitchTrajectory &data,
                        const GainFitOptions &o) {
  GainFit out;
  out.model = start;
  std::string bad = check_model(start);
  if (bad.empty())
    bad = check_trajectory(data);
  if (bad.empty())
    bad = check_delays(o.tau_theta_wingbeats, o.tau_thetadot_wingbeats);
  if (bad.empty() && (!(o.sigma_x_m >= 0) || !(o.sigma_theta_rad >= 0) ||
                      !std::isfinite(o.sigma_x_m) || !std::isfinite(o.sigma_theta_rad)))
    bad = "/sigma: the noise levels must be finite and >= 0 (0: scale by the range)";
  if (!bad.empty()) {
    out.reason = bad;
    return out;
  }
  // first guesses and the scale of each gain (the fit runs on gain / scale)
  const PitchModel mm = mean_moth_seed003();
  const auto guess = [](Real v, Real fallback) { return v > 0 ? v : fallback; };
  const Eigen::Vector3d g0(guess(start.K_xdot(), mm.K_xdot()),
                           guess(start.K_thetadot_a_N_m_s, mm.K_thetadot_a_N_m_s),
                           guess(start.K_theta_N_m, mm.K_theta_N_m));
  const Eigen::Vector3d gscale = g0;

  Eigen::Vector4d y_guess = o.initial_state;
  if (!o.use_initial_state) {
    y_guess << data.x_m[0], initial_rate(data.t_s, data.x_m), data.theta_rad[0],
        initial_rate(data.t_s, data.theta_rad);
  }
  const Real duration = data.t_s.back() - data.t_s.front();
  const Real range_x = range_of(data.x_m), range_th = range_of(data.theta_rad);
  const Real rx = o.sigma_x_m > 0 ? o.sigma_x_m : range_x;
  const Real rth = o.sigma_theta_rad > 0 ? o.sigma_theta_rad : range_th;
  const Eigen::Vector4d yscale(range_x, range_x / duration, range_th, range_th / duration);
  const bool nuisance = o.fit_initial_state && !o.use_initial_state;

  const int spw = steps_for_delays(o.steps_per_wingbeat,
                                   min_positive({o.tau_theta_wingbeats, o.tau_thetadot_wingbeats}));
  SampleSimulator sim(start.n_hz, spw, data.t_s);
  const std::size_t n = data.size();
  std::vector<Real> xs(n), ths(n);

  const auto unpack = [&](const Eigen::VectorXd &q, PitchModel &m, Eigen::Vector4d &y0) {
    m = start;
    m.K_xdot_a_N_s_m = q[0] * gscale[0] - m.X_xdot_N_s_m;
    m.K_thetadot_a_N_m_s = q[1] * gscale[1];
    m.K_theta_N_m = q[2] * gscale[2];
    y0 = y_guess;
    if (nuisance)
      for (int i = 0; i < 4; ++i)
        y0[i] += q[3 + i] * yscale[i];
  };

  LmProblem pr;
  pr.n_params = nuisance ? 7 : 3;
  pr.n_residuals = static_cast<int>(2 * n);
  pr.residuals = [&](const Eigen::VectorXd &q, Eigen::VectorXd &r) {
    PitchModel m;
    Eigen::Vector4d y0;
    unpack(q, m, y0);
    if (!sim.run(m, o.tau_theta_wingbeats, o.tau_thetadot_wingbeats, y0, xs, ths, nullptr))
      return false;
    for (std::size_t i = 0; i < n; ++i) {
      r[static_cast<Eigen::Index>(i)] = (xs[i] - data.x_m[i]) / rx;
      r[static_cast<Eigen::Index>(n + i)] = (ths[i] - data.theta_rad[i]) / rth;
    }
    return true;
  };
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(pr.n_params);
  q0.head(3).setOnes();
  out.lm = solve_least_squares(pr, q0, o.lm);
  const Eigen::VectorXd &q = out.lm.params;
  unpack(q, out.model, out.initial_state);
  out.gains = q.head(3).cwiseProduct(gscale);
  if (out.lm.ci95_half_width.size() >= 3)
    out.ci95_half_width = out.lm.ci95_half_width.head(3).cwiseProduct(gscale);
  if (out.lm.residuals.size() == pr.n_residuals) {
    const auto nn = static_cast<Eigen::Index>(n);
    out.rms_x_m = rx * std::sqrt(out.lm.residuals.head(nn).squaredNorm() / static_cast<Real>(n));
    out.rms_theta_rad =
        rth * std::sqrt(out.lm.residuals.tail(nn).squaredNorm() / static_cast<Real>(n));
  }
  out.ok = out.lm.converged;
  out.reason = out.lm.reason;
  return out;
}

} // namespace wb
