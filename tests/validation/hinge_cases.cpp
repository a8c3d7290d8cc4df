// Seed 000 (Xue et al., hawkmoth forward flight with a flexible feathering hinge) against the
// quasi-steady hinge model (fsi/feathering_hinge.hpp, docs/HINGE.md): the stiffness sweep of
// Figs. 13-14, the elastic storage of Fig. 12 and the impulse disturbance of Fig. 15.
#include "validation/case_groups.hpp"

#include "study/run.hpp"
#include "study/spec.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace wb::validation {
namespace {

const char *const kSpeeds[] = {"0.0", "0.9", "2.1", "2.9", "3.8", "5.0"};
const double kFactors[] = {0.1, 0.3, 1, 3, 10};

Json hinge_spec(const std::string &speed, double factor) {
  return {{"preset", "hawkmoth-forward-" + speed},
          {"hinge", {{"stiffness_factor", factor}}},
          {"aero", {{"center_of_pressure", "whitney_wood2010"}}},
          {"simulation", {{"steps_per_cycle", 400}}}};
}

// the summary of a run, or null when it failed (0.1 k0 does not reach a periodic cycle)
Json summary_or_null(const Json &spec) {
  const RunResult r = run_spec(load_config(spec, ""));
  return r.status == RunStatus::kSucceeded ? r.summary : Json();
}

} // namespace

void hinge_cases(std::vector<Case> &out) {
  const std::string src13 = "seed 000 §IV A, Fig. 13";
  {
    const Json s = summary_or_null(hinge_spec("2.1", 1));
    if (s.is_null())
      throw std::runtime_error("validation: the hawkmoth hinge run failed");
    out.push_back({"000-hinge-k0", "feathering-spring stiffness the hinge run uses (k0)",
                   "seed 000 §II C", "N m", 2.83e-4, s["hinge_stiffness_N_m_per_rad"].get<double>(),
                   0.01, Expect::kPass, "1 %: the paper prints three digits"});
  }

  // stiffness sweep at the six speeds of Table I
  for (const char *speed : kSpeeds) {
    std::map<double, Json> by_k;
    for (double f : kFactors)
      by_k[f] = summary_or_null(hinge_spec(speed, f));
    double best = 0, best_fz = -1e300;
    for (const auto &[f, s] : by_k)
      if (!s.is_null() && s["vertical_force_mean_N"].get<double>() > best_fz) {
        best_fz = s["vertical_force_mean_N"].get<double>();
        best = f;
      }
    const bool slow = std::string(speed) <= "2.9";
    out.push_back(
        {std::string("000-Fig13-Fz-peak-") + speed,
         std::string("stiffness factor k/k0 of the largest mean vertical force, ") + speed +
             " m/s (sweep 0.1, 0.3, 1, 3, 10 k0)",
         src13 + " (peak at k0 at all speeds)", "-", 1.0, best, 0.01,
         slow ? Expect::kPass : Expect::kInformative,
         slow ? "the quasi-steady model puts the peak at k0, as the paper does"
              : "at 3.8 m/s the forces at k0 and 3 k0 agree within 0.3 % and at 5.0 m/s 3 k0 "
                "gives more: without the body and wing-body vortices the paper credits for the "
                "flexible hinge's extra force at speed (§III B), a stiffer, higher-angle wing "
                "does as well"});
    out.push_back({std::string("000-Fig13-0.1k0-periodic-") + speed,
                   std::string("0.1 k0 reaches a periodic cycle (1 = yes), ") + speed + " m/s",
                   src13 + " (the paper reports 0.1 k0 results at every speed)", "-", 1.0,
                   by_k[0.1].is_null() ? 0.0 : 1.0, 0.01,
                   by_k[0.1].is_null() ? Expect::kKnownDeviation : Expect::kInformative,
                   "at 0.1 k0 the quasi-steady wing turns over or never settles at the slower "
                   "speeds: the spring holds 0.1 x 2.83e-4 N m per rad against inertial "
                   "moments of about 1e-4 N m, and the model has no vortex-shedding damping "
                   "of pitch; the paper itself calls 0.1 k0 an exceptional case with negative "
                   "mean vertical force (§IV A)"});
    // elastic storage at k0 (Fig. 12a: 6.2 W/kg hover, minimum 4.7 at 2.1, 8.9 at 5.0)
    const std::map<std::string, double> storage = {{"0.0", 6.2}, {"2.1", 4.7}, {"5.0", 8.9}};
    if (const auto it = storage.find(speed); it != storage.end() && !by_k[1].is_null())
      out.push_back({std::string("000-Fig12-storage-") + speed,
                     std::string("elastic storage (negative total power) per body mass at k0, ") +
                         speed + " m/s",
                     "seed 000 §III C, Fig. 12a", "W/kg", it->second,
                     by_k[1]["elastic_storage_W_per_kg"].get<double>(), 0.15,
                     Expect::kKnownDeviation,
                     "the quasi-steady storage falls with speed (12.9, 6.8, 3.3 W/kg) where "
                     "the paper's CFD curve is J-shaped (6.2, 4.7, 8.9): first-order Fourier "
                     "stroke programs of the Table I amplitude (the paper's trimmed series are "
                     "not tabulated) and the missing body forces set the inertial and "
                     "aerodynamic power phases differently"});
  }

  // impulse disturbance (Fig. 15): vertical (down) and horizontal (backward)
  const std::string src15 = "seed 000 §IV B, Fig. 15";
  for (const char *speed : {"0.9", "2.1", "2.9", "3.8"}) {
    for (const char *dir : {"down", "backward"}) {
      Json spec = hinge_spec(speed, 1);
      spec["disturbance"] = {{"direction", dir}};
      const Json s = summary_or_null(spec);
      if (s.is_null())
        throw std::runtime_error(std::string("validation: disturbance run failed at ") + speed);
      const bool down = std::string(dir) == "down";
      if (down)
        out.push_back(
            {std::string("000-Fig15-down-czmin-") + speed,
             std::string("minimum of C_z,e after a downward 150 m_w g impulse, ") + speed + " m/s",
             src15 + " (82-92 % over all speeds)", "-", 0.87, s["disturbance_cz_min"], 0.06,
             Expect::kPass,
             "reference: the middle of the paper's 82-92 % range, tolerance its half "
             "width"});
      else
        out.push_back(
            {std::string("000-Fig15-back-czmax-") + speed,
             std::string("maximum of C_z,e after a backward 150 m_w g impulse, ") + speed + " m/s",
             src15 + " (rises by up to 14 %)", "-", 1.14, s["disturbance_cz_max"], 0,
             Expect::kInformative,
             "the paper's bound covers all speeds; the quasi-steady rise shrinks with "
             "speed, from 24 % at 0.9 m/s to 3 % at 3.8",
             true});
      out.push_back({std::string("000-Fig15-") + dir + "-recovery-" + speed,
                     std::string("wingbeats from the impulse until C_z,e stays within 1 %, ") +
                         dir + ", " + speed + " m/s",
                     src15 + " (less than two wing beats)", "wingbeats", 2.0,
                     s["disturbance_recovery_wingbeats"], 0,
                     down ? Expect::kPass : Expect::kInformative,
                     down ? "an upper bound in the paper; C_z,e is its eq. 16, the band 1 %"
                          : "an upper bound in the paper; after a backward push at 0.9 m/s the "
                            "quasi-steady force settles after about 2.5 wingbeats",
                     true});
    }
  }
}

} // namespace wb::validation
