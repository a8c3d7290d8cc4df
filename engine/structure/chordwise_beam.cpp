#include "structure/chordwise_beam.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace wb {
namespace {

[[noreturn]] void bad(const std::string &field, const std::string &message) {
  throw SimError(ErrorKind::kInvalidInput, "/beam/" + field, message);
}

bool positive(Real x) { return std::isfinite(x) && x > 0; }
bool non_negative(Real x) { return std::isfinite(x) && x >= 0; }

// Consistent nodal forces of a load whose intensity q(x) is linear between the nodes (q(i)
// the value at node i), integrated exactly against the Hermite shape functions
//   N1 = 1 - 3s^2 + 2s^3, N2 = l (s - 2s^2 + s^3), N3 = 3s^2 - 2s^3, N4 = l (s^3 - s^2)
// over an element of length l: f = l [(7 q1 + 3 q2)/20, l (q1/20 + q2/30),
//                                      (3 q1 + 7 q2)/20, -l (q1/30 + q2/20)].
template <class Q> void add_linear_load(const Q &q, int elements, Real l, Eigen::VectorXd &out) {
  for (int e = 0; e < elements; ++e) {
    const Real q1 = q(e), q2 = q(e + 1);
    out[2 * e] += l * (7 * q1 + 3 * q2) / 20;
    out[2 * e + 1] += l * l * (q1 / 20 + q2 / 30);
    out[2 * e + 2] += l * (3 * q1 + 7 * q2) / 20;
    out[2 * e + 3] -= l * l * (q1 / 30 + q2 / 20);
  }
}

// x' A x without temporaries (A symmetric, x a contiguous segment)
template <class V> Real quadratic_form(const Eigen::MatrixXd &A, const V &x) {
  Real s = 0;
  for (Eigen::Index j = 0; j < A.cols(); ++j)
    s += x[j] * A.col(j).dot(x);
  return s;
}

} // namespace

Real reduced_frequency(Real frequency_hz, Real chord_m, Real reference_velocity_m_s) {
  return kPi * frequency_hz * chord_m / reference_velocity_m_s;
}

Real beam_pi0(Real density_ratio, Real thickness_over_chord, Real reduced_frequency) {
  const Real kp = reduced_frequency / kPi;
  return density_ratio * thickness_over_chord * kp * kp;
}

Real beam_pi1(Real youngs_modulus_Pa, Real thickness_over_chord, Real air_density_kg_m3,
              Real reference_velocity_m_s) {
  const Real h = thickness_over_chord;
  return youngs_modulus_Pa * h * h * h /
         (12 * air_density_kg_m3 * reference_velocity_m_s * reference_velocity_m_s);
}

Real beam_pi1_as_printed(Real youngs_modulus_Pa, Real thickness_over_chord, Real air_density_kg_m3,
                         Real reference_velocity_m_s) {
  return youngs_modulus_Pa * thickness_over_chord /
         (12 * air_density_kg_m3 * reference_velocity_m_s * reference_velocity_m_s);
}

Real frequency_ratio(Real pi0, Real pi1, Real length, Real k1L) {
  const Real omega1 = k1L * k1L / (length * length) * std::sqrt(pi1 / pi0); // rad per tau
  return 2 * kPi / omega1;
}

Real cantilever_first_frequency_hz(Real youngs_modulus_Pa, Real thickness_m, Real density_kg_m3,
                                   Real chord_m, Real k1L) {
  // EI / m per unit width = E h^3 / 12 / (rho_w h)
  const Real ei_over_m = youngs_modulus_Pa * thickness_m * thickness_m / (12 * density_kg_m3);
  return k1L * k1L / (2 * kPi * chord_m * chord_m) * std::sqrt(ei_over_m);
}

ChordwiseBeam::ChordwiseBeam(BeamParams params) : p_(params) {
  if (p_.elements < 1 || p_.elements > 512)
    bad("elements", "the chord needs 1 to 512 elements, got " + std::to_string(p_.elements));
  if (!positive(p_.length))
    bad("length", "the non-dimensional chord length L* = L / c must be positive and finite");
  if (!positive(p_.pi0))
    bad("pi0",
        "the effective inertia Pi0 must be positive and finite, got " + std::to_string(p_.pi0));
  if (!positive(p_.pi1))
    bad("pi1",
        "the effective stiffness Pi1 must be positive and finite, got " + std::to_string(p_.pi1));
  if (!non_negative(p_.hinge_stiffness))
    bad("hinge_stiffness", "the hinge spring stiffness must be finite and >= 0");
  if (p_.leading_edge == LeadingEdge::kClamped && p_.hinge_stiffness != 0)
    bad("hinge_stiffness", "a hinge spring needs a hinged leading edge (a clamped one has none)");
  if (!non_negative(p_.rayleigh_mass) || !non_negative(p_.rayleigh_stiffness))
    bad("rayleigh", "Rayleigh damping coefficients must be finite and >= 0");
  if (!(p_.spectral_radius >= 0 && p_.spectral_radius <= 1))
    bad("spectral_radius", "the generalized-alpha spectral radius must lie in [0, 1]");
  if (!positive(p_.dtau))
    bad("dtau", "the time step must be positive and finite (unit: flapping cycles)");

  const int N = p_.elements;
  nf_ = 2 * (N + 1);
  fixed_ = p_.leading_edge == LeadingEdge::kClamped ? 2 : 1;
  n_ = nf_ - fixed_;

  // element matrices: stiffness Pi1 / l^3 [...], consistent mass Pi0 l / 420 [...]
  const Real l = p_.length / N;
  Eigen::Matrix4d ke, me;
  ke << 12, 6 * l, -12, 6 * l,             //
      6 * l, 4 * l * l, -6 * l, 2 * l * l, //
      -12, -6 * l, 12, -6 * l,             //
      6 * l, 2 * l * l, -6 * l, 4 * l * l;
  ke *= p_.pi1 / (l * l * l);
  me << 156, 22 * l, 54, -13 * l,            //
      22 * l, 4 * l * l, 13 * l, -3 * l * l, //
      54, 13 * l, 156, -22 * l,              //
      -13 * l, -3 * l * l, -22 * l, 4 * l * l;
  me *= p_.pi0 * l / 420;
  Mf_.setZero(nf_, nf_);
  Kf_.setZero(nf_, nf_);
  for (int e = 0; e < N; ++e) {
    Mf_.block<4, 4>(2 * e, 2 * e) += me;
    Kf_.block<4, 4>(2 * e, 2 * e) += ke;
  }
  M_ = Mf_.bottomRightCorner(n_, n_);
  K_ = Kf_.bottomRightCorner(n_, n_);
  if (p_.leading_edge == LeadingEdge::kHinged)
    K_(0, 0) += p_.hinge_stiffness; // free DOF 0 is the leading-edge slope

  // generalized-alpha parameters (Chung & Hulbert 1993 eqs. 25, 17, 20)
  if (p_.spectral_radius == 1) { // Newmark average acceleration: equilibrium at t_{n+1}
    alpha_m_ = alpha_f_ = 0;
  } else {
    const Real r = p_.spectral_radius;
    alpha_m_ = (2 * r - 1) / (r + 1);
    alpha_f_ = r / (r + 1);
  }
  gamma_ = 0.5 - alpha_m_ + alpha_f_;
  beta_ = 0.25 * (1 - alpha_m_ + alpha_f_) * (1 - alpha_m_ + alpha_f_);

  M_ldlt_.compute(M_);
  k_singular_ = p_.leading_edge == LeadingEdge::kHinged && p_.hinge_stiffness == 0;
  if (!k_singular_)
    K_ldlt_.compute(K_);
  S_.resize(n_, n_);
  factorise(p_.dtau);

  for (auto *v : {&u_, &v_, &a_, &f_load_, &f_drive_, &f_load_new_, &f_drive_new_, &du_})
    v->setZero(nf_);
  for (auto *v : {&rhs_, &t1_, &t2_, &a_new_})
    v->setZero(n_);
  // int x v dx over the Hermite interpolant, element by element (x = x_e + l s):
  // l [x_e (1/2, l/12, 1/2, -l/12) + l (3/20, l/30, 7/20, -l/20)]
  fit_.setZero(nf_);
  for (int e = 0; e < N; ++e) {
    const Real xe = e * l;
    fit_[2 * e] += l * (xe / 2 + l * 3 / 20);
    fit_[2 * e + 1] += l * (xe * l / 12 + l * l / 30);
    fit_[2 * e + 2] += l * (xe / 2 + l * 7 / 20);
    fit_[2 * e + 3] += l * (-xe * l / 12 - l * l / 20);
  }
}

void ChordwiseBeam::factorise(Real dtau) {
  // S = (1 - am) M + (1 - af) gamma dt C + (1 - af) beta dt^2 K,  C = a M + b K
  const Real cg = (1 - alpha_f_) * gamma_ * dtau;
  const Real cm = (1 - alpha_m_) + cg * p_.rayleigh_mass;
  const Real ck = cg * p_.rayleigh_stiffness + (1 - alpha_f_) * beta_ * dtau * dtau;
  S_.noalias() = cm * M_ + ck * K_;
  S_ldlt_.compute(S_);
  dtau_factorised_ = dtau;
}

void ChordwiseBeam::check_load(std::span<const Real> q) const {
  if (!q.empty() && q.size() != static_cast<std::size_t>(node_count()))
    bad("load", "the distributed load needs one value per node (" + std::to_string(node_count()) +
                    "), got " + std::to_string(q.size()));
}

void ChordwiseBeam::assemble_load(std::span<const Real> q, Real tip_force,
                                  Eigen::VectorXd &out) const {
  out.setZero();
  if (!q.empty())
    add_linear_load([&q](int i) { return q[static_cast<std::size_t>(i)]; }, p_.elements,
                    p_.length / p_.elements, out);
  out[2 * p_.elements] += tip_force;
}

void ChordwiseBeam::assemble_drive(const DriveState &d, Eigen::VectorXd &out) const {
  // seed 001 eq. A3 in the frame of the rigid chord: inertial load -Pi0 a*_rig(x*), linear
  // in x*, so the linear interpolation is exact
  out.setZero();
  const Real a0 = d.d2h * std::cos(d.theta), a1 = d.d2theta, pi0 = p_.pi0;
  const Real l = p_.length / p_.elements;
  add_linear_load([&](int i) { return -pi0 * (a0 + a1 * l * i); }, p_.elements, l, out);
}

void ChordwiseBeam::set_state(std::span<const Real> dofs, std::span<const Real> dof_rates,
                              const DriveState &drive, std::span<const Real> load_at_nodes,
                              Real tip_force, Real tau) {
  const auto nf = static_cast<std::size_t>(nf_);
  if (!dofs.empty() && dofs.size() != nf)
    bad("dofs", "the initial deflection needs dof_count() = " + std::to_string(nf_) + " values");
  if (!dof_rates.empty() && dof_rates.size() != nf)
    bad("dof_rates", "the initial rates need dof_count() = " + std::to_string(nf_) + " values");
  check_load(load_at_nodes);
  u_.setZero();
  v_.setZero();
  a_.setZero();
  for (int i = fixed_; i < nf_; ++i) {
    if (!dofs.empty())
      u_[i] = dofs[static_cast<std::size_t>(i)];
    if (!dof_rates.empty())
      v_[i] = dof_rates[static_cast<std::size_t>(i)];
  }
  assemble_load(load_at_nodes, tip_force, f_load_);
  assemble_drive(drive, f_drive_);
  // consistent initial acceleration: M a = f - K u - C v
  rhs_ = f_load_.tail(n_) + f_drive_.tail(n_);
  rhs_.noalias() -= K_ * u_.tail(n_);
  if (p_.rayleigh_mass != 0 || p_.rayleigh_stiffness != 0) {
    rhs_.noalias() -= p_.rayleigh_mass * (M_ * v_.tail(n_));
    rhs_.noalias() -= p_.rayleigh_stiffness * (K_ * v_.tail(n_));
  }
  a_.tail(n_) = M_ldlt_.solve(rhs_);
  drive_ = drive;
  tau_ = tau;
  w_load_ = w_drive_ = w_damp_ = 0;
  e0_ = total_energy();
}

void ChordwiseBeam::require_static() const {
  if (k_singular_)
    throw SimError(ErrorKind::kInvalidInput, "/beam/hinge_stiffness",
                   "a hinged leading edge without a spring has no static equilibrium "
                   "(rigid rotation mode)");
}

void ChordwiseBeam::set_quasi_static_state(const DriveState &drive,
                                           std::span<const Real> load_at_nodes, Real tip_force,
                                           Real tau) {
  require_static();
  check_load(load_at_nodes);
  assemble_load(load_at_nodes, tip_force, f_load_);
  assemble_drive(drive, f_drive_);
  rhs_ = f_load_.tail(n_) + f_drive_.tail(n_);
  u_.setZero();
  v_.setZero();
  a_.setZero();
  u_.tail(n_) = K_ldlt_.solve(rhs_);
  drive_ = drive;
  tau_ = tau;
  w_load_ = w_drive_ = w_damp_ = 0;
  e0_ = total_energy();
}

void ChordwiseBeam::step(Real dtau, const DriveState &drive, std::span<const Real> load_at_nodes,
                         Real tip_force) {
  if (!positive(dtau))
    bad("dtau", "the time step must be positive and finite");
  check_load(load_at_nodes);
  if (dtau != dtau_factorised_)
    factorise(dtau);
  const Real dt = dtau, am = alpha_m_, af = alpha_f_, b = beta_, g = gamma_;
  const Real ra = p_.rayleigh_mass, rb = p_.rayleigh_stiffness;
  const bool damped = ra != 0 || rb != 0;
  assemble_load(load_at_nodes, tip_force, f_load_new_);
  assemble_drive(drive, f_drive_new_);

  auto un = u_.tail(n_), vn = v_.tail(n_), an = a_.tail(n_);
  // S a_{n+1} = f_{n+1-af} - am M a_n - C [v_n + (1-af) dt (1-g) a_n]
  //             - K [u_n + (1-af) (dt v_n + dt^2 (1/2 - b) a_n)]
  rhs_ = (1 - af) * (f_load_new_.tail(n_) + f_drive_new_.tail(n_)) +
         af * (f_load_.tail(n_) + f_drive_.tail(n_));
  t1_ = vn + (1 - af) * dt * (1 - g) * an; // velocity predictor for C
  t2_ = am * an + ra * t1_;                // times M
  rhs_.noalias() -= M_ * t2_;
  t2_ = un + (1 - af) * (dt * vn + dt * dt * (0.5 - b) * an) + rb * t1_; // times K
  rhs_.noalias() -= K_ * t2_;
  a_new_ = S_ldlt_.solve(rhs_);

  // Newmark updates; energy accounting with the trapezoidal work of each load
  auto du = du_.tail(n_);
  du = dt * vn + dt * dt * ((0.5 - b) * an + b * a_new_);
  t1_ = dt * ((1 - g) * an + g * a_new_); // dv
  if (damped) {
    t2_ = vn + 0.5 * t1_; // mean velocity of the step
    rhs_.noalias() = M_ * t2_;
    w_damp_ += ra * du.dot(rhs_);
    rhs_.noalias() = K_ * t2_;
    w_damp_ += rb * du.dot(rhs_);
  }
  w_load_ += 0.5 * du.dot(f_load_.tail(n_) + f_load_new_.tail(n_));
  w_drive_ += 0.5 * du.dot(f_drive_.tail(n_) + f_drive_new_.tail(n_));
  un += du;
  vn += t1_;
  an = a_new_;
  f_load_.swap(f_load_new_);
  f_drive_.swap(f_drive_new_);
  drive_ = drive;
  tau_ += dt;
}

Jet ChordwiseBeam::chord_line_angle() const {
  const Real L = p_.length, v = trailing_edge_deflection(), vd = trailing_edge_velocity(),
             vdd = acceleration(p_.elements);
  const Real q = L * L + v * v;
  return {std::atan2(v, L), L * vd / q, L * vdd / q - 2 * L * v * vd * vd / (q * q)};
}

Jet ChordwiseBeam::fitted_chord_angle() const {
  const Real L = p_.length, k = 3 / (L * L * L);
  const Real s = k * fit_.dot(u_), sd = k * fit_.dot(v_), sdd = k * fit_.dot(a_);
  const Real q = 1 + s * s;
  return {std::atan(s), sd / q, sdd / q - 2 * s * sd * sd / (q * q)};
}

Eigen::Vector2d ChordwiseBeam::absolute_position(int i) const {
  const Real c = std::cos(drive_.theta), s = std::sin(drive_.theta);
  const Real x = node_position(i), v = deflection(i);
  return {x * c - v * s, drive_.h + x * s + v * c};
}

Real ChordwiseBeam::elastic_energy() const { return 0.5 * quadratic_form(K_, u_.tail(n_)); }
Real ChordwiseBeam::kinetic_energy() const { return 0.5 * quadratic_form(M_, v_.tail(n_)); }

BeamReaction ChordwiseBeam::leading_edge_reaction() const {
  auto residual = [&](int r) {
    return Mf_.row(r).dot(a_) + Kf_.row(r).dot(u_) - f_load_[r] - f_drive_[r];
  };
  BeamReaction out;
  out.shear = residual(0);
  out.moment = p_.leading_edge == LeadingEdge::kClamped ? residual(1) : -p_.hinge_stiffness * u_[1];
  return out;
}

std::vector<Real> ChordwiseBeam::natural_frequencies(int n) const {
  if (n < 1 || n > n_)
    bad("modes", "ask for 1 to " + std::to_string(n_) + " natural frequencies");
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K_, M_, Eigen::EigenvaluesOnly);
  if (es.info() != Eigen::Success)
    throw SimError(ErrorKind::kNumerical, "/beam", "the generalised eigenproblem failed");
  std::vector<Real> w(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    w[static_cast<std::size_t>(i)] = std::sqrt(std::max<Real>(0, es.eigenvalues()[i]));
  return w;
}

std::vector<Real> ChordwiseBeam::mode_shape(int i) const {
  if (i < 0 || i >= n_)
    bad("modes", "mode index must lie in [0, " + std::to_string(n_ - 1) + "]");
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K_, M_);
  if (es.info() != Eigen::Success)
    throw SimError(ErrorKind::kNumerical, "/beam", "the generalised eigenproblem failed");
  std::vector<Real> out(static_cast<std::size_t>(nf_), 0.0);
  const Eigen::VectorXd x = es.eigenvectors().col(i);
  Real vmax = 0;
  for (int k = 0; k < n_; ++k) {
    out[static_cast<std::size_t>(fixed_ + k)] = x[k];
    if ((fixed_ + k) % 2 == 0)
      vmax = std::max(vmax, std::abs(x[k]));
  }
  const Real te = out[static_cast<std::size_t>(2 * p_.elements)];
  const Real scale = (te < 0 ? -1 : 1) / vmax;
  for (Real &v : out)
    v *= scale;
  return out;
}

StaticDeflection ChordwiseBeam::static_deflection(std::span<const Real> load_at_nodes,
                                                  Real tip_force) const {
  check_load(load_at_nodes);
  require_static();
  Eigen::VectorXd f(nf_);
  assemble_load(load_at_nodes, tip_force, f);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(nf_);
  u.tail(n_) = K_ldlt_.solve(f.tail(n_));
  StaticDeflection out;
  for (int i = 0; i <= p_.elements; ++i) {
    out.deflection.push_back(u[2 * i]);
    out.slope.push_back(u[2 * i + 1]);
  }
  return out;
}

} // namespace wb
