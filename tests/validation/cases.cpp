#include "validation/cases.hpp"
#include "validation/case_groups.hpp"

#include "aero/coefficients.hpp"
#include "energetics/power.hpp"
#include "study/run.hpp"
#include "study/spec.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace wb::validation {

double Case::relative_error() const { return (measured - reference) / std::abs(reference); }
bool Case::passed() const {
  if (at_most)
    return std::isfinite(measured) && measured <= reference;
  return std::isfinite(measured) && std::abs(relative_error()) <= tolerance;
}

namespace {

RunResult run_preset(const std::string &id, const std::vector<std::string> &sets = {}) {
  const RunConfig cfg = load_config({{"preset", id}}, ".", sets);
  RunResult r = run_quasi_steady(cfg);
  if (r.status != RunStatus::kSucceeded)
    throw std::runtime_error("validation run " + id + " failed: " + r.error);
  return r;
}

double mean_abs(const std::vector<double> &v) {
  double s = 0;
  for (double x : v)
    s += std::abs(x);
  return s / static_cast<double>(v.size());
}

double half_mean(const std::vector<double> &v, bool first) {
  const std::size_t h = v.size() / 2;
  double s = 0;
  for (std::size_t i = first ? 0 : h; i < (first ? h : v.size()); ++i)
    s += v[i];
  return s / static_cast<double>(first ? h : v.size() - h);
}

void table_s1(std::vector<Case> &out) {
  // seed 004 Table S1: u_tip = 2 Phi n R, Re = u_tip c_m / nu, Re_inf = (u_tip + u_inf) c_m / nu
  struct Row {
    const char *id;
    double u_tip, re, re_inf;
  };
  const Row rows[] = {
      {"drosophila", 2.35, 114, 137}, {"musca", 5.14, 743, 892}, {"calliphora", 6.90, 1352, 1623}};
  for (const Row &r : rows) {
    const RunResult res =
        run_preset(std::string(r.id) + "-engels", {"/simulation/steps_per_cycle=200"});
    const std::string src = "seed 004 Table S1";
    const std::string note =
        "1.5 %: the table rounds u_tip to 3 digits and its Drosophila Re values "
        "sit about 1.3 % above u_tip c_m / nu recomputed from its own columns";
    out.push_back({std::string("S1-utip-") + r.id,
                   std::string("mean wing-tip velocity 2 Phi n R, ") + r.id, src, "m/s", r.u_tip,
                   res.summary["tip_velocity_mean_m_s"].get<double>(), 0.015, Expect::kPass, note});
    out.push_back({std::string("S1-Re-") + r.id,
                   std::string("hover Reynolds number u_tip c_m / nu, ") + r.id, src, "-", r.re,
                   res.summary["reynolds_number"].get<double>(), 0.015, Expect::kPass, note});
    out.push_back({std::string("S1-Reinf-") + r.id,
                   std::string("cruise Reynolds number (u_tip + u_inf) c_m / nu (eq. S1), ") + r.id,
                   src, "-", r.re_inf, res.summary["reynolds_number_cruise"].get<double>(), 0.015,
                   Expect::kPass, note});
  }
}

void keta(std::vector<Case> &out) {
  out.push_back({"000-keta", "feathering hinge stiffness from the Combes-Daniel fit, c_m = 18.6 mm",
                 "seed 000 §II C", "N m", 2.83e-4, combes_daniel_k_eta_Nm(0.0186), 0.01,
                 Expect::kPass, "1 %: the paper prints three digits"});
}

void coefficients(std::vector<Case> &out) {
  const auto k = TranslationalCoefficients::dickinson1999();
  // peak of C_L over 0..90 deg
  double best = -1, at = 0;
  for (int i = 0; i <= 9000; ++i) {
    const double a = deg(i * 0.01);
    if (k.lift(a) > best) {
      best = k.lift(a);
      at = i * 0.01;
    }
  }
  const char *src = "Dickinson, Lehmann & Sane 1999, Science 284:1954, Fig. 3 fits";
  out.push_back({"DLS99-CLmax", "peak translational lift coefficient C_L (0.225 + 1.58)", src, "-",
                 1.805, best, 0.001, Expect::kPass,
                 "the fit's own maximum: catches a mistyped 0.225 or 1.58"});
  out.push_back({"DLS99-CLmax-alpha", "angle of attack of the C_L peak, (90 + 7.20) / 2.13", src,
                 "deg", (90 + 7.20) / 2.13, at, 0.002, Expect::kPass,
                 "catches a mistyped 2.13 or 7.20"});
  out.push_back({"DLS99-CL45", "C_L at 45 deg", src, "-",
                 0.225 + 1.58 * std::sin(deg(2.13 * 45 - 7.20)), k.lift(deg(45)), 1e-9,
                 Expect::kPass, "formula value"});
  out.push_back({"DLS99-CD0", "C_D at 0 deg, 1.92 - 1.55 cos(-9.82 deg)", src, "-",
                 1.92 - 1.55 * std::cos(deg(-9.82)), k.drag(0), 1e-9, Expect::kPass,
                 "formula value"});
  out.push_back({"DLS99-CD90", "C_D at 90 deg, 1.92 - 1.55 cos(2.04 x 90 - 9.82 deg)", src, "-",
                 1.92 - 1.55 * std::cos(deg(2.04 * 90 - 9.82)), k.drag(deg(90)), 1e-9,
                 Expect::kPass, "formula value"});
  out.push_back({"SD02-Crot",
                 "rotational force coefficient pi (3/4 - x0_hat), axis at the quarter chord",
                 "Sane & Dickinson 2002, J. Exp. Biol. 205:1087 (measured 1.55)", "-", 1.55,
                 rotational_coefficient(RotationalModel::kTheory, 0.25), 0.02, Expect::kPass,
                 "2 %: thin-airfoil theory (1.571) against the measured value"});
}

void blowfly(std::vector<Case> &out) {
  const RunResult a = run_preset("blowfly-lehmann");
  const RunResult le = run_preset("blowfly-lehmann", {"/insect/wing/planform/axis_over_chord=0"});
  // the Magnus rows need the term on (seed 002 leaves it out of the forces)
  const RunResult mg = run_preset("blowfly-lehmann", {"/aero/magnus=true"});
  const double fa = a.summary["vertical_force_mean_N"].get<double>() * 1e6;
  const double fle = le.summary["vertical_force_mean_N"].get<double>() * 1e6;
  const char *src = "seed 002 Methods, Wing kinematics";
  const std::string why =
      "15 % (the issue's tolerance): the paper's USBE code and the exact shape of its rotation "
      "and reversal profiles (Fig. 2 only) are not available; the preset's momentum-theory induced "
      "velocity is a model choice, see the discussion above";
  out.push_back({"002-Fz-axis0286", "blowfly mean vertical force of two wings, axis 0.286 c", src,
                 "uN", 596, fa, 0.15, Expect::kPass, why});
  out.push_back({"002-Fz-axisLE",
                 "blowfly mean vertical force of two wings, axis at the leading edge", src, "uN",
                 734, fle, 0.15, Expect::kPass, why});
  out.push_back({"002-Fz-ratio",
                 "vertical force gain from moving the axis to the leading edge (734 / 596)", src,
                 "-", 734.0 / 596.0, fle / fa, 0.05, Expect::kPass,
                 "5 %: the axis effect, which the model carries through the added mass of the "
                 "three-quarter-chord point"});
  out.push_back({"002-Fih-peak", "blowfly peak horizontal translational inertia, eq. A2 (one wing)",
                 "seed 002 Results (F_i,h* = 1.92 mN)", "mN", 1.92,
                 a.summary["peak_horizontal_translational_inertia_N"].get<double>() * 1e3, 0.15,
                 Expect::kPass,
                 "consistency check: seed 002 gives no stroke-reversal duration; the preset's "
                 "0.10 cycle was chosen as the value for which eq. A2 with the blade masses "
                 "gives this peak"});
  const auto &c = a.series;
  out.push_back(
      {"002-Fan-meanabs",
       "blowfly mean abs. aerodynamic force normal to the wing incl. added mass (one wing)",
       "seed 002 Results (474 uN)", "uN", 474,
       mean_abs(c.column("right_normal_aero_force_N")) * 1e6, 0.15, Expect::kInformative, ""});
  out.push_back({"002-Fmn-meanabs", "blowfly mean abs. Magnus force normal to the wing (one wing)",
                 "seed 002 Results (56.8 uN)", "uN", 56.8,
                 mean_abs(mg.series.column("right_normal_magnus_force_N")) * 1e6, 0.15,
                 Expect::kInformative,
                 "Magnus on (eq. A1); the model's Magnus force uses the speed relative to the air, "
                 "so the downwash raises it at the reversals (without it: the no-induced rows)"});
  out.push_back({"002-Fin-meanabs",
                 "blowfly mean abs. inertial force normal to the wing (one wing)",
                 "seed 002 Results (235 uN)", "uN", 235,
                 mean_abs(c.column("right_normal_inertial_force_N")) * 1e6, 0.15,
                 Expect::kInformative, "full rigid-body inertia (seed 002 keeps the A2-A4 terms)"});
  out.push_back({"002-Facc-meanabs",
                 "blowfly mean abs. added-mass force normal to the wing (one wing)",
                 "seed 002 Results (166 uN)", "uN", 166,
                 mean_abs(c.column("right_normal_added_mass_force_N")) * 1e6, 0.15,
                 Expect::kInformative, "the term the paper's model evidently makes smaller"});
  out.push_back({"002-Pa-down", "blowfly mean aerodynamic power over the downstroke (one wing)",
                 "seed 002 Discussion (1.58 mW)", "mW", 1.58,
                 half_mean(c.column("aero_power_W"), true) / 2 * 1e3, 0.15, Expect::kInformative,
                 "power of the aerodynamic force about the hinge"});
  out.push_back({"002-Pa-up", "blowfly mean aerodynamic power over the upstroke (one wing)",
                 "seed 002 Discussion (0.81 mW)", "mW", 0.81,
                 half_mean(c.column("aero_power_W"), false) / 2 * 1e3, 0.15, Expect::kInformative,
                 "power of the aerodynamic force about the hinge"});
}

// How the blowfly vertical force depends on the readings the paper leaves open (informative).
void blowfly_sensitivity(std::vector<Case> &out) {
  struct Variant {
    const char *id, *what;
    std::vector<std::string> sets;
  };
  const Variant vs[] = {
      {"002-Fz-noInduced",
       "blowfly Fz, coefficients alone (no induced velocity)",
       {"/aero/induced_velocity=none"}},
      {"002-FzLE-noInduced",
       "blowfly Fz, axis at the leading edge, no induced velocity (734 uN)",
       {"/aero/induced_velocity=none", "/insect/wing/planform/axis_over_chord=0"}},
      {"002-Fz-noAM", "blowfly Fz, added mass off", {"/aero/added_mass=false"}},
      {"002-Fz-AMrate",
       "blowfly Fz, added mass from d(w.e_n)/dt (Sane & Dickinson 2001 form)",
       {"/aero/added_mass_acceleration=normal_velocity_rate"}},
      {"002-Fz-stream34",
       "blowfly Fz, Walker local stream at 3/4 chord, no separate rotational term",
       {"/aero/stream_point=three_quarter_chord", "/aero/rotational=off"}},
      {"002-Fz-sinusoid",
       "blowfly Fz, sinusoidal stroke (reversal 0.5 cycle)",
       {"/kinematics/phi/reversal_cycle=0.5"}},
      {"002-Fz-aoaVertical",
       "blowfly Fz, 40 / 20 deg read from the vertical (50 / 70 deg angle of attack)",
       {"/kinematics/eta/aoa_downstroke_deg=50", "/kinematics/eta/aoa_upstroke_deg=70"}},
  };
  for (const auto &v : vs) {
    const RunResult r = run_preset("blowfly-lehmann", v.sets);
    const bool le = std::string(v.id).find("LE") != std::string::npos;
    out.push_back({v.id, v.what, le ? "seed 002 Methods (734 uN)" : "seed 002 Methods (596 uN)",
                   "uN", le ? 734.0 : 596.0, r.summary["vertical_force_mean_N"].get<double>() * 1e6,
                   0.15, Expect::kInformative, ""});
  }
  const RunResult ni = run_preset("blowfly-lehmann", {"/aero/induced_velocity=none"});
  const RunResult nim =
      run_preset("blowfly-lehmann", {"/aero/induced_velocity=none", "/aero/magnus=true"});
  out.push_back({"002-Pa-down-noInduced",
                 "blowfly downstroke aerodynamic power (one wing), no induced velocity",
                 "seed 002 Discussion (1.58 mW)", "mW", 1.58,
                 half_mean(ni.series.column("aero_power_W"), true) / 2 * 1e3, 0.15,
                 Expect::kInformative, ""});
  out.push_back({"002-Pa-up-noInduced",
                 "blowfly upstroke aerodynamic power (one wing), no induced velocity",
                 "seed 002 Discussion (0.81 mW)", "mW", 0.81,
                 half_mean(ni.series.column("aero_power_W"), false) / 2 * 1e3, 0.15,
                 Expect::kInformative, ""});
  out.push_back(
      {"002-Fmn-meanabs-noInduced",
       "blowfly mean abs. Magnus force normal to the wing (one wing), no induced velocity",
       "seed 002 Results (56.8 uN)", "uN", 56.8,
       mean_abs(nim.series.column("right_normal_magnus_force_N")) * 1e6, 0.15, Expect::kInformative,
       ""});
  out.push_back({"002-Fan-meanabs-noInduced",
                 "blowfly mean abs. aerodynamic normal force (one wing), no induced velocity",
                 "seed 002 Results (474 uN)", "uN", 474,
                 mean_abs(ni.series.column("right_normal_aero_force_N")) * 1e6, 0.15,
                 Expect::kInformative, ""});
  const RunResult r = run_preset("blowfly-lehmann", {"/kinematics/eta/aoa_downstroke_deg=50",
                                                     "/kinematics/eta/aoa_upstroke_deg=70"});
  out.push_back({"002-Pa-down-aoaVertical",
                 "blowfly downstroke aerodynamic power (one wing) with the 50 / 70 deg reading",
                 "seed 002 Discussion (1.58 mW)", "mW", 1.58,
                 half_mean(r.series.column("aero_power_W"), true) / 2 * 1e3, 0.15,
                 Expect::kInformative,
                 "the vertical reading fits the force but not the power: it makes the upstroke the "
                 "costlier half"});
  out.push_back({"002-Pa-up-aoaVertical",
                 "blowfly upstroke aerodynamic power (one wing) with the 50 / 70 deg reading",
                 "seed 002 Discussion (0.81 mW)", "mW", 0.81,
                 half_mean(r.series.column("aero_power_W"), false) / 2 * 1e3, 0.15,
                 Expect::kInformative, ""});
}

} // namespace

std::vector<Case> run_all() {
  std::vector<Case> out;
  table_s1(out);
  keta(out);
  coefficients(out);
  blowfly(out);
  blowfly_sensitivity(out);
  hinge_cases(out);
  bending_cases(out);
  beam_cases(out);
  control_cases(out);
  flight_cases(out);
  cfd_cases(out);
  return out;
}

} // namespace wb::validation
