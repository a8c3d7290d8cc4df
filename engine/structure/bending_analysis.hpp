#pragma once
// Spanwise bending of one rigidly flapping wing over one wingbeat cycle (seed 002, Results:
// "Local bending moments" and "Wing tip deflection, EPE and SED"; docs/BENDING.md).
//
// Each step: the prescribed kinematics (WingMotion) give the wing state; the blade-element
// model gives each blade's aerodynamic force normal to the wing (translational + rotational
// + added mass: seed 002 eq. A6 with the added mass of eq. A5 inside it; Magnus, eq. A8, kept
// apart and out of the load by default, as in the paper); the blade's inertial load normal to
// the wing is the d'Alembert force -m_j a_cm,j . e_n of its mass at its centre of mass (the
// full rigid-body acceleration; seed 002 eqs. A2-A4, A7 keep its stroke-acceleration and
// rotation terms, reported as `normal_inertial_force_A7_N` for comparison). Positive loads
// pull to the dorsal side. The load F_n = F_a,n + F_i,n (+ F_m,n) then gives, through the
// kernels of structure/spanwise_bending.hpp:
//   M(r) (A12) at the root and at each blade's proximal edge, for the total load and for the
//   aerodynamic, inertial and Magnus parts (Fig. 6); blade deflections (A10); tip deflection
//   by seed 002's A11 sum and by integrating M/EI twice (MomentAreaBeam); EPE (eq. 2) summed
//   over the blades; SED (eq. 3) averaged over the blades and its maximum; the inertial and
//   aerodynamic powers of A13-A14.
// Summary: half strokes from the sign of phi' (downstroke phi' > 0: forward, from the dorsal
// reversal); acceleration and deceleration windows of `reversal_window_cycle` at the start and
// end of each half stroke (seed 002's time bins 0-0.1, 0.4-0.5, 0.5-0.6, 0.9-1.0); mean EPE
// per half stroke and per cycle; deformation power eps <EPE> f (seed 002 Discussion).
// The aerodynamic loads do not see the deflection (no fluid-structure coupling, as in the
// paper). One cycle suffices: the kinematics are periodic and the analysis is quasi-static.
#include "aero/blade_element.hpp"
#include "structure/spanwise_bending.hpp"
#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace wb {

struct BendingOptions {
  SpanwiseStiffness stiffness = SpanwiseStiffness::calliphora_seed002();
  std::vector<Real> thickness_m;    // h_j per blade [m]; empty: m_j / (1200 kg/m^3 c_j w_j)
  Real elastic_efficiency = 0.8;    // eps, seed 002 eq. 1 and Fig. 4F (0.77 up, 0.80 down)
  bool magnus_in_load = false;      // seed 002: Magnus force not considered for bending
  int steps_per_cycle = 400;        // time steps over the one analysed cycle
  int profile_bins = 10;            // time bins of the spanwise profiles (Figs. 6-7: 0.1 cycle)
  Real reversal_window_cycle = 0.1; // acceleration / deceleration window [cycle]
  int beam_points_per_blade = 16;   // grid of the moment-area integration
  Side side = Side::kRight;
};

struct BendingControl {
  std::function<void(double fraction, const std::string &message)> progress; // every step
  const std::atomic<bool> *stop = nullptr; // checked every step; the result is kCancelled
};

enum class BendingStatus { kSucceeded, kInvalidInput, kFailed, kCancelled };

// A named column of a result table: name with its unit suffix, unit, values.
struct BendingColumn {
  const char *name;
  const char *unit;
  const std::vector<Real> *values;
};

// One row per step of the cycle, t = k / (f steps), k = 0 .. steps-1. Wing totals.
struct BendingSeries {
  std::vector<Real> t_s, phi_deg, eta_deg, phi_rate_rad_s;
  std::vector<Real> normal_aero_force_N;        // sum F_a,n (A6, incl. added mass A5)
  std::vector<Real> normal_inertial_force_N;    // sum -m a . e_n (d'Alembert load: the
                                                // negative of run's right_normal_inertial_force_N)
  std::vector<Real> normal_inertial_force_A7_N; // A7 from A3, A4 as printed (diagnostic)
  std::vector<Real> normal_magnus_force_N;      // sum F_m,n (A8)
  std::vector<Real> normal_load_N;              // sum of the bending load
  std::vector<Real> root_moment_Nm, root_moment_aero_Nm, root_moment_inertial_Nm,
      root_moment_magnus_Nm;                                        // M(0), A12
  std::vector<Real> tip_deflection_m, tip_deflection_deg;           // seed 002 A11 sum
  std::vector<Real> tip_deflection_beam_m, tip_deflection_beam_deg; // moment-area beam
  std::vector<Real> epe_J;                                          // eq. 2 summed over blades
  std::vector<Real> strain_energy_beam_J;        // int M^2 / (2 EI) dr (moment-area beam)
  std::vector<Real> sed_mean_J_m3, sed_max_J_m3; // eq. 3 over the blades
  std::vector<Real> inertial_power_W;            // A13
  std::vector<Real> aero_power_W;                // A14
  std::size_t rows() const { return t_s.size(); }
  std::vector<BendingColumn> columns() const;
};

// Time-binned spanwise profiles: each quantity is bins x blades, [bin * blades + blade], the
// mean over the steps whose cycle time tau = t f falls in [bin / bins, (bin + 1) / bins).
struct SpanwiseProfiles {
  int bins = 0;
  std::vector<Real> bin_start_cycle;                     // bins
  std::vector<Real> r_m, station_m, ei_Nm2, thickness_m; // blades
  std::vector<Real> normal_aero_force_N, normal_inertial_force_N, normal_magnus_force_N;
  std::vector<Real> moment_Nm, moment_aero_Nm, moment_inertial_Nm, moment_magnus_Nm; // at stations
  std::vector<Real> blade_deflection_m;                                              // A10, local
  std::vector<Real> beam_deflection_m;       // moment-area deflection at the blade centre
  std::vector<Real> epe_J, sed_J_m3;         // bin means of eq. 2 and eq. 3
  std::vector<Real> sed_of_mean_moment_J_m3; // eq. 3 of the bin-mean moment
  std::size_t blades() const { return r_m.size(); }
  std::vector<BendingColumn> columns() const; // the bins x blades tables
};

// Cycle figures (one wing). "down"/"up": over that half stroke; accel / decel: window means.
struct BendingSummary {
  bool reversals_found = false; // phi' changes sign; else down = phi' >= 0 steps
  Real downstroke_start_cycle = 0, upstroke_start_cycle = 0.5;
  Real peak_normal_inertial_force_N = 0, peak_normal_aero_force_N = 0; // max |sum|
  Real mean_abs_normal_inertial_force_N = 0, mean_abs_normal_aero_force_N = 0;
  Real root_moment_accel_down_Nm = 0, root_moment_decel_down_Nm = 0; // window means
  Real root_moment_accel_up_Nm = 0, root_moment_decel_up_Nm = 0;
  Real peak_root_moment_down_Nm = 0, peak_root_moment_up_Nm = 0;       // largest |M(0)|, signed
  Real max_tip_deflection_down_deg = 0, max_tip_deflection_up_deg = 0; // max |A11 angle|
  Real max_tip_deflection_beam_down_deg = 0, max_tip_deflection_beam_up_deg = 0;
  Real max_epe_down_J = 0, max_epe_up_J = 0;
  Real mean_epe_down_J = 0, mean_epe_up_J = 0, mean_epe_J = 0;
  Real epe_decel_down_J = 0, epe_decel_up_J = 0; // window means at the end of a half stroke
  Real max_strain_energy_beam_J = 0, mean_strain_energy_beam_J = 0;
  Real max_sed_J_m3 = 0;
  Real elastic_efficiency = 0, frequency_hz = 0;
  Real deformation_power_W = 0, elastic_loss_power_W = 0;
  Real inertial_power_down_W = 0, inertial_power_up_W = 0; // mean |A13| over the half stroke
  Real aero_power_down_W = 0, aero_power_up_W = 0;         // mean A14 over the half stroke
  Real deformation_over_inertial_power = 0; // P_def / mean of the two half-stroke A13 powers
  Real deformation_over_aero_power = 0;     // P_def / mean of the two half-stroke A14 powers
  // (key with unit suffix, value) pairs, SI, for a JSON summary
  std::vector<std::pair<std::string, Real>> entries() const;
};

struct BendingResult {
  BendingStatus status = BendingStatus::kSucceeded;
  std::string error;             // reason when not kSucceeded
  std::vector<Problem> problems; // kInvalidInput: every problem, pointers relative to the
                                 // bending options ("/stiffness/...", "/thickness_m/3", ...)
  BendingSummary summary;
  BendingSeries series;
  SpanwiseProfiles profiles;
  double wall_time_s = 0;
};

// Problems of the inputs (empty when the analysis can run).
std::vector<Problem> bending_problems(const Wing &wing, Real frequency_hz,
                                      const BendingOptions &options);

// The analysis of one wing over one cycle. Allocates before the time loop only.
BendingResult analyze_spanwise_bending(const Wing &wing, const WingMotion &motion,
                                       const AeroOptions &aero, Real frequency_hz,
                                       const BendingOptions &options = {},
                                       const BendingControl &control = {});

} // namespace wb
