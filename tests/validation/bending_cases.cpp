// Seed 002 spanwise bending of the blowfly wing (structure/bending_analysis.hpp,
// docs/BENDING.md): the blowfly-lehmann preset with the settings of the other seed 002 rows
// in cases.cpp (local stream at the axis, the seed's material added-mass form, the converged
// momentum-theory downwash), the seed's logistic stiffness fit and eps = 0.8.
#include "validation/case_groups.hpp"

#include "structure/bending_analysis.hpp"
#include "study/run.hpp"
#include "study/spec.hpp"

#include <cmath>
#include <stdexcept>

namespace wb::validation {

namespace {

struct Blowfly {
  RunConfig cfg;
  BendingResult bending;
};

// The preset's kinematics and aerodynamics, with the induced velocity run_quasi_steady
// converges to (its direction opposite to the cycle-mean force of both wings, as in run.cpp).
Blowfly blowfly_bending(const std::vector<std::string> &sets = {}) {
  Blowfly b{load_config({{"preset", "blowfly-lehmann"}}, ".", sets), {}};
  BodyMotion body = b.cfg.body;
  if (b.cfg.induced_velocity) {
    const RunResult run = run_quasi_steady(b.cfg);
    if (run.status != RunStatus::kSucceeded)
      throw std::runtime_error("blowfly run failed: " + run.error);
    const Vec3 F(run.summary["horizontal_force_mean_N"].get<double>(),
                 run.summary["side_force_mean_N"].get<double>(),
                 run.summary["vertical_force_mean_N"].get<double>());
    body.wind_m_s += -run.summary["induced_velocity_m_s"].get<double>() * F.normalized();
  }
  const WingMotion motion(b.cfg.angles, body, b.cfg.insect.body.hinge_right_m);
  BendingOptions opt;
  opt.steps_per_cycle = b.cfg.sim.steps_per_cycle;
  b.bending =
      analyze_spanwise_bending(b.cfg.insect.wing, motion, b.cfg.aero, b.cfg.frequency_hz, opt);
  if (b.bending.status != BendingStatus::kSucceeded)
    throw std::runtime_error("blowfly bending analysis failed: " + b.bending.error);
  return b;
}

// a profile value of one bin, blade j
double at(const SpanwiseProfiles &p, const std::vector<Real> &q, int bin, std::size_t j) {
  return q[static_cast<std::size_t>(bin) * p.blades() + j];
}
// the mean over blades [j0, j1) of one bin
double blade_mean(const SpanwiseProfiles &p, const std::vector<Real> &q, int bin, std::size_t j0,
                  std::size_t j1) {
  double s = 0;
  for (std::size_t j = j0; j < j1; ++j)
    s += at(p, q, bin, j);
  return s / static_cast<double>(j1 - j0);
}

} // namespace

void bending_cases(std::vector<Case> &out) {
  const Blowfly fly = blowfly_bending();
  const BendingSummary &s = fly.bending.summary;
  const SpanwiseProfiles &p = fly.bending.profiles;
  const Wing &wing = fly.cfg.insect.wing;
  const char *res = "seed 002 Results, Local bending moments";
  const char *tipsrc = "seed 002 Results, Wing tip deflection, EPE and SED";
  const char *disc = "seed 002 Discussion, Energy storage and elasticity";

  // --- inputs of eqs. 2-3 ----------------------------------------------------------------------
  const std::vector<Real> h = blade_thickness_from_mass_m(wing);
  const std::string hnote = "1 %: the paper's thickness table follows from its blade masses and "
                            "areas with chitin at 1200 kg/m^3 (three printed digits)";
  out.push_back({"002-bend-h-root", "root blade thickness m / (1200 kg/m^3 c w)",
                 "seed 002 Methods, EPE and SED (42.8 um)", "um", 42.8, h.front() * 1e6, 0.01,
                 Expect::kPass, hnote});
  out.push_back({"002-bend-h-tip", "tip blade thickness m / (1200 kg/m^3 c w)",
                 "seed 002 Methods, EPE and SED (3.00 um)", "um", 3.00, h.back() * 1e6, 0.01,
                 Expect::kPass, hnote});
  const SpanwiseStiffness ei = SpanwiseStiffness::calliphora_seed002();
  out.push_back({"002-bend-EI-root", "logistic EI fit at the root blade (r = 0.47 mm)",
                 "seed 002 Results (root: about 33.1 nN m^2), Fig. 4I fit", "nN m^2", 33.1,
                 ei.ei_Nm2(wing.blades.front().r_m) * 1e9, 0.02, Expect::kPass,
                 "2 %: the fit's plateau against the measured root mean (R^2 = 0.96); catches a "
                 "mistyped 33.0, 1.70 or 4.10"});
  out.push_back({"002-bend-EI-distal", "logistic EI fit at the outermost measuring point 7.30 mm",
                 "seed 002 Results (distal local stiffness 0.64-2.29 nN m^2)", "nN m^2", 0.64,
                 ei.ei_Nm2(7.30e-3) * 1e9, 0.25, Expect::kInformative,
                 "the fit falls below the lowest measured distal value (0.14 against 0.64 nN m^2), "
                 "which makes the outer blades more compliant than measured"});
  out.push_back({"002-bend-EIcomb-4.8mm",
                 "combined stiffness EI(0->4.8 mm) a point load would measure on the fitted beam "
                 "(eq. A9 inverted)",
                 "seed 002 Results (combined EI saturates at 124 nN m^2 near 4.8 mm)", "nN m^2",
                 124, combined_ei_Nm2(ei, 4.8e-3) * 1e9, 0.25, Expect::kInformative,
                 "a cantilever's combined stiffness cannot exceed its largest local stiffness "
                 "(33 nN m^2): the paper's combined (Fig. 4H) and local (Fig. 4I) values are not "
                 "one beam; the analysis uses the local fit"});

  // --- loads and moments ------------------------------------------------------------------------
  out.push_back({"002-bend-Fin-peak", "peak normal inertial load of one wing, sum of -m a . e_n",
                 "seed 002 Results (maximum F_i,n = 1.92 mN)", "mN", 1.92,
                 s.peak_normal_inertial_force_N * 1e3, 0.05, Expect::kPass,
                 "5 %: a consistency check, not an independent one: the preset's reversal duration "
                 "was chosen so that eq. A2 gives the paper's 1.92 mN peak, and at the reversal "
                 "the wing is near vertical, so the normal load is that peak"});
  out.push_back({"002-bend-Fan-peak", "peak normal aerodynamic load of one wing (A6, incl. A5)",
                 "seed 002 Results (maximum F_a,n = 0.86 mN)", "mN", 0.86,
                 s.peak_normal_aero_force_N * 1e3, 0.15, Expect::kKnownDeviation,
                 "about twice the paper's: the peak comes from the added mass of the "
                 "three-quarter-chord material "
                 "acceleration during the rotation at the end of each half stroke, which Walker's "
                 "corrected USBE model evidently makes smaller (row 002-Facc-meanabs); the test "
                 "asserts nothing more, and the moments it feeds are rows 002-bend-M-*"});
  const std::string mnote =
      "15 % (the tolerance of the forces the moment integrates, rows 002-Fz-*): the mean over "
      "the paper's time bin 0-0.1 cycle, the reading under which its own bin forces (87.9 and "
      "49.4 uN per blade) give 5.8 uN m; the peak at the reversal is about twice that";
  out.push_back({"002-bend-M-accel-down",
                 "root bending moment, downstroke acceleration (mean over 0-0.1 cycle)", res,
                 "uN m", 5.81, s.root_moment_accel_down_Nm * 1e6, 0.15, Expect::kPass, mnote});
  out.push_back({"002-bend-M-accel-up",
                 "root bending moment, upstroke acceleration (mean over 0.5-0.6 cycle)", res,
                 "uN m", -4.71, s.root_moment_accel_up_Nm * 1e6, 0.15, Expect::kInformative,
                 "the smaller upstroke angle of attack (20 deg) projects less of the stroke "
                 "inertia on the normal"});
  const std::string decel =
      "at the end of a half stroke the aerodynamic and inertial moments act in opposite "
      "directions and nearly cancel (seed 002 says so); the bin mean is a small difference of "
      "two large terms and follows the rotation timing and the added-mass peak, which the paper "
      "shows only as figures";
  out.push_back({"002-bend-M-decel-down",
                 "root bending moment, downstroke deceleration (mean over 0.4-0.5 cycle)", res,
                 "uN m", 3.41, s.root_moment_decel_down_Nm * 1e6, 0.15, Expect::kInformative,
                 decel});
  out.push_back({"002-bend-M-decel-up",
                 "root bending moment, upstroke deceleration (mean over 0.9-1.0 cycle)", res,
                 "uN m", -2.84, s.root_moment_decel_up_Nm * 1e6, 0.15, Expect::kInformative,
                 decel});

  // --- deflection -------------------------------------------------------------------------------
  const std::string tnote =
      "15 %: the deflection is linear in the loads (15 % on the forces) and the angle "
      "atan(delta_tip / R) less than linear; seed 002's eq. A11 sum over its nine 0.936 mm "
      "blades with the local logistic EI (the sum depends on the blade width: docs/BENDING.md)";
  out.push_back({"002-bend-tip-down", "maximum tip deflection angle, downstroke (dorsal reversal)",
                 tipsrc, "deg", 46.2, s.max_tip_deflection_down_deg, 0.15, Expect::kPass, tnote});
  out.push_back({"002-bend-tip-up", "maximum tip deflection angle, upstroke (ventral reversal)",
                 tipsrc, "deg", 43.4, s.max_tip_deflection_up_deg, 0.15, Expect::kPass, tnote});
  const std::string bnote = "the same loads on an Euler-Bernoulli beam with the logistic EI, "
                            "curvature integrated twice: each blade bends under its full local "
                            "moment instead of an end load, so the tip goes further";
  out.push_back({"002-bend-tipbeam-down",
                 "maximum tip deflection angle, downstroke, moment-area beam", tipsrc, "deg", 46.2,
                 s.max_tip_deflection_beam_down_deg, 0.15, Expect::kInformative, bnote});
  out.push_back({"002-bend-tipbeam-up", "maximum tip deflection angle, upstroke, moment-area beam",
                 tipsrc, "deg", 43.4, s.max_tip_deflection_beam_up_deg, 0.15, Expect::kInformative,
                 bnote});
  const std::size_t nb = p.blades();
  out.push_back({"002-bend-delta-root",
                 "local deflection of the root blade, mean over 0-0.1 cycle (eq. A10)", tipsrc,
                 "um", 61.7, at(p, p.blade_deflection_m, 0, 0) * 1e6, 0.15, Expect::kInformative,
                 "linear in the bin-mean root moment, itself low (002-bend-M-accel-down); the "
                 "paper does not say where along the blade it takes EI and M"});
  out.push_back({"002-bend-delta-distal",
                 "local deflection of the blade at 7.02 mm, mean over 0-0.1 cycle (eq. A10)",
                 tipsrc, "um", 84.7, at(p, p.blade_deflection_m, 0, nb - 2) * 1e6, 0.15,
                 Expect::kInformative,
                 "the paper names no blade ('a blade near the wing tip'); the logistic fit's "
                 "distal EI is below the measured values (row 002-bend-EI-distal)"});

  // --- energy -----------------------------------------------------------------------------------
  const std::string enote =
      "30 %: EPE is quadratic in the loads, so the forces' 15 % becomes (1.15)^2 - 1 = 32 %; "
      "eq. 2 summed over the paper's nine blades (it depends on the blade width: "
      "docs/BENDING.md)";
  out.push_back({"002-bend-EPE-max-down", "maximum elastic potential energy, downstroke", disc,
                 "uJ", 2.30, s.max_epe_down_J * 1e6, 0.30, Expect::kPass, enote});
  out.push_back({"002-bend-EPE-max-up", "maximum elastic potential energy, upstroke", disc, "uJ",
                 1.89, s.max_epe_up_J * 1e6, 0.30, Expect::kPass, enote});
  out.push_back({"002-bend-EPE-mean-down", "mean elastic potential energy over the downstroke",
                 tipsrc, "uJ", 0.27, s.mean_epe_down_J * 1e6, 0.30, Expect::kPass, enote});
  out.push_back({"002-bend-EPE-mean-up", "mean elastic potential energy over the upstroke", tipsrc,
                 "uJ", 0.18, s.mean_epe_up_J * 1e6, 0.30, Expect::kPass, enote});
  out.push_back({"002-bend-EPE-mean", "mean elastic potential energy over the cycle", disc, "nJ",
                 228, s.mean_epe_J * 1e9, 0.30, Expect::kPass, enote});
  out.push_back({"002-bend-EPE-end-down",
                 "elastic potential energy at the end of the downstroke (mean over 0.4-0.5)", disc,
                 "uJ", 0.64, s.epe_decel_down_J * 1e6, 0.30, Expect::kInformative, ""});
  out.push_back({"002-bend-EPE-end-up",
                 "elastic potential energy at the end of the upstroke (mean over 0.9-1.0)", disc,
                 "uJ", 0.43, s.epe_decel_up_J * 1e6, 0.30, Expect::kInformative, ""});
  out.push_back({"002-bend-EPE-blade", "largest local EPE of a blade, mean over 0-0.1 cycle",
                 tipsrc, "uJ", 0.19, at(p, p.epe_J, 0, 0) * 1e6, 0.30, Expect::kInformative,
                 "the root blade, as in the paper's Fig. 7F"});
  out.push_back({"002-bend-SED-accel",
                 "strain energy density of the bin-mean moment, mean of blades 1-8, 0-0.1 cycle",
                 tipsrc, "kJ/m^3", 6.92,
                 blade_mean(p, p.sed_of_mean_moment_J_m3, 0, 0, nb - 1) * 1e-3, 0.30,
                 Expect::kInformative,
                 "eq. 3 of the bin-mean moment (the mean of eq. 3 over the bin is larger, "
                 "profiles.sed_J_m3); the fit's compliant outer blades raise the distal values"});
  out.push_back({"002-bend-SED-decel",
                 "strain energy density of the bin-mean moment, mean of blades 1-8, 0.4-0.5 cycle",
                 tipsrc, "kJ/m^3", 2.81,
                 blade_mean(p, p.sed_of_mean_moment_J_m3, 4, 0, nb - 1) * 1e-3, 0.30,
                 Expect::kInformative, "as 002-bend-SED-accel"});

  // --- power -------------------------------------------------------------------------------------
  out.push_back({"002-bend-Pdef", "mean wing deformation power eps <EPE> f, eps = 0.8", disc, "uW",
                 27.3, s.deformation_power_W * 1e6, 0.30, Expect::kPass,
                 "30 %: linear in the mean EPE (quadratic in the loads); the paper's own product "
                 "0.8 x 228 nJ x 150 Hz"});
  out.push_back({"002-bend-Ploss", "unrecovered elastic power (1 - eps) <EPE> f", disc, "uW", 6.83,
                 s.elastic_loss_power_W * 1e6, 0.30, Expect::kInformative,
                 "follows from 002-bend-Pdef"});
  const std::string pinote =
      "15 %: mean |A13| over the half stroke, i.e. the kinetic energy the wing gains in the first "
      "half of a half stroke over that quarter cycle (the paper's 0.74-0.76 uJ over 1.67 ms)";
  out.push_back({"002-bend-Pacc-down", "inertial power, downstroke (eq. A13, one wing)", disc, "mW",
                 0.47, s.inertial_power_down_W * 1e3, 0.15, Expect::kPass, pinote});
  out.push_back({"002-bend-Pacc-up", "inertial power, upstroke (eq. A13, one wing)", disc, "mW",
                 0.46, s.inertial_power_up_W * 1e3, 0.15, Expect::kPass, pinote});
  out.push_back(
      {"002-bend-Paero-down", "aerodynamic power, downstroke (eq. A14, one wing)", disc, "mW", 1.58,
       s.aero_power_down_W * 1e3, 0.15, Expect::kInformative,
       "horizontal blade forces times phi' r; the hinge-moment power is row 002-Pa-down"});
  out.push_back({"002-bend-Paero-up", "aerodynamic power, upstroke (eq. A14, one wing)", disc, "mW",
                 0.81, s.aero_power_up_W * 1e3, 0.15, Expect::kInformative,
                 "horizontal blade forces times phi' r; the hinge-moment power is row 002-Pa-up"});
  out.push_back({"002-bend-Pdef-over-Pacc", "deformation power over inertial power", disc, "%", 5.9,
                 s.deformation_over_inertial_power * 100, 0.30, Expect::kInformative, ""});
  out.push_back({"002-bend-Pdef-over-Paero", "deformation power over aerodynamic power", disc, "%",
                 2.3, s.deformation_over_aero_power * 100, 0.30, Expect::kInformative, ""});

  // --- Magnus (A8), computed but left out of the load as in the paper; without the downwash,
  // which raises the relative speed at the reversals (rows 002-Fmn-meanabs*) ---------------------
  const Blowfly mg = blowfly_bending({"/aero/magnus=true", "/aero/induced_velocity=none"});
  const SpanwiseProfiles &pm = mg.bending.profiles;
  const std::string mgnote = "/aero/magnus=true, /aero/induced_velocity=none; the sign pattern "
                             "(ventral early, dorsal late in the downstroke) is the paper's";
  out.push_back({"002-bend-Fmn-accel",
                 "normal Magnus force per blade, mean of the 9 blades over 0-0.1 cycle (A8)", res,
                 "uN", -8.06, blade_mean(pm, pm.normal_magnus_force_N, 0, 0, nb) * 1e6, 0.30,
                 Expect::kInformative, mgnote});
  out.push_back({"002-bend-Fmn-decel",
                 "normal Magnus force per blade, mean of the 9 blades over 0.4-0.5 cycle (A8)", res,
                 "uN", 8.65, blade_mean(pm, pm.normal_magnus_force_N, 4, 0, nb) * 1e6, 0.30,
                 Expect::kInformative, mgnote});
}

} // namespace wb::validation
