#include "flight/rigid_body.hpp"

#include "core/rotation.hpp"

#include <cmath>

namespace wb {

namespace {

Mat3 skew(const Vec3 &r) {
  Mat3 s;
  s << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  return s;
}

bool finite_state(const FlightState &x) {
  return x.position_m.allFinite() && x.velocity_m_s.allFinite() && x.omega_body_rad_s.allFinite() &&
         x.attitude.coeffs().allFinite();
}

} // namespace

Mat3 body_inertia_from_pitch(Real m, Real L, Real Iyy) {
  Real r2 = (12 * Iyy / m - L * L) / 3; // I_yy = m (3 r^2 + L^2) / 12
  if (!(r2 > 0))
    r2 = L * L / 100;
  Mat3 I = Mat3::Zero();
  I(0, 0) = m * r2 / 2;
  I(1, 1) = Iyy;
  I(2, 2) = Iyy;
  return I;
}

FlightMassProperties mass_properties(const Insect &insect, const Mat3 &body_inertia) {
  FlightMassProperties p;
  p.wing_mass_kg = insect.wing.mass_kg();
  p.body_mass_kg = insect.body.mass_kg - 2 * p.wing_mass_kg;
  p.body_inertia_kg_m2 = body_inertia;
  p.wing_com_local_m = insect.wing.centre_of_mass_local_m();
  const Vec3 &d = p.wing_com_local_m;
  // parallel axes: I_hinge = I_com + m (|d|^2 1 - d d^T)
  p.wing_inertia_com_local_kg_m2 =
      insect.wing.inertia_hinge_local_kg_m2() -
      p.wing_mass_kg * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
  return p;
}

Real FlightState::pitch_rad() const {
  const Vec3 x_b = R_GB().col(0); // body axis, forward
  return std::atan2(x_b.z(), std::hypot(x_b.x(), x_b.y()));
}

FlightState pitched_state(Real chi, const Vec3 &v, Real q) {
  FlightState s;
  s.attitude = Eigen::Quaterniond(Eigen::AngleAxisd(-chi, Vec3::UnitY()));
  s.velocity_m_s = v;
  s.omega_body_rad_s = Vec3(0, -q, 0);
  return s;
}

FreeFlightModel::FreeFlightModel(const Wing &wing, const WingMotion &motion, AeroOptions aero,
                                 FlightMassProperties mass, FlightOptions options)
    : motion_(motion),
      aero_(wing,
            [&] {
              aero.inertia = false; // the flight equations carry the wings' inertia
              return aero;
            }()),
      mass_(mass), opt_(options) {}

BodyPose FreeFlightModel::pose(const FlightState &x) const {
  BodyPose p;
  p.R_GB = x.R_GB();
  p.position_m = x.position_m;
  p.velocity_m_s = x.velocity_m_s;
  p.omega_rad_s = p.R_GB * x.omega_body_rad_s;
  p.wind_m_s = opt_.wind_m_s;
  return p;
}

void FreeFlightModel::wing_frame(const WingState &ws, Vec3 &d, Mat3 &I) const {
  Mat3 E;
  E.col(0) = ws.e_c;
  E.col(1) = ws.e_s;
  E.col(2) = ws.e_n;
  d = E * mass_.wing_com_local_m;
  I = E * mass_.wing_inertia_com_local_kg_m2 * E.transpose();
}

void FreeFlightModel::wing_mass(Real t, int i, const BodyPose &P, WingState &ws, Vec3 &d,
                                Mat3 &Iw) const {
  motion_.state(t, i == 0 ? Side::kRight : Side::kLeft, P, ws);
  wing_frame(ws, d, Iw);
}

FreeFlightModel::Derivative FreeFlightModel::derivative(Real t, const FlightState &x,
                                                        FlightRates *out) {
  const BodyPose P = pose(x);
  const Vec3 g(0, 0, -opt_.gravity_m_s2);
  const Real mw = mass_.wing_mass_kg, M = mass_.total_mass_kg();
  const Vec3 &w = P.omega_rad_s;
  const Mat3 Ib = P.R_GB * mass_.body_inertia_kg_m2 * P.R_GB.transpose();

  Eigen::Matrix<Real, 6, 6> A = Eigen::Matrix<Real, 6, 6>::Zero();
  Eigen::Matrix<Real, 6, 1> b = Eigen::Matrix<Real, 6, 1>::Zero();
  A.topLeftCorner<3, 3>() = M * Mat3::Identity();
  A.bottomRightCorner<3, 3>() = Ib;
  b.head<3>() = M * g;
  b.tail<3>() = -w.cross(Ib * w);
  Vec3 F = Vec3::Zero(), Mcg = Vec3::Zero();
  Real power = 0;
  bool finite = true;
  for (int i = 0; i < 2; ++i) {
    WingState &ws = ws_[i];
    motion_.state(t, i == 0 ? Side::kRight : Side::kLeft, P, ws);
    Vec3 d;
    Mat3 Iw;
    wing_frame(ws, d, Iw);
    const Vec3 h = ws.hinge_pos - P.position_m; // hinge from the body's centre of mass
    const Vec3 r = h + d;                       // wing's centre of mass from the body's
    const Vec3 a0 = ws.hinge_acc + ws.alpha.cross(d) + ws.omega.cross(ws.omega.cross(d));
    const Mat3 S = skew(r);
    A.topRightCorner<3, 3>() -= mw * S;   // seed 001 eq. A1
    A.bottomLeftCorner<3, 3>() += mw * S; // seed 001 eq. A2
    A.bottomRightCorner<3, 3>() += Iw - mw * S * S;
    b.head<3>() -= mw * a0;
    b.tail<3>() +=
        r.cross(mw * g) - r.cross(mw * a0) - Iw * ws.alpha - ws.omega.cross(Iw * ws.omega);
    if (opt_.aerodynamics) {
      WingLoads &ld = ld_[i];
      aero_.evaluate(ws, ld);
      finite = finite && loads_finite(ld);
      F += ld.f_aero;
      const Vec3 m = ld.m_aero_hinge + h.cross(ld.f_aero);
      Mcg += m;
      power += ld.p_aero_W;
    }
  }
  b.head<3>() += F;
  b.tail<3>() += Mcg;

  Vec3 acc = Vec3::Zero(), alpha = Vec3::Zero();
  if (opt_.longitudinal) {
    // plane motion: unknowns a_x, a_z, alpha_y from the x, z force and y moment equations
    const int idx[3] = {0, 2, 4};
    Mat3 A3;
    Vec3 b3;
    for (int r = 0; r < 3; ++r) {
      b3(r) = b(idx[r]);
      for (int c = 0; c < 3; ++c)
        A3(r, c) = A(idx[r], idx[c]);
    }
    const Vec3 z = A3.partialPivLu().solve(b3);
    acc = Vec3(z(0), 0, z(1));
    alpha = Vec3(0, z(2), 0);
  } else {
    const Eigen::Matrix<Real, 6, 1> z = A.partialPivLu().solve(b);
    acc = z.head<3>();
    alpha = z.tail<3>();
  }

  Derivative dx;
  dx.dp = x.velocity_m_s;
  dx.dv = acc;
  // omega_G = R omega_B and d(omega_G)/dt = R d(omega_B)/dt (omega_G x omega_G = 0)
  dx.dw_body = P.R_GB.transpose() * alpha;
  // q' = q (0, omega_B) / 2
  const Eigen::Quaterniond wq(0, x.omega_body_rad_s.x(), x.omega_body_rad_s.y(),
                              x.omega_body_rad_s.z());
  const Eigen::Quaterniond qd = x.attitude * wq;
  dx.dq = 0.5 * qd.coeffs();
  if (out) {
    out->acceleration_m_s2 = acc;
    out->angular_acceleration_rad_s2 = alpha;
    out->aero_force_N = F;
    out->aero_moment_cg_Nm = Mcg;
    out->aero_power_W = power;
    out->finite = finite && acc.allFinite() && alpha.allFinite();
  }
  return dx;
}

FlightRates FreeFlightModel::rates(Real t, const FlightState &x) {
  FlightRates r;
  derivative(t, x, &r);
  return r;
}

FlightState FreeFlightModel::step(Real t, const FlightState &x, Real h) {
  auto advance = [](const FlightState &s, const Derivative &d, Real dt) {
    FlightState y = s;
    y.position_m += dt * d.dp;
    y.velocity_m_s += dt * d.dv;
    y.omega_body_rad_s += dt * d.dw_body;
    y.attitude.coeffs() += dt * d.dq;
    return y;
  };
  const Derivative k1 = derivative(t, x, nullptr);
  const Derivative k2 = derivative(t + h / 2, advance(x, k1, h / 2), nullptr);
  const Derivative k3 = derivative(t + h / 2, advance(x, k2, h / 2), nullptr);
  const Derivative k4 = derivative(t + h, advance(x, k3, h), nullptr);
  FlightState y = x;
  y.position_m += h / 6 * (k1.dp + 2 * k2.dp + 2 * k3.dp + k4.dp);
  y.velocity_m_s += h / 6 * (k1.dv + 2 * k2.dv + 2 * k3.dv + k4.dv);
  y.omega_body_rad_s += h / 6 * (k1.dw_body + 2 * k2.dw_body + 2 * k3.dw_body + k4.dw_body);
  y.attitude.coeffs() += h / 6 * (k1.dq + 2 * k2.dq + 2 * k3.dq + k4.dq);
  y.attitude.normalize();
  return y;
}

void FreeFlightModel::momentum(Real t, const FlightState &x, Vec3 &P_lin, Vec3 &H, Real &T) const {
  const BodyPose P = pose(x);
  const Mat3 Ib = P.R_GB * mass_.body_inertia_kg_m2 * P.R_GB.transpose();
  const Real mb = mass_.body_mass_kg, mw = mass_.wing_mass_kg;
  P_lin = mb * P.velocity_m_s;
  H = P.position_m.cross(mb * P.velocity_m_s) + Ib * P.omega_rad_s;
  T = 0.5 * mb * P.velocity_m_s.squaredNorm() + 0.5 * P.omega_rad_s.dot(Ib * P.omega_rad_s);
  for (int i = 0; i < 2; ++i) {
    WingState ws;
    Vec3 d;
    Mat3 Iw;
    wing_mass(t, i, P, ws, d, Iw);
    const Vec3 pos = ws.hinge_pos + d;
    const Vec3 vel = ws.hinge_vel + ws.omega.cross(d);
    P_lin += mw * vel;
    H += pos.cross(mw * vel) + Iw * ws.omega;
    T += 0.5 * mw * vel.squaredNorm() + 0.5 * ws.omega.dot(Iw * ws.omega);
  }
}

Vec3 FreeFlightModel::centre_of_mass(Real t, const FlightState &x) const {
  const BodyPose P = pose(x);
  Vec3 c = mass_.body_mass_kg * P.position_m;
  for (int i = 0; i < 2; ++i) {
    WingState ws;
    Vec3 d;
    Mat3 Iw;
    wing_mass(t, i, P, ws, d, Iw);
    c += mass_.wing_mass_kg * (ws.hinge_pos + d);
  }
  return c / mass_.total_mass_kg();
}

FreeFlightResult integrate_free_flight(FreeFlightModel &model, const FlightState &x0, Real t0,
                                       Real f, int cycles, int steps,
                                       const std::function<bool(double)> &progress) {
  FreeFlightResult res;
  const Real h = 1.0 / (f * steps);
  const std::size_t n = static_cast<std::size_t>(cycles) * steps + 1;
  auto &tr = res.trajectory;
  tr.t_s.reserve(n);
  tr.states.reserve(n);
  tr.rates.reserve(n);
  FlightState x = x0;
  const Vec3 axis0 = x0.R_GB().col(0); // the body axis at the start
  for (std::size_t k = 0; k < n; ++k) {
    // integer time: t = t0 + k h without accumulated round-off
    const Real t = t0 + static_cast<Real>(k) * h;
    const FlightRates r = model.rates(t, x);
    tr.t_s.push_back(t);
    tr.states.push_back(x);
    tr.rates.push_back(r);
    if (!r.finite || !finite_state(x)) {
      res.ok = false;
      res.reason = "the state or the forces stopped being finite at t = " + std::to_string(t) +
                   " s (cycle " + std::to_string(static_cast<Real>(k) / steps) + ")";
      return res;
    }
    if (x.R_GB().col(0).dot(axis0) < 0) {
      res.ok = false;
      res.turned_over = true;
      res.reason = "the body axis turned more than 90 deg from its initial direction at t = " +
                   std::to_string(t) + " s (cycle " + std::to_string(static_cast<Real>(k) / steps) +
                   ")";
      return res;
    }
    if (k + 1 == n)
      break;
    if ((k + 1) % static_cast<std::size_t>(steps) == 0 && progress &&
        !progress(static_cast<double>(k + 1) / static_cast<double>(n - 1))) {
      res.stopped = true;
      res.reason = "stopped";
      return res;
    }
    x = model.step(t, x, h);
  }
  return res;
}

FlightState cycle_mean_release(FreeFlightModel &model, const FlightState &target, Real t0, Real f,
                               int steps, int iterations, ReleaseMismatch *mismatch) {
  FlightState x0 = target;
  const Real h = 1.0 / (f * steps);
  const Mat3 Rt = target.R_GB();
  ReleaseMismatch miss;
  // iterations corrections, and one more cycle to measure what is left
  for (int it = 0; it <= iterations; ++it) {
    // rectangle-rule means over the first cycle
    Vec3 v = Vec3::Zero(), w = Vec3::Zero(), rot = Vec3::Zero();
    FlightState x = x0;
    for (int k = 0; k < steps; ++k) {
      v += x.velocity_m_s / steps;
      w += x.omega_body_rad_s / steps;
      const Eigen::AngleAxisd d(Rt.transpose() * x.R_GB()); // attitude relative to the target
      rot += d.angle() * d.axis() / steps;
      x = model.step(t0 + static_cast<Real>(k) * h, x, h);
    }
    const Vec3 dv = v - target.velocity_m_s, dw = w - target.omega_body_rad_s;
    miss = {dv.norm(), dw.norm(), rot.norm()};
    if (it == iterations || !std::isfinite(miss.velocity_m_s + miss.rate_rad_s + miss.attitude_rad))
      break;
    x0.velocity_m_s -= dv;
    x0.omega_body_rad_s -= dw;
    if (rot.norm() > 0)
      x0.attitude =
          x0.attitude * Eigen::Quaterniond(Eigen::AngleAxisd(-rot.norm(), rot.normalized()));
    x0.attitude.normalize();
  }
  if (mismatch)
    *mismatch = miss;
  return x0;
}

} // namespace wb
