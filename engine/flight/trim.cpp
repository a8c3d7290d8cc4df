#include "flight/trim.hpp"

#include "core/text.hpp"
#include "flight/least_squares.hpp"

#include <cmath>

namespace wb {

Eigen::Vector3d trim_residuals(CycleAverager &avg, const ControlValues &c, AveragedLoads *out) {
  const FlightSetup &s = avg.setup();
  const AveragedLoads L =
      avg.evaluate(c, avg.reference_rates(c[static_cast<int>(Control::kBodyAngle)]));
  if (out)
    *out = L;
  const Real W = s.weight_N(), R = s.wing.length_m;
  // the pitch moment of the air and of the wings' weight (their mean centre of mass is not
  // the body's)
  return {L.force_G_N.x() / W, (L.force_G_N.z() - W) / W, (L.M + L.M_gravity) / (W * R)};
}

TrimResult trim(CycleAverager &avg, const TrimOptions &opt) {
  TrimResult res;
  const long long ev0 = avg.element_evaluations();
  res.variables = opt.variables;
  if (res.variables.empty()) {
    const ControlValues &b = avg.base_controls();
    const Real amp = b[static_cast<int>(Control::kStrokeAmplitude)];
    res.variables = {{Control::kStrokeAmplitude, 0.1 * amp, std::min(kPi / 2 * 0.999, 2 * amp)},
                     {Control::kStrokePlane, -kPi / 2, kPi / 2},
                     {Control::kStrokeOffset, -kPi / 3, kPi / 3}};
  }
  const int n = static_cast<int>(res.variables.size());
  ControlValues base = avg.base_controls();
  res.initial = base;
  LmProblem pb;
  pb.n_params = n;
  pb.n_residuals = 3;
  pb.lower.resize(n);
  pb.upper.resize(n);
  pb.fd_step = Eigen::VectorXd::Constant(n, deg(0.05));
  Eigen::VectorXd p0(n);
  for (int i = 0; i < n; ++i) {
    const TrimVariable &v = res.variables[i];
    pb.lower(i) = v.lower_rad;
    pb.upper(i) = v.upper_rad;
    p0(i) = std::clamp(base[static_cast<int>(v.control)], v.lower_rad, v.upper_rad);
  }
  auto controls_of = [&](const Eigen::VectorXd &p) {
    ControlValues c = base;
    for (int i = 0; i < n; ++i)
      c[static_cast<int>(res.variables[i].control)] = p(i);
    return c;
  };
  int averages = 0;
  pb.residuals = [&](const Eigen::VectorXd &p, Eigen::VectorXd &r) {
    AveragedLoads L;
    r = trim_residuals(avg, controls_of(p), &L);
    ++averages;
    return L.finite && r.allFinite();
  };
  LmOptions lo;
  lo.max_iterations = opt.max_iterations;
  lo.absolute_cost_tolerance = 0.5 * opt.tolerance * opt.tolerance / 100;
  lo.compute_covariance = false;
  lo.central_differences = true;
  const LmResult lm = solve_least_squares(pb, p0, lo);
  res.controls = controls_of(lm.params);
  res.residuals = trim_residuals(avg, res.controls, &res.loads);
  ++averages;
  res.iterations = lm.iterations;
  res.evaluations = averages;
  res.at_bound.resize(n);
  std::string bound;
  for (int i = 0; i < n; ++i) {
    const Real span = pb.upper(i) - pb.lower(i);
    res.at_bound[i] = std::abs(lm.params(i) - pb.lower(i)) < 1e-6 * span ||
                      std::abs(lm.params(i) - pb.upper(i)) < 1e-6 * span;
    if (res.at_bound[i])
      bound += (bound.empty() ? "" : ", ") + to_string(res.variables[i].control) + " at " +
               number_text(lm.params(i) * kRadToDeg) + " deg";
  }
  res.trimmed = res.residuals.cwiseAbs().maxCoeff() <= opt.tolerance;
  if (!res.trimmed) {
    static const char *names[3] = {"horizontal force / weight",
                                   "(vertical force - weight) / weight",
                                   "pitch moment / (weight x wing length)"};
    Eigen::Index worst = 0;
    res.residuals.cwiseAbs().maxCoeff(&worst);
    res.reason = "no trim within the allowed ranges: " + std::string(names[worst]) + " stays " +
                 number_text(res.residuals(worst)) + " (tolerance " + number_text(opt.tolerance) +
                 ") after " + std::to_string(res.iterations) + " iterations";
    if (!bound.empty())
      res.reason += "; at a bound: " + bound;
    if (!lm.reason.empty())
      res.reason += " (" + lm.reason + ")";
  }
  res.element_evaluations = avg.element_evaluations() - ev0;
  return res;
}

} // namespace wb
