#pragma once
// Passive chordwise pitch of flapping wings, low fidelity: the quasi-steady blade-element
// model (aero/blade_element.hpp) loosely coupled to one chordwise Euler-Bernoulli beam per wing
// (structure/chordwise_beam.hpp, seed 001 eq. A3) at the representative section.
//
// Seed 001 (§2.1-2.2) models chordwise flexibility on a 2D strip at the radius of the second
// moment of area, r2 = Wing::radius_of_moment(2) R, whose leading edge carries the prescribed
// flapping; the pitch of the chord, alpha_flex, is the passive result of wing inertia,
// elasticity and air loads. Here, per wing and time step (loose, explicit coupling):
//  1. passive angle: the angle of the deflected chord line, by default the least-squares line
//     through the leading edge, delta = atan(3 / c^3 int x v dx) (kFittedChordLine,
//     ChordwiseBeam::fitted_chord_angle), or the line from the leading to the trailing edge,
//     atan(v_TE / c) (kTrailingEdge). The aerodynamics of t_{n+1} use delta predicted from the
//     beam at t_n by Taylor expansion, delta + dt delta' + dt^2/2 delta'' and
//     delta' + dt delta''; delta'' itself is left out of the aerodynamics by default (its
//     added-mass feedback through a one-step lag is the classical added-mass instability of
//     staggered coupling; the air's added mass of a fruit-fly chord is ~0.6 of the wing's).
//     Why the fitted line: the pitch-rate terms of the blade-element model (rotational force,
//     three-quarter-chord stream) are loads along the chord proportional to delta'. Fed back
//     through v_TE they pump energy into the second bending mode, whose tip moves against its
//     bulk (int phi_2 dx and phi_2(c) have opposite signs), and the coupled system flutters at
//     any time step; through the fitted line (int x phi_n dx has the sign of int phi_n dx for
//     the cantilever modes, checked for the first four) they damp the modes (docs/BEAM.md, the
//     test TrailingEdgeAngleFeedbackFlutters).
//  2. aerodynamics: the blade-element model of the whole wing with eta + delta: the same
//     passive angle for every blade (the r2 strip stands for the wing, as in seed 001), a rigid
//     rotation of the wing about its feathering axis.
//  3. load: the normal force per unit span of the blade nearest r2 (translational and Magnus
//     parts at the centre of pressure of AeroOptions, rotational and added-mass parts at mid
//     chord), spread along the chord as the linear distribution with that resultant and that
//     moment about the leading edge (kCentreOfPressure, default) or uniformly (kUniform), over
//     rho U^2 (chord_load_distribution).
//  4. drive: the transverse rigid acceleration of the section's chord points of the
//     prescribed (rigid, eta without delta) wing, affine along the chord, exact in 3D
//     (section_drive), enters the beam as the inertial load -Pi0 a_rig.
//  5. the beam advances to t_{n+1} (Newmark average acceleration or generalized-alpha).
// Scales (seed 001): c the chord of the blade nearest r2, U = 2 pi f r2 Z with Z half the
// peak-to-peak stroke amplitude, k = pi f c / U, Pi0 = rho* h_s* (k/pi)^2,
// Pi1 = E h_s*^3 / (12 rho U^2), tau = f t.
// Sign: the beam deflects along -e_n (e_n the dorsal wing normal), so that a positive
// deflection turns the chord in the positive eta sense (leading edge towards e_n).
// Limits (docs/BEAM.md): one section for the whole wing; the passive rotation is applied
// about the feathering axis, the beam turns about its leading edge (they agree for a
// leading-edge axis, x0 = 0); the aerodynamics see a rigid flat plate at angle eta + delta,
// not the camber of the deflected chord; the wing's inertial loads are those of the rigid
// wing at eta + delta; spanwise flexibility and axial (centrifugal) effects are ignored.
#include "aero/blade_element.hpp"
#include "kinematics/wing_motion.hpp"
#include "model/wing.hpp"
#include "structure/chordwise_beam.hpp"

#include <memory>
#include <span>
#include <string>
#include <vector>

namespace wb {

enum class PassiveAngle {
  kFittedChordLine, // atan of the least-squares slope through the leading edge (default)
  kTrailingEdge,    // atan(v_TE / c): the chord from leading to trailing edge
};

enum class ChordLoadDistribution {
  kCentreOfPressure, // linear, with the blade's normal force and its moment about the LE
  kUniform,          // the normal force spread evenly over the chord
};

struct ChordwiseOptions {
  // wing material (seed 001 §2.3: rho_w = 1000 kg/m^3, h_s/c = 1.5e-3, E 0.5-0.7 GPa)
  Real youngs_modulus_Pa = 6e8;       // E [Pa]
  Real thickness_over_chord = 1.5e-3; // h_s* [-]
  Real wing_density_kg_m3 = 1000;     // rho_w [kg/m^3]
  // beam (BeamParams; non-dimensional)
  int elements = 16;
  LeadingEdge leading_edge = LeadingEdge::kClamped;
  Real hinge_stiffness = 0;    // K_h / (rho U^2 c^2) per rad, hinged leading edge only
  Real rayleigh_mass = 0;      // [1 / unit tau]
  Real rayleigh_stiffness = 0; // [unit tau]
  Real spectral_radius = 1;    // rho_inf of generalized-alpha, 1 = Newmark average acceleration
  // coupling
  int steps_per_cycle = 400;
  ChordLoadDistribution load_distribution = ChordLoadDistribution::kCentreOfPressure;
  PassiveAngle passive_angle = PassiveAngle::kFittedChordLine;
  bool passive_acceleration_in_aero = false; // feed delta'' to the added-mass term (see above)
};

// Scales of the representative section (seed 001 notation)
struct ChordwiseScales {
  std::size_t blade = 0;           // index of the blade nearest r2
  Real r2_m = 0;                   // radius of the second moment of area [m]
  Real r_m = 0;                    // span position of that blade [m]
  Real chord_m = 0;                // c [m]
  Real axis_over_chord = 0;        // x0 of that blade [-]
  Real stroke_amplitude_rad = 0;   // Z, half the peak-to-peak stroke [rad]
  Real reference_velocity_m_s = 0; // U = 2 pi f r2 Z [m/s]
  Real reduced_frequency = 0;      // k = pi f c / U [-]
  Real density_ratio = 0;          // rho* = rho_w / rho [-]
  Real pi0 = 0, pi1 = 0;           // seed 001 eq. A3 [-]
  Real dynamic_pressure_Pa = 0;    // rho U^2 [Pa], the load scale
  Real first_frequency_hz = 0;     // f1 of the clamped-free chord (FE, without air) [Hz]
  Real frequency_ratio = 0;        // f / f1 [-]
};

// One time step, both wings (index 0 right, 1 left)
struct ChordwiseStep {
  Real t_s = 0, tau = 0;                           // time [s] and tau = f t [cycles]
  Real passive_pitch_rad[2] = {0, 0};              // delta of the beam at t [rad]
  Real te_deflection_over_chord[2] = {0, 0};       // v_TE / c [-], along -e_n
  Real aoa_rep_rad[2] = {0, 0};                    // angle of attack of the r2 blade [rad]
  Vec3 f_aero_N[2] = {Vec3::Zero(), Vec3::Zero()}; // aerodynamic force of each wing [N]
  Vec3 f_aero_total_N = Vec3::Zero();              // both wings [N]
  Real p_aero_W = 0;                               // aerodynamic power, both wings [W]
  Real p_inertial_W = 0;                           // inertial power of the rigid wings, both [W]
};

struct ChordwiseCycle {
  int cycle = 0;                         // 0-based
  Vec3 mean_force_N = Vec3::Zero();      // both wings, cycle mean [N]
  Real mean_aero_power_W = 0;            // both wings [W]
  Real passive_pitch_amplitude_rad = 0;  // (max - min) / 2 of delta, right wing [rad]
  Real passive_pitch_mean_rad = 0;       // cycle mean of delta, right wing [rad]
  Real max_te_deflection_over_chord = 0; // max |v_TE| / c, both wings [-]
  Real change_rad = 0; // max over the cycle of |delta(t) - delta(t - T)|, both wings [rad]
                       // (infinity for the first cycle)
};

struct ChordwiseRun {
  std::vector<ChordwiseCycle> cycles;
  bool periodic = false; // the last cycle's change_rad fell below the tolerance
  bool ok = true;        // false: a non-finite value, see failure()
};

// The transverse (along -e_n) rigid acceleration of the chord of the section at span r of a
// rigid wing in state `rigid`, a_rig(x*) = d2h + x* d2theta, non-dimensional (over c f^2; x*
// from the leading edge). Only d2h and d2theta are set (3D motion: no plane plunge/pitch).
DriveState section_drive(const WingState &rigid, Real r_m, Real chord_m, Real axis_over_chord,
                         Real frequency_hz);

// Nodal F* (over dynamic_pressure) at x*_i = i / (n - 1) of a transverse load per unit span
// with resultant force_per_span [N/m] and moment about the leading edge moment_per_span [N]
// (= force times its centre of pressure behind the LE): linear, p(x*) = (4F - 6M/c +
// (12M/c - 6F) x*) / c, or uniform (F / c, the moment ignored).
void chord_load_distribution(Real force_per_span_N_m, Real moment_per_span_N, Real chord_m,
                             Real dynamic_pressure_Pa, ChordLoadDistribution distribution,
                             std::span<Real> nodal_load);

class ChordwiseBladeElement {
public:
  // Throws SimError (kInvalidInput) for bad options. The beams start in the quasi-static
  // deflection of t = 0 (at rest, undeformed, for a hinge without a spring).
  ChordwiseBladeElement(const Wing &wing, const AeroOptions &aero, const WingAngles &angles,
                        const BodyMotion &body, const Vec3 &hinge_right_body_m, Real frequency_hz,
                        const ChordwiseOptions &options);

  // Advances both wings by one step of 1 / (f steps_per_cycle); no allocation. false when a
  // value is not finite (failure() says where and when; the state is then undefined).
  bool step();
  const ChordwiseStep &current() const { return current_; }
  // the state (eta + delta) and loads of a wing the aerodynamics saw at time_s()
  const WingState &state(Side s) const { return wing_[idx(s)].ws_aero; }
  const WingLoads &loads(Side s) const { return wing_[idx(s)].ld; }
  // Runs one full cycle of steps; its steps are then last_cycle(). last_cycle() holds the
  // latest steps_per_cycle steps indexed by their phase in the cycle (step k at index
  // (k - 1) mod steps_per_cycle): chronological when only whole cycles are run.
  ChordwiseCycle run_cycle();
  ChordwiseRun run_cycles(int n);
  // cycles until change_rad < tolerance_rad (periodic) or max_cycles
  ChordwiseRun run_until_periodic(int max_cycles, Real tolerance_rad);
  std::span<const ChordwiseStep> last_cycle() const { return cycle_steps_; }

  const ChordwiseScales &scales() const { return scales_; }
  const ChordwiseBeam &beam(Side s) const { return *wing_[idx(s)].beam; }
  const ChordwiseOptions &options() const { return opt_; }
  int steps_per_cycle() const { return opt_.steps_per_cycle; }
  Real time_s() const { return t_; }
  bool ok() const { return failure_.empty(); }
  const std::string &failure() const { return failure_; }

  class PassivePitch; // eta + delta, an AngleProgram set every step (chordwise_blade_element.cpp)

private:
  struct PerWing {
    std::shared_ptr<PassivePitch> pitch;
    std::unique_ptr<WingMotion> aero_motion; // eta + delta
    std::unique_ptr<BladeElementModel> bem;
    std::unique_ptr<ChordwiseBeam> beam;
    BladeForces forces;
    std::vector<Real> load; // F* at the beam nodes
    WingState ws_rigid, ws_aero;
    WingLoads ld;
  };
  static std::size_t idx(Side s) { return s == Side::kRight ? 0 : 1; }
  // aerodynamics at t with the passive jet delta [rad, rad/s, rad/s^2]; fills w.load
  void aero_and_load(PerWing &w, Side side, Real t, const Jet &delta);
  Jet passive_jet_s(const ChordwiseBeam &b) const; // the passive angle in time units
  void record();                                   // current_ from the state at t_

  ChordwiseOptions opt_;
  ChordwiseScales scales_;
  Real f_ = 0, dt_ = 0, t_ = 0;
  Real rep_dr_m_ = 0; // width of the r2 blade [m]
  long long k_ = 0;   // steps taken
  int cycles_done_ = 0;
  std::unique_ptr<WingMotion> rigid_motion_;
  PerWing wing_[2];
  ChordwiseStep current_;
  std::vector<ChordwiseStep> cycle_steps_;
  std::vector<Real> prev_cycle_delta_[2]; // delta over the previous cycle, for change_rad
  bool have_prev_cycle_ = false;
  std::string failure_;
};

} // namespace wb
