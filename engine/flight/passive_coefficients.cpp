#include "flight/passive_coefficients.hpp"

#include "core/rotation.hpp"

namespace wb {

Real regression_slope(const std::vector<Real> &x, const std::vector<Real> &y) {
  const std::size_t n = x.size();
  const Real N = static_cast<Real>(n);
  Real mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += x[i] / N;
    my += y[i] / N;
  }
  Real sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  return sxx > 0 ? sxy / sxx : 0;
}

PassiveCoefficients measure_passive_coefficients(CycleAverager &avg, const ControlValues &c,
                                                 const std::vector<Real> &J,
                                                 const std::vector<Real> &qs,
                                                 const std::vector<Real> &psis) {
  PassiveCoefficients out;
  const FlightSetup &s = avg.setup();
  const Real chi = c[static_cast<int>(Control::kBodyAngle)];
  const Real Phi = 2 * c[static_cast<int>(Control::kStrokeAmplitude)];
  const Real n = s.frequency_hz;
  out.reference_velocity_m_s = 2 * Phi * n * s.wing.length_m;
  const Mat3 R_GB = rot_y(-chi);
  const Eigen::DiagonalMatrix<Real, 3> flip(1, -1, -1);
  auto point = [&](Real param, const AveragedLoads &L) {
    out.finite = out.finite && L.finite;
    return PassiveSweepPoint{param, L.force_G_N.x(), L.force_G_N.z(), L.M};
  };
  std::vector<Real> x, fx, my;
  for (Real j : J) {
    // flight velocity V = J 2 Phi n R along G x (forward), relative to still air
    const Vec3 vb = flip * (R_GB.transpose() * Vec3(j * out.reference_velocity_m_s, 0, 0));
    BodyRates r;
    r.u = vb.x();
    r.w = vb.z();
    out.advance.push_back(point(j, avg.evaluate(c, r)));
    x.push_back(j * out.reference_velocity_m_s);
    fx.push_back(out.advance.back().horizontal_force_N);
    my.push_back(out.advance.back().pitch_moment_Nm);
  }
  out.X_xdot_N_s_per_m = -regression_slope(x, fx);
  out.K_xdot_theta_N_s = regression_slope(x, my); // backward velocity pitches the nose down
  x.clear();
  my.clear();
  for (Real q : qs) {
    BodyRates r;
    r.q = deg(q) * n; // deg per stroke -> rad/s
    out.pitch_rate.push_back(point(q, avg.evaluate(c, r)));
    x.push_back(r.q);
    my.push_back(out.pitch_rate.back().pitch_moment_Nm);
  }
  out.M_thetadot_N_m_s_per_rad = -regression_slope(x, my);
  x.clear();
  fx.clear();
  my.clear();
  for (Real p : psis) {
    const AngleProgramPtr eta = std::make_shared<PsiAddProgram>(s.angles.eta, n, deg(p), 1.0 / 16);
    out.psi_add.push_back(point(p, avg.evaluate(c, BodyRates{}, eta)));
    x.push_back(deg(p));
    fx.push_back(out.psi_add.back().horizontal_force_N);
    my.push_back(out.psi_add.back().pitch_moment_Nm);
  }
  if (psis.size() >= 2) {
    out.pitch_moment_per_psi_add_Nm_per_rad = regression_slope(x, my);
    out.horizontal_force_per_psi_add_N_per_rad = regression_slope(x, fx);
  }
  return out;
}

} // namespace wb
