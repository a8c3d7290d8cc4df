// Free flight (flight/rigid_body): the equations of motion of body and flapping wings checked
// by what must hold exactly: a body with locked wings and no air falls at g; without external
// forces the linear and angular momentum of body and wings stay constant while the wings flap
// (their internal torques are the only loads); with locked wings the energy of a tumbling body
// under gravity is conserved; RK4 converges at fourth order.
#include "flight/rigid_body.hpp"
#include "study/flight_run.hpp"
#include "study/spec.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace wb {
namespace {

AngleProgramPtr constant(Real v) { return std::make_shared<ConstantProgram>(v); }

FlightSetup hawkmoth() {
  return flight_setup(load_config({{"preset", "hawkmoth-hover-pitch"}}, "."));
}

FreeFlightModel model_of(const FlightSetup &s, const WingAngles &angles, FlightOptions o) {
  const WingMotion m(angles, s.body, s.hinge_right_m);
  return FreeFlightModel(s.wing, m, s.aero, s.mass, o);
}

TEST(FreeFlight, WingsLockedWithoutAirFallsAtG) {
  const FlightSetup s = hawkmoth();
  FlightOptions o;
  o.aerodynamics = false;
  o.longitudinal = false;
  FreeFlightModel m = model_of(s, {constant(0.3), constant(0.1), constant(0.2)}, o);
  const FlightState x0 = pitched_state(deg(35));
  const FlightRates r = m.rates(0, x0);
  EXPECT_NEAR(r.acceleration_m_s2.z(), -kGravity_m_s2, 1e-12);
  EXPECT_NEAR(r.acceleration_m_s2.x(), 0, 1e-12);
  EXPECT_NEAR(r.angular_acceleration_rad_s2.norm(), 0, 1e-10);
  const Real f = s.frequency_hz;
  const FreeFlightResult res = integrate_free_flight(m, x0, 0, f, 3, 50);
  ASSERT_TRUE(res.ok) << res.reason;
  const Real t = res.trajectory.t_s.back();
  const FlightState &x = res.trajectory.states.back();
  EXPECT_NEAR(x.position_m.z(), -0.5 * kGravity_m_s2 * t * t, 1e-12);
  EXPECT_NEAR(x.velocity_m_s.z(), -kGravity_m_s2 * t, 1e-12);
  EXPECT_NEAR(x.pitch_rad(), deg(35), 1e-12);
}

// no air, no gravity: the flapping wings push the body about, but the total momentum of body
// and wings does not change
void expect_momentum_conserved(bool longitudinal) {
  const FlightSetup s = hawkmoth();
  FlightOptions o;
  o.aerodynamics = false;
  o.gravity_m_s2 = 0;
  o.longitudinal = longitudinal;
  FreeFlightModel m = model_of(s, s.angles, o);
  FlightState x0 = pitched_state(deg(35), Vec3(0.3, 0, -0.1), 2.0);
  Vec3 P0, H0;
  Real T0;
  m.momentum(0, x0, P0, H0, T0);
  const FreeFlightResult res = integrate_free_flight(m, x0, 0, s.frequency_hz, 3, 400);
  ASSERT_TRUE(res.ok) << res.reason;
  Real body_motion = 0;
  for (std::size_t k = 0; k < res.trajectory.states.size(); k += 40) {
    Vec3 P, H;
    Real T;
    m.momentum(res.trajectory.t_s[k], res.trajectory.states[k], P, H, T);
    EXPECT_NEAR((P - P0).norm(), 0, 1e-9 * P0.norm()) << "step " << k;
    EXPECT_NEAR((H - H0).norm(), 0, 1e-8 * (H0.norm() + P0.norm() * 0.05)) << "step " << k;
    body_motion = std::max(body_motion, (res.trajectory.rates[k].acceleration_m_s2).norm());
  }
  // and the body did move in response to the wings (the test is not of a still body)
  EXPECT_GT(body_motion, 1.0);
}

TEST(FreeFlight, MomentumOfBodyAndFlappingWingsIsConservedSixDof) {
  expect_momentum_conserved(false);
}
TEST(FreeFlight, MomentumOfBodyAndFlappingWingsIsConservedLongitudinal) {
  expect_momentum_conserved(true);
}

TEST(FreeFlight, EnergyOfATumblingBodyWithLockedWingsIsConserved) {
  const FlightSetup s = hawkmoth();
  FlightOptions o;
  o.aerodynamics = false;
  o.longitudinal = false;
  FreeFlightModel m = model_of(s, {constant(0.4), constant(0.1), constant(0.3)}, o);
  FlightState x0 = pitched_state(deg(20), Vec3(0.2, 0.1, 0.5));
  x0.omega_body_rad_s = Vec3(3, -5, 2); // tumbling about all three axes
  auto energy = [&](Real t, const FlightState &x) {
    Vec3 P, H;
    Real T;
    m.momentum(t, x, P, H, T);
    return T + s.mass.total_mass_kg() * kGravity_m_s2 * m.centre_of_mass(t, x).z();
  };
  const Real E0 = energy(0, x0);
  const FreeFlightResult res = integrate_free_flight(m, x0, 0, s.frequency_hz, 2, 400);
  ASSERT_TRUE(res.ok) << res.reason;
  const auto &tr = res.trajectory;
  EXPECT_NEAR(energy(tr.t_s.back(), tr.states.back()), E0, 1e-9 * std::abs(E0) + 1e-12);
  // the angular velocity did change direction (a real tumble, not a spin about a principal axis)
  EXPECT_GT((tr.states.back().omega_body_rad_s - x0.omega_body_rad_s).norm(), 0.1);
}

// on smooth right-hand sides: the flapping wings' inertia and gravity (the quasi-steady
// aerodynamics has kinks at the stroke reversals, sgn(w_c) and |w_n|, which cost the order;
// docs/FLIGHT.md gives the convergence with it)
TEST(FreeFlight, Rk4ConvergesAtFourthOrder) {
  const FlightSetup s = hawkmoth();
  FlightOptions o;
  o.aerodynamics = false;
  o.longitudinal = false;
  const Real f = s.frequency_hz;
  auto final_state = [&](int steps) {
    FreeFlightModel m = model_of(s, s.angles, o);
    FlightState x0 = pitched_state(deg(35), Vec3(0.1, 0, 0), 1.0);
    x0.omega_body_rad_s.x() = 2;
    const FreeFlightResult r = integrate_free_flight(m, x0, 0, f, 1, steps);
    EXPECT_TRUE(r.ok) << r.reason;
    return r.trajectory.states.back();
  };
  const FlightState ref = final_state(1600);
  auto err = [&](int steps) {
    const FlightState x = final_state(steps);
    return (x.velocity_m_s - ref.velocity_m_s).norm() / ref.velocity_m_s.norm() +
           (x.omega_body_rad_s - ref.omega_body_rad_s).norm() / ref.omega_body_rad_s.norm();
  };
  const Real e1 = err(100), e2 = err(200);
  const Real order = std::log2(e1 / e2);
  EXPECT_GT(order, 3.5) << e1 << " " << e2;
  EXPECT_LT(order, 4.6) << e1 << " " << e2;
}

} // namespace
} // namespace wb
