// Validation of the flight dynamics on the quasi-steady model (engine/flight, docs/FLIGHT.md):
// seed 003's passive coefficients measured on its robotic flapper against the same cycle
// averages of the quasi-steady mean moth, seed 001's finding that the rigid wing's hover keeps
// an unstable oscillatory pair, and seed 000's forward-flight kinematics against the trim.
#include "validation/case_groups.hpp"

#include "flight/modes.hpp"
#include "flight/passive_coefficients.hpp"
#include "flight/stability.hpp"
#include "flight/trim.hpp"
#include "study/flight_run.hpp"

#include <string>

namespace wb::validation {

namespace {

FlightSetup setup_of(const std::string &preset) {
  return flight_setup(load_config({{"preset", preset}}, "."));
}

} // namespace

void flight_cases(std::vector<Case> &out) {
  {
    // seed 003 Figs. 9-10: the hovering mean moth translating and pitching (quasi-steady)
    CycleAverager avg(setup_of("hawkmoth-hover-pitch"), 1000);
    const PassiveCoefficients pc =
        measure_passive_coefficients(avg, avg.base_controls(), {-0.3, -0.2, -0.1, 0, 0.1, 0.2, 0.3},
                                     {-30, -20, -10, 0, 10, 20, 30}, {});
    const std::string setup = "seed 003 mean moth hovering (hawkmoth-hover-pitch kinematics, "
                              "body angle 35 deg), cycle-averaged, lines through J = -0.3..0.3";
    out.push_back({"003-passive-X_xdot", "passive translational damping X_xdot, " + setup,
                   "seed 003 Fig. 10Bii: 5.3 mN ms/mm (robotic flapper, Re 5500)", "N s/m", 5.3e-3,
                   pc.X_xdot_N_s_per_m, 0.15, Expect::kPass,
                   "15 %: a quasi-steady model against a dynamically scaled flapper, with Table 2 "
                   "kinematics partly garbled in the source and the rotation program chosen"});
    out.push_back({"003-passive-K_xdot_theta",
                   "pitch torque per backward velocity K_xdot_theta, " + setup,
                   "seed 003 Fig. 10Bi: 69.0 mN ms (M_u+ = 1.3)", "N s", 6.90e-5,
                   pc.K_xdot_theta_N_s, 0.15, Expect::kPass, "15 %: as for X_xdot"});
    out.push_back(
        {"003-passive-M_thetadot",
         "passive pitch damping M_thetadot about the centre of mass, pitch rates "
         "-30..30 deg per stroke, " +
             setup,
         "seed 003 eq. 19: 983 mm mN ms/rad (M+ = 0.22); its delay study uses 1329 (0.3)",
         "N m s/rad", 9.83e-7, pc.M_thetadot_N_m_s_per_rad, 0.15, Expect::kInformative,
         "the seed estimates the counter-torque of the stroke plane's translation by eq. "
         "19 on top of a flapper rotated about the wing base; rotating about the centre "
         "of mass includes it. The two values the seed uses, 983 and 1329, bracket ours"});
  }
  {
    // seed 001 §3: the rigid wing's hover equilibrium keeps an unstable oscillatory pair
    CycleAverager avg(setup_of("fruitfly-flexible-hover"), 1000);
    const TrimResult t = trim(avg, {});
    StabilityOptions o;
    o.step_study = {};
    o.lateral = false;
    const StabilityResult r = analyse_stability(avg, t.controls, o);
    int pairs = 0;
    for (const Mode &m : r.modes_longitudinal)
      pairs += m.kind == ModeKind::kUnstableOscillation;
    out.push_back({"001-rigid-unstable-pair",
                   "unstable oscillatory mode pairs of the fruit fly's longitudinal hover "
                   "(rigid wing, prescribed feathering, trimmed Z, beta, zeta_phi)",
                   "seed 001 §3.2, Fig. 1: the rigid wing keeps an unstable oscillatory pair",
                   "pairs", 1, t.trimmed ? static_cast<double>(pairs) : -1.0, 0, Expect::kPass,
                   "exact: one pair, the classic hover result (Sun & Xiong 2005); seed 001's "
                   "flexible wing, which removes it, needs the CFD of issue 7"});
    out.push_back({"001-rigid-X_u", "horizontal velocity damping X_u/m of the same trim",
                   "seed 001 §3.2: rigid wing X_u = -19.0 (units as printed, flexible -120.3)",
                   "1/s", -19.0, r.longitudinal[0] / r.mass_kg, 0.5, Expect::kInformative,
                   "the seed prints no units for X_u; its 2D CFD strip and our quasi-steady 3D "
                   "wing differ, and seed 001's I_yy (5.1e-9 kg m^2 as printed) looks 1000 times "
                   "too large"});
  }
  {
    // seed 000 Table I: stroke-plane angle and amplitude of the hawkmoth in forward flight,
    // against the quasi-steady trim at the seed's body angle (controls amplitude, stroke
    // plane, offset)
    const char *speeds[] = {"0.9", "2.1", "2.9", "3.8", "5.0"};
    const double plane[] = {23.3, 37.6, 44.4, 52.7, 56.4};
    const double amp[] = {52.75, 49.75, 48.55, 51.35, 51.95};
    for (int i = 0; i < 5; ++i) {
      CycleAverager avg(setup_of(std::string("hawkmoth-forward-") + speeds[i]), 400);
      const TrimResult t = trim(avg, {});
      const double chi = t.controls[static_cast<int>(Control::kBodyAngle)];
      const double beta_h = (t.controls[static_cast<int>(Control::kStrokePlane)] - chi) * kRadToDeg;
      const std::string v = speeds[i];
      out.push_back({"000-trim-stroke-plane-" + v,
                     "quasi-steady trimmed stroke-plane angle (to the horizontal) at " + v +
                         " m/s, seed 000 body angle",
                     "seed 000 Table I", "deg", plane[i], t.trimmed ? beta_h : 0, 0.15,
                     Expect::kInformative,
                     "the trim balances weight, thrust and pitch moment with the quasi-steady "
                     "forces; the moth's own kinematics need not be a trim of this model"});
      out.push_back(
          {"000-trim-amplitude-" + v,
           "quasi-steady trimmed stroke amplitude (half peak to peak) at " + v + " m/s",
           "seed 000 Table I (first cosine coefficient of phi)", "deg", amp[i],
           t.trimmed ? t.controls[static_cast<int>(Control::kStrokeAmplitude)] * kRadToDeg : 0,
           0.15, Expect::kInformative, "as for the stroke-plane angle"});
    }
  }
}

} // namespace wb::validation
