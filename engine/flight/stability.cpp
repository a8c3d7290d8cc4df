#include "flight/stability.hpp"

#include "core/rotation.hpp"

#include <cmath>

namespace wb {

namespace {

const Eigen::DiagonalMatrix<Real, 3> kFlip(1, -1, -1);

// cycle-mean inertia of body and wings about the body's centre of mass, flight-dynamics
// body axes [kg m^2]
Mat3 mean_inertia(const CycleAverager &avg, const ControlValues &c) {
  const FlightSetup &s = avg.setup();
  const FlightMassProperties &mp = s.mass;
  BodyMotion body = s.body;
  body.velocity_m_s = Vec3::Zero();
  body.wind_m_s = Vec3::Zero();
  body.pitch_rate_rad_s = 0;
  const WingMotion m = avg.motion(c, body);
  BodyPose P; // body axes = G: the inertia comes out in B
  const int n = 64;
  Mat3 I = mp.body_inertia_kg_m2;
  WingState ws;
  for (int k = 0; k < n; ++k) {
    const Real t = static_cast<Real>(k) / (n * s.frequency_hz);
    for (Side side : {Side::kRight, Side::kLeft}) {
      m.state(t, side, P, ws);
      Mat3 E;
      E.col(0) = ws.e_c;
      E.col(1) = ws.e_s;
      E.col(2) = ws.e_n;
      const Vec3 r = ws.hinge_pos + E * mp.wing_com_local_m;
      const Mat3 Iw = E * mp.wing_inertia_com_local_kg_m2 * E.transpose();
      I += (Iw + mp.wing_mass_kg * (r.squaredNorm() * Mat3::Identity() - r * r.transpose())) / n;
    }
  }
  return kFlip * I * kFlip;
}

BodyRates with(const BodyRates &b, int which, Real delta) {
  BodyRates r = b;
  switch (which) {
  case 0:
    r.u += delta;
    break;
  case 1:
    r.w += delta;
    break;
  case 2:
    r.q += delta;
    break;
  case 3:
    r.v += delta;
    break;
  case 4:
    r.p += delta;
    break;
  default:
    r.r += delta;
    break;
  }
  return r;
}

} // namespace

ReferenceScales reference_scales(const CycleAverager &avg, const ControlValues &c) {
  const FlightSetup &s = avg.setup();
  ReferenceScales r;
  r.frequency_hz = s.frequency_hz;
  r.wing_length_m = s.wing.length_m;
  r.mean_chord_m = s.wing.mean_chord_m();
  r.air_density_kg_m3 = s.aero.air_density_kg_m3;
  const Real Phi = 2 * c[static_cast<int>(Control::kStrokeAmplitude)]; // peak to peak
  r.velocity_m_s = 2 * Phi * s.frequency_hz * s.wing.length_m * s.wing.radius_of_moment(2);
  return r;
}

Derivatives9 nondimensional_longitudinal(const Derivatives9 &d, const ReferenceScales &s) {
  const Real U = s.velocity_m_s, R = s.wing_length_m, c = s.mean_chord_m, rho = s.air_density_kg_m3,
             f = s.frequency_hz;
  const Real Fv = rho * U * R * c;         // force per velocity
  const Real Fq = rho * U * U * R * c / f; // force per angular velocity
  Derivatives9 o;
  o[0] = d[0] / Fv;
  o[1] = d[1] / Fv;
  o[2] = d[2] / Fq;
  o[3] = d[3] / Fv;
  o[4] = d[4] / Fv;
  o[5] = d[5] / Fq;
  o[6] = d[6] / (Fv * c);
  o[7] = d[7] / (Fv * c);
  o[8] = d[8] / (Fq * c);
  return o;
}

Derivatives9 nondimensional_lateral(const Derivatives9 &d, const ReferenceScales &s) {
  const Real U = s.velocity_m_s, R = s.wing_length_m, c = s.mean_chord_m, rho = s.air_density_kg_m3,
             f = s.frequency_hz;
  const Real Fv = rho * U * R * c, Fq = rho * U * U * R * c / f;
  Derivatives9 o;
  o[0] = d[0] / Fv; // Y_v
  o[1] = d[1] / Fq; // Y_p
  o[2] = d[2] / Fq; // Y_r
  o[3] = d[3] / (Fv * c);
  o[4] = d[4] / (Fq * c);
  o[5] = d[5] / (Fq * c);
  o[6] = d[6] / (Fv * c);
  o[7] = d[7] / (Fq * c);
  o[8] = d[8] / (Fq * c);
  return o;
}

void derivatives_at(CycleAverager &avg, const ControlValues &c, const BodyRates &ref, Real fraction,
                    bool lateral, Derivatives9 &lon, Derivatives9 &lat) {
  const ReferenceScales s = reference_scales(avg, c);
  const Real dv = fraction * s.velocity_m_s, dq = fraction * 2 * kPi * s.frequency_hz;
  const int n_states = lateral ? 6 : 3;
  for (int j = 0; j < n_states; ++j) {
    const Real h = (j == 0 || j == 1 || j == 3) ? dv : dq;
    const AveragedLoads p = avg.evaluate(c, with(ref, j, h));
    const AveragedLoads m = avg.evaluate(c, with(ref, j, -h));
    if (j < 3) {
      lon[0 + j] = (p.X - m.X) / (2 * h);
      lon[3 + j] = (p.Z - m.Z) / (2 * h);
      lon[6 + j] = (p.M - m.M) / (2 * h);
    } else {
      lat[0 + j - 3] = (p.Y - m.Y) / (2 * h);
      lat[3 + j - 3] = (p.L - m.L) / (2 * h);
      lat[6 + j - 3] = (p.N - m.N) / (2 * h);
    }
  }
}

Eigen::Matrix4d longitudinal_matrix(const Derivatives9 &d, Real m, Real I, const BodyRates &ref,
                                    Real th, Real g, const Vec3 &S) {
  const Real M_theta = g * (S.x() * std::sin(th) - S.z() * std::cos(th));
  Eigen::Matrix4d A;
  // seed 001 eq. 2.4 in flight-dynamics body axes
  A << d[0] / m, d[1] / m, d[2] / m - ref.w, -g * std::cos(th), //
      d[3] / m, d[4] / m, d[5] / m + ref.u, -g * std::sin(th),  //
      d[6] / I, d[7] / I, d[8] / I, M_theta / I,                //
      0, 0, 1, 0;
  return A;
}

Eigen::Matrix4d lateral_matrix(const Derivatives9 &d, Real m, const Mat3 &In, const BodyRates &ref,
                               Real th, Real g, const Vec3 &S) {
  // [I_xx -I_xz; -I_xz I_zz]^-1 applied to the L and N rows
  Eigen::Matrix2d J;
  J << In(0, 0), In(0, 2), In(2, 0), In(2, 2); // I(0,2) = -I_xz in tensor form
  const Eigen::Matrix2d Ji = J.inverse();
  Eigen::Matrix<Real, 2, 3> LN;
  LN << d[3], d[4], d[5], d[6], d[7], d[8];
  const Eigen::Matrix<Real, 2, 3> pr = Ji * LN;
  const Eigen::Vector2d phi =
      Ji * Eigen::Vector2d(-g * S.z() * std::cos(th), g * S.x() * std::cos(th));
  Eigen::Matrix4d A;
  A << d[0] / m, d[1] / m + ref.w, d[2] / m - ref.u, g * std::cos(th), //
      pr(0, 0), pr(0, 1), pr(0, 2), phi(0),                            //
      pr(1, 0), pr(1, 1), pr(1, 2), phi(1),                            //
      0, 1, std::tan(th), 0;
  return A;
}

StabilityResult analyse_stability(CycleAverager &avg, const ControlValues &c,
                                  const StabilityOptions &opt) {
  StabilityResult res;
  const long long ev0 = avg.element_evaluations();
  const FlightSetup &s = avg.setup();
  const Real theta0 = c[static_cast<int>(Control::kBodyAngle)];
  res.controls = c;
  res.reference = avg.reference_rates(theta0);
  res.mass_kg = s.mass.total_mass_kg();
  res.inertia_kg_m2 = mean_inertia(avg, c);
  res.scales = reference_scales(avg, c);
  const Real g = s.gravity_m_s2;

  derivatives_at(avg, c, res.reference, opt.step_fraction, opt.lateral, res.longitudinal,
                 res.lateral);
  for (Real fr : opt.step_study) {
    StepStudyRow row;
    row.fraction = fr;
    derivatives_at(avg, c, res.reference, fr, opt.lateral, row.longitudinal, row.lateral);
    res.step_study.push_back(row);
  }
  res.wing_first_moment_kg_m = avg.evaluate(c, res.reference).wing_first_moment_kg_m;
  const Vec3 &S = res.wing_first_moment_kg_m;
  res.M_theta_N_m_per_rad = g * (S.x() * std::sin(theta0) - S.z() * std::cos(theta0));
  res.longitudinal_nondim = nondimensional_longitudinal(res.longitudinal, res.scales);
  res.lateral_nondim = nondimensional_lateral(res.lateral, res.scales);
  const Real Iyy = res.inertia_kg_m2(1, 1);
  res.A_longitudinal =
      longitudinal_matrix(res.longitudinal, res.mass_kg, Iyy, res.reference, theta0, g, S);
  res.modes_longitudinal = analyse_modes(res.A_longitudinal, s.frequency_hz,
                                         1e-9 * res.A_longitudinal.cwiseAbs().maxCoeff());
  if (opt.lateral) {
    res.A_lateral =
        lateral_matrix(res.lateral, res.mass_kg, res.inertia_kg_m2, res.reference, theta0, g, S);
    res.modes_lateral =
        analyse_modes(res.A_lateral, s.frequency_hz, 1e-9 * res.A_lateral.cwiseAbs().maxCoeff());
  }

  // control matrices: central differences in each control (eq. 2.3)
  const int nc = static_cast<int>(opt.controls.size());
  res.B_longitudinal = Eigen::MatrixXd::Zero(4, nc);
  res.B_lateral = Eigen::MatrixXd::Zero(4, nc);
  const Mat3 &In = res.inertia_kg_m2;
  Eigen::Matrix2d J;
  J << In(0, 0), In(0, 2), In(2, 0), In(2, 2);
  const Eigen::Matrix2d Ji = J.inverse();
  for (int j = 0; j < nc; ++j) {
    const int k = static_cast<int>(opt.controls[j]);
    const Real h = deg(0.5); // every control is an angle [rad]
    ControlValues cp = c, cm = c;
    cp[k] += h;
    cm[k] -= h;
    // the body angle moves the reference velocity with the attitude
    const AveragedLoads p = avg.evaluate(cp, avg.reference_rates(cp[3]));
    const AveragedLoads m = avg.evaluate(cm, avg.reference_rates(cm[3]));
    res.B_longitudinal(0, j) = (p.X - m.X) / (2 * h) / res.mass_kg;
    res.B_longitudinal(1, j) = (p.Z - m.Z) / (2 * h) / res.mass_kg;
    res.B_longitudinal(2, j) = (p.M - m.M) / (2 * h) / Iyy;
    res.B_lateral(0, j) = (p.Y - m.Y) / (2 * h) / res.mass_kg;
    const Eigen::Vector2d pr = Ji * Eigen::Vector2d((p.L - m.L) / (2 * h), (p.N - m.N) / (2 * h));
    res.B_lateral(1, j) = pr(0);
    res.B_lateral(2, j) = pr(1);
  }

  // pole loci: each longitudinal derivative from 1 to max_factor times nominal
  const int np = std::max(opt.pole_locus_points, 2);
  for (int i = 0; i < 9; ++i) {
    PoleLocus L;
    L.derivative = kLongitudinalDerivativeNames[i];
    for (int k = 0; k < np; ++k) {
      const Real fac = 1 + (opt.pole_locus_max_factor - 1) * k / (np - 1);
      Derivatives9 d = res.longitudinal;
      d[i] *= fac;
      L.factors.push_back(fac);
      L.eigenvalues.push_back(
          eigenvalues(longitudinal_matrix(d, res.mass_kg, Iyy, res.reference, theta0, g, S)));
    }
    res.pole_loci.push_back(std::move(L));
  }
  res.finite = res.A_longitudinal.allFinite() && (!opt.lateral || res.A_lateral.allFinite()) &&
               res.B_longitudinal.allFinite();
  res.element_evaluations = avg.element_evaluations() - ev0;
  return res;
}

} // namespace wb
