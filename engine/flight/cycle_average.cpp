#include "flight/cycle_average.hpp"

#include "core/rotation.hpp"

#include <algorithm>
#include <cmath>

namespace wb {

namespace {

constexpr const char *kControlNames[kControlCount] = {
    "stroke_amplitude", "stroke_offset", "stroke_plane", "body_angle", "rotation_offset"};
// flight-dynamics body axes (x forward, y right, z down) <-> the engine's B (y left, z up)
const Eigen::DiagonalMatrix<Real, 3> kFlip(1, -1, -1);

} // namespace

std::string to_string(Control c) { return kControlNames[static_cast<int>(c)]; }

Vec3 wing_weight_moment(const Vec3 &S, Real theta, Real phi, Real g) {
  const Vec3 gb =
      g * Vec3(-std::sin(theta), std::cos(theta) * std::sin(phi), std::cos(theta) * std::cos(phi));
  return S.cross(gb);
}

bool parse_control(const std::string &name, Control &out) {
  for (int i = 0; i < kControlCount; ++i)
    if (name == kControlNames[i]) {
      out = static_cast<Control>(i);
      return true;
    }
  return false;
}

CycleAverager::CycleAverager(const FlightSetup &setup, int steps)
    : setup_(setup), steps_(std::max(steps, 8)), aero_(setup.wing, [&] {
        AeroOptions a = setup.aero;
        a.inertia = false; // averages to zero over a periodic wingbeat
        return a;
      }()) {
  // the stroke program's mean and half range over one cycle
  const int n = 720;
  Real lo = 1e300, hi = -1e300, sum = 0;
  for (int k = 0; k < n; ++k) {
    const Real v = setup_.angles.phi->eval(k / (n * setup_.frequency_hz)).v;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    sum += v;
  }
  phi_mean0_ = sum / n;
  phi_half_range0_ = (hi - lo) / 2;
  base_[static_cast<int>(Control::kStrokeAmplitude)] = phi_half_range0_;
  base_[static_cast<int>(Control::kStrokeOffset)] = phi_mean0_;
  base_[static_cast<int>(Control::kStrokePlane)] = setup_.body.stroke_plane_body_rad;
  base_[static_cast<int>(Control::kBodyAngle)] = setup_.body.body_angle_rad;
  base_[static_cast<int>(Control::kRotationOffset)] = 0;
}

WingMotion CycleAverager::motion(const ControlValues &c, const BodyMotion &body,
                                 const AngleProgramPtr &eta) const {
  WingAngles a = setup_.angles;
  if (eta)
    a.eta = eta;
  const Real Z = c[static_cast<int>(Control::kStrokeAmplitude)];
  const Real zeta = c[static_cast<int>(Control::kStrokeOffset)];
  const Real eta_off = c[static_cast<int>(Control::kRotationOffset)];
  if (Z != phi_half_range0_ || zeta != phi_mean0_) {
    const Real s = phi_half_range0_ > 0 ? Z / phi_half_range0_ : 1;
    // phi = zeta + s (phi0 - phi_mean0)
    a.phi = std::make_shared<AffineProgram>(setup_.angles.phi, s, zeta - s * phi_mean0_);
  }
  if (eta_off != 0)
    a.eta = std::make_shared<AffineProgram>(a.eta, 1.0, eta_off);
  BodyMotion b = body;
  b.stroke_plane_body_rad = c[static_cast<int>(Control::kStrokePlane)];
  b.body_angle_rad = c[static_cast<int>(Control::kBodyAngle)];
  return WingMotion(std::move(a), b, setup_.hinge_right_m);
}

BodyRates CycleAverager::reference_rates(Real chi) const {
  const Mat3 R_GB = rot_y(-chi);
  const Vec3 air = setup_.body.velocity_m_s - setup_.body.wind_m_s;
  const Vec3 vb = kFlip * (R_GB.transpose() * air);
  BodyRates r;
  r.u = vb.x();
  r.v = vb.y();
  r.w = vb.z();
  r.q = setup_.body.pitch_rate_rad_s;
  return r;
}

AveragedLoads CycleAverager::evaluate(const ControlValues &c, const BodyRates &br) {
  return evaluate(c, br, nullptr);
}

AveragedLoads CycleAverager::evaluate(const ControlValues &c, const BodyRates &br,
                                      const AngleProgramPtr &eta) {
  BodyMotion body = setup_.body;
  body.velocity_m_s = Vec3::Zero();
  body.wind_m_s = Vec3::Zero();
  body.pitch_rate_rad_s = 0;
  const WingMotion m = motion(c, body, eta);
  BodyPose P;
  P.R_GB = rot_y(-c[static_cast<int>(Control::kBodyAngle)]);
  P.velocity_m_s = P.R_GB * (kFlip * Vec3(br.u, br.v, br.w)); // relative to the air
  P.omega_rad_s = P.R_GB * (kFlip * Vec3(br.p, br.q, br.r));
  const Real f = setup_.frequency_hz;
  Vec3 F = Vec3::Zero(), Mo = Vec3::Zero(), S = Vec3::Zero();
  Real power = 0;
  bool finite = true;
  for (int k = 0; k < steps_; ++k) {
    const Real t = static_cast<Real>(k) / (steps_ * f);
    for (Side side : {Side::kRight, Side::kLeft}) {
      m.state(t, side, P, ws_);
      aero_.evaluate(ws_, ld_);
      evaluations_ += static_cast<long long>(aero_.blade_count());
      finite = finite && loads_finite(ld_);
      F += ld_.f_aero;
      Mo += ld_.m_aero_hinge + (ws_.hinge_pos - P.position_m).cross(ld_.f_aero);
      power += ld_.p_aero_W;
      // the wing's centre of mass from the body's (engine body frame B)
      Mat3 E;
      E.col(0) = ws_.e_c;
      E.col(1) = ws_.e_s;
      E.col(2) = ws_.e_n;
      S += setup_.mass.wing_mass_kg *
           (P.R_GB.transpose() * (ws_.hinge_pos - P.position_m + E * setup_.mass.wing_com_local_m));
    }
  }
  AveragedLoads out;
  out.wing_first_moment_kg_m = kFlip * (S / steps_);
  out.M_gravity =
      wing_weight_moment(out.wing_first_moment_kg_m, c[static_cast<int>(Control::kBodyAngle)], 0,
                         setup_.gravity_m_s2)
          .y();
  out.force_G_N = F / steps_;
  out.moment_cg_G_Nm = Mo / steps_;
  out.aero_power_W = power / steps_;
  const Vec3 Fb = kFlip * (P.R_GB.transpose() * out.force_G_N);
  const Vec3 Mb = kFlip * (P.R_GB.transpose() * out.moment_cg_G_Nm);
  out.X = Fb.x();
  out.Y = Fb.y();
  out.Z = Fb.z();
  out.L = Mb.x();
  out.M = Mb.y();
  out.N = Mb.z();
  out.finite = finite && Fb.allFinite() && Mb.allFinite();
  return out;
}

} // namespace wb
