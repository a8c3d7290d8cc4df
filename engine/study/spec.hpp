#pragma once
// Run specs: the one reader of the JSON run-spec document (schemas/run_spec.schema.json).
// A spec names a preset and overrides any of its values (JSON merge patch, RFC 7386); the
// resolved document is checked against the schema and then for physics (chord longer than the
// span, masses, limits), every problem reported with its JSON pointer.
#include "aero/blade_element.hpp"
#include "cfd/bodies.hpp"
#include "cfd/navier_stokes.hpp"
#include "core/error.hpp"
#include "flight/cfd_hover.hpp"
#include "flight/pitch_control.hpp"
#include "flight/stability.hpp"
#include "flight/trim.hpp"
#include "fsi/chordwise_blade_element.hpp"
#include "fsi/feathering_hinge.hpp"
#include "kinematics/conventions.hpp"
#include "kinematics/wing_motion.hpp"
#include "model/wing.hpp"
#include "structure/bending_analysis.hpp"
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

namespace wb {

using Json = nlohmann::json;

// limits (documented in the schema's description and docs/CLI.md)
inline constexpr int kMaxBlades = 2000;
inline constexpr int kMaxStepsPerCycle = 100000;
inline constexpr int kMaxCycles = 1000;
inline constexpr double kMaxWork = 2e8; // blades x steps x cycles

struct SimulationOptions {
  int blades = 20;
  int steps_per_cycle = 200;
  int cycles = 1;
  bool time_series = true;
  bool csv = true;
  bool plots = true; // the service renders the standard plots (output.plots)
};

// /hinge: passive feathering on a torsional hinge (seed 000 §II C, fsi/feathering_hinge.hpp)
struct HingeConfig {
  bool enabled = false;               // model "torsional_spring"; "rigid" keeps eta prescribed
  HingeOptions options;               // stiffness = factor x base, rest angle, coupling
  Real stiffness_base_Nm_per_rad = 0; // k0: given, or the Combes-Daniel fit of the mean chord
  bool stiffness_from_fit = true;     // k0 from seed 000 §II C (Combes & Daniel 2003)
  Real stiffness_factor = 1;          // k / k0 (the stiffness sweep of seed 000 Figs. 13-14)
  int min_cycles = 5;                 // seed 000: "at least five stroke cycles"
  int max_cycles = 60;
  Real periodic_tolerance_rad = 0.01 * kDegToRad; // cycle-to-cycle max change of eta
};

// /disturbance: a force impulse on each wing's centre of mass (seed 000 eqs. 12-16), body
// locked, started once the hinge motion is periodic
struct DisturbanceConfig {
  bool enabled = false;
  Vec3 direction = Vec3(0, 0, -1);   // unit vector, global frame (default: along gravity)
  Real magnitude_wing_weights = 150; // |F_p| / (m_w g), seed 000 eq. 13
  int start_cycle = 3;               // counted from 1 after periodicity is reached
  Real start_phase_cycle = 0.25;     // within that cycle: 0.25 = mid-downstroke
  Real duration_cycle = 0.1;         // 0.1 T
  int cycles = 10;                   // simulated after periodicity, the impulse included
  Real recovery_tolerance = 0.01;    // |C_z,e - 1| that counts as recovered
};

// /bending: spanwise bending and elastic energy of the rigid wing (seed 002, eqs. 1-3, A1-A14;
// structure/bending_analysis.hpp), after the quasi-steady run of the same spec
struct BendingConfig {
  bool enabled = false;
  BendingOptions options; // steps_per_cycle follows /simulation/steps_per_cycle
};

// /chordwise: a chordwise Euler-Bernoulli beam at r2 sets a passive pitch of the wing, loosely
// coupled to the blade-element model (seed 001 eq. A3; fsi/chordwise_blade_element.hpp)
struct ChordwiseConfig {
  bool enabled = false;
  ChordwiseOptions options; // steps_per_cycle follows /simulation/steps_per_cycle
  Real frequency_ratio = 0; // f / f1 when given instead of Young's modulus (0: not given)
  int min_cycles = 3, max_cycles = 60;
  Real periodic_tolerance_rad = 0.01 * kDegToRad;
};

// /flight: rigid-body flight dynamics on the quasi-steady model (engine/flight, docs/FLIGHT.md)
struct FlightConfig {
  enum class Analysis { kTrim, kStability, kFreeFlight };
  bool enabled = false;
  Analysis analysis = Analysis::kStability;
  bool trim_first = true; // trim before the stability analysis or the release
  TrimOptions trim;
  int samples_per_cycle = 1000; // of the cycle averages
  StabilityOptions stability;   // derivative step, step study, lateral, B columns
  Mat3 body_inertia_kg_m2 = Mat3::Zero();
  // free flight (released from the trimmed state plus a perturbation)
  bool six_dof = false;
  int cycles = 10;        // steps per cycle: /simulation/steps_per_cycle
  BodyRates perturbation; // added to the trimmed state, flight-dynamics body axes
  Real pitch_perturbation_rad = 0;
};

// /control: seed 003 closed-loop pitch control (flight/pitch_control, docs/CONTROL.md)
struct ControlConfig {
  enum class Analysis { kLinear, kDelayMap, kDelayedResponse, kFit, kPassive };
  bool enabled = false;
  Analysis analysis = Analysis::kLinear;
  PitchModel model; // body, passive coefficients and K_theta, SI (active parts: see below)
  PitchScales scales;
  // gains as given: totals K_xdot = X_xdot + K_xdot^a and K_thetadot = M_thetadot + K_thetadot^a
  // (seed 003 eqs. 15-16; its fits give totals), or the active parts when gains_are_totals is
  // false; the active parts follow once the passive coefficients are known (given or measured)
  Real total_K_xdot_N_s_m = 0, total_K_thetadot_N_m_s = 0;
  bool gains_are_totals = true;
  bool passive_measured = false; // passive coefficients from the aerodynamic model
  std::vector<Real> map_K_theta_plus, map_K_thetadot_plus; // stability map axes
  Real tau_theta_cycles = 0, tau_thetadot_cycles = 0;      // delayed response and fit
  DelayMapOptions delay_map;
  PitchDisturbance disturbance;
  DelayedSimOptions sim;
  PitchTrajectory trajectory; // fit
  // passive measurement sweeps (seed 003 Figs. 9-10)
  std::vector<Real> advance_ratios{-0.3, -0.2, -0.1, 0, 0.1, 0.2, 0.3};
  std::vector<Real> pitch_rates_deg_per_stroke{-30, -20, -10, 0, 10, 20, 30};
  std::vector<Real> psi_add_deg{-12, -8, -4, 0, 4, 8, 12};
  int samples_per_cycle = 1000;
};

// /cfd: 2D incompressible flow around rigid bodies in prescribed motion (engine/cfd,
// docs/CFD.md; study/cfd_run.hpp). Lengths [m], times [s], angles [rad] here (the spec's _deg
// values converted); pointers of problems are the spec's.
struct CfdMotion {
  enum class Type { kFixed, kOscillation, kRotationPulse };
  Type type = Type::kFixed;
  // oscillation: heave h(t) = heave_amplitude sin(2 pi f t + phase) along heave_direction
  // (unit vector), pitch angle(t) = body angle + pitch_amplitude sin(2 pi f t + phase +
  // pitch_phase) about the pose centre (the pivot of a plate or NACA section)
  Real frequency_hz = 0;
  Real heave_amplitude_m = 0;
  Eigen::Vector2d heave_direction = Eigen::Vector2d(0, 1);
  Real pitch_amplitude_rad = 0;
  Real phase_rad = 0, pitch_phase_rad = 0;
  // rotation pulse: rotation rate [rad/s] (anticlockwise +) for start_s < t < end_s, at rest
  // before and after (the transient rotation that starts vortex shedding early)
  Real rate_rad_s = 0, start_s = 0, end_s = 0;
};

struct CfdBodyConfig {
  std::string name;
  cfd::Shape2 shape;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero(); // pose centre (circle centre, pivot)
  Real angle_rad = 0; // body xi axis from x, anticlockwise (chord: leading edge at -xi)
  CfdMotion motion;
  // largest distance of the body from its mean pose centre over the motion [m]
  Real reach_m = 0;
  Real max_speed_m_s = 0; // fastest surface point [m/s]
};

struct CfdConfig {
  bool enabled = false;
  cfd::FlowConfig<2> flow; // grid, fluid, sponge, time step, threads (far field set here)
  Eigen::Vector2d far_field_m_s = Eigen::Vector2d(1, 0);
  Real reference_length_m = 1; // L of the coefficients and of Re = U L / nu
  Real reference_speed_m_s = 1;
  Real reynolds_number = 0;  // U L / nu
  Real cells_per_length = 0; // L / h
  Real duration_s = 0;
  std::vector<Real> output_times_s; // field snapshots (artifacts)
  Real sample_interval_s = 0;       // time-series rows
  std::vector<CfdBodyConfig> bodies;
  bool control_volume = false;
  cfd::Box<2> control_volume_box{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
};

// /flexible_wing: seed 001's 2D Navier-Stokes strip with a chordwise flexible (or rigid) wing
// strongly coupled to the flow, its hover trim, stability derivatives and modes, the rigid
// wing with the flexible wing's hover pitch schedule, free flight (flight/cfd_hover.hpp,
// fsi/flexible_wing_flow.hpp; study/flexible_wing_run.hpp). Radians here (the spec's _deg
// values converted); a run of its own kind, without insect, kinematics or /cfd.
struct FlexibleWingConfig {
  bool enabled = false;
  FlexibleWingSetup setup;
  FlapControls controls;   // the initial controls (the trim starts here)
  CfdHoverOptions options; // progress and stop are set by the run
};

struct RunConfig {
  Json spec;         // the resolved spec (preset merged with the overrides)
  Insect insect;     // morphology with the blades actually used
  WingAngles angles; // canonical angle programs
  BodyMotion body;
  AeroOptions aero;
  bool induced_velocity = false; // uniform momentum-theory downwash, iterated (study/run.cpp)
  Real frequency_hz = 0;
  Real air_viscosity_m2_s = kAirViscosity_m2_s;
  AngleConvention convention = AngleConvention::kWingbeat;
  SimulationOptions sim;
  HingeConfig hinge;
  DisturbanceConfig disturbance;
  BendingConfig bending;
  ChordwiseConfig chordwise;
  FlightConfig flight;
  ControlConfig control;
  CfdConfig cfd;
  FlexibleWingConfig flexible_wing;
};

// id -> preset document (embedded at build time from engine/study/presets/*.json)
const std::map<std::string, Json> &presets();
const std::string &run_spec_schema_text();
const std::string &result_schema_text();

// Schema problems of a document (empty when valid), pointers into that document.
std::vector<Problem> schema_problems(const Json &doc);
std::vector<Problem> result_schema_problems(const Json &result_doc);

// Merge the preset chain and the overrides (RFC 7386 merge patch; an object whose "type"
// differs from the preset's replaces it whole), then apply `--set /pointer=value` assignments
// to the merged document (so /insect/wing/planform/chord_m/4 changes one element of the
// preset's array). Throws SimError(kInvalidInput) with every problem.
Json resolve_spec(const Json &spec, const std::vector<std::string> &sets = {});
// Build the engine objects from a resolved spec; base_dir resolves relative CSV paths, and an
// empty base_dir refuses every file reference (the service reads no files named by a request).
// Throws SimError(kInvalidInput) listing every schema and physics problem.
RunConfig build_config(const Json &resolved, const std::filesystem::path &base_dir);
// resolve + build
RunConfig load_config(const Json &spec, const std::filesystem::path &base_dir,
                      const std::vector<std::string> &sets = {});

// Parse `--set /pointer=value`: value is JSON if it parses, otherwise a string.
void apply_set(Json &spec, const std::string &assignment);

Json read_json_file(const std::filesystem::path &path); // throws SimError(kIo / kInvalidInput)

// RFC 6901 escaping of one reference token ("a/b~c" -> "a~1b~0c")
std::string json_pointer_token(const std::string &token);

} // namespace wb
