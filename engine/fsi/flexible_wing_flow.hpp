#pragma once
// Seed 001's chordwise flexible wing strip in 2D Navier-Stokes flow, tightly coupled to the
// Euler-Bernoulli beam, with the insect's body prescribed or free in the longitudinal plane
// (docs/CFD.md "Flexible wing"; seed 001 §2.1-2.4 and appendix A).
//
// Plane and axes. The grid's plane is the insect's longitudinal plane: X forward, Y up
// [m]. The body's attitude theta [rad] is nose up from the horizontal; its body axes are the
// flight-dynamics ones (x forward along the body, z down, q nose up), velocities u, w [m/s]
// and rate q [rad/s] in them. The centre of mass sits at X_cg.
//
// Flapping (seed 001 eq. 2.1): zeta(t) = Z / asin(K) asin(K cos(2 pi f t)) + zeta_phi, a
// plunge h = zeta r2 of the leading edge along the stroke direction
// e_s = (cos g, sin g), g = theta - beta (beta > 0 tilts the forward end of the stroke plane
// down), from the wing hinge at r_h (body axes: forward, above the centre of mass):
//   X_LE = X_cg + R(theta) r_h + h e_s.
// The leading edge is clamped (seed 001): the undeformed chord hangs from it perpendicular to
// the stroke plane, e_c = (sin g, -cos g) (towards the trailing edge), and the beam deflects
// along e_y = e_s. The passive pitch is the beam's least-squares chord angle from e_c
// (ChordwiseBeam::fitted_chord_angle), positive with the trailing edge towards +e_s.
// The deflected chord is mapped inextensibly: it turns by psi = atan(dv/dx) along its length
// (positions by the trapezoid rule over the elements; eta = v for small deflections), so
// the large passive pitch (40-60 deg) does not stretch it. The beam itself is
// linear (seed 001 eq. A3) and takes the fluid load's component along the deformed chord's
// normal (a follower load; e_y for small slopes).
//
// Rigid wing for comparison (seed 001 §3.3.1): a straight chord turned about the leading edge
// by a prescribed pitch schedule delta(tau) (radians from e_c, tau = f t mod 1), typically the
// flexible wing's passive pitch of its trimmed hover.
//
// Time step: fixed, N = ceil(1 / (f dt)) per cycle with dt the smaller of the advective bound
// (2 U at the target cfl) and the explicit viscous limit (cycle_steps).
//
// Coupling, per time step (Dirichlet-Neumann, strong): the beam is predicted with the last
// load; then repeatedly the flow steps from its checkpoint with the chord moving from the
// accepted line at t_n to the candidate line at t_n+1 (velocities from the Newmark relation
// v_n+1 = 2 (d_n+1 - d_n) / dtau - v_n), the beam steps from its checkpoint under the
// resulting load, and the interface displacement is relaxed with Aitken's dynamic factor
// (Kuettler & Wall 2008, Comput. Mech. 43:61) until the RMS residual of the nodal deflections
// is below the tolerance (in chords). The load is the fluid's force on the chord, sampled by
// nearest segment (cfd::ChordBody2): penalization reaction plus the change of the inside
// fluid's momentum, so the fluid carried inside the mask does not load the beam.
//
// 3D loads from the strip (seed 001 §2.2, r2 argument): with force per unit span F'(r2) at the
// second-moment radius, a wing of mean chord c and length R carries F' R, and the insect
// n_wings F' R (both wings in phase in the longitudinal plane). The moment about the centre
// of mass is that of the nodal forces. The wings' mass is left out of the body dynamics
// (4.6e-9 kg against 0.97e-6 kg for seed 001's fly).
//
// Units: SI throughout; the beam's own variables are seed 001's non-dimensional ones with the
// scales of the initial controls (U = 2 pi f r2 Z, tau = f t).
#include "cfd/bodies.hpp"
#include "cfd/navier_stokes.hpp"
#include "core/periodic_spline.hpp"
#include "structure/chordwise_beam.hpp"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace wb {

// seed 001 §2.1: the three kinematic controls
struct FlapControls {
  Real amplitude_rad = 72 * kPi / 180; // Z [rad], half the peak-to-peak stroke
  Real stroke_plane_rad = 0;           // beta [rad]
  Real offset_rad = 0;                 // zeta_phi [rad]
};

// Body state in the longitudinal plane (see the header comment for the axes)
struct BodyPlaneState {
  Real x_m = 0, y_m = 0; // centre of mass, global X forward, Y up [m]
  Real theta_rad = 0;    // attitude, nose up [rad]
  Real u_m_s = 0;        // body-axis velocity, forward [m/s]
  Real w_m_s = 0;        // body-axis velocity, down [m/s]
  Real q_rad_s = 0;      // pitch rate, nose up [rad/s]
};

enum class BodyMode {
  kPrescribed, // u, w and q held constant (the attitude turns at q)
  kFree,       // longitudinal free flight under the CFD loads and gravity
};

struct FlexibleWingSetup {
  // morphology and air (seed 001 §2.3)
  Real frequency_hz = 218;
  Real chord_m = 0.8e-3;
  Real wing_length_m = 2.39e-3; // R
  Real r2_m = 1.31e-3;
  int wings = 2;
  Real K = 0.01;               // eq. 2.1 shape parameter [-], (0, 1)
  Real hinge_forward_m = 0;    // r_h along the body x axis [m]
  Real hinge_above_m = 0.3e-3; // r_h above the centre of mass [m] (not in seed 001)
  Real air_density_kg_m3 = 1.225;
  Real air_viscosity_m2_s = 1.7073e-5;
  Real mass_kg = 0.97e-6;  // total
  Real Iyy_kg_m2 = 5.1e-9; // seed 001 as printed (docs/FLIGHT.md)
  Real gravity_m_s2 = 9.81;
  // wing structure
  bool flexible = true;
  Real frequency_ratio = 0.414;       // f / f1 of the clamped-free strip [-] (used when E = 0)
  Real youngs_modulus_Pa = 0;         // E [Pa]; > 0 overrides frequency_ratio
  Real thickness_over_chord = 1.5e-3; // h_s / c [-]
  Real wing_density_kg_m3 = 1000;     // rho_w
  int elements = 16;
  Real spectral_radius = 1; // generalized-alpha rho_inf; must be 1 here (Newmark's relation)
  // rigid wing: pitch delta(tau) from e_c at uniform phases tau = k / n of one cycle [rad]
  std::vector<Real> pitch_schedule_rad;
  // flow grid
  int cells_per_chord = 16;
  Real domain_width_chords = 12;
  Real domain_height_chords = 12;
  Real hinge_height_fraction = 0.65; // hinge's initial height in the domain [-]
  Real sponge_chords = 1.5;
  // the sponge's relaxation time eta_sp [s]; 0: the solver's default, 0.1 w / U
  Real sponge_time_s = 0;
  // the sponge damps the vorticity (cfd::FlowConfig::vorticity_sponge) instead of relaxing the
  // velocity to the wind; false in every recorded seed 001 result
  bool vorticity_sponge = false;
  Real mask_thickness_cells = 4; // drawn thickness of the chord (>= the solver's minimum)
  Real cfl = 0.6;                // target, with twice U as the speed bound
  int threads = 1;
  // coupling
  Real tolerance = 1e-5; // RMS nodal deflection residual [chords]
  int max_subiterations = 30;
  Real initial_relaxation = 0.5; // Aitken's first factor [-]
};

// Derived scales
struct FlexibleWingScales {
  Real reference_velocity_m_s = 0; // U = 2 pi f r2 Z of the initial controls
  Real reynolds = 0;               // U c / nu
  Real reduced_frequency = 0;      // k = pi f c / U
  Real pi0 = 0, pi1 = 0;           // beam (seed 001 eq. A3)
  Real youngs_modulus_Pa = 0;
  Real frequency_ratio = 0; // f / f1
  Real h_m = 0;             // grid cell
  int cells_x = 0, cells_y = 0;
  int steps_per_cycle = 0;
  Real dt_s = 0;
  Real mask_thickness_m = 0;
  Real weight_N = 0;
};

// one accepted time step
struct FlexibleWingSample {
  Real t_s = 0, tau = 0;
  Real force_X_N = 0, force_Y_N = 0; // insect's aerodynamic force, global (X fwd, Y up) [N]
  Real X_N = 0, Z_N = 0;             // the same in body axes (x fwd, z down) [N]
  Real M_N_m = 0;                    // nose-up aerodynamic moment about the centre of mass [N m]
  Real power_W = 0;                  // aerodynamic power of the insect [W]
  Real passive_pitch_rad = 0;        // fitted chord angle from e_c (rigid: the schedule) [rad]
  Real te_deflection_over_chord = 0; // v_TE / c [-]
  Real stroke_rad = 0;               // zeta [rad]
  int subiterations = 0;
  Real residual = 0; // final interface residual [chords]
  Real cfl = 0;
  BodyPlaneState body;
};

struct FlexibleWingCycle {
  int cycle = 0; // 0-based count since construction
  Real mean_X_N = 0, mean_Z_N = 0, mean_M_N_m = 0;
  Real mean_force_X_N = 0, mean_force_Y_N = 0; // global [N]
  Real mean_power_W = 0;
  Real pitch_min_rad = 0, pitch_max_rad = 0;
  Real max_te_deflection_over_chord = 0;
  Real mean_subiterations = 0;
  int max_subiterations = 0;
  Real max_residual = 0;
  int unconverged_steps = 0;
  Real max_cfl = 0;
  // mean body-axis accelerations of the body (free flight; prescribed: the loads' ones)
  Real mean_du_m_s2 = 0, mean_dw_m_s2 = 0, mean_dq_rad_s2 = 0;
};

class FlexibleWingFlow {
public:
  // Throws SimError (kInvalidInput) with a message naming the field for bad input. The flow
  // starts at rest at t = 0 (tau = 0, the forward stroke reversal), the beam in the
  // quasi-static deflection of the drive.
  FlexibleWingFlow(const FlexibleWingSetup &setup, const FlapControls &controls);
  ~FlexibleWingFlow();
  FlexibleWingFlow(const FlexibleWingFlow &) = delete;
  FlexibleWingFlow &operator=(const FlexibleWingFlow &) = delete;

  // Sets the controls, blended in over `ramp_cycles` cycles from the current ones (smooth in
  // position, velocity and acceleration; 0: at once).
  void set_controls(const FlapControls &c, Real ramp_cycles = 1);
  // Sets the body's state and mode from the current time on; the chord is placed where the
  // new state puts it (give a continuous state: a jump in pose moves the chord at once). Free
  // flight starts with the last step's loads.
  void set_body(const BodyPlaneState &s, BodyMode mode);
  // Sets the air's velocity far from the wing (global X, Y [m/s]; zero: still air): the
  // sponge imposes it and the whole flow is shifted by the change at once (a Galilean change
  // of frame), so a body held in a wind W sees what a body flying at -W sees.
  void set_wind(const Eigen::Vector2d &wind_m_s);
  const Eigen::Vector2d &wind() const { return wind_; }

  // One coupled step; false on failure (failure() says why: divergence, NaN, the chord
  // leaving the domain's interior). Records the sample and, at a cycle's end, the cycle.
  bool step();
  // Runs whole cycles (steps_per_cycle steps each); false on failure.
  bool run_cycles(int n);

  // whole state (flow, chord, beam, body, controls, time, cycle buffers); restore() needs a
  // checkpoint saved from this object
  struct Checkpoint;
  void save(Checkpoint &cp) const;
  void restore(const Checkpoint &cp);
  std::unique_ptr<Checkpoint> make_checkpoint() const;

  const FlexibleWingScales &scales() const { return scales_; }
  const FlexibleWingSetup &setup() const { return setup_; }
  FlapControls controls() const;
  const BodyPlaneState &body() const { return body_; }
  BodyMode body_mode() const { return mode_; }
  Real time() const;
  long long steps() const { return steps_; }
  // work done since construction, restores included: accepted steps, flow steps (each
  // sub-iteration one) and the largest interface residual [chords]
  long long work_steps() const { return work_steps_; }
  long long work_flow_steps() const { return work_flow_steps_; }
  Real work_max_residual() const { return work_max_residual_; }
  const FlexibleWingSample &sample() const { return sample_; }
  // the latest complete cycle's samples and node positions (global [m], per step the
  // elements + 1 points from leading to trailing edge)
  const std::vector<FlexibleWingSample> &cycle_samples() const { return cycle_samples_; }
  const std::vector<std::vector<Eigen::Vector2d>> &cycle_chords() const { return cycle_chords_; }
  const std::vector<FlexibleWingCycle> &cycles() const { return cycles_; }
  const std::vector<Eigen::Vector2d> &chord_points() const { return line_x_; }
  const cfd::FlowSolver<2> &flow() const { return *flow_; }
  bool ok() const { return failure_.empty(); }
  const std::string &failure() const { return failure_; }

  // time steps per flapping cycle the setup gives at controls c: the advective bound (2 U at
  // the target cfl) and the viscous limit (as a real number, before the cap)
  static Real cycle_steps(const FlexibleWingSetup &setup, const FlapControls &c);
  static constexpr int kMaxStepsPerCycle = 200000;
  // seed 001 eq. 2.1 at time t for controls c: zeta [rad] and its first two time derivatives
  static Jet flapping_angle(Real t_s, Real frequency_hz, Real K, const FlapControls &c);

private:
  struct Kin; // leading edge and chord frame at a time
  Kin kinematics(Real t) const;
  void chord_line(const Kin &k, std::vector<Eigen::Vector2d> &x, std::vector<Eigen::Vector2d> &v,
                  Real tau) const;
  bool fail(const std::string &why);
  void record_cycle();

  FlexibleWingSetup setup_;
  FlexibleWingScales scales_;
  FlapControls from_, to_;
  Real ramp_start_s_ = 0, ramp_s_ = 0;
  BodyPlaneState body_;
  BodyMode mode_ = BodyMode::kPrescribed;
  Real body_accel_[3] = {0, 0, 0}; // global X, Y [m/s^2] and q' [rad/s^2] of the last step
  std::unique_ptr<cfd::FlowSolver<2>> flow_;
  std::unique_ptr<cfd::ChordBody2> chord_;
  std::unique_ptr<ChordwiseBeam> beam_;
  std::optional<PeriodicSpline> schedule_;
  // work state (allocated once)
  std::unique_ptr<cfd::FlowSolver<2>::Checkpoint> flow_cp_;
  std::unique_ptr<cfd::ChordBody2> chord_saved_;
  std::unique_ptr<ChordwiseBeam> beam_saved_;
  std::vector<Eigen::Vector2d> line_x_, line_v_, next_x_, next_v_;
  // beam DOFs: candidate d_ and its Newmark rates v0_, the step's start d_prev_ and vn_,
  // residuals r_ and the previous sub-iteration's r_prev_it_
  Eigen::VectorXd d_, d_prev_, r_, r_prev_it_, v0_, vn_;
  int unconverged_in_cycle_ = 0;
  Real building_du_[3] = {0, 0, 0}; // sums of the body-axis accelerations over the cycle
  std::vector<Real> load_;
  mutable std::vector<Eigen::Vector2d> normal_; // chord normals in (e_c, e_y), by chord_line
  long long steps_ = 0;
  long long work_steps_ = 0, work_flow_steps_ = 0;
  Real work_max_residual_ = 0;
  Eigen::Vector2d wind_ = Eigen::Vector2d::Zero();
  FlexibleWingSample sample_;
  std::vector<FlexibleWingSample> cycle_samples_, building_samples_;
  std::vector<std::vector<Eigen::Vector2d>> cycle_chords_, building_chords_;
  std::vector<FlexibleWingCycle> cycles_;
  std::string failure_;
};

struct FlexibleWingFlow::Checkpoint {
  cfd::FlowSolver<2>::Checkpoint flow;
  std::unique_ptr<cfd::ChordBody2> chord;
  std::unique_ptr<ChordwiseBeam> beam;
  FlapControls from, to;
  Real ramp_start_s = 0, ramp_s = 0;
  BodyPlaneState body;
  BodyMode mode = BodyMode::kPrescribed;
  Real body_accel[3] = {0, 0, 0};
  Eigen::Vector2d wind = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> line_x, line_v;
  std::vector<Real> load;
  Eigen::VectorXd d, v;
  int unconverged = 0;
  Real building_du[3] = {0, 0, 0};
  long long steps = 0;
  FlexibleWingSample sample;
  std::vector<FlexibleWingSample> building_samples;
  std::vector<std::vector<Eigen::Vector2d>> building_chords;
  std::vector<FlexibleWingSample> cycle_samples;
  std::vector<std::vector<Eigen::Vector2d>> cycle_chords;
  std::vector<FlexibleWingCycle> cycles;
};

} // namespace wb
