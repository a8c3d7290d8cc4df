#pragma once
// Nonlinear least squares: Levenberg-Marquardt with a finite-difference Jacobian, the
// covariance of the estimate and 95 % confidence intervals (docs/CONTROL.md, "Fitting").
//
// Minimises the cost   C(p) = 1/2 sum_i r_i(p)^2   over p in [lower, upper] (box, optional).
// One iteration solves the damped Gauss-Newton step, Marquardt's scaled form
//   (J^T J + mu D^2) dp = -J^T r,   D^2 = diag(J^T J) (running maximum, More 1978),
// as the linear least-squares problem [J; sqrt(mu) D] dp = [-r; 0] by column-pivoted QR (no
// normal equations: their condition number is the square of J's). The step is projected on the
// box. It is accepted when the gain ratio rho = (C(p) - C(p + dp)) / (predicted decrease) is
// positive; mu follows Nielsen's update (Madsen, Nielsen & Tingleff 2004, "Methods for
// non-linear least squares problems", eq. 2.21): mu *= max(1/3, 1 - (2 rho - 1)^3) on
// success, mu *= nu, nu *= 2 on failure. A residual evaluation that fails (the callback returns
// false or gives a non-finite value) counts as a rejected step: the damping grows and the step
// shrinks. The solver never throws for a bad evaluation; the result says what happened.
//
// Covariance and confidence intervals at the optimum, as MATLAB's nlinfit / nlparci (the
// method of seed 003 Table 3): with m residuals, p parameters and the Jacobian J at the optimum,
//   s^2 = r^T r / (m - p),   Cov = s^2 (J^T J)^-1 = s^2 R^-1 R^-T   (J = Q R),
//   half width_i = t_{0.975, m-p} sqrt(Cov_ii),
// t the Student t quantile (student_t_quantile below, own implementation: regularised
// incomplete beta function by Lentz's continued fraction, inverted by safeguarded Newton).
// When m <= p (square systems, e.g. trim) or J is rank deficient, the covariance and the half
// widths are NaN and `reason` says so; the parameters are still the solution.
#include "core/types.hpp"

#include <functional>
#include <string>

namespace wb {

struct LmProblem {
  int n_params = 0;
  int n_residuals = 0;
  // r(p): r arrives sized n_residuals; fill it and return true, or return false when the model
  // cannot be evaluated at p (the solver then shrinks the step or reports the failure)
  std::function<bool(const Eigen::VectorXd &p, Eigen::VectorXd &r)> residuals;
  Eigen::VectorXd lower;   // optional (empty = unbounded); entries may be -inf
  Eigen::VectorXd upper;   // optional (empty = unbounded); entries may be +inf
  Eigen::VectorXd fd_step; // optional absolute finite-difference step per parameter (> 0)
};

struct LmOptions {
  int max_iterations = 200;         // accepted or rejected trial steps
  int max_evaluations = 0;          // residual evaluations, Jacobians included; 0 = no limit
  Real gradient_tolerance = 1e-10;  // converged when ||D^-1 J^T r||_inf <= this ||r||
  Real step_tolerance = 1e-10;      // converged when ||dp|| <= this (||p|| + this)
  Real cost_tolerance = 1e-12;      // converged when an accepted step lowers C by < this C
  Real absolute_cost_tolerance = 0; // converged when C <= this (zero-residual / square systems)
  Real initial_damping = 1e-3;      // mu_0, relative to D^2
  Real fd_relative_step = 1.49e-8;  // forward step h_i = this max(|p_i|, 1) unless fd_step
  bool central_differences = false; // second-order differences (2 evaluations per parameter)
  bool compute_covariance = true;   // one more Jacobian at the optimum
  Real confidence_level = 0.95;     // of the intervals in LmResult::ci95_half_width
};

struct LmResult {
  Eigen::VectorXd params;          // the estimate (the best point seen)
  Eigen::VectorXd residuals;       // r(params)
  Real cost = 0;                   // 1/2 r^T r
  int iterations = 0;              // trial steps
  int evaluations = 0;             // residual evaluations (Jacobians included)
  bool converged = false;          // a convergence test was met
  std::string reason;              // which test ended the iteration, or what failed
  Eigen::MatrixXd jacobian;        // dr/dp at params (finite differences)
  Eigen::MatrixXd covariance;      // s^2 (J^T J)^-1; NaN when not estimable
  Eigen::VectorXd ci95_half_width; // t_{(1+level)/2, m-p} sqrt(diag(Cov)); NaN when not
  Real sigma2 = 0;                 // s^2 = r^T r / (m - p) (NaN when m <= p)
  int dof = 0;                     // m - p
};

// Minimises 1/2 |r(p)|^2 from p0 (clamped into the box). Invalid problem definitions (sizes,
// missing callback, lower > upper) return converged = false with the reason.
LmResult solve_least_squares(const LmProblem &problem, const Eigen::VectorXd &p0,
                             const LmOptions &options = {});

// Finite-difference Jacobian of r at p (r0 = r(p) given), one-sided away from the box bounds,
// forward or central. Returns false when an evaluation fails on both sides of a parameter.
bool finite_difference_jacobian(const LmProblem &problem, const Eigen::VectorXd &p,
                                const Eigen::VectorXd &r0, const LmOptions &options,
                                Eigen::MatrixXd &jacobian, int &evaluations);

// Student t distribution with dof > 0 degrees of freedom (dof = +inf: the standard normal).
Real student_t_cdf(Real t, Real dof);
// Inverse of student_t_cdf for 0 < prob < 1 (NaN outside); |error| below 1e-12 relative.
Real student_t_quantile(Real prob, Real dof);
// Standard normal quantile (Acklam's rational approximation refined by one Halley step).
Real normal_quantile(Real prob);
// Regularised incomplete beta function I_x(a, b), a, b > 0, 0 <= x <= 1.
Real regularized_incomplete_beta(Real a, Real b, Real x);
// log Gamma(x) for x > 0 (Lanczos, g = 7, 9 terms; thread safe, unlike std::lgamma's signgam).
Real log_gamma(Real x);

} // namespace wb
