#pragma once
// Chordwise flexibility of one wing section: a dynamic Euler-Bernoulli beam along the chord,
// held at the leading edge, which moves with a prescribed rigid-body motion, and loaded by the
// air. Seed 001 (chordwise wing flexibility may passively stabilise hovering insects),
// appendix A, eq. A3, after its ref. [31]:
//
//   Pi0 d2v*/dtau2 + Pi1 d4v*/dx*4 = F*(x*, tau) - Pi0 a*_rig(x*, tau),   0 <= x* <= L*
//
// Non-dimensionalisation (seed 001 eq. A3 and the text below it): time tau = f t (flapping
// cycles), lengths over the chord c (x* = x / c from the leading edge towards the trailing
// edge, v* = v / c the elastic deflection normal to the undeformed chord line), loads over
// rho U^2 (F* = p / (rho U^2), p the transverse load per unit span and unit chord length
// [N/m^2], i.e. seed 001's F / (c rho U^2) with F per unit span), energies per unit span over
// rho U^2 c^2, U the reference velocity (seed 001: U = 2 pi f r2 Z) and rho the air density.
// Dividing rho_w h_s v_tt + (E h_s^3 / 12) v_xxxx = p by rho U^2 gives
//   Pi0 = rho* h_s* (k / pi)^2,     rho* = rho_w / rho, h_s* = h_s / c, k = pi f c / U
//   Pi1 = E h_s*^3 / (12 rho U^2)
// Seed 001 prints Pi1 = E h_s* / (12 rho U^2); the exponent 3 is what the plate bending
// stiffness E h_s^3 / 12 gives (and what the reduced-frequency literature uses), so beam_pi1()
// uses it and beam_pi1_as_printed() keeps the printed form (docs/BEAM.md).
// The first natural frequency of the clamped-free beam (cantilever, k1 L = 1.8751) is
// omega1* = (k1 L*)^2 / L*^2 sqrt(Pi1 / Pi0) rad per unit tau, so f / f1 = 2 pi / omega1*
// (seed 001 eq. 2.2 in dimensional form: f / f1 = 2 pi c^2 f / (k1^2 h_s) sqrt(12 rho_w / E);
// the paper prints c for c^2).
//
// Moving leading edge. The beam lives in the frame of the rigid chord: the leading edge is
// at (0, h) of a fixed 2D frame (X, Y), the undeformed chord points along
// e_x = (cos theta, sin theta), the deflection v along e_y = (-sin theta, cos theta). The
// transverse acceleration of the rigid chord point x* is
//   a*_rig(x*) = d2h cos(theta) + x* d2theta                           (d/dtau derivatives)
// and enters as the inertial load -Pi0 a*_rig. Neglected (second order in the deflection or
// axial): the centrifugal stiffening and softening -Pi0 dtheta^2 v and the chordwise
// (axial) inertia; a 3D section motion is passed through the same two numbers (an affine
// transverse rigid acceleration, fsi/chordwise_blade_element).
//
// Discretisation: N two-node Euler-Bernoulli elements with Hermite cubic shape functions
// (nodal deflection v and slope dv/dx*), consistent mass and stiffness matrices, loads given
// as nodal values of F* interpolated linearly and integrated exactly against the shape
// functions (consistent load vector). Leading edge clamped (v = dv/dx = 0) or hinged
// (v = 0, slope free, optional torsional spring). Dense matrices of the 2N+2-DOF system (the
// chord has tens of elements); the effective matrix of the time stepper is LDLT-factorised in
// the constructor, step() solves with it and allocates nothing.
//
// Time stepping: generalized-alpha (Chung & Hulbert 1993, J. Appl. Mech. 60:371) with
// spectral radius rho_inf; rho_inf = 1 (default) is Newmark's average acceleration
// (trapezoidal) rule (Newmark 1959, J. Eng. Mech. Div. ASCE 85:67), beta = 1/4,
// gamma = 1/2: unconditionally stable, second order, no numerical damping, and without
// damping it conserves 1/2 v'Mv + 1/2 u'Ku up to the trapezoidal work of the loads exactly
// (energy accounting below). rho_inf < 1 damps the highest modes (rho_inf = 0: annihilated in
// one step) at second-order accuracy. Optional Rayleigh damping C = a M + b K.
#include "core/types.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <span>
#include <vector>

namespace wb {

// Cantilever (clamped-free) eigenvalues k_i L of cos(kL) cosh(kL) = -1 [-]
inline constexpr Real kCantileverK1L = 1.8751040687;
inline constexpr Real kCantileverK2L = 4.6940911330;
inline constexpr Real kCantileverK3L = 7.8547574382;

// seed 001: reduced frequency in hover k = pi f c / U [-]
Real reduced_frequency(Real frequency_hz, Real chord_m, Real reference_velocity_m_s);
// seed 001 eq. A3: effective inertia Pi0 = rho* h_s* (k / pi)^2 [-]
Real beam_pi0(Real density_ratio, Real thickness_over_chord, Real reduced_frequency);
// seed 001 eq. A3: effective stiffness Pi1 = E h_s*^3 / (12 rho U^2) [-] (see header)
Real beam_pi1(Real youngs_modulus_Pa, Real thickness_over_chord, Real air_density_kg_m3,
              Real reference_velocity_m_s);
// seed 001 eq. A3 exactly as printed, E h_s* / (12 rho U^2) [-]: beam_pi1 / h_s*^2 (4.4e5 times
// stiffer for h_s* = 1.5e-3); for comparison only
Real beam_pi1_as_printed(Real youngs_modulus_Pa, Real thickness_over_chord, Real air_density_kg_m3,
                         Real reference_velocity_m_s);
// f / f1 of a clamped-free beam of non-dimensional length L* from Pi0, Pi1 [-]
Real frequency_ratio(Real pi0, Real pi1, Real length = 1, Real k1L = kCantileverK1L);
// first chordwise natural frequency of a clamped-free plate strip of chord c [Hz]:
// f1 = (k1 L)^2 / (2 pi c^2) sqrt(E h_s^2 / (12 rho_w)) (seed 001 eq. 2.2 with c^2)
Real cantilever_first_frequency_hz(Real youngs_modulus_Pa, Real thickness_m, Real density_kg_m3,
                                   Real chord_m, Real k1L = kCantileverK1L);

enum class LeadingEdge {
  kClamped, // v = 0, dv/dx* = 0 (seed 001's wing: the leading edge carries the pitch)
  kHinged,  // v = 0, slope free; restoring moment -hinge_stiffness * slope
};

struct BeamParams {
  int elements = 20; // N [-], 1..512
  Real length = 1;   // L* = L / c [-]
  Real pi0 = 1;      // Pi0, mass per unit length [non-dimensional]
  Real pi1 = 1;      // Pi1, bending stiffness [non-dimensional]
  LeadingEdge leading_edge = LeadingEdge::kClamped;
  Real hinge_stiffness = 0;    // torsional spring of a hinged LE, K_h / (rho U^2 c^2)
                               // per radian [non-dimensional]; must be 0 when clamped
  Real rayleigh_mass = 0;      // a of C = a M + b K [1 / unit tau]
  Real rayleigh_stiffness = 0; // b of C = a M + b K [unit tau]
  Real spectral_radius = 1;    // rho_inf of generalized-alpha [-], in [0, 1]
  Real dtau = 1e-3;            // time step the constructor factorises for [unit tau]
};

// Prescribed rigid motion of the leading edge and the chord line (non-dimensional: lengths
// over c, time in tau = f t). Only the transverse rigid acceleration
// a*_rig(x*) = d2h cos(theta) + x* d2theta enters the beam equation; h, theta and their rates
// place the beam in the fixed frame (absolute_position).
struct DriveState {
  Real h = 0, dh = 0, d2h = 0;             // plunge of the LE along Y [-], per tau, per tau^2
  Real theta = 0, dtheta = 0, d2theta = 0; // chord-line angle from X [rad, rad/tau, rad/tau^2]
  Real rigid_transverse_acceleration(Real x) const { return d2h * std::cos(theta) + x * d2theta; }
};

// Force and moment the leading-edge support applies to the beam (non-dimensional, per unit
// span: force over rho U^2 c, moment over rho U^2 c^2), along e_y and about e_x x e_y.
struct BeamReaction {
  Real shear = 0;
  Real moment = 0;
};

struct StaticDeflection {
  std::vector<Real> deflection; // v* at the nodes [-]
  std::vector<Real> slope;      // dv*/dx* at the nodes [-]
};

class ChordwiseBeam {
public:
  // Throws SimError (kInvalidInput) with a message for out-of-range parameters.
  explicit ChordwiseBeam(BeamParams params);

  // Sets the deflection and its rate from full DOF vectors (v0, slope0, v1, slope1, ...;
  // size dof_count(), or empty for zero; entries of constrained DOFs are ignored), the drive
  // and the load at tau, computes the consistent acceleration and resets the time and the
  // energy accounting. Without a call the beam starts at rest, undeformed, unloaded, tau = 0.
  void set_state(std::span<const Real> dofs, std::span<const Real> dof_rates,
                 const DriveState &drive, std::span<const Real> load_at_nodes, Real tip_force = 0,
                 Real tau = 0);

  // Starts from the quasi-static deflection under the drive's inertial load and the given
  // load, K u = f (no elastic acceleration, at rest): a smooth start without the impulse
  // that set_state() from rest gives a stiff beam. Throws SimError when K is singular (hinge
  // without a spring).
  void set_quasi_static_state(const DriveState &drive, std::span<const Real> load_at_nodes,
                              Real tip_force = 0, Real tau = 0);

  // Advances by dtau to the drive and loads of the new time. load_at_nodes: F* at the
  // node_count() nodes (empty = no distributed load); tip_force: a point force at the trailing
  // edge along e_y (over rho U^2 c). No allocation; a dtau other than the factorised one
  // re-factorises (same sizes, still no allocation).
  void step(Real dtau, const DriveState &drive_at_new_time, std::span<const Real> load_at_nodes,
            Real tip_force = 0);

  // -- geometry and state (non-dimensional; rates per unit tau) --
  int element_count() const { return p_.elements; }
  int node_count() const { return p_.elements + 1; }
  int dof_count() const { return 2 * (p_.elements + 1); }
  const BeamParams &params() const { return p_; }
  Real time() const { return tau_; }
  Real node_position(int i) const { return p_.length * i / p_.elements; } // x*_i [-]
  Real deflection(int i) const { return u_[2 * i]; }                      // v*_i [-]
  Real slope(int i) const { return u_[2 * i + 1]; }                       // dv*/dx* [-]
  Real velocity(int i) const { return v_[2 * i]; }                        // dv*/dtau [-]
  Real slope_rate(int i) const { return v_[2 * i + 1]; }
  Real acceleration(int i) const { return a_[2 * i]; } // d2v*/dtau2 (elastic part) [-]
  Real trailing_edge_deflection() const { return deflection(p_.elements); }
  Real trailing_edge_velocity() const { return velocity(p_.elements); }
  Real trailing_edge_slope() const { return slope(p_.elements); }
  // angle of the deflected chord line (leading edge to trailing edge) from the undeformed
  // one, atan(v*_TE / L*) [rad], with its first two tau-derivatives [rad/tau, rad/tau^2]
  Jet chord_line_angle() const;
  // angle of the least-squares line through the leading edge fitted to the deflection,
  // atan(3 / L*^3 int x* v* dx*) [rad], with its tau-derivatives: every bending mode of a
  // clamped-free chord moves it in the sense of its mean deflection, unlike v_TE (mode 2's
  // tip moves against its bulk), which is what a load fed back through this angle needs to
  // stay passive (docs/BEAM.md)
  Jet fitted_chord_angle() const;
  std::span<const Real> dofs() const { return {u_.data(), static_cast<std::size_t>(u_.size())}; }
  std::span<const Real> dof_rates() const {
    return {v_.data(), static_cast<std::size_t>(v_.size())};
  }
  // position of node i in the fixed frame (X, Y) with the latest drive [-]
  Eigen::Vector2d absolute_position(int i) const;
  const DriveState &drive() const { return drive_; }

  // -- energy accounting (over rho U^2 c^2 per unit span) --
  Real elastic_energy() const; // 1/2 u'Ku, hinge spring included
  Real kinetic_energy() const; // 1/2 v'Mv of the elastic motion relative to the rigid chord
  Real total_energy() const { return elastic_energy() + kinetic_energy(); }
  Real initial_energy() const { return e0_; } // total_energy() at set_state
  // trapezoidal work of the distributed and tip loads, and of the inertial drive load
  // -Pi0 a_rig, on the elastic displacement since set_state; damping dissipation. With
  // rho_inf = 1: total_energy() = initial_energy() + load_work() + drive_work() - dissipation()
  // to round-off.
  Real load_work() const { return w_load_; }
  Real drive_work() const { return w_drive_; }
  Real dissipation() const { return w_damp_; }
  // support reaction at the leading edge at the current time (M (a + a_rig) + K u - f on the
  // leading-edge DOFs; for a hinge the moment is the spring's, -hinge_stiffness * slope0)
  BeamReaction leading_edge_reaction() const;

  // -- analysis (these allocate) --
  // the n lowest angular natural frequencies omega_i [rad per unit tau] of K x = omega^2 M x
  // (omega_i / (2 pi) = f_i / f); a hinged leading edge without a spring has omega_1 = 0
  std::vector<Real> natural_frequencies(int n) const;
  // mode i (0-based, ascending frequency) as a full DOF vector (v0, slope0, v1, ...), scaled
  // to a largest nodal |v*| of 1 and a non-negative trailing-edge deflection
  std::vector<Real> mode_shape(int i) const;
  // K u = f for the given load; throws SimError when K is singular (hinge without a spring)
  StaticDeflection static_deflection(std::span<const Real> load_at_nodes, Real tip_force = 0) const;

private:
  void check_load(std::span<const Real> load_at_nodes) const;
  // consistent nodal forces of a linearly interpolated distributed load (full DOFs)
  void assemble_load(std::span<const Real> q, Real tip_force, Eigen::VectorXd &out) const;
  void assemble_drive(const DriveState &d, Eigen::VectorXd &out) const;
  void factorise(Real dtau);
  void require_static() const;

  BeamParams p_;
  int nf_ = 0;    // full DOFs 2N+2
  int fixed_ = 0; // constrained leading-edge DOFs (2 clamped, 1 hinged), the first ones
  int n_ = 0;     // free DOFs nf_ - fixed_
  Real alpha_m_ = 0, alpha_f_ = 0, beta_ = 0.25, gamma_ = 0.5;
  Eigen::MatrixXd Mf_, Kf_; // full consistent mass and stiffness (no hinge spring)
  Eigen::MatrixXd M_, K_;   // free-DOF blocks (K_ with the hinge spring)
  Eigen::MatrixXd S_;       // effective matrix of the time stepper
  Eigen::LDLT<Eigen::MatrixXd> S_ldlt_, M_ldlt_, K_ldlt_; // K_ldlt_ unless K is singular
  bool k_singular_ = false;
  Real dtau_factorised_ = 0;
  Real tau_ = 0;
  DriveState drive_;
  Eigen::VectorXd u_, v_, a_;        // full DOF state (constrained entries zero)
  Eigen::VectorXd f_load_, f_drive_; // current external and drive loads (full)
  Eigen::VectorXd f_load_new_, f_drive_new_;
  Eigen::VectorXd rhs_, t1_, t2_, a_new_; // free-DOF work vectors
  Eigen::VectorXd du_;                    // full work vector
  Eigen::VectorXd fit_;                   // int x* v* dx* = fit_' u (full DOFs)
  Real e0_ = 0, w_load_ = 0, w_drive_ = 0, w_damp_ = 0;
};

} // namespace wb
