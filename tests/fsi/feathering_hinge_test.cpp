// Passive feathering hinge (fsi/feathering_hinge.hpp, seed 000 §II C-D) and the hinge runs
// (study/hinge_run.hpp): the reduced one-axis equation, free oscillation, loose and tight
// coupling converging to one periodic solution, the stiffness trend of seed 000 Fig. 13 and
// the disturbance recovery of seed 000 Fig. 15.
#include "fsi/feathering_hinge.hpp"
#include "study/hinge_run.hpp"
#include "study/spec.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>

namespace {
using namespace wb;

AngleProgramPtr constant(Real v) { return std::make_shared<ConstantProgram>(v); }

Wing test_wing() { return elliptic_wing(0.05, 0.018, 0.25, 4.5e-5, 20); }

// a wing held at phi = theta = 0 with no flapping: the three-axis balance must reduce to
// J eta'' = -k (eta - eta_rest) (+ the aerodynamic moment about the axis)
WingAngles still_wing(Real eta0) { return {constant(0.0), constant(0.0), constant(eta0)}; }

AeroOptions no_aero() {
  AeroOptions a;
  a.translational = false;
  a.added_mass = false;
  a.rotational = RotationalModel::kOff;
  return a;
}

Real pitch_inertia(const Wing &w) { return w.inertia_hinge_local_kg_m2()(1, 1); }

TEST(FeatheringHinge, FreeOscillationMatchesTheOneAxisSpring) {
  const Wing wing = test_wing();
  HingeOptions o;
  o.stiffness_Nm_per_rad = 2.8e-4;
  o.gravity = false;
  const Real J = pitch_inertia(wing), w0 = std::sqrt(o.stiffness_Nm_per_rad / J);
  const Real period = 2 * kPi / w0, dt = period / 200;
  const Real eta0 = kPi / 2 + 0.3; // 0.3 rad from rest
  FeatheringHinge h(wing, still_wing(eta0), BodyMotion{}, Vec3(0, -0.004, 0), no_aero(), o,
                    1 / period, dt);
  ASSERT_TRUE(h.start(0.0)) << h.failure();
  const Real E0 = h.elastic_energy_J(Side::kRight);
  Real max_err = 0, max_energy_drift = 0;
  for (int k = 1; k <= 1000; ++k) { // five periods
    ASSERT_TRUE(h.step()) << h.failure();
    // Newmark average acceleration: exact amplitude, discrete frequency 2 atan(w dt / 2) / dt
    const Real wn = 2 * std::atan(0.5 * w0 * dt) / dt;
    for (Side s : {Side::kRight, Side::kLeft}) {
      const Real exact = kPi / 2 + 0.3 * std::cos(wn * h.time_s());
      max_err = std::max(max_err, std::abs(h.eta(s).v - exact));
    }
    const Real E = h.elastic_energy_J(Side::kRight) + 0.5 * J * std::pow(h.eta(Side::kRight).d1, 2);
    max_energy_drift = std::max(max_energy_drift, std::abs(E - E0) / E0);
  }
  // Newmark's discrete frequency, so only round-off and the secant tolerance remain
  EXPECT_LT(max_err, 1e-6);
  EXPECT_LT(max_energy_drift, 1e-6); // the trapezoidal rule conserves a linear oscillator's energy
  EXPECT_LE(h.last_iterations(), 2 * 4);
}

TEST(FeatheringHinge, ThreeAxisBalanceReducesToTheOneAxisEquationInAStream) {
  // no flapping, a steady free stream: the aerodynamic moment about the feathering axis and
  // the spring alone move eta. The one-axis equation J eta'' = a.M_a(eta, eta') - k (eta -
  // eta_rest), integrated here with classical RK4 at a small step, must agree with the
  // three-axis solve (added mass off so that the one-axis equation is explicit).
  const Wing wing = test_wing();
  AeroOptions aero;
  aero.added_mass = false;
  aero.center_of_pressure = AeroOptions::CenterOfPressure::kWhitneyWood2010;
  HingeOptions o;
  o.stiffness_Nm_per_rad = 2.8e-4;
  o.gravity = false;
  o.coupling = HingeOptions::Coupling::kTight;
  BodyMotion body;
  body.wind_m_s = Vec3(-3.0, 0, 0); // air from ahead
  const Real eta0 = kPi / 2 - 0.4, dt = 2e-5;
  FeatheringHinge h(wing, still_wing(eta0), body, Vec3(0, -0.004, 0), aero, o, 25.0, dt);
  ASSERT_TRUE(h.start(0.0)) << h.failure();

  // the reference: the same blade-element model on a wing whose eta is a constant program
  BladeElementModel bem(wing, aero);
  const Real J = pitch_inertia(wing);
  auto accel = [&](Real eta, Real rate) {
    // pose and velocities of the state (eta, rate): WingMotion with a one-off program
    struct Fixed final : AngleProgram {
      Jet j;
      Jet eval(Real) const override { return j; }
    };
    auto f = std::make_shared<Fixed>();
    f->j = Jet{eta, rate, 0};
    const WingMotion m({constant(0.0), constant(0.0), f}, body, Vec3(0, -0.004, 0));
    WingState s;
    m.state(0, Side::kRight, s);
    WingLoads ld;
    bem.evaluate(s, ld);
    const Real Ma = s.e_s.dot(ld.m_aero_hinge); // a_eta = e_s on the right wing
    return (Ma - o.stiffness_Nm_per_rad * (eta - o.rest_angle_rad)) / J;
  };
  Real y = eta0, v = 0, max_err = 0;
  for (int k = 0; k < 1000; ++k) {
    const Real k1v = accel(y, v), k1y = v;
    const Real k2v = accel(y + 0.5 * dt * k1y, v + 0.5 * dt * k1v), k2y = v + 0.5 * dt * k1v;
    const Real k3v = accel(y + 0.5 * dt * k2y, v + 0.5 * dt * k2v), k3y = v + 0.5 * dt * k2v;
    const Real k4v = accel(y + dt * k3y, v + dt * k3v), k4y = v + dt * k3v;
    y += dt / 6 * (k1y + 2 * k2y + 2 * k3y + k4y);
    v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    ASSERT_TRUE(h.step()) << h.failure();
    max_err = std::max(max_err, std::abs(h.eta(Side::kRight).v - y));
  }
  const Real moved = std::abs(y - eta0);
  EXPECT_GT(moved, 0.05); // the stream and the spring did move the wing
  EXPECT_LT(max_err, 1e-4 * moved + 1e-7);
  // mirror symmetry: the left wing does the same
  EXPECT_NEAR(h.eta(Side::kLeft).v, h.eta(Side::kRight).v, 1e-9);
}

TEST(FeatheringHinge, FlappingCouplingMovesAnUnloadedWing) {
  // with flapping, the inertial coupling terms of eqs. 3-11 (omega x I omega, the hinge-point
  // and Euler-rate terms) drive eta even without air or spring-load: a wing whose centre of mass
  // lies behind its axis feathers under the stroke acceleration
  const Wing wing = test_wing();
  HingeOptions o;
  o.stiffness_Nm_per_rad = 2.8e-4;
  o.gravity = false;
  const Real f = 25;
  WingAngles a{
      std::make_shared<FourierProgram>(f, 0.0, std::vector<Real>{-1.0}, std::vector<Real>{0.0}),
      constant(0.0), constant(kPi / 2)};
  FeatheringHinge h(wing, a, BodyMotion{}, Vec3(0, -0.004, 0), no_aero(), o, f, 1 / (f * 200));
  ASSERT_TRUE(h.start(0.0)) << h.failure();
  Real dev = 0;
  for (int k = 0; k < 400; ++k) {
    ASSERT_TRUE(h.step()) << h.failure();
    dev = std::max(dev, std::abs(h.eta(Side::kRight).v - kPi / 2));
    EXPECT_NEAR(h.eta(Side::kLeft).v, h.eta(Side::kRight).v, 1e-9);
  }
  EXPECT_GT(dev, 0.05);
}

TEST(FeatheringHinge, BadOptionsAreRefused) {
  const Wing wing = test_wing();
  HingeOptions o;
  o.stiffness_Nm_per_rad = -1;
  EXPECT_THROW(
      FeatheringHinge(wing, still_wing(1.0), BodyMotion{}, Vec3::Zero(), no_aero(), o, 25, 1e-4),
      std::invalid_argument);
  o.stiffness_Nm_per_rad = 1e-4;
  EXPECT_THROW(
      FeatheringHinge(wing, still_wing(1.0), BodyMotion{}, Vec3::Zero(), no_aero(), o, 25, 0.0),
      std::invalid_argument);
}

// ---- runs through the spec (study/hinge_run.hpp) ----

Json hinge_spec(const std::string &preset = "hawkmoth-forward-2.1") {
  return {{"preset", preset},
          {"hinge", Json::object()},
          {"aero", {{"center_of_pressure", "whitney_wood2010"}}},
          {"simulation", {{"steps_per_cycle", 200}}}};
}

RunResult run_hinge(const std::vector<std::string> &sets, const Json &spec = hinge_spec()) {
  return run_spec(load_config(spec, "", sets));
}

double num(const RunResult &r, const char *key) { return r.summary.at(key).get<double>(); }

TEST(HingeRun, ReachesAPeriodicCycleInAtLeastFiveCycles) {
  const RunResult r = run_hinge({});
  ASSERT_EQ(r.status, RunStatus::kSucceeded) << r.error;
  EXPECT_GE(num(r, "hinge_cycles_to_periodic"), 5);
  EXPECT_LT(num(r, "hinge_periodic_change_deg"), 0.01);
  EXPECT_NEAR(num(r, "hinge_stiffness_N_m_per_rad"), 2.83e-4, 0.01 * 2.83e-4); // seed 000 §II C
  EXPECT_EQ(r.series.rows(), 200u);
  // the passive eta differs from the rigid program it started from
  EXPECT_GT(num(r, "feathering_rms_difference_from_rigid_deg"), 1.0);
  EXPECT_NEAR(num(r, "total_power_mean_W"),
              num(r, "aero_power_mean_W") + num(r, "inertial_power_mean_W"), 1e-12);
  // the spring returns what it stores: its mean power over a periodic cycle is ~0
  EXPECT_LT(std::abs(num(r, "hinge_power_mean_W")), 1e-4 * num(r, "total_power_mean_W"));
  for (const char *c :
       {"eta_rigid_deg", "right_hinge_torque_N_m", "hinge_elastic_energy_J", "hinge_power_W",
        "right_hinge_aero_torque_N_m", "right_eta_rate_deg_s", "right_hinge_motor_torque_N_m"})
    EXPECT_NO_THROW(r.series.column(c)) << c;
}

TEST(HingeRun, LooseAndTightCouplingConvergeToTheSamePeriodicSolution) {
  // tight coupling is second order: 200 steps per cycle is converged to about 0.001 deg.
  // Loose coupling lags the aerodynamic moment by a step: first order, its error falls about
  // 4x from 200 to 800 steps (docs/HINGE.md has the table).
  const RunResult tight = run_hinge({"/hinge/coupling=\"tight\""});
  const RunResult tight2 =
      run_hinge({"/hinge/coupling=\"tight\"", "/simulation/steps_per_cycle=400"});
  const RunResult loose = run_hinge({});
  const RunResult loose4 = run_hinge({"/simulation/steps_per_cycle=800"});
  for (const RunResult *r : {&tight, &tight2, &loose, &loose4})
    ASSERT_EQ(r->status, RunStatus::kSucceeded) << r->error;
  const double ref = num(tight2, "feathering_mean_deg");
  EXPECT_NEAR(num(tight, "feathering_mean_deg"), ref, 0.005);
  const double e1 = std::abs(num(loose, "feathering_mean_deg") - ref);
  const double e4 = std::abs(num(loose4, "feathering_mean_deg") - ref);
  EXPECT_LT(e4, 0.05);
  EXPECT_GT(e1 / e4, 2.5); // first order: 4 in the limit
  EXPECT_NEAR(num(loose4, "vertical_force_mean_N"), num(tight2, "vertical_force_mean_N"),
              0.005 * num(tight2, "vertical_force_mean_N"));
  EXPECT_GT(num(tight, "hinge_aero_evaluations_per_step"), 2.0); // it iterates the aero
  EXPECT_LT(num(loose, "hinge_aero_evaluations_per_step"), 1.01);
}

TEST(HingeRun, FeatheringAmplitudeFallsAsStiffnessRises) {
  // seed 000 Fig. 13: the feathering amplitude falls with k_eta; the mean vertical force peaks
  // near k0 (the paper's qualitative findings the quasi-steady model reaches; 0.1 k0 is not
  // reached, docs/VALIDATION.md)
  double prev_amp = 1e9;
  std::vector<double> fz;
  for (double f : {0.3, 1.0, 3.0, 10.0}) {
    const RunResult r = run_hinge({"/hinge/stiffness_factor=" + std::to_string(f)});
    ASSERT_EQ(r.status, RunStatus::kSucceeded) << f << ": " << r.error;
    const double amp = num(r, "feathering_amplitude_deg");
    EXPECT_LT(amp, prev_amp) << "k = " << f << " k0";
    prev_amp = amp;
    fz.push_back(num(r, "vertical_force_mean_N"));
  }
  EXPECT_EQ(std::max_element(fz.begin(), fz.end()) - fz.begin(), 1); // the peak at k0
  EXPECT_LT(prev_amp, 10.0); // 10 k0 is nearly rigid about the rest angle
}

TEST(HingeRun, TooSoftAHingeFailsWithAReason) {
  const RunResult r = run_hinge({"/hinge/stiffness_factor=0.1", "/hinge/max_cycles=10"});
  EXPECT_EQ(r.status, RunStatus::kFailed);
  EXPECT_TRUE(r.error.find("not periodic") != std::string::npos ||
              r.error.find("turned over") != std::string::npos)
      << r.error;
}

TEST(HingeRun, CancelStopsTheRun) {
  std::atomic<bool> stop{true};
  RunControl c;
  c.stop = &stop;
  const RunResult r = run_spec(load_config(hinge_spec(), ""), c);
  EXPECT_EQ(r.status, RunStatus::kCancelled);
}

TEST(HingeRun, ImpulseDisturbanceRecoversWithinTwoWingbeats) {
  // seed 000 §IV B, Fig. 15: 150 m_w g on each wing's centre of mass for 0.1 T at
  // mid-downstroke of cycle 3, body locked; the vertical force recovers within about two
  // wingbeats
  for (const char *dir : {"\"down\"", "\"backward\""}) {
    const RunResult r =
        run_hinge({std::string("/disturbance={\"direction\":") + dir + ",\"cycles\":8}"});
    ASSERT_EQ(r.status, RunStatus::kSucceeded) << r.error;
    EXPECT_EQ(r.series.rows(), 8u * 200u);
    EXPECT_NEAR(num(r, "disturbance_start_wingbeats"), 2.25, 1e-9);
    EXPECT_NEAR(num(r, "disturbance_force_per_wing_N"), 150 * 4.479e-5 * kGravity_m_s2, 1e-9);
    // it is a real disturbance: C_z,e leaves the 1 % band
    EXPECT_TRUE(num(r, "disturbance_cz_min") < 0.99 || num(r, "disturbance_cz_max") > 1.01) << dir;
    EXPECT_EQ(num(r, "disturbance_recovered"), 1) << dir;
    EXPECT_LT(num(r, "disturbance_recovery_wingbeats"), 2.0) << dir;
    // before the impulse's window reaches it, C_z,e is the undisturbed 1
    const auto &cz = r.series.column("cz_e");
    EXPECT_NEAR(cz[200], 1.0, 1e-4); // periodic to 0.01 deg, not exactly
  }
}

TEST(HingeRun, NormalisedVerticalForceIsTheCentredMovingMean) {
  const int n = 10;
  std::vector<Real> before(n), fz(3 * n);
  for (int i = 0; i < n; ++i)
    before[static_cast<std::size_t>(i)] = 2 + std::sin(2 * kPi * i / n);
  for (int i = 0; i < 3 * n; ++i)
    fz[static_cast<std::size_t>(i)] = before[static_cast<std::size_t>(i % n)];
  fz[15] += 10; // one disturbed sample
  const auto c = normalised_vertical_force(fz, before, n, 2.0);
  EXPECT_NEAR(c[0], 1.0, 1e-12);
  EXPECT_NEAR(c[10], 1.0, 1e-12); // window [5, 15) misses sample 15
  EXPECT_NEAR(c[11], 1.0 + 10.0 / n / 2.0, 1e-12);
  EXPECT_NEAR(c[20], 1.0 + 10.0 / n / 2.0, 1e-12); // window [15, 25)
  EXPECT_NEAR(c[21], 1.0, 1e-12);
  EXPECT_TRUE(std::isnan(c[29])); // its window runs past the end
}

TEST(HingeSpec, ProblemsCarryPointers) {
  auto problems_of = [](const Json &spec) {
    try {
      load_config(spec, "");
    } catch (const SimError &e) {
      return e.problems();
    }
    return std::vector<Problem>{};
  };
  Json s = {{"preset", "hawkmoth-forward-2.1"}, {"disturbance", Json::object()}};
  auto p = problems_of(s);
  ASSERT_FALSE(p.empty());
  EXPECT_EQ(p[0].pointer, "/disturbance");
  s = hinge_spec();
  s["hinge"]["stiffness_factor"] = -1;
  p = problems_of(s);
  ASSERT_FALSE(p.empty());
  EXPECT_EQ(p[0].pointer, "/hinge/stiffness_factor");
  s = hinge_spec();
  s["hinge"]["coupling"] = "glued";
  p = problems_of(s);
  ASSERT_FALSE(p.empty());
  EXPECT_EQ(p[0].pointer, "/hinge/coupling");
  s = hinge_spec();
  s["disturbance"] = {{"start_cycle", 9}, {"cycles", 9}};
  p = problems_of(s);
  ASSERT_FALSE(p.empty());
  EXPECT_EQ(p[0].pointer, "/disturbance/cycles");
}

} // namespace
